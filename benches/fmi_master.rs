//! A native FMI 2.0 Co-Simulation master that loads FMU binaries with dlopen
//! (the project's loader, src/cosim/library.rs) and drives them through the
//! C ABI only, to measure what the FMI layer
//! costs (issue 6). It compares, in one process and interleaved repetition
//! by repetition:
//!
//! * the call triple setReal(z_pos, z_vel) + doStep + getReal(11 outputs) on
//!   our EhaController, on the do-nothing C FMU (benches/nullfmu/nullfmu.c),
//!   and our pure core step (`ControllerFilter::step`) on the same inputs;
//! * closed-loop steps: the native loop (`Loop::step`), this master over our
//!   two FMUs (the Gauss-Seidel order of eha_fmu.cosim), and this master
//!   over two null FMUs.
//!
//! ```text
//! cargo bench --bench fmi_master -- [--lib PATH] [--null PATH] [--md DIR] [--json PATH]
//! cargo bench --bench fmi_master -- triple [REPS]
//! cargo bench --bench fmi_master -- scale native|master SECONDS
//! ```
//! --lib: our FMU binary (target/release/libeha_fmu.so), --null: the null
//! FMU binary (built from benches/nullfmu/nullfmu.c if missing), --md: the
//! directory of EhaController.xml and EhaPlant.xml (modelDescription/).
//! `scale` runs the default scenario for SECONDS of simulated time in this
//! process only and prints one JSON object (wall time, peak RSS), so that
//! the caller can compare durations in separate processes. `triple` runs
//! only the call-triple measurement (for a profiler).
//!
//! No timing assertions: this prints numbers; scripts/bench.sh compares them.

use eha::cosim::description::{Description, Kind};
use eha::cosim::library::{Fmu as Library, Instance, Vr};
use eha::simulation::closed_loop::{run, Loop};
use eha::simulation::scenario::Scenario;
use eha_fmu::controller_filter::config::ControllerConfig;
use eha_fmu::controller_filter::{ControllerFilter, ControllerInputs};
use std::hint::black_box;
use std::path::{Path, PathBuf};
use std::time::Instant;

// ----- the C ABI: the project's own loader (src/cosim/library.rs) ---------

/// A parameter value to set during initialization.
#[derive(Clone, Copy, Debug)]
enum Value {
    Real(f64),
    Integer(i32),
    Boolean(bool),
}

/// One instance, with a status check after every call (as a real master
/// does); a failed call ends the benchmark with the loader's message.
struct Fmu<'a> {
    inst: Instance<'a>,
}

fn ok(r: Result<(), String>) {
    if let Err(e) = r {
        panic!("{e}");
    }
}

/// A binary with the description of `md` (the null FMU takes any
/// description and the token "{null}").
fn open(lib: &Path, md: &Description) -> Library {
    Library::from_parts(lib, md.clone()).unwrap_or_else(|e| panic!("{e}"))
}

