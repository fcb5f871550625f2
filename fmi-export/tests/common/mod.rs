//! The importer of the integration tests: the counter example
//! (target/<profile>/examples/libcounter.so, built by `cargo test` before
//! the tests run) through the workspace's one importer (`fmi-import`: its
//! 34 functions, the collecting logger, the calls with their raw statuses).
//! `cargo test --test NAME` alone does not rebuild examples: run plain
//! `cargo test -p fmi-export` after changing the layer.
#![allow(dead_code)]

use std::path::PathBuf;

use fmi_export::ffi::*;
#[allow(unused_imports)] // for the tests that call the shims directly (direct.rs)
pub use fmi_import::{collecting_logger, Collector, Record};

pub const GUID: &str = "{8c4e810f-3df3-4a00-8276-176fa3c9f000}";

pub const U: u32 = 0;
pub const X: u32 = 1;
pub const TAU: u32 = 2;
pub const STEPS: u32 = 10;
pub const MODE: u32 = 11;
pub const FLAG: u32 = 20;
pub const LABEL: u32 = 30;

/// The loaded counter example and its 34 functions.
pub struct Fmu(fmi_import::Api);

impl std::ops::Deref for Fmu {
    type Target = fmi_import::Api;
    fn deref(&self) -> &fmi_import::Api {
        &self.0
    }
}

/// target/<profile>/examples/libcounter.so, found from the test binary in
/// target/<profile>/deps/.
pub fn library_path() -> PathBuf {
    let exe = std::env::current_exe().expect("current_exe");
    let profile_dir = exe
        .parent()
        .and_then(|deps| deps.parent())
        .expect("target/<profile>/deps/<test>");
    profile_dir.join("examples").join(format!(
        "{}counter{}",
        std::env::consts::DLL_PREFIX,
        std::env::consts::DLL_SUFFIX
    ))
}

impl Fmu {
    pub fn load() -> Fmu {
        let path = library_path();
        let api = fmi_import::Api::load(&path)
            .unwrap_or_else(|e| panic!("cannot load {e}; run `cargo test`"));
        Fmu(api)
    }

    /// Instantiates with the collecting logger; `c` may be NULL. The
    /// callbacks struct is cleared right after the call, so the layer must
    /// have copied it.
    pub fn instantiate_with(
        &self,
        name: Option<&str>,
        fmu_type: fmi2Type,
        guid: Option<&str>,
        resources: Option<&str>,
        logging_on: bool,
    ) -> Inst<'_> {
        let inst = fmi_import::Instance::new(
            &self.0,
            fmi_import::Instantiate {
                name,
                fmu_type,
                guid,
                resources,
                logging_on,
                scrub_callbacks: true,
                ..Default::default()
            },
        )
        .expect("no NUL byte in the arguments");
        Inst { fmu: self, inst }
    }

    pub fn instantiate(&self, name: &str) -> Inst<'_> {
        let inst = self.instantiate_with(Some(name), fmi2CoSimulation, Some(GUID), None, false);
        assert!(
            !inst.c.is_null(),
            "instantiate failed: {:?}",
            inst.records()
        );
        inst
    }
}

/// An instance and its log, freed on drop unless already freed: the
/// importer's [`fmi_import::Instance`] (every call with its raw status)
/// and the helpers of these tests.
pub struct Inst<'a> {
    pub fmu: &'a Fmu,
    inst: fmi_import::Instance<'a>,
}

impl<'a> std::ops::Deref for Inst<'a> {
    type Target = fmi_import::Instance<'a>;
    fn deref(&self) -> &Self::Target {
        &self.inst
    }
}

impl std::ops::DerefMut for Inst<'_> {
    fn deref_mut(&mut self) -> &mut Self::Target {
        &mut self.inst
    }
}

impl Inst<'_> {
    /// Whether a logged message (printf-rendered) contains `needle`.
    pub fn logged(&self, needle: &str) -> bool {
        self.records().iter().any(|r| r.text().contains(needle))
    }

    /// fmi2SetupExperiment at `start`, no tolerance, no stop time.
    pub fn setup(&self, start: f64) -> fmi2Status {
        self.setup_experiment(start, None)
    }

    pub fn real(&self, vr: u32) -> f64 {
        let (s, v) = self.get_reals(&[vr]);
        assert_eq!(s, fmi2OK, "fmi2GetReal({vr}): {:?}", self.records());
        v[0]
    }

    /// Setup at `start`, tau, initial x, enter and exit initialization.
    pub fn init(&self, start: f64, tau: f64, x0: f64) {
        assert_eq!(self.setup(start), fmi2OK);
        assert_eq!(self.enter_init(), fmi2OK);
        assert_eq!(self.set_reals(&[TAU, X], &[tau, x0]), fmi2OK);
        assert_eq!(self.exit_init(), fmi2OK, "{:?}", self.records());
    }

    /// `n` steps of `h` from `t0` with input `u`; x after each step, as bits.
    pub fn run(&self, t0: f64, h: f64, n: usize, u: f64) -> Vec<u64> {
        assert_eq!(self.set_reals(&[U], &[u]), fmi2OK);
        (0..n)
            .map(|i| {
                let t = t0 + i as f64 * h;
                assert_eq!(self.step(t, h), fmi2OK, "step {i}: {:?}", self.records());
                self.real(X).to_bits()
            })
            .collect()
    }
}
