//! The MpsCrack FMU under fire: randomised FMI 2.0 call sequences through
//! the C API (the libloading importer of tests/fmu_common), and several
//! instances stepping in parallel threads.
//!
//! Every call is checked against an oracle of the co-simulation state
//! machine that uses the allowed-state table of fmi-export/src/state.rs
//! ([`Func::allows`]) and the layer's documented transitions
//! (fmi-export/src/lib.rs): an illegal call returns fmi2Error, logs
//! "illegal call sequence" and leaves the state unchanged (the oracle then
//! predicts the legality of every later call from the unchanged state, so
//! a state change shows up as a mismatch); argument errors leave it
//! unchanged too; life-cycle errors move to Error. No call may crash,
//! return fmi2Fatal (a panic) or a status outside fmi2OK..fmi2Error, take
//! longer than a few seconds, or return fmi2Error without logging an error.
//!
//! The scene is kept tiny so no call can take long: mesh.spacing = 2 mm
//! (and crack.length = 6 mm, at least 2 l0) is set right after every
//! instantiation and reset (26 x 51 particles), the
//! values the fuzzer sets keep the time step within ~20-170 ns and the
//! particle count below ~2,000, and every step size is either a few
//! internal steps or so large that the model refuses it (more than 1e11
//! particle updates). Corrupted and foreign state blobs are tested in
//! fmu_api.rs; here only the FMU's own blobs are round-tripped.

mod fmu_common;

use fmi_export::state::{Func, LayerState};
use fmu_common::*;
use model_description::VARIABLES;
use proptest::prelude::*;
use std::ffi::CString;
use std::os::raw::c_char;
use std::time::{Duration, Instant};

/// The fuzzer's lattice spacing [m].
const FUZZ_SPACING: f64 = 2e-3;
/// No call may take longer (a hang shows as a failure, not a stuck CI).
const MAX_CALL: Duration = Duration::from_secs(10);

// ---------------------------------------------------------------------------
// Operations
// ---------------------------------------------------------------------------

/// Which pointer of a call is NULL.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Null {
    None,
    /// vr[] (or the categories, the state slot).
    First,
    /// value[] (or the out-pointer).
    Second,
}

/// The communication point passed to fmi2DoStep.
#[derive(Debug, Clone, Copy)]
enum Point {
    /// The FMU's time (fmi2LastSuccessfulTime).
    Current,
    /// The FMU's time plus an offset [s].
    Off(f64),
}

#[derive(Debug, Clone)]
enum Op {
    Setup {
        start: f64,
        tolerance: Option<f64>,
        stop: Option<f64>,
    },
    EnterInit,
    ExitInit,
    Terminate,
    Reset,
    CancelStep,
    DoStep {
        point: Point,
        h: f64,
    },
    /// fmi2GetReal/Integer/Boolean/String (kind 0-3) of these references.
    Get {
        kind: u8,
        vrs: Vec<u32>,
        null: Null,
    },
    SetReal {
        vr: u32,
        value: f64,
        null: Null,
    },
    SetInteger {
        vr: u32,
        value: i32,
        null: Null,
    },
    SetBoolean {
        vr: u32,
        value: i32,
        null: Null,
    },
    SetString {
        vr: u32,
        value: Option<&'static str>,
        null: Null,
    },
    InputDerivative {
        vr: u32,
        order: i32,
        value: f64,
        null: Null,
    },
    OutputDerivative {
        vr: u32,
        order: i32,
    },
    DirectionalDerivative,
    /// fmi2GetFMUstate into a new state (slot None), over an existing one,
    /// or with a NULL pointer.
    GetState {
        slot: Option<usize>,
        null: bool,
    },
    SetState {
        slot: usize,
        null: bool,
    },
    FreeState {
        slot: usize,
        null: bool,
    },
    /// Serialize a saved state and deserialize it into a new one.
    RoundTrip {
        slot: usize,
    },
    /// fmi2GetStatus / Real / Integer / Boolean / String (which 0-4).
    Status {
        which: u8,
        kind: i32,
        null: bool,
    },
    DebugLogging {
        on: bool,
        categories: Vec<&'static str>,
        null: bool,
    },
    /// Free every saved state and the instance, instantiate anew.
    Reinstantiate,
}

