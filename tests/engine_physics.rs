//! Energy, contact and the paper's claim, on the engine directly.

mod engine_common;

use mpscrack::engine::analysis::Gate;
use mpscrack::engine::run::{run, Record};
use mpscrack::engine::{Scene, Simulation};

fn paper_at(l0: f64) -> Scene {
    let mut s = Scene::paper();
    s.mesh.spacing = l0;
    s
}

/// Energy after the burst at a few times.
fn energies(scene: &Scene, times: &[f64]) -> Vec<f64> {
    let mut sim = Simulation::new(scene, 0.0).unwrap();
    times
        .iter()
        .map(|&t| {
            sim.advance_to(t, |_| {}).unwrap();
            sim.energy().total()
        })
        .collect()
}

/// Goal: without a crack the scheme conserves energy once the burst is over.
/// Setup: the paper's scene at l0 = 1 mm without the crack; the burst ends at
/// 5 us, the top face is then held at u3 = 0 (no work done).
/// Reference: the leapfrog energy 1/2 v_{k-1/2} . v_{k+1/2} + 1/2 u.K u,
/// exactly conserved for a linear system.
/// Tolerance: 1e-10 relative (round-off over ~1,000 steps).
#[test]
fn energy_is_conserved_after_the_burst_without_a_crack() {
    let mut s = paper_at(1e-3);
    s.crack.enabled = false;
    let e = energies(&s, &[6e-6, 15e-6, 30e-6]);
    for w in &e[1..] {
        assert!((w / e[0] - 1.0).abs() < 1e-10, "{e:?}");
    }
    assert!(e[0] > 0.0);
}

/// Goal: penalty contact never feeds energy in beyond its time-discretisation
/// error. Setup: the paper's scene at l0 = 1 mm with the crack, so the faces
/// clap repeatedly as the wave passes and reverberates (to 90 us, twice the
/// default stop time). Reference: the post-burst energy. Tolerance: the
/// penalty spring under symplectic Euler changes the energy by O(k dt^2)
/// at each contact transition, of either sign; measured on the paper's scene
/// at l0 = 0.5 mm over 450 us the total stays within [-3.3e-6, +1.9e-7] of
/// its post-burst value with no trend (examples/long_energy.rs, since the
/// transition correction of docs/method.md); here 1e-3.
#[test]
fn contact_keeps_the_energy_bounded() {
    let s = paper_at(1e-3);
    let times: Vec<f64> = (1..=18).map(|k| k as f64 * 5e-6 + 1e-6).collect();
    let e = energies(&s, &times);
    for w in &e[1..] {
        assert!((w / e[0] - 1.0).abs() < 1e-3, "{e:?}");
    }
}

fn small_cracked() -> Scene {
    let mut s = Scene::paper();
    s.geometry.width = 0.02;
    s.geometry.height = 0.02;
    s.mesh.spacing = 1e-3;
    s.crack.x1 = 0.01;
    s.crack.x3 = 0.01;
    s.crack.length = 0.006;
    s.drive.width = 0.0;
    s.probe.x1 = 0.01;
    s.probe2.x1 = 0.01;
    s.probe2.x3 = 0.01;
    s
}

/// Contact acceleration: the difference between the scene with k' = 0.1 and
/// the same scene with k' = 0.
/// The face pairs, the contact acceleration on each pair's S+ and S-
/// particle, and the contact gain k' / dt^2.
type ContactPart = (Vec<(u32, u32)>, Vec<[f64; 2]>, Vec<[f64; 2]>, f64);

fn contact_part(u_plus: f64, u_minus: f64) -> ContactPart {
    let s = small_cracked();
    let mut s0 = s.clone();
    s0.crack.penalty = 0.0;
    let mut a = Simulation::new(&s, 0.0).unwrap();
    let mut b = Simulation::new(&s0, 0.0).unwrap();
    let n = a.particles();
    let faces = a.faces().unwrap().clone();
    let mut u3 = vec![0.0; n];
    for &i in &faces.plus {
        u3[i as usize] = u_plus;
    }
    for &j in &faces.minus {
        u3[j as usize] = u_minus;
    }
    let z = vec![0.0; n];
    a.set_fields(&z, &u3, &z, &z);
    b.set_fields(&z, &u3, &z, &z);
    let (a1, a3) = a.acceleration();
    let (b1, b3) = b.acceleration();
    let pairs: Vec<(u32, u32)> = faces.pairs.iter().map(|p| (p.i, p.j)).collect();
    let on = |i: u32| {
        [
            a1[i as usize] - b1[i as usize],
            a3[i as usize] - b3[i as usize],
        ]
    };
    let fi = pairs.iter().map(|&(i, _)| on(i)).collect();
    let fj = pairs.iter().map(|&(_, j)| on(j)).collect();
    (pairs, fi, fj, s.crack.penalty / (a.dt() * a.dt()))
}

