//! 10^4 instantiate/free cycles through the C API of the built library must not grow memory
//! (issue 5): neither the resident set size (/proc/self/statm) nor the bytes in use on the C
//! heap (glibc's mallinfo2; the cdylib allocates through the system allocator).
//!
//! Each cycle goes through the whole life of an instance, error paths included: a refused
//! fmi2Instantiate, set-up, parameters, initialization, steps, FMU state get / serialize /
//! deserialize / set / free, a refused call, terminate, free.

mod master;

use std::ptr;

use master::*;

/// glibc's `struct mallinfo2` (all `size_t`).
#[repr(C)]
#[derive(Default)]
struct MallInfo2 {
    arena: usize,
    ordblks: usize,
    smblks: usize,
    hblks: usize,
    hblkhd: usize,
    usmblks: usize,
    fsmblks: usize,
    uordblks: usize,
    fordblks: usize,
    keepcost: usize,
}

extern "C" {
    fn mallinfo2() -> MallInfo2;
}

/// Bytes in use on the C heap (small and mmapped blocks).
fn heap_in_use() -> usize {
    let m = unsafe { mallinfo2() };
    m.uordblks + m.hblkhd
}

/// Resident set size in bytes.
fn rss() -> usize {
    let statm = std::fs::read_to_string("/proc/self/statm").expect("/proc/self/statm");
    let pages: usize = statm.split_whitespace().nth(1).unwrap().parse().unwrap();
    pages * 4096
}

fn cycle(k: usize) {
    // A refused instantiation allocates a logger and a message, and must free them.
    let log = Log::default();
    let functions = callbacks(&log);
    let (name, bad) = (c("refused"), c("{not-the-guid}"));
    let refused = unsafe {
        lib().fmi2Instantiate(
            name.as_ptr(),
            fmi2Type_fmi2CoSimulation,
            bad.as_ptr(),
            ptr::null(),
            &functions,
            0,
            1,
        )
    };
    assert!(refused.is_null());

    let mut f = Fmu::initializing(&format!("cycle {k}"), Some(1e-6));
    assert_eq!(f.set(vr::SINK_SPEED, 2.0 + (k % 7) as f64 * 0.5), OK);
    assert_eq!(f.set(vr::UPPER_MASS, f64::NAN), ERROR);
    assert_eq!(f.exit(), OK);
    for _ in 0..5 {
        f.advance(1e-3);
    }
    unsafe {
        let mut s: fmi2FMUstate = ptr::null_mut();
        assert_eq!(lib().fmi2GetFMUstate(f.c, &mut s), OK);
        let bytes = serialize_state(lib(), f.c, s);
        let n = bytes.len();
        let mut copy: fmi2FMUstate = ptr::null_mut();
        let p = bytes.as_ptr() as *const fmi2Byte;
        assert_eq!(lib().fmi2DeSerializeFMUstate(f.c, p, n, &mut copy), OK);
        assert_eq!(
            lib().fmi2DeSerializeFMUstate(f.c, p, n / 2, &mut copy),
            ERROR
        );
        assert_eq!(lib().fmi2SetFMUstate(f.c, copy), OK);
        assert_eq!(lib().fmi2FreeFMUstate(f.c, &mut copy), OK);
        assert_eq!(lib().fmi2FreeFMUstate(f.c, &mut s), OK);
        assert_eq!(lib().fmi2DoStep(f.c, 99.0, 1e-3, 1), ERROR);
        assert_eq!(lib().fmi2Terminate(f.c), OK);
    }
    f.all_outputs_finite();
    drop(f); // fmi2FreeInstance
}

#[test]
fn ten_thousand_instantiate_free_cycles_do_not_grow_memory() {
    // Warm up: the allocator's arenas, the loaded library, the test harness.
    for k in 0..1000 {
        cycle(k);
    }
    let (rss0, heap0) = (rss(), heap_in_use());
    for k in 0..10_000 {
        cycle(k);
    }
    let (rss1, heap1) = (rss(), heap_in_use());
    eprintln!(
        "memory: RSS {} KiB -> {} KiB, C heap in use {heap0} -> {heap1} bytes over 10^4 cycles",
        rss0 / 1024,
        rss1 / 1024
    );
    // A leak of one small allocation per cycle would show as >= 10^4 * 16 bytes on the heap.
    assert!(
        heap1 <= heap0 + 64 * 1024,
        "the C heap grew by {} bytes over 10^4 cycles",
        heap1 as i64 - heap0 as i64
    );
    assert!(
        rss1 <= rss0 + 1024 * 1024,
        "RSS grew by {} KiB over 10^4 cycles",
        (rss1 as i64 - rss0 as i64) / 1024
    );
}
