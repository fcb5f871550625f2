//! `fmu report`: the accuracy/speed report (docs/accuracy-speed.md and
//! its figures): plane waves against exact answers, a resolution ladder of
//! the paper's scene with and without the crack, a Courant study of the
//! contact, both geometric forms, and the defaults chosen from them.
//!
//! Every number in the written markdown is formatted from a measurement of
//! this run; nothing is copied in by hand.
//!
//! - `measure`: the measurements (plane waves, the paper's scene on the
//!   ladders, the references and their extrapolation).
//! - `tables`: the markdown of the header, the plane waves and the
//!   ladder.
//! - `figures`: the plots.
//! - One module per later section: `single` (single precision),
//!   `courant` (the Courant study), `defaults` (choosing the
//!   defaults), with its `before_after` table and `formulations` side
//!   by side, and `refine` (the time to the criterion on a finer
//!   ladder).
//!
//! [`report`] runs the measurements, then writes the sections in order.

mod before_after;
mod courant;
mod defaults;
mod figures;
mod formulations;
mod measure;
mod refine;
mod single;
mod tables;

use std::fmt::Write as _;
use std::path::PathBuf;
use std::time::Instant;

use anyhow::{Context, Result};
use mpscrack::engine::scene::{Formulation, GeometricForm};
use mpscrack::engine::verify;
use mpscrack::engine::Scene;

use measure::Spec;

/// The start of every marker the report fills in once it is complete
/// (braces and a name: text that occurs in no table, prose or processor
/// name, unlike a single character such as '@').
pub const MARKER: &str = "{{report:";
/// Where the total wall time goes.
const TOTAL: &str = "{{report:total}}";
/// Where the defaults section goes (computed after the sections it cites).
const DEFAULTS: &str = "{{report:defaults}}";

/// The FMU's DefaultExperiment communication step and stop time: the
/// records are sampled as an FMU user sees them.
const SAMPLE: f64 = model_description::DEFAULT_STEP_SIZE;
const STOP: f64 = model_description::DEFAULT_STOP_TIME;

/// The full ladder of the paper's scene [m], coarsest first.
const LADDER: [f64; 4] = [0.5e-3, 0.25e-3, 0.125e-3, 0.0625e-3];
/// The quick ladder (`--quick`) and its stop time [s] (after the probe 2
/// gate, so the gate is exercised).
const QUICK_LADDER: [f64; 2] = [1.0e-3, 0.5e-3];
const QUICK_STOP: f64 = 45e-6;
/// The current-configuration form runs the rungs at or above this spacing.
const CURRENT_FINEST: f64 = 0.125e-3;
/// Formulation 2's current form (the Green-Lagrange energy) down to this.
const CURRENT_FINEST_F2: f64 = 0.25e-3;
/// The Courant study: its spacing (the FMU default's rung if in the ladder)
/// and Courant numbers.
const COURANTS: [f64; 5] = [0.1, 0.2, 0.3, 0.6, 1.0];
/// Plane waves: particles per wavelength, and the travelled distance in
/// wavelengths for the waveform error.
const PPW: [usize; 4] = [5, 10, 20, 40];
const QUICK_PPW: [usize; 2] = [5, 10];
const WAVELENGTHS: f64 = 10.0;
/// The accuracy criterion on the harmonic levels [dB].
const CRITERION_DB: f64 = 1.0;
/// Steps of the reference (per-interaction-list) path timed for the
/// "before" figure.
const REFERENCE_STEPS: u64 = 200;
const QUICK_REFERENCE_STEPS: u64 = 20;

/// What `fmu report` runs.
#[derive(Debug, Clone)]
pub struct Options {
    pub out: PathBuf,
    /// The finest spacing of the paper-scene ladder [m].
    pub finest: f64,
    /// The development / smoke-test version: two coarse rungs, short runs.
    pub quick: bool,
    /// Wall-time budget of the linearised ladder [s]: a rung whose estimated
    /// cost would take the ladder past it is not run (and the report says
    /// so).
    pub budget: f64,
}

impl Options {
    fn command(&self) -> String {
        let mut s = format!(
            "cargo run --profile tool -p fmu -- report --out {} --finest {:e} --budget-minutes {}",
            self.out.display(),
            self.finest,
            self.budget / 60.0
        );
        if self.quick {
            s.push_str(" --quick");
        }
        s
    }
}

/// What every section shares: the options, the paper's scene and its
/// defaults, the record's stop time, the ladder asked for and the
/// formulations of this build.
struct Plan<'a> {
    opts: &'a Options,
    paper: Scene,
    default_courant: f64,
    default_penalty: f64,
    default_l0: f64,
    stop: f64,
    /// The rungs asked for [m], coarsest first (the budget may end the
    /// ladder earlier).
    ladder_all: Vec<f64>,
    formulations: Vec<(i32, Formulation)>,
    /// Formulation 1, the paper's: single precision, the Courant study and
    /// the defaults are about it.
    f1: (i32, Formulation),
}

