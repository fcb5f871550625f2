//! The stability limits: the Courant number of each geometric form, the
//! penalty factor (refused beyond its limit, and the harmonic levels
//! below it), and the blow-up that happens when the check is bypassed.

use super::*;
use mpscrack::engine::scene::GeometricForm;

// ---------------------------------------------------------------------------
// Courant sweep
// ---------------------------------------------------------------------------

/// Goal: the computed stability limit, as a Courant number, for each
/// geometric form on the paper's scene with the crack; the default 0.3 sits
/// below it with a stated margin; just above the limit Simulation::new
/// refuses, naming solver.courant.
/// Setup: the paper's scene at l0 = 1 mm, both forms. The limit is computed
/// on the linearised operator (contact springs engaged at k' m / dt^2) for
/// both forms. With the crack it depends on dt: at Courant 0.3 the springs
/// set it, from ~0.6 on the elastic operator does.
/// Reference: the interior symbol's maximum, Courant 1.9491 (docs/method.md);
/// the contact springs alone give dt / limit >= sqrt(k' / 2) = 0.2236 at any
/// dt (k' lambda_max(K_c) = 2 k' for face-to-face pairs).
/// Tolerance: measured at Courant 0.3: dt / limit = 0.2408 (the limit is
/// 4.15 times the step, Courant 1.2459); asserted within (0.2236, 0.26).
/// At Courant 1.5 the limit is Courant 1.9491 to 1e-3; the refusal sits at
/// 0.98 of it (the 2 % margin) to 1e-6 relative.
#[test]
fn courant_limit_of_each_geometric_form() {
    let mut limits = Vec::new();
    for form in [GeometricForm::Linearised, GeometricForm::Current] {
        let mut s = paper_1mm();
        s.solver.geometry = form;
        let sim = Simulation::new(&s, 0.0).unwrap();
        let ratio = sim.dt() / sim.stability_limit();
        println!(
            "{form:?}: at Courant 0.3 dt / limit = {ratio:.4} (limit as a Courant number {:.4})",
            0.3 / ratio
        );
        assert!(ratio > (0.1f64 / 2.0).sqrt() && ratio < 0.26, "{ratio}");
        s.solver.courant = 1.5;
        let sim = Simulation::new(&s, 0.0).unwrap();
        let limit = 1.5 * sim.stability_limit() / sim.dt();
        println!("{form:?}: at Courant 1.5 the limit is Courant {limit:.5}");
        assert!((limit - 1.9491).abs() < 1e-3, "{limit}");
        limits.push(limit);
        let edge = limit * 0.98;
        s.solver.courant = edge * (1.0 - 1e-6);
        assert!(Simulation::new(&s, 0.0).is_ok(), "{}", s.solver.courant);
        s.solver.courant = edge * (1.0 + 1e-6);
        let text = assert_refused(
            &s,
            "solver.courant",
            &["above the stability limit", "allowed range (0, "],
        );
        println!("{form:?}: just above: {text}");
    }
    assert_eq!(limits[0].to_bits(), limits[1].to_bits());
}

// ---------------------------------------------------------------------------
// Penalty factor
// ---------------------------------------------------------------------------

/// Goal: the penalty factor k' (crack.penalty) from 0.01 up to the
/// symplectic-Euler limit of the contact spring; beyond it the scene is
/// refused.
/// Setup: the paper's scene at l0 = 1 mm, Courant 0.3.
/// Reference: a face-to-face pair is a spring between two particles of
/// mass m: dt^2 k / (m / 2) = 2 k' < 4 (1 - 0.02)^2, k' < 1.9208; with
/// the elastic operator added the combined limit is lower.
/// Tolerance: measured (bisection): the largest accepted k' is 1.90637; in
/// (1.90637, 1.9208) the error names solver.courant (a smaller time step
/// shrinks the elastic part), from 1.9208 on crack.penalty. Asserted at
/// 1.90 (accepted), 1.91 (solver.courant) and 1.93 (crack.penalty).
#[test]
fn penalty_limit_is_refused_naming_the_field() {
    let mut s = paper_1mm();
    s.crack.penalty = 1.90;
    assert!(Simulation::new(&s, 0.0).is_ok());
    s.crack.penalty = 1.91;
    let text = assert_refused(&s, "solver.courant", &["allowed range (0, "]);
    println!("k' = 1.91: {text}");
    s.crack.penalty = 1.93;
    let text = assert_refused(
        &s,
        "crack.penalty",
        &["unstable at every time step", "allowed range [0, 1.9208)"],
    );
    println!("k' = 1.93: {text}");
}

