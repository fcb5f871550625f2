//! The framing of a serialized FMU state: pointer-free, so a blob can be
//! restored in another process (same FMU, same GUID).
//!
//! ```text
//! offset size  field
//!      0    8  magic b"FMI2STv1"
//!      8    4  format version, u32 LE (= 1)
//!     12    1  layer state code (Instantiated=1 .. Error=7)
//!     13    1  phase code (Instantiated=1, InitializationMode=2,
//!              StepComplete=3, Terminated=4)
//!     14    2  reserved, zero
//!     16    8  FNV-1a 64 of the GUID, u64 LE
//!     24    8  payload length n, u64 LE
//!     32    n  payload: Fmi2Model::serialize_state
//!   32+n    8  FNV-1a 64 of bytes 0 .. 32+n, u64 LE
//! ```

/// The first eight bytes of every serialized state.
pub const MAGIC: [u8; 8] = *b"FMI2STv1";
/// The format version written and the only one accepted.
pub const FORMAT_VERSION: u32 = 1;
/// Bytes before the payload.
pub const HEADER_LEN: usize = 32;
/// Bytes after the payload (the checksum).
pub const TRAILER_LEN: usize = 8;

/// 64-bit FNV-1a.
pub fn fnv1a64(bytes: &[u8]) -> u64 {
    bytes.iter().fold(0xcbf2_9ce4_8422_2325, |h, &b| {
        (h ^ u64::from(b)).wrapping_mul(0x0000_0100_0000_01b3)
    })
}

/// The size of the blob holding a payload of `payload_len` bytes.
pub fn framed_len(payload_len: usize) -> usize {
    HEADER_LEN + payload_len + TRAILER_LEN
}

/// Frames a payload.
pub fn frame(guid: &str, state_code: u8, phase_code: u8, payload: &[u8]) -> Vec<u8> {
    let mut out = Vec::with_capacity(framed_len(payload.len()));
    out.extend_from_slice(&MAGIC);
    out.extend_from_slice(&FORMAT_VERSION.to_le_bytes());
    out.extend_from_slice(&[state_code, phase_code, 0, 0]);
    out.extend_from_slice(&fnv1a64(guid.as_bytes()).to_le_bytes());
    out.extend_from_slice(&(payload.len() as u64).to_le_bytes());
    out.extend_from_slice(payload);
    let sum = fnv1a64(&out);
    out.extend_from_slice(&sum.to_le_bytes());
    out
}

/// What a valid blob holds.
#[derive(Debug, PartialEq, Eq)]
pub struct Unframed<'a> {
    pub state_code: u8,
    pub phase_code: u8,
    pub payload: &'a [u8],
}

fn u32_at(b: &[u8], at: usize) -> u32 {
    u32::from_le_bytes(b[at..at + 4].try_into().expect("4 bytes"))
}

fn u64_at(b: &[u8], at: usize) -> u64 {
    u64::from_le_bytes(b[at..at + 8].try_into().expect("8 bytes"))
}

/// Checks a blob and returns its parts; `Err` says what is wrong.
pub fn unframe<'a>(guid: &str, blob: &'a [u8]) -> Result<Unframed<'a>, String> {
    if blob.len() < HEADER_LEN + TRAILER_LEN {
        return Err(format!(
            "{} bytes are too few for a serialized state (at least {})",
            blob.len(),
            HEADER_LEN + TRAILER_LEN
        ));
    }
    if blob[..8] != MAGIC {
        return Err("not a serialized state of this layer (wrong magic)".into());
    }
    let version = u32_at(blob, 8);
    if version != FORMAT_VERSION {
        return Err(format!(
            "format version {version} is not supported (expected {FORMAT_VERSION})"
        ));
    }
    let declared = u64_at(blob, 24);
    let actual = (blob.len() - HEADER_LEN - TRAILER_LEN) as u64;
    if declared != actual {
        return Err(format!(
            "payload length {declared} does not match the {actual} bytes present"
        ));
    }
    let body = blob.len() - TRAILER_LEN;
    if fnv1a64(&blob[..body]) != u64_at(blob, body) {
        return Err("checksum mismatch (corrupted state)".into());
    }
    if u64_at(blob, 16) != fnv1a64(guid.as_bytes()) {
        return Err("the state was saved by an FMU with another GUID".into());
    }
    if blob[14] != 0 || blob[15] != 0 {
        return Err("reserved header bytes are not zero".into());
    }
    Ok(Unframed {
        state_code: blob[12],
        phase_code: blob[13],
        payload: &blob[HEADER_LEN..body],
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fnv_known_values() {
        assert_eq!(fnv1a64(b""), 0xcbf2_9ce4_8422_2325);
        assert_eq!(fnv1a64(b"a"), 0xaf63_dc4c_8601_ec8c);
        assert_eq!(fnv1a64(b"foobar"), 0x8594_4171_f739_67e8);
    }

    #[test]
    fn round_trip() {
        let blob = frame("{g}", 3, 3, b"payload");
        assert_eq!(blob.len(), framed_len(7));
        let u = unframe("{g}", &blob).unwrap();
        assert_eq!(
            u,
            Unframed {
                state_code: 3,
                phase_code: 3,
                payload: b"payload"
            }
        );
        assert!(unframe("{g}", &frame("{g}", 1, 1, b""))
            .unwrap()
            .payload
            .is_empty());
    }

    #[test]
    fn rejects_damage() {
        let blob = frame("{g}", 3, 3, b"payload");
        assert!(unframe("{other}", &blob).unwrap_err().contains("GUID"));
        assert!(unframe("{g}", &blob[..blob.len() - 1]).is_err());
        assert!(unframe("{g}", &blob[..10]).is_err());
        for i in 0..blob.len() {
            let mut bad = blob.clone();
            bad[i] ^= 0x40;
            assert!(unframe("{g}", &bad).is_err(), "flipped byte {i} accepted");
        }
        let mut v2 = blob.clone();
        v2[8] = 2;
        assert!(unframe("{g}", &v2).unwrap_err().contains("version"));
        let mut extra = blob.clone();
        extra.insert(HEADER_LEN, 0);
        assert!(unframe("{g}", &extra).unwrap_err().contains("length"));
    }
}
