//! Hard cases for the engine: each runs stably to its end with physically
//! sensible output, or is refused up front with an error naming the field;
//! never NaN, never a silent blow-up.
//!
//! The CI versions use small lattices (l0 = 1 mm, or 0.25 mm on a 12 mm
//! box) and short stop times; `cargo run --release --example hard_cases`
//! runs the full sweep and prints the table. Measured values quoted in the
//! tolerances come from `cargo test --release --test hard_cases --
//! --nocapture`, which prints them.

use mpscrack::engine::analysis::{Gate, Harmonics};
use mpscrack::engine::run::run;
use mpscrack::engine::scene::{Formulation, GeometricForm};
use mpscrack::engine::{EngineError, Scene, Simulation};
use proptest::prelude::*;

// ---------------------------------------------------------------------------
// Helpers
// ---------------------------------------------------------------------------

/// The paper's scene at l0 = 1 mm (51 x 101 particles), one thread.
fn paper_1mm() -> Scene {
    let mut s = Scene::paper().at_courant_0_3();
    s.mesh.spacing = 1e-3;
    s.solver.threads = 1;
    s
}

/// The paper's scene scaled for l0 = 1 mm: the drive at 0.25 MHz stands to
/// the stencil's cut-off (0.89 MHz at 1 mm) as 1 MHz does at 0.25 mm, so
/// the 2nd and 3rd harmonics propagate; the crack is 8 mm long (the paper's
/// 2 mm times 4), 40 mm below the drive, the second probe 20 mm below it.
fn scaled_harmonic_scene() -> Scene {
    let mut s = paper_1mm();
    s.drive.frequency = 0.25e6;
    s.drive.amplitude = 40e-9;
    s.crack.length = 8e-3;
    s.crack.x3 = 0.06;
    s.probe2.x3 = 0.04;
    s
}

/// A 12 mm x 12 mm box at l0 = 0.25 mm (49 x 49 particles): a 4 mm crack
/// 3 mm below the driven 8 mm aperture, probe A under it on the bottom face.
fn box_quarter_mm() -> Scene {
    let mut s = Scene::small_box().at_courant_0_3();
    s.solver.threads = 1;
    s
}

/// What a run showed.
#[derive(Debug, Clone)]
struct Stats {
    /// Largest |u1|, |u3| of any particle at any sample [m].
    max_u: f64,
    /// Range of E / E(first sample after the burst) - 1 over the later
    /// samples.
    drift: (f64, f64),
    /// Energy at the first sample after the burst [J/m].
    e0: f64,
    /// Range of the mean crack opening [m].
    opening: (f64, f64),
    /// Largest contact ratio after the faces first opened wider than the
    /// drive amplitude (0 if they never did).
    contact_after_opening: f64,
    /// Largest contact ratio of the run.
    max_contact: f64,
}

/// Runs `scene` to `stop`, sampling every `sample` seconds: every output
/// must be finite at every sample; the energy is measured from the first
/// sample after the burst plus one period (the driven face is then held:
/// no work is done on the body).
fn measure(scene: &Scene, stop: f64, sample: f64) -> Result<Stats, EngineError> {
    let mut sim = Simulation::new(scene, 0.0)?;
    measure_sim(&mut sim, scene, stop, sample)
}

fn measure_sim(
    sim: &mut Simulation,
    scene: &Scene,
    stop: f64,
    sample: f64,
) -> Result<Stats, EngineError> {
    let d = &scene.drive;
    let quiet = (d.cycles + 1.0) / d.frequency;
    let amp = d.amplitude.abs().max(1e-30);
    let mut st = Stats {
        max_u: 0.0,
        drift: (0.0, 0.0),
        e0: f64::NAN,
        opening: (f64::INFINITY, f64::NEG_INFINITY),
        contact_after_opening: 0.0,
        max_contact: 0.0,
    };
    let mut opened = false;
    let n = (stop / sample).round() as usize;
    for k in 1..=n {
        let t = k as f64 * sample;
        sim.advance_to(t, |_| {})?;
        let o = sim.outputs_at(t);
        let all = [
            o.probe[0],
            o.probe[1],
            o.probe2[0],
            o.probe2[1],
            o.opening,
            o.contact_ratio,
            o.drive_u3,
        ];
        assert!(all.iter().all(|x| x.is_finite()), "outputs at {t:e}: {o:?}");
        let (u1, u3) = sim.displacements();
        let m = u1
            .iter()
            .chain(u3.iter())
            .fold(0.0f64, |a, b| a.max(b.abs()));
        assert!(m.is_finite());
        st.max_u = st.max_u.max(m);
        st.opening = (st.opening.0.min(o.opening), st.opening.1.max(o.opening));
        st.max_contact = st.max_contact.max(o.contact_ratio);
        if opened {
            st.contact_after_opening = st.contact_after_opening.max(o.contact_ratio);
        }
        opened |= o.opening > amp;
        if t >= quiet {
            let e = sim.energy().total();
            assert!(e.is_finite() && e >= 0.0, "energy {e} at {t:e}");
            if st.e0.is_nan() {
                st.e0 = e;
            } else {
                let r = e / st.e0 - 1.0;
                st.drift = (st.drift.0.min(r), st.drift.1.max(r));
            }
        }
    }
    Ok(st)
}

