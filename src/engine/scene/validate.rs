//! The scene check: every parameter within the interface's table of
//! ranges, then what the table cannot express (strict bounds, relations
//! between fields: the material's definiteness for each formulation, the
//! lattice's size, probes and aperture inside the body, each crack inside
//! the body and on the lattice), in stages: a stage runs only when the
//! ones before it passed, so each can rely on what they checked.

use super::*;

/// Push the error of `field` with `message` onto `errs`.
macro_rules! err {
    ($errs:ident, $field:expr, $msg:expr $(,)?) => {
        $errs.push(FieldError {
            field: $field,
            message: $msg,
        })
    };
}

/// Whether x lies in [0, hi] (to round-off).
fn within(x: f64, hi: f64) -> bool {
    x >= -1e-12 && x <= hi + 1e-12
}

/// Whether (x1, x3) lies in the body (to round-off).
fn inside(g: &Geometry, x1: f64, x3: f64) -> bool {
    within(x1, g.width) && within(x3, g.height)
}

impl Scene {
    /// Check every field; when the scene can run, returns advice that
    /// changes nothing the user asked for (a coarse spacing).
    pub fn validate(&self) -> Result<Vec<String>, SceneError> {
        let mut errs = Vec::new();
        // The layout's and the cracks' checks are one stage: a scene with
        // a probe outside the body still hears about its crack.
        let stages: [fn(&Scene, &mut Vec<FieldError>); 3] =
            [Scene::check_finite, Scene::check_fields, |s, errs| {
                s.check_layout(errs);
                s.check_boundary(errs);
                s.check_cracks(errs);
            }];
        for stage in stages {
            stage(self, &mut errs);
            if !errs.is_empty() {
                return Err(SceneError(errs));
            }
        }
        Ok(self.advice())
    }

    /// Non-finite values first: every later check assumes finite numbers.
    fn check_finite(&self, errs: &mut Vec<FieldError>) {
        for &name in PARAMETER_NAMES {
            if let Some(Value::Real(x)) = self.get(name) {
                if !x.is_finite() {
                    err!(errs, name, format!("{x} is not a finite number"));
                }
            }
        }
    }

    /// The table's ranges, the material, the spacing, the drive amplitude
    /// and the solver's options.
    fn check_fields(&self, errs: &mut Vec<FieldError>) {
        // Every parameter within its range in the interface's table (the
        // one table of ranges, modelDescription/src/variables.rs; the
        // crack's are checked per crack below, for the cracks beyond the
        // interface's too). The checks after this are those the table
        // cannot express: strict bounds and relations between fields.
        for &name in PARAMETER_NAMES.iter().filter(|n| !n.starts_with("crack.")) {
            let x = match self.get(name) {
                Some(Value::Real(x)) => x,
                Some(Value::Integer(i)) => i as f64,
                _ => continue,
            };
            if let Some(why) = outside(name, x) {
                err!(errs, name, why);
            }
        }
        let m = &self.material;
        let g = &self.geometry;
        let l0 = self.mesh.spacing;
        for (name, c) in [
            ("material.C11", m.C11),
            ("material.C33", m.C33),
            ("material.C55", m.C55),
        ] {
            if c <= 0.0 {
                err!(errs, name, format!("{c} Pa: must be > 0"));
            }
        }
        if m.C11 > 0.0 && m.C33 > 0.0 && m.C13 * m.C13 >= m.C11 * m.C33 {
            err!(
                errs,
                "material.C13",
                format!(
                    "{} Pa: the stiffness is not positive definite; need |C13| < sqrt(C11 C33) = {:.6e} Pa",
                    m.C13,
                    (m.C11 * m.C33).sqrt()
                ),
            );
        }
        // Eq. (6) splits the stiffness into 2 C55 (Laplacian) and the rest
        // (gradient-divergence); the rest must be positive semi-definite or
        // the scheme has growing modes.
        let (a, b) = (m.C11 - 2.0 * m.C55, m.C33 - 2.0 * m.C55);
        let paper = self.solver.formulation == Formulation::Paper;
        if paper && m.C55 > 0.0 && (a < 0.0 || b < 0.0 || a * b < m.C13 * m.C13) {
            err!(
                errs,
                "material.C55",
                format!(
                    "{} Pa: eq. (6) needs C11 - 2 C55 >= 0, C33 - 2 C55 >= 0 and (C11 - 2 C55)(C33 - 2 C55) >= C13^2 (here {:.4e}, {:.4e}, {:.4e} vs {:.4e})",
                    m.C55, a, b, a * b, m.C13 * m.C13
                ),
            );
        }
        // Formulation 2 splits C into a central bond network (all of C55)
        // and a positive remainder (src/engine/exact.rs).
        let exact = self.solver.formulation == Formulation::Exact;
        if exact && m.C55 > 0.0 && m.C11 > 0.0 && m.C33 > 0.0 && self.mesh.radius > 1.0 {
            if self.mesh.radius <= std::f64::consts::SQRT_2 {
                err!(
                    errs,
                    "mesh.radius",
                    format!(
                        "{}: formulation 2 needs the diagonal neighbours, r_e / l0 > sqrt 2",
                        self.mesh.radius
                    ),
                );
            } else if let Err(e) =
                crate::engine::exact::Split::new(m.C11, m.C13, m.C33, m.C55, self.mesh.radius)
            {
                err!(
                    errs,
                    "material.C55",
                    format!("{} Pa: formulation 2: {e}", m.C55)
                );
            }
        }
        for (name, v) in [("geometry.width", g.width), ("geometry.height", g.height)] {
            if v <= 0.0 {
                err!(errs, name, format!("{v} m: must be > 0"));
            }
        }
        if l0 <= 0.0 {
            err!(
                errs,
                "mesh.spacing",
                format!(
                    "{l0} m: must be > 0 (0 = automatic, resolved when the simulation is built)"
                )
            );
        }
        let d = &self.drive;
        if l0 > 0.0 && d.amplitude.abs() > MAX_DRIVE_FRACTION * l0 {
            err!(
                errs,
                "drive.amplitude",
                format!(
                    "{} m: beyond the small-strain range of the model; allowed |A| <= {MAX_DRIVE_FRACTION} l0 = {:.4e} m",
                    d.amplitude,
                    MAX_DRIVE_FRACTION * l0
                )
            );
        }
        let sv = &self.solver;
        if sv.formulation == Formulation::HighOrder && sv.geometry != GeometricForm::Linearised {
            err!(
                errs,
                "solver.geometry",
                "2 (current configuration) is not built for solver.formulation = 3; allowed: 1 (linearised)".to_string()
            );
        }
    }

