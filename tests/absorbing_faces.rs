//! The absorbing faces (src/engine/boundary.rs): free faces unchanged, the
//! damping bit-identical over the rows at rest, threads, sweeps and a
//! state restore, the energy only decreasing, the reflection measured on a
//! coarse lattice, and the scene's checks.

use mpscrack::engine::boundary::reflection::{reflection, Mode, Side};
use mpscrack::engine::scene::{Face, Formulation, Value};
use mpscrack::engine::{Scene, Simulation};

mod engine_common;
use engine_common::bits;

/// The small box with all three faces absorbing, layers of 10 l0.
fn absorbing(formulation: Formulation, threads: u32) -> Scene {
    let mut s = Scene::small_box();
    s.solver.formulation = formulation;
    s.solver.threads = threads;
    s.boundary.left = Face::Absorbing;
    s.boundary.right = Face::Absorbing;
    s.boundary.bottom = Face::Absorbing;
    s.boundary.layer = 10.0 * s.mesh.spacing;
    s
}

/// Displacements and velocities as bits, and the outputs.
fn state_after(
    s: &Scene,
    steps: usize,
    setup: impl Fn(&mut Simulation),
) -> (Vec<Vec<u64>>, mpscrack::engine::Outputs) {
    let mut sim = Simulation::new(s, 0.0).unwrap();
    setup(&mut sim);
    for _ in 0..steps {
        sim.step();
    }
    let (u1, u3) = sim.displacements();
    let (v1, v3) = sim.velocities();
    (
        vec![bits(&u1), bits(&u3), bits(&v1), bits(&v3)],
        sim.outputs(),
    )
}

/// Goal: with every face free the layer's parameters change nothing: no
/// layer is built and the run is the free plate's, bit for bit.
/// Setup: the small box, 300 steps, once with the table's boundary
/// parameters and once with another layer and strength (faces free).
/// Reference: the first run. Tolerance: bit-identical; and no damped
/// particle.
#[test]
fn free_faces_change_nothing() {
    let s = Scene::small_box();
    let mut t = s.clone();
    t.boundary.layer = 7.0 * s.mesh.spacing;
    t.boundary.strength = 9.0;
    let sim = Simulation::new(&t, 0.0).unwrap();
    assert_eq!(sim.absorbing_particles(), 0);
    assert_eq!(state_after(&s, 300, |_| {}), state_after(&t, 300, |_| {}));
    // A free scene serializes as before absorbing faces existed.
    let json = serde_json::to_string(&s).unwrap();
    assert!(!json.contains("boundary"), "{json}");
    let json = serde_json::to_string(&absorbing(Formulation::Paper, 1)).unwrap();
    assert!(json.contains("\"boundary\""), "{json}");
}

/// Goal: the damping pass keeps every bit-identity of the engine: rows at
/// rest skipped or not, one or two threads, formulation 1's fused sweep
/// against its separate passes, and both precisions.
/// Setup: the small box with its three faces absorbing (layers of 10 l0),
/// 8 steps (most rows at rest), 600 (the burst in the layers).
/// Reference: the full update on one thread. Tolerance: bit-identical.
#[test]
fn the_layer_keeps_the_sweeps_bit_identical() {
    for formulation in [
        Formulation::Paper,
        Formulation::Exact,
        Formulation::HighOrder,
    ] {
        for single in [false, true] {
            if single && formulation == Formulation::Exact {
                continue;
            }
            for steps in [8, 600] {
                let mut s = absorbing(formulation, 1);
                s.solver.single_precision = single;
                let full = state_after(&s, steps, |sim| sim.set_skip_at_rest(false));
                let skip = state_after(&s, steps, |_| {});
                let what = format!("{formulation:?}, single {single}, {steps} steps");
                assert_eq!(full, skip, "{what}: skipping rows at rest");
                s.solver.threads = 2;
                assert_eq!(full, state_after(&s, steps, |_| {}), "{what}: 2 threads");
            }
        }
    }
    let s = absorbing(Formulation::Paper, 1);
    let fused = state_after(&s, 600, |sim| assert!(sim.set_fused(true)));
    let passes = state_after(&s, 600, |sim| assert!(!sim.set_fused(false)));
    assert_eq!(fused, passes, "fused sweep against separate passes");
}

/// Goal: a state saved and restored continues exactly (the layer is a
/// function of the scene; nothing of it is saved).
/// Setup: formulations 1 and 3, three absorbing faces; 300 steps, save,
/// 100 steps, restore, 200 steps; against 500 steps straight.
/// Tolerance: bit-identical.
#[test]
fn a_restored_state_continues_exactly() {
    for formulation in [Formulation::Paper, Formulation::HighOrder] {
        let s = absorbing(formulation, 1);
        let mut a = Simulation::new(&s, 0.0).unwrap();
        for _ in 0..300 {
            a.step();
        }
        let saved = a.state();
        for _ in 0..100 {
            a.step();
        }
        a.restore(&saved).unwrap();
        for _ in 0..200 {
            a.step();
        }
        let mut b = Simulation::new(&s, 0.0).unwrap();
        for _ in 0..500 {
            b.step();
        }
        assert_eq!(bits(&a.displacements().1), bits(&b.displacements().1));
        assert_eq!(bits(&a.velocities().0), bits(&b.velocities().0));
        assert_eq!(a.outputs(), b.outputs());
    }
}

