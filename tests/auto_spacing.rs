//! Resolution from the scene: `mesh.spacing = 0` chooses l0 from the
//! measured dispersion.
//!
//! Goal: the automatic spacing is the largest l0 that keeps every plane
//! wave's phase-speed error at mesh.harmonics x drive.frequency within
//! mesh.accuracy, and a run with it equals a run with that spacing set by
//! hand.
//! Setup: the paper's scene, mesh.spacing = 0, 3 harmonics, accuracy 1 %
//! and 4 %; formulation 1 and 2.
//! Reference: the criterion checked again: at the chosen l0 every wave,
//! measured on a strip of its particles per wavelength rounded down (an
//! upper bound), is within the accuracy; the wave that set l0 with one
//! particle per wavelength less is not (l0 is not needlessly fine).
//! Tolerance: exact (both are measured errors against the target).

use mpscrack::engine::verify::{self, Wave};
use mpscrack::engine::{Scene, Simulation};

/// The largest phase-speed error over the waves at spacing l0 and
/// frequency f, each measured on a strip of its ppw rounded down (an upper
/// bound: the error falls with ppw).
fn worst_error(scene: &Scene, l0: f64, f: f64) -> f64 {
    Wave::ALL
        .iter()
        .map(|&w| {
            error(
                scene,
                w,
                (verify::continuum_speed(scene, w) / f / l0).floor() as usize,
            )
        })
        .fold(0.0, f64::max)
}

fn error(scene: &Scene, w: Wave, ppw: usize) -> f64 {
    let mut base = scene.clone();
    base.mesh.spacing = 1e-3;
    let s = verify::strip(&base, w, ppw, 1e-3);
    let m = verify::measure(&s, w, ppw).unwrap();
    (m.full / verify::continuum_speed(scene, w) - 1.0).abs()
}

#[test]
fn automatic_spacing_meets_its_accuracy_and_equals_a_hand_set_run() {
    use mpscrack::engine::scene::Formulation;
    for (formulation, accuracy) in [
        (Formulation::Paper, 0.01),
        (Formulation::Paper, 0.04),
        (Formulation::Exact, 0.04),
    ] {
        let mut s = Scene::paper();
        s.solver.formulation = formulation;
        s.mesh.spacing = 0.0;
        s.mesh.accuracy = accuracy;
        let auto = verify::auto_spacing(&s).unwrap();
        println!("{formulation:?}, accuracy {accuracy}: {}", auto.note);
        assert!(auto.note.contains("automatic"), "{}", auto.note);
        let f = 3.0 * s.drive.frequency;
        let at = worst_error(&s, auto.l0, f);
        let coarser = error(&s, auto.wave, auto.ppw - 1);
        println!(
            "  worst error at l0 {:.3} %, binding wave at one particle per wavelength less {:.3} %",
            at * 100.0,
            coarser * 100.0
        );
        assert!(at <= accuracy, "{at} at {}", auto.l0);
        assert!(coarser > accuracy, "{coarser}");
    }

    // A run with the automatic spacing is the run with that spacing set.
    let mut s = Scene::paper();
    s.mesh.spacing = 0.0;
    s.mesh.accuracy = 0.2;
    s.mesh.harmonics = 1;
    let l0 = verify::auto_spacing(&s).unwrap().l0;
    let mut auto = Simulation::new(&s, 0.0).unwrap();
    assert_eq!(auto.lattice().l0, l0);
    assert_eq!(auto.notes().len(), 1);
    let mut hand_scene = s.clone();
    hand_scene.mesh.spacing = l0;
    let mut hand = Simulation::new(&hand_scene, 0.0).unwrap();
    assert!(hand.notes().is_empty());
    for _ in 0..200 {
        auto.step();
        hand.step();
    }
    assert_eq!(auto.displacements(), hand.displacements());

    // Bad settings are refused naming the field.
    for (field, tweak) in [
        (
            "mesh.harmonics",
            Box::new(|s: &mut Scene| s.mesh.harmonics = 0) as Box<dyn Fn(&mut Scene)>,
        ),
        (
            "mesh.accuracy",
            Box::new(|s: &mut Scene| s.mesh.accuracy = 0.5),
        ),
        (
            "mesh.accuracy",
            Box::new(|s: &mut Scene| s.mesh.accuracy = f64::NAN),
        ),
    ] {
        let mut b = Scene::paper();
        tweak(&mut b);
        let e = Simulation::new(&b, 0.0).err().expect("accepted");
        assert!(e.to_string().contains(field), "{field}: {e}");
    }
}
