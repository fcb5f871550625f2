//! The single-precision state (`solver.singlePrecision`) against the
//! double-precision one, and its own invariants (thread count, SIMD level,
//! rows at rest, save and restore), for both formulations that sweep in
//! single precision: 1 (the paper's) and 3 (the high-order operator).

mod engine_common;

use engine_common::{bits, run_with_a_detour};
use mpscrack::engine::scene::{Formulation, GeometricForm};
use mpscrack::engine::{Outputs, Scene, Simulation};

/// The small scene of tests/engine_fastpath.rs (at the default time step):
/// free surfaces, a crack near the driven top face, contact that engages
/// within the run.
fn scene(form: Formulation, threads: u32, single: bool) -> Scene {
    let mut s = Scene::small_box();
    s.solver.formulation = form;
    s.solver.threads = threads;
    s.solver.single_precision = single;
    s
}

/// The formulations with a single-precision sweep.
const FORMS: [Formulation; 2] = [Formulation::Paper, Formulation::HighOrder];

/// The probe outputs of every step.
fn trace(
    s: &Scene,
    steps: usize,
    setup: impl FnOnce(&mut Simulation),
) -> (Simulation, Vec<Outputs>) {
    let mut sim = Simulation::new(s, 0.0).unwrap();
    setup(&mut sim);
    let mut out = Vec::with_capacity(steps);
    for _ in 0..steps {
        sim.step();
        out.push(sim.outputs());
    }
    (sim, out)
}

fn probes(o: &Outputs) -> [f64; 4] {
    [o.probe[0], o.probe[1], o.probe2[0], o.probe2[1]]
}

/// Goal: the single-precision state follows the double-precision one to
/// round-off of f32 (unit round-off 6e-8), far below the discretisation
/// error (percent-level phase errors at these spacings, docs/accuracy.md).
/// Setup: the scene above, 1,200 steps (the burst passes the crack, which
/// claps, and reaches the bottom probe), both precisions (single precision
/// with its subnormals flushed to zero, as it always runs).
/// Reference: double precision. Tolerance: every probe sample within 1e-4
/// of the largest probe amplitude, the crack opening within 1e-3 of its
/// largest value, the contact ratio within 0.05 (a pair at the contact
/// threshold may switch a step earlier or later); measured 2.4e-6, 2.4e-6
/// and 0 (formulation 1), 8.2e-6, 1.5e-5 and 0 (formulation 3, whose
/// single-precision rows act on differences of displacements: with plain
/// sums its probe error was 1.3e-4 and its contact ratio 0.12 off).
#[test]
fn single_precision_follows_double_precision() {
    for form in FORMS {
        follows_double_precision(form);
    }
}

fn follows_double_precision(form: Formulation) {
    let (_, d) = trace(&scene(form, 1, false), 1200, |_| {});
    let (sim, f) = trace(&scene(form, 1, true), 1200, |_| {});
    assert!(sim.single_precision());
    // Single precision flushes f32's subnormals (below 1.2e-38) always.
    assert!(sim.flush_subnormals());
    let peak = d
        .iter()
        .flat_map(probes)
        .fold(0.0f64, |m, x| m.max(x.abs()));
    let open = d.iter().fold(0.0f64, |m, o| m.max(o.opening.abs()));
    assert!(peak > 1e-10 && open > 1e-12, "the wave did not arrive");
    assert!(d.iter().any(|o| o.contact_ratio > 0.0), "no contact");
    let (mut ep, mut eo, mut ec) = (0.0f64, 0.0f64, 0.0f64);
    for (a, b) in d.iter().zip(&f) {
        for (x, y) in probes(a).iter().zip(probes(b)) {
            ep = ep.max((x - y).abs());
        }
        eo = eo.max((a.opening - b.opening).abs());
        ec = ec.max((a.contact_ratio - b.contact_ratio).abs());
    }
    println!(
        "{form:?}: probe error {:.2e} of the peak, opening {:.2e} of its peak, contact ratio {ec}",
        ep / peak,
        eo / open
    );
    assert!(
        ep / peak < 1e-4,
        "{form:?}: probe error {:.3e} of the peak",
        ep / peak
    );
    assert!(
        eo / open < 1e-3,
        "{form:?}: opening error {:.3e}",
        eo / open
    );
    assert!(ec <= 0.05, "{form:?}: contact ratio error {ec}");
}

/// Goal: in single precision too the results do not depend on the thread
/// count, the SIMD level or the skipping of rows at rest.
/// Setup: the scene above, 600 steps; 1 thread at the baseline level with
/// every row computed, against 2 and 3 threads at each level the
/// processor has with rows at rest skipped.
/// Reference: the first. Tolerance: bit-identical displacements,
/// velocities and outputs.
#[test]
fn single_precision_is_bit_identical_for_threads_levels_and_skipping() {
    use mpscrack::simd::{detected, set_max_level, Level};
    let state = |sim: &Simulation| {
        let ((u1, u3), (v1, v3)) = (sim.displacements(), sim.velocities());
        (bits(&u1), bits(&u3), bits(&v1), bits(&v3), sim.outputs())
    };
    for form in FORMS {
        set_max_level(Level::Baseline);
        let (sim, _) = trace(&scene(form, 1, true), 600, |s| s.set_skip_at_rest(false));
        let base = state(&sim);
        for level in [Level::Baseline, Level::Avx2, Level::Avx512] {
            if level > detected() {
                continue;
            }
            set_max_level(level);
            for threads in [2, 3] {
                let (sim, _) = trace(&scene(form, threads, true), 600, |_| {});
                assert!(
                    state(&sim) == base,
                    "{form:?}: {threads} threads at {level:?}"
                );
            }
        }
        set_max_level(Level::Avx512);
    }
}

