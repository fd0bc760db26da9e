//! Shared by the robustness tests: the FMI 2.0 C API as a table of function
//! pointers (taken from the rlib's exports or from a dlopen'ed
//! libeha_fmu.so), a collecting logger and a thin instance wrapper that
//! addresses variables by name.
#![allow(dead_code, non_snake_case, clippy::missing_safety_doc)]

use std::ffi::{CStr, CString};
use std::os::raw::{c_char, c_int, c_void};
use std::sync::Mutex;

use eha_fmu::fmi::fmi2::exports;
use eha_fmu::fmi::fmi2::types::*;
use eha_fmu::fmi::model::{ModelInfo, VarType, Variable};

// ----- the API ----------------------------------------------------------------

macro_rules! api {
    ($( $field:ident : $sym:literal = fn($($arg:ty),*) $(-> $ret:ty)? ;)*) => {
        /// Every FMI 2.0 common and Co-Simulation function.
        #[derive(Clone, Copy)]
        pub struct Api {
            $( pub $field: unsafe extern "C" fn($($arg),*) $(-> $ret)?, )*
        }

        impl Api {
            /// The functions of the rlib this test is linked with.
            pub fn rlib() -> Api {
                Api { $( $field: exports::$field, )* }
            }

            /// The functions of a library opened with dlopen.
            ///
            /// # Safety
            /// `handle` must come from dlopen and stay open while the Api is used.
            pub unsafe fn from_handle(handle: *mut c_void) -> Result<Api, String> {
                Ok(Api { $( $field: {
                    let p = libc::dlsym(handle, concat!($sym, "\0").as_ptr() as *const c_char);
                    if p.is_null() {
                        return Err(format!("symbol {} not found", $sym));
                    }
                    std::mem::transmute::<*mut c_void, unsafe extern "C" fn($($arg),*) $(-> $ret)?>(p)
                }, )* })
            }
        }

        /// The exported symbol names, in the order of the standard's headers.
        pub const SYMBOLS: &[&str] = &[$($sym),*];
    };
}

