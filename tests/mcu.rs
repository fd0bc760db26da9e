//! The core on a microcontroller: every golden trace (tests/golden) run by
//! eha-core on a Cortex-M7, qemu-system-arm's MPS2 AN500 board, must give
//! the committed SHA-256 bit for bit; so must the default loop with each
//! algorithm at its defaults, against the native loop run here.
//!
//! Each golden scenario's loop is built here as the native runner builds it
//! (the controller's configuration, the plant from its validated spec),
//! serialised with postcard into the image of crates/eha-mcu, which builds
//! its controller from the configuration and steps the loop through
//! eha_core::closed_loop as the native runner does. The plant is built
//! here because the linear plant's exact ZOH needs nalgebra's matrix
//! exponential, which the no_std core does not have; the controller never
//! needs it.
//!
//! Instruction counts: under `-icount shift=0` qemu's virtual clock advances
//! 1 ns per instruction and the board's 25 MHz SysTick one tick per 40
//! instructions, so the image's SysTick ticks x 40 is the number of
//! instructions the controller's steps executed (to +-40 per step, averaged
//! over the run). `EHA_MCU_REPORT=FILE` writes them, with the image's
//! section sizes, as a section of FILE (docs/performance.md).
//!
//! Needs the rustup target thumbv7em-none-eabihf and qemu-system-arm
//! (scripts/system_deps.sh --tests installs both); without them the test
//! says what is missing and passes, unless CI=true (as tests/platform.rs).

mod golden;

use eha::simulation::closed_loop::run;
use eha::simulation::scenario::{MasterOrder, Scenario};
use eha_fmu::controller_filter::config::ControllerConfig;
use eha_fmu::models::plant::Plant;
use serde::Serialize;
use std::collections::BTreeMap;
use std::path::Path;
use std::process::Command;

/// One golden scenario's loop; the same fields, in the same order, as the
/// `Case` crates/eha-mcu/src/main.rs reads.
#[derive(Serialize)]
struct Case {
    name: String,
    controller: ControllerConfig,
    plant: Plant,
    ts: f64,
    master: MasterOrder,
    samples: u32,
}

/// The section of docs/performance.md this test writes (EHA_MCU_REPORT).
const MCU_START: &str = "<!-- mcu:start -->";
const MCU_END: &str = "<!-- mcu:end -->";

/// The instructions per SysTick tick (module notes).
const INSTRUCTIONS_PER_TICK: u64 = 40;

fn missing_tools() -> Option<String> {
    let targets = Command::new("rustup")
        .args(["target", "list", "--installed"])
        .output()
        .map(|o| String::from_utf8_lossy(&o.stdout).into_owned())
        .unwrap_or_default();
    if !targets.lines().any(|l| l == "thumbv7em-none-eabihf") {
        return Some(
            "no rustup target thumbv7em-none-eabihf (rustup target add thumbv7em-none-eabihf)"
                .into(),
        );
    }
    if Command::new("qemu-system-arm")
        .arg("--version")
        .output()
        .is_err()
    {
        return Some("no qemu-system-arm (Debian: apt-get install qemu-system-arm)".into());
    }
    None
}

/// One line of the image's output for a case.
#[derive(Debug)]
struct Run {
    rows: usize,
    sha256: String,
    ticks: u64,
    worst: u64,
    twin: String,
    heap: usize,
    allocations: u64,
}

/// The value after `key` on the image's line that starts with `first`.
fn field(stdout: &str, first: &str, key: &str) -> u64 {
    let line = stdout
        .lines()
        .find(|l| l.starts_with(first))
        .unwrap_or_else(|| panic!("no '{first}' line:\n{stdout}"));
    let w: Vec<&str> = line.split_whitespace().collect();
    let i = w
        .iter()
        .position(|x| *x == key)
        .unwrap_or_else(|| panic!("{line}"));
    w[i + 1].parse().unwrap_or_else(|e| panic!("{line}: {e}"))
}

/// Section sizes of the image (readelf -SW): name -> bytes.
fn sections(image: &Path) -> BTreeMap<String, u64> {
    let out = Command::new("readelf")
        .arg("-SW")
        .arg(image)
        .output()
        .unwrap();
    let text = String::from_utf8_lossy(&out.stdout);
    let mut m = BTreeMap::new();
    for l in text.lines() {
        let Some(rest) = l.trim_start().strip_prefix('[') else {
            continue;
        };
        let Some((_, rest)) = rest.split_once(']') else {
            continue;
        };
        let w: Vec<&str> = rest.split_whitespace().collect();
        // name type address offset size ...
        if w.len() > 4 && w[0].starts_with('.') {
            if let Ok(size) = u64::from_str_radix(w[4], 16) {
                m.insert(w[0].to_string(), size);
            }
        }
    }
    m
}

