//! libFuzzer target for fmi2DeSerializeFMUstate and the model's payload validation.
//!
//! The first byte selects how the input becomes a blob:
//! * 0: the input itself (random bytes: must be refused, never crash);
//! * otherwise: a valid blob of the FMU (fresh, initialized, mid-landing, after a discard)
//!   patched at the offsets the input names and re-checksummed, so that the envelope passes
//!   and the model's field-by-field checks are reached.
//!
//! An accepted blob is restored into a fresh instance, which must then answer every fmi2GetReal
//! with fmi2Error or a finite number and complete, discard or refuse a step with a defined
//! status; no call may return fmi2Fatal (a caught panic).
#![no_main]

use std::ffi::CString;
use std::ptr;
use std::sync::OnceLock;

use fmi2_test_support::*;
use libfuzzer_sys::fuzz_target;

const OK: fmi2Status = fmi2Status_fmi2OK;
const ERROR: fmi2Status = fmi2Status_fmi2Error;
const FATAL: fmi2Status = fmi2Status_fmi2Fatal;

use oleostrut::fmi2_exports as fmi;

struct Instance {
    c: fmi2Component,
    _log: Box<Log>,
}

impl Instance {
    fn new() -> Instance {
        let log = Box::new(Log::default());
        let functions = callbacks(&log);
        let (name, guid) = (
            CString::new("blob").unwrap(),
            CString::new(oleostrut::GUID).unwrap(),
        );
        let c = unsafe {
            fmi::fmi2Instantiate(
                name.as_ptr(),
                fmi2Type_fmi2CoSimulation,
                guid.as_ptr(),
                ptr::null(),
                &functions,
                0,
                0,
            )
        };
        assert!(!c.is_null());
        Instance { c, _log: log }
    }
    fn state(&self) -> Vec<u8> {
        unsafe {
            let mut s: fmi2FMUstate = ptr::null_mut();
            assert_eq!(fmi::fmi2GetFMUstate(self.c, &mut s), OK);
            let mut n = 0;
            assert_eq!(fmi::fmi2SerializedFMUstateSize(self.c, s, &mut n), OK);
            let mut b = vec![0u8; n];
            assert_eq!(
                fmi::fmi2SerializeFMUstate(self.c, s, b.as_mut_ptr() as *mut fmi2Byte, n),
                OK
            );
            assert_eq!(fmi::fmi2FreeFMUstate(self.c, &mut s), OK);
            b
        }
    }
}

impl Drop for Instance {
    fn drop(&mut self) {
        unsafe { fmi::fmi2FreeInstance(self.c) }
    }
}

/// Valid blobs at interesting points of a life.
fn seeds() -> &'static Vec<Vec<u8>> {
    static SEEDS: OnceLock<Vec<Vec<u8>>> = OnceLock::new();
    SEEDS.get_or_init(|| unsafe {
        let mut out = Vec::new();
        let f = Instance::new();
        out.push(f.state());
        assert_eq!(fmi::fmi2SetupExperiment(f.c, 1, 1e-6, 0.0, 0, 0.0), OK);
        assert_eq!(fmi::fmi2EnterInitializationMode(f.c), OK);
        out.push(f.state());
        assert_eq!(fmi::fmi2ExitInitializationMode(f.c), OK);
        out.push(f.state());
        let mut t = 0.0;
        for k in 0..300 {
            assert!(fmi::fmi2DoStep(f.c, t, 1e-3, 1) <= 1);
            t += 1e-3;
            if k == 50 || k == 299 {
                out.push(f.state());
            }
        }
        // Attachment mode, then a discard (crushed gas volume).
        let g = Instance::new();
        let (coupling, initial) = (32u32, 33u32);
        assert_eq!(fmi::fmi2EnterInitializationMode(g.c), OK);
        assert_eq!(fmi::fmi2SetInteger(g.c, &coupling, 1, &2), OK);
        assert_eq!(fmi::fmi2SetInteger(g.c, &initial, 1, &2), OK);
        assert_eq!(fmi::fmi2ExitInitializationMode(g.c), OK);
        assert_eq!(fmi::fmi2DoStep(g.c, 0.0, 1e-3, 1), OK);
        out.push(g.state());
        let y_a = 42u32;
        assert_eq!(fmi::fmi2SetReal(g.c, &y_a, 1, &-1.0), OK);
        assert_eq!(fmi::fmi2DoStep(g.c, 1e-3, 1e-3, 1), fmi2Status_fmi2Discard);
        out.push(g.state());
        out
    })
}

