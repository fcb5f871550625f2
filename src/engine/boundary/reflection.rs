//! The reflection of an absorbing face, measured (examples/absorb.rs,
//! tests/absorbing_faces.rs).
//!
//! A Gaussian wave packet at the drive frequency (a P or qSV plane wave of
//! the formulation's own Christoffel equation, enveloped over 0.6
//! wavelengths (standard deviation) along its direction and one wavelength across) starts
//! outside the layer and travels at the chosen incidence onto the face.
//! The same packet runs in the same scene extended beyond that face (the
//! face far away: its echo returns after the measured window): the
//! difference of the two displacement fields in the band between the
//! layer (3 l0 off it) and the packet's starting centre is the reflected
//! wave (the far faces are far enough that no echo of theirs reaches the
//! band in the window). The reflection is its largest magnitude over
//! the window against the largest magnitude of the incident packet there,
//! in dB. The window ends once a wave at half the incident wave's normal
//! speed (converted slower modes too) has crossed the layer and back with
//! the packet's length.

use crate::engine::scene::{Face, Formulation, Scene};
use crate::engine::{EngineError, Simulation};

/// The absorbing face a measurement aims at.
#[derive(Clone, Copy, PartialEq, Debug)]
pub enum Side {
    Left,
    Right,
    Bottom,
}

/// The incident wave: quasi-longitudinal or quasi-shear (qSV).
#[derive(Clone, Copy, PartialEq, Debug)]
pub enum Mode {
    P,
    S,
}

/// The plane waves of direction n of the scene's formulation: (speed,
/// polarisation) of the faster (P) and slower (S) mode.
pub fn waves(s: &Scene, n: [f64; 2]) -> [(f64, [f64; 2]); 2] {
    let m = &s.material;
    let (c1, c3) = (n[0], n[1]);
    let (g11, g33, g13) = if s.solver.formulation == Formulation::Paper {
        (
            (m.C11 - 2.0 * m.C55) * c1 * c1 + 2.0 * m.C55,
            (m.C33 - 2.0 * m.C55) * c3 * c3 + 2.0 * m.C55,
            m.C13 * c1 * c3,
        )
    } else {
        (
            m.C11 * c1 * c1 + m.C55 * c3 * c3,
            m.C55 * c1 * c1 + m.C33 * c3 * c3,
            (m.C13 + m.C55) * c1 * c3,
        )
    };
    let mean = 0.5 * (g11 + g33);
    let r = (0.25 * (g11 - g33).powi(2) + g13 * g13).sqrt();
    let pol = |lambda: f64| {
        // (G - lambda I) e = 0.
        let e = if g13.abs() > 1e-9 * (g11 + g33) {
            [g13, lambda - g11]
        } else if (lambda - g11).abs() < (lambda - g33).abs() {
            [1.0, 0.0]
        } else {
            [0.0, 1.0]
        };
        let norm = (e[0] * e[0] + e[1] * e[1]).sqrt();
        [e[0] / norm, e[1] / norm]
    };
    let (hi, lo) = (mean + r, mean - r);
    [
        ((hi / m.density).sqrt(), pol(hi)),
        ((lo / m.density).sqrt(), pol(lo)),
    ]
}

/// The group velocity of mode `k` (0 = P, 1 = S) for direction angle phi.
pub fn group(s: &Scene, phi: f64, k: usize) -> [f64; 2] {
    let c = |p: f64| waves(s, [p.cos(), p.sin()])[k].0;
    let h = 1e-6;
    let dc = (c(phi + h) - c(phi - h)) / (2.0 * h);
    let (n, t) = ([phi.cos(), phi.sin()], [-phi.sin(), phi.cos()]);
    [c(phi) * n[0] + dc * t[0], c(phi) * n[1] + dc * t[1]]
}

