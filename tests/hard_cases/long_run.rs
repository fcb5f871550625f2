//! Long runs: the energy bounded over ten times the default stop time,
//! with stiff penalties, and in single precision.

use super::*;

/// [`measure`] over 550 us sampled every 5 us, printed as `name`.
fn long_run(name: &str, s: &Scene) -> Stats {
    let st = measure(s, 550e-6, 5e-6).unwrap();
    println!(
        "{name}: drift [{:+.3e}, {:+.3e}], max |u| {:.2} A",
        st.drift.0,
        st.drift.1,
        st.max_u / s.drive.amplitude
    );
    st
}

/// The 30-degree crack at k' = 1.1 (its staircase face particles belong to
/// several pairs).
fn inclined_stiff() -> Scene {
    let mut s = paper_1mm();
    s.crack.angle = 30f64.to_radians();
    s.crack.penalty = 1.1;
    s
}

// ---------------------------------------------------------------------------
// Long run
// ---------------------------------------------------------------------------

/// Goal: ten times the default stop time with free surfaces everywhere but
/// the held top face: no energy growth after the burst.
/// Setup: the paper's scene at l0 = 1 mm with the crack, 550 us (16,237
/// steps), energy every 5 us from 6 us on.
/// Reference: the energy at 6 us.
/// Tolerance: the penalty contact changes the energy by O(k dt^2 delta^2)
/// at each contact transition; measured here within [-1.2e-3, +0] of the
/// first value, drifting down. Asserted: within [-3e-3, +1e-4] (no growth).
#[test]
fn long_run_keeps_the_energy_bounded() {
    let st = long_run("550 us at 1 mm", &paper_1mm());
    assert!(st.drift.0 > -3e-3 && st.drift.1 < 1e-4, "{st:?}");
}

/// Goal: a penalty factor the stability check accepts keeps the energy
/// bounded over a long run while the crack claps, up to the limit of the
/// linear springs, for the horizontal and an inclined crack.
/// Setup: the paper's scene at l0 = 1 mm, Courant 0.3, k' = 1.5 (dt /
/// limit = 0.870) and k' = 1.9 (0.978), 550 us; the 30-degree crack with
/// k' = 1.1 (its staircase face particles belong to several pairs: limit
/// 1.24).
/// Reference: the energy after the burst.
/// Tolerance: the one-sided spring's transition error is cancelled by the
/// transition correction (solver::transition_correction); what remains
/// comes from grazing transitions and from particles in several pairs.
/// Without the correction k' = 1.5 grew to 2e7 times its energy and blew
/// up at 168 us. Measured with it: see the printout; asserted within 1e-2.
#[test]
fn stiff_penalty_keeps_the_energy_bounded_on_a_long_run() {
    let mut cases = Vec::new();
    for k in [1.5, 1.9] {
        let mut s = paper_1mm();
        s.crack.penalty = k;
        cases.push((format!("k' = {k}"), s));
    }
    cases.push(("30 deg, k' = 1.1".into(), inclined_stiff()));
    for (name, s) in cases {
        let st = long_run(&name, &s);
        assert!(st.drift.0 > -1e-2 && st.drift.1 < 1e-2, "{name}: {st:?}");
    }
}

/// Goal: the single-precision state (`solver.singlePrecision`) on the
/// hardest stable cases: the time step at the stability limit, the stiffest
/// penalty the check accepts, the inclined crack whose face particles
/// belong to several pairs; no instability from f32 round-off, and the
/// energy behaving as in double precision.
/// Setup: the paper's scene at l0 = 1 mm, 550 us: Courant 0.98 of the
/// limit (1.910) with k' scaled to hold k; k' = 1.9 at Courant 0.3;
/// the 30-degree crack at k' = 1.1; each in both precisions.
/// Reference: the double-precision run's energy drift after the burst.
/// Tolerance: every output finite at every sample (measure); the
/// single-precision drift no worse than the double-precision one by more
/// than 5e-3 on either side, and within 5e-2 (no growth). Which pairs
/// change sides in which step is sensitive to round-off, so the swings
/// differ while their envelope does not grow; the 5e-3 covers the spread
/// measured under perturbations at round-off level: k' = 1.9's upper
/// swing in single precision is +3.8e-4 with subnormals flushed by the
/// processor's mode, +3.4e-3 and +3.8e-3 with the kernels' flush at
/// 2^-80 and at 2^-90 (the floor), against +1.6e-3 in double precision.
/// Measured (floor 2^-90): at the Courant edge (dt 0.98 of the limit with
/// the springs, k' = 1.66) the leapfrog energy of the double-precision run
/// itself swings within [-1.5e-3, +1.3e-2] (the contact transitions near
/// the limit), single precision within [-1.5e-3, +1.2e-2]; k' = 1.9:
/// [-7.5e-4, +1.6e-3] and [-7.3e-4, +3.8e-3]; 30 degrees: [-4.5e-4,
/// +3.3e-4] and [-4.5e-4, +4.2e-4].
#[test]
fn single_precision_on_the_hard_cases() {
    let mut cases = Vec::new();
    let mut s = paper_1mm();
    let limit = 0.3 * Simulation::new(&s, 0.0).unwrap().stability_limit()
        / Simulation::new(&s, 0.0).unwrap().dt();
    s.solver.courant = 0.98 * limit * (1.0 - 1e-6);
    s.crack.penalty = 0.1 * (s.solver.courant / 0.3).powi(2);
    cases.push((format!("Courant {:.3}", s.solver.courant), s));
    let mut s = paper_1mm();
    s.crack.penalty = 1.9;
    cases.push(("k' = 1.9".into(), s));
    cases.push(("30 deg, k' = 1.1".into(), inclined_stiff()));
    for (name, s) in cases {
        let d = measure(&s, 550e-6, 5e-6).unwrap();
        let mut f32_scene = s.clone();
        f32_scene.solver.single_precision = true;
        let f = measure(&f32_scene, 550e-6, 5e-6).unwrap();
        println!(
            "{name}: drift f64 [{:+.3e}, {:+.3e}], f32 [{:+.3e}, {:+.3e}]; max |u| {:.3} / {:.3} A",
            d.drift.0,
            d.drift.1,
            f.drift.0,
            f.drift.1,
            d.max_u / s.drive.amplitude,
            f.max_u / s.drive.amplitude
        );
        assert!(f.drift.0 > -5e-2 && f.drift.1 < 5e-2, "{name}: {f:?}");
        assert!(
            f.drift.0 > d.drift.0 - 5e-3 && f.drift.1 < d.drift.1 + 5e-3,
            "{name}: f32 {:?} against f64 {:?}",
            f.drift,
            d.drift
        );
    }
}
