//! The `eha` command line (src/bin/eha.rs) as its users meet it: the built
//! binary's help lists every subcommand and every option (scripts/ and
//! tests/python/ call these names), usage errors exit 2 naming the
//! offending option, and two cheap subcommands print what the Python
//! cross-checks parse.

use std::process::{Command, Output};

fn eha(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_eha"))
        .args(args)
        .output()
        .expect("run eha")
}

fn text(b: &[u8]) -> String {
    String::from_utf8_lossy(b).into_owned()
}

/// Every subcommand with the options scripts and users pass to it; a
/// renamed or dropped option breaks a caller, so it fails here first.
const SUBCOMMANDS: &[(&str, &[&str])] = &[
    ("run", &["--out", "--set"]),
    ("params", &[]),
    (
        "campaign",
        &["--check", "--describe", "--engine", "--fmu-dir"],
    ),
    ("cosim", &["--master", "--out", "--step", "--fmu-dir"]),
    ("surface", &[]),
    ("ekf-check", &[]),
    ("kf-check", &[]),
    (
        "identify",
        &[
            "--out",
            "--name",
            "--filter-hz",
            "--holdout",
            "--u-max",
            "--max-condition",
            "--window",
            "--min-reversals",
            "--free-run",
        ],
    ),
    (
        "design",
        &[
            "--out",
            "--ts",
            "--u-max",
            "--bandwidth-hz",
            "--damping",
            "--q",
            "--uncertainty",
            "--eps-fraction",
            "--mu",
            "--reference",
            "--ref-amplitude",
            "--ref-period",
        ],
    ),
    ("excitation", &["--reference", "--log"]),
];

#[test]
fn help_lists_every_subcommand() {
    let o = eha(&["--help"]);
    assert!(o.status.success(), "{o:?}");
    let help = text(&o.stdout);
    assert!(help.contains("Usage: eha"), "{help}");
    for (cmd, _) in SUBCOMMANDS {
        assert!(
            help.lines()
                .any(|l| l.split_whitespace().next() == Some(*cmd)),
            "`eha --help` does not list {cmd}:\n{help}"
        );
    }
}

#[test]
fn each_subcommand_help_lists_its_options() {
    for (cmd, options) in SUBCOMMANDS {
        let o = eha(&[cmd, "--help"]);
        assert!(o.status.success(), "eha {cmd} --help: {o:?}");
        let help = text(&o.stdout);
        assert!(help.contains(&format!("Usage: eha {cmd}")), "{help}");
        for opt in *options {
            // As a whole word: `--out` must not pass on `--out-dir`.
            let listed = help
                .split(|c: char| c.is_whitespace() || c == ',')
                .any(|w| w == *opt);
            assert!(listed, "`eha {cmd} --help` does not list {opt}:\n{help}");
        }
    }
}

#[test]
fn version_prints_the_package_version() {
    let o = eha(&["--version"]);
    assert!(o.status.success(), "{o:?}");
    assert_eq!(
        text(&o.stdout).trim(),
        format!("eha {}", env!("CARGO_PKG_VERSION"))
    );
}

#[test]
fn unknown_option_exits_2_naming_it() {
    for (cmd, _) in SUBCOMMANDS {
        let o = eha(&[cmd, "--no-such-option"]);
        assert_eq!(o.status.code(), Some(2), "eha {cmd}: {o:?}");
        let err = text(&o.stderr);
        assert!(err.contains("--no-such-option"), "eha {cmd}: {err}");
    }
}

#[test]
fn usage_errors_exit_2() {
    // No subcommand, a missing value, a value that is not a number.
    for args in [
        &[][..],
        &["run", "--out"],
        &["surface", "0.001", "x", "1", "1"],
        &["surface", "0.001", "1", "1"],
    ] {
        let o = eha(args);
        assert_eq!(o.status.code(), Some(2), "eha {args:?}: {o:?}");
    }
    let o = eha(&["identify", "log.csv", "--filter-hz", "abc"]);
    assert_eq!(o.status.code(), Some(2), "{o:?}");
    assert!(text(&o.stderr).contains("--filter-hz"), "{o:?}");
}

#[test]
fn design_bandwidth_and_weights_conflict() {
    // Explicit weights replace the bandwidth design: asking for both is
    // refused before the report is read.
    let o = eha(&["design", "r.toml", "--bandwidth-hz", "10", "--q", "1,2,3"]);
    assert_eq!(o.status.code(), Some(2), "{o:?}");
    let err = text(&o.stderr);
    assert!(
        err.contains("--bandwidth-hz") && err.contains("--q"),
        "{err}"
    );
}

#[test]
fn surface_prints_c() {
    let o = eha(&["surface", "0.001", "1", "1", "1"]);
    assert!(o.status.success(), "{o:?}");
    let out = text(&o.stdout);
    let c = out.lines().find(|l| l.starts_with("c ")).expect("a c line");
    assert_eq!(c.split_whitespace().count(), 4, "{out}");
    assert!(out.lines().any(|l| l.starts_with("p ")), "{out}");
}

#[test]
fn params_lists_input_delay() {
    let o = eha(&["params"]);
    assert!(o.status.success(), "{o:?}");
    let out = text(&o.stdout);
    assert!(
        out.lines()
            .any(|l| l.split_whitespace().next() == Some("input_delay")),
        "{out}"
    );
}
