//! MpsCrack.fmu through a second, independent FMI 2.0 importer: the `fmi`
//! crate (rust-fmi, FMI 2 Co-Simulation import), next to our own
//! `fmu::importer`.
//!
//! The FMU under test is packaged by `fmu::package::write_fmu` from the
//! debug cdylib (a release build of the library would cost minutes): `cargo
//! test -p fmu` builds `mpscrack` as a dependency and, its crate types
//! including cdylib, leaves target/<profile>/deps/libmpscrack.so; if that is
//! missing the test builds it with `cargo build -p mpscrack --lib` into the
//! same target directory.
//!
//! What the `fmi` crate does differently from our importer, and so what
//! these tests cover on top of tests/fmu_api/ and the fmpy tests: it
//! parses modelDescription.xml strictly (fmi-schema: an unknown attribute on
//! most elements is an error), unzips with its own zip and tempfile, passes
//! a resource URI without a trailing slash, the C `calloc`/`free` as memory
//! callbacks, and a C variadic logger that formats each message with
//! `vsnprintf` (ours never expands a format).

mod common;

use std::path::{Path, PathBuf};
use std::sync::{Mutex, OnceLock};

use fmi::fmi2::import::Fmi2Import;
use fmi::fmi2::instance::{CoSimulation, Common, InstanceCS};
use fmi::fmi2::{Fmi2Error, Fmi2Res};
use fmi::traits::{FmiImport, FmiStatus};
use model_description::vr;

/// The run of every test: l0 = 1 mm (51 x 101 particles, fast even in a
/// debug build; the FMU warns that it resolves the wavelength coarsely) and
/// probe A at x3 = 90 mm, 10 mm below the driven top face, so the burst
/// reaches it well within 10 us.
const SPACING: f64 = 1e-3;
const PROBE_X3: f64 = 0.09;
/// solver.threads: one worker, so tests running side by side do not
/// oversubscribe the cores (results are bit-identical for any count).
const THREADS: i32 = 1;
const H: f64 = 1e-7;
const STEPS: usize = 100;
const STOP: f64 = STEPS as f64 * H;
/// The outputs recorded after each step.
const RECORDED: [u32; 2] = [vr::PROBE_U3, vr::CRACK_CONTACT_RATIO];

/// The communication point before step `i` (the same expression in both
/// importers, so both pass the same doubles).
fn t(i: usize) -> f64 {
    i as f64 * H
}

// ---------------------------------------------------------------------------
// The FMU under test
// ---------------------------------------------------------------------------

/// MpsCrack.fmu around the debug cdylib, in a temporary directory of the
/// caller's (removed when it is dropped).
fn package() -> (tempfile::TempDir, PathBuf) {
    let dir = tempfile::Builder::new()
        .prefix("mpscrack-fmi-crate-")
        .tempdir()
        .expect("temporary directory");
    let fmu = dir.path().join("MpsCrack.fmu");
    fmu::package::write_fmu(&fmu, common::cdylib()).expect("write_fmu");
    (dir, fmu)
}

// ---------------------------------------------------------------------------
// The FMU's messages through the fmi crate's logger
// ---------------------------------------------------------------------------

/// The fmi crate's C logger formats each message and hands it to the `log`
/// facade with the instance name as target (module path "logger"); this
/// collects them for every test of this binary.
struct Collect(Mutex<Vec<(log::Level, String, String)>>);

impl log::Log for Collect {
    fn enabled(&self, _: &log::Metadata) -> bool {
        true
    }
    fn log(&self, r: &log::Record) {
        if r.module_path() == Some("logger") {
            let msg = (r.level(), r.target().to_string(), r.args().to_string());
            eprintln!("[{}] {:?} {}", msg.1, msg.0, msg.2);
            self.0.lock().unwrap_or_else(|e| e.into_inner()).push(msg);
        }
    }
    fn flush(&self) {}
}

static LOG: Collect = Collect(Mutex::new(Vec::new()));

fn install_logger() {
    static ONCE: OnceLock<()> = OnceLock::new();
    ONCE.get_or_init(|| {
        log::set_logger(&LOG).expect("the only logger of this test binary");
        log::set_max_level(log::LevelFilter::Trace);
    });
}

