//! The Courant number and the penalty stiffness: formulation 1 with the
//! crack at one spacing over COURANTS, with k' held fixed and with the
//! physical contact stiffness k = k' m / dt^2 held fixed; its section, and
//! the Courant number chosen from it for the defaults.

use std::fmt::Write as _;
use std::path::Path;

use anyhow::Result;
use mpscrack::engine::scene::GeometricForm;

use super::figures::draw_courant;
use super::measure::{run_paper, PaperRun, Runs, Spec};
use super::{mm, Plan, COURANTS, CRITERION_DB};

/// One Courant number: k' held fixed, and k held fixed (k' scaled).
pub(super) struct CourantRow {
    pub(super) courant: f64,
    pub(super) kp_scaled: f64,
    pub(super) fixed_kp: std::result::Result<PaperRun, String>,
    pub(super) fixed_k: std::result::Result<PaperRun, String>,
}

/// The Courant study: its spacing [m] and one row per Courant number.
pub(super) struct Study {
    pub(super) l0: f64,
    pub(super) rows: Vec<CourantRow>,
}

impl Study {
    /// The Courant study at the FMU default's spacing if the ladder ran it,
    /// else the finest; the default Courant number's run is the ladder's.
    pub(super) fn run(plan: &Plan, runs: &Runs) -> Study {
        let (default_courant, default_penalty, default_l0) =
            (plan.default_courant, plan.default_penalty, plan.default_l0);
        let (stop, f1) = (plan.stop, plan.f1);
        let ladder_run = &runs.ladder_run;
        let finest_run = *ladder_run.last().expect("at least one rung");
        let courant_l0 = if ladder_run.iter().any(|&l| (l - default_l0).abs() < 1e-12) {
            default_l0
        } else {
            finest_run
        };
        let mut courant_rows = Vec::new();
        for &c in &COURANTS {
            let kp_scaled = default_penalty * (c / default_courant).powi(2);
            let mk = |kp: f64| Spec {
                courant: c,
                penalty: kp,
                ..plan.spec(courant_l0, true, GeometricForm::Linearised, f1)
            };
            let fixed_kp = if (c - default_courant).abs() < 1e-12 {
                runs.runs
                    .iter()
                    .find(|r| {
                        r.spec.crack
                            && r.spec.l0 == courant_l0
                            && r.spec.form == GeometricForm::Linearised
                            && r.spec.formulation == f1
                    })
                    .cloned()
                    .ok_or_else(|| "missing".to_string())
            } else {
                run_paper(&mk(default_penalty), stop)
            };
            let fixed_k = if (c - default_courant).abs() < 1e-12 {
                fixed_kp.clone()
            } else {
                run_paper(&mk(kp_scaled), stop)
            };
            courant_rows.push(CourantRow {
                courant: c,
                kp_scaled,
                fixed_kp,
                fixed_k,
            });
        }
        Study {
            l0: courant_l0,
            rows: courant_rows,
        }
    }

    /// The levels (h2, h3 at probe 2) and the Courant number of the
    /// smallest C with k held fixed that ran: what Δ is against.
    fn base_ref(&self) -> Option<(f64, f64, f64)> {
        self.rows
            .iter()
            .find_map(|r| r.fixed_k.as_ref().ok())
            .map(|r| (r.h_2.h2_db, r.h_2.h3_db, r.spec.courant))
    }