api! {
    fmi2GetTypesPlatform: "fmi2GetTypesPlatform" = fn() -> *const fmi2Char;
    fmi2GetVersion: "fmi2GetVersion" = fn() -> *const fmi2Char;
    fmi2SetDebugLogging: "fmi2SetDebugLogging" = fn(fmi2Component, fmi2Boolean, usize, *const fmi2String) -> fmi2Status;
    fmi2Instantiate: "fmi2Instantiate" = fn(fmi2String, fmi2Type, fmi2String, fmi2String, *const fmi2CallbackFunctions, fmi2Boolean, fmi2Boolean) -> fmi2Component;
    fmi2FreeInstance: "fmi2FreeInstance" = fn(fmi2Component);
    fmi2SetupExperiment: "fmi2SetupExperiment" = fn(fmi2Component, fmi2Boolean, fmi2Real, fmi2Real, fmi2Boolean, fmi2Real) -> fmi2Status;
    fmi2EnterInitializationMode: "fmi2EnterInitializationMode" = fn(fmi2Component) -> fmi2Status;
    fmi2ExitInitializationMode: "fmi2ExitInitializationMode" = fn(fmi2Component) -> fmi2Status;
    fmi2Terminate: "fmi2Terminate" = fn(fmi2Component) -> fmi2Status;
    fmi2Reset: "fmi2Reset" = fn(fmi2Component) -> fmi2Status;
    fmi2GetReal: "fmi2GetReal" = fn(fmi2Component, *const fmi2ValueReference, usize, *mut fmi2Real) -> fmi2Status;
    fmi2GetInteger: "fmi2GetInteger" = fn(fmi2Component, *const fmi2ValueReference, usize, *mut fmi2Integer) -> fmi2Status;
    fmi2GetBoolean: "fmi2GetBoolean" = fn(fmi2Component, *const fmi2ValueReference, usize, *mut fmi2Boolean) -> fmi2Status;
    fmi2GetString: "fmi2GetString" = fn(fmi2Component, *const fmi2ValueReference, usize, *mut fmi2String) -> fmi2Status;
    fmi2SetReal: "fmi2SetReal" = fn(fmi2Component, *const fmi2ValueReference, usize, *const fmi2Real) -> fmi2Status;
    fmi2SetInteger: "fmi2SetInteger" = fn(fmi2Component, *const fmi2ValueReference, usize, *const fmi2Integer) -> fmi2Status;
    fmi2SetBoolean: "fmi2SetBoolean" = fn(fmi2Component, *const fmi2ValueReference, usize, *const fmi2Boolean) -> fmi2Status;
    fmi2SetString: "fmi2SetString" = fn(fmi2Component, *const fmi2ValueReference, usize, *const fmi2String) -> fmi2Status;
    fmi2GetFMUstate: "fmi2GetFMUstate" = fn(fmi2Component, *mut fmi2FMUstate) -> fmi2Status;
    fmi2SetFMUstate: "fmi2SetFMUstate" = fn(fmi2Component, fmi2FMUstate) -> fmi2Status;
    fmi2FreeFMUstate: "fmi2FreeFMUstate" = fn(fmi2Component, *mut fmi2FMUstate) -> fmi2Status;
    fmi2SerializedFMUstateSize: "fmi2SerializedFMUstateSize" = fn(fmi2Component, fmi2FMUstate, *mut usize) -> fmi2Status;
    fmi2SerializeFMUstate: "fmi2SerializeFMUstate" = fn(fmi2Component, fmi2FMUstate, *mut fmi2Byte, usize) -> fmi2Status;
    fmi2DeSerializeFMUstate: "fmi2DeSerializeFMUstate" = fn(fmi2Component, *const fmi2Byte, usize, *mut fmi2FMUstate) -> fmi2Status;
    fmi2GetDirectionalDerivative: "fmi2GetDirectionalDerivative" = fn(fmi2Component, *const fmi2ValueReference, usize, *const fmi2ValueReference, usize, *const fmi2Real, *mut fmi2Real) -> fmi2Status;
    fmi2SetRealInputDerivatives: "fmi2SetRealInputDerivatives" = fn(fmi2Component, *const fmi2ValueReference, usize, *const fmi2Integer, *const fmi2Real) -> fmi2Status;
    fmi2GetRealOutputDerivatives: "fmi2GetRealOutputDerivatives" = fn(fmi2Component, *const fmi2ValueReference, usize, *const fmi2Integer, *mut fmi2Real) -> fmi2Status;
    fmi2DoStep: "fmi2DoStep" = fn(fmi2Component, fmi2Real, fmi2Real, fmi2Boolean) -> fmi2Status;
    fmi2CancelStep: "fmi2CancelStep" = fn(fmi2Component) -> fmi2Status;
    fmi2GetStatus: "fmi2GetStatus" = fn(fmi2Component, fmi2StatusKind, *mut fmi2Status) -> fmi2Status;
    fmi2GetRealStatus: "fmi2GetRealStatus" = fn(fmi2Component, fmi2StatusKind, *mut fmi2Real) -> fmi2Status;
    fmi2GetIntegerStatus: "fmi2GetIntegerStatus" = fn(fmi2Component, fmi2StatusKind, *mut fmi2Integer) -> fmi2Status;
    fmi2GetBooleanStatus: "fmi2GetBooleanStatus" = fn(fmi2Component, fmi2StatusKind, *mut fmi2Boolean) -> fmi2Status;
    fmi2GetStringStatus: "fmi2GetStringStatus" = fn(fmi2Component, fmi2StatusKind, *mut fmi2String) -> fmi2Status;
}

// ----- the built library ----------------------------------------------------------

/// The FMU library built with this test binary: Cargo compiles the library
/// target with all its crate types, so the cdylib lies next to the test
/// executable (target/<profile>/deps/) on a fresh clone after a plain
/// `cargo test`; otherwise target/release/libeha_fmu.so from
/// scripts/build_fmus.sh.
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

/// A dlopen'ed copy of the FMU library; dlclose on drop.
pub struct Library {
    pub handle: *mut c_void,
    pub api: Api,
}

unsafe impl Send for Library {}
unsafe impl Sync for Library {}

impl Library {
    pub fn open() -> Library {
        let path = so_path();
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
            let api =
                Api::from_handle(handle).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
            Library { handle, api }
        }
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
}

pub const BOTH: [Which; 2] = [Which::Controller, Which::Plant];

