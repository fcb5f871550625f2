//! The FMI 2.0 Co-Simulation importer of the MpsCrack integration tests:
//! loads the built cdylib (target/<profile>/libmpscrack.so or
//! target/<profile>/deps/libmpscrack.so, next to the test binary in
//! target/<profile>/deps/) with libloading and calls its 34 functions the
//! way an importer does, through the C ABI only. The tests never link the
//! `mpscrack` rlib, so every call goes through the exported symbols.
//!
//! `cargo test --test NAME` builds the cdylib with the lib target; after a
//! change to src/ or fmi-export/ a plain `cargo build` keeps it fresh.
//!
//! The loading, the 34 functions, the logger callback and the calls are
//! the workspace's one importer (`fmi-import`); this module adds what the
//! MpsCrack tests share: the scene, the outputs, the experiment set-up.
//! Messages reach each instance's [`Collector`] through
//! componentEnvironment, never through a global.
#![allow(dead_code)]

use std::path::PathBuf;
use std::sync::{LazyLock, OnceLock};

pub use fmi_export::ffi::*;
pub use model_description::vr;

/// The resource location passed to fmi2Instantiate (the tests use no
/// resource files; the directory need not exist).
pub const RESOURCES: &str = "file:///tmp/mpscrack-fmu-tests/resources";

/// The small scene of these tests: l0 = 1 mm gives 51 x 101 particles.
pub const SPACING: f64 = 1e-3;
pub const PARTICLES: i32 = 51 * 101;

/// Every Real output, in the order of [`Outputs`].
pub const OUTPUTS: [u32; 7] = [
    vr::PROBE_U1,
    vr::PROBE_U3,
    vr::PROBE2_U1,
    vr::PROBE2_U3,
    vr::CRACK_OPENING,
    vr::CRACK_CONTACT_RATIO,
    vr::DRIVE_U3,
];
/// Their names, from the model description.
pub static OUTPUT_NAMES: LazyLock<[&str; 7]> = LazyLock::new(|| {
    OUTPUTS.map(|r| {
        model_description::by_vr(model_description::Kind::Real, r)
            .expect("an output of the model description")
            .name
    })
});
pub type Outputs = [f64; 7];

#[allow(unused_imports)] // each test file uses some of them
pub use fmi_import::{as_logger, collecting_logger, Collector, Fixed, Record};

/// The loaded library and its 34 functions.
pub type Fmu = fmi_import::Api;

/// The cdylib: the newer of target/<profile>/deps/libmpscrack.so (what
/// `cargo test` rebuilds with the lib target) and
/// target/<profile>/libmpscrack.so (what `cargo build` uplifts).
pub fn library_path() -> PathBuf {
    fmi_import::cdylib_beside_test("mpscrack")
}

/// The library, loaded once per test process (every test and thread shares
/// it, as importers do).
pub fn fmu() -> &'static Fmu {
    static FMU: OnceLock<Fmu> = OnceLock::new();
    FMU.get_or_init(|| {
        Fmu::load(&library_path()).unwrap_or_else(|e| panic!("cannot load MpsCrack: {e}"))
    })
}

pub fn guid() -> &'static str {
    model_description::guid()
}

/// How to call fmi2Instantiate: the importer's arguments.
pub use fmi_import::Instantiate as InstantiateArgs;

/// The arguments of these tests: a Co-Simulation instance "mps" with the
/// GUID, [`RESOURCES`] and the collecting logger, logging off; other
/// arguments as `InstantiateArgs { fmu_type: 7, ..args() }`.
pub fn args() -> InstantiateArgs<'static> {
    InstantiateArgs {
        name: Some("mps"),
        guid: Some(guid()),
        resources: Some(RESOURCES),
        ..Default::default()
    }
}

