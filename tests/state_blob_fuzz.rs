//! A fuzzer of serialized FMU states: truncated, bit-flipped, oversized,
//! version-changed and rewritten blobs are refused with fmi2Error (or, if
//! they happen to be a valid state, restore cleanly), never crash, never
//! create a state, and never make the FMU allocate more than a scene may
//! hold.
//!
//! The frame's checksum would catch almost every raw mutation before the
//! model sees it, so most cases are re-framed with a valid checksum: the
//! model's own parser (length field, JSON header, versions, lattice check,
//! particle data) is what is fuzzed.

mod fmu_common;

use fmi_export::serial;
use fmu_common::*;
use proptest::prelude::*;
use std::sync::OnceLock;

/// One blob of a small running instance (1 mm, 3 steps), made once.
fn blob() -> &'static Vec<u8> {
    static BLOB: OnceLock<Vec<u8>> = OnceLock::new();
    BLOB.get_or_init(|| {
        let inst = instantiate("blob");
        inst.init(&Setup::small(2e-6));
        inst.run(0.0, 1e-7, 3);
        let (mut st, b) = inst.save_serialized();
        assert_eq!(inst.free_state(&mut st), fmi2OK);
        b
    })
}

/// A mutation of the blob.
#[derive(Debug, Clone)]
enum Mutation {
    /// The raw blob cut to this many bytes.
    Truncate(usize),
    /// One bit of the raw blob flipped (byte index, bit).
    Flip(usize, u8),
    /// The model payload cut to this many bytes, re-framed.
    PayloadTruncate(usize),
    /// One bit of the model payload flipped, re-framed.
    PayloadFlip(usize, u8),
    /// Bytes appended to the payload, re-framed.
    PayloadExtend(usize),
    /// The header length field set to this value, re-framed.
    HeaderLength(u64),
    /// A header JSON field replaced by a value, re-framed.
    Json(&'static str, JsonValue),
}

#[derive(Debug, Clone)]
enum JsonValue {
    Number(f64),
    Huge,
    Text(&'static str),
    Null,
}

/// Paths of header fields (JSON pointers) to rewrite.
const FIELDS: &[&str] = &[
    "/engine",
    "/schema",
    "/layout",
    "/sim/particles",
    "/sim/spacing",
    "/sim/step",
    "/sim/slip",
    "/sim/prev",
    "/sim/harmonics",
    "/sim/cur/spectrum",
    "/scene/mesh/spacing",
    "/scene/geometry/width",
    "/scene/geometry/height",
    "/scene/crack/length",
    "/scene/drive/width",
    "/time",
    "/outputs",
];

fn mutation() -> impl Strategy<Value = Mutation> {
    let len = blob().len();
    let payload_len = len - serial::HEADER_LEN - serial::TRAILER_LEN;
    prop_oneof![
        (0..len).prop_map(Mutation::Truncate),
        ((0..len), 0u8..8).prop_map(|(i, b)| Mutation::Flip(i, b)),
        (0..payload_len).prop_map(Mutation::PayloadTruncate),
        // Mostly the header (the first kB or so), sometimes the fields.
        prop_oneof![3 => 0..2048usize, 1 => 0..payload_len]
            .prop_flat_map(|i| (Just(i), 0u8..8))
            .prop_map(|(i, b)| Mutation::PayloadFlip(i, b)),
        (1..64usize).prop_map(Mutation::PayloadExtend),
        prop_oneof![Just(0u64), Just(u64::MAX), Just(1u64 << 40), (0..4096u64)]
            .prop_map(Mutation::HeaderLength),
        (
            proptest::sample::select(FIELDS),
            prop_oneof![
                (-1e9..1e9f64).prop_map(JsonValue::Number),
                Just(JsonValue::Number(0.0)),
                Just(JsonValue::Number(-1.0)),
                Just(JsonValue::Huge),
                Just(JsonValue::Text("x")),
                Just(JsonValue::Null),
            ]
        )
            .prop_map(|(f, v)| Mutation::Json(f, v)),
    ]
}

/// The mutated blob.
fn apply(m: &Mutation) -> Vec<u8> {
    let b = blob();
    let parts = serial::unframe(guid(), b).unwrap();
    let (sc, pc) = (parts.state_code, parts.phase_code);
    let mut payload = parts.payload.to_vec();
    let reframe = |p: &[u8]| serial::frame(guid(), sc, pc, p);
    match *m {
        Mutation::Truncate(n) => b[..n].to_vec(),
        Mutation::Flip(i, bit) => {
            let mut x = b.clone();
            x[i] ^= 1 << bit;
            x
        }
        Mutation::PayloadTruncate(n) => reframe(&payload[..n]),
        Mutation::PayloadFlip(i, bit) => {
            payload[i] ^= 1 << bit;
            reframe(&payload)
        }
        Mutation::PayloadExtend(n) => {
            payload.extend(std::iter::repeat_n(0u8, n));
            reframe(&payload)
        }
        Mutation::HeaderLength(n) => {
            payload[..8].copy_from_slice(&n.to_le_bytes());
            reframe(&payload)
        }
        Mutation::Json(field, ref v) => {
            let n = u64::from_le_bytes(payload[..8].try_into().unwrap()) as usize;
            let mut json: serde_json::Value = serde_json::from_slice(&payload[8..8 + n]).unwrap();
            let value = match v {
                JsonValue::Number(x) => serde_json::json!(x),
                JsonValue::Huge => serde_json::json!(1e300),
                JsonValue::Text(t) => serde_json::json!(t),
                JsonValue::Null => serde_json::Value::Null,
            };
            if let Some(slot) = json.pointer_mut(field) {
                *slot = value;
            }
            let j = serde_json::to_vec(&json).unwrap();
            let mut p = (j.len() as u64).to_le_bytes().to_vec();
            p.extend_from_slice(&j);
            p.extend_from_slice(&payload[8 + n..]);
            reframe(&p)
        }
    }
}

/// VmHWM (peak resident set) of this process [bytes].
fn peak_rss() -> usize {
    proc_status_bytes("VmHWM")
}

proptest! {
    #![proptest_config(ProptestConfig {
        cases: 400,
        failure_persistence: None,
        .. ProptestConfig::default()
    })]

    /// Goal: a damaged blob never crashes the FMU, never creates a state
    /// unless it is a valid one, and never allocates far beyond the scene.
    /// Setup: the blob of a 51 x 101 particle instance, one [`Mutation`];
    /// fmi2DeSerializeFMUstate into a fresh instance; if it is accepted,
    /// fmi2SetFMUstate and one step.
    /// Reference: fmi2Error with a logged message, the state pointer left
    /// NULL; or fmi2OK and then the restored instance either steps (fmi2OK)
    /// or its set is refused with fmi2Error, the instance still usable.
    /// The peak resident set grows by less than 64 MB over the run (a blob
    /// claiming 1e300 particles or a 2^64 header must not be believed).
    #[test]
    fn damaged_blobs_are_refused_without_harm(m in mutation()) {
        let before = peak_rss();
        let bytes = apply(&m);
        let inst = instantiate("fuzzed");
        let mut st: fmi2FMUstate = std::ptr::null_mut();
        let s = inst.deserialize(&bytes, &mut st);
        if s == fmi2OK {
            prop_assert!(!st.is_null());
            let set = inst.set_state(st);
            prop_assert!(set == fmi2OK || set == fmi2Error, "{m:?}: set {set}");
            if set == fmi2OK {
                let step = inst.step(inst.real_status(fmi2LastSuccessfulTime).1, 1e-7);
                prop_assert!(step == fmi2OK || step == fmi2Error, "{m:?}: step {step}");
            } else {
                prop_assert!(inst.records().iter().any(|r| r.status == fmi2Error));
                prop_assert_eq!(inst.setup_experiment(0.0, None), fmi2OK);
            }
            prop_assert_eq!(inst.free_state(&mut st), fmi2OK);
        } else {
            prop_assert_eq!(s, fmi2Error, "{:?}", m);
            prop_assert!(st.is_null(), "{:?}: a state was created", m);
            prop_assert!(
                inst.records().iter().any(|r| r.status == fmi2Error
                    && r.text().contains("fmi2DeSerializeFMUstate")),
                "{:?}: {:?}", m, inst.records()
            );
        }
        let grown = peak_rss().saturating_sub(before);
        prop_assert!(grown < 64 << 20, "{:?}: peak RSS grew by {} MB", m, grown >> 20);
    }
}
