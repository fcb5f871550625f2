//! The time to the criterion on a finer ladder. The ladder halves the
//! spacing from rung to rung, so its "coarsest rung within 1 dB" can be
//! up to twice as fine as needed (eight times the work in 2D with the
//! steps). Between a formulation's coarsest rung within the criterion and
//! the ladder's next coarser rung, three rungs a quarter octave apart are
//! run with the crack, in single precision (formulations 1 and 3: the
//! precision's effect is far below the discretisation error, section
//! "Single precision"), each spacing the plate width over a multiple of 4
//! particles (the crack's and probes' positions, at quarters of the width,
//! stay on the lattice). Formulation 3's coarsest rung within is run again
//! at Courant 0.75 (its stability limit is about 0.8) with the contact
//! stiffness held (crack.penalty scaled by (C / 0.6)^2).

use std::fmt::Write as _;

use anyhow::Result;
use mpscrack::engine::scene::{Formulation, GeometricForm};

use super::measure::{coarsest_within, run_paper, PaperRun, Reference, Runs, Spec};
use super::{mm, single, Plan, CRITERION_DB};

/// Rungs between two ladder rungs.
const BETWEEN: i32 = 3;
/// Formulation 3's larger Courant number.
const COURANT_F3: f64 = 0.75;

/// One formulation's finer ladder: its rungs (coarsest first) and the one
/// chosen.
struct Finer<'a> {
    formulation: (i32, Formulation),
    rf: &'a Reference,
    /// The ladder's rung chosen (double precision) and the rungs run here.
    ladder_choice: &'a PaperRun,
    rungs: Vec<PaperRun>,
    /// The coarsest of `rungs` within the criterion with every finer one
    /// within (the ladder's rung in single precision is the finest here).
    chosen: Option<usize>,
    /// Formulation 3's chosen rung at COURANT_F3.
    faster: Option<PaperRun>,
}

fn within(r: &PaperRun, rf: &Reference) -> bool {
    (r.h_2.h2_db - rf.values[0]).abs() <= CRITERION_DB
        && (r.h_2.h3_db - rf.values[1]).abs() <= CRITERION_DB
}

/// The spacings between `coarser` and `finer` [m] on the plate of width
/// `width`: width / n, n a multiple of 4 nearest to the quarter octaves.
fn spacings(width: f64, coarser: f64, finer: f64) -> Vec<f64> {
    let (n0, n1) = ((width / coarser).round(), (width / finer).round());
    (1..=BETWEEN)
        .map(|k| (n0 * 2f64.powf(k as f64 / (BETWEEN + 1) as f64) / 4.0).round() * 4.0)
        .filter(|&n| n > n0 && n < n1)
        .map(|n| width / n)
        .collect()
}

/// Run the finer ladders and write the section.
pub(super) fn section(
    plan: &Plan,
    runs: &Runs,
    refs: &[(i32, Reference)],
    single_runs: &[PaperRun],
) -> Result<String> {
    let mut finer: Vec<Finer> = Vec::new();
    for (&f, (_, rf)) in plan.formulations.iter().zip(refs) {
        if !single::has_single(f.1) {
            continue;
        }
        let ladder = runs.ladder_of(f, GeometricForm::Linearised, true);
        let Some(choice) = coarsest_within(&ladder, rf) else {
            continue;
        };
        let at = ladder
            .iter()
            .position(|r| r.spec.l0 == choice.spec.l0)
            .expect("the chosen rung is on its ladder");
        if at == 0 || (choice.spec.l0 == rf.finest_l0 && rf.finest_only()) {
            continue;
        }
        let mut rungs = Vec::new();
        for l0 in spacings(
            plan.paper.geometry.width,
            ladder[at - 1].spec.l0,
            choice.spec.l0,
        ) {
            let spec = Spec {
                single: true,
                ..plan.spec(l0, true, GeometricForm::Linearised, f)
            };
            eprintln!("report: finer ladder, formulation {}, l0 = {l0:.6e} m", f.0);
            rungs.push(run_paper(&spec, plan.stop).map_err(|e| {
                anyhow::anyhow!("finer ladder, formulation {}, l0 = {l0}: {e}", f.0)
            })?);
        }
        if let Some(x) = single::of(single_runs, f)
            .into_iter()
            .find(|x| x.spec.crack && x.spec.l0 == choice.spec.l0)
        {
            rungs.push(x.clone());
        }
        let chosen = (0..rungs.len()).find(|&k| rungs[k..].iter().all(|r| within(r, rf)));
        let faster = match (f.1, chosen) {
            (Formulation::HighOrder, Some(k)) => {
                let c = COURANT_F3;
                let spec = Spec {
                    courant: c,
                    penalty: plan.default_penalty * (c / plan.default_courant).powi(2),
                    ..rungs[k].spec.clone()
                };
                eprintln!("report: formulation 3 at Courant {c}");
                Some(
                    run_paper(&spec, plan.stop)
                        .map_err(|e| anyhow::anyhow!("formulation 3 at Courant {c}: {e}"))?,
                )
            }
            _ => None,
        };
        finer.push(Finer {
            formulation: f,
            rf,
            ladder_choice: choice,
            rungs,
            chosen,
            faster,
        });
    }
    Ok(markdown(&finer))
}