/// The messages logged so far for instance `name`: (level, message).
fn messages(name: &str) -> Vec<(log::Level, String)> {
    LOG.0
        .lock()
        .unwrap_or_else(|e| e.into_inner())
        .iter()
        .filter(|(_, target, _)| target == name)
        .map(|(level, _, msg)| (*level, msg.clone()))
        .collect()
}

// ---------------------------------------------------------------------------
// A run through the fmi crate
// ---------------------------------------------------------------------------

/// `r` is fmi2OK.
#[track_caller]
fn ok(r: Result<Fmi2Res, Fmi2Error>, call: &str) {
    assert!(matches!(r, Ok(Fmi2Res::OK)), "{call}: {r:?}");
}

/// Imports `fmu`, instantiates it as a co-simulation slave named `name`,
/// sets the parameters of the run by value reference and initializes it
/// (setupExperiment from 0 to [`STOP`]); every call must return fmi2OK,
/// fmi2ExitInitializationMode too (the coarse lattice is advice, logged).
fn initialized(fmu: &Path, name: &str) -> (Fmi2Import, InstanceCS) {
    install_logger();
    let import: Fmi2Import = fmi::import::from_path(fmu).expect("fmi::import::from_path");
    let mut inst = import
        .instantiate_cs(name, false, false)
        .expect("instantiate_cs");
    assert_eq!(Common::get_version(&inst), "2.0");
    assert_eq!(inst.get_types_platform(), "default");
    ok(
        inst.set_debug_logging(
            true,
            &[
                "logStatusWarning",
                "logStatusError",
                "logScene",
                "logAdvice",
            ],
        ),
        "fmi2SetDebugLogging",
    );
    ok(
        inst.set_real(&[vr::MESH_SPACING, vr::PROBE_X3], &[SPACING, PROBE_X3]),
        "fmi2SetReal",
    );
    ok(
        inst.set_integer(&[vr::SOLVER_THREADS], &[THREADS]),
        "fmi2SetInteger",
    );
    ok(
        inst.setup_experiment(None, 0.0, Some(STOP)),
        "fmi2SetupExperiment",
    );
    ok(
        inst.enter_initialization_mode(),
        "fmi2EnterInitializationMode",
    );
    ok(
        inst.exit_initialization_mode(),
        "fmi2ExitInitializationMode",
    );
    (import, inst)
}

/// fmi2DoStep from step `from` to step `to`, recording [`RECORDED`] after
/// each step.
fn steps(inst: &mut InstanceCS, from: usize, to: usize) -> Vec<[f64; 2]> {
    (from..to)
        .map(|i| {
            ok(inst.do_step(t(i), H, true), "fmi2DoStep");
            let mut out = [0.0; 2];
            ok(inst.get_real(&RECORDED, &mut out), "fmi2GetReal");
            out
        })
        .collect()
}

/// The same run through our importer.
fn steps_ours(fmu: &Path) -> Vec<[f64; 2]> {
    let fmu = fmu::importer::Fmu::open(fmu).expect("importer::Fmu::open");
    let inst = fmu.instantiate_default("ours").expect("instantiate");
    inst.set_real("mesh.spacing", SPACING).unwrap();
    inst.set_real("probe.x3", PROBE_X3).unwrap();
    inst.set_integer("solver.threads", THREADS).unwrap();
    inst.setup_experiment(0.0, Some(STOP)).unwrap();
    inst.enter_initialization_mode().unwrap();
    inst.exit_initialization_mode().unwrap();
    let run = (0..STEPS)
        .map(|i| {
            inst.do_step(t(i), H).unwrap();
            let mut out = [0.0; 2];
            inst.get_reals_vr(&RECORDED, &mut out).unwrap();
            out
        })
        .collect();
    inst.terminate().unwrap();
    run
}

fn peak(run: &[[f64; 2]]) -> f64 {
    run.iter().map(|o| o[0].abs()).fold(0.0, f64::max)
}

// ---------------------------------------------------------------------------
// Tests
// ---------------------------------------------------------------------------

