//! "Before and after" at the chosen rung: the reference path (as the
//! first version stepped), the fused sweep computing every row, the
//! default, single precision and the automatic spacing, and the time to
//! the criterion before and after.

use std::fmt::Write as _;

use mpscrack::engine::verify;

use super::measure::{run_paper, time_reference_path, PaperRun, Reference, Spec};
use super::{mm, Plan, CRITERION_DB, QUICK_REFERENCE_STEPS, REFERENCE_STEPS};

/// The table being written: its text, the reference levels its Δ columns
/// are against, and the reference path's estimated time its speed-ups are
/// against (None if it could not be timed).
struct Table<'a> {
    d: String,
    rf: &'a Reference,
    first: Option<f64>,
}

impl Table<'_> {
    fn delta(&self, x: &PaperRun) -> (f64, f64) {
        let rf = self.rf;
        (x.h_2.h2_db - rf.values[0], x.h_2.h3_db - rf.values[1])
    }

    fn within(&self, x: &PaperRun) -> bool {
        let (a, b) = self.delta(x);
        a.abs() <= CRITERION_DB && b.abs() <= CRITERION_DB
    }

    /// One row: how the run `x` is computed, its Δ, wall time and speed-up.
    fn row(&mut self, what: &str, x: &PaperRun) {
        let first = self.first;
        let speedup = |t: f64| first.map_or("-".into(), |f| format!("{:.1}", f / t));
        let (a, b) = self.delta(x);
        let d = &mut self.d;
        let _ = writeln!(
            d,
            "| {what} | {} | {} | {a:+.2} | {b:+.2} | {:.1} | {} |",
            mm(x.spec.l0),
            x.particles,
            x.total(),
            speedup(x.total())
        );
    }
}

/// "Before and after" at the chosen rung `r`: the reference path (timed
/// over a few steps), the fused sweep computing every row, the default
/// (rows at rest skipped), and the automatic spacing (`mesh.spacing = 0`).
pub(super) fn before_after(
    plan: &Plan,
    r: &PaperRun,
    rf: &Reference,
    single: &[PaperRun],
) -> String {
    let (opts, stop) = (plan.opts, plan.stop);
    let steps = if opts.quick {
        QUICK_REFERENCE_STEPS
    } else {
        REFERENCE_STEPS
    };
    let mut t = Table {
        d: String::new(),
        rf,
        first: None,
    };
    let d = &mut t.d;
    let _ = writeln!(
        d,
        "**Time to {CRITERION_DB} dB on h2 and h3, before and after the optimisations** \
         (probe 2, the paper's scene with the crack; Δ against the reference):\n"
    );
    let _ = writeln!(
        d,
        "| how the run is computed | l0 [mm] | particles | Δh2 p2 [dB] | Δh3 p2 [dB] | wall [s] | times faster than the first |"
    );
    let _ = writeln!(d, "|---|---:|---:|---:|---:|---:|---:|");
    t.first = reference_row(&mut t, r, steps);
    match run_paper(
        &Spec {
            skip: false,
            ..r.spec.clone()
        },
        stop,
    ) {
        Ok(x) => t.row(
            "fixed stencil, fused sweep, threads, SIMD; every row computed",
            &x,
        ),
        Err(e) => {
            let _ = writeln!(t.d, "| every row computed: refused ({e}) | | | | | | |");
        }
    }
    t.row(
        "the same, rows at rest skipped (the default; bit-identical)",
        r,
    );
    let mut after = r.total();
    // The same in single precision (the single-precision ladder's run).
    if let Some(x) = single.iter().find(|x| {
        x.spec.formulation == r.spec.formulation && x.spec.crack && x.spec.l0 == r.spec.l0
    }) {
        t.row("the same in single precision (`solver.singlePrecision`)", x);
        if t.within(x) {
            after = after.min(x.total());
        }
    }
    let after = automatic_spacing(&mut t, plan, r, after);
    let d = &mut t.d;
    if let Some(f) = t.first {
        let _ = writeln!(
            d,
            "\nTime to {CRITERION_DB} dB: **{f:.0} s** before, **{after:.1} s** after \
             ({:.1} times faster). At one spacing the paths give the same levels: the fast \
             path equals the reference path to round-off and skipping is bit-identical (both \
             tested in tests/engine_fastpath.rs). (The first version's set-up was slower \
             too; it is not reproduced here.)",
            f / after
        );
    }
    t.d
}

/// "Before": the reference path (per-interaction lists, as the first
/// version stepped every particle) timed at the chosen rung `r` over
/// `steps` steps and scaled to its run; its row, and its estimated wall
/// time (None if it could not be timed).
fn reference_row(t: &mut Table, r: &PaperRun, steps: u64) -> Option<f64> {
    let (dh2, dh3) = t.delta(r);
    let d = &mut t.d;
    match time_reference_path(&r.spec, steps) {
        Ok((per_step, setup)) => {
            let before = setup + per_step * r.steps as f64;
            let _ = writeln!(
                d,
                "| reference path (`Simulation::step_reference`: per-interaction lists for \
                 every particle, one thread, as the first version stepped; {steps} steps timed \
                 and scaled to {}, plus today's set-up of {setup:.1} s) | {} | {} | {dh2:+.2} \
                 | {dh3:+.2} | {before:.0} (estimated) | 1 |",
                r.steps,
                mm(r.spec.l0),
                r.particles
            );
            Some(before)
        }
        Err(e) => {
            let _ = writeln!(
                d,
                "| reference path: could not be timed ({e}) | | | | | | |"
            );
            None
        }
    }
}

/// The automatic spacing at the default accuracy and harmonics: its row
/// (left out by `--quick`) and its choice; `after`, the time to the
/// criterion so far, lowered to its run's if it is within the criterion.
fn automatic_spacing(t: &mut Table, plan: &Plan, r: &PaperRun, mut after: f64) -> f64 {
    let (opts, stop) = (plan.opts, plan.stop);
    let mut auto_scene = r.spec.scene();
    auto_scene.mesh.spacing = 0.0;
    let auto = verify::auto_spacing(&auto_scene);
    match auto {
        Ok(a) if !opts.quick => {
            let spec = Spec {
                auto: true,
                l0: a.l0,
                ..r.spec.clone()
            };
            match run_paper(&spec, stop) {
                Ok(x) => {
                    t.row(
                        &format!(
                            "automatic spacing (`mesh.spacing = 0`, mesh.harmonics = {}, \
                             mesh.accuracy = {}), rows at rest skipped",
                            auto_scene.mesh.harmonics, auto_scene.mesh.accuracy
                        ),
                        &x,
                    );
                    let _ = writeln!(t.d, "\nThe automatic spacing's choice: {}", a.note);
                    if t.within(&x) {
                        after = after.min(x.total());
                    } else {
                        let _ = writeln!(
                            t.d,
                            " It is not within {CRITERION_DB} dB on both levels here, so the \
                             time to {CRITERION_DB} dB is the chosen rung's."
                        );
                    }
                }
                Err(e) => {
                    let _ = writeln!(t.d, "| automatic spacing: refused ({e}) | | | | | | |");
                }
            }
        }
        Ok(a) => {
            let _ = writeln!(
                t.d,
                "\n(`--quick`: the automatic spacing's run is left out; it would choose: {})",
                a.note
            );
        }
        Err(e) => {
            let _ = writeln!(t.d, "\n(The automatic spacing failed: {e}.)");
        }
    }
    after
}