/// Values the fuzzer sets a Real variable to: valid ones that keep the
/// scene tiny and the time step within ~20-170 ns, and others the model
/// refuses (at the setter or at exitInit).
fn real_values(vr: u32) -> Vec<f64> {
    let name = VARIABLES
        .iter()
        .find(|v| v.vr == vr && v.kind == model_description::Kind::Real)
        .map_or("", |v| v.name);
    let mut v: Vec<f64> = match name {
        "drive.amplitude" => vec![1e-8, -2e-8, 0.0, 2e-4],
        "drive.frequency" => vec![1e6, 2e5],
        "drive.cycles" => vec![5.0, 1.0],
        "drive.width" => vec![0.05, 0.002, 0.0],
        "drive.x1" => vec![0.025, 0.0],
        "material.density" => vec![1600.0, 3000.0],
        "material.C11" => vec![125.5e9, 60e9],
        "material.C13" => vec![8e9, 50e9],
        "material.C33" => vec![15.1e9, 30e9],
        "material.C55" => vec![6.5e9, 8e9],
        "geometry.width" => vec![0.05, 0.03],
        "geometry.height" => vec![0.1, 0.04],
        "crack.x1" => vec![0.025, 0.01],
        "crack.x3" => vec![0.0375, 0.1],
        "crack.length" => vec![0.006, 1e-4],
        "crack.angle" => vec![0.0, 0.5],
        "crack.penalty" => vec![0.1, 1.99],
        "probe.x1" | "probe2.x1" => vec![0.025, 0.06],
        "probe.x3" | "probe2.x3" => vec![0.0, 0.09],
        "probe.gateStart" | "probe2.gateStart" => vec![0.0, 1e-6],
        "probe.gateEnd" | "probe2.gateEnd" => vec![1e3, 4e-5],
        "mesh.spacing" => vec![FUZZ_SPACING, 2.5e-3],
        "mesh.radius" => vec![2.1, 3.0],
        "solver.courant" => vec![0.3, 0.15, 1.95],
        _ => vec![0.0],
    };
    v.extend([f64::NAN, f64::INFINITY, f64::NEG_INFINITY, -1.0, 1e300]);
    v
}

fn integer_values() -> Vec<i32> {
    vec![0, 1, 2, 3, -1, 1000, i32::MIN, i32::MAX]
}

/// Every value reference, and some that are none.
fn any_vr() -> impl Strategy<Value = u32> {
    let mut all: Vec<u32> = VARIABLES.iter().map(|v| v.vr).collect();
    all.extend([0, 107, 9999, u32::MAX]);
    proptest::sample::select(all)
}

fn null() -> impl Strategy<Value = Null> {
    prop_oneof![8 => Just(Null::None), 1 => Just(Null::First), 1 => Just(Null::Second)]
}

/// Whether the last message logged is one of fmi2DoStep's refusals that
/// leave the instance as it was.
fn step_refused(inst: &Inst) -> bool {
    inst.records().last().is_some_and(|r| {
        let t = r.text();
        t.contains("differs from the FMU time")
            || t.contains("passes stopTime")
            || t.contains("one call may take")
    })
}

fn step_size() -> impl Strategy<Value = f64> {
    proptest::sample::select(vec![
        1e-8,
        3e-8,
        1e-7,
        2e-7,
        5e-324,
        0.0,
        -1e-8,
        f64::NAN,
        f64::INFINITY,
        f64::NEG_INFINITY,
        10.0,
        1e300,
        f64::MAX,
    ])
}

fn op() -> impl Strategy<Value = Op> {
    let times = || proptest::sample::select(vec![0.0, 1e-6, -1.0, f64::NAN, f64::INFINITY]);
    let opt = |v: Vec<f64>| prop_oneof![Just(None), proptest::sample::select(v).prop_map(Some)];
    let cats = proptest::sample::subsequence(
        vec![
            "logAll",
            "logEvents",
            "logStatusWarning",
            "logStatusError",
            "logProgress",
            "logScene",
            "bogus",
        ],
        0..3,
    );
    prop_oneof![
        1 => (
            times(),
            opt(vec![1e-6, f64::NAN]),
            opt(vec![1e-6, 1e-3, -1.0, f64::NAN])
        )
            .prop_map(|(start, tolerance, stop)| Op::Setup {
                start,
                tolerance,
                stop
            }),
        3 => Just(Op::EnterInit),
        3 => Just(Op::ExitInit),
        1 => Just(Op::Terminate),
        1 => Just(Op::Reset),
        1 => Just(Op::CancelStep),
        8 => (
            prop_oneof![
                4 => Just(Point::Current),
                1 => proptest::sample::select(vec![1e-12, -1e-12, 1e-6, f64::NAN, f64::INFINITY])
                    .prop_map(Point::Off)
            ],
            step_size()
        )
            .prop_map(|(point, h)| Op::DoStep { point, h }),
        4 => (0u8..4, proptest::collection::vec(any_vr(), 0..4), null())
            .prop_map(|(kind, vrs, null)| Op::Get { kind, vrs, null }),
        4 => (any_vr(), any::<prop::sample::Index>(), null()).prop_map(|(vr, i, null)| {
            let v = real_values(vr);
            Op::SetReal { vr, value: v[i.index(v.len())], null }
        }),
        1 => (any_vr(), proptest::sample::select(integer_values()), null())
            .prop_map(|(vr, value, null)| Op::SetInteger { vr, value, null }),
        1 => (any_vr(), proptest::sample::select(vec![0, 1, 2, -1]), null())
            .prop_map(|(vr, value, null)| Op::SetBoolean { vr, value, null }),
        1 => (
            any_vr(),
            proptest::sample::select(vec![
                Some(""),
                Some("missing.toml"),
                Some("/nonexistent/scene.json"),
                None
            ]),
            null()
        )
            .prop_map(|(vr, value, null)| Op::SetString { vr, value, null }),
        1 => (
            any_vr(),
            proptest::sample::select(vec![1, 0, 2, -1]),
            proptest::sample::select(vec![0.0, 1e-3, f64::NAN, -f64::INFINITY]),
            null()
        )
            .prop_map(|(vr, order, value, null)| Op::InputDerivative {
                vr,
                order,
                value,
                null
            }),
        1 => (any_vr(), 0i32..3).prop_map(|(vr, order)| Op::OutputDerivative { vr, order }),
        1 => Just(Op::DirectionalDerivative),
        2 => (proptest::option::of(0usize..4), proptest::bool::weighted(0.1))
            .prop_map(|(slot, null)| Op::GetState { slot, null }),
        2 => (0usize..4, proptest::bool::weighted(0.1))
            .prop_map(|(slot, null)| Op::SetState { slot, null }),
        1 => (0usize..4, proptest::bool::weighted(0.2))
            .prop_map(|(slot, null)| Op::FreeState { slot, null }),
        1 => (0usize..4).prop_map(|slot| Op::RoundTrip { slot }),
        2 => (0u8..5, proptest::sample::select(vec![0, 1, 2, 3, 7, -1]), proptest::bool::weighted(0.1))
            .prop_map(|(which, kind, null)| Op::Status { which, kind, null }),
        1 => (any::<bool>(), cats, proptest::bool::weighted(0.1))
            .prop_map(|(on, categories, null)| Op::DebugLogging { on, categories, null }),
        1 => Just(Op::Reinstantiate),
    ]
}