impl<'a> Fmu<'a> {
    fn new(lib: &'a Library, name: &str, params: &[(Vr, Value)]) -> Fmu<'a> {
        let mut inst = lib.instantiate(name).unwrap_or_else(|e| panic!("{e}"));
        for &(vr, v) in params {
            ok(match v {
                Value::Real(x) => inst.set_real(&[vr], &[x]),
                Value::Integer(i) => inst.set_integer(&[vr], &[i]),
                Value::Boolean(b) => inst.set_boolean(&[vr], &[b]),
            });
        }
        ok(inst.exit_initialization_mode());
        Fmu { inst }
    }

    #[inline(always)]
    fn set_real(&mut self, vr: &[Vr], v: &[f64]) {
        ok(self.inst.set_real(vr, v));
    }

    #[inline(always)]
    fn get_real(&mut self, vr: &[Vr], v: &mut [f64]) {
        ok(self.inst.get_real(vr, v));
    }

    /// doStep from the communication point k h (no accumulated drift).
    #[inline(always)]
    fn do_step(&mut self, k: u64, h: f64) {
        ok(self.inst.do_step(k as f64 * h, h));
    }
}

// ----- metadata from the committed modelDescription.xml -----------------------

fn description(path: &Path) -> Description {
    let xml = std::fs::read_to_string(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    Description::parse(&xml).unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}

/// The null FMU in the place of `md`'s model: its variables, the null token.
fn as_null(md: &Description) -> Description {
    let mut n = md.clone();
    n.token = "{null}".into();
    n
}

fn vr_of(md: &Description, name: &str) -> Option<Vr> {
    md.var(name).map(|v| v.vr)
}

/// The parameters of one scenario section, as the fmpy master sets them.
fn params(md: &Description, table: Option<&toml::Value>) -> Vec<(Vr, Value)> {
    let Some(t) = table.and_then(|t| t.as_table()) else {
        return Vec::new();
    };
    t.iter()
        .map(|(k, v)| {
            let var = md.var(k).unwrap_or_else(|| panic!("no variable {k}"));
            let val = match var.kind {
                Kind::Real => {
                    Value::Real(v.as_float().or(v.as_integer().map(|i| i as f64)).unwrap())
                }
                Kind::Integer => Value::Integer(v.as_integer().unwrap() as i32),
                _ => Value::Boolean(v.as_bool().unwrap()),
            };
            (var.vr, val)
        })
        .collect()
}

// ----- measurements -----------------------------------------------------------

/// The signals eha_fmu.cosim exchanges, by name (value references are
/// read from modelDescription.xml).
const CTRL_IN: [&str; 3] = ["z_pos", "z_vel", "z_acc"];
const CTRL_OUT: [&str; 11] = [
    "u", "xhat_pos", "xhat_vel", "xhat_acc", "ref_pos", "ref_vel", "ref_acc", "s", "k_pos",
    "k_vel", "k_acc",
];
const PLANT_OUT: [&str; 5] = ["x_pos", "x_vel", "x_acc", "z_pos", "z_vel"];

/// Value references of the exchanged signals.
struct Wiring {
    /// z_pos, z_vel and (if the controller has it) z_acc.
    z_in: Vec<Vr>,
    c_out: [Vr; 11],
    u_in: [Vr; 1],
    p_out: [Vr; 5],
}

impl Wiring {
    fn new(cd: &Description, pd: &Description) -> Wiring {
        Wiring {
            z_in: CTRL_IN.iter().filter_map(|n| vr_of(cd, n)).collect(),
            c_out: CTRL_OUT.map(|n| vr_of(cd, n).expect(n)),
            u_in: [vr_of(pd, "u").expect("u")],
            p_out: PLANT_OUT.map(|n| vr_of(pd, n).expect(n)),
        }
    }
}
const H: f64 = 1e-3;

struct Paths {
    root: PathBuf,
    lib: PathBuf,
    null: PathBuf,
    /// The directory of EhaController.xml and EhaPlant.xml.
    md: PathBuf,
}

/// A controller FMU and a plant FMU (ours, or two null FMUs in their place).
struct CoSim<'a> {
    ctrl: Fmu<'a>,
    plant: Fmu<'a>,
    w: &'a Wiring,
    k: u64,
}

impl CoSim<'_> {
    /// One communication step in the order of eha_fmu.cosim.
    #[inline(always)]
    fn step(&mut self) -> f64 {
        let mut x = [0.0; 5];
        let mut c = [0.0; 11];
        let w = self.w;
        self.plant.get_real(&w.p_out, &mut x);
        let z = [x[3], x[4], x[2]];
        self.ctrl.set_real(&w.z_in, &z[..w.z_in.len()]);
        self.ctrl.do_step(self.k, H);
        self.ctrl.get_real(&w.c_out, &mut c);
        self.plant.set_real(&w.u_in, &c[..1]);
        self.plant.do_step(self.k, H);
        self.k += 1;
        x[0]
    }
}

fn scenario_toml(root: &Path, name: &str) -> (Scenario, toml::Table) {
    let path = root.join("scenarios").join(format!("{name}.toml"));
    let s = Scenario::load(&path).unwrap();
    let t: toml::Table = std::fs::read_to_string(&path).unwrap().parse().unwrap();
    (s, t)
}

/// Wall and thread CPU time at the start of a repetition.
struct Stamp(Instant, f64);

impl Stamp {
    fn now() -> Stamp {
        Stamp(Instant::now(), thread_cpu_s())
    }
    /// (wall, CPU) ns per step of the `n` steps since `now`.
    fn per(&self, n: usize) -> (f64, f64) {
        let wall = self.0.elapsed().as_secs_f64();
        let cpu = thread_cpu_s() - self.1;
        (wall * 1e9 / n as f64, cpu * 1e9 / n as f64)
    }
}

