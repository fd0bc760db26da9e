//! Shared by the robustness tests: both faces of the FMU library (the FMI
//! 2.0 and FMI 3.0 C APIs as tables of function pointers, from the rlib's
//! exports or a dlopen'ed library), a collecting logger, and one instance
//! wrapper, `Fmu`, that drives either face with the same calls and
//! addresses variables by name; the states an instance can be brought to
//! (`St`, `reach`) and the check that a call was refused naming the cause.
#![allow(dead_code, non_snake_case, clippy::missing_safety_doc)]

mod api;

use std::cell::Cell;
use std::ffi::{CStr, CString};
use std::os::raw::{c_char, c_int, c_void};
use std::ptr::{null, null_mut};
use std::sync::Mutex;

pub use api::*;
use eha_fmu::fmi::fmi2::types::*;
use eha_fmu::fmi::fmi3::types::*;
use eha_fmu::fmi::model::{ModelInfo, VarType, Variable};
pub use eha_fmu::fmi::status::Status;

// ----- the faces ------------------------------------------------------------------

/// Which standard's C API an instance is driven through.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Face {
    Fmi2,
    Fmi3,
}

pub const FACES: [Face; 2] = [Face::Fmi2, Face::Fmi3];

impl Face {
    pub fn version(self) -> &'static str {
        match self {
            Face::Fmi2 => "2.0",
            Face::Fmi3 => "3.0",
        }
    }

    /// The exported name of an operation, given by its FMI 2.0 name
    /// without the prefix ("GetReal" is fmi3GetFloat64 in FMI 3.0).
    pub fn func(self, op: &str) -> String {
        match self {
            Face::Fmi2 => format!("fmi2{op}"),
            Face::Fmi3 => {
                let op = match op {
                    "GetReal" => "GetFloat64",
                    "SetReal" => "SetFloat64",
                    "GetInteger" => "GetInt32",
                    "SetInteger" => "SetInt32",
                    "DeSerializeFMUstate" => "DeserializeFMUState",
                    other => other,
                };
                format!("fmi3{}", op.replace("FMUstate", "FMUState"))
            }
        }
    }

    /// The standard's name of a variable type.
    pub fn type_name(self, t: VarType) -> &'static str {
        match self {
            Face::Fmi2 => match t {
                VarType::Real => "Real",
                VarType::Integer => "Integer",
                VarType::Boolean => "Boolean",
            },
            Face::Fmi3 => eha_fmu::fmi::fmi3::exports::type_name(t),
        }
    }

    /// The state as the face's messages name it.
    pub fn state_name(self, st: St) -> String {
        match (self, st) {
            (Face::Fmi3, St::StepComplete) => "StepMode".into(),
            (Face::Fmi3, St::StepFailed) => {
                "StepMode (after a discarded step, terminateSimulation = true)".into()
            }
            _ => format!("{st:?}"),
        }
    }

    /// The names of the arguments of Get/Set: the value references and the values.
    pub fn array_args(self) -> (&'static str, &'static str) {
        match self {
            Face::Fmi2 => ("vr", "value"),
            Face::Fmi3 => ("valueReferences", "values"),
        }
    }

    /// What the standard calls the model's identity string.
    pub fn id_name(self) -> &'static str {
        match self {
            Face::Fmi2 => "GUID",
            Face::Fmi3 => "instantiationToken",
        }
    }

    /// The name of the FMU-state argument.
    pub fn state_arg(self) -> &'static str {
        match self {
            Face::Fmi2 => "FMUstate",
            Face::Fmi3 => "FMUState",
        }
    }

    /// Value references that belong to no variable of `w` (FMI 3.0 gives 0
    /// to the independent variable `time`).
    pub fn unknown_vrs(self, w: Which) -> Vec<u32> {
        let mut v = vec![w.unknown_vr(), 99, u32::MAX];
        if self == Face::Fmi2 {
            v.insert(0, 0);
        }
        v
    }
}

/// Either face's function table (copied into every instance wrapper; its
/// size does not matter here).
#[derive(Clone, Copy)]
#[allow(clippy::large_enum_variant)]
pub enum Api {
    Fmi2(Api2),
    Fmi3(Api3),
}

impl Api {
    /// The functions of the rlib this test is linked with.
    pub fn rlib(face: Face) -> Api {
        match face {
            Face::Fmi2 => Api::Fmi2(Api2::rlib()),
            Face::Fmi3 => Api::Fmi3(Api3::rlib()),
        }
    }

    pub fn face(&self) -> Face {
        match self {
            Api::Fmi2(_) => Face::Fmi2,
            Api::Fmi3(_) => Face::Fmi3,
        }
    }

    /// The FMI 2.0 table (panics for an FMI 3.0 one).
    pub fn v2(&self) -> &Api2 {
        match self {
            Api::Fmi2(a) => a,
            Api::Fmi3(_) => panic!("an FMI 2.0 call on the FMI 3.0 face"),
        }
    }

    /// The FMI 3.0 table (panics for an FMI 2.0 one).
    pub fn v3(&self) -> &Api3 {
        match self {
            Api::Fmi3(a) => a,
            Api::Fmi2(_) => panic!("an FMI 3.0 call on the FMI 2.0 face"),
        }
    }

