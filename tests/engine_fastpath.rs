//! The fast paths against the plain implementation of eq. (1)-(10).

mod engine_common;

use engine_common::{bits, run_with_a_detour};
use mpscrack::engine::scene::{Formulation, GeometricForm};
use mpscrack::engine::{Scene, Simulation};

/// A small scene with free surfaces, a crack near the driven top face and
/// contact that engages within the run.
fn scene(threads: u32) -> Scene {
    let mut s = Scene::small_box().at_courant_0_3();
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
    let scale = max_abs(&ru3);
    assert!(scale > 1e-9);
    let d1: Vec<f64> = fu1.iter().zip(ru1.iter()).map(|(a, b)| a - b).collect();
    let d3: Vec<f64> = fu3.iter().zip(ru3.iter()).map(|(a, b)| a - b).collect();
    let err = max_abs(&d1).max(max_abs(&d3)) / scale;
    println!("{form:?} sweep vs reference after 600 steps: {err:.3e} of max |u3|");
    assert!(err < 1e-10, "{err}");
}

/// Goal: results do not depend on the thread count (no unordered sums).
/// Setup: the scene above, both formulations, both forms, 300 steps.
/// Reference: one thread. Tolerance: bit-identical.
#[test]
fn results_are_bit_identical_for_any_thread_count() {
    for formulation in [Formulation::Paper, Formulation::Exact] {
        for form in [GeometricForm::Linearised, GeometricForm::Current] {
            thread_invariance(formulation, form);
        }
    }
}

