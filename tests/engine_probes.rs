//! The probe outputs beyond the displacements: the velocities (`probe.v1`
//! .. `probe2.v3`) and the running harmonic levels of u3 (`probe.h2` ..
//! `probe2.h3`), on the small box of the fast-path tests (49 x 49
//! particles; the burst reaches probe 2 after about 2 us, probe A on the
//! bottom face after about 4 us).

use mpscrack::engine::analysis::{harmonics, Gate, LEVEL_FLOOR_DB};
use mpscrack::engine::scene::{Formulation, GeometricForm};
use mpscrack::engine::{Scene, Simulation};

/// The small box at one thread, with the gates of both probes set.
fn scene() -> Scene {
    let mut s = Scene::small_box();
    s.solver.threads = 1;
    s.probe.gate_start = 2e-6;
    s.probe2.gate_start = 0.5e-6;
    s.probe2.gate_end = 4e-6;
    s
}

/// Probe velocities, (v1, v3) of A then of probe 2.
fn velocities(sim: &Simulation) -> [f64; 4] {
    let o = sim.outputs();
    [o.probe_v[0], o.probe_v[1], o.probe2_v[0], o.probe2_v[1]]
}

fn displacements(sim: &Simulation) -> [f64; 4] {
    let o = sim.outputs();
    [o.probe[0], o.probe[1], o.probe2[0], o.probe2[1]]
}

/// Goal: the probe velocities are the velocities the scheme moved the
/// particles by, in every formulation, geometric form and precision.
/// Setup: the small box stepped 300 times (5 us: the burst passes both
/// probes) with formulation 1 (fused sweep; current configuration; single
/// precision), 2 (linearised; current configuration) and 3.
/// Reference: symplectic Euler's u_k = u_{k-1} + dt v_k, read bilinearly
/// at the probes: v_k = (u_k - u_{k-1}) / dt to round-off, within 1e-10
/// of the probes' largest |v| in double precision and 1e-5 in single (u rounded to
/// f32, 6e-8 relative, over a step that moves it by about 0.1 of its
/// amplitude); and the velocities are not zero (the wave passed).
#[test]
fn probe_velocities_are_the_rates_of_the_steps() {
    let cases: [(&str, Formulation, GeometricForm, bool); 6] = [
        (
            "1 linearised",
            Formulation::Paper,
            GeometricForm::Linearised,
            false,
        ),
        (
            "1 current",
            Formulation::Paper,
            GeometricForm::Current,
            false,
        ),
        (
            "1 single",
            Formulation::Paper,
            GeometricForm::Linearised,
            true,
        ),
        (
            "2 linearised",
            Formulation::Exact,
            GeometricForm::Linearised,
            false,
        ),
        (
            "2 current",
            Formulation::Exact,
            GeometricForm::Current,
            false,
        ),
        (
            "3",
            Formulation::HighOrder,
            GeometricForm::Linearised,
            false,
        ),
    ];
    for (what, formulation, geometry, single) in cases {
        let mut s = scene();
        s.solver.formulation = formulation;
        s.solver.geometry = geometry;
        s.solver.single_precision = single;
        let mut sim = Simulation::new(&s, 0.0).unwrap_or_else(|e| panic!("{what}: {e}"));
        let dt = sim.dt();
        let mut worst = [0.0f64; 4];
        let mut vmax = [0.0f64; 4];
        for _ in 0..300 {
            let before = displacements(&sim);
            sim.step();
            let (after, v) = (displacements(&sim), velocities(&sim));
            for j in 0..4 {
                worst[j] = worst[j].max((v[j] - (after[j] - before[j]) / dt).abs());
                vmax[j] = vmax[j].max(v[j].abs());
            }
        }
        // Against the largest velocity of the probes (u1 at probe A, on
        // the axis of the symmetric scene, is round-off only).
        let tol = if single { 1e-5 } else { 1e-10 };
        let scale = vmax.iter().fold(0.0f64, |a, &b| a.max(b));
        for j in 0..4 {
            assert!(vmax[j] > 0.0, "{what}: velocity {j} stayed 0");
            assert!(
                worst[j] <= tol * scale,
                "{what}: velocity {j} differs from (u_k - u_k-1) / dt by {:e} of the largest {:e} m/s",
                worst[j] / scale,
                scale
            );
        }
    }
}

/// The levels of both probes from the outputs: [A h2, A h3, 2 h2, 2 h3].
fn levels(sim: &Simulation) -> [f64; 4] {
    let o = sim.outputs();
    [
        o.harmonic_db(0, 2),
        o.harmonic_db(0, 3),
        o.harmonic_db(1, 2),
        o.harmonic_db(1, 3),
    ]
}

