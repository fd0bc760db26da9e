//! A native FMI 2.0 Co-Simulation master that loads FMU binaries with dlopen
//! and drives them through the C ABI only, to measure what the FMI layer
//! costs (issue 6). It compares, in one process and interleaved repetition
//! by repetition:
//!
//! * the call triple setReal(z_pos, z_vel) + doStep + getReal(11 outputs) on
//!   our EhaController, on the do-nothing C FMU (benches/nullfmu/nullfmu.c),
//!   and our pure core step (`ControllerFilter::step`) on the same inputs;
//! * closed-loop steps: the native loop (`Loop::step`), this master over our
//!   two FMUs (the Gauss-Seidel order of scripts/cosim.py), and this master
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

use eha_fmu::controller_filter::config::ControllerConfig;
use eha_fmu::controller_filter::{ControllerFilter, ControllerInputs};
use eha_fmu::simulation::closed_loop::{run, Loop};
use eha_fmu::simulation::scenario::Scenario;
use std::ffi::{c_char, c_int, c_uint, c_void, CStr, CString};
use std::hint::black_box;
use std::path::{Path, PathBuf};
use std::time::Instant;

// ----- the C ABI (fmi2FunctionTypes.h), as a master sees it -----------------

type Component = *mut c_void;
type Status = c_int;
type Vr = c_uint;

/// fmi2CallbackFunctions. The logger is variadic in C; it is passed as a
/// plain pointer to a non-variadic function of the same fixed arguments,
/// which the x86-64 and AArch64 calling conventions make compatible.
#[repr(C)]
struct Callbacks {
    logger: *const c_void,
    allocate_memory: unsafe extern "C" fn(usize, usize) -> *mut c_void,
    free_memory: unsafe extern "C" fn(*mut c_void),
    step_finished: *const c_void,
    component_environment: *mut c_void,
}

unsafe extern "C" fn logger(
    _env: *mut c_void,
    name: *const c_char,
    status: c_int,
    category: *const c_char,
    message: *const c_char,
) {
    let s = |p: *const c_char| {
        if p.is_null() {
            String::new()
        } else {
            CStr::from_ptr(p).to_string_lossy().into_owned()
        }
    };
    eprintln!(
        "[{}] status {status} {}: {}",
        s(name),
        s(category),
        s(message)
    );
}

unsafe extern "C" fn allocate(n: usize, size: usize) -> *mut c_void {
    libc::calloc(n, size)
}

unsafe extern "C" fn release(p: *mut c_void) {
    libc::free(p)
}

type InstantiateFn = unsafe extern "C" fn(
    *const c_char,
    c_int,
    *const c_char,
    *const c_char,
    *const Callbacks,
    c_int,
    c_int,
) -> Component;
type ComponentFn = unsafe extern "C" fn(Component) -> Status;
type SetupFn = unsafe extern "C" fn(Component, c_int, f64, f64, c_int, f64) -> Status;
type GetRealFn = unsafe extern "C" fn(Component, *const Vr, usize, *mut f64) -> Status;
type SetRealFn = unsafe extern "C" fn(Component, *const Vr, usize, *const f64) -> Status;
type SetIntFn = unsafe extern "C" fn(Component, *const Vr, usize, *const c_int) -> Status;
type DoStepFn = unsafe extern "C" fn(Component, f64, f64, c_int) -> Status;

/// One FMU binary, loaded once; its entry points.
struct Library {
    path: PathBuf,
    instantiate: InstantiateFn,
    free_instance: unsafe extern "C" fn(Component),
    setup_experiment: SetupFn,
    enter_initialization_mode: ComponentFn,
    exit_initialization_mode: ComponentFn,
    terminate: ComponentFn,
    get_real: GetRealFn,
    set_real: SetRealFn,
    set_integer: SetIntFn,
    set_boolean: SetIntFn,
    do_step: DoStepFn,
}

unsafe fn symbol<T: Copy>(handle: *mut c_void, name: &str) -> T {
    let c = CString::new(name).unwrap();
    let p = libc::dlsym(handle, c.as_ptr());
    assert!(!p.is_null(), "symbol {name} not found");
    std::mem::transmute_copy(&p)
}

