//! Transducer through its C symbols, as an importer uses it: the cdylib
//! (target/<profile>/deps/libtransducer.so, built by `cargo test` with the
//! lib target) loaded with libloading. Small on purpose: the call-sequence
//! table, pointer checks and panic guard are the layer's, tested in
//! fmi-export/tests; these check what is Transducer's own.
//!
//! The loading, the logger and the calls are the workspace's one importer
//! (`fmi-import`).

use std::sync::OnceLock;

use fmi_export::ffi::*;
use fmi_import::{Api, Instance, Instantiate};
use model_description::transducer::{guid, vr};

fn api() -> &'static Api {
    static API: OnceLock<Api> = OnceLock::new();
    API.get_or_init(|| {
        let path = fmi_import::cdylib_beside_test("transducer");
        Api::load(&path).unwrap_or_else(|e| panic!("cannot load Transducer: {e}"))
    })
}

/// An instance with its log, freed on drop: the importer's instance and
/// the few helpers of these tests.
struct Inst(Instance<'static>);

impl std::ops::Deref for Inst {
    type Target = Instance<'static>;
    fn deref(&self) -> &Instance<'static> {
        &self.0
    }
}

fn instantiate(guid_text: &str) -> Inst {
    let inst = Instance::new(
        api(),
        Instantiate {
            name: Some("transducer"),
            guid: Some(guid_text),
            resources: Some("file:///tmp/transducer-tests/resources"),
            ..Default::default()
        },
    );
    Inst(inst.expect("no NUL byte in the arguments"))
}

impl Inst {
    /// The messages, as printf prints them.
    fn messages(&self) -> Vec<String> {
        self.records().iter().map(|r| r.text()).collect()
    }
    fn set(&self, r: u32, x: f64) -> fmi2Status {
        self.set_reals(&[r], &[x])
    }
    fn get(&self, r: u32) -> f64 {
        let (s, x) = self.get_reals(&[r]);
        assert_eq!(s, fmi2OK);
        x[0]
    }
    fn set_derivative(&self, r: u32, x: f64) -> fmi2Status {
        self.set_input_derivatives(&[r], &[1], &[x])
    }
    fn output_derivative(&self, r: u32, order: i32) -> (fmi2Status, f64) {
        let (s, x) = self.get_output_derivatives(&[r], &[order]);
        (s, x[0])
    }
    fn init(&self, params: &[(u32, f64)]) -> fmi2Status {
        assert_eq!(self.setup_experiment(0.0, None), fmi2OK);
        assert_eq!(self.enter_init(), fmi2OK);
        for &(r, x) in params {
            assert_eq!(self.set(r, x), fmi2OK, "{:?}", self.messages());
        }
        self.exit_init()
    }
}

/// A 10 V, 1 MHz sine with its derivative, 100 steps per period over
/// `steps` steps from `k0`; returns face.x after each step.
fn drive(inst: &Inst, k0: usize, steps: usize) -> Vec<f64> {
    let (w, h) = (2.0 * std::f64::consts::PI * 1e6, 1e-8);
    (k0..k0 + steps)
        .map(|k| {
            let t = k as f64 * h;
            assert_eq!(inst.set(vr::SOURCE_VOLTAGE, 10.0 * (w * t).sin()), fmi2OK);
            assert_eq!(
                inst.set_derivative(vr::SOURCE_VOLTAGE, 10.0 * w * (w * t).cos()),
                fmi2OK
            );
            assert_eq!(inst.step(t, h), fmi2OK);
            inst.get(vr::FACE_X)
        })
        .collect()
}

#[test]
fn defaults_and_calculated_parameters() {
    let inst = instantiate(guid());
    assert!(!inst.c.is_null());
    assert_eq!(inst.init(&[]), fmi2OK);
    let fs = inst.get(vr::BVD_SERIES_RESONANCE);
    assert!((fs / 1e6 - 1.0).abs() < 1e-5, "{fs}");
    let fp = inst.get(vr::BVD_PARALLEL_RESONANCE);
    assert!(
        (fp / (fs * (1.0 + 0.5 / 1.5_f64).sqrt()) - 1.0).abs() < 1e-14,
        "{fp}"
    );
    assert!((inst.get(vr::BVD_QUALITY_FACTOR) - 6.366).abs() < 1e-3);
    assert_eq!(inst.get(vr::FACE_X), 0.0, "starts at rest");
}