/// The levels `engine::analysis` reads from records of u3 at every step
/// (sample 0 at t = 0) through the scene's gates.
fn analysed(s: &Scene, a: &[f64], b: &[f64], dt: f64) -> [f64; 4] {
    let f0 = s.drive.frequency;
    let gate = |p: &mpscrack::engine::scene::Probe| Gate {
        start: p.gate_start,
        end: p.gate_end,
    };
    let ha = harmonics(a, 0.0, dt, f0, gate(&s.probe));
    let hb = harmonics(b, 0.0, dt, f0, gate(&s.probe2));
    [ha.h2_db, ha.h3_db, hb.h2_db, hb.h3_db]
}

/// Goal: the harmonic outputs are what the analysis of the recorded probes
/// gives, at every step of the run, in either precision.
/// Setup: the small box (gates: A from 2 us on, probe 2 from 0.5 to 4 us)
/// stepped 400 times (6.8 us), u3 of both probes recorded at every step
/// from t = 0; formulation 1 in double and in single precision.
/// Reference: `engine::analysis::harmonics` of the records so far with the
/// same gates, every 25 steps and at the end: equal bit for bit (the
/// running sums are the analysis's own, sample by sample); the floor of
/// -300 dB before a gate's first sample and where the analysis has no
/// level (0 / 0 while the record is still 0).
#[test]
fn harmonic_outputs_are_the_analysis_of_the_record() {
    for single in [false, true] {
        let mut s = scene();
        s.solver.single_precision = single;
        let mut sim = Simulation::new(&s, 0.0).unwrap();
        let dt = sim.dt();
        assert_eq!(levels(&sim), [LEVEL_FLOOR_DB; 4], "before the gates");
        let (mut a, mut b) = (vec![sim.outputs().probe[1]], vec![sim.outputs().probe2[1]]);
        for k in 1..=400 {
            sim.step();
            a.push(sim.outputs().probe[1]);
            b.push(sim.outputs().probe2[1]);
            let t = k as f64 * dt;
            if t < s.probe.gate_start {
                let l = levels(&sim);
                assert_eq!(
                    [l[0], l[1]],
                    [LEVEL_FLOOR_DB; 2],
                    "step {k}: A before its gate"
                );
            }
            if k % 25 == 0 || k == 400 {
                // The analysis's 0 / 0 before the wave (or a gate's first
                // sample) is the outputs' floor.
                let want = analysed(&s, &a, &b, dt).map(|x| {
                    if x.is_nan() {
                        LEVEL_FLOOR_DB
                    } else {
                        x.clamp(LEVEL_FLOOR_DB, -LEVEL_FLOOR_DB)
                    }
                });
                let got = levels(&sim);
                for j in 0..4 {
                    if t < s.probe.gate_start && j < 2 {
                        continue;
                    }
                    assert_eq!(
                        got[j].to_bits(),
                        want[j].to_bits(),
                        "single {single}, step {k}, level {j}: {} against {}",
                        got[j],
                        want[j]
                    );
                }
            }
        }
        // The wave has passed both probes: finite levels well above the
        // floor, and the crack's harmonics are there.
        let l = levels(&sim);
        assert!(l.iter().all(|x| *x > -200.0 && *x < 0.0), "{l:?}");
    }
}

/// Goal: between two internal steps the harmonic levels are those of the
/// samples up to the communication time, the velocities interpolated like
/// the displacements.
/// Setup: the small box 200 steps in (inside both gates); outputs at 0.3
/// and 1 - 1e-9 of the last step and at its end.
/// Reference: the levels before the step's end are those of the step
/// before (its sample is not reached yet), at the end the step's own; the
/// velocities at 0.3 are 0.7 v_{k-1} + 0.3 v_k.
#[test]
fn between_steps_the_levels_are_those_of_the_samples_reached() {
    let mut sim = Simulation::new(&scene(), 0.0).unwrap();
    for _ in 0..199 {
        sim.step();
    }
    let before = sim.outputs();
    sim.step();
    let after = sim.outputs();
    let (t, dt) = (sim.time(), sim.dt());
    assert_ne!(before.spectrum, after.spectrum);
    let mid = sim.outputs_at(t - 0.7 * dt);
    assert_eq!(mid.spectrum, before.spectrum);
    assert_eq!(sim.outputs_at(t - 1e-9 * dt).spectrum, after.spectrum);
    assert_eq!(sim.outputs_at(t), after);
    let want = before.probe2_v[1] + (after.probe2_v[1] - before.probe2_v[1]) * 0.3;
    assert!(
        (mid.probe2_v[1] - want).abs() <= 1e-9 * after.probe2_v[1].abs().max(1e-30),
        "{} against {want}",
        mid.probe2_v[1]
    );
}

