//! `fmu run`: one co-simulation of the FMU, its record, probe.csv and
//! summary.json.

use std::collections::BTreeMap;
use std::io::Write;
use std::path::Path;
use std::time::Instant;

use anyhow::{bail, Context, Result};
use indicatif::{ProgressBar, ProgressStyle};
use mpscrack::engine::analysis::{harmonics, Gate};
use serde::Serialize;

use crate::importer::{Fmu, Instance, Status};
use crate::snapshots::{Recorder, Snapshots};

/// The outputs recorded at every communication point, in CSV column order.
pub const OUTPUTS: [&str; 7] = [
    "probe.u1",
    "probe.u3",
    "probe2.u1",
    "probe2.u3",
    "crack.opening",
    "crack.contactRatio",
    "drive.u3",
];

/// A `NAME=VALUE` assignment from the command line.
#[derive(Debug, Clone, PartialEq)]
pub struct Assignment {
    pub name: String,
    pub value: String,
}

impl std::str::FromStr for Assignment {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        match s.split_once('=') {
            Some((n, v)) if !n.trim().is_empty() => Ok(Assignment {
                name: n.trim().to_string(),
                value: v.to_string(),
            }),
            _ => Err(format!("'{s}' is not NAME=VALUE")),
        }
    }
}

/// What to simulate.
#[derive(Debug, Clone)]
pub struct Experiment {
    pub sets: Vec<Assignment>,
    /// Default: the DefaultExperiment's stopTime.
    pub stop_time: Option<f64>,
    /// Communication step; default: the DefaultExperiment's stepSize.
    pub step: Option<f64>,
}

/// The result of one run.
#[derive(Debug, Clone)]
pub struct Run {
    /// Communication points t_k = k h (the last one is the stop time).
    pub time: Vec<f64>,
    /// One column per [`OUTPUTS`] entry, sampled at `time`.
    pub columns: Vec<Vec<f64>>,
    pub stop_time: f64,
    pub step: f64,
    pub particles: i32,
    pub time_step: f64,
    pub stability_limit: f64,
    /// fmi2Instantiate .. fmi2ExitInitializationMode [s].
    pub init_seconds: f64,
    /// The fmi2DoStep loop [s].
    pub wall_seconds: f64,
    /// Every parameter's value as the FMU reports it after initialization.
    pub parameters: BTreeMap<String, serde_json::Value>,
}

impl Run {
    pub fn column(&self, name: &str) -> &[f64] {
        let i = OUTPUTS
            .iter()
            .position(|n| *n == name)
            .unwrap_or_else(|| panic!("{name} is not recorded"));
        &self.columns[i]
    }

    fn real(&self, name: &str) -> Result<f64> {
        self.parameters
            .get(name)
            .and_then(|v| v.as_f64())
            .with_context(|| format!("parameter {name} was not read back"))
    }

    /// Number of internal steps: round(T / solver.timeStep).
    pub fn steps(&self) -> u64 {
        (self.stop_time / self.time_step).round() as u64
    }
}

/// The progress bar style used for runs.
pub fn bar_style() -> ProgressStyle {
    ProgressStyle::with_template(
        "{prefix:>14} [{bar:40.cyan/blue}] {percent:>3}% {msg} (elapsed {elapsed}, eta {eta})",
    )
    .expect("a valid template")
    .progress_chars("=> ")
}

fn json_value(v: &crate::importer::Value) -> serde_json::Value {
    use crate::importer::Value;
    match v {
        Value::Real(x) => serde_json::json!(x),
        Value::Integer(i) => serde_json::json!(i),
        Value::Boolean(b) => serde_json::json!(b),
        Value::String(s) => serde_json::json!(s),
    }
}

fn apply_sets(inst: &Instance<'_>, sets: &[Assignment]) -> Result<()> {
    let md = inst.fmu().model_description();
    for a in sets {
        let v = md.variable(&a.name).map_err(|e| {
            let names: Vec<&str> = md
                .variables
                .iter()
                .filter(|v| matches!(v.causality.as_str(), "parameter" | "input"))
                .map(|v| v.name.as_str())
                .collect();
            anyhow::anyhow!("--set {}: {e}; settable: {}", a.name, names.join(", "))
        })?;
        let value = v.parse_value(&a.value)?;
        inst.set(&a.name, &value)
            .with_context(|| format!("--set {}={}", a.name, a.value))?;
    }
    Ok(())
}