/// An instance and its log, freed on drop unless already freed: the
/// importer's [`fmi_import::Instance`] (every call with its raw status,
/// `c`, `log`, `records`, ...) and the helpers of these tests.
pub struct Inst(fmi_import::Instance<'static>);

impl std::ops::Deref for Inst {
    type Target = fmi_import::Instance<'static>;
    fn deref(&self) -> &Self::Target {
        &self.0
    }
}

impl std::ops::DerefMut for Inst {
    fn deref_mut(&mut self) -> &mut Self::Target {
        &mut self.0
    }
}

/// fmi2Instantiate with `args`; the component may be NULL.
pub fn instantiate_with(args: InstantiateArgs<'_>) -> Inst {
    let inst = fmi_import::Instance::new(fmu(), args);
    Inst(inst.expect("no NUL byte in the arguments"))
}

/// fmi2Instantiate through the bare symbol: `name`, Co-Simulation, the
/// GUID, no resource location, `callbacks`, not visible, logging off; the
/// component may be NULL (the caller frees it).
///
/// # Safety
/// `callbacks` is NULL or valid for the call.
pub unsafe fn instantiate_raw(
    name: &str,
    callbacks: *const fmi2CallbackFunctions,
) -> fmi2Component {
    let name = std::ffi::CString::new(name).unwrap();
    let g = std::ffi::CString::new(guid()).unwrap();
    // SAFETY: valid strings; `callbacks` by the contract.
    unsafe {
        (fmu().instantiate)(
            name.as_ptr(),
            fmi2CoSimulation,
            g.as_ptr(),
            std::ptr::null(),
            callbacks,
            fmi2False,
            fmi2False,
        )
    }
}

/// A Co-Simulation instance with the collecting logger (must succeed).
pub fn instantiate(name: &str) -> Inst {
    let inst = instantiate_with(InstantiateArgs {
        name: Some(name),
        ..args()
    });
    assert!(!inst.c.is_null(), "fmi2Instantiate: {:?}", inst.records());
    inst
}

/// The parameters of an experiment, set in initialization mode.
#[derive(Clone, Debug)]
pub struct Setup {
    pub stop: f64,
    pub reals: Vec<(u32, f64)>,
    pub integers: Vec<(u32, i32)>,
    pub booleans: Vec<(u32, bool)>,
}

impl Setup {
    /// No parameter set: the start values of the model description.
    pub fn none() -> Setup {
        Setup {
            stop: model_description::DEFAULT_STOP_TIME,
            reals: vec![],
            integers: vec![],
            booleans: vec![],
        }
    }
    /// l0 = 1 mm, with the crack, probe A moved up to x3 = 90 mm (10 mm
    /// below the driven top face, reached after ~3 us) so short runs see
    /// the wave there too; stop time `stop`. By the paper's method
    /// (formulation 1 in double precision: the lattice of 51 x 101
    /// particles and the figures these tests compare); [`Setup::none`]
    /// keeps the defaults' formulation 3 in single precision.
    pub fn small(stop: f64) -> Setup {
        Setup {
            stop,
            reals: vec![(vr::MESH_SPACING, SPACING), (vr::PROBE_X3, 0.09)],
            integers: vec![(vr::SOLVER_FORMULATION, 1)],
            booleans: vec![
                (vr::CRACK_ENABLED, true),
                (vr::SOLVER_SINGLE_PRECISION, false),
            ],
        }
    }
    pub fn real(mut self, r: u32, x: f64) -> Setup {
        self.reals.retain(|(v, _)| *v != r);
        self.reals.push((r, x));
        self
    }
    pub fn integer(mut self, r: u32, i: i32) -> Setup {
        self.integers.retain(|(v, _)| *v != r);
        self.integers.push((r, i));
        self
    }
    pub fn boolean(mut self, r: u32, b: bool) -> Setup {
        self.booleans.retain(|(v, _)| *v != r);
        self.booleans.push((r, b));
        self
    }
}

/// A size field of /proc/self/status ("VmRSS", "VmHWM", ...) [bytes].
pub fn proc_status_bytes(field: &str) -> usize {
    let status = std::fs::read_to_string("/proc/self/status").expect("/proc/self/status");
    let line = status
        .lines()
        .find(|l| l.strip_prefix(field).is_some_and(|r| r.starts_with(':')))
        .unwrap_or_else(|| panic!("{field} line"));
    let kb: usize = line
        .split_whitespace()
        .nth(1)
        .and_then(|x| x.parse().ok())
        .unwrap_or_else(|| panic!("{field} value"));
    kb * 1024
}

/// Whether `s` is fmi2OK or fmi2Warning.
pub fn ok_or_warning(s: fmi2Status) -> bool {
    s == fmi2OK || s == fmi2Warning
}

// The helpers of these tests, on the importer's calls.
impl Inst {
    /// An instance with a NULL component (never instantiated).
    pub fn null() -> Inst {
        Inst(fmi_import::Instance::null(fmu()))
    }

    /// Whether a logged message (printf-rendered) contains every needle.
    pub fn logged(&self, needles: &[&str]) -> bool {
        self.records()
            .iter()
            .any(|r| needles.iter().all(|n| r.text().contains(n)))
    }

    /// Whether an error (status fmi2Error, category logStatusError) with
    /// every needle was logged.
    pub fn logged_error(&self, needles: &[&str]) -> bool {
        self.records().iter().any(|r| {
            r.status == fmi2Error
                && r.category == "logStatusError"
                && needles.iter().all(|n| r.text().contains(n))
        })
    }

    pub fn real(&self, r: u32) -> f64 {
        let (s, v) = self.get_reals(&[r]);
        assert_eq!(s, fmi2OK, "fmi2GetReal({r}): {:?}", self.records());
        v[0]
    }

    /// Every Real output.
    pub fn outputs(&self) -> Outputs {
        let (s, v) = self.get_reals(&OUTPUTS);
        assert_eq!(s, fmi2OK, "fmi2GetReal(outputs): {:?}", self.records());
        v.try_into().unwrap()
    }

    /// Sets the parameters of `setup` (in the current state), asserting OK.
    pub fn set_parameters(&self, setup: &Setup) {
        for &(r, x) in &setup.reals {
            assert_eq!(
                self.set_reals(&[r], &[x]),
                fmi2OK,
                "vr {r} = {x}: {:?}",
                self.records()
            );
        }
        for &(r, i) in &setup.integers {
            assert_eq!(
                self.set_integers(&[r], &[i]),
                fmi2OK,
                "vr {r} = {i}: {:?}",
                self.records()
            );
        }
        for &(r, b) in &setup.booleans {
            let b = if b { fmi2True } else { fmi2False };
            assert_eq!(
                self.set_booleans(&[r], &[b]),
                fmi2OK,
                "vr {r}: {:?}",
                self.records()
            );
        }
    }

    /// setupExperiment(0, stop), enterInit, the parameters, exitInit
    /// (fmi2OK: advice such as l0 = 1 mm being coarse is logged, not a
    /// warning status).
    pub fn init(&self, setup: &Setup) {
        assert_eq!(self.setup_experiment(0.0, Some(setup.stop)), fmi2OK);
        assert_eq!(self.enter_init(), fmi2OK);
        self.set_parameters(setup);
        let s = self.exit_init();
        assert_eq!(s, fmi2OK, "exitInit: {:?}", self.records());
    }

    /// `n` steps of `h` from the communication point `t0`; the time
    /// advances as t += h (as an importer's master does), and the outputs
    /// after each step are returned with their times.
    pub fn run(&self, t0: f64, h: f64, n: usize) -> Vec<(f64, Outputs)> {
        let mut t = t0;
        (0..n)
            .map(|i| {
                let s = self.step(t, h);
                assert_eq!(s, fmi2OK, "step {i} at t = {t:e}: {:?}", self.records());
                t += h;
                (t, self.outputs())
            })
            .collect()
    }
}

/// Asserts two runs are equal bit for bit (NaN-safe, -0 vs 0 distinct).
pub fn assert_bitwise(a: &[(f64, Outputs)], b: &[(f64, Outputs)], what: &str) {
    assert_eq!(a.len(), b.len(), "{what}: lengths");
    for (k, ((ta, oa), (tb, ob))) in a.iter().zip(b).enumerate() {
        assert_eq!(ta.to_bits(), tb.to_bits(), "{what}: time of step {k}");
        for j in 0..7 {
            assert_eq!(
                oa[j].to_bits(),
                ob[j].to_bits(),
                "{what}: {} at step {k} (t = {ta:e}): {:e} vs {:e}",
                OUTPUT_NAMES[j],
                oa[j],
                ob[j]
            );
        }
    }
}
