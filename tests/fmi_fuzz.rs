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
            total.edited_accepted += s.edited_accepted;
            total.edited_refused += s.edited_refused;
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

/// A coherently edited model state (the checksum of the layer's envelope
/// fixed, as a deliberate editor would): every byte of the model payload
/// of both models, in many configurations, overwritten with each of a set
/// of interesting bytes and, for every 8-byte run, interesting f64 values.
/// Each edit must be either refused with a message, or accepted as a
/// valid state that then steps, answers every output and serializes again
/// without a panic (a panic at the C boundary is fmi2Fatal).
#[test]
fn edited_model_states_are_refused_or_valid_never_a_panic() {
    use eha_fmu::fmi::{Causality, Model, ModelInfo};
    const BYTES: [u8; 6] = [0x00, 0xff, 0x80, 0x7f, 0x01, 0x40];
    const REALS: [f64; 8] = [
        f64::NAN,
        f64::INFINITY,
        -0.0,
        0.0,
        -1e300,
        5e-324,
        -1.0,
        4.5e15,
    ];
    // Every position in an optimised build; every 5th in a debug build.
    let stride = if cfg!(debug_assertions) { 5 } else { 1 };
    let ctrl = &eha_fmu::fmus::controller::INFO;
    let plant = &eha_fmu::fmus::plant::INFO;
    let vr = |info: &ModelInfo, name: &str| {
        (info.variables)()
            .iter()
            .find(|v| v.name == name)
            .unwrap()
            .vr
    };
    // (model, integer parameters) covering every pipeline, reference,
    // input mode and plant model.
    let mut cases: Vec<(&ModelInfo, Vec<(&str, i32)>)> = Vec::new();
    for a in 1..=7 {
        cases.push((ctrl, vec![("algorithm", a)]));
    }
    cases.push((
        ctrl,
        vec![("algorithm", 4), ("reference", 2), ("input_mode", 1)],
    ));
    cases.push((
        ctrl,
        vec![("algorithm", 2), ("reference", 0), ("velocity_source", 2)],
    ));
    cases.push((
        ctrl,
        vec![("algorithm", 1), ("reference", 3), ("surface", 0)],
    ));
    cases.push((
        ctrl,
        vec![("algorithm", 5), ("reference", 4), ("input_mode", 2)],
    ));
    for m in 1..=3 {
        cases.push((plant, vec![("model", m)]));
        cases.push((
            plant,
            vec![("model", m), ("integration", 2), ("process_noise", 2)],
        ));
    }
    let (mut edits, mut accepted) = (0u64, 0u64);
    for (info, ints) in &cases {
        let mut m: Box<dyn Model> = (info.instantiate)();
        for (name, v) in ints {
            m.set_integer(vr(info, name), *v).unwrap();
        }
        m.exit_initialization(0.0).unwrap();
        let ts = 1e-3;
        for k in 0..20 {
            if info.model_name == "EhaPlant" {
                m.set_real(1, 30.0 * libm::sin(k as f64 * 0.3)).unwrap();
            } else {
                m.set_real(1, 1e-5 * k as f64).unwrap();
            }
            m.do_step(k as f64 * ts, ts).unwrap();
        }
        let t = 20.0 * ts;
        let mut bytes = Vec::new();
        m.serialize(&mut bytes).unwrap();
        let outputs: Vec<u32> = (info.variables)()
            .iter()
            .filter(|v| v.causality == Causality::Output)
            .map(|v| v.vr)
            .collect();
        let mut try_edit = |b: &[u8], what: &dyn Fn() -> String| {
            edits += 1;
            let r = catch_unwind(AssertUnwindSafe(|| {
                let mut fresh = (info.instantiate)();
                match fresh.deserialize(b) {
                    Err(msg) => {
                        assert!(msg.contains("not valid"), "unhelpful refusal: {msg}");
                        false
                    }
                    Ok(()) => {
                        for o in &outputs {
                            fresh.get_real(*o);
                        }
                        let mut stepped = true;
                        for j in 0..3 {
                            stepped &= fresh.do_step(t + j as f64 * ts, ts).is_ok();
                        }
                        let mut again = Vec::new();
                        fresh.serialize(&mut again).unwrap();
                        let mut copy = (info.instantiate)();
                        let restored = copy.deserialize(&again);
                        // A state that stepped on restores again; one whose
                        // step diverged (fmi2Discard) may hold non-finite
                        // internals and is then refused, never a panic.
                        if stepped {
                            restored.unwrap_or_else(|e| {
                                panic!("an accepted state that steps does not restore again: {e}")
                            });
                        }
                        true
                    }
                }
            }));
            match r {
                Ok(ok) => accepted += ok as u64,
                Err(e) => {
                    eprintln!("{} {ints:?}: {} panics", info.model_name, what());
                    resume_unwind(e)
                }
            }
        };
        for i in (0..bytes.len()).step_by(stride) {
            for &v in &BYTES {
                let mut b = bytes.clone();
                b[i] = v;
                try_edit(&b, &|| format!("byte {i} = {v:#04x}"));
            }
            if i + 8 <= bytes.len() {
                for &x in &REALS {
                    let mut b = bytes.clone();
                    b[i..i + 8].copy_from_slice(&x.to_le_bytes());
                    try_edit(&b, &|| format!("bytes {i}..{} = {x:e}", i + 8));
                }
            }
        }
    }
    eprintln!("edited model states: {edits} edits, {accepted} accepted as valid");
    assert!(edits > 10_000 / stride as u64 && accepted > 0 && accepted < edits);
}
