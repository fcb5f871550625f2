//! Choosing the defaults: the spacing (the coarsest rung within the
//! criterion, with the before/after table at it), the Courant number, and
//! the formulations side by side.

use std::fmt::Write as _;
use std::path::Path;

use anyhow::Result;
use mpscrack::engine::scene::GeometricForm;

use super::before_after::before_after;
use super::courant::Study;
use super::formulations;
use super::measure::{coarsest_within, PaperRun, RefHow, Reference, Runs};
use super::{mm, Plan, CRITERION_DB};

/// The defaults section (inserted at its marker near the top).
pub(super) fn section(
    plan: &Plan,
    runs: &Runs,
    refs: &[(i32, Reference)],
    single_runs: &[PaperRun],
    study: &Study,
    fig_dir: &Path,
) -> Result<String> {
    let rf1 = &refs[0].1;
    let lin1 = runs.ladder_of(plan.f1, GeometricForm::Linearised, true);
    let mut d = String::new();
    let _ = writeln!(d, "## Choosing the defaults\n");
    spacing(&mut d, plan, &lin1, rf1, single_runs);
    d.push_str(&study.choice(plan));
    d.push('\n');
    d.push_str(&formulations::section(
        plan,
        runs,
        refs,
        single_runs,
        fig_dir,
    )?);
    Ok(d)
}

/// The spacing: the coarsest rung of formulation 1's linearised ladder
/// (`lin1`) within the criterion of its reference `rf1`, the FMU default
/// against it, and the before/after table at it.
fn spacing(
    d: &mut String,
    plan: &Plan,
    lin1: &[&PaperRun],
    rf1: &Reference,
    single_runs: &[PaperRun],
) {
    let default_l0 = plan.default_l0;
    let chosen = coarsest_within(lin1, rf1);
    let reference_is_finest_only = rf1.finest_only();
    match chosen {
        Some(r) if !(reference_is_finest_only && r.spec.l0 == rf1.finest_l0) => {
            let speed = r.updates_per_second();
            let _ = writeln!(
                d,
                "**Spacing of the paper's method** (formulation 1; the FMU's defaults, \
                 formulation 3 in single precision, are in the table \"The formulations side by \
                 side\" below): the coarsest rung whose probe 2 levels h2 and h3 (gated) are \
                 within {CRITERION_DB} dB of the reference, with every finer rung also within \
                 it, is **l0 = {} mm** ({} particles): h2 {:.2} dB (reference {:.2}, Δ {:+.2}), \
                 h3 {:.2} dB (reference {:.2}, Δ {:+.2}). One run of the paper's scene at it \
                 takes **{:.1} s** here ({:.1} s set-up, {:.1} s for {} steps, {:.1} M \
                 updates/s).",
                mm(r.spec.l0),
                r.particles,
                r.h_2.h2_db,
                rf1.values[0],
                r.h_2.h2_db - rf1.values[0],
                r.h_2.h3_db,
                rf1.values[1],
                r.h_2.h3_db - rf1.values[1],
                r.total(),
                r.setup,
                r.stepping,
                r.steps,
                speed * 1e-6
            );
            if (r.spec.l0 - default_l0).abs() > 1e-12 {
                let _ = writeln!(
                    d,
                    " The FMU's default mesh.spacing = {} mm {} for formulation 1.",
                    mm(default_l0),
                    if default_l0 > r.spec.l0 {
                        "is coarser than that: it does not meet the criterion"
                    } else {
                        "is finer than needed"
                    }
                );
                if let Some(dr) = lin1.iter().find(|x| (x.spec.l0 - default_l0).abs() < 1e-12) {
                    let _ = writeln!(
                        d,
                        " At the default: h2 Δ {:+.2} dB, h3 Δ {:+.2} dB, {:.1} s per run ({:.2} of the time at {} mm).",
                        dr.h_2.h2_db - rf1.values[0],
                        dr.h_2.h3_db - rf1.values[1],
                        dr.total(),
                        dr.total() / r.total(),
                        mm(r.spec.l0)
                    );
                }
            } else {
                let _ = writeln!(d, " That is the FMU's current default mesh.spacing.");
            }
            // A measure whose reference is the chosen rung itself has a zero
            // Δ by construction: say so.
            for (m, name) in ["h2", "h3"].iter().enumerate() {
                if r.spec.l0 == rf1.finest_l0 && matches!(rf1.how[m], RefHow::Finest { .. }) {
                    let _ = writeln!(
                        d,
                        " (The {name} reference is this rung itself, the finest run: its \
                         Δ is 0 by construction, and the criterion on {name} rests on the \
                         coarser rungs converging towards it, table below.)"
                    );
                }
            }
            let _ = writeln!(d, "\n{}", before_after(plan, r, rf1, single_runs));
        }
        Some(r) => {
            let _ = writeln!(
                d,
                "Only the finest rung (l0 = {} mm) is within {CRITERION_DB} dB, and it is its \
                 own reference: the ladder does not resolve the criterion. Run with a finer \
                 `--finest`.",
                mm(r.spec.l0)
            );
            let _ = writeln!(
                d,
                "\nAt that rung:\n\n{}",
                before_after(plan, r, rf1, single_runs)
            );
        }
        None => {
            let _ = writeln!(
                d,
                "No rung is within {CRITERION_DB} dB of the reference on both h2 and h3 at \
                 probe 2: the ladder does not resolve the criterion."
            );
        }
    }
}
