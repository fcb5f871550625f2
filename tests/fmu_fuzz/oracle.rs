//! The oracle of the random call sequences: each call's status and the
//! state it leaves, predicted from the allowed-state table of
//! fmi-export/src/state.rs ([`Func::allows`]) and the layer's documented
//! transitions, with the checks every call shares.

use super::ops::{func_of, Null, Op, Point};
use super::{FUZZ_SPACING, MAX_CALL};
use crate::fmu_common::*;
use fmi_export::state::{Func, LayerState};
use proptest::prelude::*;
use std::ffi::CString;
use std::os::raw::c_char;
use std::time::{Duration, Instant};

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

/// What a call returned, and the state it leaves when it is legal (None:
/// unchanged).
type Called = (fmi2Status, Option<LayerState>);

/// The signature of fmi2SetReal / Integer / Boolean / String.
type Setter<T> =
    unsafe extern "C" fn(fmi2Component, *const fmi2ValueReference, usize, *const T) -> fmi2Status;

pub(crate) struct Harness {
    inst: Inst,
    /// The state the instance must be in.
    state: LayerState,
    /// Saved states and the layer state each holds.
    pool: Vec<(fmi2FMUstate, LayerState)>,
    /// A description of every call so far, for failure messages.
    trace: Vec<String>,
}