    /// The section: the table, the figure and how much the levels move.
    pub(super) fn section(&self, plan: &Plan, fig_dir: &Path) -> Result<String> {
        let (default_courant, default_penalty) = (plan.default_courant, plan.default_penalty);
        let courant_l0 = self.l0;
        let courant_rows = &self.rows;
        let base_ref = self.base_ref();
        let mut md = String::new();
        let _ = writeln!(md, "## The Courant number and the penalty stiffness\n");
        let _ = writeln!(
            md,
            "The contact stiffness is k = k' m / dt^2 (eq. 9), so the time step changes it. At \
             l0 = {} mm with the crack, the Courant number C is varied with k' held at \
             {default_penalty} (k changes as 1/C^2) and with the physical k held at the \
             default's (k' = {default_penalty} (C / {default_courant})^2). Δ is against the \
             smallest C with k held fixed.\n",
            mm(courant_l0)
        );
        let _ = writeln!(md, "| C | dt [ns] | k' held: h2 p2 | h3 p2 | h2 A | h3 A | k held (k') | h2 p2 | h3 p2 | h2 A | h3 A | Δh2 p2 (k held) | Δh3 p2 (k held) | wall [s] |");
        let _ = writeln!(
            md,
            "|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|"
        );
        for row in courant_rows {
            let cell = |r: &std::result::Result<PaperRun, String>| match r {
                Ok(r) => format!(
                    "{:.2} | {:.2} | {:.2} | {:.2}",
                    r.h_2.h2_db, r.h_2.h3_db, r.h_a.h2_db, r.h_a.h3_db
                ),
                Err(e) => format!("refused: {} | | |", e.replace('|', "/")),
            };
            let (dh2, dh3) = match (&row.fixed_k, base_ref) {
                (Ok(r), Some(b)) => (
                    format!("{:+.2}", r.h_2.h2_db - b.0),
                    format!("{:+.2}", r.h_2.h3_db - b.1),
                ),
                _ => ("-".into(), "-".into()),
            };
            let dt = row
                .fixed_kp
                .as_ref()
                .or(row.fixed_k.as_ref())
                .map(|r| format!("{:.3}", r.dt * 1e9))
                .unwrap_or_else(|_| "-".into());
            let wall = row
                .fixed_k
                .as_ref()
                .or(row.fixed_kp.as_ref())
                .map(|r| format!("{:.1}", r.total()))
                .unwrap_or_else(|_| "-".into());
            let _ = writeln!(
                md,
                "| {} | {dt} | {} | {:.4} | {} | {dh2} | {dh3} | {wall} |",
                row.courant,
                cell(&row.fixed_kp),
                row.kp_scaled,
                cell(&row.fixed_k)
            );
        }
        md.push('\n');
        draw_courant(&fig_dir.join("courant.png"), courant_rows)?;
        let _ = writeln!(md, "![Courant study](accuracy-speed/courant.png)\n");
        // spreads
        let spread = |fixed_k: bool, h: usize| {
            let v: Vec<f64> = courant_rows
                .iter()
                .filter_map(|r| {
                    if fixed_k {
                        r.fixed_k.as_ref().ok()
                    } else {
                        r.fixed_kp.as_ref().ok()
                    }
                })
                .map(|r| if h == 2 { r.h_2.h2_db } else { r.h_2.h3_db })
                .collect();
            v.iter().copied().fold(f64::NEG_INFINITY, f64::max)
                - v.iter().copied().fold(f64::INFINITY, f64::min)
        };
        let cmin = COURANTS[0];
        let cmax = COURANTS[COURANTS.len() - 1];
        let _ = writeln!(
            md,
            "Over C = {cmin} .. {cmax} the probe 2 levels move by {:.2} dB (h2) and {:.2} dB (h3) \
             with k' held fixed, and by {:.2} dB and {:.2} dB with the physical stiffness k held \
             fixed. {}\n",
            spread(false, 2),
            spread(false, 3),
            spread(true, 2),
            spread(true, 3),
            if spread(true, 2).max(spread(true, 3)) < spread(false, 2).max(spread(false, 3)) {
                "Hold the physical stiffness fixed: when changing `solver.courant`, scale \
                 `crack.penalty` by (C_new / C_old)^2 so k = k' m / dt^2 stays the same; with k' \
                 held instead, the contact itself changes with the time step."
            } else {
                "Holding k fixed does not make the levels less sensitive to C than holding k' \
                 fixed in this study: the time step's own error dominates the contact's."
            }
        );
        Ok(md)
    }

    /// For the defaults: the largest C (k held fixed) within the criterion
    /// of the smallest, and how to change C; empty if no run with k held
    /// fixed ran.
    pub(super) fn choice(&self, plan: &Plan) -> String {
        let (default_courant, default_penalty) = (plan.default_courant, plan.default_penalty);
        let courant_l0 = self.l0;
        let courant_rows = &self.rows;
        let mut d = String::new();
        // Courant choice: the largest C (k held fixed) within the criterion of the smallest.
        if let Some(b) = self.base_ref() {
            let ok: Vec<f64> = courant_rows
                .iter()
                .filter_map(|r| r.fixed_k.as_ref().ok())
                .filter(|r| {
                    (r.h_2.h2_db - b.0).abs() <= CRITERION_DB
                        && (r.h_2.h3_db - b.1).abs() <= CRITERION_DB
                })
                .map(|r| r.spec.courant)
                .collect();
            let mut largest = b.2;
            for &c in &COURANTS {
                if ok.contains(&c) {
                    largest = c;
                } else if c > b.2 {
                    break;
                }
            }
            let _ = writeln!(
                d,
                "\n**Courant number:** at l0 = {} mm with the physical stiffness k held fixed, \
                 every C up to **{largest}** keeps h2 and h3 at probe 2 within {CRITERION_DB} dB \
                 of C = {}. A larger C shortens the run in proportion (the default C = \
                 {default_courant} takes {} steps at that spacing). When changing C, hold k fixed \
                 (scale crack.penalty by (C / {default_courant})^2); the default k' = \
                 {default_penalty} at C = {default_courant} is the contact stiffness of the \
                 paper's k' = {} at Courant 0.3.",
                mm(courant_l0),
                b.2,
                courant_rows
                    .iter()
                    .find(|r| r.courant == default_courant)
                    .and_then(|r| r.fixed_k.as_ref().ok())
                    .map(|r| r.steps.to_string())
                    .unwrap_or_else(|| "-".into()),
                default_penalty * (0.3 / default_courant).powi(2)
            );
        }
        d
    }
}