// ---------------------------------------------------------------------------
// The oracle
// ---------------------------------------------------------------------------

struct Harness {
    inst: Inst,
    /// The state the instance must be in.
    state: LayerState,
    /// Saved states and the layer state each holds.
    pool: Vec<(fmi2FMUstate, LayerState)>,
    /// A description of every call so far, for failure messages.
    trace: Vec<String>,
}

impl Harness {
    fn new() -> Harness {
        let mut h = Harness {
            inst: instantiate("fuzz"),
            state: LayerState::Instantiated,
            pool: Vec::new(),
            trace: Vec::new(),
        };
        h.small();
        h
    }

    /// mesh.spacing = 2 mm and a crack of 3 l0 (the paper's 2 mm is
    /// shorter than 2 l0 there), legal in Instantiated.
    fn small(&mut self) {
        assert_eq!(self.state, LayerState::Instantiated);
        let s = self.inst.set_reals(
            &[vr::MESH_SPACING, vr::CRACK_LENGTH],
            &[FUZZ_SPACING, 3.0 * FUZZ_SPACING],
        );
        assert_eq!(s, fmi2OK, "{:?}", self.inst.records());
    }

    fn free_all(&mut self) {
        for (mut p, _) in std::mem::take(&mut self.pool) {
            let s = self.inst.free_state(&mut p);
            assert_eq!(s, fmi2OK, "fmi2FreeFMUstate: {:?}", self.inst.records());
        }
    }

    fn fail(&self, what: String) -> TestCaseError {
        TestCaseError::fail(format!(
            "{what}\ncalls:\n  {}\nlog: {:?}",
            self.trace.join("\n  "),
            self.inst.records()
        ))
    }

    /// The common checks of one call: a documented status, a bounded
    /// duration, an illegal call refused and logged, every error logged.
    fn check(
        &self,
        f: Func,
        legal: bool,
        status: fmi2Status,
        logged_from: usize,
        took: Duration,
    ) -> Result<(), TestCaseError> {
        if took > MAX_CALL {
            return Err(self.fail(format!("{} took {took:?}", f.name())));
        }
        if !(fmi2OK..=fmi2Error).contains(&status) {
            return Err(self.fail(format!("{} returned {status}", f.name())));
        }
        let new: Vec<Record> = self.inst.records()[logged_from..].to_vec();
        if !legal {
            let needle = format!("{}: illegal call sequence", f.name());
            let ok = status == fmi2Error
                && new
                    .iter()
                    .any(|r| r.status == fmi2Error && r.text().contains(&needle));
            if !ok {
                return Err(self.fail(format!(
                    "{} in state {} is illegal: got {status}, log {new:?}",
                    f.name(),
                    self.state
                )));
            }
        } else if new
            .iter()
            .any(|r| r.text().contains("illegal call sequence"))
        {
            return Err(self.fail(format!(
                "{} in state {} is legal but was refused: {new:?}",
                f.name(),
                self.state
            )));
        }
        if status == fmi2Error && !new.iter().any(|r| r.status == fmi2Error) {
            return Err(self.fail(format!("{} returned fmi2Error, nothing logged", f.name())));
        }
        Ok(())
    }

