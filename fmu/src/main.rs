//! `fmu`: build, run and document MpsCrack.fmu.
//!
//! ```text
//! cargo run --profile tool -p fmu -- build [--model all|mpscrack|transducer] [--out PATH]
//! cargo run --profile tool -p fmu -- run [--fmu PATH] [--set NAME=VALUE]... [--stop-time T] [--step H] [SNAPSHOTS] --out DIR
//! cargo run --profile tool -p fmu -- paper --out DIR [--fmu PATH] [--set NAME=VALUE]... [--stop-time T] [--step H] [SNAPSHOTS]
//!   SNAPSHOTS: --snapshots DIR [--snapshot-interval S] [--snapshot-field u3|magnitude] [--snapshot-clip M] [--snapshot-no-vtk]
//! cargo run --profile tool -p fmu -- report --out DIR [--finest L0] [--budget-minutes M] [--quick]
//! cargo run -p fmu -- header [--check]
//! ```

use std::path::PathBuf;
use std::process::ExitCode;

use clap::{Args, Parser, Subcommand};
use fmu::runner::{Assignment, Experiment};

#[derive(Parser)]
#[command(name = "fmu", version, about = "Build, run and document MpsCrack.fmu")]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Compile the FMU libraries (cargo build --release -p mpscrack --lib,
    /// -p transducer --lib) and zip MpsCrack.fmu and Transducer.fmu.
    Build {
        /// Which FMU: both (all), or one of them.
        #[arg(long, value_enum, default_value_t = ModelArg::All)]
        model: ModelArg,
        /// The archive to write [default: <target dir>/fmu/<model>.fmu];
        /// only with a single --model.
        #[arg(long)]
        out: Option<PathBuf>,
        /// Package this already built library (libmpscrack.so,
        /// libtransducer.so) instead of running cargo build; only with a
        /// single --model.
        #[arg(long, value_name = "SO")]
        lib: Option<PathBuf>,
    },
    /// Simulate through the FMU; write DIR/probe.csv and DIR/summary.json.
    /// With --snapshots the engine runs in process instead of the FMU's
    /// library (the same scene from the same --set values, the same
    /// communication points and probe outputs; --fmu is not loaded), and
    /// the wavefield is written between its steps.
    Run {
        #[command(flatten)]
        exp: ExpArgs,
        #[command(flatten)]
        snap: SnapshotArgs,
        /// Output directory.
        #[arg(long)]
        out: PathBuf,
    },
    /// Run a scene on the engine directly (no FMU): the same probe.csv and
    /// summary.json as `run`.
    Native {
        #[command(flatten)]
        exp: ExpArgs,
        /// A TOML or JSON scene file over the paper's scene.
        #[arg(long)]
        scene: Option<PathBuf>,
        /// Output directory.
        #[arg(long)]
        out: PathBuf,
    },
    /// Reproduce the paper's comparison: with and without the crack, two
    /// instances in two threads; figures and harmonic levels in DIR. With
    /// --snapshots both cases run on the engine in process (as `run
    /// --snapshots`), their frames in DIR/with_crack and DIR/without_crack
    /// of the snapshot directory, on one colour scale.
    Paper {
        #[command(flatten)]
        exp: ExpArgs,
        #[command(flatten)]
        snap: SnapshotArgs,
        /// Output directory.
        #[arg(long)]
        out: PathBuf,
    },
    /// The accuracy/speed report: plane waves, the paper's scene on a
    /// resolution ladder with and without the crack, a Courant study, both
    /// geometric forms; writes DIR/accuracy-speed.md and
    /// DIR/accuracy-speed/*.png (on the engine directly, no FMU).
    Report {
        /// Output directory (docs for the committed report).
        #[arg(long)]
        out: PathBuf,
        /// Finest spacing of the ladder 0.5, 0.25, 0.125, 0.0625 mm [m].
        #[arg(long, default_value_t = 0.0625e-3)]
        finest: f64,
        /// Wall-time budget of the ladder [min]: a rung that would take it
        /// past this (estimated from the previous rung) is not run.
        #[arg(long, default_value_t = 25.0)]
        budget_minutes: f64,
        /// Two coarse rungs (1 and 0.5 mm) and short records: for
        /// development and the smoke test.
        #[arg(long)]
        quick: bool,
    },
    /// Regenerate src/fmi2/MpsCrack.h with cbindgen.
    Header {
        /// Only compare with the committed header; exit 1 if it differs.
        #[arg(long)]
        check: bool,
    },
}

#[derive(Clone, Copy, clap::ValueEnum)]
enum ModelArg {
    All,
    Mpscrack,
    Transducer,
}

