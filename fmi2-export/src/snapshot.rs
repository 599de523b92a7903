//! The portable, versioned FMU-state format.
//!
//! Layout, all integers little-endian: the magic `FMI2SNAP`, the format version (u16), the
//! GUID (u32 length and UTF-8), the phase (u8), the interface (version 3: u8, 0 Co-Simulation,
//! 1 Model Exchange), the stop time (version 2: u8 1 and an f64 if the master defined one, u8 0
//! if not), the model's payload (u32 length and bytes), and an FNV-1a-64 checksum of everything
//! before it. Version 1 (no stop time) is still read, as a state without a stop time, and
//! versions 1 and 2 (before Model Exchange) as Co-Simulation states. A phase of the other
//! interface (EventMode in a Co-Simulation state) is refused. A blob from another model (GUID), another
//! format version, truncated or altered bytes is refused with a message; the model then
//! validates its own payload field by field.

use super::bytes::{ByteReader, ByteWriter};
use super::{Interface, Phase};

pub const MAGIC: &[u8; 8] = b"FMI2SNAP";
pub const FORMAT_VERSION: u16 = 3;
/// The oldest format version still read: 1 is version 2 without the stop time.
pub const OLDEST_VERSION: u16 = 1;

fn fnv1a(bytes: &[u8]) -> u64 {
    bytes.iter().fold(0xcbf2_9ce4_8422_2325, |h, &b| {
        (h ^ b as u64).wrapping_mul(0x0100_0000_01b3)
    })
}

/// What a snapshot holds besides the model's payload.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Envelope {
    pub interface: Interface,
    pub phase: Phase,
    pub stop_time: Option<f64>,
}

pub fn encode(guid: &str, envelope: &Envelope, payload: &[u8]) -> Vec<u8> {
    let mut w = ByteWriter::new();
    w.bytes.extend_from_slice(MAGIC);
    w.u16(FORMAT_VERSION);
    w.blob(guid.as_bytes());
    w.u8(envelope.phase.to_byte());
    w.u8(envelope.interface.to_byte());
    match envelope.stop_time {
        Some(t) => {
            w.u8(1);
            w.f64(t);
        }
        None => w.u8(0),
    }
    w.blob(payload);
    let sum = fnv1a(&w.bytes);
    w.u64(sum);
    w.bytes
}

/// The envelope and the model's payload.
pub type Decoded<'a> = (Envelope, &'a [u8]);

/// Checks the envelope and returns it with the model's payload.
pub fn decode<'a>(bytes: &'a [u8], guid: &str) -> Result<Decoded<'a>, String> {
    if bytes.len() < MAGIC.len() || &bytes[..MAGIC.len()] != MAGIC {
        return Err("not an FMU state of this FMU (bad magic number)".into());
    }
    if bytes.len() < MAGIC.len() + 2 + 8 {
        return Err("truncated FMU state".into());
    }
    let (body, sum) = bytes.split_at(bytes.len() - 8);
    let mut r = ByteReader::new(&body[MAGIC.len()..]);
    let version = r.u16()?;
    if !(OLDEST_VERSION..=FORMAT_VERSION).contains(&version) {
        return Err(format!(
            "FMU state format version {version} is not supported (expected \
             {OLDEST_VERSION} to {FORMAT_VERSION})"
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
    let interface_byte = if version >= 3 { r.u8()? } else { 0 };
    let stop_time = if version >= 2 {
        match r.u8()? {
            0 => None,
            1 => Some(r.f64()?),
            b => return Err(format!("invalid stop-time flag {b} in FMU state")),
        }
    } else {
        None
    };
    let payload = r.blob()?;
    r.finish()?;
    if fnv1a(body) != u64::from_le_bytes(sum.try_into().expect("8 bytes")) {
        return Err("FMU state is corrupted (checksum mismatch)".into());
    }
    let interface = Interface::from_byte(interface_byte)
        .ok_or_else(|| format!("invalid interface {interface_byte} in FMU state"))?;
    let phase = Phase::from_byte(phase_byte)
        .filter(|p| *p != Phase::Fatal)
        .filter(|p| p.interface().is_none_or(|i| i == interface))
        .ok_or_else(|| format!("invalid phase {phase_byte} in a {interface} FMU state"))?;
    if let Some(t) = stop_time.filter(|t| !t.is_finite()) {
        return Err(format!("invalid stop time {t} in FMU state"));
    }
    let envelope = Envelope {
        interface,
        phase,
        stop_time,
    };
    Ok((envelope, payload))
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

    fn cs(phase: Phase, stop_time: Option<f64>) -> Envelope {
        Envelope {
            interface: Interface::CoSimulation,
            phase,
            stop_time,
        }
    }

    #[test]
    fn round_trip_and_refusals() {
        let blob = encode("{guid}", &cs(Phase::StepComplete, Some(0.5)), &[1, 2, 3]);
        assert_eq!(
            decode(&blob, "{guid}").unwrap(),
            (cs(Phase::StepComplete, Some(0.5)), &[1u8, 2, 3][..])
        );
        let without = encode("{guid}", &cs(Phase::StepComplete, None), &[1, 2, 3]);
        assert_eq!(decode(&without, "{guid}").unwrap().0.stop_time, None);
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
        newer[8] = 4;
        assert!(decode(&newer, "{guid}").unwrap_err().contains("version"));
    }

    /// A version-1 blob (before the stop time was kept) is read as a state without one.
    #[test]
    fn version_1_is_read_without_a_stop_time() {
        let mut w = ByteWriter::new();
        w.bytes.extend_from_slice(MAGIC);
        w.u16(1);
        w.blob(b"{guid}");
        w.u8(Phase::StepComplete.to_byte());
        w.blob(&[7, 8]);
        let sum = fnv1a(&w.bytes);
        w.u64(sum);
        assert_eq!(
            decode(&w.bytes, "{guid}").unwrap(),
            (cs(Phase::StepComplete, None), &[7u8, 8][..])
        );
    }

    /// A Model Exchange state round-trips; a phase of the other interface is refused.
    #[test]
    fn model_exchange_states_and_foreign_phases() {
        let me = Envelope {
            interface: Interface::ModelExchange,
            phase: Phase::ContinuousTimeMode,
            stop_time: None,
        };
        let blob = encode("{guid}", &me, &[9]);
        assert_eq!(decode(&blob, "{guid}").unwrap(), (me, &[9u8][..]));
        let wrong = encode("{guid}", &cs(Phase::EventMode, None), &[9]);
        assert!(decode(&wrong, "{guid}")
            .unwrap_err()
            .contains("invalid phase"));
        let wrong = Envelope {
            phase: Phase::StepComplete,
            ..me
        };
        assert!(decode(&encode("{guid}", &wrong, &[9]), "{guid}").is_err());
    }
}