fn fnv1a(bytes: &[u8]) -> u64 {
    bytes.iter().fold(0xcbf2_9ce4_8422_2325, |h, &b| {
        (h ^ b as u64).wrapping_mul(0x0100_0000_01b3)
    })
}

fuzz_target!(|data: &[u8]| {
    let Some((&mode, rest)) = data.split_first() else {
        return;
    };
    let blob = if mode == 0 {
        rest.to_vec()
    } else {
        let seeds = seeds();
        let mut b = seeds[mode as usize % seeds.len()].clone();
        // Patches: (u16 offset into the blob, before the checksum; byte to xor or set).
        for p in rest.chunks_exact(4) {
            let at = u16::from_le_bytes([p[0], p[1]]) as usize % (b.len() - 8);
            match p[2] % 4 {
                0 => b[at] ^= p[3],
                1 => b[at] = p[3],
                // An f64 from the interesting ones, at any offset.
                2 => {
                    const X: [f64; 8] = [
                        f64::NAN,
                        f64::INFINITY,
                        -1.0,
                        0.0,
                        1e300,
                        5e-324,
                        -1e-3,
                        1e9,
                    ];
                    let x = X[p[3] as usize % X.len()].to_le_bytes();
                    let end = (at + 8).min(b.len() - 8);
                    b[at..end].copy_from_slice(&x[..end - at]);
                }
                _ => b.truncate((at + 9).min(b.len())),
            }
        }
        let n = b.len().saturating_sub(8);
        if b.len() >= 8 {
            let sum = fnv1a(&b[..n]);
            b[n..].copy_from_slice(&sum.to_le_bytes());
        }
        b
    };
    let f = Instance::new();
    unsafe {
        let mut s: fmi2FMUstate = ptr::null_mut();
        let st =
            fmi::fmi2DeSerializeFMUstate(f.c, blob.as_ptr() as *const fmi2Byte, blob.len(), &mut s);
        assert!(st == OK || st == ERROR, "deserialize: {st}");
        if st != OK {
            assert!(s.is_null());
            return;
        }
        let st = fmi::fmi2SetFMUstate(f.c, s);
        assert!(st == OK || st == ERROR, "set state: {st}");
        assert_eq!(fmi::fmi2FreeFMUstate(f.c, &mut s), OK);
        if st != OK {
            return;
        }
        // Whatever was restored must answer with defined statuses and never a NaN.
        for r in (0u32..90).chain([9999]) {
            let mut x = f64::NAN;
            let st = fmi::fmi2GetReal(f.c, &r, 1, &mut x);
            assert!(st == OK || st == ERROR, "get {r}: {st}");
            assert!(st != OK || x.is_finite(), "get {r} = {x} with fmi2OK");
        }
        let mut t = f64::NAN;
        let st = fmi::fmi2GetRealStatus(f.c, fmi2StatusKind_fmi2LastSuccessfulTime, &mut t);
        assert!(st == OK || st == ERROR);
        if st == OK {
            for _ in 0..3 {
                let st = fmi::fmi2DoStep(f.c, t, 1e-3, 1);
                assert!(st < FATAL, "step: {st}");
                if st > 1 {
                    break;
                }
                t += 1e-3;
            }
        }
        // A state the FMU now holds serializes and restores.
        let again = f.state();
        let mut s2: fmi2FMUstate = ptr::null_mut();
        assert_eq!(
            fmi::fmi2DeSerializeFMUstate(
                f.c,
                again.as_ptr() as *const fmi2Byte,
                again.len(),
                &mut s2
            ),
            OK
        );
        assert_eq!(fmi::fmi2FreeFMUstate(f.c, &mut s2), OK);
    }
});