/// Runs the experiment on a new instance called `name` of `fmu`, ticking
/// `bar` once per communication step (its length is set here). FMU messages
/// are printed above the bar.
pub fn simulate(fmu: &Fmu, name: &str, exp: &Experiment, bar: &ProgressBar) -> Result<Run> {
    let md = fmu.model_description();
    let de = md.default_experiment;
    let stop_time = exp
        .stop_time
        .or(de.stop_time)
        .context("no --stop-time and no DefaultExperiment stopTime")?;
    let step = exp
        .step
        .or(de.step_size)
        .context("no --step and no DefaultExperiment stepSize")?;
    let start_time = de.start_time.unwrap_or(0.0);
    if !(step > 0.0 && step.is_finite()) {
        bail!("the communication step must be positive, not {step}");
    }
    if !(stop_time > start_time && stop_time.is_finite()) {
        bail!("the stop time {stop_time} s must be after the start time {start_time} s");
    }
    let n = ((stop_time - start_time) / step - 1e-9).ceil().max(1.0) as usize;

    let t_init = Instant::now();
    let inst = fmu.instantiate_default(name).context("fmi2Instantiate")?;
    {
        let bar = bar.clone();
        // Above the bar; suspend also prints when the bar is hidden (stderr
        // not a terminal), where println would drop the line.
        // Errors are not echoed: they come back in the ImportError.
        inst.on_message(move |r| {
            if r.status() < Status::Error {
                bar.suspend(|| eprintln!("{r}"))
            }
        });
    }
    apply_sets(&inst, &exp.sets)?;
    inst.setup_experiment(start_time, Some(stop_time))?;
    inst.enter_initialization_mode()?;
    inst.exit_initialization_mode()?;
    let init_seconds = t_init.elapsed().as_secs_f64();

    let particles = inst.get_integer("mesh.particles")?;
    let time_step = inst.get_real("solver.timeStep")?;
    let stability_limit = inst.get_real("solver.stabilityLimit")?;
    let mut parameters = BTreeMap::new();
    for v in &md.variables {
        if v.causality == "parameter" || v.causality == "input" {
            parameters.insert(v.name.clone(), json_value(&inst.get(&v.name)?));
        }
    }

    let vrs: Vec<_> = OUTPUTS
        .iter()
        .map(|o| inst.real_vr(o))
        .collect::<Result<_, _>>()?;
    let mut row = [0.0; OUTPUTS.len()];
    let mut time = Vec::with_capacity(n + 1);
    let mut columns = vec![Vec::with_capacity(n + 1); OUTPUTS.len()];
    let mut record = |t: f64, row: &[f64]| {
        time.push(t);
        for (c, &x) in columns.iter_mut().zip(row) {
            c.push(x);
        }
    };
    inst.get_reals_vr(&vrs, &mut row)?;
    record(start_time, &row);

    bar.set_length(n as u64);
    bar.set_position(0);
    bar.set_message(format!("{particles} particles"));
    bar.reset_elapsed();
    bar.reset_eta();
    let t_run = Instant::now();
    let at = |k: usize| (start_time + k as f64 * step).min(stop_time);
    for k in 0..n {
        let (t0, t1) = (at(k), if k + 1 == n { stop_time } else { at(k + 1) });
        inst.do_step(t0, t1 - t0)
            .with_context(|| format!("at t = {t0:e} s"))?;
        inst.get_reals_vr(&vrs, &mut row)?;
        record(t1, &row);
        bar.inc(1);
    }
    let wall_seconds = t_run.elapsed().as_secs_f64();
    inst.terminate()?;
    drop(inst);
    bar.finish();

    Ok(Run {
        time,
        columns,
        stop_time,
        step,
        particles,
        time_step,
        stability_limit,
        init_seconds,
        wall_seconds,
        parameters,
    })
}