/// Goal: the reference step (per-interaction lists, f64) may be mixed into
/// a single-precision run: it steps the single-precision state, computed
/// in f64 and rounded back.
/// Setup: the scene above, 600 steps, every seventh by `step_reference`.
/// Reference: the double-precision run. Tolerance: the probes within 1e-4
/// of the largest probe amplitude (as the test above).
#[test]
fn reference_steps_in_a_single_precision_run() {
    for form in FORMS {
        reference_steps_in(form);
    }
}

fn reference_steps_in(form: Formulation) {
    let (_, d) = trace(&scene(form, 1, false), 600, |_| {});
    let mut sim = Simulation::new(&scene(form, 1, true), 0.0).unwrap();
    let mut f = Vec::new();
    for k in 0..600 {
        if k % 7 == 6 {
            sim.step_reference();
        } else {
            sim.step();
        }
        f.push(sim.outputs());
    }
    let peak = d
        .iter()
        .flat_map(probes)
        .fold(0.0f64, |m, x| m.max(x.abs()));
    let err = d
        .iter()
        .zip(&f)
        .flat_map(|(a, b)| {
            probes(a)
                .into_iter()
                .zip(probes(b))
                .map(|(x, y)| (x - y).abs())
        })
        .fold(0.0f64, f64::max);
    println!(
        "{form:?}: mixed steps: probe error {:.2e} of the peak",
        err / peak
    );
    assert!(peak > 1e-10);
    assert!(err < 1e-4 * peak, "{form:?}: {:.3e}", err / peak);
}

/// Goal: a saved single-precision state restores exactly (f32 values are
/// exact in the saved f64 arrays).
/// Setup: 100 steps, save, 50 steps, restore, 200 steps; against 300
/// steps straight.
/// Reference: the straight run. Tolerance: bit-identical.
#[test]
fn single_precision_state_restores_exactly() {
    for form in FORMS {
        restores_exactly(form);
    }
}

fn restores_exactly(form: Formulation) {
    let s = scene(form, 2, true);
    let mut a = Simulation::new(&s, 0.0).unwrap();
    let mut b = Simulation::new(&s, 0.0).unwrap();
    run_with_a_detour(&mut a, &mut b);
    assert_eq!(bits(&a.displacements().0), bits(&b.displacements().0));
    assert_eq!(bits(&a.velocities().1), bits(&b.velocities().1));
    assert_eq!(a.outputs(), b.outputs());
    assert_eq!(a.state(), b.state());
}

/// Goal: the energy of the single-precision run stays what the double
/// run's is, to f32 round-off (the scheme conserves it exactly in exact
/// arithmetic while no contact pair changes sides).
/// Setup: the scene above without the crack, 800 steps (the burst is
/// over at about 400).
/// Reference: the double-precision energy at the same step. Tolerance:
/// 1e-4 relative; measured 3.6e-8 (formulation 1), 1.4e-7 (formulation 3).
#[test]
fn single_precision_energy_follows_double_precision() {
    for form in FORMS {
        energy_follows(form);
    }
}

fn energy_follows(form: Formulation) {
    let energy = |single| {
        let mut s = scene(form, 1, single);
        s.crack.enabled = false;
        let mut sim = Simulation::new(&s, 0.0).unwrap();
        for _ in 0..800 {
            sim.step();
        }
        sim.energy().total()
    };
    let (d, f) = (energy(false), energy(true));
    println!(
        "{form:?}: energy {d:.6e} J/m double, {f:.6e} single, relative {:.2e}",
        (f - d).abs() / d
    );
    assert!(d > 0.0);
    assert!((f - d).abs() < 1e-4 * d, "{form:?}: {f} vs {d}");
}

/// Goal: single precision where no single-precision sweep applies (it is
/// the default, so every scene must still run) runs in double precision,
/// not silently: a note names the parameter and why, and the state is the
/// double-precision run's bit for bit.
/// Setup: formulation 2; formulation 1 in the current form, or periodic
/// along x3.
/// Reference: the same scene with single precision off. Tolerance: exact.
#[test]
fn single_precision_falls_back_to_double_outside_its_sweeps() {
    let fallback = |edit: &dyn Fn(&mut Scene)| {
        let mut s = scene(Formulation::Paper, 1, true);
        edit(&mut s);
        let mut sim = Simulation::new(&s, 0.0).expect("runs");
        assert!(!sim.single_precision());
        let note = sim
            .notes()
            .iter()
            .find(|n| n.contains("solver.singlePrecision") && n.contains("double precision"))
            .unwrap_or_else(|| panic!("no note: {:?}", sim.notes()))
            .clone();
        s.solver.single_precision = false;
        let mut double = Simulation::new(&s, 0.0).expect("runs");
        for _ in 0..50 {
            sim.step();
            double.step();
        }
        assert_eq!(sim.displacements(), double.displacements());
        note
    };
    let m = fallback(&|s| s.solver.formulation = Formulation::Exact);
    assert!(m.contains("formulation 2"), "{m}");
    let m = fallback(&|s| s.solver.geometry = GeometricForm::Current);
    assert!(m.contains("solver.geometry = 2"), "{m}");
    let m = fallback(&|s| s.geometry.periodic_x3 = true);
    assert!(m.contains("periodic along x3"), "{m}");
}