/// The reflection [dB] of `mode` at `angle` [deg] of incidence on `side`
/// with a layer of `layer` particles (0: the free face) in `base`'s
/// material, spacing, formulation and solver (its geometry, crack, drive,
/// probes and faces are the measurement's; with `cerjan` the layer damps
/// the displacement too).
pub fn reflection(
    base: &Scene,
    side: Side,
    mode: Mode,
    angle: f64,
    layer: usize,
    cerjan: bool,
) -> Result<f64, EngineError> {
    let mut s = base.clone();
    s.crack.enabled = false;
    s.cracks.clear();
    s.drive.width = 0.0;
    s.boundary.left = Face::Free;
    s.boundary.right = Face::Free;
    s.boundary.bottom = Face::Free;
    let l0 = s.mesh.spacing;
    let f0 = s.drive.frequency;
    let th = angle.to_radians();
    // The direction of travel in the face's frame: towards the face (-y)
    // and along it (+s); in the body's frame.
    let local = [th.sin(), -th.cos()]; // (s, y)
    let (n, normal, lateral) = match side {
        Side::Left => ([local[1], local[0]], [1.0, 0.0], [0.0, 1.0]),
        Side::Right => ([-local[1], local[0]], [-1.0, 0.0], [0.0, 1.0]),
        Side::Bottom => ([local[0], local[1]], [0.0, 1.0], [1.0, 0.0]),
    };
    let k = if mode == Mode::P { 0 } else { 1 };
    let (c, e) = waves(&s, n)[k];
    let vg = group(&s, n[1].atan2(n[0]), k);
    let dot = |a: [f64; 2], b: [f64; 2]| a[0] * b[0] + a[1] * b[1];
    let vn = -dot(vg, normal);
    let vs = dot(vg, lateral);
    assert!(vn > 0.0, "the packet must travel towards the face");
    let lambda = c / f0;
    let (sig_n, sig_t) = (0.6 * lambda, lambda);
    let t = [-n[1], n[0]];
    // The packet's half extents (3 sigma) along the normal and the face.
    let ext =
        |a: [f64; 2]| 3.0 * ((sig_n * dot(n, a)).powi(2) + (sig_t * dot(t, a)).powi(2)).sqrt();
    let (hn, hs) = (ext(normal), ext(lateral));
    let lay = layer as f64 * l0;
    let y0 = lay + hn + 4.0 * l0;
    // The window: the packet's centre reaches the face, then a reflection
    // at half the incident wave's normal speed (converted slower modes
    // too) has left the layer with the packet's length.
    let t_end = y0 / vn + 2.0 * (lay + 2.0 * hn + 6.0 * l0) / vn;
    // The measured band between the layer and the packet's start, and
    // the far face so far that no echo of it returns there in the window.
    let c_fast = (0..360)
        .flat_map(|d| [0, 1].map(|m| (d, m)))
        .map(|(d, m)| dot(group(&s, (d as f64).to_radians(), m), normal).abs())
        .fold(0.0f64, f64::max);
    let depth = (y0 + hn + 10.0 * l0).max(0.5 * (t_end * c_fast * 1.2 + y0) + 10.0 * l0);
    let span = 2.0 * hs + (y0 + lay + 2.0 * hn) * vs.abs() / vn * 2.0 + 20.0 * l0;
    // The lateral centre: the packet hits the face mid-span.
    let s0 = span / 2.0 - y0 * vs / vn;
    // The extension beyond the face: its echo returns after the window.
    let ext_len = ((t_end * c_fast * 1.2 - (y0 - hn)) / 2.0).max(lay) + 10.0 * l0;
    let cols = |x: f64| (x / l0).round() as usize;
    let (nd, ne) = (cols(depth), cols(ext_len));
    let layout = |s: &mut Scene, d: f64| match side {
        Side::Left | Side::Right => {
            s.geometry.width = d;
            s.geometry.height = span;
        }
        Side::Bottom => {
            s.geometry.width = span;
            s.geometry.height = d;
        }
    };
    let mut a = s.clone();
    layout(&mut a, nd as f64 * l0);
    if layer > 0 {
        a.boundary.layer = lay;
        match side {
            Side::Left => a.boundary.left = Face::Absorbing,
            Side::Right => a.boundary.right = Face::Absorbing,
            Side::Bottom => a.boundary.bottom = Face::Absorbing,
        }
    }
    let mut b = s.clone();
    layout(&mut b, (nd + ne) as f64 * l0);
    for sc in [&mut a, &mut b] {
        sc.probe.x1 = sc.geometry.width / 2.0;
        sc.probe.x3 = sc.geometry.height / 2.0;
        sc.probe2 = sc.probe.clone();
    }
    s = a.clone();
    let mut sa = Simulation::new(&a, 0.0)?;
    let mut sb = Simulation::new(&b, 0.0)?;
    sa.set_absorb_displacement(cerjan);
    let (la, lb) = (sa.lattice().clone(), sb.lattice().clone());
    // A's particle (ix, iz) in B.
    let map = |i: usize| -> usize {
        let (ix, iz) = (i % la.nx, i / la.nx);
        match side {
            Side::Left => iz * lb.nx + ix + ne,
            Side::Right => iz * lb.nx + ix,
            Side::Bottom => (iz + ne) * lb.nx + ix,
        }
    };
    // The face-frame coordinates (y, s) of A's particle i.
    let frame = |i: usize| -> [f64; 2] {
        let p = la.position(i);
        match side {
            Side::Left => [p[0], p[1]],
            Side::Right => [s.geometry.width - p[0], p[1]],
            Side::Bottom => [p[1], p[0]],
        }
    };
    let x0 = {
        // The packet's centre in the body's frame.
        match side {
            Side::Left => [y0, s0],
            Side::Right => [s.geometry.width - y0, s0],
            Side::Bottom => [s0, y0],
        }
    };
    let dt = sa.dt();
    let kw = 2.0 * std::f64::consts::PI / lambda;
    let shape = |xi: f64, eta: f64| {
        let env = (-0.5 * (xi / sig_n).powi(2) - 0.5 * (eta / sig_t).powi(2)).exp();
        let f = env * (kw * xi).cos();
        let df = env * (-xi / (sig_n * sig_n) * (kw * xi).cos() - kw * (kw * xi).sin());
        (f, df)
    };
    let amp = 1e-9;
    let fill = |pos: &dyn Fn(usize) -> [f64; 2], count: usize| -> [Vec<f64>; 4] {
        let mut out: [Vec<f64>; 4] = std::array::from_fn(|_| Vec::with_capacity(count));
        for p in (0..count).map(pos) {
            let d = [p[0] - x0[0], p[1] - x0[1]];
            let (xi, eta) = (dot(d, n), dot(d, t));
            let (f, _) = shape(xi, eta);
            // v at t = -dt/2 of u = f(xi - c t): -c f'(xi + c dt / 2).
            let (_, df) = shape(xi + 0.5 * c * dt, eta);
            out[0].push(amp * e[0] * f);
            out[1].push(amp * e[1] * f);
            out[2].push(-amp * c * e[0] * df);
            out[3].push(-amp * c * e[1] * df);
        }
        out
    };
    let na = sa.particles();
    let nb = sb.particles();
    let pos_b = |i: usize| {
        let p = lb.position(i);
        match side {
            Side::Left => [p[0] - ne as f64 * l0, p[1]],
            Side::Right => p,
            Side::Bottom => [p[0], p[1] - ne as f64 * l0],
        }
    };
    let fa = fill(&|i| la.position(i), na);
    let fb = fill(&pos_b, nb);
    sa.set_fields(&fa[0], &fa[1], &fa[2], &fa[3]);
    sb.set_fields(&fb[0], &fb[1], &fb[2], &fb[3]);
    // The measured region: outside the layer by 3 l0.
    let region: Vec<(usize, usize)> = (0..na)
        .filter(|&i| (lay + 3.0 * l0 - 1e-12..=y0).contains(&frame(i)[0]))
        .map(|i| (i, map(i)))
        .collect();
    let steps = (t_end / dt).ceil() as usize;
    let (mut incident, mut reflected) = (0.0f64, 0.0f64);
    for k in 0..=steps {
        if k % 2 == 0 || k == steps {
            let (a1, a3) = sa.displacements();
            let (b1, b3) = sb.displacements();
            for &(i, j) in &region {
                let inc = b1[j].hypot(b3[j]);
                let d = (a1[i] - b1[j]).hypot(a3[i] - b3[j]);
                incident = incident.max(inc);
                reflected = reflected.max(d);
            }
        }
        if k < steps {
            sa.step();
            sb.step();
        }
    }
    Ok(20.0 * (reflected / incident).log10())
}