impl Library {
    fn open(path: &Path) -> Library {
        let c = CString::new(path.to_str().unwrap()).unwrap();
        unsafe {
            let h = libc::dlopen(c.as_ptr(), libc::RTLD_NOW | libc::RTLD_LOCAL);
            if h.is_null() {
                panic!(
                    "dlopen {}: {}",
                    path.display(),
                    CStr::from_ptr(libc::dlerror()).to_string_lossy()
                );
            }
            // The handle is never closed: the libraries live as long as the process.
            Library {
                path: path.to_path_buf(),
                instantiate: symbol(h, "fmi2Instantiate"),
                free_instance: symbol(h, "fmi2FreeInstance"),
                setup_experiment: symbol(h, "fmi2SetupExperiment"),
                enter_initialization_mode: symbol(h, "fmi2EnterInitializationMode"),
                exit_initialization_mode: symbol(h, "fmi2ExitInitializationMode"),
                terminate: symbol(h, "fmi2Terminate"),
                get_real: symbol(h, "fmi2GetReal"),
                set_real: symbol(h, "fmi2SetReal"),
                set_integer: symbol(h, "fmi2SetInteger"),
                set_boolean: symbol(h, "fmi2SetBoolean"),
                do_step: symbol(h, "fmi2DoStep"),
            }
        }
    }
}

static CALLBACKS: Callbacks = Callbacks {
    logger: logger as *const c_void,
    allocate_memory: allocate,
    free_memory: release,
    step_finished: std::ptr::null(),
    component_environment: std::ptr::null_mut(),
};
// Only read by the FMUs; the raw pointers in it are null or functions.
unsafe impl Sync for Callbacks {}

/// A parameter value to set during initialization.
#[derive(Clone, Copy, Debug)]
enum Value {
    Real(f64),
    Integer(i32),
    Boolean(bool),
}

/// One instance, with a status check after every call (as a real master does).
struct Fmu<'a> {
    lib: &'a Library,
    c: Component,
}

fn ok(st: Status, what: &str) {
    if st != 0 {
        panic!("{what} returned status {st}");
    }
}

impl<'a> Fmu<'a> {
    fn new(lib: &'a Library, name: &str, guid: &str, params: &[(Vr, Value)]) -> Fmu<'a> {
        let name_c = CString::new(name).unwrap();
        let guid_c = CString::new(guid).unwrap();
        let dir = lib.path.parent().unwrap().canonicalize().unwrap();
        let dir = dir.display();
        let uri = CString::new(format!("file://{dir}/")).unwrap();
        unsafe {
            let c = (lib.instantiate)(
                name_c.as_ptr(),
                1, // fmi2CoSimulation
                guid_c.as_ptr(),
                uri.as_ptr(),
                &CALLBACKS,
                0,
                0,
            );
            assert!(!c.is_null(), "fmi2Instantiate {name} failed");
            ok(
                (lib.setup_experiment)(c, 0, 0.0, 0.0, 0, 0.0),
                "setupExperiment",
            );
            ok(
                (lib.enter_initialization_mode)(c),
                "enterInitializationMode",
            );
            for &(vr, v) in params {
                let st = match v {
                    Value::Real(x) => (lib.set_real)(c, &vr, 1, &x),
                    Value::Integer(i) => (lib.set_integer)(c, &vr, 1, &i),
                    Value::Boolean(b) => (lib.set_boolean)(c, &vr, 1, &(b as c_int)),
                };
                ok(st, "set parameter");
            }
            ok((lib.exit_initialization_mode)(c), "exitInitializationMode");
            Fmu { lib, c }
        }
    }

    #[inline(always)]
    fn set_real(&mut self, vr: &[Vr], v: &[f64]) {
        ok(
            unsafe { (self.lib.set_real)(self.c, vr.as_ptr(), vr.len(), v.as_ptr()) },
            "fmi2SetReal",
        );
    }

    #[inline(always)]
    fn get_real(&mut self, vr: &[Vr], v: &mut [f64]) {
        ok(
            unsafe { (self.lib.get_real)(self.c, vr.as_ptr(), vr.len(), v.as_mut_ptr()) },
            "fmi2GetReal",
        );
    }

    /// doStep from the communication point k h (no accumulated drift).
    #[inline(always)]
    fn do_step(&mut self, k: u64, h: f64) {
        let t = k as f64 * h;
        ok(unsafe { (self.lib.do_step)(self.c, t, h, 1) }, "fmi2DoStep");
    }
}

impl Drop for Fmu<'_> {
    fn drop(&mut self) {
        unsafe {
            (self.lib.terminate)(self.c);
            (self.lib.free_instance)(self.c);
        }
    }
}