/// DIR/probe.csv: `time,<OUTPUTS>`, one row per communication point.
pub fn write_csv(run: &Run, path: &Path) -> Result<()> {
    let f = std::fs::File::create(path).with_context(|| format!("creating {}", path.display()))?;
    let mut w = std::io::BufWriter::new(f);
    writeln!(w, "time,{}", OUTPUTS.join(","))?;
    for (k, t) in run.time.iter().enumerate() {
        write!(w, "{t:e}")?;
        for c in &run.columns {
            write!(w, ",{:e}", c[k])?;
        }
        writeln!(w)?;
    }
    w.flush()?;
    Ok(())
}

/// The time window a level was read in.
#[derive(Debug, Clone, Serialize)]
pub struct GateInfo {
    /// "whole record" or "before bottom echo".
    pub kind: &'static str,
    /// Gate end [s]; absent for the whole record.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub end: Option<f64>,
    /// Why this gate.
    pub note: String,
    #[serde(skip)]
    pub gate: Gate,
}

impl GateInfo {
    pub fn label(&self) -> String {
        match self.end {
            Some(e) => format!("t < {:.2} µs", e * 1e6),
            None => "whole record".into(),
        }
    }
}

/// Harmonic levels of one probe record.
#[derive(Debug, Clone, Serialize)]
pub struct Levels {
    pub h2_db: f64,
    pub h3_db: f64,
    pub band2_max_db: f64,
    pub band3_max_db: f64,
    pub gate: GateInfo,
}

/// The gate for each analysed record: probe A the whole record; probe2 up
/// to one period before its bottom echo, when the record reaches that time.
pub fn gate_for(run: &Run, output: &str) -> Result<GateInfo> {
    if output != "probe2.u3" {
        return Ok(GateInfo {
            kind: "whole record",
            end: None,
            note: "the whole record (probe A is not gated)".into(),
            gate: Gate::ALL,
        });
    }
    let height = run.real("geometry.height")?;
    let x3 = run.real("probe2.x3")?;
    let c = (run.real("material.C33")? / run.real("material.density")?).sqrt();
    let f0 = run.real("drive.frequency")?;
    let t_end = *run.time.last().expect("at least t = 0");
    Ok(match Gate::before_bottom_echo(height, x3, c, f0) {
        Some(g) if g.end <= t_end => GateInfo {
            kind: "before bottom echo",
            end: Some(g.end),
            note: format!(
                "(height + probe2.x3) / sqrt(C33/rho) - 1/f = {:.3} µs",
                g.end * 1e6
            ),
            gate: g,
        },
        Some(g) => GateInfo {
            kind: "whole record",
            end: None,
            note: format!(
                "the record ends at {:.3} us, before the gate end {:.3} µs",
                t_end * 1e6,
                g.end * 1e6
            ),
            gate: Gate::ALL,
        },
        None => GateInfo {
            kind: "whole record",
            end: None,
            note: "probe2 is at the bottom face: its bottom echo is not separable".into(),
            gate: Gate::ALL,
        },
    })
}

/// Levels of `output` (probe.u3 or probe2.u3) with its gate.
pub fn levels(run: &Run, output: &str) -> Result<Levels> {
    let gate = gate_for(run, output)?;
    let f0 = run.real("drive.frequency")?;
    let h = harmonics(run.column(output), run.time[0], run.step, f0, gate.gate);
    Ok(Levels {
        h2_db: h.h2_db,
        h3_db: h.h3_db,
        band2_max_db: h.band2_max_db,
        band3_max_db: h.band3_max_db,
        gate,
    })
}

/// summary.json.
#[derive(Debug, Clone, Serialize)]
pub struct Summary {
    pub particles: i32,
    pub steps: u64,
    #[serde(rename = "timeStep")]
    pub time_step: f64,
    #[serde(rename = "stabilityLimit")]
    pub stability_limit: f64,
    #[serde(rename = "stopTime")]
    pub stop_time: f64,
    #[serde(rename = "communicationStep")]
    pub communication_step: f64,
    /// The fmi2DoStep loop only (initialization in `init_seconds`).
    pub wall_seconds: f64,
    pub init_seconds: f64,
    /// particles * steps / wall_seconds.
    pub particle_updates_per_second: f64,
    #[serde(rename = "probe.u3")]
    pub probe_u3: Levels,
    #[serde(rename = "probe2.u3")]
    pub probe2_u3: Levels,
    pub parameters: BTreeMap<String, serde_json::Value>,
}