    /// The lattice's size, the probes and the aperture inside the body.
    fn check_layout(&self, errs: &mut Vec<FieldError>) {
        let (g, l0, d) = (&self.geometry, self.mesh.spacing, &self.drive);
        // Geometry-dependent checks need a valid lattice size.
        let nx = (g.width / l0).round() + 1.0;
        let nz = (g.height / l0).round() + 1.0;
        if nx < 5.0 || nz < 5.0 {
            err!(
                errs,
                "mesh.spacing",
                format!(
                    "{l0} m leaves {nx} x {nz} particles; need at least 5 across each side (l0 <= {:.4e} m)",
                    g.width.min(g.height) / 4.0
                ),
            );
        } else if nx * nz > MAX_PARTICLES {
            err!(
                errs,
                "mesh.spacing",
                format!(
                    "{l0} m gives {:.3e} particles, more than the limit {MAX_PARTICLES:.0e} (l0 >= {:.4e} m)",
                    nx * nz,
                    (g.width * g.height / MAX_PARTICLES).sqrt()
                ),
            );
        }
        // A probe outside the body is named by the coordinate that is out
        // (x1 when both are).
        for (name, [f1, f3], p) in [
            ("probe", ["probe.x1", "probe.x3"], &self.probe),
            ("probe2", ["probe2.x1", "probe2.x3"], &self.probe2),
        ] {
            if !inside(g, p.x1, p.x3) {
                err!(
                    errs,
                    if within(p.x1, g.width) { f3 } else { f1 },
                    format!(
                        "{name} ({}, {}) m lies outside the body [0, {}] x [0, {}] m",
                        p.x1, p.x3, g.width, g.height
                    ),
                );
            }
        }
        // Each probe's gate holds a span of time: its end after its start
        // (both within the table's range, checked before).
        for (name, p) in [("probe", &self.probe), ("probe2", &self.probe2)] {
            if p.gate_end <= p.gate_start {
                let hi = model_description::by_name(&format!("{name}.gateEnd"))
                    .and_then(|v| v.max)
                    .unwrap_or(f64::INFINITY);
                err!(
                    errs,
                    if name == "probe" { "probe.gateEnd" } else { "probe2.gateEnd" },
                    format!(
                        "{} s is not after {name}.gateStart = {} s; allowed range ({name}.gateStart, {hi}] s",
                        p.gate_end, p.gate_start
                    ),
                );
            }
        }
        if d.width > 0.0 && (d.x1 - d.width / 2.0 > g.width || d.x1 + d.width / 2.0 < 0.0) {
            err!(
                errs,
                "drive.x1",
                format!(
                    "the aperture [{}, {}] m misses the top face [0, {}] m",
                    d.x1 - d.width / 2.0,
                    d.x1 + d.width / 2.0,
                    g.width
                ),
            );
        }
    }

