//! No run lost: refusals that leave the instance running, versioned state
//! blobs, pointers checked against the live ones, re-entry refused. Through
//! the C ABI (tests/fmu_common).

mod fmu_common;

use fmi_export::serial;
use fmu_common::*;
use std::os::raw::c_void;

/// The model payload of a framed blob: (state code, phase code, header
/// JSON, particle fields).
fn split(blob: &[u8]) -> (u8, u8, serde_json::Value, Vec<u8>) {
    let parts = serial::unframe(guid(), blob).expect("a valid blob");
    let p = parts.payload;
    let n = u64::from_le_bytes(p[..8].try_into().unwrap()) as usize;
    let json = serde_json::from_slice(&p[8..8 + n]).expect("header JSON");
    (
        parts.state_code,
        parts.phase_code,
        json,
        p[8 + n..].to_vec(),
    )
}

/// The blob of `split`'s parts, framed and checksummed as the layer does.
fn join(state: u8, phase: u8, json: &serde_json::Value, fields: &[u8]) -> Vec<u8> {
    let j = serde_json::to_vec(json).unwrap();
    let mut payload = (j.len() as u64).to_le_bytes().to_vec();
    payload.extend_from_slice(&j);
    payload.extend_from_slice(fields);
    serial::frame(guid(), state, phase, &payload)
}

/// A small initialized instance after `steps` steps of 0.1 us, and its
/// serialized state.
fn running(name: &str, steps: usize) -> (Inst, Vec<u8>) {
    let inst = instantiate(name);
    inst.init(&Setup::small(2e-6));
    inst.run(0.0, 1e-7, steps);
    let (mut st, blob) = inst.save_serialized();
    assert_eq!(inst.free_state(&mut st), fmi2OK);
    (inst, blob)
}

/// Goal: a saved state that deserializes but cannot be restored is refused
/// with fmi2Error and the instance runs on unchanged.
/// Setup: an instance 3 steps in; a blob of it whose scene has a drive
/// aperture of 1 nm at x1 = 25.5 mm, midway between two particles (valid on
/// its own; no particle of the top face lies in it, which only building
/// the simulation finds); deserialize, set.
/// Reference: deserialization OK; fmi2SetFMUstate fmi2Error naming
/// drive.width; then the instance steps on and its outputs equal a
/// straight run's, bit for bit (before, the instance went to the Error
/// state and its run was lost).
#[test]
fn a_state_that_does_not_fit_is_refused_and_the_run_goes_on() {
    let (inst, blob) = running("refuse", 3);
    let (state, phase, mut json, fields) = split(&blob);
    json["scene"]["drive"]["width"] = serde_json::json!(1e-9);
    json["scene"]["drive"]["x1"] = serde_json::json!(0.0255);
    let bad = join(state, phase, &json, &fields);
    let mut st = inst.deserialize_new(&bad);
    inst.clear_log();
    let s = inst.set_state(st);
    assert_eq!(s, fmi2Error);
    assert!(inst.logged_error(&["drive.width"]), "{:?}", inst.records());
    let on = inst.run(3e-7, 1e-7, 2);
    let straight = instantiate("straight");
    straight.init(&Setup::small(2e-6));
    let reference = straight.run(0.0, 1e-7, 5);
    assert_bitwise(&on, &reference[3..], "after the refused state");
    assert_eq!(inst.free_state(&mut st), fmi2OK);
}

/// Goal: a blob whose lattice does not match its scene is refused at
/// fmi2DeSerializeFMUstate, not later.
/// Setup: the blob of a 1 mm instance with its saved spacing changed to
/// 0.5 mm (the particle data still that of 51 x 101 particles).
/// Reference: fmi2Error naming the lattice, no state created.
#[test]
fn a_lattice_that_does_not_match_its_scene_is_refused_at_deserialization() {
    let (inst, blob) = running("lattice", 1);
    let (state, phase, mut json, fields) = split(&blob);
    json["scene"]["mesh"]["spacing"] = serde_json::json!(0.5e-3);
    json["sim"]["spacing"] = serde_json::json!(0.5e-3);
    let bad = join(state, phase, &json, &fields);
    let mut st: fmi2FMUstate = std::ptr::null_mut();
    inst.clear_log();
    assert_eq!(inst.deserialize(&bad, &mut st), fmi2Error);
    assert!(st.is_null());
    assert!(
        inst.logged_error(&["5151 particles", "101 x 201"]),
        "{:?}",
        inst.records()
    );
}