pub fn summarise(run: &Run) -> Result<Summary> {
    let steps = run.steps();
    Ok(Summary {
        particles: run.particles,
        steps,
        time_step: run.time_step,
        stability_limit: run.stability_limit,
        stop_time: run.stop_time,
        communication_step: run.step,
        wall_seconds: run.wall_seconds,
        init_seconds: run.init_seconds,
        particle_updates_per_second: run.particles as f64 * steps as f64 / run.wall_seconds,
        probe_u3: levels(run, "probe.u3")?,
        probe2_u3: levels(run, "probe2.u3")?,
        parameters: run.parameters.clone(),
    })
}

/// Writes DIR/probe.csv and DIR/summary.json; returns the summary.
pub fn write_outputs(run: &Run, dir: &Path) -> Result<Summary> {
    std::fs::create_dir_all(dir).with_context(|| format!("creating {}", dir.display()))?;
    write_csv(run, &dir.join("probe.csv"))?;
    let s = summarise(run)?;
    let path = dir.join("summary.json");
    let mut text = serde_json::to_string_pretty(&s)?;
    text.push('\n');
    std::fs::write(&path, text).with_context(|| format!("writing {}", path.display()))?;
    Ok(s)
}

/// Opens the FMU at `path`, with a hint when it has not been built.
pub fn open_fmu(path: &Path) -> Result<Fmu> {
    if !path.exists() {
        bail!(
            "no FMU at {}: build it first with `cargo run --profile tool -p fmu -- build`{}",
            path.display(),
            if path == crate::package::default_fmu_path() {
                String::new()
            } else {
                format!(" --out {}", path.display())
            }
        );
    }
    Fmu::open(path).with_context(|| format!("loading {}", path.display()))
}

/// `fmu run`: through the FMU at `fmu_path`, or with `snapshots` on the
/// engine in process (the same scene and communication points, the same
/// probe outputs; [`crate::snapshots`]), writing the frames too.
pub fn run(
    fmu_path: &Path,
    exp: &Experiment,
    out: &Path,
    snapshots: Option<&Snapshots>,
) -> Result<Summary> {
    let bar = ProgressBar::new(1)
        .with_style(bar_style())
        .with_prefix("run");
    let (run, frames) = match snapshots {
        None => (simulate(&open_fmu(fmu_path)?, "run", exp, &bar)?, None),
        Some(opts) => {
            let stop = exp
                .stop_time
                .unwrap_or(model_description::DEFAULT_STOP_TIME);
            opts.check(stop)?;
            let mut rec = Recorder::new(
                opts,
                opts.dir.clone(),
                model_description::DEFAULT_START_TIME,
            );
            let run = crate::snapshots::simulate(exp, &bar, &mut rec)?;
            (run, Some(rec.finish(None)?))
        }
    };
    let s = write_outputs(&run, out)?;
    println!(
        "{} particles, {} steps of {:.4e} s (stability limit {:.4e} s) in {:.2} s: {:.3e} particle updates/s",
        s.particles, s.steps, s.time_step, s.stability_limit, s.wall_seconds, s.particle_updates_per_second
    );
    for (name, l) in [("probe.u3", &s.probe_u3), ("probe2.u3", &s.probe2_u3)] {
        println!(
            "{name:>10}: h2 {:7.2} dB, h3 {:7.2} dB, band max 2f {:7.2} dB, 3f {:7.2} dB ({})",
            l.h2_db,
            l.h3_db,
            l.band2_max_db,
            l.band3_max_db,
            l.gate.label()
        );
    }
    println!(
        "wrote {} and {}",
        out.join("probe.csv").display(),
        out.join("summary.json").display()
    );
    if let Some(f) = &frames {
        crate::snapshots::report(f);
    }
    Ok(s)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn assignments_split_at_the_first_equals_sign() {
        let a: Assignment = "scene.file=a=b.toml".parse().unwrap();
        assert_eq!(
            (a.name.as_str(), a.value.as_str()),
            ("scene.file", "a=b.toml")
        );
        assert!("novalue".parse::<Assignment>().is_err());
        assert!("=1".parse::<Assignment>().is_err());
    }
}
