//! Sample timing under masters that add up their time (SPEC 5
//! communication semantics, crates/eha-core/src/sample_grid.rs).
//!
//! Each master drives the FMU adapters (EhaController, EhaPlant) through
//! 10^6 communication steps of h = Ts, Ts / 2 or 3 Ts, with its clock
//! computed as k h (exact), t += h (accumulating), or t += h rounded one
//! ulp up or down at every step (drifting both ways, the worst a master
//! that rounds the same way each step can do), and a last step to the
//! stop time that absorbs the drift (shortened or lengthened by rounding).
//! After every step the adapter's outputs must equal, bit for bit, those
//! of the core run in lockstep with the number of samples the step should
//! have executed, computed in integers: every sample executes exactly once
//! and in order, and the plant reaches the sample of its last step.

use eha_fmu::controller_filter::config::ControllerConfig;
use eha_fmu::controller_filter::{ControllerFilter, ControllerInputs};
use eha_fmu::fmi::{Model, ModelInfo, Variable};
use eha_fmu::models::plant::Plant;
use eha_fmu::models::plant_config::PlantConfig;
use eha_fmu::models::State;
use std::io::Write;

/// 10^6 steps per master in an optimised build; a tenth of that in a debug
/// build (`cargo test` without --release), still far past the drift that
/// broke the earlier 1e-9 Ts membership test (t += h drifts by 1e-12 s
/// within 8000 steps).
const STEPS: u64 = if cfg!(debug_assertions) {
    100_000
} else {
    1_000_000
};

#[derive(Clone, Copy, Debug)]
enum Clock {
    Exact,
    Accumulating,
    UlpUp,
    UlpDown,
}

impl Clock {
    /// The communication point after `t`, for step `k` (0-based) of h.
    fn next(self, start: f64, t: f64, h: f64, k: u64) -> f64 {
        match self {
            Clock::Exact => start + (k + 1) as f64 * h,
            Clock::Accumulating => t + h,
            Clock::UlpUp => (t + h).next_up(),
            Clock::UlpDown => (t + h).next_down(),
        }
    }
}

const CLOCKS: [Clock; 4] = [
    Clock::Exact,
    Clock::Accumulating,
    Clock::UlpUp,
    Clock::UlpDown,
];

/// h = Ts * num / den.
const RATIOS: [(u64, u64); 3] = [(1, 1), (1, 2), (3, 1)];

fn vr(info: &ModelInfo, name: &str) -> u32 {
    (info.variables)()
        .iter()
        .find(|v: &&Variable| v.name == name)
        .unwrap_or_else(|| panic!("{}: no variable {name}", info.model_name))
        .vr
}

fn record(fmu: &str, check: &str, outcome: &str, detail: &str) {
    // The FMI 2.0 binary folder of this host, as the other records name it.
    let platform = match (std::env::consts::ARCH, std::env::consts::OS) {
        ("x86_64", "linux") => "linux64".to_string(),
        ("x86_64", "windows") => "win64".to_string(),
        ("x86_64", "macos") => "darwin64".to_string(),
        (arch, os) => format!("{arch}-{os}"),
    };
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("target/compat");
    let _ = std::fs::create_dir_all(&dir);
    if let Ok(mut f) = std::fs::OpenOptions::new()
        .create(true)
        .append(true)
        .open(dir.join("sample_timing.jsonl"))
    {
        let _ = writeln!(
            f,
            "{{\"importer\": \"native adapter master\", \"importer_version\": \"{}\", \"fmu\": \"{fmu}\", \"fmi_version\": \"2.0\", \"platform\": \"{platform}\", \"check\": \"{check}\", \"outcome\": \"{outcome}\", \"detail\": \"{detail}\"}}",
            env!("CARGO_PKG_VERSION"),
        );
    }
}