    /// The FMU's time, asked where fmi2GetRealStatus is legal.
    fn time(&self) -> f64 {
        let (s, t) = self.inst.real_status(fmi2LastSuccessfulTime);
        assert_eq!(s, fmi2OK, "{:?}", self.inst.records());
        t
    }

    fn apply(&mut self, op: &Op) -> Result<(), TestCaseError> {
        self.trace.push(format!("{op:?} (state {})", self.state));
        let f = func_of(op);
        let legal = f.allows(self.state);
        let from = self.inst.records().len();
        let c = self.inst.c;
        let fmu = fmu();
        let t0 = Instant::now();
        // The call, and the state it leaves when it is legal.
        let (status, next): (fmi2Status, Option<LayerState>) = match op {
            Op::Setup {
                start,
                tolerance,
                stop,
            } => {
                // SAFETY: plain values.
                let s = unsafe {
                    (fmu.setup_experiment)(
                        c,
                        tolerance.is_some() as fmi2Boolean,
                        tolerance.unwrap_or(0.0),
                        *start,
                        stop.is_some() as fmi2Boolean,
                        stop.unwrap_or(0.0),
                    )
                };
                let bad_arg = !start.is_finite()
                    || tolerance.is_some_and(|t| !t.is_finite())
                    || stop.is_some_and(|t| !t.is_finite());
                let next = if !legal {
                    None
                } else if bad_arg {
                    expect(self, s, fmi2Error, "bad argument")?;
                    None
                } else if stop.is_some_and(|t| t < *start) {
                    expect(self, s, fmi2Error, "stop before start")?;
                    Some(LayerState::Error)
                } else {
                    expect(self, s, fmi2OK, "setup")?;
                    None
                };
                (s, next)
            }
            Op::EnterInit => {
                let s = self.inst.enter_init();
                if legal {
                    expect(self, s, fmi2OK, "enter init")?;
                }
                (s, Some(LayerState::InitializationMode))
            }
            Op::ExitInit => {
                let s = self.inst.exit_init();
                if legal {
                    one_of(self, s, &[fmi2OK, fmi2Warning, fmi2Error])?;
                }
                let next = if ok_or_warning(s) {
                    LayerState::StepComplete
                } else {
                    LayerState::Error
                };
                (s, Some(next))
            }
            Op::Terminate | Op::Reset => {
                let (s, next) = if matches!(op, Op::Terminate) {
                    (self.inst.terminate(), LayerState::Terminated)
                } else {
                    (self.inst.reset(), LayerState::Instantiated)
                };
                if legal {
                    expect(self, s, fmi2OK, "terminate / reset")?;
                }
                (s, Some(next))
            }
            Op::CancelStep => (self.inst.cancel_step(), None),
            Op::DoStep { point, h } => {
                let now = if legal { self.time() } else { 0.0 };
                let t = match point {
                    Point::Current => now,
                    Point::Off(d) => now + d,
                };
                let s = self.inst.step(t, *h);
                let bad_arg = !(h.is_finite() && *h > 0.0 && t.is_finite());
                let next = match s {
                    _ if !legal => None,
                    _ if bad_arg => {
                        expect(self, s, fmi2Error, "bad step argument")?;
                        None
                    }
                    s if ok_or_warning(s) => Some(LayerState::StepComplete),
                    s if s == fmi2Discard => Some(LayerState::StepFailed),
                    // Refused before the first internal step (the point off
                    // the FMU's time, past stopTime, too many updates): the
                    // instance is unchanged and usable.
                    s if s == fmi2Error && step_refused(&self.inst) => None,
                    _ => Some(LayerState::Error),
                };
                (s, next)
            }
            Op::Get { kind, vrs, null } => {
                let n = vrs.len();
                let vp = if *null == Null::First {
                    std::ptr::null()
                } else {
                    vrs.as_ptr()
                };
                let mut reals = vec![0.0f64; n];
                let mut ints = vec![0i32; n];
                let mut strs: Vec<*const c_char> = vec![std::ptr::null(); n];
                let out_null = *null == Null::Second;
                // SAFETY: arrays of length n (or NULL on purpose).
                let s = unsafe {
                    match kind {
                        0 => (fmu.get_real)(
                            c,
                            vp,
                            n,
                            if out_null {
                                std::ptr::null_mut()
                            } else {
                                reals.as_mut_ptr()
                            },
                        ),
                        1 => (fmu.get_integer)(
                            c,
                            vp,
                            n,
                            if out_null {
                                std::ptr::null_mut()
                            } else {
                                ints.as_mut_ptr()
                            },
                        ),
                        2 => (fmu.get_boolean)(
                            c,
                            vp,
                            n,
                            if out_null {
                                std::ptr::null_mut()
                            } else {
                                ints.as_mut_ptr()
                            },
                        ),
                        _ => (fmu.get_string)(
                            c,
                            vp,
                            n,
                            if out_null {
                                std::ptr::null_mut()
                            } else {
                                strs.as_mut_ptr()
                            },
                        ),
                    }
                };
                if legal && s == fmi2OK && *kind == 3 {
                    for p in &strs {
                        // SAFETY: the layer returned NUL-terminated strings
                        // valid until the next call.
                        let _ = unsafe { std::ffi::CStr::from_ptr(*p) }.to_bytes().len();
                    }
                }
                let unknown = vrs.iter().any(|r| {
                    let k = [
                        model_description::Kind::Real,
                        model_description::Kind::Integer,
                        model_description::Kind::Boolean,
                        model_description::Kind::String,
                    ][*kind as usize];
                    model_description::by_vr(k, *r).is_none()
                });
                if legal && n > 0 && (unknown || *null != Null::None) {
                    expect(self, s, fmi2Error, "unknown reference or NULL")?;
                }
                if legal {
                    one_of(self, s, &[fmi2OK, fmi2Error])?;
                }
                (s, None)
            }
            Op::SetReal { vr, value, null } => {
                let (v, x) = ([*vr], [*value]);
                // SAFETY: arrays of length 1 (or NULL on purpose).
                let s = unsafe {
                    (fmu.set_real)(
                        c,
                        ptr(&v, *null, Null::First),
                        1,
                        ptr(&x, *null, Null::Second),
                    )
                };
                if legal {
                    one_of(self, s, &[fmi2OK, fmi2Error])?;
                    if !value.is_finite() || *null != Null::None {
                        expect(self, s, fmi2Error, "non-finite or NULL")?;
                    }
                }
                (s, None)
            }
            Op::SetInteger { vr, value, null } => {
                let (v, x) = ([*vr], [*value]);
                // SAFETY: as above.
                let s = unsafe {
                    (fmu.set_integer)(
                        c,
                        ptr(&v, *null, Null::First),
                        1,
                        ptr(&x, *null, Null::Second),
                    )
                };
                if legal {
                    one_of(self, s, &[fmi2OK, fmi2Error])?;
                }
                (s, None)
            }
            Op::SetBoolean { vr, value, null } => {
                let (v, x) = ([*vr], [*value]);
                // SAFETY: as above.
                let s = unsafe {
                    (fmu.set_boolean)(
                        c,
                        ptr(&v, *null, Null::First),
                        1,
                        ptr(&x, *null, Null::Second),
                    )
                };
                if legal {
                    one_of(self, s, &[fmi2OK, fmi2Error])?;
                }
                (s, None)
            }
            Op::SetString { vr, value, null } => {
                let owned = value.map(|v| CString::new(v).unwrap());
                let p: [*const c_char; 1] =
                    [owned.as_ref().map_or(std::ptr::null(), |s| s.as_ptr())];
                let v = [*vr];
                // SAFETY: as above; a NULL element on purpose.
                let s = unsafe {
                    (fmu.set_string)(
                        c,
                        ptr(&v, *null, Null::First),
                        1,
                        ptr(&p, *null, Null::Second),
                    )
                };
                if legal {
                    one_of(self, s, &[fmi2OK, fmi2Error])?;
                    if value.is_none() {
                        expect(self, s, fmi2Error, "NULL string")?;
                    }
                }
                (s, None)
            }
            Op::InputDerivative {
                vr,
                order,
                value,
                null,
            } => {
                let (v, o, x) = ([*vr], [*order], [*value]);
                // SAFETY: as above.
                let s = unsafe {
                    (fmu.set_real_input_derivatives)(
                        c,
                        ptr(&v, *null, Null::First),
                        1,
                        o.as_ptr(),
                        ptr(&x, *null, Null::Second),
                    )
                };
                if legal {
                    one_of(self, s, &[fmi2OK, fmi2Error])?;
                }
                (s, None)
            }
            Op::OutputDerivative { vr, order } => {
                let (v, o, mut x) = ([*vr], [*order], [0.0]);
                // SAFETY: arrays of length 1.
                let s = unsafe {
                    (fmu.get_real_output_derivatives)(c, v.as_ptr(), 1, o.as_ptr(), x.as_mut_ptr())
                };
                if legal {
                    expect(self, s, fmi2Error, "not provided")?;
                }
                (s, None)
            }
            Op::DirectionalDerivative => {
                let (v, mut x) = ([vr::PROBE_U3], [0.0]);
                // SAFETY: arrays of length 1.
                let s = unsafe {
                    (fmu.get_directional_derivative)(
                        c,
                        v.as_ptr(),
                        1,
                        [vr::DRIVE_AMPLITUDE].as_ptr(),
                        1,
                        [1.0].as_ptr(),
                        x.as_mut_ptr(),
                    )
                };
                if legal {
                    expect(self, s, fmi2Error, "not provided")?;
                }
                (s, None)
            }
            Op::GetState { slot, null } => {
                let target = slot.and_then(|k| self.pool.get(k).map(|_| k));
                let mut p: fmi2FMUstate = target.map_or(std::ptr::null_mut(), |k| self.pool[k].0);
                // SAFETY: one in/out state pointer, or NULL on purpose.
                let s = unsafe {
                    (fmu.get_fmu_state)(c, if *null { std::ptr::null_mut() } else { &mut p })
                };
                if legal {
                    if *null {
                        expect(self, s, fmi2Error, "NULL FMUstate pointer")?;
                    } else {
                        expect(self, s, fmi2OK, "get state")?;
                        match target {
                            Some(k) => {
                                if p != self.pool[k].0 {
                                    return Err(self.fail("the state moved".into()));
                                }
                                self.pool[k].1 = self.state;
                            }
                            None => self.pool.push((p, self.state)),
                        }
                    }
                }
                (s, None)
            }
            Op::SetState { slot, null } => {
                let saved = self.pool.get(*slot).copied();
                let p = if *null {
                    std::ptr::null_mut()
                } else {
                    saved.map_or(std::ptr::null_mut(), |s| s.0)
                };
                // SAFETY: one of this instance's states, or NULL.
                let s = unsafe { (fmu.set_fmu_state)(c, p) };
                let next = match saved {
                    Some((_, st)) if !p.is_null() => {
                        if legal {
                            one_of(self, s, &[fmi2OK, fmi2Warning])?;
                        }
                        Some(st)
                    }
                    _ => {
                        if legal {
                            expect(self, s, fmi2Error, "NULL state")?;
                        }
                        None
                    }
                };
                (s, next)
            }
            Op::FreeState { slot, null } => {
                let k = (*slot < self.pool.len()).then_some(*slot);
                let mut p = k.map_or(std::ptr::null_mut(), |k| self.pool[k].0);
                // SAFETY: one of this instance's states, NULL, or a NULL
                // pointer to one.
                let s = unsafe {
                    (fmu.free_fmu_state)(c, if *null { std::ptr::null_mut() } else { &mut p })
                };
                if legal {
                    expect(self, s, fmi2OK, "free state")?;
                    if let (Some(k), false) = (k, *null) {
                        if !p.is_null() {
                            return Err(self.fail("*FMUstate not set to NULL".into()));
                        }
                        self.pool.remove(k);
                    }
                }
                (s, None)
            }
            Op::RoundTrip { slot } => {
                let Some(&(p, st)) = self.pool.get(*slot) else {
                    self.trace.push("  (no such state)".into());
                    return Ok(());
                };
                let (s, blob) = self.inst.serialize(p);
                if !legal {
                    (s, None)
                } else {
                    expect(self, s, fmi2OK, "serialize")?;
                    let mut q: fmi2FMUstate = std::ptr::null_mut();
                    let s = self.inst.deserialize(&blob, &mut q);
                    expect(self, s, fmi2OK, "deserialize")?;
                    self.pool.push((q, st));
                    (s, None)
                }
            }
            Op::Status { which, kind, null } => {
                let mut status_v: fmi2Status = 0;
                let mut real_v = 0.0f64;
                let mut int_v: fmi2Integer = 0;
                let mut str_v: *const c_char = std::ptr::null();
                macro_rules! out {
                    ($v:expr) => {
                        if *null {
                            std::ptr::null_mut()
                        } else {
                            &mut $v
                        }
                    };
                }
                // SAFETY: one writable value, or NULL on purpose.
                let s = unsafe {
                    match which {
                        0 => (fmu.get_status)(c, *kind, out!(status_v)),
                        1 => (fmu.get_real_status)(c, *kind, out!(real_v)),
                        2 => (fmu.get_integer_status)(c, *kind, out!(int_v)),
                        3 => (fmu.get_boolean_status)(c, *kind, out!(int_v)),
                        _ => (fmu.get_string_status)(c, *kind, out!(str_v)),
                    }
                };
                if legal {
                    let provided = (*which == 1 && *kind == fmi2LastSuccessfulTime)
                        || (*which == 3 && *kind == fmi2Terminated);
                    let want = if *null || !(0..=3).contains(kind) {
                        fmi2Error
                    } else if provided {
                        fmi2OK
                    } else {
                        fmi2Discard
                    };
                    expect(self, s, want, "status getter")?;
                    if want == fmi2OK && *which == 1 && !real_v.is_finite() {
                        return Err(self.fail(format!("lastSuccessfulTime = {real_v}")));
                    }
                }
                (s, None)
            }
            Op::DebugLogging {
                on,
                categories,
                null,
            } => {
                let owned: Vec<CString> = categories
                    .iter()
                    .map(|c| CString::new(*c).unwrap())
                    .collect();
                let ptrs: Vec<*const c_char> = owned.iter().map(|c| c.as_ptr()).collect();
                let n = if *null { 1 } else { ptrs.len() };
                let p = if *null || ptrs.is_empty() {
                    std::ptr::null()
                } else {
                    ptrs.as_ptr()
                };
                // SAFETY: n strings, or NULL with n = 1 on purpose.
                let s = unsafe { (fmu.set_debug_logging)(c, *on as fmi2Boolean, n, p) };
                if legal {
                    let want = if *null || categories.contains(&"bogus") {
                        fmi2Error
                    } else {
                        fmi2OK
                    };
                    expect(self, s, want, "set debug logging")?;
                }
                (s, None)
            }
            Op::Reinstantiate => {
                self.free_all();
                self.inst.free();
                self.inst = instantiate("fuzz again");
                self.state = LayerState::Instantiated;
                self.small();
                return Ok(());
            }
        };
        let took = t0.elapsed();
        self.check(f, legal, status, from, took)?;
        if legal {
            if let Some(n) = next {
                if status != fmi2Error
                    || matches!(op, Op::Setup { .. } | Op::DoStep { .. } | Op::ExitInit)
                {
                    self.state = n;
                }
            }
            if matches!(op, Op::Reset) {
                self.small();
            }
            // After a successful step every output is finite.
            if matches!(op, Op::DoStep { .. }) && status == fmi2OK {
                let (s, v) = self.inst.get_reals(&OUTPUTS);
                if s != fmi2OK || v.iter().any(|x| !x.is_finite()) {
                    return Err(self.fail(format!("outputs after a step: {s} {v:?}")));
                }
            }
        }
        Ok(())
    }
}

