//! The formulations side by side: each formulation's linearised ladder
//! with the crack (and those of formulations 1 and 3 in single precision)
//! against its own reference, in a table and on the same axes.

use std::fmt::Write as _;
use std::path::Path;

use anyhow::Result;
use mpscrack::engine::analysis::Gate;
use mpscrack::engine::scene::GeometricForm;

use super::figures::draw_formulations;
use super::measure::{
    coarsest_within, probe2_gate, waveform_error, PaperRun, RefHow, Reference, Runs,
};
use super::{fmt_order, mm, pct, Plan, CRITERION_DB};

/// The table and the figure, for the defaults section.
pub(super) fn section(
    plan: &Plan,
    runs: &Runs,
    refs: &[(i32, Reference)],
    single_runs: &[PaperRun],
    fig_dir: &Path,
) -> Result<String> {
    let (paper, stop) = (&plan.paper, plan.stop);
    let mut per_formulation: Vec<(String, i32, Vec<&PaperRun>, &Reference)> = plan
        .formulations
        .iter()
        .zip(refs)
        .map(|(&f, (_, rf))| {
            let ladder = runs.ladder_of(f, GeometricForm::Linearised, true);
            (f.0.to_string(), f.0, ladder, rf)
        })
        .collect();
    // Formulations 1 and 3 in single precision, each after its double
    // precision row and against its reference (the same equations).
    for (&f, (_, rf)) in plan.formulations.iter().zip(refs).rev() {
        let mut crack: Vec<&PaperRun> = super::single::of(single_runs, f)
            .into_iter()
            .filter(|r| r.spec.crack)
            .collect();
        crack.sort_by(|a, b| b.spec.l0.total_cmp(&a.spec.l0));
        if let (false, Some(at)) = (
            crack.is_empty(),
            per_formulation.iter().position(|p| p.1 == f.0),
        ) {
            per_formulation.insert(
                at + 1,
                (format!("{}, single precision", f.0), f.0, crack, rf),
            );
        }
    }
    let d = formulations_md(&per_formulation, probe2_gate(paper, stop));
    draw_formulations(
        &fig_dir.join("pareto-formulations.png"),
        &per_formulation,
        probe2_gate(paper, stop),
    )?;
    Ok(d)
}

/// How a reference level was obtained, in a few words.
fn ref_how(h: &RefHow) -> String {
    match h {
        RefHow::Extrapolated { order, .. } => format!("extrapolated, order {}", fmt_order(*order)),
        RefHow::Finest { .. } => "finest rung".into(),
    }
}

/// The formulations side by side: the time to the criterion on both
/// levels, each against its own converged levels (formulation 1 solves the
/// paper's eq. 6, formulations 2 and 3 the exact orthotropic equations:
/// their limits differ), and the rung it takes.
fn formulations_md(per: &[(String, i32, Vec<&PaperRun>, &Reference)], gate: Gate) -> String {
    let mut d = String::new();
    let _ = writeln!(d, "### The formulations side by side\n");
    let _ = writeln!(
        d,
        "Time to {CRITERION_DB} dB on h2 and h3 at probe 2 (gated), each formulation \
         against its own reference (its converged levels: formulation 1 solves the paper's \
         eq. 6, formulations 2 and 3 the exact orthotropic equations, so their limits \
         differ; the last column gives formulation 1's and 2's levels against formulation \
         3's reference, the exact physics converged). The waveform column is the probe 2 \
         u3 record against the formulation's own finest rung.\n"
    );
    let _ = writeln!(
        d,
        "| formulation | reference h2, h3 [dB] | coarsest rung within {CRITERION_DB} dB | particles | steps | wall [s] | Δh2 | Δh3 | waveform vs own finest | levels against formulation 3's reference |"
    );
    let _ = writeln!(d, "|---|---|---:|---:|---:|---:|---:|---:|---:|---:|");
    let exact = per.iter().find(|p| p.1 == 3).map(|p| p.3.values);
    for (f, number, ladder, rf) in per {
        let refs = format!(
            "{:.2} ({}), {:.2} ({})",
            rf.values[0],
            ref_how(&rf.how[0]),
            rf.values[1],
            ref_how(&rf.how[1])
        );
        let chosen = coarsest_within(ladder, rf);
        let own = |r: &PaperRun| r.spec.l0 == rf.finest_l0 && rf.finest_only();
        match chosen {
            Some(r) if !own(r) => {
                let finest = ladder.last().expect("a rung");
                let we = waveform_error(&r.probe2, &finest.probe2, gate);
                let vs = match exact {
                    Some(x) if *number != 3 => {
                        format!("{:+.2}, {:+.2}", r.h_2.h2_db - x[0], r.h_2.h3_db - x[1])
                    }
                    _ => "-".into(),
                };
                let _ = writeln!(
                    d,
                    "| {f} | {refs} | {} mm | {} | {} | {:.1} | {:+.2} | {:+.2} | {} | {vs} |",
                    mm(r.spec.l0),
                    r.particles,
                    r.steps,
                    r.total(),
                    r.h_2.h2_db - rf.values[0],
                    r.h_2.h3_db - rf.values[1],
                    if we > 0.0 {
                        pct(we)
                    } else {
                        "0 (finest)".into()
                    },
                );
            }
            _ => {
                let _ = writeln!(
                    d,
                    "| {f} | {refs} | not resolved by the ladder | | | | | | | |"
                );
            }
        }
    }
    let _ = writeln!(
        d,
        "\n![The formulations on the same axes](accuracy-speed/pareto-formulations.png)\n"
    );
    d
}
