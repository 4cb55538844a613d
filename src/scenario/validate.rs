//! Range checks with the key and line of the offending value.

use super::file::*;
use crate::params::{LawChoice, WallDrive};

#[derive(Debug, thiserror::Error, PartialEq)]
pub enum ScenarioError {
    #[error("{file}: cannot read: {message}")]
    Io { file: String, message: String },
    #[error("{file}: {message}")]
    Parse { file: String, message: String },
    #[error("{file}{}: `{key}`: {message}", line.map(|l| format!(":{l}")).unwrap_or_default())]
    Invalid {
        file: String,
        key: String,
        line: Option<usize>,
        message: String,
    },
}

struct Checker<'a> {
    text: &'a str,
    file: &'a str,
    errors: Vec<ScenarioError>,
}

impl Checker<'_> {
    fn fail(&mut self, key: &str, message: String) {
        self.errors.push(ScenarioError::Invalid {
            file: self.file.to_string(),
            key: key.to_string(),
            line: find_line(self.text, key),
            message,
        });
    }
    fn positive(&mut self, key: &str, v: f64) {
        if !(v.is_finite() && v > 0.0) {
            self.fail(key, format!("must be a positive finite number (got {v})"));
        }
    }
    fn non_negative(&mut self, key: &str, v: f64) {
        if !(v.is_finite() && v >= 0.0) {
            self.fail(key, format!("must be a finite number ≥ 0 (got {v})"));
        }
    }
    fn finite3(&mut self, key: &str, v: [f64; 3]) {
        if !v.iter().all(|x| x.is_finite()) {
            self.fail(key, format!("must be finite (got {v:?})"));
        }
    }
    /// Count, radius, spread and region of the generated kinds (random, dense).
    fn grains_in_region(&mut self, g: &GrainRegion) {
        if g.count == 0 {
            self.fail("particles.count", "must be ≥ 1".into());
        }
        self.positive("particles.radius", g.radius);
        if !(0.0..1.0).contains(&g.radius_spread) {
            self.fail("particles.radius_spread", "must lie in [0, 1)".into());
        }
        self.region("particles", g.min, g.max);
    }
    fn region(&mut self, key: &str, min: [f64; 3], max: [f64; 3]) {
        self.finite3(&format!("{key}.min"), min);
        self.finite3(&format!("{key}.max"), max);
        if !(0..3).all(|a| min[a] < max[a]) {
            self.fail(
                &format!("{key}.max"),
                format!("must exceed min on every axis (min {min:?}, max {max:?})"),
            );
        }
    }
}

/// Line (1-based) of `key` (dotted path like `phases[2].stop.max_steps`) in the TOML text:
/// the first assignment of its last segment after the header of its table (the k-th
/// `[[phases]]` for `phases[k]`), else anywhere, else unknown.
pub fn find_line(text: &str, key: &str) -> Option<usize> {
    let segs: Vec<&str> = key.split('.').collect();
    let last = segs.last()?.split('[').next()?;
    let lines: Vec<&str> = text.lines().collect();
    let assigns = |l: &str| {
        let l = l.split('#').next().unwrap_or("");
        let mut rest = l;
        while let Some(pos) = rest.find(last) {
            let before = rest[..pos].chars().last();
            let after = rest[pos + last.len()..].trim_start();
            let boundary = before.is_none_or(|c| c == '{' || c == ',' || c.is_whitespace());
            if boundary && after.starts_with('=') && !after.starts_with("==") {
                return true;
            }
            rest = &rest[pos + last.len()..];
        }
        false
    };
    let mut start = 0;
    let mut path = String::new();
    for seg in &segs[..segs.len() - 1] {
        let name = seg.split('[').next().unwrap_or(seg);
        if !path.is_empty() {
            path.push('.');
        }
        path.push_str(name);
        if let Some(idx) = seg.split('[').nth(1) {
            let k: usize = idx.trim_end_matches(']').parse().ok()?;
            let header = format!("[[{path}]]");
            if let Some((i, _)) = lines
                .iter()
                .enumerate()
                .skip(start)
                .filter(|(_, l)| l.trim() == header)
                .nth(k)
            {
                start = i;
            }
        } else {
            let exact = format!("[{path}]");
            let nested = format!("[{path}.");
            if let Some((i, _)) = lines
                .iter()
                .enumerate()
                .skip(start)
                .find(|(_, l)| l.trim() == exact || l.trim().starts_with(&nested))
            {
                start = i;
            }
        }
    }
    lines
        .iter()
        .enumerate()
        .skip(start)
        .find(|(_, l)| assigns(l))
        .or_else(|| lines.iter().enumerate().find(|(_, l)| assigns(l)))
        .map(|(i, _)| i + 1)
}

