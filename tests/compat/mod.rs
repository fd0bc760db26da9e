//! Compatibility records for docs/compatibility.md (eha-report compatibility):
//! a test that exercises an importer x FMU x FMI version x platform wraps its
//! body in [`record`], which appends one JSON line with the outcome to
//! `target/compat/<test>.jsonl` (a failing body is recorded as "fail" and its
//! panic is then resumed, so the test still fails).
//!
//! Use from an integration test with `mod compat;`.

#![allow(dead_code)]

use std::io::Write;
use std::panic::{catch_unwind, resume_unwind, UnwindSafe};
use std::path::PathBuf;

/// One cell of the table; `check` says what the test verified.
pub struct Cell<'a> {
    pub importer: &'a str,
    pub importer_version: &'a str,
    pub fmu: &'a str,
    pub fmi_version: &'a str,
    pub platform: &'a str,
    pub check: &'a str,
}

/// The version of `package` in the workspace's Cargo.lock (the version of a
/// Rust importer the tests linked), or "unknown".
pub fn locked_version(package: &str) -> String {
    let lock = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("Cargo.lock");
    let text = std::fs::read_to_string(lock).unwrap_or_default();
    let mut lines = text.lines();
    while let Some(line) = lines.next() {
        if line.trim() == format!("name = \"{package}\"") {
            if let Some(v) = lines
                .next()
                .and_then(|l| l.trim().strip_prefix("version = "))
            {
                return v.trim_matches('"').to_string();
            }
        }
    }
    "unknown".into()
}

/// The FMI 2.0 binary folder of this build's platform.
pub fn fmi2_platform() -> &'static str {
    match (std::env::consts::OS, std::env::consts::ARCH) {
        ("linux", "x86_64") => "linux64",
        ("linux", "x86") => "linux32",
        ("windows", "x86_64") => "win64",
        ("macos", _) => "darwin64",
        (_, _) => "unknown",
    }
}

fn escape(s: &str) -> String {
    let mut out = String::with_capacity(s.len() + 2);
    out.push('"');
    for c in s.chars() {
        match c {
            '"' => out.push_str("\\\""),
            '\\' => out.push_str("\\\\"),
            c if (c as u32) < 0x20 => out.push_str(&format!("\\u{:04x}", c as u32)),
            c => out.push(c),
        }
    }
    out.push('"');
    out
}

/// Append the outcome of one check to target/compat/<test>.jsonl.
pub fn write(test: &str, cell: &Cell, outcome: &str, detail: &str) {
    let dir = PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("target")
        .join("compat");
    let line = format!(
        "{{\"importer\": {}, \"importer_version\": {}, \"fmu\": {}, \"fmi_version\": {}, \"platform\": {}, \"check\": {}, \"outcome\": {}, \"detail\": {}}}\n",
        escape(cell.importer),
        escape(cell.importer_version),
        escape(cell.fmu),
        escape(cell.fmi_version),
        escape(cell.platform),
        escape(cell.check),
        escape(outcome),
        escape(detail)
    );
    let res = std::fs::create_dir_all(&dir).and_then(|_| {
        std::fs::OpenOptions::new()
            .create(true)
            .append(true)
            .open(dir.join(format!("{test}.jsonl")))
            .and_then(|mut f| f.write_all(line.as_bytes()))
    });
    if let Err(e) = res {
        eprintln!("compat record {test}: {e}");
    }
}

/// Run `body`, record "pass" or "fail" (with the panic message), and fail
/// the test if the body did.
pub fn record(test: &str, cell: &Cell, body: impl FnOnce() + UnwindSafe) {
    match catch_unwind(body) {
        Ok(()) => write(test, cell, "pass", ""),
        Err(e) => {
            let msg = e
                .downcast_ref::<String>()
                .cloned()
                .or_else(|| e.downcast_ref::<&str>().map(|s| s.to_string()))
                .unwrap_or_else(|| "panicked".into());
            let first: String = msg.lines().next().unwrap_or("").chars().take(300).collect();
            write(test, cell, "fail", &first);
            resume_unwind(e)
        }
    }
}