    /// fmi2FreeInstance / fmi3FreeInstance of any pointer.
    pub unsafe fn free_instance(&self, c: *mut c_void) {
        match self {
            Api::Fmi2(a) => (a.fmi2FreeInstance)(c),
            Api::Fmi3(a) => (a.fmi3FreeInstance)(c),
        }
    }

    /// fmi2GetVersion / fmi3GetVersion.
    pub fn version(&self) -> String {
        let p = unsafe {
            match self {
                Api::Fmi2(a) => (a.fmi2GetVersion)(),
                Api::Fmi3(a) => (a.fmi3GetVersion)(),
            }
        };
        unsafe { lossy(p) }
    }
}

// ----- the built library ----------------------------------------------------------

/// The FMU library built with this test binary: Cargo compiles the library
/// target with all its crate types, so the cdylib lies next to the test
/// executable (target/<profile>/deps/) on a fresh clone after a plain
/// `cargo test`; otherwise target/release/libeha_fmu.so from
/// scripts/build_fmus.sh. It exports both faces (default features).
pub fn so_path() -> std::path::PathBuf {
    let name = format!(
        "{}eha_fmu{}",
        std::env::consts::DLL_PREFIX,
        std::env::consts::DLL_SUFFIX
    );
    std::env::current_exe()
        .ok()
        .and_then(|exe| Some(exe.parent()?.join(&name)))
        .filter(|p| p.exists())
        .unwrap_or_else(|| {
            std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
                .join("target/release")
                .join(&name)
        })
}

/// The FMI 3.0-only library of scripts/build_fmus.sh for this machine
/// (cargo features `fmi3` alone), if it has been built.
pub fn fmi3_only_path() -> Option<std::path::PathBuf> {
    let p = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("target/fmu-libs/fmi3/x86_64-linux/libeha_fmu.so");
    (cfg!(all(target_os = "linux", target_arch = "x86_64")) && p.exists()).then_some(p)
}

/// A dlopen'ed copy of the FMU library, used through one face; dlclose on drop.
pub struct Library {
    pub handle: *mut c_void,
    pub api: Api,
}

unsafe impl Send for Library {}
unsafe impl Sync for Library {}

impl Library {
    /// The library built with the tests (`so_path`), through `face`.
    pub fn open(face: Face) -> Library {
        Library::open_path(&so_path(), face)
    }

    pub fn open_path(path: &std::path::Path, face: Face) -> Library {
        assert!(
            path.exists(),
            "{} does not exist: run scripts/build_fmus.sh (cargo build --release --lib) before these tests",
            path.display()
        );
        let c = CString::new(path.to_str().expect("UTF-8 path")).unwrap();
        unsafe {
            let handle = libc::dlopen(c.as_ptr(), libc::RTLD_NOW | libc::RTLD_LOCAL);
            if handle.is_null() {
                let err = CStr::from_ptr(libc::dlerror())
                    .to_string_lossy()
                    .into_owned();
                panic!("dlopen {}: {err}", path.display());
            }
            let api = match face {
                Face::Fmi2 => Api2::from_handle(handle).map(Api::Fmi2),
                Face::Fmi3 => Api3::from_handle(handle).map(Api::Fmi3),
            }
            .unwrap_or_else(|e| panic!("{}: {e}", path.display()));
            Library { handle, api }
        }
    }

    /// Whether the library exports `symbol`.
    pub fn exports(&self, symbol: &str) -> bool {
        let s = CString::new(symbol).unwrap();
        !unsafe { libc::dlsym(self.handle, s.as_ptr()) }.is_null()
    }
}

impl Drop for Library {
    fn drop(&mut self) {
        unsafe {
            libc::dlclose(self.handle);
        }
    }
}

// ----- models -------------------------------------------------------------------

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Which {
    Controller,
    Plant,
    Load,
}

/// Every exported model: what the generic layer must serve alike.
pub const MODELS: [Which; 3] = [Which::Controller, Which::Plant, Which::Load];

impl Which {
    pub fn info(self) -> &'static ModelInfo {
        match self {
            Which::Controller => &eha_fmu::fmus::controller::INFO,
            Which::Plant => &eha_fmu::fmus::plant::INFO,
            Which::Load => &eha_fmu::fmus::load::INFO,
        }
    }

    pub fn name(self) -> &'static str {
        self.info().model_identifier
    }

    pub fn guid(self) -> &'static str {
        eha_fmu::fmi::guid(self.info())
    }

    pub fn variables(self) -> &'static [Variable] {
        (self.info().variables)()
    }

    pub fn var(self, name: &str) -> &'static Variable {
        self.variables()
            .iter()
            .find(|v| v.name == name)
            .unwrap_or_else(|| panic!("{} has no variable {name}", self.name()))
    }

    pub fn vr(self, name: &str) -> u32 {
        self.var(name).vr
    }

    /// A value reference that belongs to no variable of this model.
    pub fn unknown_vr(self) -> u32 {
        let used: Vec<u32> = self.variables().iter().map(|v| v.vr).collect();
        (5000..).find(|v| !used.contains(v)).unwrap()
    }

    /// The Real outputs, in table order (the signals a master reads per
    /// step; the Integer and Boolean outputs have their own Get).
    pub fn outputs(self) -> Vec<u32> {
        self.variables()
            .iter()
            .filter(|v| {
                v.causality == eha_fmu::fmi::Causality::Output
                    && v.ty == eha_fmu::fmi::VarType::Real
            })
            .map(|v| v.vr)
            .collect()
    }

    /// An input that is always settable (z_pos / u).
    pub fn an_input(self) -> &'static str {
        match self {
            Which::Controller => "z_pos",
            Which::Plant => "u",
            Which::Load => "x_pos",
        }
    }

    pub fn first_of_type(self, ty: VarType) -> &'static Variable {
        self.variables()
            .iter()
            .find(|v| v.ty == ty && v.causality == eha_fmu::fmi::Causality::Parameter)
            .unwrap_or_else(|| panic!("{} has no {ty:?} parameter", self.name()))
    }
}

