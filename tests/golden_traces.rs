//! The native closed loop reproduces the committed golden traces bit for
//! bit (tests/golden/traces.toml), one scenario per family of scenarios/
//! plus tests/golden/scenarios/. The same traces are the reference of every
//! platform's FMU binaries in tests/platform.rs.
//!
//! After a deliberate change of the numbers (defaults, timing, algorithms):
//!   GOLDEN_WRITE=1 cargo test --release --test golden_traces
mod golden;

use golden::*;

#[test]
fn native_loop_reproduces_the_golden_traces() {
    let scenarios = golden_scenarios();
    let traces: Vec<Golden> = scenarios
        .iter()
        .map(|p| Golden::of(&key(p), &native_trace(p)))
        .collect();
    if std::env::var_os("GOLDEN_WRITE").is_some() {
        std::fs::write(golden_file(), write(&traces)).unwrap();
        eprintln!(
            "wrote {} ({} traces)",
            golden_file().display(),
            traces.len()
        );
        return;
    }
    let expected = read();
    let hint = "if the change of the numbers is deliberate, regenerate: \
                GOLDEN_WRITE=1 cargo test --release --test golden_traces";
    let names = |v: &[Golden]| v.iter().map(|g| g.scenario.clone()).collect::<Vec<_>>();
    assert_eq!(
        names(&expected),
        names(&traces),
        "the golden file covers other scenarios than one per family of scenarios/ \
         plus tests/golden/scenarios/; {hint}"
    );
    let mut failures = Vec::new();
    for (want, got) in expected.iter().zip(&traces) {
        if want != got {
            failures.push(format!(
                "{}: {} rows, sha256 {} (golden: {} rows, {})",
                got.scenario, got.rows, got.sha256, want.rows, want.sha256
            ));
        }
    }
    assert!(failures.is_empty(), "{}\n{hint}", failures.join("\n"));
}

/// The golden file is well formed and its samples are the values the hash
/// covers (a hand check of the format: a trace of two known rows).
#[test]
fn golden_entry_of_a_known_trace() {
    let mut trace = Vec::new();
    for k in 0..4 {
        for c in 0..TRACE_COLUMNS {
            trace.extend_from_slice(&((k * 100 + c) as f64).to_le_bytes());
        }
    }
    let g = Golden::of("x", &trace);
    assert_eq!(g.rows, 4);
    // rows 1, 2, 3; u is column 1, x_pos 2, z_pos 5, xhat_vel 8
    assert_eq!(g.samples[0], (1, "u".to_string(), 101.0));
    assert_eq!(g.samples[3], (1, "xhat_vel".to_string(), 108.0));
    assert_eq!(g.samples[8], (3, "u".to_string(), 301.0));
    assert_eq!(g.samples[10], (3, "z_pos".to_string(), 305.0));
    assert_eq!(g.sha256, sha256_hex(&trace));
    assert_eq!(g.sha256.len(), 64);
    assert!(g.mismatch(&trace).is_none());
    let mut other = trace.clone();
    other[8 * (3 * TRACE_COLUMNS + 2)] ^= 1; // last bit of row 3 x_pos
    let m = g.mismatch(&other).expect("one flipped bit must be seen");
    assert!(m.contains("row 3 x_pos"), "{m}");
}