#[test]
fn a_wrong_guid_is_refused() {
    let inst = instantiate("{00000000-0000-0000-0000-000000000000}");
    assert!(inst.c.is_null());
}

/// Goal: bad parameters are refused with fmi2Error and a message naming
/// the parameter and its range; the instance stays usable.
#[test]
fn bad_parameters_are_refused_with_name_and_range() {
    let inst = instantiate(guid());
    assert_eq!(inst.enter_init(), fmi2OK);
    for (r, x, name) in [
        (vr::BVD_C1, -1e-9, "bvd.C1"),
        (vr::BVD_R1, 0.0, "bvd.R1"),
        (vr::SOURCE_RESISTANCE, f64::NAN, "source.resistance"),
        (vr::BVD_FORCE_FACTOR, 1e12, "bvd.forceFactor"),
    ] {
        assert_eq!(inst.set(r, x), fmi2Error, "{name} = {x}");
        let m = inst.messages();
        let last = m.last().expect("a logged message");
        assert!(
            last.contains(&format!("'{name}'")) && last.contains("allowed range ["),
            "{last}"
        );
    }
    assert_eq!(inst.set(vr::BVD_C1, 1e-9), fmi2OK, "still usable");
    assert_eq!(inst.exit_init(), fmi2OK);
    assert_eq!(inst.set(vr::BVD_L1, 1e-6), fmi2Error, "fixed after init");
    assert!(inst
        .messages()
        .last()
        .unwrap()
        .contains("'bvd.L1' is a fixed parameter"));
    assert_eq!(inst.set(vr::FACE_X, 1.0), fmi2Error, "an output");
}

/// Goal: the output derivatives are the outputs' time derivatives, and
/// fmi2Reset and fmi2SetFMUstate reproduce a run bit for bit.
#[test]
fn derivatives_reset_and_states() {
    let inst = instantiate(guid());
    assert_eq!(inst.init(&[]), fmi2OK);
    let first = drive(&inst, 0, 1000);
    let peak = first.iter().fold(0.0_f64, |m, x| m.max(x.abs()));
    assert!((5e-9..20e-9).contains(&peak), "{peak}");

    let (s, dx) = inst.output_derivative(vr::FACE_X, 1);
    assert_eq!(s, fmi2OK);
    assert_eq!(dx, inst.get(vr::FACE_V));
    // d(face.v)/dt against a forward difference of face.v over 1 ns (error
    // about w h / 2 = 3e-3 relative).
    let (s, a) = inst.output_derivative(vr::FACE_V, 1);
    assert_eq!(s, fmi2OK);
    assert_eq!(inst.output_derivative(vr::FACE_X, 2).0, fmi2Error);
    assert_eq!(inst.output_derivative(vr::SOURCE_CURRENT, 1).0, fmi2Error);

    let mut state: fmi2FMUstate = std::ptr::null_mut();
    assert_eq!(inst.get_state(&mut state), fmi2OK);
    let v0 = inst.get(vr::FACE_V);
    let h = 1e-9;
    let (w, t) = (2.0 * std::f64::consts::PI * 1e6, 1000.0 * 1e-8);
    assert_eq!(inst.set(vr::SOURCE_VOLTAGE, 10.0 * (w * t).sin()), fmi2OK);
    assert_eq!(
        inst.set_derivative(vr::SOURCE_VOLTAGE, 10.0 * w * (w * t).cos()),
        fmi2OK
    );
    assert_eq!(inst.step(t, h), fmi2OK);
    let fd = (inst.get(vr::FACE_V) - v0) / h;
    assert!((fd - a).abs() < 1e-2 * a.abs(), "{fd} vs {a}");

    assert_eq!(inst.set_state(state), fmi2OK);
    assert_eq!(inst.free_state(&mut state), fmi2OK);
    let cont = drive(&inst, 1000, 200);
    assert_eq!(inst.reset(), fmi2OK);
    assert_eq!(inst.init(&[]), fmi2OK);
    let again = drive(&inst, 0, 1200);
    assert_eq!(again[..1000], first[..]);
    assert_eq!(again[1000..], cont[..]);
}