// ----- logger -------------------------------------------------------------------

#[derive(Clone, Debug)]
pub struct Message {
    pub instance: String,
    pub status: Status,
    pub category: String,
    pub text: String,
}

/// Collects every message of one instance (the componentEnvironment points here).
#[derive(Default)]
pub struct Log {
    pub messages: Mutex<Vec<Message>>,
}

impl Log {
    pub fn take(&self) -> Vec<Message> {
        std::mem::take(&mut *self.messages.lock().unwrap())
    }
    pub fn snapshot(&self) -> Vec<Message> {
        self.messages.lock().unwrap().clone()
    }
    pub fn clear(&self) {
        self.messages.lock().unwrap().clear();
    }
    /// Every message as one string, for assertion messages.
    pub fn text(&self) -> String {
        self.snapshot()
            .iter()
            .map(|m| format!("[{:?} {}] {}", m.status, m.category, m.text))
            .collect::<Vec<_>>()
            .join("\n")
    }
    pub fn errors(&self) -> Vec<String> {
        self.snapshot()
            .into_iter()
            .filter(|m| m.status == Status::Error)
            .map(|m| m.text)
            .collect()
    }
}

unsafe fn lossy(p: *const c_char) -> String {
    if p.is_null() {
        "<NULL>".into()
    } else {
        CStr::from_ptr(p).to_string_lossy().into_owned()
    }
}

/// The message is a printf format (the FMU escapes '%' and '#'): undo the
/// escapes as an importer's vsnprintf would for '%%'.
fn unescape(s: &str) -> String {
    s.replace("%%", "%").replace("##", "#")
}

unsafe extern "C" fn collect(
    env: fmi2ComponentEnvironment,
    instance: fmi2String,
    status: fmi2Status,
    category: fmi2String,
    message: fmi2String,
) {
    if env.is_null() {
        return;
    }
    let log = &*(env as *const Log);
    let m = Message {
        instance: lossy(instance),
        status,
        category: lossy(category),
        text: unescape(&lossy(message)),
    };
    if let Ok(mut v) = log.messages.lock() {
        v.push(m);
    }
}

type PlainLogger =
    unsafe extern "C" fn(fmi2ComponentEnvironment, fmi2String, fmi2Status, fmi2String, fmi2String);

/// FMI 2.0 callbacks that collect into `log`. The logger is C-variadic in the
/// standard; our messages never carry arguments, and on x86-64 SysV a
/// non-variadic callee reads the same registers.
pub fn callbacks(log: &Log) -> fmi2CallbackFunctions {
    let f: PlainLogger = collect;
    fmi2CallbackFunctions {
        logger: Some(unsafe {
            std::mem::transmute::<
                PlainLogger,
                unsafe extern "C" fn(
                    fmi2ComponentEnvironment,
                    fmi2String,
                    fmi2Status,
                    fmi2String,
                    fmi2String,
                    ...
                ),
            >(f)
        }),
        allocateMemory: None,
        freeMemory: None,
        stepFinished: None,
        componentEnvironment: log as *const Log as *mut c_void,
    }
}

/// FMI 3.0's logMessage: plain text, no instance name (the environment
/// points to the instance's `Log`).
unsafe extern "C" fn collect3(
    env: fmi3InstanceEnvironment,
    status: fmi3Status,
    category: fmi3String,
    message: fmi3String,
) {
    if env.is_null() {
        return;
    }
    let log = &*(env as *const Log);
    let m = Message {
        instance: String::new(),
        status,
        category: lossy(category),
        text: lossy(message),
    };
    if let Ok(mut v) = log.messages.lock() {
        v.push(m);
    }
}

/// The logMessage callback of FMI 3.0 that collects into the `Log` its
/// instanceEnvironment points to.
pub const LOG_MESSAGE: fmi3LogMessageCallback = Some(collect3);

// ----- states -------------------------------------------------------------------

/// The states an instance can be brought to through either API, with FMI
/// 2.0's names (`Face::state_name` gives FMI 3.0's: StepComplete is Step
/// Mode, StepFailed Step Mode after a discarded step). StartAndEnd has no
/// instance and StepInProgress/StepCanceled cannot be reached: the step is
/// always synchronous.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum St {
    Instantiated,
    InitializationMode,
    StepComplete,
    StepFailed,
    Terminated,
    Error,
}