/// Goal: penalty factors from 0.01 to 1.0 run stably with finite harmonic
/// levels, and how the 2nd-harmonic level depends on k'. (Stiffer ones,
/// up to the limit 1.9 the stability check accepts, blow up on the paper's
/// scene at 0.25 mm after ~36 us: see
/// stiff_penalty_keeps_the_energy_bounded_on_a_long_run.)
/// Setup: [`scaled_harmonic_scene`] (l0 = 1 mm, 0.25 MHz, 8 mm crack),
/// second probe 20 mm below the crack, gated one period before the bottom
/// echo (41.6 us); the same scene without the crack.
/// Reference: the no-crack run. Tolerance, from the measured levels (2nd
/// harmonic at the gated probe, dB re 1st): no crack -24.4; with the crack
/// -10.5 (k' 0.01), -11.7 (0.03), -12.9 (0.1), -13.1 (0.3), -13.1 (1.0).
/// Asserted: each run finite and stable; the crack lifts the 2nd harmonic
/// by more than 8 dB (measured >= 11.3); a soft contact gives more
/// harmonic: the level falls from k' = 0.01 to 0.1 by more than 1.5 dB
/// (measured 2.4) and stays within 1.5 dB from 0.1 to 1.0 (measured 0.3):
/// monotonic in the soft range, flat once the contact is much stiffer
/// than the bulk (k' >~ 0.1: k / (C33 l0) ~ 90 k').
#[test]
fn harmonic_levels_against_the_penalty_factor() {
    let base = scaled_harmonic_scene();
    let c33 = (base.material.C33 / base.material.density).sqrt();
    let f0 = base.drive.frequency;
    let gate = Gate::before_bottom_echo(base.geometry.height, base.probe2.x3, c33, f0).unwrap();
    let mut none = base.clone();
    none.crack.enabled = false;
    let (h0, _) = harmonics_of(&none, gate);
    println!("no crack: 2nd {:.2} dB, 3rd {:.2} dB", h0.h2_db, h0.h3_db);
    let ks = [0.01, 0.03, 0.1, 0.3, 1.0];
    let mut h2 = Vec::new();
    for k in ks {
        let mut s = base.clone();
        s.crack.penalty = k;
        let (h, ha) = harmonics_of(&s, gate);
        println!(
            "k' = {k}: probe2 (gated) 2nd {:.2} dB, 3rd {:.2} dB; probe A (whole record) 2nd {:.2} dB, 3rd {:.2} dB",
            h.h2_db, h.h3_db, ha.h2_db, ha.h3_db
        );
        for x in [h.h2_db, h.h3_db, ha.h2_db, ha.h3_db] {
            assert!(x.is_finite(), "k' = {k}: {h:?} {ha:?}");
        }
        assert!(h.h2_db - h0.h2_db > 8.0, "k' = {k}: {h:?} vs {h0:?}");
        h2.push(h.h2_db);
    }
    assert!(h2[0] - h2[2] > 1.5, "{h2:?}");
    assert!(h2[0] > h2[1] && h2[1] > h2[2], "{h2:?}");
    let stiff = &h2[2..];
    let spread = stiff.iter().fold(f64::NEG_INFINITY, |a, &b| a.max(b))
        - stiff.iter().fold(f64::INFINITY, |a, &b| a.min(b));
    assert!(spread < 1.5, "{h2:?}");
}

// ---------------------------------------------------------------------------
// Blow-ups that do happen
// ---------------------------------------------------------------------------

/// Goal: a contact-driven blow-up is caught within a few steps and reported
/// as EngineError::BlowUp, never returned as NaN.
/// Setup: the paper's scene at l0 = 1 mm with a 30-degree crack, k' = 2
/// and Courant 1.0: Simulation::new refuses it naming crack.penalty (a
/// staircase face particle belongs to several pairs, so the springs' limit
/// is k' < 1.24 there); built with new_without_stability_check and stepped
/// one step at a time. (At Courant 0.3 the same k' = 2 no longer blows up
/// within 4000 steps since the contact is energy consistent: the springs
/// above their limit are never all engaged together.)
/// Reference: the first step at which the guard's conditions hold (a
/// particle velocity above 0.25 c_max or a displacement above l0).
/// Tolerance: the error comes at the latest at the first blow-up check
/// (every 32 steps) after |u| passes l0, before any value is non-finite.
/// Measured: the guard's conditions first hold at step 547, |u| passes l0
/// at step 579 (growth of ~2 % per step); reported at step 608 (the
/// velocity check).
#[test]
fn contact_driven_blow_up_is_reported() {
    let mut s = paper_1mm();
    s.crack.angle = 30f64.to_radians();
    s.crack.penalty = 2.0;
    s.solver.courant = 1.0;
    assert_refused(&s, "crack.penalty", &["allowed range [0, 1.23"]);
    // Step by step without checks: where the guard's conditions first hold
    // (either) and where the displacement passes l0.
    let mut sim = Simulation::new_without_stability_check(&s, 0.0).unwrap();
    let (vmax, umax) = (0.25 * s.c_max(), s.mesh.spacing);
    let largest = |f: &[f64]| f.iter().fold(0.0f64, |a, b| a.max(b.abs()));
    let mut first = None;
    let beyond_l0 = loop {
        sim.step();
        let (u1, u3) = sim.displacements();
        let u = largest(&u1).max(largest(&u3));
        let (v1, v3) = sim.velocities();
        let v = largest(&v1).max(largest(&v3));
        assert!(
            u.is_finite() && v.is_finite(),
            "non-finite before step {}",
            sim.steps()
        );
        if first.is_none() && (u > umax || v > vmax) {
            first = Some(sim.steps());
        }
        if u > umax {
            break sim.steps();
        }
        assert!(sim.steps() < 4000, "no blow-up in 4000 steps");
    };
    let first = first.unwrap();
    // The same run through advance_to, which checks every 32 steps: the
    // displacement alone is caught at the first check after it passes l0
    // (the velocity of the growing mode oscillates, so it may or may not be
    // caught earlier).
    let mut sim = Simulation::new_without_stability_check(&s, 0.0).unwrap();
    let err = sim.advance_to(4000.0 * sim.dt(), |_| {}).unwrap_err();
    match err {
        EngineError::BlowUp { step, message, .. } => {
            println!(
                "guard first crossed at step {first}, |u| > l0 at {beyond_l0}, reported at step {step}: {message}"
            );
            assert!(
                step >= first && step <= beyond_l0.next_multiple_of(32),
                "{step} vs {first}, {beyond_l0}"
            );
            assert!(message.contains("exceeds"), "{message}");
        }
        other => panic!("expected a blow-up, got {other:?}"),
    }
}