/// Goal: with waves in the layers the energy only decreases and the
/// layers take it out, for every formulation; the free box keeps it.
/// Setup: the small box (crack in contact) after the 5-cycle burst, 20 000
/// steps (0.34 ms, 6 times the paper's 55 us run), the
/// energy every 250 steps.
/// Reference: the energy at the burst's end E0. Tolerance: no rise
/// between samples above 1e-9 E0 (round-off); at the end below 1e-3 E0
/// absorbing, above 0.5 E0 free.
#[test]
fn the_energy_only_decreases() {
    for formulation in [
        Formulation::Paper,
        Formulation::Exact,
        Formulation::HighOrder,
    ] {
        for absorb in [true, false] {
            let s = if absorb {
                absorbing(formulation, 1)
            } else {
                let mut s = Scene::small_box();
                s.solver.formulation = formulation;
                s
            };
            let mut sim = Simulation::new(&s, 0.0).unwrap();
            let burst = s.drive.cycles / s.drive.frequency;
            sim.advance_to(burst, |_| {}).unwrap();
            let e0 = sim.energy().total();
            let mut prev = e0;
            for _ in 0..80 {
                sim.advance_to(sim.time() + 250.0 * sim.dt(), |_| {})
                    .unwrap();
                let e = sim.energy().total();
                if absorb {
                    assert!(
                        e <= prev + 1e-9 * e0,
                        "{formulation:?}: energy rose from {prev:e} to {e:e} (E0 = {e0:e}) at t = {:e} s",
                        sim.time()
                    );
                }
                prev = e;
            }
            if absorb {
                assert!(prev < 1e-3 * e0, "{formulation:?}: {:e} E0 left", prev / e0);
            } else {
                assert!(
                    prev > 0.5 * e0,
                    "{formulation:?} free: {:e} E0 left",
                    prev / e0
                );
            }
        }
    }
}

/// Goal: the layer absorbs what the free face reflects, and more with a
/// thicker layer.
/// Setup: formulation 1 at l0 = 0.25 mm (the P wave along the fibres has
/// 35 particles per wavelength, the qSV along x1 8), pulses at 1 MHz at
/// normal incidence on the left face, the table's boundary.strength
/// (examples/absorb.rs measures every face, angle and thickness).
/// Reference: the same scene extended beyond the face. Tolerance: the
/// free face reflects within 3 dB of the whole pulse; the qSV at most -38
/// dB with 20 l0 (measured -42.4 dB); the P wave along the fibres (its
/// wavelength 8.9 mm, a layer of 20 l0 is 0.56 of it) at most -12 dB with
/// 20 l0 (measured -15.8) and -24 dB with 40 l0 (measured -27.4).
#[test]
fn the_layer_absorbs_what_the_free_face_reflects() {
    let mut base = Scene::paper();
    base.mesh.spacing = 0.25e-3;
    base.solver.threads = 2;
    for (mode, layer, limit) in [
        (Mode::S, 20, -38.0),
        (Mode::P, 20, -12.0),
        (Mode::P, 40, -24.0),
    ] {
        let free = reflection(&base, Side::Left, mode, 0.0, 0, false).unwrap();
        let r = reflection(&base, Side::Left, mode, 0.0, layer, false).unwrap();
        assert!(free > -3.0, "{mode:?}: free face {free:.1} dB");
        assert!(
            r < limit,
            "{mode:?}, {layer} l0: {r:.1} dB (free {free:.1} dB)"
        );
    }
}

/// Goal: bad boundary parameters are refused, naming the parameter and
/// the allowed range.
#[test]
fn bad_boundary_parameters_are_refused() {
    let mut s = Scene::small_box();
    let e = s.set("boundary.left", Value::Integer(2)).unwrap_err();
    assert_eq!(e.field, "boundary.left");
    assert!(e.message.contains("0 = free, 1 = absorbing"), "{e}");
    s.set("boundary.left", Value::Integer(1)).unwrap();
    s.set("boundary.right", Value::Integer(1)).unwrap();
    assert_eq!(s.boundary.left, Face::Absorbing);
    let refused = |s: &Scene, field: &str, text: &str| {
        let e = s.validate().unwrap_err();
        assert_eq!(e.0[0].field, field, "{e}");
        assert!(e.to_string().contains(text), "{e}");
    };
    // Two layers of 6 mm fill the 12 mm box.
    s.boundary.layer = 0.006;
    refused(
        &s,
        "boundary.layer",
        "together must be thinner than geometry.width",
    );
    s.boundary.layer = 0.3e-3;
    refused(&s, "boundary.layer", "thinner than 2 l0");
    s.boundary.layer = 2e-3;
    assert!(s.validate().is_ok());
    s.boundary.right = Face::Free;
    s.boundary.bottom = Face::Absorbing;
    s.boundary.layer = 0.012;
    refused(&s, "boundary.layer", "allowed range [0.0005, 0.012) m");
    s.boundary.layer = 2e-3;
    s.boundary.strength = 0.0;
    refused(&s, "boundary.strength", "must be > 0");
    s.boundary.strength = -1.0;
    refused(&s, "boundary.strength", "allowed range");
    s.boundary.strength = 4.0;
    s.geometry.periodic_x1 = true;
    refused(&s, "boundary.left", "periodic along x1");
    // Through a scene file too.
    let f = Scene::from_str("[boundary]\nbottom = \"absorbing\"\nlayer = 2e-3\n", true).unwrap();
    assert_eq!(f.boundary.bottom, Face::Absorbing);
    assert!(Scene::from_str("[boundary]\ntop = \"absorbing\"\n", true).is_err());
}