/// `"name_ns": [wall...], "name_cpu_ns": [cpu...]`
fn json_times(name: &str, v: &[(f64, f64)]) -> String {
    let list = |f: fn(&(f64, f64)) -> f64| {
        let items: Vec<String> = v.iter().map(|x| format!("{:.3}", f(x))).collect();
        format!("[{}]", items.join(", "))
    };
    format!(
        "\"{name}_ns\": {}, \"{name}_cpu_ns\": {}",
        list(|x| x.0),
        list(|x| x.1)
    )
}

fn all(p: &Paths, json: &Path, reps: usize, loops: bool) {
    let cd = description(&p.md.join("EhaController.xml"));
    let pd = description(&p.md.join("EhaPlant.xml"));
    // One library opened under each model's description (dlopen of the
    // same path shares one copy, as before; the GUID selects the model).
    let ours = open(&p.lib, &cd);
    let ours_plant = open(&p.lib, &pd);
    let null = open(&p.null, &as_null(&cd));
    let null_plant = open(&p.null, &as_null(&pd));
    let mut out: Vec<String> = Vec::new();

    // 1. The call triple, on the measurements of a recorded closed loop.
    let trace = run(&Scenario::default(), |_| {}).unwrap();
    let w = Wiring::new(&cd, &pd);
    let nz = w.z_in.len();
    let (zp, zv, za) = (
        trace.column("z_pos"),
        trace.column("z_vel"),
        trace.column("x_acc"),
    );
    let n_z = zp.len();
    const N: usize = 20_000;
    let mut core = ControllerFilter::new(&ControllerConfig::default()).unwrap();
    let mut fc = Fmu::new(&ours, "controller", &[]);
    let mut fnull = Fmu::new(&null, "null", &[]);
    let (mut kc, mut ko, mut kn) = (0usize, 0u64, 0u64);
    let (mut t_core, mut t_ours, mut t_null) = (Vec::new(), Vec::new(), Vec::new());
    // The triple's calls one at a time, on the same instances (a Get or
    // Set alone changes nothing a later step depends on but the inputs,
    // which are the recorded ones): where the overhead is.
    let mut t_calls: [Vec<(f64, f64)>; 4] = Default::default();
    let mut identical = true;
    let mut buf = [0.0; 11];
    for rep in 0..=reps {
        for which in 0..7 {
            match (rep + which) % 7 {
                3 | 4 => {
                    let f = if (rep + which) % 7 == 3 {
                        &mut fc
                    } else {
                        &mut fnull
                    };
                    let mut b = [0.0; 11];
                    let t = Stamp::now();
                    for _ in 0..N {
                        f.get_real(&w.c_out, &mut b);
                        black_box(&b);
                    }
                    t_calls[(rep + which) % 7 - 3].push(t.per(N));
                }
                5 | 6 => {
                    let f = if (rep + which) % 7 == 5 {
                        &mut fc
                    } else {
                        &mut fnull
                    };
                    let t = Stamp::now();
                    for k in 0..N {
                        let i = k % n_z;
                        f.set_real(&w.z_in, &black_box([zp[i], zv[i], za[i]])[..nz]);
                    }
                    t_calls[(rep + which) % 7 - 3].push(t.per(N));
                }
                0 => {
                    let t = Stamp::now();
                    for _ in 0..N {
                        let i = kc % n_z;
                        // What the adapter's doStep passes to the core.
                        let o = core.step_with(&black_box(ControllerInputs {
                            z_pos: zp[i],
                            z_vel: zv[i],
                            z_acc: za[i],
                            ..ControllerInputs::default()
                        }));
                        black_box(o.map(|o| o.u).unwrap_or(0.0));
                        kc += 1;
                    }
                    t_core.push(t.per(N));
                }
                1 => {
                    let t = Stamp::now();
                    for _ in 0..N {
                        let i = ko as usize % n_z;
                        fc.set_real(&w.z_in, &[zp[i], zv[i], za[i]][..nz]);
                        fc.do_step(ko, H);
                        fc.get_real(&w.c_out, &mut buf);
                        black_box(&buf);
                        ko += 1;
                    }
                    t_ours.push(t.per(N));
                }
                _ => {
                    let mut nb = [0.0; 11];
                    let t = Stamp::now();
                    for _ in 0..N {
                        let i = kn as usize % n_z;
                        fnull.set_real(&w.z_in, &[zp[i], zv[i], za[i]][..nz]);
                        fnull.do_step(kn, H);
                        fnull.get_real(&w.c_out, &mut nb);
                        black_box(&nb);
                        kn += 1;
                    }
                    t_null.push(t.per(N));
                }
            }
        }
        // All three have run the same samples: the FMU must equal the core.
        let o = core.outputs();
        identical &= o.u == buf[0] && o.xhat[0] == buf[1] && o.xhat[2] == buf[3];
    }
    // Repetition 0 was the warm-up.
    for v in [&mut t_core, &mut t_ours, &mut t_null]
        .into_iter()
        .chain(t_calls.iter_mut())
    {
        v.remove(0);
    }
    drop((fc, fnull));
    out.push(format!(
        "\"triple\": {{\"steps_per_rep\": {N}, {}, {}, {}, {}, {}, {}, {}, \"fmu_equals_core\": {identical}}}",
        json_times("core", &t_core),
        json_times("ours", &t_ours),
        json_times("null", &t_null),
        json_times("ours_get", &t_calls[0]),
        json_times("null_get", &t_calls[1]),
        json_times("ours_set", &t_calls[2]),
        json_times("null_set", &t_calls[3])
    ));

    // 2. Closed loop: native loop, this master over our FMUs, over null FMUs.
    let mut results = Vec::new();
    let names: &[&str] = if loops {
        &["default", "smcf_linear"]
    } else {
        &[]
    };
    for name in names {
        let (s, t) = scenario_toml(&p.root, name);
        const LREPS: usize = 11;
        const LN: usize = 20_000;
        let mut lp = Loop::new(&s).unwrap();
        let mut cs = CoSim {
            ctrl: Fmu::new(&ours, "controller", &params(&cd, t.get("controller"))),
            plant: Fmu::new(&ours_plant, "plant", &params(&pd, t.get("plant"))),
            w: &w,
            k: 0,
        };
        let mut ns = CoSim {
            ctrl: Fmu::new(&null, "null_controller", &[]),
            plant: Fmu::new(&null_plant, "null_plant", &[]),
            w: &w,
            k: 0,
        };
        let (mut t_nat, mut t_ours, mut t_null) = (Vec::new(), Vec::new(), Vec::new());
        let mut identical = true;
        for rep in 0..=LREPS {
            let mut x_fmu = 0.0;
            for which in 0..3 {
                match (rep + which) % 3 {
                    0 => {
                        let t = Stamp::now();
                        for _ in 0..LN {
                            lp.step().expect("native loop diverged");
                        }
                        t_nat.push(t.per(LN));
                    }
                    1 => {
                        let t = Stamp::now();
                        for _ in 0..LN {
                            x_fmu = black_box(cs.step());
                        }
                        t_ours.push(t.per(LN));
                    }
                    _ => {
                        let t = Stamp::now();
                        for _ in 0..LN {
                            black_box(ns.step());
                        }
                        t_null.push(t.per(LN));
                    }
                }
            }
            // x_fmu is the plant output read at the start of the last step.
            let mut x = [0.0; 5];
            cs.plant.get_real(&w.p_out, &mut x);
            identical &= x[0] == lp.core.plant.true_state()[0] && x_fmu.is_finite();
        }
        for v in [&mut t_nat, &mut t_ours, &mut t_null] {
            v.remove(0);
        }
        results.push(format!(
            "\"{name}\": {{\"steps_per_rep\": {LN}, {}, {}, {}, \"fmu_equals_native\": {identical}}}",
            json_times("native", &t_nat),
            json_times("master_ours", &t_ours),
            json_times("master_null", &t_null)
        ));
    }
    out.push(format!("\"closed_loop\": {{{}}}", results.join(", ")));
    let text = format!("{{{}}}\n", out.join(",\n"));
    std::fs::write(json, &text).unwrap();
    print!("{text}");
}