impl Which {
    pub fn info(self) -> &'static ModelInfo {
        match self {
            Which::Controller => &eha_fmu::fmus::controller::INFO,
            Which::Plant => &eha_fmu::fmus::plant::INFO,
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

    /// The outputs, in table order.
    pub fn outputs(self) -> Vec<u32> {
        self.variables()
            .iter()
            .filter(|v| v.causality == eha_fmu::fmi::Causality::Output)
            .map(|v| v.vr)
            .collect()
    }

    /// An input that is always settable (z_pos / u).
    pub fn an_input(self) -> &'static str {
        match self {
            Which::Controller => "z_pos",
            Which::Plant => "u",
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
    pub status: fmi2Status,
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
            .filter(|m| m.status == fmi2Error)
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

/// Callbacks that collect into `log`. The logger is C-variadic in the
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

// ----- an instance --------------------------------------------------------------

/// One instance; freed on drop. Time is tracked as start + n h like a careful
/// master.
pub struct Fmu {
    pub api: Api,
    pub which: Which,
    pub c: fmi2Component,
    pub log: Box<Log>,
    /// Kept alive for the whole instance (the FMU copies it anyway).
    callbacks: Box<fmi2CallbackFunctions>,
    pub steps: u64,
    pub h: f64,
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
        let c = unsafe {
            (api.fmi2Instantiate)(
                name.as_ptr(),
                fmi2CoSimulation,
                guid.as_ptr(),
                c"file:///tmp".as_ptr(),
                &*callbacks,
                fmi2False,
                logging_on as fmi2Boolean,
            )
        };
        assert!(
            !c.is_null(),
            "fmi2Instantiate({}) failed: {}",
            which.name(),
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
        }
    }

    pub fn vr(&self, name: &str) -> u32 {
        self.which.vr(name)
    }

    pub fn set(&self, name: &str, value: f64) -> fmi2Status {
        self.set_real_vr(self.vr(name), value)
    }

    pub fn set_real_vr(&self, vr: u32, value: f64) -> fmi2Status {
        unsafe { (self.api.fmi2SetReal)(self.c, &vr, 1, &value) }
    }

    pub fn set_int(&self, name: &str, value: i32) -> fmi2Status {
        let vr = self.vr(name);
        unsafe { (self.api.fmi2SetInteger)(self.c, &vr, 1, &value) }
    }

    pub fn set_bool(&self, name: &str, value: bool) -> fmi2Status {
        let vr = self.vr(name);
        let v = value as fmi2Boolean;
        unsafe { (self.api.fmi2SetBoolean)(self.c, &vr, 1, &v) }
    }

    /// Set a parameter by name with the type of its table row.
    pub fn set_param(&self, name: &str, value: f64) -> fmi2Status {
        match self.which.var(name).ty {
            VarType::Real => self.set(name, value),
            VarType::Integer => self.set_int(name, value as i32),
            VarType::Boolean => self.set_bool(name, value != 0.0),
        }
    }

    pub fn get(&self, name: &str) -> f64 {
        let (s, v) = self.get_vr(self.vr(name));
        assert_eq!(s, fmi2OK, "fmi2GetReal({name}): {}", self.log.text());
        v
    }

    pub fn get_vr(&self, vr: u32) -> (fmi2Status, f64) {
        let mut v = f64::NAN;
        let s = unsafe { (self.api.fmi2GetReal)(self.c, &vr, 1, &mut v) };
        (s, v)
    }

    pub fn get_many(&self, vrs: &[u32]) -> Vec<f64> {
        let mut out = vec![f64::NAN; vrs.len()];
        let s =
            unsafe { (self.api.fmi2GetReal)(self.c, vrs.as_ptr(), vrs.len(), out.as_mut_ptr()) };
        assert_eq!(s, fmi2OK, "fmi2GetReal: {}", self.log.text());
        out
    }

    /// Every output as bits, for bitwise comparisons.
    pub fn output_bits(&self) -> Vec<u64> {
        self.get_many(&self.which.outputs())
            .into_iter()
            .map(f64::to_bits)
            .collect()
    }

    pub fn setup(&self, stop: Option<f64>) -> fmi2Status {
        unsafe {
            (self.api.fmi2SetupExperiment)(
                self.c,
                fmi2False,
                0.0,
                0.0,
                stop.is_some() as fmi2Boolean,
                stop.unwrap_or(0.0),
            )
        }
    }

    pub fn enter(&self) -> fmi2Status {
        unsafe { (self.api.fmi2EnterInitializationMode)(self.c) }
    }

    pub fn exit(&self) -> fmi2Status {
        unsafe { (self.api.fmi2ExitInitializationMode)(self.c) }
    }

    /// Setup, enter, set `params`, exit; asserts every call succeeds.
    pub fn init_with(&mut self, params: &[(&str, f64)]) {
        assert_eq!(self.setup(None), fmi2OK, "{}", self.log.text());
        assert_eq!(self.enter(), fmi2OK, "{}", self.log.text());
        for &(n, v) in params {
            assert_eq!(
                self.set_param(n, v),
                fmi2OK,
                "{n} = {v}: {}",
                self.log.text()
            );
        }
        let s = self.exit();
        assert!(
            matches!(s, fmi2OK | fmi2Warning),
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
    pub fn step(&mut self) -> fmi2Status {
        let s = unsafe { (self.api.fmi2DoStep)(self.c, self.t(), self.h, fmi2True) };
        if s == fmi2OK {
            self.steps += 1;
        }
        s
    }

    /// One step of `h` from `t`, whatever the tracked time.
    pub fn step_at(&self, t: f64) -> fmi2Status {
        unsafe { (self.api.fmi2DoStep)(self.c, t, self.h, fmi2True) }
    }

    pub fn terminate(&self) -> fmi2Status {
        unsafe { (self.api.fmi2Terminate)(self.c) }
    }

    pub fn reset(&mut self) -> fmi2Status {
        self.steps = 0;
        unsafe { (self.api.fmi2Reset)(self.c) }
    }

    pub fn get_state(&self) -> fmi2FMUstate {
        let mut s: fmi2FMUstate = std::ptr::null_mut();
        let st = unsafe { (self.api.fmi2GetFMUstate)(self.c, &mut s) };
        assert_eq!(st, fmi2OK, "fmi2GetFMUstate: {}", self.log.text());
        s
    }

    pub fn set_state(&self, s: fmi2FMUstate) -> fmi2Status {
        unsafe { (self.api.fmi2SetFMUstate)(self.c, s) }
    }

    pub fn free_state(&self, mut s: fmi2FMUstate) {
        let st = unsafe { (self.api.fmi2FreeFMUstate)(self.c, &mut s) };
        assert_eq!(st, fmi2OK, "fmi2FreeFMUstate: {}", self.log.text());
    }

    pub fn serialize(&self, s: fmi2FMUstate) -> Vec<u8> {
        let mut n = 0usize;
        let st = unsafe { (self.api.fmi2SerializedFMUstateSize)(self.c, s, &mut n) };
        assert_eq!(st, fmi2OK, "{}", self.log.text());
        let mut buf = vec![0u8; n];
        let st = unsafe {
            (self.api.fmi2SerializeFMUstate)(self.c, s, buf.as_mut_ptr() as *mut fmi2Byte, n)
        };
        assert_eq!(st, fmi2OK, "{}", self.log.text());
        buf
    }

    /// fmi2DeSerializeFMUstate into a new state.
    pub fn deserialize(&self, bytes: &[u8]) -> (fmi2Status, fmi2FMUstate) {
        let mut s: fmi2FMUstate = std::ptr::null_mut();
        let st = unsafe {
            (self.api.fmi2DeSerializeFMUstate)(
                self.c,
                bytes.as_ptr() as *const fmi2Byte,
                bytes.len(),
                &mut s,
            )
        };
        (st, s)
    }

    pub fn last_successful_time(&self) -> (fmi2Status, f64) {
        let mut t = f64::NAN;
        let s = unsafe { (self.api.fmi2GetRealStatus)(self.c, fmi2LastSuccessfulTime, &mut t) };
        (s, t)
    }

    pub fn terminated(&self) -> (fmi2Status, bool) {
        let mut b: c_int = -1;
        let s = unsafe { (self.api.fmi2GetBooleanStatus)(self.c, fmi2Terminated, &mut b) };
        (s, b != 0)
    }
}

impl Drop for Fmu {
    fn drop(&mut self) {
        unsafe { (self.api.fmi2FreeInstance)(self.c) }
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
