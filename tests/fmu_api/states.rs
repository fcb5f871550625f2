//! FMU states: fmi2GetFMUstate / fmi2SetFMUstate, serialized states in a
//! new instance, damaged blobs, friction's slip state through a blob.

use super::*;

// ---------------------------------------------------------------------------
// 9. fmi2GetFMUstate / fmi2SetFMUstate
// ---------------------------------------------------------------------------

/// Goal: a saved state brings the instance back exactly: the continuation
/// from it repeats bit for bit, also after fmi2Reset, after a failed step,
/// and into an existing state pointer.
/// Setup: the small scene; run to t1 = 2 us (40 steps of 50 ns), save,
/// run to t2 = 8 us recording, restore, run to t2 again.
/// Reference: the first continuation.
/// Tolerance: bitwise (outputs, time).
#[test]
fn fmu_state_round_trip() {
    let h = 5e-8;
    let inst = instantiate("state");
    inst.init(&Setup::small(1e-5));
    let before = inst.run(0.0, h, 40);
    let t1 = before.last().unwrap().0;
    let at_t1 = inst.outputs();
    let mut state: fmi2FMUstate = std::ptr::null_mut();
    assert_eq!(inst.get_state(&mut state), fmi2OK);
    assert!(!state.is_null());
    let first = inst.run(t1, h, 120);

    let check = |label: &str| {
        let (s, t) = inst.real_status(fmi2LastSuccessfulTime);
        assert_eq!((s, t.to_bits()), (fmi2OK, t1.to_bits()), "{label}");
        let o = inst.outputs();
        for j in 0..7 {
            assert_eq!(
                o[j].to_bits(),
                at_t1[j].to_bits(),
                "{label}: {}",
                OUTPUT_NAMES[j]
            );
        }
        let again = inst.run(t1, h, 120);
        assert_bitwise(&again, &first, label);
    };
    assert_eq!(inst.set_state(state), fmi2OK);
    check("restored");
    // Again from the same state (it is not consumed).
    assert_eq!(inst.set_state(state), fmi2OK);
    check("restored twice");
    // After fmi2Reset (Instantiated, no simulation built).
    assert_eq!(inst.reset(), fmi2OK);
    assert_eq!(inst.set_state(state), fmi2OK, "{:?}", inst.records());
    check("restored after reset");
    // Out of the Error state after a refused step.
    assert_eq!(inst.step(0.0, h), fmi2Error);
    inst.clear_log();
    assert_eq!(inst.set_state(state), fmi2OK);
    check("restored after an error");
    // Into an existing state: fmi2GetFMUstate overwrites it.
    let mut other: fmi2FMUstate = std::ptr::null_mut();
    assert_eq!(inst.get_state(&mut other), fmi2OK);
    assert_eq!(inst.set_state(state), fmi2OK);
    let kept = other;
    assert_eq!(inst.get_state(&mut other), fmi2OK);
    assert_eq!(other, kept, "the existing state is reused");
    assert_eq!(inst.run(t1, h, 10).len(), 10);
    assert_eq!(inst.set_state(other), fmi2OK);
    check("restored from an overwritten state");
    // A state saved in initialization mode returns there.
    let init = instantiate("init-state");
    assert_eq!(init.setup_experiment(0.0, Some(1e-5)), fmi2OK);
    assert_eq!(init.enter_init(), fmi2OK);
    init.set_parameters(&Setup::small(1e-5));
    let mut in_init: fmi2FMUstate = std::ptr::null_mut();
    assert_eq!(init.get_state(&mut in_init), fmi2OK);
    assert!(ok_or_warning(init.exit_init()));
    assert_eq!(init.run(0.0, h, 5).len(), 5);
    assert_eq!(init.set_state(in_init), fmi2OK);
    assert_illegal(&init, init.step(5.0 * h, h), "fmi2DoStep");
    assert!(ok_or_warning(init.exit_init()));
    assert_bitwise(
        &init.run(0.0, h, 40),
        &before,
        "from a state saved in initialization mode",
    );

    for mut s in [state, other, in_init] {
        assert_eq!(inst.free_state(&mut s), fmi2OK);
        assert!(s.is_null());
    }
    // Freeing NULL is fine.
    let mut none: fmi2FMUstate = std::ptr::null_mut();
    assert_eq!(inst.free_state(&mut none), fmi2OK);
}