/// Goal: a blob whose contact pairs do not match its scene's cracks is
/// refused at fmi2DeSerializeFMUstate, not when it is set.
/// Setup: the blob of a running instance (the paper's crack at 1 mm) with
/// one friction anchor of its contact pairs dropped, and one with the
/// saved scene's crack twice as long (the anchors of the original).
/// Reference: fmi2Error naming the contact pairs for both, no state
/// created; the untouched blob deserializes (fmi2OK).
#[test]
fn contact_pairs_that_do_not_match_the_cracks_are_refused_at_deserialization() {
    let (inst, blob) = running("pairs", 2);
    let (state, phase, json, fields) = split(&blob);
    let slip = json["sim"]["slip"].as_array().expect("slip").clone();
    assert!(!slip.is_empty(), "the scene must have contact pairs");
    let mut fewer = json.clone();
    fewer["sim"]["slip"] = serde_json::json!(slip[1..]);
    let mut longer = json.clone();
    let length = json["scene"]["crack"]["length"].as_f64().unwrap();
    longer["scene"]["crack"]["length"] = serde_json::json!(2.0 * length);
    for (what, j) in [("one anchor dropped", fewer), ("a longer crack", longer)] {
        let bad = join(state, phase, &j, &fields);
        let mut st: fmi2FMUstate = std::ptr::null_mut();
        inst.clear_log();
        assert_eq!(inst.deserialize(&bad, &mut st), fmi2Error, "{what}");
        assert!(st.is_null(), "{what}");
        assert!(
            inst.logged_error(&["contact pairs"]),
            "{what}: {:?}",
            inst.records()
        );
    }
    let mut st = inst.deserialize_new(&blob);
    assert_eq!(inst.free_state(&mut st), fmi2OK);
}

/// Goal: a blob of another engine version, payload schema or state layout
/// is refused, naming both versions; unknown header fields are refused.
/// Setup: the blob of a running instance with (a) engine "0.0.9", (b) no
/// version fields (schema 1, as saved before they existed), (c) another
/// layout fingerprint, (d) an extra header field.
/// Reference: fmi2Error for each, the message naming the saved and this
/// FMU's versions for (a)-(c) and the field for (d); the untouched blob
/// restores (fmi2OK).
#[test]
fn blobs_of_other_versions_are_refused_naming_both() {
    let (inst, blob) = running("versions", 1);
    let (state, phase, json, fields) = split(&blob);
    let ours = env!("CARGO_PKG_VERSION");
    let mut cases: Vec<(&str, serde_json::Value, Vec<String>)> = Vec::new();
    let mut a = json.clone();
    a["engine"] = serde_json::json!("0.0.9");
    cases.push((
        "engine",
        a,
        vec!["mpscrack 0.0.9".into(), format!("mpscrack {ours}")],
    ));
    let mut b = json.clone();
    for k in ["engine", "schema", "layout"] {
        b.as_object_mut().unwrap().remove(k);
    }
    cases.push((
        "schema",
        b,
        vec!["state schema 1".into(), "schema 5".into()],
    ));
    let mut c = json.clone();
    c["layout"] = serde_json::json!(12345u64);
    cases.push(("layout", c, vec!["0000000000003039".into()]));
    let mut d = json.clone();
    d["sim"]["extra"] = serde_json::json!(1.0);
    cases.push((
        "unknown field",
        d,
        vec!["unknown field".into(), "extra".into()],
    ));
    for (what, j, needles) in cases {
        let mut st: fmi2FMUstate = std::ptr::null_mut();
        inst.clear_log();
        assert_eq!(
            inst.deserialize(&join(state, phase, &j, &fields), &mut st),
            fmi2Error,
            "{what}"
        );
        let needles: Vec<&str> = needles.iter().map(String::as_str).collect();
        assert!(inst.logged_error(&needles), "{what}: {:?}", inst.records());
    }
    let mut st = inst.deserialize_new(&blob);
    assert_eq!(inst.set_state(st), fmi2OK);
    assert_eq!(inst.free_state(&mut st), fmi2OK);
}