fn status_kb(key: &str) -> u64 {
    let s = std::fs::read_to_string("/proc/self/status").unwrap_or_default();
    s.lines()
        .find(|l| l.starts_with(key))
        .and_then(|l| l.split_whitespace().nth(1))
        .and_then(|v| v.parse().ok())
        .unwrap_or(0)
}

/// CPU time of this thread: unlike wall time, it does not count the time
/// other work on a shared machine held the CPU.
fn thread_cpu_s() -> f64 {
    let mut ts = libc::timespec {
        tv_sec: 0,
        tv_nsec: 0,
    };
    unsafe { libc::clock_gettime(libc::CLOCK_THREAD_CPUTIME_ID, &mut ts) };
    ts.tv_sec as f64 + ts.tv_nsec as f64 * 1e-9
}

fn scale(p: &Paths, mode: &str, seconds: f64) {
    let (s, t) = scenario_toml(&p.root, "default");
    let n = (seconds / s.controller.ts - 1e-9).ceil() as usize;
    let t0 = Instant::now();
    let (wall, cpu, rss_before) = match mode {
        "native" => {
            let mut lp = Loop::new(&s).unwrap();
            let rss = status_kb("VmRSS:");
            let (t, c) = (Instant::now(), thread_cpu_s());
            for _ in 0..n {
                lp.step().expect("native loop diverged");
            }
            (t.elapsed().as_secs_f64(), thread_cpu_s() - c, rss)
        }
        "master" => {
            let cd = description(&p.md.join("EhaController.xml"));
            let pd = description(&p.md.join("EhaPlant.xml"));
            let w = Wiring::new(&cd, &pd);
            let lib = open(&p.lib, &cd);
            let lib_plant = open(&p.lib, &pd);
            let mut cs = CoSim {
                ctrl: Fmu::new(&lib, "controller", &params(&cd, t.get("controller"))),
                plant: Fmu::new(&lib_plant, "plant", &params(&pd, t.get("plant"))),
                w: &w,
                k: 0,
            };
            let rss = status_kb("VmRSS:");
            let (t, c) = (Instant::now(), thread_cpu_s());
            for _ in 0..n {
                black_box(cs.step());
            }
            (t.elapsed().as_secs_f64(), thread_cpu_s() - c, rss)
        }
        m => panic!("unknown scale mode {m}"),
    };
    let total = t0.elapsed().as_secs_f64();
    println!(
        "{{\"mode\": \"{mode}\", \"seconds\": {seconds}, \"steps\": {n}, \"loop_s\": {wall:.6}, \"loop_cpu_s\": {cpu:.6}, \"total_s\": {total:.6}, \"rss_before_loop_kb\": {rss_before}, \"rss_after_loop_kb\": {}, \"peak_rss_kb\": {}}}",
        status_kb("VmRSS:"),
        status_kb("VmHWM:")
    );
}