/// The fields an error names (empty for errors that are not scene errors).
fn fields(e: &EngineError) -> Vec<&'static str> {
    match e {
        EngineError::Scene(s) => s.0.iter().map(|f| f.field).collect(),
        _ => Vec::new(),
    }
}

/// Asserts `scene` is refused at construction with an error naming `field`
/// whose text holds every needle; returns the message.
#[track_caller]
fn assert_refused(scene: &Scene, field: &str, needles: &[&str]) -> String {
    match Simulation::new(scene, 0.0) {
        Ok(_) => panic!("accepted; expected an error naming {field}"),
        Err(e) => {
            let text = e.to_string();
            assert!(fields(&e).contains(&field), "{field} not named: {text}");
            for n in needles {
                assert!(text.contains(n), "'{n}' not in: {text}");
            }
            text
        }
    }
}

fn harmonics_of(scene: &Scene, gate: Gate) -> (Harmonics, Harmonics) {
    let r = run(scene, gate.end, 2e-8, |_| {}).expect("stable");
    for o in &r.outputs {
        assert!(o.probe[1].is_finite() && o.probe2[1].is_finite());
    }
    let f0 = scene.drive.frequency;
    (r.harmonics(1, f0, gate), r.harmonics(0, f0, Gate::ALL))
}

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
// Anisotropy
// ---------------------------------------------------------------------------

/// Goal: strongly anisotropic, isotropic and barely positive definite
/// stiffnesses run stably; the ones formulation 1 cannot carry are refused
/// naming the field.
/// Setup: the paper's scene at l0 = 1 mm with the crack, 40 us (the wave
/// reaches the crack at ~20 us and the bottom at ~33 us).
/// Reference: formulation 1 needs C11 - 2 C55 >= 0, C33 - 2 C55 >= 0 and
/// (C11 - 2 C55)(C33 - 2 C55) >= C13^2 (else material.C55), and a positive
/// definite stiffness C13^2 < C11 C33 (else material.C13). The first
/// implies the second for C55 > 0, so a C13 just below sqrt(C11 C33) is
/// possible only with C55 -> 0: with C55 = 1e-3 C33 the closest is
/// C13 = 0.99888 sqrt(C11 C33) (used here); with the paper's C55 it is
/// 0.353 sqrt(C11 C33).
/// Tolerance: no blow-up; max |u| within (0.1, 5) A (measured 0.56-2.9 A);
/// the energy after the burst within 2e-3 of its first value (measured
/// within 2.8e-4; the penalty contact's bounded error).
#[test]
fn anisotropic_materials() {
    let cases: Vec<(&str, f64, f64, f64, f64)> = vec![
        // name, C11, C13, C33, C55 [GPa]
        ("C11/C33 = 50", 755.0, 8.0, 15.1, 6.5),
        ("C33/C11 = 50", 15.1, 8.0, 755.0, 6.5),
        ("C11 = C33", 125.5, 8.0, 125.5, 6.5),
        (
            "isotropic (formulation 1 at equality)",
            21.0,
            8.0,
            21.0,
            6.5,
        ),
        ("C13 < 0", 125.5, -8.0, 15.1, 6.5),
        ("barely positive definite", 125.5, f64::NAN, 15.1, 0.0151),
    ];
    for (name, c11, c13, c33, c55) in cases {
        let mut s = paper_1mm();
        let m = &mut s.material;
        m.C11 = c11 * 1e9;
        m.C33 = c33 * 1e9;
        m.C55 = c55 * 1e9;
        m.C13 = if c13.is_nan() {
            ((m.C11 - 2.0 * m.C55) * (m.C33 - 2.0 * m.C55)).sqrt() * (1.0 - 1e-12)
        } else {
            c13 * 1e9
        };
        let pd = m.C13 / (m.C11 * m.C33).sqrt();
        let st = measure(&s, 40e-6, 0.5e-6).unwrap_or_else(|e| panic!("{name}: {e}"));
        let a = s.drive.amplitude;
        println!(
            "{name}: C13 / sqrt(C11 C33) = {pd:.5}; max |u| = {:.2} A, drift [{:+.2e}, {:+.2e}]",
            st.max_u / a,
            st.drift.0,
            st.drift.1
        );
        assert!(st.max_u > 0.1 * a && st.max_u < 5.0 * a, "{name}: {st:?}");
        assert!(st.drift.0 > -2e-3 && st.drift.1 < 2e-3, "{name}: {st:?}");
    }
    // Just past formulation 1's condition: refused naming C55.
    let mut s = paper_1mm();
    s.material.C11 = 21e9;
    s.material.C33 = 21e9;
    s.material.C13 = 8e9 * (1.0 + 1e-9);
    assert_refused(&s, "material.C55", &["eq. (6) needs"]);
    let mut s = paper_1mm();
    s.material.C55 = 8e9;
    assert_refused(&s, "material.C55", &["C33 - 2 C55 >= 0"]);
    // Not positive definite: refused naming C13.
    let mut s = paper_1mm();
    s.material.C13 = 1.01 * (s.material.C11 * s.material.C33).sqrt();
    assert_refused(&s, "material.C13", &["not positive definite"]);
}