/// Goal: the load input through the C API: load.force 0 (never set, or set
/// to 0 with a zero derivative) is the unloaded FMU bit for bit, and a
/// load set with its derivative moves the face as the circuit computes
/// it with load.depth turning N/m into N.
/// Setup: 200 steps of 10 ns of the 10 V, 1 MHz drive, three instances:
/// no load; load.force = 0 and derivative 0 set at every step; a load of
/// 2000 N/m rising at 1e9 N/(m s), load.depth = 0.01 m; and the circuit
/// itself (transducer::bvd) with the same inputs.
/// Reference: the first instance (bits) and the circuit (bits: the FMU
/// steps the same arithmetic). Tolerance: identical bits.
#[test]
fn the_load_input_through_the_api() {
    use transducer::bvd::{Circuit, Params};
    let (w, h) = (2.0 * std::f64::consts::PI * 1e6, 1e-8);
    let free = instantiate(guid());
    assert_eq!(free.init(&[]), fmi2OK);
    let zero = instantiate(guid());
    assert_eq!(zero.init(&[]), fmi2OK);
    let loaded = instantiate(guid());
    assert_eq!(loaded.init(&[(vr::LOAD_DEPTH, 0.01)]), fmi2OK);
    let mut c = Circuit::new(Params::default());
    let mut z = [0.0; 3];
    for k in 0..200 {
        let t = k as f64 * h;
        let (u, du) = (10.0 * (w * t).sin(), 10.0 * w * (w * t).cos());
        let (f, df) = (2000.0 + 1e9 * t, 1e9);
        for inst in [&free, &zero, &loaded] {
            assert_eq!(inst.set(vr::SOURCE_VOLTAGE, u), fmi2OK);
            assert_eq!(inst.set_derivative(vr::SOURCE_VOLTAGE, du), fmi2OK);
        }
        assert_eq!(zero.set(vr::LOAD_FORCE, 0.0), fmi2OK);
        assert_eq!(zero.set_derivative(vr::LOAD_FORCE, 0.0), fmi2OK);
        assert_eq!(loaded.set(vr::LOAD_FORCE, f), fmi2OK);
        assert_eq!(loaded.set_derivative(vr::LOAD_FORCE, df), fmi2OK);
        for inst in [&free, &zero, &loaded] {
            assert_eq!(inst.step(t, h), fmi2OK);
        }
        c.step_loaded(&mut z, u, du, f * 0.01, df * 0.01, h);
        let x = free.get(vr::FACE_X);
        assert_eq!(x.to_bits(), zero.get(vr::FACE_X).to_bits(), "step {k}");
        assert_eq!(
            free.get(vr::FACE_V).to_bits(),
            zero.get(vr::FACE_V).to_bits()
        );
        let (u1, du1) = (u + du * h, du);
        let o = c.outputs_loaded(&z, u1, du1, (f + df * h) * 0.01);
        assert_eq!(loaded.get(vr::FACE_X).to_bits(), o.x.to_bits(), "step {k}");
        assert_eq!(loaded.get(vr::LOAD_FORCE), f + df * h);
        assert_eq!(
            loaded.output_derivative(vr::FACE_V, 1).1.to_bits(),
            o.a.to_bits()
        );
    }
    assert!(free.get(vr::FACE_X) != loaded.get(vr::FACE_X));
}