/// Goal: fmi-schema, the strict parser of the fmi crate, reads the
/// modelDescription.xml of the packaged FMU, and reads it as we wrote it.
/// Setup: `fmi::import::from_path` of the FMU; its parsed model description.
/// Reference: the interface crate (model_description: GUID, model
/// identifier, every variable's name and value reference in order, the
/// default experiment) and the capability flags the FMU implements.
/// Tolerance: exact (the default experiment's doubles are written
/// round-trip).
#[test]
fn fmi_crate_parses_the_model_description() {
    let (_dir, fmu) = package();
    let import: Fmi2Import = fmi::import::from_path(&fmu).expect("fmi::import::from_path");
    let md = import.model_description();
    assert_eq!(md.fmi_version, "2.0");
    assert_eq!(md.model_name, "MpsCrack");
    assert_eq!(md.guid, model_description::guid());
    assert!(md.model_exchange.is_none());
    let cs = md.co_simulation.as_ref().expect("a CoSimulation element");
    assert_eq!(cs.model_identifier, model_description::MODEL_IDENTIFIER);
    assert_eq!(cs.can_get_and_set_fmu_state, Some(true));
    assert_eq!(cs.can_serialize_fmu_state, Some(true));
    assert_eq!(cs.can_be_instantiated_only_once_per_process, Some(false));
    let names: Vec<(&str, u32)> = md
        .get_model_variables()
        .map(|v| (v.name.as_str(), v.value_reference))
        .collect();
    let expected: Vec<(&str, u32)> = model_description::VARIABLES
        .iter()
        .map(|v| (v.name, v.vr))
        .collect();
    assert_eq!(names, expected);
    let de = md.default_experiment.as_ref().expect("a DefaultExperiment");
    assert_eq!(de.start_time, Some(0.0));
    assert_eq!(de.stop_time, Some(model_description::DEFAULT_STOP_TIME));
    assert_eq!(de.step_size, Some(model_description::DEFAULT_STEP_SIZE));
    let outputs = &md.model_structure.outputs.unknowns;
    let ours = model_description::VARIABLES
        .iter()
        .filter(|v| v.causality == model_description::Causality::Output)
        .count();
    assert_eq!(outputs.len(), ours);
}

/// Goal: the fmi crate runs the FMU end to end, and gives the same record
/// as our importer (one FMU, two independent importers).
/// Setup: the FMU packaged from the debug cdylib; through the fmi crate:
/// instantiate (CoSimulation), fmi2SetReal mesh.spacing = 1 mm and probe.x3
/// = 90 mm and fmi2SetInteger solver.threads = 1 by value reference,
/// setupExperiment(0, stop 10 us), enter/exit initialization, 100 doSteps
/// of h = 0.1 us, probe.u3 and crack.contactRatio after each, terminate;
/// then the same run through `fmu::importer` (parameters by name).
/// Reference: every call returns fmi2OK, exitInitializationMode too, and
/// its advice (fewer particles per wavelength than recommended) reaches the
/// fmi crate's logger below warning level; the burst reaches probe
/// A (peak |probe.u3| above 5 % of the 10 nm drive amplitude); the
/// contact ratio stays in [0, 1]; our importer's record.
/// Tolerance: probe.u3 to 1e-12 of its peak and contactRatio to 1e-12
/// between the importers (the engine is deterministic: the records are in
/// fact identical).
#[test]
fn fmi_crate_runs_the_fmu_as_our_importer_does() {
    let (_dir, fmu) = package();
    let (_import, mut inst) = initialized(&fmu, "fmi-crate");
    let warned = messages("fmi-crate");
    assert!(
        warned.iter().any(|(level, msg)| *level > log::Level::Warn
            && msg.contains("mesh.spacing = 0.001 m")
            && msg.contains("particles per wavelength")),
        "no particles-per-wavelength advice through the fmi crate's logger: {warned:?}"
    );
    let run = steps(&mut inst, 0, STEPS);
    ok(inst.terminate(), "fmi2Terminate");
    drop(inst);

    for (i, o) in run.iter().enumerate() {
        assert!(o[0].is_finite(), "probe.u3 = {} after step {i}", o[0]);
        assert!(
            (0.0..=1.0).contains(&o[1]),
            "crack.contactRatio = {} after step {i}",
            o[1]
        );
    }
    let peak = peak(&run);
    assert!(peak > 5e-10, "peak |probe.u3| = {peak:e} m");

    let ours = steps_ours(&fmu);
    assert_eq!(ours.len(), run.len());
    let du3 = run
        .iter()
        .zip(&ours)
        .map(|(a, b)| (a[0] - b[0]).abs())
        .fold(0.0, f64::max);
    let dratio = run
        .iter()
        .zip(&ours)
        .map(|(a, b)| (a[1] - b[1]).abs())
        .fold(0.0, f64::max);
    eprintln!("peak |probe.u3| {peak:e} m; fmi crate vs ours: probe.u3 {du3:e} m, contactRatio {dratio:e}");
    assert!(du3 <= 1e-12 * peak, "probe.u3 differs by {du3:e} m");
    assert!(dratio <= 1e-12, "crack.contactRatio differs by {dratio:e}");
}

