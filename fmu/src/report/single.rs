//! Single precision: the linearised ladders of the formulations with a
//! single-precision sweep (1 and 3) again with the state in f32, and its
//! section (the precision's effect beside the discretisation error).

use std::fmt::Write as _;

use anyhow::Result;
use mpscrack::engine::analysis::Gate;
use mpscrack::engine::scene::{Formulation, GeometricForm};

use super::measure::{measures, run_paper, waveform_error, PaperRun, Reference, Runs, Spec};
use super::{mm, Plan};

/// Whether formulation `f` sweeps in single precision (the engine refuses
/// formulation 2).
pub(super) fn has_single(f: Formulation) -> bool {
    matches!(f, Formulation::Paper | Formulation::HighOrder)
}

/// The rungs each formulation with a single-precision sweep ran in its
/// linearised ladder, again in single precision, with and without the
/// crack.
pub(super) fn runs(plan: &Plan, runs: &Runs) -> Result<Vec<PaperRun>> {
    let stop = plan.stop;
    let mut single_runs: Vec<PaperRun> = Vec::new();
    for &f in plan.formulations.iter().filter(|f| has_single(f.1)) {
        let rungs: Vec<f64> = runs
            .ladder_of(f, GeometricForm::Linearised, true)
            .iter()
            .map(|r| r.spec.l0)
            .collect();
        for l0 in rungs {
            for crack in [true, false] {
                let spec = Spec {
                    single: true,
                    ..plan.spec(l0, crack, GeometricForm::Linearised, f)
                };
                let r = run_paper(&spec, stop).map_err(|e| {
                    anyhow::anyhow!("formulation {}, single precision, l0 = {l0}: {e}", f.0)
                })?;
                single_runs.push(r);
            }
        }
    }
    Ok(single_runs)
}

/// The single-precision runs of formulation `f`.
pub(super) fn of(single: &[PaperRun], f: (i32, Formulation)) -> Vec<&PaperRun> {
    single.iter().filter(|r| r.spec.formulation == f).collect()
}

/// The section's heading and what its tables show.
pub(super) fn heading() -> String {
    "### Single precision\n\n\
     The linearised ladders of formulations 1 and 3 with the state in single precision \
     (`solver.singlePrecision = true`: displacements, velocities and accelerations in \
     f32; positions, coefficients, contact, drive and probes in f64) on the same rungs. \
     *precision*: the single-precision run against the double-precision run at the same \
     spacing (largest level difference over h2, h3 at probe 2 and probe A; relative L2 of \
     probe 2 u3 over its gate). *discretisation*: the double-precision run against the \
     formulation's reference levels (with the crack; largest |Δ| over the same four) and \
     against its finest rung's waveform.\n\n"
        .to_string()
}

/// One formulation's single-precision table: each rung of its linearised
/// ladder in both precisions (`double_crack`, `double_free` coarsest
/// first, `single` the same rungs), the precision's effect on the levels
/// and the probe 2 waveform beside the discretisation error (the level's
/// distance from the formulation's reference, the waveform's from its
/// finest rung).
pub(super) fn single_precision_md(
    formulation: i32,
    double_crack: &[&PaperRun],
    double_free: &[&PaperRun],
    single: &[&PaperRun],
    rf: &Reference,
    gate: Gate,
) -> String {
    let mut d = String::new();
    let _ = writeln!(d, "Formulation {formulation}:\n");
    let _ = writeln!(
        d,
        "| l0 [mm] | crack | M updates/s f64 | f32 | speed-up | h2 p2 f64 / f32 [dB] | h3 p2 f64 / f32 [dB] | precision: largest level difference [dB] | discretisation: largest |Δ| [dB] | precision: waveform p2 | discretisation: waveform p2 |"
    );
    let _ = writeln!(d, "|---:|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|");
    let mut worst: Option<(f64, f64)> = None; // (precision / discretisation) of levels, waveform
    for (ladder, crack) in [(double_crack, true), (double_free, false)] {
        let Some(finest) = ladder.last() else {
            continue;
        };
        for r in ladder.iter() {
            let Some(x) = single
                .iter()
                .find(|x| x.spec.crack == crack && x.spec.l0 == r.spec.l0)
            else {
                continue;
            };
            let (a, b) = (measures(r), measures(x));
            let level = (0..4).map(|m| (a[m] - b[m]).abs()).fold(0.0, f64::max);
            let disc = crack.then(|| {
                (0..4)
                    .map(|m| (a[m] - rf.values[m]).abs())
                    .fold(0.0, f64::max)
            });
            let wave = waveform_error(&x.probe2, &r.probe2, gate);
            let wave_disc = (r.spec.l0 != finest.spec.l0)
                .then(|| waveform_error(&r.probe2, &finest.probe2, gate));
            if let (Some(dl), Some(dw)) = (disc, wave_disc) {
                let ratio = (level / dl, wave / dw);
                worst = Some(worst.map_or(ratio, |w| (w.0.max(ratio.0), w.1.max(ratio.1))));
            }
            let _ = writeln!(
                d,
                "| {} | {} | {:.1} | {:.1} | {:.2} | {:.2} / {:.2} | {:.2} / {:.2} | {level:.1e} | {} | {wave:.1e} | {} |",
                mm(r.spec.l0),
                if crack { "yes" } else { "no" },
                r.updates_per_second() * 1e-6,
                x.updates_per_second() * 1e-6,
                x.updates_per_second() / r.updates_per_second(),
                a[0],
                b[0],
                a[1],
                b[1],
                disc.map_or("-".into(), |v| format!("{v:.2}")),
                wave_disc.map_or("- (finest)".into(), |v| format!("{v:.1e}")),
            );
        }
    }
    match worst {
        Some((l, w)) => {
            let _ = writeln!(
                d,
                "\nFormulation {formulation}: on the rungs that have both (with the crack, \
                 coarser than the finest), the precision's effect is at most {l:.1e} of the \
                 discretisation error on the levels and {w:.1e} on the waveform.\n"
            );
        }
        None => {
            let _ = writeln!(
                d,
                "\n(No rung has both a reference and a finer rung: no ratio.)\n"
            );
        }
    }
    d
}