// ----- metadata from the committed modelDescription.xml -----------------------

fn attr<'s>(tag: &'s str, name: &str) -> Option<&'s str> {
    let key = format!(" {name}=\"");
    let i = tag.find(&key)? + key.len();
    Some(&tag[i..i + tag[i..].find('"')?])
}

struct Description {
    guid: String,
    /// name -> (value reference, type element)
    vars: Vec<(String, Vr, String)>,
}

fn description(path: &Path) -> Description {
    let xml = std::fs::read_to_string(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    let guid = attr(&xml, "guid").expect("guid").to_string();
    let vars = xml
        .split("<ScalarVariable")
        .skip(1)
        .map(|chunk| {
            let name = attr(chunk, "name").unwrap().to_string();
            let vr = attr(chunk, "valueReference").unwrap().parse().unwrap();
            let body = &chunk[chunk.find('>').unwrap()..];
            let ty = body[body.find('<').unwrap() + 1..]
                .split([' ', '/', '>'])
                .next()
                .unwrap()
                .to_string();
            (name, vr, ty)
        })
        .collect();
    Description { guid, vars }
}

impl Description {
    fn vr(&self, name: &str) -> Option<Vr> {
        self.vars.iter().find(|(n, _, _)| n == name).map(|v| v.1)
    }

    /// The parameters of one scenario section, as the fmpy master sets them.
    fn params(&self, table: Option<&toml::Value>) -> Vec<(Vr, Value)> {
        let Some(t) = table.and_then(|t| t.as_table()) else {
            return Vec::new();
        };
        t.iter()
            .map(|(k, v)| {
                let (_, vr, ty) = self
                    .vars
                    .iter()
                    .find(|(n, _, _)| n == k)
                    .unwrap_or_else(|| panic!("no variable {k}"));
                let val = match ty.as_str() {
                    "Real" => {
                        Value::Real(v.as_float().or(v.as_integer().map(|i| i as f64)).unwrap())
                    }
                    "Integer" => Value::Integer(v.as_integer().unwrap() as i32),
                    _ => Value::Boolean(v.as_bool().unwrap()),
                };
                (*vr, val)
            })
            .collect()
    }
}

// ----- measurements -----------------------------------------------------------

/// The signals scripts/cosim.py exchanges, by name (value references are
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
            z_in: CTRL_IN.iter().filter_map(|n| cd.vr(n)).collect(),
            c_out: CTRL_OUT.map(|n| cd.vr(n).expect(n)),
            u_in: [pd.vr("u").expect("u")],
            p_out: PLANT_OUT.map(|n| pd.vr(n).expect(n)),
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
    /// One communication step in the order of scripts/cosim.py.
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
    let ours = Library::open(&p.lib);
    let null = Library::open(&p.null);
    let cd = description(&p.md.join("EhaController.xml"));
    let pd = description(&p.md.join("EhaPlant.xml"));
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
    let mut fc = Fmu::new(&ours, "controller", &cd.guid, &[]);
    let mut fnull = Fmu::new(&null, "null", "{null}", &[]);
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
            ctrl: Fmu::new(
                &ours,
                "controller",
                &cd.guid,
                &cd.params(t.get("controller")),
            ),
            plant: Fmu::new(&ours, "plant", &pd.guid, &pd.params(t.get("plant"))),
            w: &w,
            k: 0,
        };
        let mut ns = CoSim {
            ctrl: Fmu::new(&null, "null_controller", "{null}", &[]),
            plant: Fmu::new(&null, "null_plant", "{null}", &[]),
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
            identical &= x[0] == lp.plant.true_state()[0] && x_fmu.is_finite();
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
            let lib = Library::open(&p.lib);
            let mut cs = CoSim {
                ctrl: Fmu::new(
                    &lib,
                    "controller",
                    &cd.guid,
                    &cd.params(t.get("controller")),
                ),
                plant: Fmu::new(&lib, "plant", &pd.guid, &pd.params(t.get("plant"))),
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
