//! The C library gives the controller FMU's outputs bit for bit: the C
//! example (examples/replay.c, compiled here with the host's cc against
//! libeha_controller.a and include/eha_controller.h) replays the
//! measurements of the native default loop, for each algorithm at its
//! defaults, and its outputs must equal the loop's controller columns to
//! the last bit (the native loop equals the FMU loop bit for bit:
//! tests/python/test_cosim.py, tests/golden_traces.rs and tests/platform.rs).
//! The example also restores a saved state into a second controller and
//! requires the same second half; and bad parameters are refused with a
//! message naming them.

use eha::simulation::closed_loop::{run, Trace};
use eha::simulation::scenario::Scenario;
use std::path::{Path, PathBuf};
use std::process::Command;

const OUTPUTS: [&str; 11] = [
    "u", "xhat_pos", "xhat_vel", "xhat_acc", "ref_pos", "ref_vel", "ref_acc", "s", "k_pos",
    "k_vel", "k_acc",
];

/// target/<profile>/, where cargo puts libeha_controller.a.
fn target_dir() -> PathBuf {
    let exe = std::env::current_exe().unwrap();
    exe.parent().unwrap().parent().unwrap().to_path_buf()
}

fn example(work: &Path) -> PathBuf {
    let dir = PathBuf::from(env!("CARGO_MANIFEST_DIR"));
    // cargo test links the tests with the rlib: the static library is
    // built here, from the same sources, in the same profile
    let release = target_dir().ends_with("release");
    let mut cargo = Command::new(env!("CARGO"));
    cargo.args(["build", "--locked", "-p", "eha-capi", "--lib"]);
    if release {
        cargo.arg("--release");
    }
    let built = cargo.output().expect("cargo");
    assert!(
        built.status.success(),
        "{}",
        String::from_utf8_lossy(&built.stderr)
    );
    let lib = target_dir().join("libeha_controller.a");
    let exe = work.join("replay");
    let out = Command::new("cc")
        .args(["-std=c99", "-O2", "-Wall", "-Wextra", "-Werror", "-I"])
        .arg(dir.join("include"))
        .arg(dir.join("examples/replay.c"))
        .arg(&lib)
        .args(["-lm", "-lpthread", "-ldl", "-o"])
        .arg(&exe)
        .output()
        .expect("cc");
    assert!(
        out.status.success(),
        "the C example does not build:\n{}",
        String::from_utf8_lossy(&out.stderr)
    );
    exe
}

fn inputs(t: &Trace) -> Vec<u8> {
    let (p, v, a) = (t.column("z_pos"), t.column("z_vel"), t.column("x_acc"));
    let mut b = Vec::new();
    for k in 0..t.rows() {
        for x in [p[k], v[k], a[k]] {
            b.extend_from_slice(&x.to_le_bytes());
        }
    }
    b
}

#[test]
fn c_example_gives_the_loops_controller_outputs_bit_for_bit() {
    let work = target_dir().join("c-example");
    std::fs::create_dir_all(&work).unwrap();
    let exe = example(&work);
    for alg in 1..=7 {
        let mut s = Scenario::default();
        s.controller.algorithm = alg;
        let trace = run(&s, |_| {}).unwrap();
        let (zin, zout) = (
            work.join(format!("in{alg}.bin")),
            work.join(format!("out{alg}.bin")),
        );
        std::fs::write(&zin, inputs(&trace)).unwrap();
        let out = Command::new(&exe)
            .arg(&zin)
            .arg(&zout)
            .arg(format!("i:algorithm={alg}"))
            .output()
            .unwrap();
        assert!(
            out.status.success(),
            "algorithm {alg}: {}\n{}",
            out.status,
            String::from_utf8_lossy(&out.stderr)
        );
        let bytes = std::fs::read(&zout).unwrap();
        let got: Vec<f64> = bytes
            .chunks_exact(8)
            .map(|c| f64::from_le_bytes(c.try_into().unwrap()))
            .collect();
        assert_eq!(got.len(), trace.rows() * 12);
        for (j, name) in OUTPUTS.iter().enumerate() {
            let want = trace.column(name);
            for k in 0..trace.rows() {
                assert_eq!(
                    got[12 * k + j].to_bits(),
                    want[k].to_bits(),
                    "algorithm {alg}, sample {k}, {name}: C {} native {}",
                    got[12 * k + j],
                    want[k]
                );
            }
        }
        let fault = trace.column("fault");
        for k in 0..trace.rows() {
            assert_eq!(
                got[12 * k + 11],
                fault[k],
                "algorithm {alg}, sample {k}, fault"
            );
        }
    }
}

#[test]
fn bad_parameters_are_refused_naming_them() {
    let work = target_dir().join("c-example-errors");
    std::fs::create_dir_all(&work).unwrap();
    let exe = example(&work);
    let zin = work.join("in.bin");
    std::fs::write(&zin, [0u8; 24]).unwrap();
    for (arg, says) in [
        (
            "r:no_such_parameter=1",
            "unknown parameter 'no_such_parameter'",
        ),
        ("b:Ts=true", "Ts"),
        ("r:Ts=-1", "Ts"),
        ("i:algorithm=9", "algorithm"),
        ("r:Ts=nan", "Ts"),
    ] {
        let out = Command::new(&exe)
            .arg(&zin)
            .arg(work.join("out.bin"))
            .arg(arg)
            .output()
            .unwrap();
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(1), "{arg}: {err}");
        assert!(err.contains(says), "{arg}: {err}");
    }
}
