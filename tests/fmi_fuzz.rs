//! A bounded random run of the fuzz driver (fuzz/driver.rs) inside
//! `cargo test`: random sequences of FMI calls with random arguments against
//! both models, for a few seconds (EHA_FUZZ_SECONDS, default 3), plus a
//! replay of every input kept in fuzz/regressions/ (inputs that once found a
//! bug, and seeds). The coverage-guided run is `cargo +nightly fuzz run
//! fmi_calls` in fuzz/.
//!
//! A failing input is written to target/fmi_fuzz_failure.bin; replay it with
//! `EHA_FUZZ_REPLAY=target/fmi_fuzz_failure.bin cargo test --release --test fmi_fuzz`.

#[path = "../fuzz/driver.rs"]
mod driver;

use std::panic::{catch_unwind, resume_unwind, AssertUnwindSafe};
use std::path::{Path, PathBuf};
use std::sync::{mpsc, Arc, Mutex};
use std::time::{Duration, Instant};

fn root() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR"))
}

/// Run one input; on failure keep it for replay and fail with its path.
fn run_keeping(data: &[u8]) -> driver::Stats {
    match catch_unwind(AssertUnwindSafe(|| driver::run(data))) {
        Ok(s) => s,
        Err(e) => {
            let path = root().join("target/fmi_fuzz_failure.bin");
            let _ = std::fs::write(&path, data);
            eprintln!(
                "failing input ({} bytes) written to {}",
                data.len(),
                path.display()
            );
            resume_unwind(e)
        }
    }
}

fn xorshift(s: &mut u64) -> u64 {
    *s ^= *s << 13;
    *s ^= *s >> 7;
    *s ^= *s << 17;
    *s
}

#[test]
fn random_call_sequences_for_a_few_seconds() {
    let seconds: f64 = std::env::var("EHA_FUZZ_SECONDS")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(3.0);
    let seed: u64 = std::env::var("EHA_FUZZ_SEED")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(0x5eed_f00d_cafe_babe);
    // The current input, for the watchdog: a hang is a failure too.
    let current = Arc::new(Mutex::new(Vec::new()));
    let (tx, rx) = mpsc::channel();
    let cur = current.clone();
    std::thread::spawn(move || {
        let mut rng = seed | 1;
        let deadline = Instant::now() + Duration::from_secs_f64(seconds);
        let mut total = driver::Stats::default();
        let mut runs = 0u64;
        while Instant::now() < deadline {
            let n = (xorshift(&mut rng) % 1500) as usize;
            let tail: Vec<u8> = (0..n).map(|_| xorshift(&mut rng) as u8).collect();
            // Half start from instances already stepping, half from scratch.
            let data = if runs.is_multiple_of(2) {
                driver::seed(&tail)
            } else {
                tail
            };
            *cur.lock().unwrap() = data.clone();
            let s = run_keeping(&data);
            runs += 1;
            total.calls += s.calls;
            total.errors += s.errors;
            total.discards += s.discards;
            total.steps_ok += s.steps_ok;
            total.instances += s.instances;
        }
        let _ = tx.send((runs, total));
    });
    let (runs, total) = match rx.recv_timeout(Duration::from_secs_f64(seconds + 60.0)) {
        Ok(r) => r,
        Err(mpsc::RecvTimeoutError::Timeout) => {
            let data = current.lock().map(|d| d.clone()).unwrap_or_default();
            let path = root().join("target/fmi_fuzz_failure.bin");
            let _ = std::fs::write(&path, &data);
            panic!(
                "an input made the FMU hang for over a minute; written to {}",
                path.display()
            );
        }
        Err(mpsc::RecvTimeoutError::Disconnected) => panic!("a check failed (see above)"),
    };
    eprintln!("fmi_fuzz: {runs} sequences in {seconds} s (seed {seed}): {total:?}");
    assert!(runs > 10, "too few runs: {runs}");
    assert!(
        total.steps_ok > 0 && total.errors > 0 && total.instances > 0,
        "{total:?}"
    );
}

#[test]
fn kept_inputs_replay_clean() {
    let mut files: Vec<PathBuf> = std::fs::read_dir(root().join("fuzz/regressions"))
        .map(|d| d.flatten().map(|e| e.path()).collect())
        .unwrap_or_default();
    if let Ok(p) = std::env::var("EHA_FUZZ_REPLAY") {
        files.push(PathBuf::from(p));
    }
    files.sort();
    for f in &files {
        let data = std::fs::read(f).unwrap();
        let s = driver::run(&data);
        eprintln!("{}: {s:?}", f.display());
    }
    // The seeds themselves.
    let s = run_keeping(&driver::seed(&[]));
    assert_eq!(s.instances, 2, "{s:?}");
    assert_eq!(
        s.steps_ok, 4,
        "the seed must reach StepComplete and step: {s:?}"
    );
}