/// Goal: receive mode through the C API: `transducer.mode = 2` steps the
/// receiver's circuit (transducer::bvd::Receiver) with receive.velocity
/// and its derivative as the free-surface velocity, bit for bit, and
/// bvd.voltage is its terminal voltage; the calculated
/// receive.radiationResistance is Z_s A / N^2.
/// Setup: 300 steps of 10 ns of v_f = 1e-2 sin(w t) m/s at 1 MHz with its
/// derivative; receive.resistance = 50 Ohm, bvd.forceFactor = 6.8 C/m;
/// the circuit with the same inputs. Reference: the circuit (bits) and
/// Z_s W D / N^2 from the defaults. Tolerance: identical bits; 1e-12.
#[test]
fn receive_mode_through_the_api() {
    use model_description::transducer::defaults as d;
    use transducer::bvd::{Circuit, Params, Receiver};
    let (w, h) = (2.0 * std::f64::consts::PI * 1e6, 1e-8);
    let inst = instantiate(guid());
    assert_eq!(inst.setup_experiment(0.0, None), fmi2OK);
    assert_eq!(inst.enter_init(), fmi2OK);
    assert_eq!(inst.get_integers(&[vr::TRANSDUCER_MODE]).1, [1], "default");
    assert_eq!(inst.set_integers(&[vr::TRANSDUCER_MODE], &[2]), fmi2OK);
    assert_eq!(inst.set(vr::RECEIVE_RESISTANCE, 50.0), fmi2OK);
    assert_eq!(inst.set(vr::BVD_FORCE_FACTOR, 6.8), fmi2OK);
    assert_eq!(inst.exit_init(), fmi2OK);
    let r = Receiver {
        params: Params {
            n: 6.8,
            ..Params::default()
        },
        rl: 50.0,
        za: d::SPECIMEN_IMPEDANCE * d::RECEIVE_WIDTH * d::LOAD_DEPTH,
    };
    let rrad = inst.get(vr::RECEIVE_RADIATION_RESISTANCE);
    assert!((rrad / (r.za / (6.8 * 6.8)) - 1.0).abs() < 1e-12, "{rrad}");
    let mut c = Circuit::new(r.circuit_params());
    let mut z = [0.0; 3];
    let mut peak: f64 = 0.0;
    for k in 0..300 {
        let t = k as f64 * h;
        let (v, dv) = (1e-2 * (w * t).sin(), 1e-2 * w * (w * t).cos());
        assert_eq!(inst.set(vr::RECEIVE_VELOCITY, v), fmi2OK);
        assert_eq!(inst.set_derivative(vr::RECEIVE_VELOCITY, dv), fmi2OK);
        assert_eq!(inst.step(t, h), fmi2OK);
        c.step_loaded(&mut z, 0.0, 0.0, r.load(v), r.load(dv), h);
        let o = c.outputs_loaded(&z, 0.0, 0.0, r.load(v + dv * h));
        let vt = inst.get(vr::BVD_VOLTAGE);
        assert_eq!(vt.to_bits(), o.terminal_voltage.to_bits(), "step {k}");
        assert_eq!(inst.get(vr::FACE_V).to_bits(), o.v.to_bits());
        assert_eq!(
            inst.get(vr::SOURCE_CURRENT).to_bits(),
            o.source_current.to_bits()
        );
        assert_eq!(
            inst.output_derivative(vr::FACE_V, 1).1.to_bits(),
            o.a.to_bits()
        );
        assert_eq!(inst.get(vr::RECEIVE_VELOCITY), v + dv * h);
        peak = peak.max(vt.abs());
    }
    assert!(peak > 1e-3, "a received voltage: {peak}");
}