/// A pointer to `a`, or NULL when `null` is `which`.
fn ptr<T>(a: &[T], null: Null, which: Null) -> *const T {
    if null == which {
        std::ptr::null()
    } else {
        a.as_ptr()
    }
}

fn expect(h: &Harness, got: fmi2Status, want: fmi2Status, why: &str) -> Result<(), TestCaseError> {
    if got == want {
        Ok(())
    } else {
        Err(h.fail(format!("expected status {want} ({why}), got {got}")))
    }
}

fn one_of(h: &Harness, got: fmi2Status, allowed: &[fmi2Status]) -> Result<(), TestCaseError> {
    if allowed.contains(&got) {
        Ok(())
    } else {
        Err(h.fail(format!("status {got} not in {allowed:?}")))
    }
}

fn func_of(op: &Op) -> Func {
    match op {
        Op::Setup { .. } => Func::SetupExperiment,
        Op::EnterInit => Func::EnterInitializationMode,
        Op::ExitInit => Func::ExitInitializationMode,
        Op::Terminate => Func::Terminate,
        Op::Reset => Func::Reset,
        Op::CancelStep => Func::CancelStep,
        Op::DoStep { .. } => Func::DoStep,
        Op::Get { kind, .. } => [
            Func::GetReal,
            Func::GetInteger,
            Func::GetBoolean,
            Func::GetString,
        ][*kind as usize],
        Op::SetReal { .. } => Func::SetReal,
        Op::SetInteger { .. } => Func::SetInteger,
        Op::SetBoolean { .. } => Func::SetBoolean,
        Op::SetString { .. } => Func::SetString,
        Op::InputDerivative { .. } => Func::SetRealInputDerivatives,
        Op::OutputDerivative { .. } => Func::GetRealOutputDerivatives,
        Op::DirectionalDerivative => Func::GetDirectionalDerivative,
        Op::GetState { .. } => Func::GetFMUstate,
        Op::SetState { .. } => Func::SetFMUstate,
        Op::FreeState { .. } => Func::FreeFMUstate,
        Op::RoundTrip { .. } => Func::SerializeFMUstate,
        Op::Status { which, .. } => [
            Func::GetStatus,
            Func::GetRealStatus,
            Func::GetIntegerStatus,
            Func::GetBooleanStatus,
            Func::GetStringStatus,
        ][*which as usize],
        Op::DebugLogging { .. } => Func::SetDebugLogging,
        Op::Reinstantiate => Func::Instantiate,
    }
}