pub const STATES: [St; 6] = [
    St::Instantiated,
    St::InitializationMode,
    St::StepComplete,
    St::StepFailed,
    St::Terminated,
    St::Error,
];

/// Parameters with which the first step diverges (Discard).
pub fn diverging(w: Which) -> &'static [(&'static str, f64)] {
    match w {
        // a12 x2^2 overflows at once.
        Which::Plant => &[("x0_vel", 1e200)],
        // The EKF's first prediction overflows: u = NaN.
        Which::Controller => &[("algorithm", 4.0), ("xhat0_vel", 1e300)],
        // The coupling's force is beyond 1e12 N at once.
        Which::Load => &[("y0_pos", 1e300)],
    }
}

pub fn ok(s: Status, f: &Fmu) {
    assert!(
        matches!(s, Status::OK | Status::Warning),
        "{s:?}: {}",
        f.log.text()
    );
}

/// A fresh instance brought to `st`, with an empty log.
pub fn reach(api: Api, w: Which, st: St) -> Fmu {
    let mut f = Fmu::new(api, w);
    match st {
        St::Instantiated => {}
        St::InitializationMode => {
            ok(f.setup(None), &f);
            ok(f.enter(), &f);
        }
        St::StepComplete => {
            f.init();
            ok(f.step(), &f);
        }
        St::StepFailed => {
            f.init_with(diverging(w));
            assert_eq!(f.step(), Status::Discard, "{}", f.log.text());
        }
        St::Terminated => {
            f.init();
            ok(f.step(), &f);
            ok(f.terminate(), &f);
        }
        St::Error => {
            f.init();
            ok(f.step(), &f);
            // A step from the wrong communication point.
            assert_eq!(f.step_at(99.0), Status::Error, "{}", f.log.text());
        }
    }
    f.log.clear();
    f
}

/// Check that `r` is Error and an error message starts with `func` and
/// contains every one of `words`, and that nothing was Fatal.
pub fn refused(f: &Fmu, r: Status, func: &str, words: &[&str]) {
    assert_eq!(r, Status::Error, "{func}: {}", f.log.text());
    let hit = f
        .log
        .errors()
        .into_iter()
        .any(|m| m.starts_with(&format!("{func}: ")) && words.iter().all(|w| m.contains(w)));
    assert!(
        hit,
        "{func}: no error message with {words:?}: {}",
        f.log.text()
    );
    assert!(
        f.log.snapshot().iter().all(|m| m.status != Status::Fatal),
        "{}",
        f.log.text()
    );
}

/// A valid FMU state of the same model, and its serialized bytes, from a
/// helper instance; freed on drop.
pub struct Helper {
    pub fmu: Fmu,
    pub state: *mut c_void,
    pub bytes: Vec<u8>,
}

impl Helper {
    pub fn new(api: Api, w: Which) -> Helper {
        let mut fmu = Fmu::new(api, w);
        fmu.init();
        ok(fmu.step(), &fmu);
        let state = fmu.get_state();
        let bytes = fmu.serialize(state);
        Helper { fmu, state, bytes }
    }
}

impl Drop for Helper {
    fn drop(&mut self) {
        self.fmu.free_state(self.state);
    }
}

/// The start value of an Integer or Boolean parameter.
pub fn start_int(w: Which, vr: u32) -> i32 {
    (w.info().instantiate)().get_integer(vr)
}

pub fn start_bool(w: Which, vr: u32) -> bool {
    (w.info().instantiate)().get_boolean(vr)
}

// ----- function x state tables -----------------------------------------------

/// What a function x state table expects of one cell.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Expect {
    /// Legal: anything but Error (and never Fatal).
    Allowed,
    /// Legal, but the function is not provided: Error with the reason.
    NotProvided,
    /// Illegal: Error naming the function and the state, and the instance
    /// is in the Error state afterwards.
    Illegal,
}

/// Check one cell of a table: `func`, called on `f` in state `st`, returned
/// `r`. None if it did what `expect` says, else what went wrong.
pub fn check_cell(f: &Fmu, func: &str, st: St, r: Status, expect: Expect) -> Option<String> {
    let msgs = f.log.snapshot();
    let log = f.log.text();
    if r == Status::Fatal || msgs.iter().any(|m| m.status == Status::Fatal) {
        return Some(format!("fatal: {log}"));
    }
    let errors: Vec<&Message> = msgs.iter().filter(|m| m.status == Status::Error).collect();
    if r == Status::Error && errors.is_empty() {
        return Some("Error without a logged message".into());
    }
    let prefix = format!("{func}: ");
    let illegal = format!("illegal call sequence in state {}", f.face().state_name(st));
    match expect {
        Expect::Allowed if r == Status::Error => Some(format!("allowed, but Error: {log}")),
        Expect::Allowed => None,
        Expect::NotProvided => {
            let told = errors
                .iter()
                .any(|m| m.text.starts_with(&prefix) && !m.text.contains("illegal call sequence"));
            (r != Status::Error || !told).then(|| {
                format!("a function not provided must say why with Error, got {r:?}: {log}")
            })
        }
        Expect::Illegal => {
            let named = errors
                .iter()
                .any(|m| m.text.starts_with(&prefix) && m.text.contains(&illegal));
            if r != Status::Error || !named {
                return Some(format!(
                    "forbidden by the standard, expected Error naming the function and the state, got {r:?}: {log}"
                ));
            }
            if st == St::Error {
                return None;
            }
            // ... and the instance is now in the Error state.
            f.log.clear();
            let s = f.step_at(f.t());
            (s != Status::Error || !f.log.text().contains("in state Error"))
                .then(|| format!("not in the Error state afterwards: {}", f.log.text()))
        }
    }
}

