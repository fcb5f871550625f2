//! Hard cases for the engine: each runs stably to its end with physically
//! sensible output, or is refused up front with an error naming the field;
//! never NaN, never a silent blow-up.
//!
//! The CI versions use small lattices (l0 = 1 mm, or 0.25 mm on a 12 mm
//! box) and short stop times; `cargo run --release --example hard_cases`
//! runs the full sweep and prints the table. Measured values quoted in the
//! tolerances come from `cargo test --release --test hard_cases --
//! --nocapture`, which prints them.
//!
//! By what they test: `limits` (the Courant number, the penalty factor,
//! a blow-up), `materials`, `large_drive`, `geometry`, `long_run`,
//! `random` (proptest scenes).

mod geometry;
mod large_drive;
mod limits;
mod long_run;
mod materials;
mod random;

use mpscrack::engine::analysis::{Gate, Harmonics};
use mpscrack::engine::run::run;
use mpscrack::engine::{EngineError, Scene, Simulation};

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