/// A sequence that starts with a legal initialization half of the time, so
/// the stepping functions are reached often.
fn sequence() -> impl Strategy<Value = Vec<Op>> {
    (any::<bool>(), proptest::collection::vec(op(), 1..60)).prop_map(|(init, mut ops)| {
        if init {
            let head = vec![
                Op::Setup {
                    start: 0.0,
                    tolerance: None,
                    stop: None,
                },
                Op::EnterInit,
                Op::ExitInit,
            ];
            ops.splice(0..0, head);
        }
        ops
    })
}

proptest! {
    #![proptest_config(ProptestConfig {
        cases: 96,
        failure_persistence: None,
        .. ProptestConfig::default()
    })]

    /// Goal: any sequence of FMI calls with any arguments is survived:
    /// documented statuses, illegal calls refused without a state change,
    /// every error logged, outputs finite after every successful step, no
    /// crash, no hang.
    /// Setup: [`sequence`], one instance (re-instantiated by some
    /// sequences), the collecting logger; saved states are freed at the
    /// end.
    /// Reference: the allowed-state table of fmi-export/src/state.rs and
    /// the transitions documented in fmi-export/src/lib.rs (the oracle in
    /// [`Harness::apply`]). Tolerance: exact statuses; 10 s per call.
    #[test]
    fn random_call_sequences_are_survived(ops in sequence()) {
        let mut h = Harness::new();
        for op in &ops {
            h.apply(op)?;
        }
        h.free_all();
    }
}