impl<'a> Plan<'a> {
    fn new(opts: &'a Options) -> Result<Self> {
        let paper = Scene::paper();
        let stop = if opts.quick { QUICK_STOP } else { STOP };
        let ladder_all: Vec<f64> = if opts.quick {
            QUICK_LADDER.to_vec()
        } else {
            LADDER
                .iter()
                .copied()
                .filter(|&l| l >= opts.finest * (1.0 - 1e-9))
                .collect()
        };
        anyhow::ensure!(
            !ladder_all.is_empty(),
            "--finest {} is coarser than the coarsest rung {} m",
            opts.finest,
            LADDER[0]
        );
        let formulations = verify::formulations();
        Ok(Plan {
            opts,
            default_courant: paper.solver.courant,
            default_penalty: paper.crack.penalty,
            default_l0: paper.mesh.spacing,
            paper,
            stop,
            ladder_all,
            f1: formulations[0],
            formulations,
        })
    }

    /// A run of the paper's scene at the default Courant number and
    /// penalty, rows at rest skipped, in double precision.
    fn spec(&self, l0: f64, crack: bool, form: GeometricForm, f: (i32, Formulation)) -> Spec {
        Spec {
            l0,
            crack,
            form,
            formulation: f,
            courant: self.default_courant,
            penalty: self.default_penalty,
            skip: true,
            auto: false,
            single: false,
        }
    }
}

fn form_name(f: GeometricForm) -> &'static str {
    match f {
        GeometricForm::Linearised => "linearised",
        GeometricForm::Current => "current",
    }
}

fn mm(l0: f64) -> String {
    format!("{}", l0 * 1e3)
}

fn pct(x: f64) -> String {
    format!("{:+.3} %", 100.0 * x)
}

fn fmt_order(o: f64) -> String {
    if o.is_finite() {
        format!("{o:.2}")
    } else {
        "-".into()
    }
}

/// `fmu report`.
pub fn report(opts: &Options) -> Result<()> {
    let started = Instant::now();
    let fig_dir = opts.out.join("accuracy-speed");
    std::fs::create_dir_all(&fig_dir).with_context(|| format!("creating {}", fig_dir.display()))?;
    let plan = Plan::new(opts)?;

    // (a) plane waves
    eprintln!("report: plane waves");
    let t_waves = Instant::now();
    let waves = measure::plane_waves(opts.quick)?;
    let waves_seconds = t_waves.elapsed().as_secs_f64();

    // (b) the ladder: formulation 1 linearised first, within the budget.
    let mut runs = measure::Runs::ladders(&plan)?;
    // The same rungs of formulations 1 and 3's linearised forms in single
    // precision.
    let single_runs = single::runs(&plan, &runs)?;
    // The Courant study at the FMU default's spacing if run, else the finest.
    let study = courant::Study::run(&plan, &runs);
    // The current-configuration form on the rungs at or above CURRENT_FINEST.
    runs.current_forms(&plan);
    // References per formulation (its linearised ladder with the crack).
    let refs = runs.references(&plan);

    // ------------------------------------------------------------ markdown
    let mut md = tables::header(&plan, waves_seconds);
    md.push_str(&tables::plane_waves(&plan, &waves));
    figures::plane_waves(&fig_dir.join("plane_waves.png"), &waves, &plan.formulations)?;
    let _ = writeln!(md, "![plane waves](accuracy-speed/plane_waves.png)\n");
    md.push_str(&tables::ladder(&plan, &runs, &refs));
    md.push_str(&single::heading());
    for (&f, (_, rf)) in plan.formulations.iter().zip(&refs) {
        if single::has_single(f.1) {
            md.push_str(&single::single_precision_md(
                f.0,
                &runs.ladder_of(f, GeometricForm::Linearised, true),
                &runs.ladder_of(f, GeometricForm::Linearised, false),
                &single::of(&single_runs, f),
                rf,
                measure::probe2_gate(&plan.paper, plan.stop),
            ));
        }
    }
    md.push_str(&figures::ladders(&plan, &runs, &refs, &fig_dir)?);
    md.push_str(&study.section(&plan, &fig_dir)?);
    let mut d = defaults::section(&plan, &runs, &refs, &single_runs, &study, &fig_dir)?;
    d.push_str(&refine::section(&plan, &runs, &refs, &single_runs)?);

    let md = md
        .replace(&format!("{DEFAULTS}\n"), &d)
        .replace(TOTAL, &format!("{:.0}", started.elapsed().as_secs_f64()));
    let path = opts.out.join("accuracy-speed.md");
    std::fs::write(&path, &md).with_context(|| format!("writing {}", path.display()))?;
    println!("wrote {} and {}/*.png", path.display(), fig_dir.display());
    Ok(())
}
