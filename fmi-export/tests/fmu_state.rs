//! fmi2GetFMUstate / fmi2SetFMUstate / serialization through the C symbols.

mod common;

use common::*;
use fmi_export::ffi::*;
use fmi_export::serial;

const H: f64 = 0.02;

#[test]
fn get_set_state_rewinds_exactly() {
    let fmu = Fmu::load();
    let inst = fmu.instantiate("rewind");
    inst.init(0.0, 0.4, 0.0);
    inst.run(0.0, H, 10, 1.0);
    let mut st: fmi2FMUstate = std::ptr::null_mut();
    assert_eq!(inst.get_state(&mut st), fmi2OK);
    assert!(!st.is_null());
    let first = inst.run(10.0 * H, H, 10, 1.0);
    assert_eq!(inst.set_state(st), fmi2OK);
    let (s, t) = inst.real_status(fmi2LastSuccessfulTime);
    assert!(s == fmi2OK && (t - 10.0 * H).abs() < 1e-12, "{s} {t}");
    assert_eq!(inst.get_integers(&[STEPS]), (fmi2OK, vec![10]));
    let second = inst.run(10.0 * H, H, 10, 1.0);
    assert_eq!(first, second);

    // Getting into an existing state overwrites it in place.
    let before = st;
    assert_eq!(inst.get_state(&mut st), fmi2OK);
    assert_eq!(st, before);
    let third = inst.run(20.0 * H, H, 5, 1.0);
    assert_eq!(inst.set_state(st), fmi2OK);
    assert_eq!(inst.run(20.0 * H, H, 5, 1.0), third);

    assert_eq!(inst.free_state(&mut st), fmi2OK);
    assert!(st.is_null());
    assert_eq!(
        inst.free_state(&mut st),
        fmi2OK,
        "*FMUstate == NULL is fine"
    );
}

#[test]
fn set_state_restores_the_state_machine() {
    let fmu = Fmu::load();
    let inst = fmu.instantiate("machine");
    inst.init(0.0, 1.0, 0.0);
    let mut st: fmi2FMUstate = std::ptr::null_mut();
    assert_eq!(inst.get_state(&mut st), fmi2OK);
    // Out of Error ...
    assert_eq!(inst.set_integers(&[MODE], &[2]), fmi2OK);
    assert_eq!(inst.step(0.0, 0.1), fmi2Error);
    assert_eq!(inst.set_state(st), fmi2OK);
    assert_eq!(inst.step(0.0, 0.1), fmi2OK, "StepComplete again");
    // ... out of StepFailed ...
    assert_eq!(inst.set_state(st), fmi2OK);
    assert_eq!(inst.set_integers(&[MODE], &[1]), fmi2OK);
    assert_eq!(inst.step(0.0, 0.1), fmi2Discard);
    assert_eq!(inst.set_state(st), fmi2OK);
    assert_eq!(inst.step(0.0, 0.1), fmi2OK);
    // ... and back into Instantiated with a state saved there.
    assert_eq!(inst.reset(), fmi2OK);
    let mut fresh: fmi2FMUstate = std::ptr::null_mut();
    assert_eq!(inst.get_state(&mut fresh), fmi2OK);
    inst.init(0.0, 1.0, 0.0);
    assert_eq!(inst.set_state(fresh), fmi2OK);
    assert_eq!(
        inst.step(0.0, 0.1),
        fmi2Error,
        "Instantiated again: no stepping"
    );
    assert_eq!(inst.setup(0.0), fmi2OK);
    assert_eq!(inst.free_state(&mut st), fmi2OK);
    assert_eq!(inst.free_state(&mut fresh), fmi2OK);
}

#[test]
fn serialize_free_deserialize_into_a_new_instance() {
    let fmu = Fmu::load();
    let mut a = fmu.instantiate("original");
    a.init(0.0, 0.3, 0.5);
    a.run(0.0, H, 7, -1.0);
    assert_eq!(a.set_booleans(&[FLAG], &[fmi2True]), fmi2OK);
    let (mut st, blob) = a.save_serialized();
    assert_eq!(&blob[..8], b"FMI2STv1");
    let expected = a.run(7.0 * H, H, 20, -1.0);
    assert_eq!(a.free_state(&mut st), fmi2OK);
    a.free();

    let b = fmu.instantiate("restored");
    let mut restored = b.deserialize_new(&blob);
    assert!(!restored.is_null());
    // b is in Instantiated; the state brings it to StepComplete at t = 7 H.
    assert_eq!(b.set_state(restored), fmi2OK);
    assert_eq!(b.get_booleans(&[FLAG]), (fmi2OK, vec![fmi2True]));
    assert_eq!(b.run(7.0 * H, H, 20, -1.0), expected);
    // Serializing the restored state gives the same bytes.
    assert_eq!(b.serialize(restored), (fmi2OK, blob));
    assert_eq!(b.free_state(&mut restored), fmi2OK);
}

