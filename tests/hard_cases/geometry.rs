//! Cracks and apertures at the edges of what the geometry allows.

use super::*;

// ---------------------------------------------------------------------------
// Geometry
// ---------------------------------------------------------------------------

/// Goal: cracks at the edges of what the geometry allows run stably with
/// sensible faces, or are refused naming the field.
/// Setup: the paper's scene at l0 = 1 mm, 40 us; a surface-breaking
/// vertical crack from the bottom face (between particle columns and on a
/// column), a crack reaching the side face, a crack 2 l0 long, inclined
/// cracks, probe A on the crack's upper face, an aperture one particle
/// wide; refused: a horizontal crack on the top face (its snapped line
/// lies outside the body), an aperture that holds no particle.
/// Reference: geometry by hand: every pair joins a particle on the S+ side
/// to one on the S- side at most a diagonal apart; pair counts measured
/// (3 for a 2 mm crack across 3 columns or rows, 6 when its ends fall
/// between particles; 7 for the vertical crack on a column, whose particles
/// lie on the line and are split by round-off, see the report).
/// Tolerance: no blow-up; max |u| below 5 A; the energy after the burst
/// within 2e-3.
#[test]
fn geometric_edge_cases() {
    use std::f64::consts::{FRAC_PI_2, FRAC_PI_4};
    type Tweak = Box<dyn Fn(&mut Scene)>;
    let cases: Vec<(&str, Tweak, Option<usize>)> = vec![
        (
            "vertical from the bottom face, between columns",
            Box::new(|s| {
                s.crack.angle = FRAC_PI_2;
                s.crack.x1 = 0.0255;
                s.crack.x3 = 0.001;
            }),
            Some(3),
        ),
        (
            "vertical from the bottom face, on a column",
            Box::new(|s| {
                s.crack.angle = FRAC_PI_2;
                s.crack.x3 = 0.001;
            }),
            Some(7),
        ),
        (
            "horizontal on the bottom face (snapped to 0.5 l0)",
            Box::new(|s| s.crack.x3 = 0.0),
            Some(3),
        ),
        (
            "reaching the left face",
            Box::new(|s| s.crack.x1 = 0.001),
            Some(3),
        ),
        (
            "2 l0 long, ends between particles",
            Box::new(|s| s.crack.x1 = 0.0255),
            Some(6),
        ),
        (
            "inclined 30 degrees, 6 mm",
            Box::new(|s| {
                s.crack.angle = 30f64.to_radians();
                s.crack.length = 0.006;
            }),
            Some(15),
        ),
        (
            "inclined 135 degrees, 6 mm",
            Box::new(|s| {
                s.crack.angle = 3.0 * FRAC_PI_4;
                s.crack.length = 0.006;
            }),
            Some(17),
        ),
        (
            "probe A on the upper crack face",
            Box::new(|s| {
                s.probe.x1 = 0.025;
                s.probe.x3 = 0.038;
            }),
            Some(3),
        ),
        (
            "aperture of one particle (0.5 mm)",
            Box::new(|s| s.drive.width = 0.0005),
            Some(3),
        ),
        (
            "aperture at the corner, half off the face",
            Box::new(|s| {
                s.drive.x1 = 0.0;
                s.drive.width = 0.002;
            }),
            Some(3),
        ),
    ];
    for (name, tweak, want_pairs) in cases {
        let mut s = paper_1mm();
        tweak(&mut s);
        let mut sim = Simulation::new(&s, 0.0).unwrap_or_else(|e| panic!("{name}: {e}"));
        let faces = sim.faces().unwrap().clone();
        let lat = sim.lattice().clone();
        for p in &faces.pairs {
            let (pi, pj) = (lat.position(p.i as usize), lat.position(p.j as usize));
            assert!(
                faces.line.side(pi) >= 0.0 && faces.line.side(pj) < 0.0,
                "{name}"
            );
            assert!(p.rest <= 2f64.sqrt() * lat.l0 * (1.0 + 1e-12), "{name}");
        }
        if let Some(n) = want_pairs {
            assert_eq!(faces.pairs.len(), n, "{name}");
        }
        let st = measure_sim(&mut sim, &s, 40e-6, 0.5e-6).unwrap_or_else(|e| panic!("{name}: {e}"));
        let a = s.drive.amplitude;
        println!(
            "{name}: {} pairs, max |u| {:.2} A, max contact {:.2}, drift [{:+.2e}, {:+.2e}]",
            faces.pairs.len(),
            st.max_u / a,
            st.max_contact,
            st.drift.0,
            st.drift.1
        );
        assert!(st.max_u > 0.05 * a && st.max_u < 5.0 * a, "{name}: {st:?}");
        assert!(st.drift.0 > -2e-3 && st.drift.1 < 2e-3, "{name}: {st:?}");
    }
    // Probe on a face particle reads that particle exactly.
    let mut s = paper_1mm();
    s.probe.x3 = 0.038;
    let mut sim = Simulation::new(&s, 0.0).unwrap();
    sim.advance_to(30e-6, |_| {}).unwrap();
    let i = 38 * sim.lattice().nx + 25;
    assert!(sim.faces().unwrap().plus.contains(&(i as u32)));
    assert_eq!(sim.outputs().probe[1], sim.displacements().1[i]);
    // Refused up front.
    let mut s = paper_1mm();
    s.crack.x3 = 0.1;
    assert_refused(&s, "crack.x3", &["outside the body"]);
    let mut s = paper_1mm();
    s.drive.width = 0.0005;
    s.drive.x1 = 0.0255;
    assert_refused(&s, "drive.width", &["holds no particle"]);
    let mut s = paper_1mm();
    s.crack.length = 1.9e-3;
    assert_refused(&s, "crack.length", &["at least 2 l0"]);
    let mut s = paper_1mm();
    s.crack.x1 = 0.0;
    assert_refused(&s, "crack.x1", &["leaves the body"]);
}