impl Harness {
    pub(crate) fn new() -> Harness {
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

    pub(crate) fn free_all(&mut self) {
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
    /// One operation: the call, its common checks ([`Harness::check`]),
    /// the state it leaves, and finite outputs after a successful step.
    pub(crate) fn apply(&mut self, op: &Op) -> Result<(), TestCaseError> {
        self.trace.push(format!("{op:?} (state {})", self.state));
        let f = func_of(op);
        let legal = f.allows(self.state);
        let from = self.inst.records().len();
        let t0 = Instant::now();
        let Some((status, next)) = self.call(op, legal)? else {
            return Ok(());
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

    /// The call of `op` with the checks of its own status; None where the
    /// operation made no call to check (no such saved state, a new
    /// instance).
    fn call(&mut self, op: &Op, legal: bool) -> Result<Option<Called>, TestCaseError> {
        let fmu = fmu();
        let called = match op {
            Op::Setup {
                start,
                tolerance,
                stop,
            } => self.setup_experiment(*start, *tolerance, *stop, legal)?,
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
            Op::DoStep { point, h } => self.do_step(*point, *h, legal)?,
            Op::Get { kind, vrs, null } => self.get(*kind, vrs, *null, legal)?,
            Op::SetReal { vr, value, null } => {
                let s = self.set_one(fmu.set_real, *vr, *value, *null);
                if legal {
                    one_of(self, s, &[fmi2OK, fmi2Error])?;
                    if !value.is_finite() || *null != Null::None {
                        expect(self, s, fmi2Error, "non-finite or NULL")?;
                    }
                }
                (s, None)
            }
            Op::SetInteger { vr, value, null } => {
                let s = self.set_one(fmu.set_integer, *vr, *value, *null);
                if legal {
                    one_of(self, s, &[fmi2OK, fmi2Error])?;
                }
                (s, None)
            }
            Op::SetBoolean { vr, value, null } => {
                let s = self.set_one(fmu.set_boolean, *vr, *value, *null);
                if legal {
                    one_of(self, s, &[fmi2OK, fmi2Error])?;
                }
                (s, None)
            }
            Op::SetString { vr, value, null } => {
                let owned = value.map(|v| CString::new(v).unwrap());
                // A NULL element on purpose when `value` is None.
                let p = owned.as_ref().map_or(std::ptr::null(), |s| s.as_ptr());
                let s = self.set_one(fmu.set_string, *vr, p, *null);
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
                // SAFETY: arrays of length 1 (or NULL on purpose).
                let s = unsafe {
                    (fmu.set_real_input_derivatives)(
                        self.inst.c,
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
            Op::OutputDerivative { .. } | Op::DirectionalDerivative => {
                self.not_provided(op, legal)?
            }
            Op::GetState { slot, null } => self.get_state(*slot, *null, legal)?,
            Op::SetState { slot, null } => self.set_state(*slot, *null, legal)?,
            Op::FreeState { slot, null } => self.free_state(*slot, *null, legal)?,
            Op::RoundTrip { slot } => return self.round_trip(*slot, legal),
            Op::Status { which, kind, null } => self.status(*which, *kind, *null, legal)?,
            Op::DebugLogging {
                on,
                categories,
                null,
            } => self.debug_logging(*on, categories, *null, legal)?,
            Op::Reinstantiate => {
                self.free_all();
                self.inst.free();
                self.inst = instantiate("fuzz again");
                self.state = LayerState::Instantiated;
                self.small();
                return Ok(None);
            }
        };
        Ok(Some(called))
    }

    /// fmi2GetRealOutputDerivatives and fmi2GetDirectionalDerivative,
    /// which the model does not provide: fmi2Error where legal.
    fn not_provided(&self, op: &Op, legal: bool) -> Result<Called, TestCaseError> {
        let fmu = fmu();
        let s = match op {
            Op::OutputDerivative { vr, order } => {
                let (v, o, mut x) = ([*vr], [*order], [0.0]);
                // SAFETY: arrays of length 1.
                unsafe {
                    (fmu.get_real_output_derivatives)(
                        self.inst.c,
                        v.as_ptr(),
                        1,
                        o.as_ptr(),
                        x.as_mut_ptr(),
                    )
                }
            }
            Op::DirectionalDerivative => {
                let (v, mut x) = ([vr::PROBE_U3], [0.0]);
                // SAFETY: arrays of length 1.
                unsafe {
                    (fmu.get_directional_derivative)(
                        self.inst.c,
                        v.as_ptr(),
                        1,
                        [vr::DRIVE_AMPLITUDE].as_ptr(),
                        1,
                        [1.0].as_ptr(),
                        x.as_mut_ptr(),
                    )
                }
            }
            _ => unreachable!("not an unprovided function: {op:?}"),
        };
        if legal {
            expect(self, s, fmi2Error, "not provided")?;
        }
        Ok((s, None))
    }

    fn setup_experiment(
        &self,
        start: f64,
        tolerance: Option<f64>,
        stop: Option<f64>,
        legal: bool,
    ) -> Result<Called, TestCaseError> {
        // SAFETY: plain values.
        let s = unsafe {
            (fmu().setup_experiment)(
                self.inst.c,
                tolerance.is_some() as fmi2Boolean,
                tolerance.unwrap_or(0.0),
                start,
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
        } else if stop.is_some_and(|t| t < start) {
            expect(self, s, fmi2Error, "stop before start")?;
            Some(LayerState::Error)
        } else {
            expect(self, s, fmi2OK, "setup")?;
            None
        };
        Ok((s, next))
    }

    fn do_step(&self, point: Point, h: f64, legal: bool) -> Result<Called, TestCaseError> {
        let now = if legal { self.time() } else { 0.0 };
        let t = match point {
            Point::Current => now,
            Point::Off(d) => now + d,
        };
        let s = self.inst.step(t, h);
        let bad_arg = !(h.is_finite() && h > 0.0 && t.is_finite());
        let next = match s {
            _ if !legal => None,
            _ if bad_arg => {
                expect(self, s, fmi2Error, "bad step argument")?;
                None
            }
            s if ok_or_warning(s) => Some(LayerState::StepComplete),
            s if s == fmi2Discard => Some(LayerState::StepFailed),
            // Refused before the first internal step (the point off the
            // FMU's time, past stopTime, too many updates): the instance is
            // unchanged and usable.
            s if s == fmi2Error && step_refused(&self.inst) => None,
            _ => Some(LayerState::Error),
        };
        Ok((s, next))
    }

    /// fmi2GetReal / Integer / Boolean / String (kind 0-3).
    fn get(&self, kind: u8, vrs: &[u32], null: Null, legal: bool) -> Result<Called, TestCaseError> {
        let (fmu, c) = (fmu(), self.inst.c);
        let n = vrs.len();
        let vp = if null == Null::First {
            std::ptr::null()
        } else {
            vrs.as_ptr()
        };
        let mut reals = vec![0.0f64; n];
        let mut ints = vec![0i32; n];
        let mut strs: Vec<*const c_char> = vec![std::ptr::null(); n];
        let out_null = null == Null::Second;
        // SAFETY: arrays of length n (or NULL on purpose).
        let s = unsafe {
            match kind {
                0 => (fmu.get_real)(c, vp, n, out(&mut reals, out_null)),
                1 => (fmu.get_integer)(c, vp, n, out(&mut ints, out_null)),
                2 => (fmu.get_boolean)(c, vp, n, out(&mut ints, out_null)),
                _ => (fmu.get_string)(c, vp, n, out(&mut strs, out_null)),
            }
        };
        if legal && s == fmi2OK && kind == 3 {
            for p in &strs {
                // SAFETY: the layer returned NUL-terminated strings valid
                // until the next call.
                let _ = unsafe { std::ffi::CStr::from_ptr(*p) }.to_bytes().len();
            }
        }
        let unknown = vrs.iter().any(|r| {
            let k = [
                model_description::Kind::Real,
                model_description::Kind::Integer,
                model_description::Kind::Boolean,
                model_description::Kind::String,
            ][kind as usize];
            model_description::by_vr(k, *r).is_none()
        });
        if legal && n > 0 && (unknown || null != Null::None) {
            expect(self, s, fmi2Error, "unknown reference or NULL")?;
        }
        if legal {
            one_of(self, s, &[fmi2OK, fmi2Error])?;
        }
        Ok((s, None))
    }

    /// One value through one of the four setters.
    fn set_one<T>(&self, set: Setter<T>, vr: u32, value: T, null: Null) -> fmi2Status {
        let (v, x) = ([vr], [value]);
        // SAFETY: arrays of length 1 (or NULL on purpose).
        unsafe {
            set(
                self.inst.c,
                ptr(&v, null, Null::First),
                1,
                ptr(&x, null, Null::Second),
            )
        }
    }

    fn get_state(
        &mut self,
        slot: Option<usize>,
        null: bool,
        legal: bool,
    ) -> Result<Called, TestCaseError> {
        let target = slot.and_then(|k| self.pool.get(k).map(|_| k));
        let mut p: fmi2FMUstate = target.map_or(std::ptr::null_mut(), |k| self.pool[k].0);
        // SAFETY: one in/out state pointer, or NULL on purpose.
        let s = unsafe {
            (fmu().get_fmu_state)(
                self.inst.c,
                if null { std::ptr::null_mut() } else { &mut p },
            )
        };
        if legal {
            if null {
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
        Ok((s, None))
    }

    fn set_state(&self, slot: usize, null: bool, legal: bool) -> Result<Called, TestCaseError> {
        let saved = self.pool.get(slot).copied();
        let p = if null {
            std::ptr::null_mut()
        } else {
            saved.map_or(std::ptr::null_mut(), |s| s.0)
        };
        // SAFETY: one of this instance's states, or NULL.
        let s = unsafe { (fmu().set_fmu_state)(self.inst.c, p) };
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
        Ok((s, next))
    }

    fn free_state(
        &mut self,
        slot: usize,
        null: bool,
        legal: bool,
    ) -> Result<Called, TestCaseError> {
        let k = (slot < self.pool.len()).then_some(slot);
        let mut p = k.map_or(std::ptr::null_mut(), |k| self.pool[k].0);
        // SAFETY: one of this instance's states, NULL, or a NULL pointer to
        // one.
        let s = unsafe {
            (fmu().free_fmu_state)(
                self.inst.c,
                if null { std::ptr::null_mut() } else { &mut p },
            )
        };
        if legal {
            expect(self, s, fmi2OK, "free state")?;
            if let (Some(k), false) = (k, null) {
                if !p.is_null() {
                    return Err(self.fail("*FMUstate not set to NULL".into()));
                }
                self.pool.remove(k);
            }
        }
        Ok((s, None))
    }

    /// Serialize a saved state and deserialize it into a new one; None
    /// when there is no such state (no call made).
    fn round_trip(&mut self, slot: usize, legal: bool) -> Result<Option<Called>, TestCaseError> {
        let Some(&(p, st)) = self.pool.get(slot) else {
            self.trace.push("  (no such state)".into());
            return Ok(None);
        };
        let (s, blob) = self.inst.serialize(p);
        if !legal {
            return Ok(Some((s, None)));
        }
        expect(self, s, fmi2OK, "serialize")?;
        let mut q: fmi2FMUstate = std::ptr::null_mut();
        let s = self.inst.deserialize(&blob, &mut q);
        expect(self, s, fmi2OK, "deserialize")?;
        self.pool.push((q, st));
        Ok(Some((s, None)))
    }

    /// fmi2GetStatus / Real / Integer / Boolean / String (which 0-4).
    fn status(
        &self,
        which: u8,
        kind: i32,
        null: bool,
        legal: bool,
    ) -> Result<Called, TestCaseError> {
        let (fmu, c) = (fmu(), self.inst.c);
        let mut status_v: fmi2Status = 0;
        let mut real_v = 0.0f64;
        let mut int_v: fmi2Integer = 0;
        let mut str_v: *const c_char = std::ptr::null();
        // SAFETY: one writable value, or NULL on purpose.
        let s = unsafe {
            match which {
                0 => (fmu.get_status)(c, kind, out_one(&mut status_v, null)),
                1 => (fmu.get_real_status)(c, kind, out_one(&mut real_v, null)),
                2 => (fmu.get_integer_status)(c, kind, out_one(&mut int_v, null)),
                3 => (fmu.get_boolean_status)(c, kind, out_one(&mut int_v, null)),
                _ => (fmu.get_string_status)(c, kind, out_one(&mut str_v, null)),
            }
        };
        if legal {
            let provided = (which == 1 && kind == fmi2LastSuccessfulTime)
                || (which == 3 && kind == fmi2Terminated);
            let want = if null || !(0..=3).contains(&kind) {
                fmi2Error
            } else if provided {
                fmi2OK
            } else {
                fmi2Discard
            };
            expect(self, s, want, "status getter")?;
            if want == fmi2OK && which == 1 && !real_v.is_finite() {
                return Err(self.fail(format!("lastSuccessfulTime = {real_v}")));
            }
        }
        Ok((s, None))
    }

    fn debug_logging(
        &self,
        on: bool,
        categories: &[&'static str],
        null: bool,
        legal: bool,
    ) -> Result<Called, TestCaseError> {
        let owned: Vec<CString> = categories
            .iter()
            .map(|c| CString::new(*c).unwrap())
            .collect();
        let ptrs: Vec<*const c_char> = owned.iter().map(|c| c.as_ptr()).collect();
        let n = if null { 1 } else { ptrs.len() };
        let p = if null || ptrs.is_empty() {
            std::ptr::null()
        } else {
            ptrs.as_ptr()
        };
        // SAFETY: n strings, or NULL with n = 1 on purpose.
        let s = unsafe { (fmu().set_debug_logging)(self.inst.c, on as fmi2Boolean, n, p) };
        if legal {
            let want = if null || categories.contains(&"bogus") {
                fmi2Error
            } else {
                fmi2OK
            };
            expect(self, s, want, "set debug logging")?;
        }
        Ok((s, None))
    }
}

/// An out-array, or NULL when `null`.
fn out<T>(v: &mut [T], null: bool) -> *mut T {
    if null {
        std::ptr::null_mut()
    } else {
        v.as_mut_ptr()
    }
}

/// One out-value, or NULL when `null`.
fn out_one<T>(v: &mut T, null: bool) -> *mut T {
    if null {
        std::ptr::null_mut()
    } else {
        v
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