#[test]
fn wrong_sizes_and_corrupted_blobs_are_rejected() {
    let fmu = Fmu::load();
    let inst = fmu.instantiate("blobs");
    inst.init(0.0, 1.0, 0.0);
    inst.run(0.0, H, 3, 1.0);
    let mut st: fmi2FMUstate = std::ptr::null_mut();
    assert_eq!(inst.get_state(&mut st), fmi2OK);
    let (_, blob) = inst.serialize(st);

    // fmi2SerializeFMUstate needs exactly the announced size.
    let mut small = vec![0u8; blob.len() - 1];
    let mut large = vec![0u8; blob.len() + 1];
    // SAFETY: buffers of the stated sizes; NULL is refused.
    unsafe {
        assert_eq!(
            (fmu.serialize_fmu_state)(inst.c, st, small.as_mut_ptr() as *mut fmi2Byte, small.len()),
            fmi2Error
        );
        assert_eq!(
            (fmu.serialize_fmu_state)(inst.c, st, large.as_mut_ptr() as *mut fmi2Byte, large.len()),
            fmi2Error
        );
        assert_eq!(
            (fmu.serialize_fmu_state)(inst.c, st, std::ptr::null_mut(), blob.len()),
            fmi2Error
        );
        let mut size = 0;
        assert_eq!(
            (fmu.serialized_fmu_state_size)(inst.c, std::ptr::null_mut(), &mut size),
            fmi2Error
        );
        assert_eq!(
            (fmu.serialized_fmu_state_size)(inst.c, st, std::ptr::null_mut()),
            fmi2Error
        );
        assert_eq!(
            (fmu.serialized_fmu_state_size)(inst.c, st, &mut size),
            fmi2OK
        );
        assert_eq!(size, blob.len());
    }
    assert!(inst.logged(&format!(
        "size {} is not the serialized size {}",
        blob.len() - 1,
        blob.len()
    )));

    let payload = &blob[serial::HEADER_LEN..blob.len() - serial::TRAILER_LEN];
    let mut bad: Vec<(&str, Vec<u8>)> = vec![
        ("empty", Vec::new()),
        ("truncated", blob[..blob.len() - 1].to_vec()),
        ("header only", blob[..serial::HEADER_LEN].to_vec()),
        (
            "foreign GUID",
            serial::frame("{another-fmu}", 3, 3, payload),
        ),
        (
            "wrong payload length for the model",
            serial::frame(GUID, 3, 3, &payload[1..]),
        ),
        ("invalid layer state", serial::frame(GUID, 8, 3, payload)),
        ("invalid phase", serial::frame(GUID, 3, 9, payload)),
    ];
    let mut magic = blob.clone();
    magic[0] = b'X';
    bad.push(("wrong magic", magic));
    let mut version = blob.clone();
    version[8] = 2;
    bad.push(("wrong version", version));
    let mut flipped = blob.clone();
    flipped[serial::HEADER_LEN + 3] ^= 1;
    bad.push(("corrupted payload", flipped));
    let mut length = blob.clone();
    length[24] ^= 1;
    bad.push(("length field", length));
    let mut padded = blob.clone();
    padded.push(0);
    bad.push(("trailing byte", padded));

    for (what, b) in &bad {
        inst.clear_log();
        let mut out: fmi2FMUstate = std::ptr::null_mut();
        assert_eq!(inst.deserialize(b, &mut out), fmi2Error, "{what} accepted");
        assert!(out.is_null(), "{what}: a state was created");
        let r = inst.records();
        assert!(
            r.iter().any(|r| r.status == fmi2Error && r.text().starts_with("fmi2DeSerializeFMUstate: ")),
            "{what}: {r:?}"
        );
    }
    let mut out: fmi2FMUstate = std::ptr::null_mut();
    // SAFETY: NULL buffers and out-pointers are refused.
    unsafe {
        assert_eq!(
            (fmu.de_serialize_fmu_state)(inst.c, std::ptr::null(), blob.len(), &mut out),
            fmi2Error
        );
        assert_eq!(
            (fmu.de_serialize_fmu_state)(
                inst.c,
                blob.as_ptr() as *const fmi2Byte,
                blob.len(),
                std::ptr::null_mut()
            ),
            fmi2Error
        );
    }
    assert!(out.is_null());
    // A refused blob does not touch an existing state either.
    let mut existing = st;
    assert_eq!(inst.deserialize(&bad[1].1, &mut existing), fmi2Error);
    assert_eq!(existing, st);
    assert_eq!(inst.serialize(st), (fmi2OK, blob.clone()));
    // The state machine was not affected.
    assert_eq!(inst.step(3.0 * H, H), fmi2OK);
    // Deserializing into an existing state overwrites it.
    let mut other: fmi2FMUstate = std::ptr::null_mut();
    assert_eq!(inst.get_state(&mut other), fmi2OK);
    assert_eq!(inst.deserialize(&blob, &mut other), fmi2OK);
    assert_eq!(inst.serialize(other).1, blob);
    assert_eq!(inst.free_state(&mut other), fmi2OK);
    assert_eq!(inst.free_state(&mut st), fmi2OK);
}