/// Goal: eq. (9). Faces pushed together repel along r_ij with
/// F = k (l0 - |r_ij|), equal and opposite; faces pulled apart feel nothing.
/// Reference: eq. (9) by hand. Tolerance: 1e-9 relative.
#[test]
fn contact_pushes_closed_faces_apart_and_leaves_open_faces_alone() {
    // S+ (above) moved down by 1 nm and S- up by 1 nm: 2 nm penetration.
    let (pairs, fi, fj, gain) = contact_part(-1e-9, 1e-9);
    assert_eq!(pairs.len(), 7);
    for (a, b) in fi.iter().zip(&fj) {
        // a = F / m = k'/dt^2 * 2 nm, upward on S+, downward on S-.
        let expect = gain * 2e-9;
        assert!(a[0].abs() < 1e-9 * expect, "{a:?}");
        assert!((a[1] - expect).abs() < 1e-9 * expect, "{a:?} vs {expect}");
        assert_eq!(a[1], -b[1]);
    }
    // Pulled apart: no contact force.
    let (_, fi, fj, _) = contact_part(1e-9, -1e-9);
    assert!(fi.iter().chain(&fj).all(|a| a[0] == 0.0 && a[1] == 0.0));
}

fn paired_runs(l0: f64, stop: f64, tweak: impl Fn(&mut Scene) + Sync) -> (Record, Record) {
    let mut with = paper_at(l0);
    tweak(&mut with);
    let mut without = with.clone();
    without.crack.enabled = false;
    std::thread::scope(|sc| {
        let a = sc.spawn(|| run(&with, stop, 2e-8, |_| {}).unwrap());
        let b = run(&without, stop, 2e-8, |_| {}).unwrap();
        (a.join().unwrap(), b)
    })
}

/// Goal: the paper's claim. With the crack, the spectrum of the transmitted
/// wave has distinct peaks at 2 and 3 MHz; without it there are none.
/// Setup: the paper's scene at l0 = 0.25 mm (the coarsest spacing whose
/// stencil carries 3 MHz: its cut-off is 3.57 MHz), Courant 0.3, the second
/// probe 10 mm below the crack, its record gated one period before the echo
/// from the bottom face arrives (40.5 us).
/// Reference: the same run without the crack, processed the same way (exact
/// bins 2 f0 and 3 f0 of the unwindowed gated record).
/// Tolerance: the crack must lift both harmonics by more than 25 dB over the
/// no-crack run, and stand as peaks: the level at n f0 within 1 dB of the
/// band maximum around it. Measured: see the printed margins (about 40 dB).
#[test]
fn the_crack_makes_distinct_second_and_third_harmonics() {
    let s = paper_at(0.25e-3);
    let f0 = s.drive.frequency;
    let c33 = (s.material.C33 / s.material.density).sqrt();
    let gate = Gate::before_bottom_echo(s.geometry.height, s.probe2.x3, c33, f0).unwrap();
    let (with, without) = paired_runs(0.25e-3, gate.end, |_| {});
    let h = with.harmonics(1, f0, gate);
    let h0 = without.harmonics(1, f0, gate);
    println!("gate ends at {:.2} us", gate.end * 1e6);
    println!("with crack:    {h:?}");
    println!("without crack: {h0:?}");
    println!(
        "margins: 2nd {:.1} dB, 3rd {:.1} dB",
        h.h2_db - h0.h2_db,
        h.h3_db - h0.h3_db
    );
    assert!(h.h2_db - h0.h2_db > 25.0, "{h:?} vs {h0:?}");
    assert!(h.h3_db - h0.h3_db > 25.0, "{h:?} vs {h0:?}");
    assert!(
        h.band2_max_db - h.h2_db < 1.0 && h.band3_max_db - h.h3_db < 1.0,
        "{h:?}"
    );
    // Without the crack the harmonic bins sit in the burst's spectral nulls:
    // no peak there.
    assert!(
        h0.h2_db < h0.band2_max_db - 3.0 && h0.h3_db < h0.band3_max_db - 3.0,
        "{h0:?}"
    );
}

/// Goal: with zero initial gap, contact is positively homogeneous, so the
/// harmonic ratios do not depend on the drive amplitude (linearised form).
/// Setup: the paper's scene at l0 = 0.5 mm, drive 10 nm and 20 nm, probe A.
/// Reference: the 10 nm run. Tolerance: 1e-6 dB (the two runs differ by
/// round-off only: every operation is linear in the amplitude but the
/// contact switch, which depends on sign only).
#[test]
fn harmonic_ratios_do_not_depend_on_the_amplitude() {
    let mut a = paper_at(0.5e-3);
    let mut b = a.clone();
    a.drive.amplitude = 10e-9;
    b.drive.amplitude = 20e-9;
    let (ra, rb) = std::thread::scope(|sc| {
        let h = sc.spawn(|| run(&a, 45e-6, 2e-8, |_| {}).unwrap());
        (h.join().unwrap(), run(&b, 45e-6, 2e-8, |_| {}).unwrap())
    });
    for probe in [0, 1] {
        let (ha, hb) = (
            ra.harmonics(probe, 1e6, Gate::ALL),
            rb.harmonics(probe, 1e6, Gate::ALL),
        );
        assert!((ha.h2_db - hb.h2_db).abs() < 1e-6, "{ha:?} {hb:?}");
        assert!((ha.h3_db - hb.h3_db).abs() < 1e-6, "{ha:?} {hb:?}");
    }
}

