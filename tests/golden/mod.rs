//! Golden closed-loop traces, shared by tests/golden.rs (the native loop)
//! and tests/platform.rs (each platform's FMU binaries under a C master).
//!
//! A trace is the 17 columns time, u, x_pos, x_vel, x_acc, z_pos, z_vel,
//! xhat_*, ref_*, s, k_* of every sample, as little-endian IEEE doubles,
//! row after row: the bytes the C master (tests/platform/master.c) writes
//! and those of the native loop's first 17 trace columns. Its SHA-256 and a
//! few samples per scenario are committed in tests/golden/traces.toml;
//! `GOLDEN_WRITE=1 cargo test --release --test golden_traces` regenerates it.
#![allow(dead_code)]

use eha::simulation::closed_loop::{run, Trace, COLUMNS};
use eha::simulation::scenario::Scenario;
use sha2::{Digest, Sha256};
use std::path::{Path, PathBuf};

/// Columns of the golden trace (the FMU outputs; the native loop's
/// `u_applied` and `sample` have no FMU output).
pub const TRACE_COLUMNS: usize = 17;
/// Columns whose value is quoted in the golden file's samples.
pub const SAMPLE_COLUMNS: [&str; 4] = ["u", "x_pos", "z_pos", "xhat_vel"];

pub fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

pub fn golden_file() -> PathBuf {
    root().join("tests/golden/traces.toml")
}

/// The scenarios with a golden trace: the first scenario file (by name) of
/// each family of scenarios/ (the name up to its first `_`), and the extra
/// scenarios of tests/golden/scenarios/ that reach the code paths no
/// family does (physical plant, Gaussian noise, sine reference, ...).
pub fn golden_scenarios() -> Vec<PathBuf> {
    let mut out = Vec::new();
    let mut families = Vec::new();
    for p in sorted_toml(&root().join("scenarios")) {
        let fam = family(&p);
        if !families.contains(&fam) {
            families.push(fam);
            out.push(p);
        }
    }
    out.extend(sorted_toml(&root().join("tests/golden/scenarios")));
    out
}

pub fn family(p: &Path) -> String {
    let stem = p.file_stem().unwrap().to_string_lossy().to_string();
    stem.split('_').next().unwrap().to_string()
}

fn sorted_toml(dir: &Path) -> Vec<PathBuf> {
    let mut v: Vec<PathBuf> = std::fs::read_dir(dir)
        .unwrap_or_else(|e| panic!("{}: {e}", dir.display()))
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|x| x == "toml"))
        .collect();
    v.sort();
    v
}

/// Path relative to the crate root, with `/` separators (the golden file's key).
pub fn key(p: &Path) -> String {
    p.strip_prefix(root())
        .unwrap_or(p)
        .components()
        .map(|c| c.as_os_str().to_string_lossy().to_string())
        .collect::<Vec<_>>()
        .join("/")
}

/// The native loop's trace of a scenario, as golden-trace bytes.
pub fn native_trace(p: &Path) -> Vec<u8> {
    let s = Scenario::load(p).unwrap_or_else(|e| panic!("{}: {e}", p.display()));
    let trace = run(&s, |_| {}).unwrap_or_else(|e| panic!("{}: {e:?}", p.display()));
    trace_bytes(&trace)
}

/// A trace's golden-trace bytes: its first TRACE_COLUMNS columns.
pub fn trace_bytes(trace: &Trace) -> Vec<u8> {
    let mut out = Vec::with_capacity(trace.rows() * TRACE_COLUMNS * 8);
    for k in 0..trace.rows() {
        for x in &trace.row(k)[..TRACE_COLUMNS] {
            out.extend_from_slice(&x.to_le_bytes());
        }
    }
    assert_eq!(COLUMNS[TRACE_COLUMNS - 1], "k_acc");
    out
}

pub fn sha256_hex(bytes: &[u8]) -> String {
    Sha256::digest(bytes)
        .iter()
        .map(|b| format!("{b:02x}"))
        .collect()
}

pub fn value(trace: &[u8], row: usize, column: &str) -> f64 {
    let c = COLUMNS.iter().position(|n| *n == column).unwrap();
    let i = (row * TRACE_COLUMNS + c) * 8;
    f64::from_le_bytes(trace[i..i + 8].try_into().unwrap())
}