/// Goal: fmi2SerializedFMUstateSize computes the size (it equals what
/// fmi2SerializeFMUstate writes) and a state of a freed instance cannot be
/// reached: states are freed with their instance.
/// Setup: an instance 2 steps in; a state; its size; serialize; free the
/// instance without freeing the state; use the stale state pointer from a
/// second instance.
/// Reference: size = blob length; the stale pointer refused with fmi2Error
/// by fmi2SetFMUstate and fmi2FreeFMUstate (it is never read: the
/// registry of live states no longer has it).
#[test]
fn states_die_with_their_instance() {
    let mut a = instantiate("owner");
    a.init(&Setup::small(2e-6));
    a.run(0.0, 1e-7, 2);
    let (st, blob) = a.save_serialized();
    assert_eq!(
        blob.len(),
        serial::framed_len(8 + split(&blob).2.to_string().len() + 32 * PARTICLES as usize)
    );
    a.free();
    let b = instantiate("other");
    assert_eq!(b.set_state(st), fmi2Error);
    assert!(
        b.logged_error(&["not a state of this FMU"]),
        "{:?}",
        b.records()
    );
    let mut stale = st;
    assert_eq!(b.free_state(&mut stale), fmi2Error);
}

/// Goal: a freed instance pointer is refused without being read.
/// Setup: instantiate, free, then fmi2DoStep and fmi2GetReal on the freed
/// pointer.
/// Reference: fmi2Error from both (the registry of live instances no
/// longer has it; valgrind sees no read of freed memory in
/// fmu/scripts/valgrind.sh's runs of these paths).
#[test]
fn a_freed_instance_is_refused() {
    let mut inst = instantiate("freed");
    let c = inst.c;
    inst.free();
    // SAFETY: deliberately a dangling component: the layer must refuse it
    // from its registry of live instances without reading it.
    unsafe {
        assert_eq!((fmu().do_step)(c, 0.0, 1e-7, fmi2True), fmi2Error);
        let mut x = 0.0;
        let r = vr::PROBE_U3;
        assert_eq!((fmu().get_real)(c, &r, 1, &mut x), fmi2Error);
    }
}

/// What the re-entering logger saw.
struct Reentry {
    component: std::sync::atomic::AtomicPtr<c_void>,
    statuses: std::sync::Mutex<Vec<fmi2Status>>,
}

unsafe extern "C" fn reenter(
    env: fmi2ComponentEnvironment,
    _instance: fmi2String,
    _status: fmi2Status,
    _category: fmi2String,
    _message: fmi2String,
) {
    // SAFETY: `env` is the test's `Reentry`, alive for the instance's life.
    let r = unsafe { &*(env as *const Reentry) };
    let c = r.component.load(std::sync::atomic::Ordering::SeqCst);
    if c.is_null() {
        return;
    }
    let x = 1e-8;
    let vr = vr::DRIVE_AMPLITUDE;
    // SAFETY: a live component; the call (legal in the instance's state)
    // re-enters the FMU from inside one of its own calls, which the layer
    // must refuse.
    let s = unsafe { (fmu().set_real)(c, &vr, 1, &x) };
    r.statuses.lock().unwrap().push(s);
}