/// Fail listing every failed cell of a table of `cells`.
pub fn assert_no_failed_cells(failures: &[String], cells: usize) {
    assert!(
        failures.is_empty(),
        "{} of {cells} cells failed:\n{}",
        failures.len(),
        failures.join("\n")
    );
}

// ----- an instance --------------------------------------------------------------

/// The value types of Get/Set that both faces have (String: no variables).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Ty {
    Real,
    Integer,
    Boolean,
    String,
}

impl Ty {
    pub const ALL: [Ty; 4] = [Ty::Real, Ty::Integer, Ty::Boolean, Ty::String];

    pub fn of(t: VarType) -> Ty {
        match t {
            VarType::Real => Ty::Real,
            VarType::Integer => Ty::Integer,
            VarType::Boolean => Ty::Boolean,
        }
    }

    /// The FMI 2.0 name, as in `Face::func` ("Real", "Integer", ...).
    pub fn op(self) -> &'static str {
        match self {
            Ty::Real => "Real",
            Ty::Integer => "Integer",
            Ty::Boolean => "Boolean",
            Ty::String => "String",
        }
    }

    /// The standard's name of the type in `face`'s messages.
    pub fn name(self, face: Face) -> &'static str {
        match self {
            Ty::Real => face.type_name(VarType::Real),
            Ty::Integer => face.type_name(VarType::Integer),
            Ty::Boolean => face.type_name(VarType::Boolean),
            Ty::String => "String",
        }
    }
}

/// One instance of either face; freed on drop. Time is tracked as start +
/// n h like a careful master.
pub struct Fmu {
    pub api: Api,
    pub which: Which,
    pub c: *mut c_void,
    pub log: Box<Log>,
    /// Kept alive for the whole instance (the FMU copies it anyway).
    callbacks: Box<fmi2CallbackFunctions>,
    pub steps: u64,
    pub h: f64,
    /// FMI 3.0: the stop time `setup` recorded for fmi3EnterInitializationMode.
    stop: Cell<Option<f64>>,
    /// FMI 3.0: terminateSimulation and lastSuccessfulTime of the last fmi3DoStep.
    flags: Cell<(bool, f64)>,
}

unsafe impl Send for Fmu {}

impl Fmu {
    pub fn new(api: Api, which: Which) -> Fmu {
        Fmu::named(api, which, "inst", false)
    }

    pub fn named(api: Api, which: Which, name: &str, logging_on: bool) -> Fmu {
        let log = Box::<Log>::default();
        let callbacks = Box::new(callbacks(&log));
        let name = CString::new(name).unwrap();
        let guid = CString::new(which.guid()).unwrap();
        let env = &*log as *const Log as *mut c_void;
        let c = unsafe {
            match api {
                Api::Fmi2(a) => (a.fmi2Instantiate)(
                    name.as_ptr(),
                    fmi2CoSimulation,
                    guid.as_ptr(),
                    c"file:///tmp".as_ptr(),
                    &*callbacks,
                    fmi2False,
                    logging_on as fmi2Boolean,
                ),
                Api::Fmi3(a) => (a.fmi3InstantiateCoSimulation)(
                    name.as_ptr(),
                    guid.as_ptr(),
                    c"/tmp".as_ptr(),
                    fmi3False,
                    logging_on as fmi3Boolean,
                    fmi3False,
                    fmi3False,
                    null(),
                    0,
                    env,
                    LOG_MESSAGE,
                    None,
                ),
            }
        };
        assert!(
            !c.is_null(),
            "instantiating {} through FMI {} failed: {}",
            which.name(),
            api.face().version(),
            log.text()
        );
        Fmu {
            api,
            which,
            c,
            log,
            callbacks,
            steps: 0,
            h: 1e-3,
            stop: Cell::new(None),
            flags: Cell::new((false, 0.0)),
        }
    }

    pub fn face(&self) -> Face {
        self.api.face()
    }

    /// The exported name of an operation of this face (`Face::func`).
    pub fn func(&self, op: &str) -> String {
        self.face().func(op)
    }

    pub fn vr(&self, name: &str) -> u32 {
        self.which.vr(name)
    }

    // ----- Get and Set, raw -----------------------------------------------------

    /// Get `n` values of type `ty` into `out` (NULL, or room for `n` values
    /// of the face's C type: a `[u64]` buffer fits every type).
    pub unsafe fn get_raw(&self, ty: Ty, vr: *const u32, n: usize, out: *mut c_void) -> Status {
        let c = self.c;
        match self.api {
            Api::Fmi2(a) => match ty {
                Ty::Real => (a.fmi2GetReal)(c, vr, n, out.cast()),
                Ty::Integer => (a.fmi2GetInteger)(c, vr, n, out.cast()),
                Ty::Boolean => (a.fmi2GetBoolean)(c, vr, n, out.cast()),
                Ty::String => (a.fmi2GetString)(c, vr, n, out.cast()),
            },
            Api::Fmi3(a) => match ty {
                Ty::Real => (a.fmi3GetFloat64)(c, vr, n, out.cast(), n),
                Ty::Integer => (a.fmi3GetInt32)(c, vr, n, out.cast(), n),
                Ty::Boolean => (a.fmi3GetBoolean)(c, vr, n, out.cast(), n),
                Ty::String => (a.fmi3GetString)(c, vr, n, out.cast(), n),
            },
        }
    }