/// Goal: a state saved in the middle of the gates and restored into a new
/// simulation continues the harmonic analysis bit for bit, and a state of
/// another drive frequency is refused.
/// Setup: the small box: one run of 400 steps; a second saved at step 150
/// (inside both gates), restored into a fresh simulation of the same
/// scene, stepped to 400; the saved state restored into a simulation at
/// drive.frequency = 1.5 MHz.
/// Reference: every output at every step after the restore equal bit for
/// bit to the unbroken run's; the other frequency refused naming
/// drive.frequency.
#[test]
fn a_restored_state_continues_the_levels_bit_for_bit() {
    let s = scene();
    let mut whole = Simulation::new(&s, 0.0).unwrap();
    let mut reference = Vec::new();
    for k in 1..=400 {
        whole.step();
        if k > 150 {
            reference.push(whole.outputs());
        }
    }
    let mut first = Simulation::new(&s, 0.0).unwrap();
    for _ in 0..150 {
        first.step();
    }
    let saved = first.state();
    let mut second = Simulation::new(&s, 0.0).unwrap();
    second.restore(&saved).unwrap();
    for (k, want) in reference.iter().enumerate() {
        second.step();
        let got = second.outputs();
        assert_eq!(format!("{got:?}"), format!("{want:?}"), "step {}", 151 + k);
        assert_eq!(got, *want, "step {}", 151 + k);
    }
    let mut other = s.clone();
    other.drive.frequency = 1.5e6;
    let mut third = Simulation::new(&other, 0.0).unwrap();
    let e = third.restore(&saved).unwrap_err().to_string();
    assert!(e.contains("drive.frequency"), "{e}");
}

/// Goal: a gate that is no span of time is refused naming the parameter
/// and its range; the table's range bounds the ends.
/// Setup: probe2.gateEnd equal to probe2.gateStart; probe.gateEnd before
/// probe.gateStart; probe.gateEnd = 2000 s.
/// Reference: errors on probe2.gateEnd and probe.gateEnd naming the
/// start and the allowed range; the last outside [0, 1000] s.
#[test]
fn gates_must_be_spans_of_time() {
    let mut s = Scene::paper();
    s.probe2.gate_start = s.probe2.gate_end;
    let e = s.validate().unwrap_err();
    assert_eq!(e.0.len(), 1, "{e}");
    assert_eq!(e.0[0].field, "probe2.gateEnd");
    assert!(
        e.0[0].message.contains("probe2.gateStart")
            && e.0[0]
                .message
                .contains("allowed range (probe2.gateStart, 1000] s"),
        "{e}"
    );
    let mut s = Scene::paper();
    s.probe.gate_start = 2e-5;
    s.probe.gate_end = 1e-5;
    let e = s.validate().unwrap_err();
    assert_eq!(e.0[0].field, "probe.gateEnd", "{e}");
    let mut s = Scene::paper();
    s.probe.gate_end = 2000.0;
    let e = s.validate().unwrap_err();
    assert_eq!(e.0[0].field, "probe.gateEnd", "{e}");
    assert!(
        e.0[0]
            .message
            .contains("outside the allowed range [0, 1000] s"),
        "{e}"
    );
}

/// Goal: the default gates are those the `fmu paper` command reads the
/// default scene's probes with.
/// Setup: the paper's scene; `Gate::before_bottom_echo` as the command's
/// runner calls it (c = sqrt(C33 / rho)).
/// Reference: probe 2's default gate [0, the echo gate's end) exactly;
/// probe A not gated by the command (its echo is not separable) and its
/// default gate from 0 to past the paper's stop time.
#[test]
fn the_default_gates_are_the_paper_commands() {
    let s = Scene::paper();
    let c = (s.material.C33 / s.material.density).sqrt();
    let f0 = s.drive.frequency;
    let h = s.geometry.height;
    let echo = Gate::before_bottom_echo(h, s.probe2.x3, c, f0).unwrap();
    assert_eq!(s.probe2.gate_start, 0.0);
    assert_eq!(s.probe2.gate_end.to_bits(), echo.end.to_bits());
    assert!(Gate::before_bottom_echo(h, s.probe.x3, c, f0).is_none());
    assert_eq!(s.probe.gate_start, 0.0);
    assert!(s.probe.gate_end > 1e3 * model_description::DEFAULT_STOP_TIME);
}

/// Goal: the gates are scene-file fields under their FMU names.
/// Setup: a TOML scene setting probe2.gateStart and probe2.gateEnd.
/// Reference: those two set, everything else the defaults.
#[test]
fn gates_are_scene_file_fields() {
    let s = Scene::from_str("[probe2]\ngateStart = 1e-5\ngateEnd = 3e-5\n", true).unwrap();
    let mut want = Scene::default();
    want.probe2.gate_start = 1e-5;
    want.probe2.gate_end = 3e-5;
    assert_eq!(s, want);
}