/// Goal: the FMU state functions as the fmi crate calls them: a rewind to a
/// saved state, and to a serialized and deserialized copy of it, continues
/// exactly as the first time.
/// Setup: the run of `fmi_crate_runs_the_fmu_as_our_importer_does` through
/// the fmi crate; fmi2GetFMUstate at 5 us; steps to 10 us (record A);
/// fmi2SetFMUstate back to 5 us and the same steps (record B);
/// fmi2SerializeFMUstate of the saved state, fmi2DeSerializeFMUstate,
/// fmi2SetFMUstate of the copy and the same steps (record C).
/// Reference: A; probe.u3 right after each rewind equals its value at 5 us.
/// Tolerance: bit-identical (a restored state is exact).
#[test]
fn fmi_crate_rewinds_to_a_saved_state() {
    let (_dir, fmu) = package();
    let (_import, mut inst) = initialized(&fmu, "fmi-crate-state");
    let mid = STEPS / 2;
    let before = steps(&mut inst, 0, mid);
    let at_mid = before.last().expect("steps before the rewind")[0];
    let saved = inst.get_fmu_state().expect("fmi2GetFMUstate");
    let first = steps(&mut inst, mid, STEPS);

    let probe_u3 = |inst: &mut InstanceCS| {
        let mut v = [0.0];
        ok(inst.get_real(&[vr::PROBE_U3], &mut v), "fmi2GetReal");
        v[0]
    };
    let bits = |run: &[[f64; 2]]| -> Vec<[u64; 2]> {
        run.iter()
            .map(|o| [o[0].to_bits(), o[1].to_bits()])
            .collect()
    };

    ok(inst.set_fmu_state(&saved).ok(), "fmi2SetFMUstate");
    assert_eq!(probe_u3(&mut inst).to_bits(), at_mid.to_bits());
    let again = steps(&mut inst, mid, STEPS);
    assert_eq!(
        bits(&again),
        bits(&first),
        "continuation after fmi2SetFMUstate"
    );

    let bytes = inst
        .serialize_fmu_state(&saved)
        .expect("fmi2SerializeFMUstate");
    assert!(!bytes.is_empty());
    let copy = inst
        .deserialize_fmu_state(&bytes)
        .expect("fmi2DeSerializeFMUstate");
    ok(
        inst.set_fmu_state(&copy).ok(),
        "fmi2SetFMUstate (deserialized)",
    );
    assert_eq!(probe_u3(&mut inst).to_bits(), at_mid.to_bits());
    let from_copy = steps(&mut inst, mid, STEPS);
    assert_eq!(
        bits(&from_copy),
        bits(&first),
        "continuation after fmi2DeSerializeFMUstate"
    );
    let whole: Vec<[f64; 2]> = before.iter().chain(&first).copied().collect();
    assert!(
        peak(&whole) > 5e-10,
        "peak |probe.u3| = {:e} m",
        peak(&whole)
    );
    ok(inst.terminate(), "fmi2Terminate");
    // The saved states are freed (fmi2FreeFMUstate) with the instance.
}