// ---------------------------------------------------------------------------
// Parallel instances
// ---------------------------------------------------------------------------

/// One instance's run: `n` steps of `h`, a state saved at step n / 3 and
/// restored after step 2 n / 3 (the continuation recorded twice).
fn scripted(setup: &Setup, h: f64, n: usize) -> Vec<(f64, Outputs)> {
    let inst = instantiate("par");
    inst.init(setup);
    let mut out = inst.run(0.0, h, n / 3);
    let mut state: fmi2FMUstate = std::ptr::null_mut();
    assert_eq!(inst.get_state(&mut state), fmi2OK);
    let t = out.last().unwrap().0;
    out.extend(inst.run(t, h, n / 3));
    assert_eq!(inst.set_state(state), fmi2OK);
    out.extend(inst.run(t, h, n - n / 3));
    assert_eq!(inst.free_state(&mut state), fmi2OK);
    out
}

/// Goal: several instances stepping in parallel threads give, bit for bit,
/// what each gives alone (no shared mutable state, also with the engine's
/// own worker threads and FMU states in use).
/// Setup: four scenes (the small scene of fmu_api.rs with the crack; the
/// current-configuration form; no crack with 2 worker threads; direct
/// drive mode), 150 steps of 40 ns each with a state saved and restored on
/// the way; first one after the other, then all four at once in four
/// threads, twice.
/// Reference: the sequential runs. Tolerance: bitwise.
#[test]
fn parallel_instances_match_serial_runs() {
    let (h, n) = (4e-8, 150);
    let setups = [
        Setup::small(1e-5),
        Setup::small(1e-5).integer(vr::SOLVER_GEOMETRY, 2),
        Setup::small(1e-5)
            .boolean(vr::CRACK_ENABLED, false)
            .integer(vr::SOLVER_THREADS, 2),
        Setup::small(1e-5).integer(vr::DRIVE_MODE, 2),
    ];
    let serial: Vec<_> = setups.iter().map(|s| scripted(s, h, n)).collect();
    for round in 0..2 {
        let parallel: Vec<_> = std::thread::scope(|sc| {
            let handles: Vec<_> = setups
                .iter()
                .map(|s| sc.spawn(move || scripted(s, h, n)))
                .collect();
            handles.into_iter().map(|j| j.join().unwrap()).collect()
        });
        for (k, (a, b)) in parallel.iter().zip(&serial).enumerate() {
            assert_bitwise(a, b, &format!("scene {k}, parallel round {round}"));
        }
    }
}

