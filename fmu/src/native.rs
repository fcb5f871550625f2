//! `fmu native`: a scene run on the engine directly, beside the FMU: the
//! same probe.csv and summary.json as `fmu run`, without loading the FMU
//! (for inspecting the engine, and for scene files with options the FMU
//! does not expose, such as periodic strips).

use std::collections::BTreeMap;
use std::path::Path;
use std::time::Instant;

use anyhow::{bail, Context, Result};
use indicatif::ProgressBar;
use model_description::{DEFAULT_STEP_SIZE, DEFAULT_STOP_TIME};
use mpscrack::engine::scene::{Value, PARAMETER_NAMES};
use mpscrack::engine::{Outputs, Scene};

use crate::runner::{bar_style, write_outputs, Experiment, Run, Summary, OUTPUTS};

/// Apply NAME=VALUE assignments to a scene, typed by the parameter's
/// current value.
pub(crate) fn apply(scene: &mut Scene, exp: &Experiment) -> Result<()> {
    for a in &exp.sets {
        let current = scene
            .get(&a.name)
            .with_context(|| format!("'{}' is not a scene parameter", a.name))?;
        let v = a.value.trim();
        let value = match current {
            Value::Real(_) => Value::Real(
                v.parse()
                    .with_context(|| format!("{}: '{v}' is not a number", a.name))?,
            ),
            Value::Integer(_) => Value::Integer(
                v.parse()
                    .with_context(|| format!("{}: '{v}' is not an integer", a.name))?,
            ),
            Value::Boolean(_) => Value::Boolean(match v {
                "true" | "1" => true,
                "false" | "0" => false,
                _ => bail!("{}: '{v}' is not true/false/1/0", a.name),
            }),
        };
        scene
            .set(&a.name, value)
            .map_err(|e| anyhow::anyhow!("{e}"))?;
    }
    Ok(())
}

/// The value of the recorded output `name` (one of [`OUTPUTS`]) in `o`.
pub(crate) fn output(o: &Outputs, name: &str) -> f64 {
    match name {
        "probe.u1" => o.probe[0],
        "probe.u3" => o.probe[1],
        "probe2.u1" => o.probe2[0],
        "probe2.u3" => o.probe2[1],
        "crack.opening" => o.opening,
        "crack.contactRatio" => o.contact_ratio,
        "crack.frictionEnergy" => o.friction_energy,
        _ => o.drive_u3,
    }
}

/// Every parameter of `scene` by name, as summary.json lists them.
pub(crate) fn parameters(scene: &Scene) -> BTreeMap<String, serde_json::Value> {
    PARAMETER_NAMES
        .iter()
        .filter_map(|&n| {
            scene.get(n).map(|v| {
                let j = match v {
                    Value::Real(x) => serde_json::json!(x),
                    Value::Integer(i) => serde_json::json!(i),
                    Value::Boolean(b) => serde_json::json!(b),
                };
                (n.to_string(), j)
            })
        })
        .collect()
}

/// `fmu native [--scene FILE] [--set ...] --out DIR`.
pub fn native(scene_file: Option<&Path>, exp: &Experiment, out: &Path) -> Result<Summary> {
    let mut scene = match scene_file {
        Some(p) => Scene::from_file(p).map_err(|e| anyhow::anyhow!("{e}"))?,
        None => Scene::default(),
    };
    apply(&mut scene, exp)?;
    let stop = exp.stop_time.unwrap_or(DEFAULT_STOP_TIME);
    let h = exp.step.unwrap_or(DEFAULT_STEP_SIZE);
    let bar = ProgressBar::new(1000)
        .with_style(bar_style())
        .with_prefix("native");
    let start = Instant::now();
    let rec =
        mpscrack::engine::run::run(&scene, stop, h, |f| bar.set_position((f * 1000.0) as u64))
            .map_err(|e| anyhow::anyhow!("{e}"))?;
    bar.finish_and_clear();
    for n in &rec.notes {
        eprintln!("note: {n}");
    }
    for w in &rec.advice {
        eprintln!("advice: {w}");
    }
    let column = |name: &str| -> Vec<f64> { rec.outputs.iter().map(|o| output(o, name)).collect() };
    let parameters = parameters(&scene);
    let run = Run {
        time: (0..rec.outputs.len()).map(|k| k as f64 * h).collect(),
        columns: OUTPUTS.iter().map(|n| column(n)).collect(),
        stop_time: stop,
        step: h,
        particles: rec.particles.min(i32::MAX as usize) as i32,
        time_step: rec.dt,
        stability_limit: rec.stability_limit,
        init_seconds: start.elapsed().as_secs_f64() - rec.wall_seconds,
        wall_seconds: rec.wall_seconds,
        parameters,
    };
    let s = write_outputs(&run, out)?;
    eprintln!(
        "native: {} particles, {} steps in {:.1} s ({:.3e} particle updates/s); wrote {}/{{probe.csv,summary.json}}",
        s.particles,
        s.steps,
        s.wall_seconds,
        s.particle_updates_per_second,
        out.display()
    );
    Ok(s)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::runner::Assignment;

    /// A native run of a small scene writes one CSV row per communication
    /// point and a summary that reads its parameters back.
    #[test]
    fn native_run_writes_its_record() {
        let dir = std::env::temp_dir().join(format!("mpscrack-native-{}", std::process::id()));
        let exp = Experiment {
            sets: vec![
                "mesh.spacing=2e-3".parse::<Assignment>().unwrap(),
                "crack.enabled=false".parse().unwrap(),
            ],
            stop_time: Some(1e-6),
            step: Some(1e-7),
        };
        let s = native(None, &exp, &dir).unwrap();
        assert_eq!(s.particles, 26 * 51);
        assert_eq!(s.parameters["mesh.spacing"], serde_json::json!(2e-3));
        let csv = std::fs::read_to_string(dir.join("probe.csv")).unwrap();
        assert_eq!(csv.lines().count(), 1 + 11);
        let bad = Experiment {
            sets: vec!["mesh.spacing=abc".parse().unwrap()],
            ..exp
        };
        assert!(native(None, &bad, &dir)
            .unwrap_err()
            .to_string()
            .contains("mesh.spacing"));
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