// ---------------------------------------------------------------------------
// 10. Serialized FMU states
// ---------------------------------------------------------------------------

/// Goal: a serialized state restores in a new instance after the original
/// is freed, bit for bit; damaged blobs are refused (fmi2Error, logged)
/// and leave the instance usable.
/// Setup: the small scene, run to 2 us, save and serialize, run to 8 us
/// recording, free; a new instance deserializes and continues. Damaged
/// blobs: truncated, one byte flipped, one byte added, empty, a frame of
/// another GUID, a valid frame whose payload lacks particle data or holds a
/// NaN.
/// Reference: the original continuation.
/// Tolerance: bitwise.
#[test]
fn serialized_state_in_a_new_instance() {
    let h = 5e-8;
    let mut a = instantiate("orig");
    a.init(&Setup::small(1e-5));
    let t1 = a.run(0.0, h, 40).last().unwrap().0;
    let (mut state, blob) = a.save_serialized();
    assert!(blob.len() > 32 * PARTICLES as usize, "{} bytes", blob.len());
    // Serializing twice gives the same bytes.
    assert_eq!(a.serialize(state).1, blob);
    let first = a.run(t1, h, 120);
    // Its blob outlives the instance (the state itself is freed with it).
    a.free();

    let b = instantiate("copy");
    let mut restored = b.deserialize_new(&blob);
    assert_eq!(b.set_state(restored), fmi2OK, "{:?}", b.records());
    assert_eq!(b.real(vr::MESH_SPACING), SPACING);
    assert_eq!(
        b.real_status(fmi2LastSuccessfulTime).1.to_bits(),
        t1.to_bits()
    );
    assert_bitwise(&b.run(t1, h, 120), &first, "deserialized in a new instance");
    // The unserialized state was freed with its instance: refused, never
    // read (only its blob outlives the instance) — unless the allocator
    // gave its address to the state just deserialized, which is then a
    // live state like any other.
    if state != restored {
        assert_eq!(b.set_state(state), fmi2Error);
    }
    // Re-serializing the restored state gives the original blob.
    assert_eq!(b.serialize(restored).1, blob);

    // Damaged blobs.
    let mut damaged: Vec<(&str, Vec<u8>)> = vec![
        ("truncated", blob[..blob.len() - 1].to_vec()),
        ("half", blob[..blob.len() / 2].to_vec()),
        ("empty", Vec::new()),
        ("one byte added", [blob.as_slice(), &[0]].concat()),
    ];
    for at in [3, 13, 20, 40, blob.len() / 2, blob.len() - 3] {
        let mut x = blob.clone();
        x[at] ^= 0x10;
        damaged.push(("flipped byte", x));
    }
    let parts = fmi_export::serial::unframe(guid(), &blob).unwrap();
    let (sc, pc, payload) = (parts.state_code, parts.phase_code, parts.payload.to_vec());
    damaged.push((
        "another GUID",
        fmi_export::serial::frame("{other}", sc, pc, &payload),
    ));
    let payload_damage: Vec<(&str, Vec<u8>, &str)> = vec![
        (
            "payload without its last value",
            payload[..payload.len() - 8].to_vec(),
            "bytes of particle data",
        ),
        (
            "payload with a NaN",
            {
                let mut p = payload.clone();
                let n = p.len();
                p[n - 8..].copy_from_slice(&f64::NAN.to_le_bytes());
                p
            },
            "non-finite",
        ),
        (
            "payload without its header",
            payload[..4].to_vec(),
            "shorter than its length",
        ),
    ];
    for (what, bytes) in &damaged {
        let mut st = restored;
        let s = b.deserialize(bytes, &mut st);
        assert_error_logged(&b, s, &["fmi2DeSerializeFMUstate"]);
        assert_eq!(st, restored, "{what}: the state pointer is untouched");
    }
    for (what, p, needle) in &payload_damage {
        let framed = fmi_export::serial::frame(guid(), sc, pc, p);
        let mut st: fmi2FMUstate = std::ptr::null_mut();
        let s = b.deserialize(&framed, &mut st);
        assert!(st.is_null(), "{what}");
        assert_error_logged(&b, s, &["fmi2DeSerializeFMUstate", needle]);
    }
    // A wrong size for fmi2SerializeFMUstate is refused too.
    let mut buf = vec![0u8; blob.len() - 1];
    // SAFETY: buf holds the stated number of bytes.
    let s = unsafe {
        (fmu().serialize_fmu_state)(b.c, restored, buf.as_mut_ptr() as *mut fmi2Byte, buf.len())
    };
    assert_error_logged(&b, s, &["fmi2SerializeFMUstate", "not the serialized size"]);
    // The instance is unharmed and the good blob still restores.
    assert_eq!(b.set_state(restored), fmi2OK);
    assert_bitwise(&b.run(t1, h, 120), &first, "after refused blobs");
    assert_eq!(b.free_state(&mut restored), fmi2OK);
    // The original instance's state went with it (and `restored`, even if
    // it had the same address, is freed now).
    assert_eq!(b.free_state(&mut state), fmi2Error);
}