fn form_difference(amplitude: f64) -> f64 {
    let mut lin = paper_at(0.5e-3);
    lin.drive.amplitude = amplitude;
    engine_common::form_difference(&lin, 45e-6)
}

/// Goal: report how far the current-configuration form departs from the
/// linearised one on the paper's scene, and show the departure is the
/// geometric nonlinearity (it scales with the amplitude).
/// Setup: l0 = 0.5 mm, probe A, the whole record, drive 10 nm and 1 nm.
/// Reference: the linearised run.
/// Tolerance: measured 2.4e-3 relative L2 at 10 nm: larger than the strain
/// (~2e-5) because the weight's slope at the outer neighbours (w = 0.05 at
/// r = 2 l0, d ln w / d ln r = -21) amplifies it and the phase error
/// accumulates over 33 wavelengths of travel. Asserted: within (1e-4, 1e-2)
/// at 10 nm, and 10 times smaller at 1 nm to 5 %.
#[test]
fn current_configuration_form_departs_from_the_linearised_in_proportion_to_the_amplitude() {
    let d10 = form_difference(10e-9);
    let d1 = form_difference(1e-9);
    println!(
        "current vs linearised, probe A u3, relative L2: {d10:.3e} at 10 nm, {d1:.3e} at 1 nm"
    );
    assert!(d10 > 1e-4 && d10 < 1e-2, "{d10}");
    assert!((d10 / d1 / 10.0 - 1.0).abs() < 0.05, "{d10} {d1}");
}

/// Goal: an inclined crack cuts, pairs and claps like the horizontal one.
/// Setup: the small scene with the crack at 30 degrees, driven hard enough
/// from the top for the faces to close. Reference: geometry by hand: every
/// pair joins a particle on the + side of the line to one on the - side, at
/// most a diagonal apart; the staircase faces hold (cos a + sin a) L / l0
/// particles each (8 here), and each is paired with its nearest partner
/// across, so between L / l0 and 3 L / l0 pairs (measured: 17 for 6 mm, where
/// the horizontal crack has 7: an inclined crack's contact is stiffer per
/// unit length, see docs/method.md). Tolerance: exact for the geometry; the
/// run stays finite and bounded.
#[test]
fn an_inclined_crack_is_cut_paired_and_claps() {
    let mut s = small_cracked();
    s.crack.angle = 30f64.to_radians();
    s.drive.width = 0.02;
    s.drive.x1 = 0.01;
    let mut sim = Simulation::new(&s, 0.0).unwrap();
    let faces = sim.faces().unwrap().clone();
    let lat = sim.lattice().clone();
    let l0 = lat.l0;
    let per_l0 = s.crack.length / l0;
    let np = faces.pairs.len() as f64;
    assert!(np >= per_l0 && np <= 3.0 * per_l0, "{np} pairs");
    for p in &faces.pairs {
        let (pi, pj) = (lat.position(p.i as usize), lat.position(p.j as usize));
        assert!(faces.line.side(pi) >= 0.0 && faces.line.side(pj) < 0.0);
        assert!(p.rest <= 2f64.sqrt() * l0 * (1.0 + 1e-12));
    }
    let mut closed = 0.0f64;
    for k in 1..=200 {
        sim.advance_to(k as f64 * 5e-8, |_| {}).unwrap();
        closed = closed.max(sim.outputs().contact_ratio);
    }
    assert!(closed > 0.0, "the faces never closed");
}

/// Goal: a scene file speaks the FMU's parameter names and merges over the
/// paper's scene. Reference: the values written. Tolerance: exact.
#[test]
fn scene_files_use_the_parameter_names() {
    let dir = std::env::temp_dir().join(format!("mpscrack-scene-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("scene.toml");
    std::fs::write(
        &path,
        "[crack]\nlength = 0.004\nangle = 0.5\n[mesh]\nspacing = 0.5e-3\n[solver]\ngeometry = \"current\"\n",
    )
    .unwrap();
    let s = Scene::from_file(&path).unwrap();
    assert_eq!(
        s.get("crack.length"),
        Some(mpscrack::engine::scene::Value::Real(0.004))
    );
    assert_eq!(
        s.get("solver.geometry"),
        Some(mpscrack::engine::scene::Value::Integer(2))
    );
    assert_eq!(s.material, Scene::paper().material);
    std::fs::remove_dir_all(&dir).unwrap();
}