// ---------------------------------------------------------------------------
// Large drive, current configuration
// ---------------------------------------------------------------------------

/// Goal: a large drive with the current-configuration form opens the crack
/// wide, the contact re-engages, the run stays bounded, and the energy
/// after the burst is measured.
/// Setup: [`box_quarter_mm`] (l0 = 0.25 mm, where drive.amplitude is
/// limited to 0.05 l0 = 12.5 um), current form, 1 um and 10 um, 30 us
/// (the wave crosses the box every ~4 us).
/// Reference: the linearised form, whose energy changes only at grazing
/// contact transitions (measured within [-3.3e-4, +1.8e-4] here at any
/// amplitude: the linearised run is positively homogeneous).
/// Tolerance, from the measurement: the faces open to more than 1.5 A
/// (measured 3.2-3.7 A) and close again (contact ratio after the first
/// opening > 0.3, measured 0.75-0.90); max |u| below 4.5 A (measured
/// 3.3-3.4 A). The
/// current-configuration form is not energy conserving at large strain
/// (its forces are no gradient of a potential): after the burst its energy
/// changes by [-2.9e-4, +3.0e-4] (1 um) and [-4.5e-4, +1.0e-2] (10 um,
/// strain ~2 %) within 30 us (the contact energy taken, as the force, from
/// the current stretch |r| - rest; with the linearised stretch the 1 um
/// range read [-1.8e-3, +8.4e-5]), and keeps growing without the crack (+4.2e-2
/// at 10 um in 60 us, +9 % in 200 us). Asserted: drift within [-3e-3,
/// +3e-3] at 1 um and [-3e-3, +3e-2] at 10 um; 13 um refused naming
/// drive.amplitude.
#[test]
fn large_drive_in_the_current_configuration() {
    let mut lin = box_quarter_mm();
    lin.drive.amplitude = 10e-6;
    let st = measure(&lin, 30e-6, 0.25e-6).unwrap();
    println!("linearised, 10 um: {st:?}");
    assert!(st.drift.0 > -1e-3 && st.drift.1 < 1e-3, "{st:?}");
    for (amp, hi) in [(1e-6, 3e-3), (10e-6, 3e-2)] {
        let mut s = box_quarter_mm();
        s.solver.geometry = GeometricForm::Current;
        s.drive.amplitude = amp;
        let st = measure(&s, 30e-6, 0.25e-6).unwrap_or_else(|e| panic!("{amp}: {e}"));
        println!(
            "current, {:.0} um: max |u| {:.2} A, opening [{:.2}, {:.2}] A, contact after opening {:.2}, drift [{:+.2e}, {:+.2e}]",
            amp * 1e6,
            st.max_u / amp,
            st.opening.0 / amp,
            st.opening.1 / amp,
            st.contact_after_opening,
            st.drift.0,
            st.drift.1
        );
        assert!(st.opening.1 > 1.5 * amp, "{st:?}");
        assert!(st.contact_after_opening > 0.3, "{st:?}");
        assert!(st.max_u < 4.5 * amp, "{st:?}");
        assert!(st.drift.0 > -3e-3 && st.drift.1 < hi, "{amp}: {st:?}");
    }
    let mut s = box_quarter_mm();
    s.solver.geometry = GeometricForm::Current;
    s.drive.amplitude = 13e-6;
    assert_refused(&s, "drive.amplitude", &["allowed |A| <= 0.05 l0"]);
}