    /// The absorbing faces: a face to absorb at (not across a period), a
    /// layer of at least 2 l0 that the body holds, a damping above zero.
    fn check_boundary(&self, errs: &mut Vec<FieldError>) {
        let (b, g, l0) = (&self.boundary, &self.geometry, self.mesh.spacing);
        if !b.any() {
            return;
        }
        let absorbing = |f: Face| f == Face::Absorbing;
        for (name, face, periodic, axis) in [
            ("boundary.left", b.left, g.periodic_x1, "x1"),
            ("boundary.right", b.right, g.periodic_x1, "x1"),
            ("boundary.bottom", b.bottom, g.periodic_x3, "x3"),
        ] {
            if absorbing(face) && periodic {
                err!(
                    errs,
                    name,
                    format!("1 (absorbing): the scene is periodic along {axis} and has no such face; allowed: 0 (free)")
                );
            }
        }
        let l = b.layer;
        let across = absorbing(b.left) as u8 + absorbing(b.right) as u8;
        if l < 2.0 * l0 {
            err!(
                errs,
                "boundary.layer",
                format!(
                    "{l} m is thinner than 2 l0 = {} m; allowed range [{}, {}) m for this scene",
                    2.0 * l0,
                    2.0 * l0,
                    self.layer_limit()
                ),
            );
        } else if l >= self.layer_limit() {
            let why = if absorbing(b.bottom) && (across == 0 || g.height <= g.width / across as f64)
            {
                format!(
                    "the bottom face's layer must be thinner than geometry.height = {} m",
                    g.height
                )
            } else if across == 2 {
                format!("the layers of the left and right faces together must be thinner than geometry.width = {} m", g.width)
            } else {
                format!(
                    "the layer must be thinner than geometry.width = {} m",
                    g.width
                )
            };
            err!(
                errs,
                "boundary.layer",
                format!(
                    "{l} m: {why}; allowed range [{}, {}) m",
                    2.0 * l0,
                    self.layer_limit()
                ),
            );
        }
        if b.strength <= 0.0 {
            err!(
                errs,
                "boundary.strength",
                format!(
                    "{} with an absorbing face: must be > 0 (0 damps nothing)",
                    b.strength
                ),
            );
        }
    }

    /// The thickness every absorbing face's layer must stay below [m]: the
    /// width over the number of absorbing sides, the height with an
    /// absorbing bottom.
    fn layer_limit(&self) -> f64 {
        let (b, g) = (&self.boundary, &self.geometry);
        let across = (b.left == Face::Absorbing) as u8 + (b.right == Face::Absorbing) as u8;
        let mut limit = f64::INFINITY;
        if across > 0 {
            limit = g.width / across as f64;
        }
        if b.bottom == Face::Absorbing {
            limit = limit.min(g.height);
        }
        limit
    }

    /// Every crack (the first, then the scene file's list): inside the
    /// body, on the lattice, its contact law's parameters.
    fn check_cracks(&self, errs: &mut Vec<FieldError>) {
        // The scene-file list of further cracks is checked like the first;
        // its errors name the list and the entry.
        let before_list = errs.len();
        for (k, c) in self.cracks.iter().enumerate() {
            for (name, x) in [
                ("x1", c.x1),
                ("x3", c.x3),
                ("length", c.length),
                ("angle", c.angle),
                ("penalty", c.penalty),
                ("gap", c.gap),
                ("closurePressure", c.closure_pressure),
                ("roughness", c.roughness),
                ("friction", c.friction),
            ] {
                if !x.is_finite() {
                    err!(
                        errs,
                        "cracks",
                        format!("cracks[{k}].{name} = {x} is not a finite number")
                    );
                }
            }
        }
        if errs.len() > before_list {
            return;
        }
        let cracks = std::iter::once((None, &self.crack))
            .chain(self.cracks.iter().enumerate().map(|(k, c)| (Some(k), c)));
        for (which, c) in cracks {
            let before = errs.len();
            if c.enabled {
                self.check_crack(c, errs);
            }
            if let Some(k) = which {
                for e in &mut errs[before..] {
                    e.message = format!("cracks[{k}]: {}: {}", e.field, e.message);
                    e.field = "cracks";
                }
            }
        }
    }