fn parse(stdout: &str) -> BTreeMap<String, Run> {
    let mut out = BTreeMap::new();
    for line in stdout.lines() {
        let w: Vec<&str> = line.split_whitespace().collect();
        if w.first() != Some(&"case") || w.get(2) != Some(&"rows") {
            continue;
        }
        let num = |i: usize| {
            w[i].parse::<u64>()
                .unwrap_or_else(|e| panic!("{line}: {e}"))
        };
        out.insert(
            w[1].to_string(),
            Run {
                rows: num(3) as usize,
                sha256: w[5].to_string(),
                ticks: num(7),
                worst: num(9),
                twin: w[11].to_string(),
                heap: num(13) as usize,
                allocations: num(15),
            },
        );
    }
    out
}

#[test]
fn golden_traces_bit_for_bit_on_a_cortex_m7() {
    if let Some(why) = missing_tools() {
        assert!(
            std::env::var_os("CI").is_none(),
            "CI must run this test: {why}"
        );
        eprintln!("skipped: {why}");
        return;
    }
    let root = golden::root();
    let work = root.join("target/mcu");
    std::fs::create_dir_all(&work).unwrap();
    let goldens: BTreeMap<String, golden::Golden> = golden::read()
        .into_iter()
        .map(|g| (g.scenario.clone(), g))
        .collect();
    let mut cases = Vec::new();
    let mut algorithm = BTreeMap::new();
    for p in golden::golden_scenarios() {
        let key = golden::key(&p);
        let s = Scenario::load(&p).unwrap_or_else(|e| panic!("{key}: {e}"));
        assert!(
            s.external_reference.is_none(),
            "{key}: an external reference is a file: give the image its samples first"
        );
        let plant = Plant::new(s.plant.build().unwrap_or_else(|e| panic!("{key}: {e}")));
        algorithm.insert(key.clone(), s.controller.algorithm);
        cases.push(Case {
            name: key,
            controller: s.controller.clone(),
            plant,
            ts: s.controller.ts,
            master: s.master,
            samples: u32::try_from(s.samples()).unwrap(),
        });
    }
    // Every algorithm at its defaults on the default loop (SSMCF's loop:
    // the physical plant with stiction, 8 s): timed, and checked bit for
    // bit against the native loop run here.
    let mut expected: BTreeMap<String, (usize, String)> = goldens
        .values()
        .map(|g| (g.scenario.clone(), (g.rows, g.sha256.clone())))
        .collect();
    for alg in 1..=7 {
        let mut s = Scenario::default();
        s.controller.algorithm = alg;
        let name = format!("default+algorithm={alg}");
        let trace = run(&s, |_| {}).unwrap_or_else(|e| panic!("{name}: {e:?}"));
        let bytes = golden::trace_bytes(&trace);
        expected.insert(name.clone(), (trace.rows(), golden::sha256_hex(&bytes)));
        algorithm.insert(name.clone(), alg);
        cases.push(Case {
            name,
            controller: s.controller.clone(),
            plant: Plant::new(s.plant.build().unwrap()),
            ts: s.controller.ts,
            master: s.master,
            samples: u32::try_from(s.samples()).unwrap(),
        });
    }
    let bin = work.join("cases.bin");
    std::fs::write(&bin, postcard::to_allocvec(&cases).unwrap()).unwrap();

    let krate = root.join("crates/eha-mcu");
    let build = Command::new(env!("CARGO"))
        .current_dir(&krate)
        .args(["build", "--release", "--locked"])
        .env("EHA_MCU_CASES", &bin)
        .env("CARGO_TARGET_DIR", work.join("build"))
        .env_remove("RUSTFLAGS")
        .env_remove("CARGO_ENCODED_RUSTFLAGS")
        .env_remove("CARGO_BUILD_TARGET")
        .output()
        .unwrap();
    assert!(
        build.status.success(),
        "crates/eha-mcu does not build:\n{}",
        String::from_utf8_lossy(&build.stderr)
    );
    let image = work.join("build/thumbv7em-none-eabihf/release/eha-mcu");
    let out = Command::new("timeout")
        .arg("900")
        .args([
            "qemu-system-arm",
            "-cpu",
            "cortex-m7",
            "-machine",
            "mps2-an500",
        ])
        .args(["-nographic", "-monitor", "none", "-serial", "none"])
        .args(["-semihosting-config", "enable=on,target=native"])
        .args(["-icount", "shift=0", "-kernel"])
        .arg(&image)
        .output()
        .unwrap();
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(
        out.status.success(),
        "the image failed ({}):\n{stdout}\n{}",
        out.status,
        String::from_utf8_lossy(&out.stderr)
    );
    let runs = parse(&stdout);
    // the counts' scale: 4,000 nops are 100 ticks of the 25 MHz SysTick
    let calibration = field(&stdout, "calibration", "ticks");
    assert_eq!(
        calibration * INSTRUCTIONS_PER_TICK,
        4000,
        "SysTick is not 40 instructions per tick under -icount shift=0:\n{stdout}"
    );
    let stack = field(&stdout, "stack", "stack");
    let sec = sections(&image);
    let size = |n: &str| sec.get(n).copied().unwrap_or(0);
    let cases_bytes = std::fs::metadata(&bin).unwrap().len();
    const HEAP_ARRAY: u64 = 1 << 20; // crates/eha-mcu: HEAP_SIZE, in .bss
    let footprint = format!(
        "Image (every algorithm, both plant models' code, sha2, postcard, formatting): .text {} B, .rodata {} B without the {} B of cases, .data {} B, .bss {} B without the {} B heap array; stack high-water mark {} B over every run; SysTick calibration {} ticks for 4,000 nops.\n\n",
        size(".text"),
        size(".rodata").saturating_sub(cases_bytes),
        cases_bytes,
        size(".data"),
        size(".bss").saturating_sub(HEAP_ARRAY),
        HEAP_ARRAY,
        stack,
        calibration
    );
    let mut failures = Vec::new();
    let mut table = String::from(
        "| scenario | algorithm | samples | instructions per controller step (mean) | worst step | heap one controller keeps |\n|---|---|---|---|---|---|\n",
    );
    for c in &cases {
        let (rows, sha256) = &expected[&c.name];
        let Some(r) = runs.get(&c.name) else {
            failures.push(format!("{}: no result from the image", c.name));
            continue;
        };
        if r.rows != *rows || r.sha256 != *sha256 {
            failures.push(format!(
                "{}: {} rows, sha256 {} on the Cortex-M7; expected {rows} rows, {sha256}",
                c.name, r.rows, r.sha256
            ));
        }
        if r.allocations != 0 {
            failures.push(format!(
                "{}: the steps allocated {} times on the heap",
                c.name, r.allocations
            ));
        }
        if r.twin != "equal" {
            failures.push(format!(
                "{}: the timed twin's outputs differ from the loop's",
                c.name
            ));
        }
        table.push_str(&format!(
            "| {} | {} | {} | {} | {} | {} B |\n",
            c.name,
            algorithm[&c.name],
            r.rows,
            r.ticks * INSTRUCTIONS_PER_TICK / r.rows.max(1) as u64,
            r.worst * INSTRUCTIONS_PER_TICK,
            r.heap
        ));
    }
    let ssmcf = runs
        .get("default+algorithm=2")
        .map(|r| r.ticks * INSTRUCTIONS_PER_TICK / r.rows.max(1) as u64)
        .unwrap_or(0);
    let share = |cpi: u64| 100.0 * (ssmcf * cpi) as f64 / 216_000.0;
    let report = format!(
        "{MCU_START}\n## The core on a Cortex-M7 (tests/mcu.rs)\n\n\
         `EHA_MCU_REPORT=docs/performance.md cargo test --release --test mcu` (scripts/bench.sh runs it): \
         crates/eha-mcu, the no_std core (crates/eha-core) for thumbv7em-none-eabihf, on qemu-system-arm's \
         MPS2 AN500 board (Cortex-M7 with its double-precision FPU), runs every golden scenario's loop and the \
         default loop with each algorithm at its defaults; every trace equals the native loop's bit for bit \
         (the golden SHA-256), and the steps allocate nothing. The controller's steps are counted in \
         instructions: qemu under `-icount shift=0` advances its clock 1 ns per instruction, the board's \
         25 MHz SysTick one tick per 40 (calibrated in the same run). Instructions are not cycles: a \
         Cortex-M7 issues up to two per cycle, and its double-precision divide and square root take tens \
         of cycles; no cycle-accurate model was run.\n\n{footprint}{table}\n\
         SSMCF (algorithm 2, the default loop): {ssmcf} instructions per step. Goal: within 5 % of a 1 ms \
         sample on a 216 MHz Cortex-M7 (10,800 cycles): {:.1} % at 1 cycle per instruction, {:.1} % at 3; \
         {}.\n{MCU_END}\n",
        share(1),
        share(3),
        if share(3) <= 5.0 {
            "met unless the M7 needs more than 3 cycles per instruction on this code (an estimate)"
        } else {
            "not shown: the estimate at 3 cycles per instruction exceeds it"
        }
    );
    eprintln!("{report}");
    if let Some(f) = std::env::var_os("EHA_MCU_REPORT") {
        let f = Path::new(&f);
        let doc = std::fs::read_to_string(f).unwrap_or_default();
        let doc = match (doc.find(MCU_START), doc.find(MCU_END)) {
            (Some(a), Some(b)) => format!("{}{report}{}", &doc[..a], &doc[b + MCU_END.len() + 1..]),
            _ => format!("{doc}\n{report}"),
        };
        std::fs::write(f, doc).unwrap();
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
    assert_eq!(runs.len(), cases.len(), "{stdout}");
}