/// Run `f` for every clock and ratio; record the outcome.
fn for_every_master(fmu: &str, check: &str, f: impl Fn(Clock, u64, u64, f64)) {
    let r = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
        for clock in CLOCKS {
            for (num, den) in RATIOS {
                // A non-zero start time for one ratio: the grid is start + n Ts.
                let start = if num == 3 { 0.5 } else { 0.0 };
                f(clock, num, den, start);
            }
        }
    }));
    let detail = format!("{STEPS} steps x 4 clocks x h = Ts, Ts/2, 3 Ts");
    match r {
        Ok(()) => record(fmu, check, "pass", &detail),
        Err(e) => {
            record(fmu, check, "fail", &detail);
            std::panic::resume_unwind(e)
        }
    }
}

const CTRL_OUT: [&str; 11] = [
    "u", "xhat_pos", "xhat_vel", "xhat_acc", "ref_pos", "ref_vel", "ref_acc", "s", "k_pos",
    "k_vel", "k_acc",
];

fn controller_outputs(c: &ControllerFilter) -> [f64; 11] {
    let o = c.outputs();
    [
        o.u, o.xhat[0], o.xhat[1], o.xhat[2], o.xd[0], o.xd[1], o.xd[2], o.s, o.k[0], o.k[1],
        o.k[2],
    ]
}

#[test]
fn controller_executes_every_sample_once_in_order() {
    let info = &eha_fmu::fmus::controller::INFO;
    let out: Vec<u32> = CTRL_OUT.iter().map(|n| vr(info, n)).collect();
    // PID on the periodic reference: a cheap sample whose outputs change
    // at every sample (the reference moves), so a sample executed twice
    // or skipped shows in the outputs.
    let cfg = ControllerConfig {
        algorithm: 5,
        ..ControllerConfig::default()
    };
    let ts = cfg.ts;
    let z_pos = 1e-4;
    for_every_master(
        "EhaController",
        "every controller sample once, in order",
        |clock, num, den, start| {
            let mut fmu: Box<dyn Model> = (info.instantiate)();
            fmu.set_integer(vr(info, "algorithm"), 5).unwrap();
            fmu.set_real(vr(info, "z_pos"), z_pos).unwrap();
            fmu.exit_initialization(start).unwrap();
            let mut native = ControllerFilter::new(&cfg).unwrap();
            let inputs = ControllerInputs {
                z_pos,
                z_vel: 0.0,
                z_acc: 0.0,
                xd: State::zeros(),
                u_ext: 0.0,
            };
            let h = ts * num as f64 / den as f64;
            let stop = start + STEPS as f64 * h;
            let mut t = start;
            for k in 0..STEPS {
                let next = if k + 1 == STEPS {
                    stop // the last step absorbs the drift
                } else {
                    clock.next(start, t, h, k)
                };
                fmu.do_step(t, next - t)
                    .unwrap_or_else(|e| panic!("{clock:?} h = {h}: step {k}: {e:?}"));
                // Samples in [start, start + (k + 1) h): n < (k + 1) num / den.
                let due = ((k + 1) * num).div_ceil(den);
                while native.samples() < due {
                    native.step_with(&inputs).unwrap();
                }
                let want = controller_outputs(&native);
                for (j, &r) in out.iter().enumerate() {
                    let got = fmu.get_real(r);
                    assert!(
                    got.to_bits() == want[j].to_bits(),
                    "{clock:?}, h = {num}/{den} Ts, start {start}: after step {k} (t = {t:?} -> {next:?}, \
                     drift {:e} s) {} = {got:e}, but sample {} gives {:e}",
                    next - (start + (k + 1) as f64 * h),
                    CTRL_OUT[j],
                    due - 1,
                    want[j]
                );
                }
                t = next;
            }
            assert_eq!(native.samples(), STEPS * num / den);
        },
    );
}

const PLANT_OUT: [&str; 5] = ["x_pos", "x_vel", "x_acc", "z_pos", "z_vel"];

