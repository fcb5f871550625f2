//! Running a scene to a stop time and recording its outputs: what the
//! native command, the tests and the reports share.

use super::analysis::{harmonics, Gate, Harmonics};
use super::solver::{EngineError, Outputs, Simulation};
use super::Scene;
use std::time::Instant;

/// The sampled outputs of a run.
#[derive(Debug, Clone)]
pub struct Record {
    /// Sample interval [s]; sample n is at n * sample.
    pub sample: f64,
    pub outputs: Vec<Outputs>,
    pub particles: usize,
    pub steps: u64,
    pub dt: f64,
    pub stability_limit: f64,
    pub wall_seconds: f64,
    /// Advice on the scene (see [`Simulation::advice`]).
    pub advice: Vec<String>,
    /// What the build chose on its own (the automatic spacing).
    pub notes: Vec<String>,
}

impl Record {
    /// The probe u3 record (probe 0 = A, 1 = probe2).
    pub fn probe_u3(&self, probe: usize) -> Vec<f64> {
        self.outputs
            .iter()
            .map(|o| if probe == 0 { o.probe[1] } else { o.probe2[1] })
            .collect()
    }

    /// Particle updates per wall-clock second.
    pub fn updates_per_second(&self) -> f64 {
        self.particles as f64 * self.steps as f64 / self.wall_seconds.max(1e-12)
    }

    /// Harmonic levels of a probe's u3 within a gate.
    pub fn harmonics(&self, probe: usize, f0: f64, gate: Gate) -> Harmonics {
        harmonics(&self.probe_u3(probe), 0.0, self.sample, f0, gate)
    }
}

/// Run `scene` from t = 0 to `stop`, sampling every `sample` seconds (the
/// first sample at t = 0); `progress` gets the fraction done.
pub fn run(
    scene: &Scene,
    stop: f64,
    sample: f64,
    progress: impl FnMut(f64),
) -> Result<Record, EngineError> {
    run_with(scene, stop, sample, |_| {}, progress)
}

/// [`run`] with `configure` applied to the simulation before the first
/// step (the reports' measurements: e.g. every row computed).
pub fn run_with(
    scene: &Scene,
    stop: f64,
    sample: f64,
    configure: impl FnOnce(&mut Simulation),
    mut progress: impl FnMut(f64),
) -> Result<Record, EngineError> {
    if !(sample > 0.0 && stop >= 0.0 && stop.is_finite()) {
        return Err(EngineError::Usage(format!(
            "need sample > 0 and a finite stop >= 0, got sample {sample} s, stop {stop} s"
        )));
    }
    let mut sim = Simulation::new(scene, 0.0)?;
    configure(&mut sim);
    let n = (stop / sample + 1e-9).floor() as usize;
    let mut outputs = Vec::with_capacity(n + 1);
    outputs.push(sim.outputs_at(0.0));
    let start = Instant::now();
    for k in 1..=n {
        let t = k as f64 * sample;
        sim.advance_to(t, |_| {})?;
        outputs.push(sim.outputs_at(t));
        progress(k as f64 / n as f64);
    }
    Ok(Record {
        sample,
        outputs,
        particles: sim.particles(),
        steps: sim.steps(),
        dt: sim.dt(),
        stability_limit: sim.stability_limit(),
        wall_seconds: start.elapsed().as_secs_f64(),
        advice: sim.advice().to_vec(),
        notes: sim.notes().to_vec(),
    })
}