/// Goal: the crack-face parameters beyond the paper reach the engine
/// through the FMU, and friction's slip state survives a serialized state.
/// Setup: the small scene with crack.friction = 0.5 and
/// crack.closurePressure = 20 kPa (of the order of the wave's stress at 10
/// nm); 600 steps of 50 ns; the state serialized after 200 and restored in
/// a new instance.
/// Reference: frictionless, crack.frictionEnergy stays exactly 0; with
/// friction it grows (never decreases); the restored run equals the
/// original bit for bit, the dissipated energy included.
/// Tolerance: exact.
#[test]
fn friction_energy_and_its_state_through_the_fmu() {
    let h = 5e-8;
    let energy = |inst: &Inst, t0: f64, n: usize| -> Vec<f64> {
        let mut t = t0;
        (0..n)
            .map(|_| {
                assert_eq!(inst.step(t, h), fmi2OK, "{:?}", inst.records());
                t += h;
                inst.real(vr::CRACK_FRICTION_ENERGY)
            })
            .collect()
    };
    let plain = instantiate("frictionless");
    plain.init(&Setup::small(4e-5));
    assert!(energy(&plain, 0.0, 600).iter().all(|&e| e == 0.0));

    let setup = Setup::small(4e-5)
        .real(vr::CRACK_FRICTION, 0.5)
        .real(vr::CRACK_CLOSURE_PRESSURE, 2e4);
    let a = instantiate("friction");
    a.init(&setup);
    let head = energy(&a, 0.0, 200);
    // The state itself goes with its instance.
    let (_, blob) = a.save_serialized();
    let tail = energy(&a, 200.0 * h, 400);
    let all: Vec<f64> = head.iter().chain(&tail).copied().collect();
    assert!(all.windows(2).all(|w| w[1] >= w[0]), "never decreases");
    let last = *all.last().unwrap();
    println!("dissipated by friction: {last:.3e} J/m");
    assert!(last > 0.0);

    let b = instantiate("restored");
    let restored = b.deserialize_new(&blob);
    assert_eq!(b.set_state(restored), fmi2OK, "{:?}", b.records());
    let again = energy(&b, 200.0 * h, 400);
    assert_eq!(
        again.iter().map(|x| x.to_bits()).collect::<Vec<_>>(),
        tail.iter().map(|x| x.to_bits()).collect::<Vec<_>>()
    );
}
