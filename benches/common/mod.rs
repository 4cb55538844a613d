//! The benchmarks' shared scene: a dense random packing of `n` spheres (overlap relaxation to
//! solid fraction `phi`, radii ±5 %) in a box of six stress-controlled walls (σ = 20, mass
//! 2000 m_p), μ = 0.3, dt = 0.005, one open-ended phase.

/// The scenario text; `solver` is the body of `[solver]`, `extra` more tables (e.g. `[liquid]`).
pub fn dense_confined(name: &str, n: u32, phi: f64, solver: &str, extra: &str) -> String {
    let l = (n as f64 * 4.0 / 3.0 * std::f64::consts::PI / phi).cbrt();
    let m = 2000.0 * 4.0 / 3.0 * std::f64::consts::PI;
    let mut s = format!(
        r#"name = "{name}"
seed = 3
dt = 0.005
[material]
friction = 0.3
[solver]
{solver}
[walls.box]
min = [0.0, 0.0, 0.0]
max = [{l}, {l}, {l}]
[particles]
kind = "dense"
count = {n}
radius = 1.0
radius_spread = 0.05
min = [0.0, 0.0, 0.0]
max = [{l}, {l}, {l}]
overlap_tolerance = 1e-4
{extra}
[[phases]]
name = "confine"
stop = {{ max_steps = 1000000 }}
"#
    );
    for w in ["x_min", "x_max", "y_min", "y_max", "z_min", "z_max"] {
        s += &format!("walls.{w} = {{ control = \"stress\", stress = 20.0, mass = {m} }}\n");
    }
    s
}