/// Goal: a logger callback that calls back into the FMU is refused (it
/// would alias the running call's instance).
/// Setup: an instance whose logger calls fmi2SetReal(drive.amplitude) on
/// the same instance for every message (legal in the Instantiated state);
/// a refused call (fmi2DoStep before initialization) makes the FMU log an
/// error.
/// Reference: the nested fmi2SetReal returns fmi2Error; after the outer
/// call returned, the same fmi2SetReal from outside returns fmi2OK.
#[test]
fn a_logger_calling_back_into_the_fmu_is_refused() {
    let env = Box::new(Reentry {
        component: std::sync::atomic::AtomicPtr::new(std::ptr::null_mut()),
        statuses: std::sync::Mutex::new(Vec::new()),
    });
    let callbacks = fmi2CallbackFunctions {
        // The callee never reads variadic arguments (tests/fmu_common).
        logger: as_logger(reenter),
        allocateMemory: None,
        freeMemory: None,
        stepFinished: None,
        componentEnvironment: &*env as *const Reentry as *mut c_void,
    };
    // SAFETY: valid callbacks for the call.
    let c = unsafe { instantiate_raw("reentry", &callbacks) };
    assert!(!c.is_null());
    env.component.store(c, std::sync::atomic::Ordering::SeqCst);
    // SAFETY: a live component.
    unsafe {
        assert_eq!((fmu().do_step)(c, 0.0, 1e-7, fmi2True), fmi2Error);
        let nested = env.statuses.lock().unwrap().clone();
        assert!(!nested.is_empty(), "the logger was not called");
        assert!(nested.iter().all(|&s| s == fmi2Error), "{nested:?}");
        env.component
            .store(std::ptr::null_mut(), std::sync::atomic::Ordering::SeqCst);
        let x = 1e-8;
        let vr = vr::DRIVE_AMPLITUDE;
        assert_eq!((fmu().set_real)(c, &vr, 1, &x), fmi2OK);
        (fmu().free_instance)(c);
    }
}

/// Goal: formulation 3's states (the lattice's particles and the crack's
/// twins) restore in a new instance and the run goes on as if never
/// interrupted.
/// Setup: the small scene (l0 = 1 mm, the crack) with formulation 3, 30
/// steps of 0.1 us, its state serialized; a new instance deserializes and
/// sets it; both run 30 more steps. Then the blob with its particle count
/// one short (fields cut to match) is refused at deserialization.
/// Reference: the outputs bit for bit; the damaged blob fmi2Error naming
/// the twins.
#[test]
fn formulation_3_states_restore_with_their_twins() {
    let setup = Setup::small(1e-5).integer(model_description::vr::SOLVER_FORMULATION, 3);
    let a = instantiate("f3 a");
    a.init(&setup);
    a.run(0.0, 1e-7, 30);
    let (mut st, blob) = a.save_serialized();
    assert_eq!(a.free_state(&mut st), fmi2OK);
    let b = instantiate("f3 b");
    b.init(&setup);
    let restored = b.deserialize_new(&blob);
    assert_eq!(b.set_state(restored), fmi2OK, "{:?}", b.records());
    let bits = |r: Vec<(f64, Outputs)>| {
        r.iter()
            .map(|(t, o)| (t.to_bits(), format!("{o:?}")))
            .collect::<Vec<_>>()
    };
    assert_eq!(bits(a.run(3e-6, 1e-7, 30)), bits(b.run(3e-6, 1e-7, 30)));
    let (state, phase, mut json, fields) = split(&blob);
    let n = json["sim"]["particles"].as_u64().unwrap() as usize;
    json["sim"]["particles"] = serde_json::json!(n - 1);
    let short: Vec<u8> = (0..4)
        .flat_map(|k| fields[k * 8 * n..(k * n + n - 1) * 8].to_vec())
        .collect();
    let bad = join(state, phase, &json, &short);
    let mut st: fmi2FMUstate = std::ptr::null_mut();
    b.clear_log();
    assert_eq!(b.deserialize(&bad, &mut st), fmi2Error);
    assert!(st.is_null());
    assert!(b.logged_error(&["twins"]), "{:?}", b.records());
}