    /// Set `n` values of type `ty` from `values` (as `get_raw`).
    pub unsafe fn set_raw(
        &self,
        ty: Ty,
        vr: *const u32,
        n: usize,
        values: *const c_void,
    ) -> Status {
        let c = self.c;
        match self.api {
            Api::Fmi2(a) => match ty {
                Ty::Real => (a.fmi2SetReal)(c, vr, n, values.cast()),
                Ty::Integer => (a.fmi2SetInteger)(c, vr, n, values.cast()),
                Ty::Boolean => (a.fmi2SetBoolean)(c, vr, n, values.cast()),
                Ty::String => (a.fmi2SetString)(c, vr, n, values.cast()),
            },
            Api::Fmi3(a) => match ty {
                Ty::Real => (a.fmi3SetFloat64)(c, vr, n, values.cast(), n),
                Ty::Integer => (a.fmi3SetInt32)(c, vr, n, values.cast(), n),
                Ty::Boolean => (a.fmi3SetBoolean)(c, vr, n, values.cast(), n),
                Ty::String => (a.fmi3SetString)(c, vr, n, values.cast(), n),
            },
        }
    }

    /// Get one value of `vr` as type `ty`, as bits (Real) or the integer
    /// value (Integer, Boolean 0/1); String reads the pointer.
    pub fn get_any(&self, ty: Ty, vr: u32) -> (Status, u64) {
        let mut buf = [0u64; 1];
        let s = unsafe { self.get_raw(ty, &vr, 1, buf.as_mut_ptr().cast()) };
        let v = match (ty, self.face()) {
            (Ty::Real, _) | (Ty::String, _) => buf[0],
            (Ty::Integer, _) | (Ty::Boolean, Face::Fmi2) => buf[0] as u32 as i32 as i64 as u64,
            (Ty::Boolean, Face::Fmi3) => buf[0] as u8 as u64,
        };
        (s, v)
    }

    /// Set one value of `vr` as type `ty`: `x` as a Real, or truncated to
    /// an Integer, or != 0 as a Boolean; String sets "1".
    pub fn set_any(&self, ty: Ty, vr: u32, x: f64) -> Status {
        let one: *const c_char = c"1".as_ptr();
        let (b2, b3) = ((x != 0.0) as fmi2Boolean, (x != 0.0) as fmi3Boolean);
        let i = x as i32;
        unsafe {
            let p: *const c_void = match (ty, self.face()) {
                (Ty::Real, _) => (&x as *const f64).cast(),
                (Ty::Integer, _) => (&i as *const i32).cast(),
                (Ty::Boolean, Face::Fmi2) => (&b2 as *const c_int).cast(),
                (Ty::Boolean, Face::Fmi3) => (&b3 as *const u8).cast(),
                (Ty::String, _) => (&one as *const *const c_char).cast(),
            };
            self.set_raw(ty, &vr, 1, p)
        }
    }

    // ----- Get and Set by name ---------------------------------------------------

    pub fn set(&self, name: &str, value: f64) -> Status {
        self.set_real_vr(self.vr(name), value)
    }

    pub fn set_real_vr(&self, vr: u32, value: f64) -> Status {
        self.set_any(Ty::Real, vr, value)
    }

    pub fn set_int(&self, name: &str, value: i32) -> Status {
        self.set_any(Ty::Integer, self.vr(name), value as f64)
    }

    pub fn set_bool(&self, name: &str, value: bool) -> Status {
        self.set_any(Ty::Boolean, self.vr(name), value as u8 as f64)
    }

    /// Set a parameter by name with the type of its table row.
    pub fn set_param(&self, name: &str, value: f64) -> Status {
        self.set_any(Ty::of(self.which.var(name).ty), self.vr(name), value)
    }

    pub fn get(&self, name: &str) -> f64 {
        let (s, v) = self.get_vr(self.vr(name));
        assert_eq!(s, Status::OK, "get {name}: {}", self.log.text());
        v
    }

    pub fn get_vr(&self, vr: u32) -> (Status, f64) {
        let (s, bits) = self.get_any(Ty::Real, vr);
        (s, f64::from_bits(bits))
    }

    pub fn get_many(&self, vrs: &[u32]) -> Vec<f64> {
        let mut out = vec![f64::NAN; vrs.len()];
        let s = unsafe { self.get_raw(Ty::Real, vrs.as_ptr(), vrs.len(), out.as_mut_ptr().cast()) };
        assert_eq!(s, Status::OK, "get: {}", self.log.text());
        out
    }

    /// Every output as bits, for bitwise comparisons.
    pub fn output_bits(&self) -> Vec<u64> {
        self.get_many(&self.which.outputs())
            .into_iter()
            .map(f64::to_bits)
            .collect()
    }