fn thread_invariance(formulation: Formulation, form: GeometricForm) {
    let run = |threads| {
        let mut s = scene(threads);
        s.solver.formulation = formulation;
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
            "{formulation:?} {form:?}: {t} threads differ"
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

/// Run the test scene `steps` steps with `setup` applied to the new
/// simulation; the final displacements, velocities and outputs.
fn final_state(
    form: GeometricForm,
    threads: u32,
    steps: usize,
    setup: impl Fn(&mut Simulation),
) -> State {
    let mut s = scene(threads);
    s.solver.geometry = form;
    state_after(&s, steps, setup)
}

/// Displacements, velocities and outputs.
type State = (
    Vec<f64>,
    Vec<f64>,
    Vec<f64>,
    Vec<f64>,
    mpscrack::engine::Outputs,
);

/// The state after `steps` steps of scene `s`.
fn state_after(s: &Scene, steps: usize, setup: impl Fn(&mut Simulation)) -> State {
    let mut sim = Simulation::new(s, 0.0).unwrap();
    setup(&mut sim);
    for _ in 0..steps {
        sim.step();
    }
    let (u1, u3) = sim.displacements();
    let (v1, v3) = sim.velocities();
    (
        u1.to_vec(),
        u3.to_vec(),
        v1.to_vec(),
        v3.to_vec(),
        sim.outputs(),
    )
}

fn same_bits(a: &State, b: &State) -> bool {
    bits(&a.0) == bits(&b.0)
        && bits(&a.1) == bits(&b.1)
        && bits(&a.2) == bits(&b.2)
        && bits(&a.3) == bits(&b.3)
        && a.4 == b.4
}

/// Goal: the fused sweep (pass 1 two rows ahead of pass 2 in a ring of
/// rows, the irregular particles with their row) computes exactly what the
/// separate passes compute.
/// Setup: the scene above (faces, crack, contact that engages), 600 steps
/// each way, one and two threads, both geometric forms.
/// Reference: the separate passes (`set_fused(false)`). Tolerance:
/// bit-identical displacements, velocities and outputs.
#[test]
fn fused_sweep_is_bit_identical_to_the_separate_passes() {
    for form in [GeometricForm::Linearised, GeometricForm::Current] {
        let sep = final_state(form, 1, 600, |s| assert!(!s.set_fused(false)));
        for threads in [1, 2] {
            let fused = final_state(form, threads, 600, |s| assert!(s.set_fused(true)));
            assert!(same_bits(&sep, &fused), "{form:?}, {threads} threads");
        }
    }
}

/// Goal: the AVX2 / AVX-512 code of the runtime dispatch gives the same
/// results as the portable baseline (no fused multiply-adds, the same
/// operations in the same order).
/// Setup: the scene above, both formulations, both forms, 300 steps at
/// each level the processor has.
/// Reference: the baseline level. Tolerance: bit-identical.
#[test]
fn every_simd_level_gives_the_same_bits() {
    use mpscrack::simd::{detected, set_max_level, Level};
    for formulation in [Formulation::Paper, Formulation::Exact] {
        for form in [GeometricForm::Linearised, GeometricForm::Current] {
            let mut s = scene(2);
            s.solver.formulation = formulation;
            s.solver.geometry = form;
            set_max_level(Level::Baseline);
            let base = state_after(&s, 300, |_| {});
            for level in [Level::Avx2, Level::Avx512] {
                if level > detected() {
                    continue;
                }
                set_max_level(level);
                let other = state_after(&s, 300, |_| {});
                assert!(
                    same_bits(&base, &other),
                    "{formulation:?} {form:?} at {level:?}"
                );
            }
            set_max_level(Level::Avx512);
        }
    }
}

/// Goal: skipping the rows at rest (whose neighbourhood is exactly +0)
/// changes nothing, while the wave has not yet reached most of the body.
/// Setup: the scene above, both forms, one and three threads: 8 steps
/// (33 of the 49 rows reached, exactly +0 beyond), 40 steps (the numerical
/// precursor everywhere) and 600 steps (the burst claps the crack),
/// also after a state restore (the rows are then re-derived).
/// Reference: the full update (`set_skip_at_rest(false)`). Tolerance:
/// bit-identical displacements, velocities and outputs.
#[test]
fn skipping_the_rows_at_rest_is_bit_identical_to_the_full_update() {
    for form in [GeometricForm::Linearised, GeometricForm::Current] {
        for steps in [8, 40, 600] {
            let full = final_state(form, 1, steps, |s| s.set_skip_at_rest(false));
            for threads in [1, 3] {
                let skip = final_state(form, threads, steps, |s| s.set_skip_at_rest(true));
                assert!(
                    same_bits(&full, &skip),
                    "{form:?}, {steps} steps, {threads} threads"
                );
            }
        }
    }
    // Through a save and restore halfway.
    let mut s = scene(2);
    s.solver.geometry = GeometricForm::Linearised;
    let mut a = Simulation::new(&s, 0.0).unwrap();
    let mut b = Simulation::new(&s, 0.0).unwrap();
    b.set_skip_at_rest(false);
    run_with_a_detour(&mut a, &mut b);
    assert_eq!(bits(&a.displacements().1), bits(&b.displacements().1));
    assert_eq!(bits(&a.velocities().0), bits(&b.velocities().0));
}

/// Goal: formulation 2's sweep is bit-identical for any thread count too.
/// Setup: the scene above with `solver.formulation = 2`, 300 steps.
/// Reference: one thread. Tolerance: bit-identical.
#[test]
fn formulation_2_is_bit_identical_for_any_thread_count() {
    let run = |threads| {
        let mut s = scene(threads);
        s.solver.formulation = mpscrack::engine::scene::Formulation::Exact;
        let mut sim = Simulation::new(&s, 0.0).unwrap();
        for _ in 0..300 {
            sim.step();
        }
        let (u1, u3) = sim.displacements();
        (bits(&u1), bits(&u3), sim.outputs())
    };
    let one = run(1);
    for t in [2, 3] {
        assert!(one == run(t), "{t} threads differ");
    }
}

/// Goal: `solver.flushSubnormals` is the engine's flush switch: it stores
/// every velocity and displacement below the floor (2^-960 = 1.0e-289) as
/// +0, in the kernels' arithmetic (so no value below the floor survives a
/// step, which the processor's flush-to-zero mode, flushing below
/// 2.2e-308 only, did not give), changes the fields only at that scale,
/// and gives the same bits on any thread count and SIMD level.
/// Setup: the scene above made 40 mm tall (crack 3 mm below the top),
/// linearised, the three formulations (formulation 3 at a drive of
/// 1e-180 m), 300 steps: the numerical precursor ahead of the wave passes
/// through the subnormal range (the IEEE run is checked to hold subnormal
/// values at some step).
/// Reference: the IEEE run; the run switched by
/// `Simulation::set_flush_subnormals(true)`; the parameter's run on 3
/// threads at the baseline level. Tolerance: bit-identical to the
/// switched run at every step and to the 3-thread baseline run at the
/// end; no non-zero magnitude below the floor at any step; different
/// from the IEEE run at some step, and no displacement or velocity ever
/// further from it than 1e-260 (measured 6e-282, 1e-280 and 2e-276 for the
/// three; velocities in m/s are some 1e8 times the displacements).
#[test]
fn flush_subnormals_parameter_switches_the_flush() {
    for formulation in [
        Formulation::Paper,
        Formulation::Exact,
        Formulation::HighOrder,
    ] {
        flush_case(formulation);
    }
}

/// The test above for one formulation.
fn flush_case(formulation: Formulation) {
    use mpscrack::engine::stencil::Real;
    use mpscrack::simd::{set_max_level, Level};
    let mut s = scene(1);
    s.solver.formulation = formulation;
    s.geometry.height = 0.04;
    s.crack.x3 = 0.037;
    s.probe2.x3 = 0.02;
    if formulation == Formulation::HighOrder {
        // Its wider operator fills this small lattice within 30 steps,
        // the precursor then no smaller than about 1e-120 of the drive:
        // a drive of 1e-180 m takes it through the subnormal range (the
        // linearised equations scale with the drive).
        s.drive.amplitude *= 1e-171;
    }
    let mut flushed_scene = s.clone();
    flushed_scene
        .set(
            "solver.flushSubnormals",
            mpscrack::engine::scene::Value::Boolean(true),
        )
        .unwrap();
    let mut ieee = Simulation::new(&s, 0.0).unwrap();
    let mut switched = Simulation::new(&s, 0.0).unwrap();
    switched.set_flush_subnormals(true);
    let mut by_parameter = Simulation::new(&flushed_scene, 0.0).unwrap();
    let fields = |sim: &Simulation| {
        let (u1, u3) = sim.displacements();
        let (v1, v3) = sim.velocities();
        [u1, u3, v1, v3]
            .iter()
            .flat_map(|f| f.iter().copied())
            .collect::<Vec<f64>>()
    };
    let bits = |sim: &Simulation| {
        fields(sim)
            .iter()
            .map(|x| x.to_bits())
            .collect::<Vec<u64>>()
    };
    let (mut saw_subnormal, mut differed, mut worst) = (false, 0, 0.0f64);
    for _ in 0..300 {
        ieee.step();
        switched.step();
        by_parameter.step();
        saw_subnormal |= fields(&ieee).iter().any(|x| x.is_subnormal());
        let p = bits(&by_parameter);
        assert!(p == bits(&switched), "the parameter is the switch");
        let below = fields(&by_parameter)
            .into_iter()
            .find(|x| *x != 0.0 && x.abs() < f64::FLOOR);
        assert!(
            below.is_none(),
            "{formulation:?}: {below:?} kept below the floor"
        );
        differed += (p != bits(&ieee)) as usize;
        let (a, b) = (fields(&ieee), fields(&by_parameter));
        worst = a
            .iter()
            .zip(&b)
            .map(|(x, y)| (x - y).abs())
            .fold(worst, f64::max);
    }
    assert!(
        saw_subnormal,
        "{formulation:?}: the IEEE run holds subnormal values"
    );
    println!(
        "{formulation:?}: flushed state differs from IEEE in {differed} of 300 steps, by at most {worst:e}"
    );
    assert!(differed > 0, "{formulation:?}: flushing changed nothing");
    assert!(worst < 1e-260, "{formulation:?}: {worst:e}");
    // Three threads at the baseline level: the same bits.
    flushed_scene.solver.threads = 3;
    set_max_level(Level::Baseline);
    let mut other = Simulation::new(&flushed_scene, 0.0).unwrap();
    for _ in 0..300 {
        other.step();
    }
    set_max_level(Level::Avx512);
    assert!(
        bits(&other) == bits(&by_parameter),
        "{formulation:?}: threads or level"
    );
}

/// Goal: the simulation steps on the threads asked for and says how they
/// were chosen (the FMU logs it); 0 is every core.
/// Setup: the small box (2,401 particles) with 0, 1 and 2 threads.
#[test]
fn threads_as_asked_and_logged() {
    let cores = std::thread::available_parallelism().map_or(1, |n| n.get());
    let auto = Simulation::new(&scene(0), 0.0).unwrap();
    assert_eq!(auto.threads(), cores);
    assert!(
        auto.threads_note().contains("every core"),
        "{}",
        auto.threads_note()
    );
    for t in [1, 2] {
        let sim = Simulation::new(&scene(t), 0.0).unwrap();
        assert_eq!(sim.threads(), t as usize);
        assert_eq!(sim.threads_note(), format!("solver.threads = {t}"));
    }
}
