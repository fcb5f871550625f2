//! The fast paths against the plain implementation of eq. (1)-(10).

use mpscrack::engine::scene::GeometricForm;
use mpscrack::engine::{Scene, Simulation};

/// A small scene with free surfaces, a crack near the driven top face and
/// contact that engages within the run.
fn scene(threads: u32) -> Scene {
    let mut s = Scene::paper();
    s.geometry.width = 0.012;
    s.geometry.height = 0.012;
    s.mesh.spacing = 0.25e-3;
    s.crack.x1 = 0.006;
    s.crack.x3 = 0.009;
    s.crack.length = 0.004;
    s.drive.x1 = 0.006;
    s.drive.width = 0.008;
    s.probe.x1 = 0.006;
    s.probe.x3 = 0.0;
    s.probe2.x1 = 0.006;
    s.probe2.x3 = 0.006;
    s.solver.threads = threads;
    s
}

fn max_abs(f: &[f64]) -> f64 {
    f.iter().fold(0.0, |a, b| a.max(b.abs()))
}

/// Goal: the fixed-stencil sweep with its fused update (linearised form)
/// computes what the per-interaction lists compute.
/// Setup: 600 steps (the burst reaches and claps the crack) of the scene
/// above, one simulation by `step`, one by `step_reference`.
/// Reference: `step_reference`, eq. (1)-(10) over every particle's
/// interaction list. Tolerance: 1e-10 of the field's maximum (the sums are
/// ordered differently; measured about 1e-14).
#[test]
fn stencil_path_matches_the_reference() {
    compare_with_reference(GeometricForm::Linearised);
}

/// As above for the current-configuration form, whose sweeps compute the
/// weights and directions of eq. (1)-(3) from r = r0 + u on the fly.
/// Tolerance: the same (measured about 1e-14).
#[test]
fn current_configuration_sweep_matches_the_reference() {
    compare_with_reference(GeometricForm::Current);
}

fn compare_with_reference(form: GeometricForm) {
    let mut s = scene(1);
    s.solver.geometry = form;
    let mut fast = Simulation::new(&s, 0.0).unwrap();
    let mut refr = Simulation::new(&s, 0.0).unwrap();
    let mut closed = 0.0f64;
    for _ in 0..600 {
        fast.step();
        refr.step_reference();
        closed = closed.max(fast.outputs().contact_ratio);
    }
    assert!(closed > 0.0, "contact never engaged");
    let (fu1, fu3) = fast.displacements();
    let (ru1, ru3) = refr.displacements();
    let scale = max_abs(ru3);
    assert!(scale > 1e-9);
    let d1: Vec<f64> = fu1.iter().zip(ru1).map(|(a, b)| a - b).collect();
    let d3: Vec<f64> = fu3.iter().zip(ru3).map(|(a, b)| a - b).collect();
    let err = max_abs(&d1).max(max_abs(&d3)) / scale;
    println!("{form:?} sweep vs reference after 600 steps: {err:.3e} of max |u3|");
    assert!(err < 1e-10, "{err}");
}

/// Goal: results do not depend on the thread count (no unordered sums).
/// Reference: one thread. Tolerance: bit-identical.
#[test]
fn results_are_bit_identical_for_any_thread_count() {
    for form in [GeometricForm::Linearised, GeometricForm::Current] {
        thread_invariance(form);
    }
}

fn thread_invariance(form: GeometricForm) {
    let run = |threads| {
        let mut s = scene(threads);
        s.solver.geometry = form;
        let mut sim = Simulation::new(&s, 0.0).unwrap();
        for _ in 0..300 {
            sim.step();
        }
        let (u1, u3) = sim.displacements();
        (u1.to_vec(), u3.to_vec(), sim.outputs())
    };
    let one = run(1);
    for t in [2, 3, 5] {
        let other = run(t);
        assert!(
            one.0 == other.0 && one.1 == other.1 && one.2 == other.2,
            "{t} threads differ"
        );
    }
}

/// Goal: the computed stability limit is the real one, and a blow-up past
/// it is caught and reported, not returned as NaN.
/// Setup: the paper's scene at l0 = 1 mm (crack and contact included),
/// stepped 4,000 times without the initialization check at 0.99 and 1.02
/// times the limit the engine computed. Near the limit (Courant ~1.95) the
/// elastic operator sets it; the contact springs, k = k' m / dt^2, are the
/// softer part there.
/// Reference: the computed limit. Tolerance: the run at 0.99 stays bounded;
/// the run at 1.02 fails with a blow-up error within the 4,000 steps.
#[test]
fn the_computed_stability_limit_separates_stable_from_unstable() {
    let mut s = Scene::paper();
    s.mesh.spacing = 1e-3;
    s.solver.threads = 1;
    s.solver.courant = 1.5;
    let probe = Simulation::new(&s, 0.0).unwrap();
    let limit_courant = s.solver.courant * probe.stability_limit() / probe.dt();
    let run = |factor: f64| {
        let mut t = s.clone();
        t.solver.courant = limit_courant * factor;
        let mut sim = Simulation::new_without_stability_check(&t, 0.0).unwrap();
        let stop = 4000.0 * sim.dt();
        sim.advance_to(stop, |_| {})
    };
    assert!(Simulation::new(
        &{
            let mut t = s.clone();
            t.solver.courant = limit_courant * 1.001;
            t
        },
        0.0
    )
    .is_err());
    assert!(run(0.99).is_ok());
    match run(1.02) {
        Err(mpscrack::engine::EngineError::BlowUp { step, .. }) => assert!(step <= 4000),
        other => panic!("expected a blow-up, got {other:?}"),
    }
}