#[test]
fn plant_reaches_every_sample_once_in_order() {
    let info = &eha_fmu::fmus::plant::INFO;
    let out: Vec<u32> = PLANT_OUT.iter().map(|n| vr(info, n)).collect();
    let u_vr = vr(info, "u");
    // The linear plant (a cheap substep) with its default noise: process
    // noise and a new measurement at every sample instant.
    let cfg = PlantConfig {
        model: 1,
        ..PlantConfig::default()
    };
    let ts = cfg.ts;
    for_every_master(
        "EhaPlant",
        "every plant sample once, in order",
        |clock, num, den, start| {
            let mut fmu: Box<dyn Model> = (info.instantiate)();
            fmu.set_integer(vr(info, "model"), 1).unwrap();
            fmu.exit_initialization(start).unwrap();
            let mut native = Plant::new(cfg.build().unwrap());
            let h = ts * num as f64 / den as f64;
            let stop = start + STEPS as f64 * h;
            let mut t = start;
            for k in 0..STEPS {
                let next = if k + 1 == STEPS {
                    stop
                } else {
                    clock.next(start, t, h, k)
                };
                let u = if (k / 500) % 2 == 0 { 40.0 } else { -40.0 };
                fmu.set_real(u_vr, u).unwrap();
                fmu.do_step(t, next - t)
                    .unwrap_or_else(|e| panic!("{clock:?} h = {h}: step {k}: {e:?}"));
                // The drift-free reference: the core advanced to (k + 1) h.
                let end = (k + 1) as f64 * h;
                assert!(native.advance_to(u, end, end));
                let x = native.true_state();
                let z = native.measurement();
                let want = [x[0], x[1], x[2], z[0], z[1]];
                for (j, &r) in out.iter().enumerate() {
                    let got = fmu.get_real(r);
                    assert!(
                    got.to_bits() == want[j].to_bits(),
                    "{clock:?}, h = {num}/{den} Ts, start {start}: after step {k} (t = {t:?} -> {next:?}, \
                     drift {:e} s) {} = {got:e}, native {:e}",
                    next - (start + (k + 1) as f64 * h),
                    PLANT_OUT[j],
                    want[j]
                );
                }
                t = next;
            }
            // The reference itself reached every sample: its clock is on the
            // grid at the stop time.
            let n_substeps = STEPS * num / den * cfg.substeps as u64;
            assert_eq!(
                native.time(),
                n_substeps as f64 * (ts / cfg.substeps as f64)
            );
        },
    );
}

/// The h = Ts loop through the adapters equals the drift-free loop even
/// when the master accumulates its clock: the Gauss-Seidel loop of
/// tests/fmi_crate.rs with t += h instead of k h.
#[test]
fn accumulating_master_loop_equals_the_native_loop() {
    use eha::simulation::closed_loop::run;
    use eha::simulation::scenario::Scenario;
    let s = Scenario::default();
    let native = run(&s, |_| {}).expect("native run");
    let c_info = &eha_fmu::fmus::controller::INFO;
    let p_info = &eha_fmu::fmus::plant::INFO;
    let mut ctrl = (c_info.instantiate)();
    let mut plant = (p_info.instantiate)();
    ctrl.exit_initialization(0.0).unwrap();
    plant.exit_initialization(0.0).unwrap();
    let h = s.controller.ts;
    let mut t = 0.0;
    let (zp, zv, u_c, u_p) = (
        vr(c_info, "z_pos"),
        vr(c_info, "z_vel"),
        vr(c_info, "u"),
        vr(p_info, "u"),
    );
    let (pz, pv) = (vr(p_info, "z_pos"), vr(p_info, "z_vel"));
    for k in 0..native.rows() {
        ctrl.set_real(zp, plant.get_real(pz)).unwrap();
        ctrl.set_real(zv, plant.get_real(pv)).unwrap();
        ctrl.do_step(t, h).unwrap();
        let u = ctrl.get_real(u_c);
        plant.set_real(u_p, u).unwrap();
        plant.do_step(t, h).unwrap();
        assert_eq!(
            u.to_bits(),
            native.row(k)[1].to_bits(),
            "row {k}, t = {t:?}: u {u:e} vs native {:e}",
            native.row(k)[1]
        );
        t += h;
    }
    assert!(
        (t - 8.0).abs() > 0.0,
        "the clock drifted, as intended: {t:?}"
    );
}