/// Goal: transmit mode (the default, or transducer.mode = 1 set) is the
/// transmitter of before bit for bit: receive.velocity and the receive
/// parameters do not act in it.
/// Setup: 200 steps of the 10 V, 1 MHz drive; one instance with the
/// defaults, one with transducer.mode = 1, receive.resistance = 50 Ohm,
/// specimen.impedance = 1e6 and receive.velocity = 0.3 m/s with a
/// derivative set at every step. Reference: the first. Tolerance: bits.
#[test]
fn transmit_mode_ignores_the_receiver() {
    let (w, h) = (2.0 * std::f64::consts::PI * 1e6, 1e-8);
    let free = instantiate(guid());
    assert_eq!(free.init(&[]), fmi2OK);
    let tx = instantiate(guid());
    assert_eq!(tx.setup_experiment(0.0, None), fmi2OK);
    assert_eq!(tx.enter_init(), fmi2OK);
    assert_eq!(tx.set_integers(&[vr::TRANSDUCER_MODE], &[1]), fmi2OK);
    assert_eq!(tx.set(vr::RECEIVE_RESISTANCE, 50.0), fmi2OK);
    assert_eq!(tx.set(vr::SPECIMEN_IMPEDANCE, 1e6), fmi2OK);
    assert_eq!(tx.exit_init(), fmi2OK);
    for k in 0..200 {
        let t = k as f64 * h;
        for inst in [&free, &tx] {
            assert_eq!(inst.set(vr::SOURCE_VOLTAGE, 10.0 * (w * t).sin()), fmi2OK);
            assert_eq!(
                inst.set_derivative(vr::SOURCE_VOLTAGE, 10.0 * w * (w * t).cos()),
                fmi2OK
            );
        }
        assert_eq!(tx.set(vr::RECEIVE_VELOCITY, 0.3), fmi2OK);
        assert_eq!(tx.set_derivative(vr::RECEIVE_VELOCITY, 1e5), fmi2OK);
        for inst in [&free, &tx] {
            assert_eq!(inst.step(t, h), fmi2OK);
        }
        for r in [
            vr::FACE_X,
            vr::FACE_V,
            vr::BVD_VOLTAGE,
            vr::SOURCE_CURRENT,
            vr::BVD_MOTIONAL_CURRENT,
        ] {
            assert_eq!(free.get(r).to_bits(), tx.get(r).to_bits(), "step {k}");
        }
    }
}

/// Goal: the mode and the receiver's parameters are refused out of range
/// with the name and the range; the mode is fixed after initialization;
/// a receive-mode state survives fmi2SerializeFMUstate and
/// fmi2DeSerializeFMUstate bit for bit.
#[test]
fn receive_parameters_are_checked_and_states_serialize() {
    let inst = instantiate(guid());
    assert_eq!(inst.enter_init(), fmi2OK);
    assert_eq!(inst.set_integers(&[vr::TRANSDUCER_MODE], &[3]), fmi2Error);
    let last = inst.messages().last().cloned().unwrap();
    assert!(
        last.contains("'transducer.mode' = 3") && last.contains("allowed range [1, 2]"),
        "{last}"
    );
    for (r, x, name) in [
        (vr::RECEIVE_RESISTANCE, 0.0, "receive.resistance"),
        (vr::RECEIVE_WIDTH, -1.0, "receive.width"),
        (vr::SPECIMEN_IMPEDANCE, f64::INFINITY, "specimen.impedance"),
    ] {
        assert_eq!(inst.set(r, x), fmi2Error, "{name} = {x}");
        let last = inst.messages().last().cloned().unwrap();
        assert!(
            last.contains(&format!("'{name}'")) && last.contains("allowed range ["),
            "{last}"
        );
    }
    assert_eq!(inst.set_integers(&[vr::TRANSDUCER_MODE], &[2]), fmi2OK);
    assert_eq!(inst.exit_init(), fmi2OK);
    assert_eq!(inst.set_integers(&[vr::TRANSDUCER_MODE], &[1]), fmi2Error);
    assert!(inst
        .messages()
        .last()
        .unwrap()
        .contains("'transducer.mode' is a fixed parameter"));

    let (w, h) = (2.0 * std::f64::consts::PI * 1e6, 1e-8);
    let run = |k0: usize, n: usize| -> Vec<f64> {
        (k0..k0 + n)
            .map(|k| {
                let t = k as f64 * h;
                assert_eq!(inst.set(vr::RECEIVE_VELOCITY, 1e-2 * (w * t).sin()), fmi2OK);
                assert_eq!(
                    inst.set_derivative(vr::RECEIVE_VELOCITY, 1e-2 * w * (w * t).cos()),
                    fmi2OK
                );
                assert_eq!(inst.step(t, h), fmi2OK);
                inst.get(vr::BVD_VOLTAGE)
            })
            .collect()
    };
    run(0, 150);
    let mut state: fmi2FMUstate = std::ptr::null_mut();
    assert_eq!(inst.get_state(&mut state), fmi2OK);
    let (s, blob) = inst.serialize(state);
    assert_eq!(s, fmi2OK);
    assert_eq!(inst.free_state(&mut state), fmi2OK);
    let first = run(150, 100);
    let mut back: fmi2FMUstate = std::ptr::null_mut();
    assert_eq!(inst.deserialize(&blob, &mut back), fmi2OK);
    assert_eq!(inst.set_state(back), fmi2OK);
    assert_eq!(inst.free_state(&mut back), fmi2OK);
    let again = run(150, 100);
    assert_eq!(first, again);
    assert!(first.iter().any(|v| v.abs() > 1e-4));
}