/// Goal: a state saved before fmi2ExitInitializationMode, while the
/// parameters are not yet consistent, survives serialization (found by the
/// fuzzer: deserialization validated the saved scene and refused it,
/// although fmi2SetFMUstate accepts the same state).
/// Setup: mesh.spacing = 2 mm in Instantiated, where the paper's 2 mm
/// crack is shorter than 2 l0 (exitInit would refuse it); get, serialize,
/// deserialize, set; then fix crack.length and initialize.
/// Reference: the same sequence without serialization. Tolerance: exact
/// statuses; the restored instance initializes and steps.
#[test]
fn a_state_saved_before_initialization_round_trips() {
    let inst = instantiate("early");
    assert_eq!(inst.set_reals(&[vr::MESH_SPACING], &[FUZZ_SPACING]), fmi2OK);
    let mut state: fmi2FMUstate = std::ptr::null_mut();
    assert_eq!(inst.get_state(&mut state), fmi2OK);
    let (s, blob) = inst.serialize(state);
    assert_eq!(s, fmi2OK);
    let other = instantiate("early copy");
    let mut copy: fmi2FMUstate = std::ptr::null_mut();
    let s = other.deserialize(&blob, &mut copy);
    assert_eq!(s, fmi2OK, "{:?}", other.records());
    assert_eq!(other.set_state(copy), fmi2OK, "{:?}", other.records());
    assert_eq!(other.set_reals(&[vr::CRACK_LENGTH], &[0.006]), fmi2OK);
    assert_eq!(other.setup_experiment(0.0, None), fmi2OK);
    assert_eq!(other.enter_init(), fmi2OK);
    assert_eq!(other.real(vr::MESH_SPACING), FUZZ_SPACING);
    assert!(ok_or_warning(other.exit_init()), "{:?}", other.records());
    assert_eq!(other.step(0.0, 1e-7), fmi2OK);
    assert_eq!(other.free_state(&mut copy), fmi2OK);
    assert_eq!(inst.free_state(&mut state), fmi2OK);
}
