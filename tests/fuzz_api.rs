//! Seeded random call sequences through the built library's C API (the short, deterministic
//! fuzz run of the test command; `fuzz/` has the coverage-guided libFuzzer run of the same
//! driver). The oracle and what it checks are described in `tests/fuzz_driver/src/lib.rs`.
//!
//! `FUZZ_API_RUNS` (default 600) sets the number of sequences and `FUZZ_API_SEED` the seed.
//! A failure prints the seed, the run and the last calls; `FUZZ_API_ONLY=<run>` replays one run.

use std::sync::OnceLock;
use std::time::Instant;

use fmi2_test_support::fmi2Status_fmi2Warning as WARNING;
use fmi2_test_support::{load, Fmi2Binding};
use oleostrut_fuzz_driver::{expected, random_bytes, Config, Driver, Functions, Stats};

fn functions() -> &'static Functions {
    static LIB: OnceLock<Fmi2Binding> = OnceLock::new();
    static FUNCTIONS: OnceLock<Functions> = OnceLock::new();
    FUNCTIONS.get_or_init(|| {
        Functions::from_binding(LIB.get_or_init(|| load("oleostrut")), oleostrut::GUID)
    })
}

fn env_u64(name: &str, default: u64) -> u64 {
    std::env::var(name)
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(default)
}

/// Runs `runs` sequences on two threads (the instances of one sequence stay on its thread).
fn fuzz(seed: u64, runs: u64) -> Stats {
    let f = functions();
    let per_thread: Vec<Stats> = std::thread::scope(|scope| {
        (0..2u64)
            .map(|thread| {
                scope.spawn(move || {
                    let mut total = Stats::default();
                    let only = std::env::var("FUZZ_API_ONLY").ok().and_then(|v| v.parse::<u64>().ok());
                    for run in (thread..runs).step_by(2) {
                        if only.is_some_and(|o| o != run) {
                            continue;
                        }
                        let run_seed = seed ^ run.wrapping_mul(0x9e37_79b9_7f4a_7c15);
                        let bytes = random_bytes(run_seed, 3000);
                        let result = std::panic::catch_unwind(|| {
                            Driver::new(f, &bytes, Config::CI).run()
                        });
                        match result {
                            Ok(stats) => total.add(&stats),
                            Err(e) => {
                                let message = e
                                    .downcast_ref::<String>()
                                    .cloned()
                                    .unwrap_or_else(|| "panic".into());
                                panic!("seed {seed:#x}, run {run} (run seed {run_seed:#x}):\n{message}");
                            }
                        }
                    }
                    total
                })
            })
            .collect::<Vec<_>>()
            .into_iter()
            .map(|h| h.join().unwrap_or_else(|e| std::panic::resume_unwind(e)))
            .collect()
    });
    let mut total = Stats::default();
    for s in &per_thread {
        total.add(s);
    }
    total
}

#[test]
fn random_call_sequences_keep_the_fmi_contract() {
    let seed = env_u64("FUZZ_API_SEED", 0x01e0_5742_0000_0005);
    let runs = env_u64("FUZZ_API_RUNS", 600);
    let start = Instant::now();
    let s = fuzz(seed, runs);
    eprintln!(
        "fuzz_api: {} runs, {} operations, {} C calls in {:.1} s; statuses OK {} Warning {} \
         Discard {} Error {}; steps OK {} Warning {} Discard {} refused {}; initialized {} \
         (refused {}); blobs accepted {} (altered {}) refused {}; states restored {}; resets {}",
        s.runs,
        s.ops,
        s.calls,
        start.elapsed().as_secs_f64(),
        s.status[0],
        s.status[1],
        s.status[2],
        s.status[3],
        s.steps_ok,
        s.steps_warning,
        s.steps_discard,
        s.steps_refused,
        s.initialized,
        s.init_refused,
        s.blobs_accepted,
        s.mutated_blobs_accepted,
        s.blobs_refused,
        s.states_restored,
        s.resets
    );
    // The run must reach the interesting places, or it proves little. Each counter must reach
    // a rate per run of about a third of the one measured with the default seed (600 runs:
    // 43 completed steps, 0.16 warnings (only beyond a limit of validity, §16.3), 0.15
    // discards, 5.3 refused steps, 6.7 initializations and 0.43 refused, 3.5 blobs accepted,
    // 0.18 of them altered (the stop-time field of snapshot format 2 refuses most alterations
    // near the header), 2.9 refused, 5.2 restored states, 6.1 resets per run), so that the
    // 80-run pass of scripts/memcheck.sh checks them too.
    let need = |per_run: f64| (per_run * runs as f64).floor() as u64;
    let counters: [(&str, u64, f64); 11] = [
        ("completed steps", s.steps_ok, 15.0),
        ("discarded steps", s.steps_discard, 0.05),
        ("refused steps", s.steps_refused, 1.8),
        ("initializations", s.initialized, 2.2),
        ("refused initializations", s.init_refused, 0.15),
        ("blobs accepted", s.blobs_accepted, 1.1),
        ("altered blobs accepted", s.mutated_blobs_accepted, 0.06),
        ("blobs refused", s.blobs_refused, 1.0),
        ("states restored", s.states_restored, 1.6),
        ("resets", s.resets, 2.0),
        ("steps with a warning", s.steps_warning, 0.05),
    ];
    let mut short = Vec::new();
    for (name, got, per_run) in counters {
        // Steps with a warning exist only while the contract reports stops as fmi2Warning
        // (oleostrut_fuzz_driver::expected::COMPLETED_STEP); otherwise there must be none.
        let warnings_expected = expected::COMPLETED_STEP.contains(&WARNING);
        if name == "steps with a warning" && !warnings_expected {
            if got != 0 {
                short.push(format!("{name}: {got}, want 0 (expected::COMPLETED_STEP)"));
            }
        } else if got < need(per_run) {
            short.push(format!(
                "{name}: {got} < {} ({per_run} per run x {runs} runs)",
                need(per_run)
            ));
        }
    }
    assert!(
        short.is_empty(),
        "coverage too low: {}\n{s:?}",
        short.join("; ")
    );
}