fn markdown(finer: &[Finer]) -> String {
    let mut d = String::new();
    let _ = writeln!(d, "### Time to {CRITERION_DB} dB on a finer ladder\n");
    let _ = writeln!(
        d,
        "The ladder halves the spacing, so its coarsest rung within {CRITERION_DB} dB may be \
         finer than needed. Between that rung and the next coarser one, three rungs a quarter \
         octave apart (the plate width over a multiple of 4 particles), with the crack, in \
         single precision (its effect is far below the discretisation error, section \
         \"Single precision\"); Δ against the formulation's reference as above. The chosen \
         rung is the coarsest within the criterion with every finer rung within; \
         formulation 3's is run again at Courant {COURANT_F3} with the contact stiffness \
         held (crack.penalty x (C / 0.6)^2).\n"
    );
    if finer.is_empty() {
        let _ = writeln!(
            d,
            "(No formulation with a single-precision sweep has a rung within the criterion \
             below the ladder's coarsest: nothing to refine.)\n"
        );
        return d;
    }
    let _ = writeln!(
        d,
        "| formulation | l0 [mm] | particles | steps | Courant | Δh2 p2 [dB] | Δh3 p2 [dB] | within | wall [s] |"
    );
    let _ = writeln!(d, "|---|---:|---:|---:|---:|---:|---:|---|---:|");
    let row = |d: &mut String, f: i32, r: &PaperRun, rf: &Reference, note: &str| {
        let _ = writeln!(
            d,
            "| {f}{note} | {:.4} | {} | {} | {} | {:+.2} | {:+.2} | {} | {:.1} |",
            r.spec.l0 * 1e3,
            r.particles,
            r.steps,
            r.spec.courant,
            r.h_2.h2_db - rf.values[0],
            r.h_2.h3_db - rf.values[1],
            if within(r, rf) { "yes" } else { "no" },
            r.total()
        );
    };
    for x in finer {
        for r in &x.rungs {
            row(&mut d, x.formulation.0, r, x.rf, "");
        }
        if let Some(r) = &x.faster {
            row(&mut d, x.formulation.0, r, x.rf, " (Courant)");
        }
    }
    let _ = writeln!(d);
    for x in finer {
        let f = x.formulation.0;
        let c = x.ladder_choice;
        match x.chosen {
            Some(k) => {
                let r = &x.rungs[k];
                let _ = write!(
                    d,
                    "Formulation {f}: within {CRITERION_DB} dB from l0 = {:.4} mm in **{:.1} s** \
                     (single precision), against the ladder's {} mm in {:.1} s (double \
                     precision)",
                    r.spec.l0 * 1e3,
                    r.total(),
                    mm(c.spec.l0),
                    c.total()
                );
                match &x.faster {
                    Some(q) if within(q, x.rf) => {
                        let _ = write!(
                            d,
                            "; at Courant {} in **{:.1} s** (Δh2 {:+.2}, Δh3 {:+.2} dB)",
                            q.spec.courant,
                            q.total(),
                            q.h_2.h2_db - x.rf.values[0],
                            q.h_2.h3_db - x.rf.values[1]
                        );
                    }
                    Some(q) => {
                        let _ = write!(
                            d,
                            "; at Courant {} outside the criterion (Δh2 {:+.2}, Δh3 {:+.2} dB)",
                            q.spec.courant,
                            q.h_2.h2_db - x.rf.values[0],
                            q.h_2.h3_db - x.rf.values[1]
                        );
                    }
                    None => {}
                }
                let _ = writeln!(d, ".\n");
            }
            None => {
                let _ = writeln!(
                    d,
                    "Formulation {f}: no rung of the finer ladder is within the criterion with \
                     every finer one (the ladder's {} mm, in single precision, is not).\n",
                    mm(c.spec.l0)
                );
            }
        }
    }
    d
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The quarter octaves between 0.25 and 0.125 mm on the 50 mm plate:
    /// n = 236, 284, 336 (multiples of 4 nearest 200 x 2^(k/4)).
    #[test]
    fn spacings_are_quarter_octaves_on_multiples_of_four() {
        let s = spacings(0.05, 0.25e-3, 0.125e-3);
        let n: Vec<f64> = s.iter().map(|l| (0.05 / l).round()).collect();
        assert_eq!(n, vec![236.0, 284.0, 336.0]);
        assert!(s.windows(2).all(|w| w[0] > w[1]));
    }
}
