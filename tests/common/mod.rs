//! Helpers shared by the integration tests.
#![allow(dead_code)]

use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;
use wetgran::params::Params;
use wetgran::scenario::{build_world, Scenario};
use wetgran::step::{step, Workspace};
use wetgran::world::{contact_key, World};

pub fn setup(toml: &str) -> (World, Params, Workspace) {
    let sc = Scenario::parse(toml, "test").unwrap_or_else(|e| panic!("{e}"));
    let world = build_world(&sc).unwrap_or_else(|e| panic!("{e}"));
    (world, sc.params(), Workspace::default())
}

/// Puts the Delaunay network of the grain centres into the world's liquid (an empty liquid
/// where the world is dry): what a wet run's network saves.
pub fn attach_network(w: &mut World) {
    let pts: Vec<[f64; 3]> = w.particles.pos.iter().map(|p| [p.x, p.y, p.z]).collect();
    let topo = wetgran::geometry::delaunay::Triangulation::build(&pts).expect("triangulation");
    let n = w.particles.len();
    let liq = w
        .liquid
        .get_or_insert_with(|| wetgran::world::Liquid::empty(n));
    liq.network = Some(wetgran::world::Network::new(topo));
}

/// The world's saved pore network.
/// The cluster model's laws on the workspace's pore geometry (as the step builds them).
pub fn with_laws<T>(
    p: &Params,
    ws: &Workspace,
    f: impl FnOnce(&wetgran::step::liquid::pressure::Laws) -> T,
) -> T {
    let l = p.liquid.as_ref().expect("wet");
    let table =
        wetgran::step::liquid::laws::bridge_table::BridgeTable::default_table().expect("table");
    let pores = ws.pores.network().expect("a network");
    f(&wetgran::step::liquid::pressure::Laws::new(l, pores, table))
}

/// Runs `sc` to its end into the fresh folder `dir` and reads its event log.
pub fn run_logged(
    sc: wetgran::scenario::Scenario,
    dir: &std::path::Path,
) -> wetgran::io::event_log::EventLog {
    let out = wetgran::run::Runner::new(sc, dir)
        .unwrap()
        .run(&Default::default())
        .unwrap_or_else(|e| panic!("{e}"));
    assert!(out.finished);
    wetgran::io::event_log::read(&dir.join(wetgran::io::event_log::FILE_NAME)).unwrap()
}

pub fn network(w: &World) -> &wetgran::world::Network {
    w.liquid
        .as_ref()
        .and_then(|l| l.network.as_ref())
        .expect("a pore network")
}

pub fn advance(w: &mut World, p: &Params, ws: &mut Workspace, steps: u64) {
    for _ in 0..steps {
        step(w, p, ws).unwrap_or_else(|e| panic!("{e}"));
    }
}

/// Force (impulse / dt) of the last step on body j from body i (i < j; walls are N + w).
pub fn force(w: &World, i: u32, j: u32) -> [f64; 3] {
    let k = contact_key(i, j);
    match w.contacts.keys.binary_search(&k) {
        Ok(m) => {
            let p = w.contacts.impulse[m] / w.clock.dt;
            [p.x, p.y, p.z]
        }
        Err(_) => [0.0; 3],
    }
}

pub fn rel(a: f64, b: f64) -> f64 {
    (a - b).abs() / b.abs().max(1e-300)
}

pub fn mass(r: f64) -> f64 {
    4.0 / 3.0 * std::f64::consts::PI * r * r * r
}