pub fn validate(sc: &Scenario, text: &str, file: &str) -> Result<(), ScenarioError> {
    let mut c = Checker {
        text,
        file,
        errors: Vec::new(),
    };
    c.positive("dt", sc.dt);
    c.finite3("gravity", sc.gravity);
    let m = &sc.material;
    c.positive("material.density", m.density);
    c.non_negative("material.friction", m.friction);
    c.non_negative("material.cohesion_force", m.cohesion_force);
    c.non_negative("material.cohesion_range", m.cohesion_range);

    let s = &sc.solver;
    c.positive("solver.tolerance", s.tolerance);
    c.positive("solver.max_norm_tolerance", s.max_norm_tolerance);
    if s.check_interval == 0 {
        c.fail("solver.check_interval", "must be ≥ 1".into());
    }
    if s.max_sweeps == 0 {
        c.fail("solver.max_sweeps", "must be ≥ 1".into());
    }
    if s.min_sweeps > s.max_sweeps {
        c.fail(
            "solver.min_sweeps",
            format!("must not exceed max_sweeps ({})", s.max_sweeps),
        );
    }
    if !(s.relaxation > 0.0 && s.relaxation < 2.0) {
        c.fail(
            "solver.relaxation",
            format!("must lie in (0, 2) (got {})", s.relaxation),
        );
    }
    c.non_negative("solver.alert_distance", s.alert_distance);
    c.non_negative("solver.alert_velocity_factor", s.alert_velocity_factor);
    if let Some(v) = s.max_correction_speed {
        c.positive("solver.max_correction_speed", v);
    }

    let mut wall_names: Vec<String> = Vec::new();
    if let Some(b) = &sc.walls.box_ {
        c.region("walls.box", b.min, b.max);
        c.non_negative("walls.box.friction", b.friction);
        for n in ["x_min", "x_max", "y_min", "y_max", "z_min", "z_max"] {
            wall_names.push(n.into());
        }
    }
    for (k, p) in sc.walls.planes.iter().enumerate() {
        let key = format!("walls.planes[{k}]");
        c.finite3(&format!("{key}.normal"), p.normal);
        if p.normal.iter().map(|x| x * x).sum::<f64>() == 0.0 {
            c.fail(
                &format!("{key}.normal"),
                "must not be the zero vector".into(),
            );
        }
        if !p.offset.is_finite() {
            c.fail(&format!("{key}.offset"), "must be finite".into());
        }
        c.non_negative(&format!("{key}.friction"), p.friction);
        if let Some(a) = p.area {
            c.positive(&format!("{key}.area"), a);
        }
        if wall_names.contains(&p.name) {
            c.fail(
                &format!("{key}.name"),
                format!("duplicate wall name `{}`", p.name),
            );
        }
        wall_names.push(p.name.clone());
    }

    match sc.particles.view() {
        ParticlesView::Region(g, fill) => {
            c.grains_in_region(&g);
            match fill {
                RegionFill::Random { max_speed } => {
                    c.non_negative("particles.max_speed", max_speed);
                }
                RegionFill::Dense {
                    overlap_tolerance,
                    max_iterations,
                } => {
                    c.positive("particles.overlap_tolerance", overlap_tolerance);
                    if max_iterations == 0 {
                        c.fail("particles.max_iterations", "must be ≥ 1".into());
                    }
                }
            }
        }
        ParticlesView::Lattice(l) => {
            if l.n.contains(&0) {
                c.fail(
                    "particles.n",
                    format!("every count must be ≥ 1 (got {:?})", l.n),
                );
            }
            c.positive("particles.radius", l.radius);
            c.positive("particles.spacing", l.spacing);
            c.finite3("particles.origin", l.origin);
            c.non_negative("particles.jitter", l.jitter);
            if l.spacing.is_finite() && l.spacing - 2.0 * l.jitter * 3f64.sqrt() < 2.0 * l.radius {
                c.fail(
                    "particles.spacing",
                    "spheres would overlap: need spacing − 2√3·jitter ≥ 2·radius".into(),
                );
            }
        }
        ParticlesView::List(grains) => {
            if grains.is_empty() {
                c.fail("particles.grains", "must hold at least one grain".into());
            }
            for (k, g) in grains.iter().enumerate() {
                let key = format!("particles.grains[{k}]");
                c.finite3(&format!("{key}.pos"), g.pos);
                c.finite3(&format!("{key}.vel"), g.vel);
                c.finite3(&format!("{key}.omega"), g.omega);
                c.positive(&format!("{key}.radius"), g.radius);
            }
        }
    }

    if sc.phases.is_empty() {
        c.fail("phases", "at least one [[phases]] entry is required".into());
    }
    for (k, ph) in sc.phases.iter().enumerate() {
        let key = format!("phases[{k}]");
        if let Some(f) = ph.friction {
            c.non_negative(&format!("{key}.friction"), f);
        }
        for (name, ctl) in &ph.walls {
            let wkey = format!("{key}.walls.{name}");
            if !wall_names.contains(name) {
                c.fail(
                    &wkey,
                    format!("no wall named `{name}` (walls: {})", wall_names.join(", ")),
                );
                continue;
            }
            let is_box = sc.walls.box_.is_some() && name.len() == 5 && name.as_bytes()[1] == b'_';
            match ctl {
                WallDrive::Fixed => {}
                WallDrive::Velocity { speed } => {
                    if !speed.is_finite() {
                        c.fail(&wkey, "speed must be finite".into());
                    }
                }
                WallDrive::StrainRate { rate } => {
                    if !rate.is_finite() {
                        c.fail(&wkey, "rate must be finite".into());
                    }
                    if !is_box {
                        c.fail(&wkey, "strain_rate control needs a box wall".into());
                    }
                }
                WallDrive::Stress { stress, mass } => {
                    c.non_negative(&format!("{wkey}.stress"), *stress);
                    c.positive(&format!("{wkey}.mass"), *mass);
                    let friction = if is_box {
                        sc.walls.box_.as_ref().map(|b| b.friction).unwrap_or(0.0)
                    } else {
                        sc.walls
                            .planes
                            .iter()
                            .find(|p| &p.name == name)
                            .map(|p| p.friction)
                            .unwrap_or(0.0)
                    };
                    if friction != 0.0 {
                        c.fail(
                            &wkey,
                            "a stress-controlled wall must be frictionless (its tangential motion is not modelled)".into(),
                        );
                    }
                    if !is_box
                        && sc
                            .walls
                            .planes
                            .iter()
                            .any(|p| &p.name == name && p.area.is_none())
                    {
                        c.fail(&wkey, "a stress-controlled plane needs `area`".into());
                    }
                }
            }
        }
        let st = &ph.stop;
        if st.max_steps == 0 {
            c.fail(&format!("{key}.stop.max_steps"), "must be ≥ 1".into());
        }
        if st.min_steps > st.max_steps {
            c.fail(
                &format!("{key}.stop.min_steps"),
                "must not exceed max_steps".into(),
            );
        }
        if let Some(e) = st.kinetic_energy_per_grain {
            c.positive(&format!("{key}.stop.kinetic_energy_per_grain"), e);
        }
        if let Some(v) = st.wall_speed {
            c.positive(&format!("{key}.stop.wall_speed"), v);
        }
        // Criteria read off the box.
        for (name, value) in [
            ("solid_fraction_rate", st.solid_fraction_rate),
            ("axial_strain", st.axial_strain),
        ] {
            if let Some(v) = value {
                let k = format!("{key}.stop.{name}");
                c.positive(&k, v);
                if sc.walls.box_.is_none() {
                    c.fail(&k, "needs [walls.box]".into());
                }
            }
        }
    }
    if let Some(l) = &sc.liquid {
        if let Some(p) = &l.start_phase {
            if !sc.phases.iter().any(|x| &x.name == p) {
                c.fail("liquid.start_phase", format!("no phase named `{p}`"));
            }
        }
        c.non_negative("liquid.film_volume", l.film_volume);
        if let Some(w) = l.liquid_content {
            c.positive("liquid.liquid_content", w);
            if sc.walls.box_.is_none() {
                c.fail(
                    "liquid.liquid_content",
                    "needs [walls.box] (V_void is the box volume minus the grains)".into(),
                );
            }
            if l.film_volume > 0.0 {
                c.fail(
                    "liquid.film_volume",
                    "give either film_volume or liquid_content".into(),
                );
            }
        }
        if l.law == LawChoice::ExactTable && l.contact_angle_deg != 5.0 {
            c.fail(
                "liquid.law",
                "the exact table is tabulated for contact_angle_deg = 5 only".into(),
            );
        }
        if !(l.contact_angle_deg >= 0.0 && l.contact_angle_deg < 90.0) {
            c.fail(
                "liquid.contact_angle_deg",
                format!("must lie in [0, 90) (got {})", l.contact_angle_deg),
            );
        }
        c.positive("liquid.surface_tension", l.surface_tension);
        c.non_negative("liquid.wall_exclusion_radii", l.wall_exclusion_radii);
        c.non_negative("liquid.formation_gap", l.formation_gap);
        c.positive("liquid.meniscus_curvature", l.meniscus_curvature);
        c.non_negative("liquid.meniscus_excess", l.meniscus_excess);
        if !(l.drainage_height > 0.0 && l.drainage_height < 1.0) {
            c.fail(
                "liquid.drainage_height",
                format!("must lie in (0, 1) grain radii (got {})", l.drainage_height),
            );
        }
        c.positive("liquid.condense_seed", l.condense_seed);
        c.positive("liquid.condense_increment", l.condense_increment);
        if !(l.i3_tolerance_deg.is_finite() && (0.0..=10.0).contains(&l.i3_tolerance_deg)) {
            c.fail(
                "liquid.i3_tolerance_deg",
                format!("{} is outside 0–10 degrees", l.i3_tolerance_deg),
            );
        }
        if l.event_sweeps == 0 {
            c.fail("liquid.event_sweeps", "must be at least 1".into());
        }
    }
    if let Some(t) = &sc.triaxial {
        if !sc.phases.iter().any(|p| p.name == t.shear_phase) {
            c.fail(
                "triaxial.shear_phase",
                format!("no phase named `{}`", t.shear_phase),
            );
        }
        c.positive("triaxial.sigma3", t.sigma3);
        if !(t.window[0] >= 0.0 && t.window[0] < t.window[1] && t.window[1].is_finite()) {
            c.fail(
                "triaxial.window",
                format!("must be [lo, hi] with 0 ≤ lo < hi (got {:?})", t.window),
            );
        }
        match sc.triaxial_liquid_content() {
            None => c.fail(
                "liquid.film_volume",
                format!(
                    "a triaxial read-out is labelled with the liquid content W_c, which a film \
                     volume ({}) does not give (the W_c of films depends on each packing's void \
                     volume): give liquid.liquid_content instead",
                    sc.liquid.as_ref().map_or(0.0, |l| l.film_volume)
                ),
            ),
            Some(put_in) => {
                if let Some(w) = t.liquid_content.filter(|&w| w != put_in) {
                    let liquid = match sc.liquid.as_ref().and_then(|l| l.liquid_content) {
                        Some(x) => format!("liquid.liquid_content = {x}"),
                        None => format!("the liquid put in (none: the run reports {put_in})"),
                    };
                    c.fail(
                        "triaxial.liquid_content",
                        format!(
                            "{w} disagrees with {liquid}; drop this key (the read-out reports \
                             the liquid put in)"
                        ),
                    );
                }
            }
        }
        if sc.walls.box_.is_none() {
            c.fail("triaxial", "a triaxial read-out needs [walls.box]".into());
        }
    }
    if sc.output.series_every == 0 {
        c.fail("output.series_every", "must be ≥ 1".into());
    }
    c.non_negative("output.keyframe_seconds", sc.output.keyframe_seconds);
    match c.errors.into_iter().next() {
        Some(e) => Err(e),
        None => Ok(()),
    }
}