    // ----- life cycle ------------------------------------------------------------

    /// fmi2SetupExperiment; FMI 3.0 passes the experiment to
    /// fmi3EnterInitializationMode, so there it is recorded for `enter`.
    pub fn setup(&self, stop: Option<f64>) -> Status {
        match self.api {
            Api::Fmi2(a) => unsafe {
                (a.fmi2SetupExperiment)(
                    self.c,
                    fmi2False,
                    0.0,
                    0.0,
                    stop.is_some() as fmi2Boolean,
                    stop.unwrap_or(0.0),
                )
            },
            Api::Fmi3(_) => {
                self.stop.set(stop);
                Status::OK
            }
        }
    }

    pub fn enter(&self) -> Status {
        let stop = self.stop.get();
        unsafe {
            match self.api {
                Api::Fmi2(a) => (a.fmi2EnterInitializationMode)(self.c),
                Api::Fmi3(a) => (a.fmi3EnterInitializationMode)(
                    self.c,
                    fmi3False,
                    0.0,
                    0.0,
                    stop.is_some() as fmi3Boolean,
                    stop.unwrap_or(0.0),
                ),
            }
        }
    }

    pub fn exit(&self) -> Status {
        unsafe {
            match self.api {
                Api::Fmi2(a) => (a.fmi2ExitInitializationMode)(self.c),
                Api::Fmi3(a) => (a.fmi3ExitInitializationMode)(self.c),
            }
        }
    }

    /// Setup, enter, set `params`, exit; asserts every call succeeds.
    pub fn init_with(&mut self, params: &[(&str, f64)]) {
        assert_eq!(self.setup(None), Status::OK, "{}", self.log.text());
        assert_eq!(self.enter(), Status::OK, "{}", self.log.text());
        for &(n, v) in params {
            assert_eq!(
                self.set_param(n, v),
                Status::OK,
                "{n} = {v}: {}",
                self.log.text()
            );
        }
        let s = self.exit();
        assert!(
            matches!(s, Status::OK | Status::Warning),
            "{s:?}: {}",
            self.log.text()
        );
        self.steps = 0;
    }

    pub fn init(&mut self) {
        self.init_with(&[]);
    }

    /// The communication point of the next step.
    pub fn t(&self) -> f64 {
        self.steps as f64 * self.h
    }

    /// One step of `h` from the tracked time; the time advances on OK.
    pub fn step(&mut self) -> Status {
        let s = self.step_at(self.t());
        if s == Status::OK {
            self.steps += 1;
        }
        s
    }

    /// One step of `h` from `t`, whatever the tracked time.
    pub fn step_at(&self, t: f64) -> Status {
        self.do_step(t, self.h)
    }

    /// One step of `h` from `t`. FMI 3.0: the output flags are checked
    /// (never an event or an early return) and kept for `terminated` and
    /// `last_successful_time`.
    pub fn do_step(&self, t: f64, h: f64) -> Status {
        unsafe {
            match self.api {
                Api::Fmi2(a) => (a.fmi2DoStep)(self.c, t, h, fmi2True),
                Api::Fmi3(a) => {
                    let (mut event, mut term, mut early, mut last) = (7u8, 7u8, 7u8, f64::NAN);
                    let s = (a.fmi3DoStep)(
                        self.c, t, h, fmi3False, &mut event, &mut term, &mut early, &mut last,
                    );
                    if matches!(s, Status::OK | Status::Warning | Status::Discard) {
                        assert_eq!(
                            (event, early),
                            (0, 0),
                            "fmi3DoStep: no events, no early return"
                        );
                        assert!(term <= 1, "terminateSimulation = {term}");
                        self.flags.set((term == 1, last));
                    }
                    s
                }
            }
        }
    }

    pub fn terminate(&self) -> Status {
        unsafe {
            match self.api {
                Api::Fmi2(a) => (a.fmi2Terminate)(self.c),
                Api::Fmi3(a) => (a.fmi3Terminate)(self.c),
            }
        }
    }

    pub fn reset(&mut self) -> Status {
        self.steps = 0;
        self.flags.set((false, 0.0));
        unsafe {
            match self.api {
                Api::Fmi2(a) => (a.fmi2Reset)(self.c),
                Api::Fmi3(a) => (a.fmi3Reset)(self.c),
            }
        }
    }

    pub unsafe fn set_debug_logging_raw(
        &self,
        on: bool,
        n: usize,
        categories: *const *const c_char,
    ) -> Status {
        match self.api {
            Api::Fmi2(a) => (a.fmi2SetDebugLogging)(self.c, on as fmi2Boolean, n, categories),
            Api::Fmi3(a) => (a.fmi3SetDebugLogging)(self.c, on as fmi3Boolean, n, categories),
        }
    }

    // ----- FMU state -------------------------------------------------------------

    pub unsafe fn get_state_raw(&self, s: *mut *mut c_void) -> Status {
        match self.api {
            Api::Fmi2(a) => (a.fmi2GetFMUstate)(self.c, s),
            Api::Fmi3(a) => (a.fmi3GetFMUState)(self.c, s),
        }
    }