/// Goal: the internal tone burst (source.burstAmplitude, .burstFrequency,
/// .burstCycles) is the source a master makes by setting source.voltage
/// and its derivative from the same sine at every step; face.u3 is
/// -face.x with the derivative -face.v.
/// Setup: 800 steps of 10 ns (the 5-cycle burst ends at 5 us), start time
/// 0; one instance with the burst of 10 V at 1 MHz and 5 cycles, one
/// driven by 10 sin(w t), 10 w cos(w t) for t <= 5 / f and 0 after.
/// Reference: the driven instance. Tolerance: identical bits.
#[test]
fn the_internal_burst_is_the_masters_burst() {
    let (f, h) = (1e6, 1e-8);
    let w = 2.0 * std::f64::consts::PI * f;
    let internal = instantiate(guid());
    assert_eq!(
        internal.init(&[
            (vr::SOURCE_BURST_AMPLITUDE, 10.0),
            (vr::SOURCE_BURST_FREQUENCY, f),
            (vr::SOURCE_BURST_CYCLES, 5.0),
        ]),
        fmi2OK
    );
    let driven = instantiate(guid());
    assert_eq!(driven.init(&[]), fmi2OK);
    for k in 0..800 {
        let t = k as f64 * h;
        let (u, du) = if t <= 5.0 / f {
            (10.0 * (w * t).sin(), 10.0 * w * (w * t).cos())
        } else {
            (0.0, 0.0)
        };
        assert_eq!(driven.set(vr::SOURCE_VOLTAGE, u), fmi2OK);
        assert_eq!(driven.set_derivative(vr::SOURCE_VOLTAGE, du), fmi2OK);
        assert_eq!(internal.step(t, h), fmi2OK);
        assert_eq!(driven.step(t, h), fmi2OK);
        for r in [vr::FACE_X, vr::FACE_V, vr::SOURCE_CURRENT, vr::BVD_VOLTAGE] {
            assert_eq!(
                internal.get(r).to_bits(),
                driven.get(r).to_bits(),
                "vr {r}, step {k}"
            );
        }
        assert_eq!(internal.get(vr::FACE_U3), -internal.get(vr::FACE_X));
        assert_eq!(
            internal.output_derivative(vr::FACE_U3, 1).1,
            -internal.get(vr::FACE_V)
        );
    }
    assert_eq!(internal.get(vr::SOURCE_VOLTAGE), 0.0, "the input untouched");
    let bad = instantiate(guid());
    assert_eq!(bad.enter_init(), fmi2OK);
    assert_eq!(bad.set(vr::SOURCE_BURST_AMPLITUDE, -1.0), fmi2Error);
    assert!(bad
        .messages()
        .last()
        .unwrap()
        .contains("'source.burstAmplitude' = -1 V is out of range"));
}