/// A fresh empty folder under the system temp dir, unique per test name and process.
pub fn temp_dir(name: &str) -> std::path::PathBuf {
    let d = std::env::temp_dir().join(format!("wetgran-test-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// A small scenario written from its parts, for the tests that set up a scene of their own:
/// the top-level keys, the tables, and one phase last, e.g.
/// `Scene::new("t1", 0.01).gravity([0.0, 0.0, -9.81]).floor().spheres(&[(0.0, 0.0, 1.0, 1.0)])
/// .phase("rest", 10).toml()`.
#[derive(Clone, Debug, Default)]
pub struct Scene {
    root: String,
    tables: String,
    grains: String,
    phase: String,
}

impl Scene {
    /// `name` and time step `dt`.
    pub fn new(name: &str, dt: f64) -> Scene {
        Scene {
            root: format!("name = \"{name}\"\ndt = {dt:?}\n"),
            ..Scene::default()
        }
    }
    pub fn gravity(mut self, g: [f64; 3]) -> Scene {
        self.root += &format!("gravity = {g:?}\n");
        self
    }
    /// Tables as they are (`[solver]`, `[material]`, `[walls.box]`, `[particles]`, `[liquid]`…).
    pub fn table(mut self, text: &str) -> Scene {
        self.tables += text;
        if !text.ends_with('\n') {
            self.tables.push('\n');
        }
        self
    }
    /// A wall plane; `extra` holds further keys of the plane (`friction = …`, `area = …`).
    pub fn plane(self, name: &str, normal: [f64; 3], offset: f64, extra: &str) -> Scene {
        self.table(&format!(
            "[[walls.planes]]\nname = \"{name}\"\nnormal = {normal:?}\noffset = {offset:?}\n{extra}"
        ))
    }
    /// The plane z = 0, facing up, named `floor`.
    pub fn floor(self) -> Scene {
        self.plane("floor", [0.0, 0.0, 1.0], 0.0, "")
    }
    /// One grain of a `list` packing; `extra` holds further keys (`vel = […]`, `fixed = true`…).
    pub fn grain(mut self, pos: [f64; 3], radius: f64, extra: &str) -> Scene {
        self.grains +=
            &format!("[[particles.grains]]\npos = {pos:?}\nradius = {radius:?}\n{extra}");
        if !self.grains.ends_with('\n') {
            self.grains.push('\n');
        }
        self
    }
    /// Grains (x, y, z, radius) of a `list` packing.
    pub fn spheres(self, list: &[(f64, f64, f64, f64)]) -> Scene {
        list.iter()
            .fold(self, |s, &(x, y, z, r)| s.grain([x, y, z], r, ""))
    }
    /// The one phase: its name and steps.
    pub fn phase(mut self, name: &str, max_steps: u64) -> Scene {
        self.phase =
            format!("[[phases]]\nname = \"{name}\"\nstop = {{ max_steps = {max_steps} }}\n");
        self
    }
    /// A further key of the phase (e.g. a wall control); after [`Scene::phase`].
    pub fn phase_key(mut self, line: &str) -> Scene {
        assert!(!self.phase.is_empty(), "phase_key before phase");
        self.phase += line;
        self.phase.push('\n');
        self
    }
    pub fn toml(&self) -> String {
        assert!(!self.phase.is_empty(), "a scene needs its phase");
        let mut t = self.root.clone() + &self.tables;
        if !self.grains.is_empty() {
            t += "[particles]\nkind = \"list\"\n";
            t += &self.grains;
        }
        t + &self.phase
    }
}

/// A small frictional pour under gravity, random sweep order: exercises every code path of the
/// solid step (broad phase, walls, warm start, RNG) in well under a second.
pub const SMALL_POUR: &str = r#"
name = "small-pour"
seed = 7
dt = 0.002
gravity = [0.0, 0.0, -9.81]
[material]
friction = 0.3
[solver]
tolerance = 1e-4
max_norm_tolerance = 1e-2
max_sweeps = 300
[walls.box]
min = [0.0, 0.0, 0.0]
max = [6.0, 6.0, 20.0]
[particles]
kind = "random"
count = 80
radius = 0.5
radius_spread = 0.1
min = [0.0, 0.0, 2.0]
max = [6.0, 6.0, 20.0]
max_speed = 0.5
[[phases]]
name = "pour"
stop = { max_steps = 150 }
[[phases]]
name = "press"
friction = 0.5
walls.z_max = { control = "stress", stress = 2.0, mass = 100.0 }
stop = { max_steps = 150 }
[output]
series_every = 10
checkpoint_every = 100
"#;

/// A small wet pour: 60 grains with films collide in a box for 300 steps, so bridges form and
/// rupture. Ends inside `[liquid]`, so a test can append liquid keys and further tables.
pub const WET_POUR: &str = r#"
name = "wet-gas"
seed = 3
dt = 0.002
[material]
friction = 0.3
[solver]
tolerance = 1e-5
max_norm_tolerance = 1e-3
max_sweeps = 300
[walls.box]
min = [0.0, 0.0, 0.0]
max = [5.0, 5.0, 5.0]
[particles]
kind = "random"
count = 60
radius = 0.5
min = [0.0, 0.0, 0.0]
max = [5.0, 5.0, 5.0]
max_speed = 1.5
[[phases]]
name = "collide"
stop = { max_steps = 300 }
[liquid]
film_volume = 0.002
wall_exclusion_radii = 0.0
"#;

/// An allocator that counts allocations, for tests that prove a hot path allocates nothing.
/// A test binary installs it with
/// `#[global_allocator] static GLOBAL: common::Counting = common::Counting;` and reads
/// [`allocations`] around the code under test. The count is per thread: the other tests of
/// the binary, which the harness runs in parallel threads, do not enter it.
pub struct Counting;
thread_local! {
    // Const-initialized and without a destructor: touching it never allocates.
    static ALLOCS: Cell<usize> = const { Cell::new(0) };
}
unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, l: Layout) -> *mut u8 {
        // `try_with`: a thread being torn down may still allocate.
        let _ = ALLOCS.try_with(|c| c.set(c.get() + 1));
        unsafe { System.alloc(l) }
    }
    unsafe fn dealloc(&self, p: *mut u8, l: Layout) {
        unsafe { System.dealloc(p, l) }
    }
}

/// Allocations so far through [`Counting`] on this thread.
pub fn allocations() -> usize {
    ALLOCS.with(Cell::get)
}
