//! The portable, versioned FMU-state format.
//!
//! Layout, all integers little-endian: the magic `FMI2SNAP`, the format version (u16), the
//! GUID (u32 length and UTF-8), the phase (u8), the model's payload (u32 length and bytes), and
//! an FNV-1a-64 checksum of everything before it. A blob from another model (GUID), another
//! format version, truncated or altered bytes is refused with a message; the model then
//! validates its own payload field by field.

use super::bytes::{ByteReader, ByteWriter};
use super::Phase;

pub const MAGIC: &[u8; 8] = b"FMI2SNAP";
pub const FORMAT_VERSION: u16 = 1;

fn fnv1a(bytes: &[u8]) -> u64 {
    bytes.iter().fold(0xcbf2_9ce4_8422_2325, |h, &b| {
        (h ^ b as u64).wrapping_mul(0x0100_0000_01b3)
    })
}

pub fn encode(guid: &str, phase: Phase, payload: &[u8]) -> Vec<u8> {
    let mut w = ByteWriter::new();
    w.bytes.extend_from_slice(MAGIC);
    w.u16(FORMAT_VERSION);
    w.blob(guid.as_bytes());
    w.u8(phase.to_byte());
    w.blob(payload);
    let sum = fnv1a(&w.bytes);
    w.u64(sum);
    w.bytes
}

/// Checks the envelope and returns the phase and the model's payload.
pub fn decode<'a>(bytes: &'a [u8], guid: &str) -> Result<(Phase, &'a [u8]), String> {
    if bytes.len() < MAGIC.len() || &bytes[..MAGIC.len()] != MAGIC {
        return Err("not an FMU state of this FMU (bad magic number)".into());
    }
    if bytes.len() < MAGIC.len() + 2 + 8 {
        return Err("truncated FMU state".into());
    }
    let (body, sum) = bytes.split_at(bytes.len() - 8);
    let mut r = ByteReader::new(&body[MAGIC.len()..]);
    let version = r.u16()?;
    if version != FORMAT_VERSION {
        return Err(format!(
            "FMU state format version {version} is not supported (expected {FORMAT_VERSION})"
        ));
    }
    let their_guid = r.blob()?;
    if their_guid != guid.as_bytes() {
        return Err(format!(
            "FMU state belongs to another model or version (GUID {}, expected {guid})",
            String::from_utf8_lossy(their_guid)
        ));
    }
    let phase_byte = r.u8()?;
    let payload = r.blob()?;
    r.finish()?;
    if fnv1a(body) != u64::from_le_bytes(sum.try_into().expect("8 bytes")) {
        return Err("FMU state is corrupted (checksum mismatch)".into());
    }
    let phase = Phase::from_byte(phase_byte)
        .filter(|p| *p != Phase::Fatal)
        .ok_or_else(|| format!("invalid phase {phase_byte} in FMU state"))?;
    Ok((phase, payload))
}

/// What an `fmi2FMUstate` pointer points to.
pub struct StateHandle {
    tag: u64,
    pub bytes: Vec<u8>,
}

/// The tag of a live handle: derived from the model's GUID, so that a handle of another model
/// (another FMU loaded in the same process) is refused before its bytes are read.
fn handle_tag(guid: &str) -> u64 {
    fnv1a(guid.as_bytes()) | 1 // never 0, the tag of a freed handle
}

impl StateHandle {
    pub fn new(guid: &str, bytes: Vec<u8>) -> Box<StateHandle> {
        Box::new(StateHandle {
            tag: handle_tag(guid),
            bytes,
        })
    }
    /// A live handle of the model with this GUID.
    pub fn is_valid(&self, guid: &str) -> bool {
        self.tag == handle_tag(guid)
    }
}

impl Drop for StateHandle {
    fn drop(&mut self) {
        self.tag = 0; // a second free of the same handle is then recognised
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn round_trip_and_refusals() {
        let blob = encode("{guid}", Phase::StepComplete, &[1, 2, 3]);
        assert_eq!(
            decode(&blob, "{guid}").unwrap(),
            (Phase::StepComplete, &[1u8, 2, 3][..])
        );
        assert!(decode(&blob, "{other}")
            .unwrap_err()
            .contains("another model"));
        for n in 0..blob.len() {
            assert!(
                decode(&blob[..n], "{guid}").is_err(),
                "truncated to {n} accepted"
            );
        }
        for i in 0..blob.len() * 8 {
            let mut flipped = blob.clone();
            flipped[i / 8] ^= 1 << (i % 8);
            assert!(decode(&flipped, "{guid}").is_err(), "bit flip {i} accepted");
        }
        let mut newer = blob.clone();
        newer[8] = 2;
        assert!(decode(&newer, "{guid}").unwrap_err().contains("version"));
    }
}