    pub fn get_state(&self) -> *mut c_void {
        let mut s = null_mut();
        let st = unsafe { self.get_state_raw(&mut s) };
        assert_eq!(st, Status::OK, "get FMU state: {}", self.log.text());
        s
    }

    pub fn set_state(&self, s: *mut c_void) -> Status {
        unsafe {
            match self.api {
                Api::Fmi2(a) => (a.fmi2SetFMUstate)(self.c, s),
                Api::Fmi3(a) => (a.fmi3SetFMUState)(self.c, s),
            }
        }
    }

    pub unsafe fn free_state_raw(&self, s: *mut *mut c_void) -> Status {
        match self.api {
            Api::Fmi2(a) => (a.fmi2FreeFMUstate)(self.c, s),
            Api::Fmi3(a) => (a.fmi3FreeFMUState)(self.c, s),
        }
    }

    pub fn free_state(&self, mut s: *mut c_void) {
        let st = unsafe { self.free_state_raw(&mut s) };
        assert_eq!(st, Status::OK, "free FMU state: {}", self.log.text());
        assert!(s.is_null(), "a freed FMU state is set to NULL");
    }

    pub unsafe fn serialized_size_raw(&self, s: *mut c_void, n: *mut usize) -> Status {
        match self.api {
            Api::Fmi2(a) => (a.fmi2SerializedFMUstateSize)(self.c, s, n),
            Api::Fmi3(a) => (a.fmi3SerializedFMUStateSize)(self.c, s, n),
        }
    }

    pub unsafe fn serialize_raw(&self, s: *mut c_void, buf: *mut u8, n: usize) -> Status {
        match self.api {
            Api::Fmi2(a) => (a.fmi2SerializeFMUstate)(self.c, s, buf.cast(), n),
            Api::Fmi3(a) => (a.fmi3SerializeFMUState)(self.c, s, buf, n),
        }
    }

    pub unsafe fn deserialize_raw(
        &self,
        bytes: *const u8,
        n: usize,
        s: *mut *mut c_void,
    ) -> Status {
        match self.api {
            Api::Fmi2(a) => (a.fmi2DeSerializeFMUstate)(self.c, bytes.cast(), n, s),
            Api::Fmi3(a) => (a.fmi3DeserializeFMUState)(self.c, bytes, n, s),
        }
    }

    pub fn serialize(&self, s: *mut c_void) -> Vec<u8> {
        let mut n = 0usize;
        let st = unsafe { self.serialized_size_raw(s, &mut n) };
        assert_eq!(st, Status::OK, "{}", self.log.text());
        let mut buf = vec![0u8; n];
        let st = unsafe { self.serialize_raw(s, buf.as_mut_ptr(), n) };
        assert_eq!(st, Status::OK, "{}", self.log.text());
        buf
    }

    /// Deserialize into a new state.
    pub fn deserialize(&self, bytes: &[u8]) -> (Status, *mut c_void) {
        let mut s = null_mut();
        let st = unsafe { self.deserialize_raw(bytes.as_ptr(), bytes.len(), &mut s) };
        (st, s)
    }

    // ----- after a step ------------------------------------------------------------

    /// fmi2GetRealStatus(fmi2LastSuccessfulTime); FMI 3.0: the
    /// lastSuccessfulTime of the last fmi3DoStep.
    pub fn last_successful_time(&self) -> (Status, f64) {
        match self.api {
            Api::Fmi2(a) => {
                let mut t = f64::NAN;
                let s = unsafe { (a.fmi2GetRealStatus)(self.c, fmi2LastSuccessfulTime, &mut t) };
                (s, t)
            }
            Api::Fmi3(_) => (Status::OK, self.flags.get().1),
        }
    }

    /// fmi2GetBooleanStatus(fmi2Terminated); FMI 3.0: the
    /// terminateSimulation of the last fmi3DoStep.
    pub fn terminated(&self) -> (Status, bool) {
        match self.api {
            Api::Fmi2(a) => {
                let mut b: c_int = -1;
                let s = unsafe { (a.fmi2GetBooleanStatus)(self.c, fmi2Terminated, &mut b) };
                (s, b != 0)
            }
            Api::Fmi3(_) => (Status::OK, self.flags.get().0),
        }
    }
}

impl Drop for Fmu {
    fn drop(&mut self) {
        unsafe { self.api.free_instance(self.c) }
    }
}

/// Process resident set size in bytes (Linux).
pub fn rss_bytes() -> usize {
    let s = std::fs::read_to_string("/proc/self/statm").unwrap_or_default();
    let pages: usize = s
        .split_whitespace()
        .nth(1)
        .and_then(|x| x.parse().ok())
        .unwrap_or(0);
    pages * 4096
}

/// For each `fn name(face: Face)` given, a module `name` with the tests
/// `fmi2` and `fmi3`: one body, run on both faces.
#[allow(unused_macros)]
macro_rules! on_both_faces {
    ($($name:ident),* $(,)?) => {$(
        mod $name {
            #[test]
            fn fmi2() {
                super::$name(super::Face::Fmi2)
            }
            #[test]
            fn fmi3() {
                super::$name(super::Face::Fmi3)
            }
        }
    )*};
}
#[allow(unused_imports)]
pub(crate) use on_both_faces;