    /// One enabled crack: inside the body and on the lattice, its contact
    /// law's parameters within their ranges.
    fn check_crack(&self, c: &Crack, errs: &mut Vec<FieldError>) {
        let (g, l0) = (&self.geometry, self.mesh.spacing);
        let nz = (g.height / l0).round() + 1.0;
        if c.length < 2.0 * l0 {
            err!(
                errs,
                "crack.length",
                format!("{} m: must be at least 2 l0 = {} m", c.length, 2.0 * l0),
            );
        }
        for (name, x) in [
            ("crack.x1", c.x1),
            ("crack.x3", c.x3),
            ("crack.length", c.length),
            ("crack.penalty", c.penalty),
            ("crack.gap", c.gap),
            ("crack.roughness", c.roughness),
            ("crack.friction", c.friction),
        ] {
            if let Some(why) = outside(name, x) {
                err!(errs, name, why);
            }
        }
        if !(0.0..=l0).contains(&c.gap) {
            err!(
                errs,
                "crack.gap",
                format!("{} m: allowed range is [0, l0 = {l0}] m", c.gap),
            );
        }
        if let Some(why) = outside("crack.closurePressure", c.closure_pressure) {
            err!(errs, "crack.closurePressure", why);
        } else if c.closure_pressure > 0.0 && c.gap > 0.0 {
            err!(
        errs,
                "crack.closurePressure",
                format!(
                    "{} Pa with crack.gap = {} m: faces pressed together have no gap; set one of them to 0",
                    c.closure_pressure, c.gap
                ),
            );
        }
        if !(0.0..=l0).contains(&c.roughness) {
            err!(
                errs,
                "crack.roughness",
                format!("{} m: allowed range is [0, l0 = {l0}] m", c.roughness),
            );
        }
        let horizontal = c.angle == 0.0 || c.angle.abs() == std::f64::consts::PI;
        if let Some(why) = outside("crack.angle", c.angle) {
            err!(errs, "crack.angle", why);
        } else if !horizontal && self.solver.formulation == Formulation::HighOrder {
            err!(
        errs,
                "crack.angle",
                format!(
                    "{} rad: solver.formulation = 3 takes horizontal cracks only (0 or +-pi); inclined cracks run with formulations 1 and 2",
                    c.angle
                ),
            );
        }
        // Formulation 3 puts a horizontal crack on the nearest
        // particle row (high_order/layout.rs), not on the top or
        // bottom face.
        let on_row = (c.x3 / l0).round();
        if horizontal
            && self.solver.formulation == Formulation::HighOrder
            && !g.periodic_x3
            && !(on_row >= 1.0 && on_row + 1.0 <= nz - 1.0)
        {
            err!(
        errs,
                "crack.x3",
                format!(
                    "{} m: formulation 3 puts a horizontal crack on the nearest particle row, here x3 = {:.6e} m, on or outside a face; allowed range [{}, {}) m",
                    c.x3,
                    on_row * l0,
                    0.5 * l0,
                    (nz - 1.5) * l0
                ),
            );
        }
        // A horizontal crack is moved to the nearest line midway between
        // two particle rows (crack.rs); both rows must exist, or the
        // crack cuts nothing and the run silently has no crack.
        let row = (c.x3 / l0).floor();
        if horizontal
            && self.solver.formulation != Formulation::HighOrder
            && !g.periodic_x3
            && (row < 0.0 || row + 1.0 > nz - 1.0)
        {
            err!(
        errs,
                "crack.x3",
                format!(
                    "{} m: a horizontal crack is moved to the line midway between the particle rows around it, here x3 = {:.6e} m, outside the body; allowed range [0, {}) m",
                    c.x3,
                    (row + 0.5) * l0,
                    (nz - 1.0) * l0
                ),
            );
        }
        let (dx, dz) = (
            c.angle.cos() * c.length / 2.0,
            c.angle.sin() * c.length / 2.0,
        );
        // Along a periodic direction a crack may run past the seam (a
        // crack across the whole period of a strip).
        let within = |x1: f64, x3: f64| {
            inside(
                g,
                if g.periodic_x1 { 0.0 } else { x1 },
                if g.periodic_x3 { 0.0 } else { x3 },
            )
        };
        if !within(c.x1 - dx, c.x3 - dz) || !within(c.x1 + dx, c.x3 + dz) {
            err!(
        errs,
                "crack.x1",
                format!(
                    "the crack from ({:.6}, {:.6}) to ({:.6}, {:.6}) m leaves the body [0, {}] x [0, {}] m",
                    c.x1 - dx, c.x3 - dz, c.x1 + dx, c.x3 + dz, g.width, g.height
                ),
            );
        }
    }

    /// Advice for a scene that runs: a spacing coarse for the drive.
    fn advice(&self) -> Vec<String> {
        let mut warns = Vec::new();
        let (l0, d) = (self.mesh.spacing, &self.drive);
        let ppw = self.c_min() / d.frequency / l0;
        if ppw < MIN_PARTICLES_PER_WAVELENGTH {
            warns.push(format!(
                "mesh.spacing = {l0} m gives {ppw:.1} particles per wavelength of the slowest wave at {} Hz (fewer than {MIN_PARTICLES_PER_WAVELENGTH}): expect strong dispersion",
                d.frequency
            ));
        }
        warns
    }
}