fn main() {
    // cargo bench passes "--bench"; everything else is ours.
    let args: Vec<String> = std::env::args()
        .skip(1)
        .filter(|a| a != "--bench")
        .collect();
    let root = PathBuf::from(env!("CARGO_MANIFEST_DIR"));
    let mut paths = Paths {
        lib: root.join("target/release/libeha_fmu.so"),
        null: root.join("out/bench/nullfmu.so"),
        md: root.join("modelDescription"),
        root,
    };
    let mut json = paths.root.join("out/bench/fmi_master.json");
    let mut positional = Vec::new();
    let mut it = args.into_iter();
    while let Some(a) = it.next() {
        match a.as_str() {
            "--lib" => paths.lib = PathBuf::from(it.next().expect("--lib PATH")),
            "--null" => paths.null = PathBuf::from(it.next().expect("--null PATH")),
            "--json" => json = PathBuf::from(it.next().expect("--json PATH")),
            "--md" => paths.md = PathBuf::from(it.next().expect("--md DIR")),
            _ => positional.push(a),
        }
    }
    assert!(
        paths.lib.exists(),
        "{} is missing: run cargo build --release --lib first",
        paths.lib.display()
    );
    if !paths.null.exists() {
        std::fs::create_dir_all(paths.null.parent().unwrap()).unwrap();
        let src = paths.root.join("benches/nullfmu/nullfmu.c");
        let st = std::process::Command::new("gcc")
            .args(["-O2", "-shared", "-fPIC", "-o"])
            .arg(&paths.null)
            .arg(&src)
            .status()
            .expect("gcc");
        assert!(st.success(), "gcc {} failed", src.display());
    }
    match positional.first().map(String::as_str) {
        Some("triple") => {
            let reps = positional.get(1).map_or(60, |r| r.parse().unwrap());
            all(&paths, &json, reps, false);
        }
        Some("scale") => {
            let mode = positional.get(1).expect("scale MODE SECONDS");
            let secs: f64 = positional
                .get(2)
                .expect("scale MODE SECONDS")
                .parse()
                .unwrap();
            scale(&paths, mode, secs);
        }
        // Filters cargo may pass (e.g. a benchmark name): run everything.
        _ => {
            if let Some(d) = json.parent() {
                std::fs::create_dir_all(d).unwrap();
            }
            all(&paths, &json, 21, true);
        }
    }
}