/// Goal: issue #6 with formulation 2 in the current configuration (the
/// Green-Lagrange energy of src/engine/hyper.rs): with a large drive the
/// crack opens wide, the contact re-engages, and the energy does not grow.
/// Setup: [`box_quarter_mm`], formulation 2, current form, 1 um and 10 um,
/// 30 us, with and without the crack. Reference: formulation 1's current
/// form in [`large_drive_in_the_current_configuration`] (+1.0e-2 at 10 um
/// with the crack and +3.1e-2 without, in 30 us) and formulation 2
/// linearised with the crack ([-1.2e-4, +4.3e-5] at any amplitude).
/// Tolerance, from the measurement: opening > 1.5 A (measured 3.08-3.10 A),
/// contact ratio after the first opening > 0.3 (measured 0.33 at 1 um, 0.41
/// at 10 um), max |u| < 4.5 A; the leapfrog energy after the burst within
/// [-5e-4, +5e-4] with the crack (measured [-9.8e-5, +3.5e-5] at 1 um and
/// [-2.0e-4, +1.1e-4] at 10 um: the contact transitions, as linearised) and
/// within 2e-5 (1 um; measured -1.5e-6) and 3e-4 (10 um; measured -9.7e-5)
/// without it. Without the crack what remains is the O(dt^2) difference
/// between the leapfrog energy and the scheme's conserved modified energy,
/// which moves as the nonlinearity shifts energy to higher frequencies (it
/// has one sign and scales with dt^2 and A^2); the corrected energy is
/// constant to 1.5e-7, see tests/engine_hyper.rs.
#[test]
fn large_drive_formulation_2_in_the_current_configuration() {
    for crack in [true, false] {
        for (amp, bound) in [(1e-6, 2e-5), (10e-6, 3e-4)] {
            let mut s = box_quarter_mm();
            s.solver.formulation = Formulation::Exact;
            s.solver.geometry = GeometricForm::Current;
            s.crack.enabled = crack;
            s.drive.amplitude = amp;
            let st = measure(&s, 30e-6, 0.25e-6).unwrap_or_else(|e| panic!("{amp}: {e}"));
            println!(
                "formulation 2 current, crack {crack}, {:.0} um: max |u| {:.2} A, opening [{:.2}, {:.2}] A, contact after opening {:.2}, drift [{:+.2e}, {:+.2e}]",
                amp * 1e6,
                st.max_u / amp,
                st.opening.0 / amp,
                st.opening.1 / amp,
                st.contact_after_opening,
                st.drift.0,
                st.drift.1
            );
            assert!(st.max_u < 4.5 * amp, "{st:?}");
            if crack {
                assert!(st.opening.1 > 1.5 * amp, "{st:?}");
                assert!(st.contact_after_opening > 0.3, "{st:?}");
                assert!(st.drift.0 > -5e-4 && st.drift.1 < 5e-4, "{amp}: {st:?}");
            } else {
                assert!(st.drift.0 > -bound && st.drift.1 < bound, "{amp}: {st:?}");
            }
        }
    }
}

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
    let s = paper_1mm();
    let st = measure(&s, 550e-6, 5e-6).unwrap();
    println!(
        "550 us at 1 mm: drift [{:+.3e}, {:+.3e}], max |u| {:.2} A",
        st.drift.0,
        st.drift.1,
        st.max_u / s.drive.amplitude
    );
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
    let mut s = paper_1mm();
    s.crack.angle = 30f64.to_radians();
    s.crack.penalty = 1.1;
    cases.push(("30 deg, k' = 1.1".into(), s));
    for (name, s) in cases {
        let st = measure(&s, 550e-6, 5e-6).unwrap();
        println!(
            "{name}: drift [{:+.3e}, {:+.3e}], max |u| {:.2} A",
            st.drift.0,
            st.drift.1,
            st.max_u / s.drive.amplitude
        );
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
    let mut s = paper_1mm();
    s.crack.angle = 30f64.to_radians();
    s.crack.penalty = 1.1;
    cases.push(("30 deg, k' = 1.1".into(), s));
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

// ---------------------------------------------------------------------------
// Randomised scenes
// ---------------------------------------------------------------------------

/// A valid scene on a small lattice: l0 in [1, 2] mm, a body of 12-30 mm,
/// an orthotropic material within formulation 1's condition (C11 / C33 in
/// [1/50, 50]), a crack of any angle inside it with k' <= 0.3, Courant
/// 0.03-0.6, either geometric form, mesh.radius 2.1 or in [2, 3), a drive
/// of 0.5-3 cycles whose period is 12-40 time steps (so the run is short),
/// amplitude up to 0.01 l0.
fn valid_scene() -> impl Strategy<Value = Scene> {
    (
        (1e-3..2e-3f64, 12..=30u32, 12..=30u32, any::<bool>()),
        (-1.0..1.0f64, 0.05..0.95f64, 0.0..1.0f64, 500.0..8000.0f64),
        (
            any::<bool>(),
            0.2..0.8f64,
            0.2..0.8f64,
            2.0..6.0f64,
            -3.1..3.1f64,
            0.0..1.0f64,
        ),
        (0.5..3.0f64, 12.0..40.0f64, -1.0..1.0f64, 0.2..1.0f64),
        (0.05..0.9f64, 1.5..3.0f64),
    )
        .prop_map(|(mesh, mat, crack, drive, solver)| {
            let mut s = Scene::paper();
            let (l0, wn, hn, current) = mesh;
            s.mesh.spacing = l0;
            s.geometry.width = wn as f64 * l0;
            s.geometry.height = hn as f64 * l0;
            s.solver.geometry = if current {
                GeometricForm::Current
            } else {
                GeometricForm::Linearised
            };
            s.solver.threads = 1;
            // Material: C33 = 15 GPa, C11 / C33 in [1/50, 50], C55 up to
            // its bound min(C11, C33) / 2, C13 anywhere within formulation
            // 1's bound.
            let (log_ratio, c55f, c13f, rho) = mat;
            let m = &mut s.material;
            m.density = rho;
            m.C33 = 15e9;
            m.C11 = m.C33 * 10f64.powf(1.7 * log_ratio);
            m.C55 = c55f * m.C11.min(m.C33) / 2.0;
            let bound = ((m.C11 - 2.0 * m.C55) * (m.C33 - 2.0 * m.C55)).sqrt();
            m.C13 = (2.0 * c13f - 1.0) * bound * (1.0 - 1e-9);
            let (on, fx, fz, len_l0, angle, k) = crack;
            let (w, h) = (s.geometry.width, s.geometry.height);
            s.crack.enabled = on;
            s.crack.x1 = fx * w;
            s.crack.x3 = fz * h;
            // Long enough to cut, short enough to stay inside: at most
            // 0.4 of the smaller side.
            s.crack.length = (len_l0 * l0).min(0.4 * w.min(h)).max(2.0 * l0);
            s.crack.angle = angle;
            // k' <= 0.3 and Courant <= 0.6: stiffer contact pumps energy at
            // the contact transitions (see
            // stiff_penalty_keeps_the_energy_bounded_on_a_long_run).
            s.crack.penalty = 0.3 * k;
            let (cycles, period_steps, amp, width) = drive;
            s.solver.courant = solver.0 * 0.6 / 0.9;
            s.mesh.radius = if solver.1 < 2.0 { 2.1 } else { solver.1 };
            s.drive.cycles = cycles;
            s.drive.frequency = 1.0 / (period_steps * s.time_step());
            s.drive.amplitude = amp * 0.01 * l0;
            s.drive.width = (width * w).max(l0);
            s.drive.x1 = w / 2.0;
            s.probe.x1 = w / 2.0;
            s.probe.x3 = 0.0;
            s.probe2.x1 = fx * w;
            s.probe2.x3 = h / 2.0;
            s
        })
        .prop_filter("the crack must fit (valid scenes only)", |s| {
            s.validate().is_ok()
        })
}

/// One field broken in one way, with the field the error must name.
fn broken_scene() -> impl Strategy<Value = (Scene, &'static str)> {
    let breaks: Vec<(&'static str, f64)> = vec![
        ("material.density", -1.0),
        ("material.density", f64::NAN),
        ("material.C11", 0.0),
        ("material.C11", f64::INFINITY),
        ("material.C33", -15e9),
        ("material.C55", -1.0),
        ("material.C55", 60e9),
        ("material.C13", 1e13),
        ("material.C13", f64::NEG_INFINITY),
        ("geometry.width", 0.0),
        ("geometry.height", -0.1),
        ("crack.length", 1e-4),
        ("crack.penalty", -0.1),
        ("crack.penalty", 2.5),
        ("crack.angle", 4.0),
        ("crack.x1", 1.0),
        ("crack.x3", f64::NAN),
        ("drive.amplitude", 1e-3),
        ("drive.frequency", 0.0),
        ("drive.cycles", 0.0),
        ("drive.cycles", 2000.0),
        ("drive.width", -1e-3),
        ("drive.x1", 1.0),
        ("probe.x1", -0.5),
        ("probe.x3", 2.0),
        ("probe2.x3", -1.0),
        ("probe.gateEnd", 2000.0),
        ("probe2.gateEnd", 0.0),
        ("mesh.spacing", -1e-4),
        ("mesh.spacing", 0.05),
        ("mesh.radius", 1.0),
        ("mesh.radius", 5.0),
        ("solver.courant", 0.0),
        ("solver.courant", 3.0),
    ];
    (valid_scene(), proptest::sample::select(breaks)).prop_map(|(mut s, (field, x))| {
        s.set(field, mpscrack::engine::scene::Value::Real(x))
            .unwrap();
        // Crack fields are checked only for a scene with the crack.
        s.crack.enabled |= field.starts_with("crack.");
        // The field the error names: the one broken (a probe outside the
        // body by the coordinate that is out).
        (s, field)
    })
}

proptest! {
    #![proptest_config(ProptestConfig {
        cases: 16,
        failure_persistence: None,
        .. ProptestConfig::default()
    })]

    /// Goal: randomised valid scenes never give NaN and keep their energy
    /// bounded; a scene the stability check refuses names solver.courant
    /// or crack.penalty.
    /// Setup: [`valid_scene`] (small lattices, both forms, any crack
    /// angle), run for the burst plus 300 steps, sampled every 10 steps.
    /// Reference: the energy one period after the burst.
    /// Tolerance: every output finite; max |u| below 20 A; the energy
    /// within 5e-2 of its first value after the burst (contact error and
    /// the current form's O(strain) drift, both ~1e-3 at these amplitudes;
    /// see the printed values).
    #[test]
    fn random_valid_scenes_stay_finite_and_bounded(s in valid_scene()) {
        let dt = s.time_step();
        let stop = ((s.drive.cycles + 1.0) / s.drive.frequency + 300.0 * dt).max(50.0 * dt);
        match Simulation::new(&s, 0.0) {
            Err(e) => {
                let f = fields(&e);
                prop_assert!(
                    f.contains(&"solver.courant") || f.contains(&"crack.penalty"),
                    "a valid scene refused: {e}"
                );
            }
            Ok(mut sim) => {
                let st = measure_sim(&mut sim, &s, stop, 10.0 * dt)
                    .map_err(|e| TestCaseError::fail(format!("{e}")))?;
                let a = s.drive.amplitude.abs();
                println!(
                    "{} x {} particles, {:?}, crack {} (angle {:.2}, k' {:.2}), C11/C33 {:.3}: max |u| {:.2} A, drift [{:+.2e}, {:+.2e}]",
                    sim.lattice().nx, sim.lattice().nz, s.solver.geometry, s.crack.enabled,
                    s.crack.angle, s.crack.penalty, s.material.C11 / s.material.C33,
                    st.max_u / a, st.drift.0, st.drift.1
                );
                prop_assert!(st.max_u < 20.0 * a + 1e-30, "{st:?}");
                if st.e0 > 0.0 {
                    prop_assert!(st.drift.0 > -5e-2 && st.drift.1 < 5e-2, "{st:?}");
                }
            }
        }
    }

    /// Goal: a scene with one bad field is always refused with an error
    /// naming that field. Setup: [`broken_scene`]. Reference: the field
    /// broken. Tolerance: exact field name.
    #[test]
    fn random_invalid_scenes_name_the_field((s, field) in broken_scene()) {
        let e = s.validate().err();
        let via_new = Simulation::new(&s, 0.0).err();
        prop_assert!(e.is_some() && via_new.is_some(), "{field}: accepted");
        let named: Vec<_> = e.unwrap().0.iter().map(|f| f.field).collect();
        prop_assert!(named.contains(&field), "{field} not in {named:?}");
        prop_assert!(fields(&via_new.unwrap()).contains(&field));
    }
}