/// The rows quoted as samples: a quarter, half and all of the way through.
pub fn sample_rows(rows: usize) -> [usize; 3] {
    [rows / 4, rows / 2, rows - 1]
}

/// One scenario's entry of the golden file.
#[derive(Debug, Clone, PartialEq)]
pub struct Golden {
    pub scenario: String,
    pub rows: usize,
    pub sha256: String,
    /// (row, column, value)
    pub samples: Vec<(usize, String, f64)>,
}

impl Golden {
    pub fn of(scenario: &str, trace: &[u8]) -> Golden {
        let rows = trace.len() / (8 * TRACE_COLUMNS);
        let mut samples = Vec::new();
        for r in sample_rows(rows) {
            for c in SAMPLE_COLUMNS {
                samples.push((r, c.to_string(), value(trace, r, c)));
            }
        }
        Golden {
            scenario: scenario.to_string(),
            rows,
            sha256: sha256_hex(trace),
            samples,
        }
    }

    /// What differs between this (expected) and a trace, or None.
    pub fn mismatch(&self, trace: &[u8]) -> Option<String> {
        let got = Golden::of(&self.scenario, trace);
        if got == *self {
            return None;
        }
        let mut msg = format!(
            "{}: {} rows, sha256 {} (golden: {} rows, sha256 {})",
            self.scenario, got.rows, got.sha256, self.rows, self.sha256
        );
        for ((r, c, want), (_, _, have)) in self.samples.iter().zip(&got.samples) {
            if want.to_bits() != have.to_bits() {
                msg += &format!("\n  row {r} {c}: {have:?} (golden {want:?})");
            }
        }
        Some(msg)
    }
}

pub const HEADER: &str = "\
# Golden closed-loop traces: SHA-256 of the 17-column trace (time, u, x_*,
# z_*, xhat_*, ref_*, s, k_*; little-endian doubles, row after row) of each
# scenario at h = Ts, and a few of its values. The native loop (tests/golden_traces.rs)
# and every platform's FMU binaries under the C master (tests/platform.rs)
# must reproduce them bit for bit.
# Generated: GOLDEN_WRITE=1 cargo test --release --test golden_traces (do not edit).
";

pub fn write(entries: &[Golden]) -> String {
    let mut s = HEADER.to_string();
    for g in entries {
        s += &format!(
            "\n[[trace]]\nscenario = \"{}\"\nrows = {}\nsha256 = \"{}\"\nsamples = [\n",
            g.scenario, g.rows, g.sha256
        );
        for (r, c, v) in &g.samples {
            s += &format!("    {{ row = {r}, column = \"{c}\", value = {v:?} }},\n");
        }
        s += "]\n";
    }
    s
}

pub fn read() -> Vec<Golden> {
    let path = golden_file();
    let text = std::fs::read_to_string(&path).unwrap_or_else(|e| {
        panic!(
            "{}: {e} (generate it: GOLDEN_WRITE=1 cargo test --release --test golden_traces)",
            path.display()
        )
    });
    let table: toml::Table = text
        .parse()
        .unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    let bad = |what: &str| -> ! { panic!("{}: {what}", path.display()) };
    let Some(toml::Value::Array(traces)) = table.get("trace") else {
        bad("no [[trace]] entries")
    };
    traces
        .iter()
        .map(|t| {
            let str_of = |k: &str| {
                t.get(k)
                    .and_then(|v| v.as_str())
                    .unwrap_or_else(|| bad(&format!("a trace without {k}")))
                    .to_string()
            };
            let samples = t
                .get("samples")
                .and_then(|v| v.as_array())
                .unwrap_or_else(|| bad("a trace without samples"))
                .iter()
                .map(|s| {
                    (
                        s.get("row")
                            .and_then(|v| v.as_integer())
                            .unwrap_or_else(|| bad("sample row")) as usize,
                        s.get("column")
                            .and_then(|v| v.as_str())
                            .unwrap_or_else(|| bad("sample column"))
                            .to_string(),
                        s.get("value")
                            .and_then(|v| v.as_float())
                            .unwrap_or_else(|| bad("sample value")),
                    )
                })
                .collect();
            Golden {
                scenario: str_of("scenario"),
                rows: t
                    .get("rows")
                    .and_then(|v| v.as_integer())
                    .unwrap_or_else(|| bad("rows")) as usize,
                sha256: str_of("sha256"),
                samples,
            }
        })
        .collect()
}