#[derive(Args)]
struct ExpArgs {
    /// The FMU [default: <target dir>/fmu/MpsCrack.fmu].
    #[arg(long)]
    fmu: Option<PathBuf>,
    /// Set a parameter or input before initialization (repeatable); the type
    /// comes from the FMU's modelDescription.xml (with --snapshots from the
    /// scene's parameter; Boolean: true/false/1/0).
    #[arg(long = "set", value_name = "NAME=VALUE")]
    sets: Vec<Assignment>,
    /// Stop time [s] [default: the DefaultExperiment's stopTime, 5.5e-5].
    #[arg(long, value_name = "T")]
    stop_time: Option<f64>,
    /// Communication step [s] [default: the DefaultExperiment's stepSize,
    /// 2e-8].
    #[arg(long, value_name = "H")]
    step: Option<f64>,
}

#[derive(Args)]
struct SnapshotArgs {
    /// Write the wavefield to DIR: frame_NNNN.png (the field over the plate
    /// with the cracks, the probes and the driven aperture marked, the
    /// time on each), wavefield.gif (the frames animated), frames.csv,
    /// and for ParaView vtk/frame_NNNN.vti (u1, u3 at every lattice site)
    /// with wavefield.pvd (the frames' times). Runs the engine in process.
    #[arg(long, value_name = "DIR")]
    snapshots: Option<PathBuf>,
    /// Time between frames [s]; the first frame is at t = 0.
    #[arg(long, value_name = "S", default_value_t = fmu::snapshots::DEFAULT_INTERVAL, requires = "snapshots")]
    snapshot_interval: f64,
    /// The field shown: u3 on a symmetric scale, or |u| = sqrt(u1^2 + u3^2).
    #[arg(long, value_enum, default_value_t = fmu::snapshots::Field::U3, requires = "snapshots")]
    snapshot_field: fmu::snapshots::Field,
    /// The colour scale's end [m], the same on every frame; values beyond it
    /// saturate [default: the largest |field| of the run, of both cases in
    /// `paper`].
    #[arg(long, value_name = "M", requires = "snapshots")]
    snapshot_clip: Option<f64>,
    /// No VTK files (PNG, GIF and frames.csv only).
    #[arg(long, requires = "snapshots")]
    snapshot_no_vtk: bool,
}

impl SnapshotArgs {
    fn options(self) -> Option<fmu::snapshots::Snapshots> {
        self.snapshots.map(|dir| fmu::snapshots::Snapshots {
            dir,
            interval: self.snapshot_interval,
            field: self.snapshot_field,
            clip: self.snapshot_clip,
            vtk: !self.snapshot_no_vtk,
        })
    }
}

impl ExpArgs {
    fn split(self) -> (PathBuf, Experiment) {
        (
            self.fmu.unwrap_or_else(fmu::package::default_fmu_path),
            Experiment {
                sets: self.sets,
                stop_time: self.stop_time,
                step: self.step,
            },
        )
    }
}

fn build(model: ModelArg, out: Option<PathBuf>, lib: Option<PathBuf>) -> anyhow::Result<()> {
    use fmu::package::{build_model, Model};
    let models: &[Model] = match model {
        ModelArg::All => &Model::ALL,
        ModelArg::Mpscrack => &[Model::MpsCrack],
        ModelArg::Transducer => &[Model::Transducer],
    };
    if models.len() > 1 && (out.is_some() || lib.is_some()) {
        anyhow::bail!("--out and --lib need a single --model (mpscrack or transducer)");
    }
    for &m in models {
        let path = out.clone().unwrap_or_else(|| m.default_path());
        build_model(m, &path, lib.as_deref())?;
    }
    Ok(())
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    let result = match cli.command {
        Command::Build { model, out, lib } => build(model, out, lib).map(|_| true),
        Command::Run { exp, snap, out } => {
            let (path, exp) = exp.split();
            fmu::runner::run(&path, &exp, &out, snap.options().as_ref()).map(|_| true)
        }
        Command::Native { exp, scene, out } => {
            let (_, exp) = exp.split();
            fmu::native::native(scene.as_deref(), &exp, &out).map(|_| true)
        }
        Command::Paper { exp, snap, out } => {
            let (path, exp) = exp.split();
            fmu::paper::paper(&path, &exp, &out, snap.options().as_ref()).map(|_| true)
        }
        Command::Report {
            out,
            finest,
            budget_minutes,
            quick,
        } => fmu::report::report(&fmu::report::Options {
            out,
            finest,
            quick,
            budget: budget_minutes * 60.0,
        })
        .map(|_| true),
        Command::Header { check } => fmu::header::header(check),
    };
    match result {
        Ok(true) => ExitCode::SUCCESS,
        Ok(false) => ExitCode::FAILURE,
        Err(e) => {
            eprintln!("error: {e:#}");
            ExitCode::FAILURE
        }
    }
}
