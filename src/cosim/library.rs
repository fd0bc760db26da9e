//! The project's own FMU loader: an FMU archive unzipped once into a
//! private folder, its modelDescription.xml read, its platform binary
//! opened with dlopen, and the FMI 2.0 (section 4) or FMI 3.0 (section 4)
//! Co-Simulation functions called through the C ABI. Every call returns a
//! Result whose error names the function and the FMU; nothing panics, and
//! the callbacks the FMU calls catch everything.

use super::description::{Description, FmiVersion};
use std::cell::RefCell;
use std::ffi::{c_char, c_int, c_uint, c_void, CStr, CString};
use std::path::{Path, PathBuf};

pub type Vr = c_uint;

/// FMI status codes, the same numbers in both standards (fmi2Status,
/// fmi3Status): OK, Warning, Discard, Error, Fatal (FMI 2.0: Pending).
pub const STATUS: [&str; 6] = ["ok", "warning", "discard", "error", "fatal", "pending"];

fn status_name(s: c_int) -> String {
    usize::try_from(s)
        .ok()
        .and_then(|i| STATUS.get(i))
        .map_or_else(|| format!("status {s}"), |n| n.to_string())
}

// ----- FMI 2.0 (fmi2FunctionTypes.h, written from the standard's text) -----

type Fmi2Component = *mut c_void;
/// fmi2CallbackLogger is variadic in C; passed as a pointer to a function of
/// the fixed arguments only, which the x86-64 and AArch64 conventions make
/// compatible for a callee that reads no variadic argument.
type Fmi2Logger =
    unsafe extern "C" fn(*mut c_void, *const c_char, c_int, *const c_char, *const c_char);

#[repr(C)]
struct Fmi2Callbacks {
    logger: Fmi2Logger,
    allocate_memory: unsafe extern "C" fn(usize, usize) -> *mut c_void,
    free_memory: unsafe extern "C" fn(*mut c_void),
    step_finished: *const c_void,
    component_environment: *mut c_void,
}

struct Fmi2Api {
    instantiate: unsafe extern "C" fn(
        *const c_char,
        c_int,
        *const c_char,
        *const c_char,
        *const Fmi2Callbacks,
        c_int,
        c_int,
    ) -> Fmi2Component,
    free_instance: unsafe extern "C" fn(Fmi2Component),
    setup_experiment: unsafe extern "C" fn(Fmi2Component, c_int, f64, f64, c_int, f64) -> c_int,
    enter_initialization_mode: unsafe extern "C" fn(Fmi2Component) -> c_int,
    exit_initialization_mode: unsafe extern "C" fn(Fmi2Component) -> c_int,
    terminate: unsafe extern "C" fn(Fmi2Component) -> c_int,
    get_real: unsafe extern "C" fn(Fmi2Component, *const Vr, usize, *mut f64) -> c_int,
    set_real: unsafe extern "C" fn(Fmi2Component, *const Vr, usize, *const f64) -> c_int,
    get_integer: unsafe extern "C" fn(Fmi2Component, *const Vr, usize, *mut c_int) -> c_int,
    set_integer: unsafe extern "C" fn(Fmi2Component, *const Vr, usize, *const c_int) -> c_int,
    get_boolean: unsafe extern "C" fn(Fmi2Component, *const Vr, usize, *mut c_int) -> c_int,
    set_boolean: unsafe extern "C" fn(Fmi2Component, *const Vr, usize, *const c_int) -> c_int,
    do_step: unsafe extern "C" fn(Fmi2Component, f64, f64, c_int) -> c_int,
}

// ----- FMI 3.0 (fmi3FunctionTypes.h, written from the standard's text) -----

type Fmi3Instance = *mut c_void;
type Fmi3Logger = unsafe extern "C" fn(*mut c_void, c_int, *const c_char, *const c_char);

struct Fmi3Api {
    instantiate: unsafe extern "C" fn(
        *const c_char,
        *const c_char,
        *const c_char,
        bool,
        bool,
        bool,
        bool,
        *const Vr,
        usize,
        *mut c_void,
        Option<Fmi3Logger>,
        *const c_void,
    ) -> Fmi3Instance,
    free_instance: unsafe extern "C" fn(Fmi3Instance),
    enter_initialization_mode:
        unsafe extern "C" fn(Fmi3Instance, bool, f64, f64, bool, f64) -> c_int,
    exit_initialization_mode: unsafe extern "C" fn(Fmi3Instance) -> c_int,
    terminate: unsafe extern "C" fn(Fmi3Instance) -> c_int,
    get_float64: unsafe extern "C" fn(Fmi3Instance, *const Vr, usize, *mut f64, usize) -> c_int,
    set_float64: unsafe extern "C" fn(Fmi3Instance, *const Vr, usize, *const f64, usize) -> c_int,
    get_int32: unsafe extern "C" fn(Fmi3Instance, *const Vr, usize, *mut i32, usize) -> c_int,
    set_int32: unsafe extern "C" fn(Fmi3Instance, *const Vr, usize, *const i32, usize) -> c_int,
    get_boolean: unsafe extern "C" fn(Fmi3Instance, *const Vr, usize, *mut bool, usize) -> c_int,
    set_boolean: unsafe extern "C" fn(Fmi3Instance, *const Vr, usize, *const bool, usize) -> c_int,
    #[allow(clippy::type_complexity)]
    do_step: unsafe extern "C" fn(
        Fmi3Instance,
        f64,
        f64,
        bool,
        *mut bool,
        *mut bool,
        *mut bool,
        *mut f64,
    ) -> c_int,
}

enum Api {
    V2(Fmi2Api),
    V3(Fmi3Api),
}

/// The platform folder of binaries/ (FMI 2.0 section 2.1, FMI 3.0 2.5.1.1).
fn platform_folder(version: FmiVersion) -> Result<&'static str, String> {
    let (os, arch) = (std::env::consts::OS, std::env::consts::ARCH);
    Ok(match (version, os, arch) {
        (FmiVersion::V2, "linux", "x86_64") => "linux64",
        (FmiVersion::V3, "linux", "x86_64") => "x86_64-linux",
        (_, "linux", "aarch64") => "aarch64-linux",
        (FmiVersion::V2, "macos", "x86_64") => "darwin64",
        (FmiVersion::V3, "macos", "x86_64") => "x86_64-darwin",
        (_, "macos", "aarch64") => "aarch64-darwin",
        _ => return Err(format!("no FMU platform folder for {arch} {os}")),
    })
}

/// A unique private folder under the system's temporary directory.
fn private_dir() -> Result<PathBuf, String> {
    use std::sync::atomic::{AtomicUsize, Ordering};
    static N: AtomicUsize = AtomicUsize::new(0);
    let n = N.fetch_add(1, Ordering::Relaxed);
    let d = std::env::temp_dir().join(format!("eha-cosim-{}-{n}", std::process::id()));
    std::fs::create_dir_all(&d).map_err(|e| format!("{}: {e}", d.display()))?;
    Ok(d)
}

/// Unzip what a master on this platform reads: modelDescription.xml,
/// resources/ and binaries/<this platform>/ (the other platforms' binaries,
/// most of a multi-platform FMU, are skipped).
fn unzip(fmu: &Path, dir: &Path) -> Result<(), String> {
    let f = std::fs::File::open(fmu).map_err(|e| format!("{}: {e}", fmu.display()))?;
    let mut z = zip::ZipArchive::new(std::io::BufReader::new(f))
        .map_err(|e| format!("{} is not an FMU (zip) archive: {e}", fmu.display()))?;
    let wanted: Vec<String> = [FmiVersion::V2, FmiVersion::V3]
        .iter()
        .filter_map(|v| platform_folder(*v).ok())
        .map(|p| format!("binaries/{p}/"))
        .collect();
    for i in 0..z.len() {
        let mut e = z
            .by_index(i)
            .map_err(|e| format!("{}: cannot unzip: {e}", fmu.display()))?;
        let Some(rel) = e.enclosed_name() else {
            return Err(format!(
                "{}: entry {} leaves the archive's folder",
                fmu.display(),
                e.name()
            ));
        };
        let name = rel.to_string_lossy().replace('\\', "/");
        let keep = name == "modelDescription.xml"
            || name.starts_with("resources/")
            || wanted.iter().any(|w| name.starts_with(w.as_str()));
        if !keep || e.is_dir() {
            continue;
        }
        let out = dir.join(&rel);
        if let Some(parent) = out.parent() {
            std::fs::create_dir_all(parent).map_err(|e| format!("{}: {e}", parent.display()))?;
        }
        let mut w = std::fs::File::create(&out).map_err(|e| format!("{}: {e}", out.display()))?;
        std::io::copy(&mut e, &mut w)
            .map_err(|e| format!("{}: cannot unzip {name}: {e}", fmu.display()))?;
    }
    // resources/ exists for every FMU (its URI is passed at instantiation)
    let _ = std::fs::create_dir_all(dir.join("resources"));
    Ok(())
}

/// An FMU unzipped and its binary loaded: instantiate it any number of times.
pub struct Fmu {
    pub path: PathBuf,
    pub md: Description,
    dir: PathBuf,
    /// Whether `dir` is this loader's private folder (removed on drop).
    owned: bool,
    api: Api,
}

unsafe fn symbol<T: Copy>(handle: *mut c_void, name: &str, lib: &Path) -> Result<T, String> {
    let c = CString::new(name).map_err(|e| e.to_string())?;
    let p = libc::dlsym(handle, c.as_ptr());
    if p.is_null() {
        return Err(format!("{}: no function {name}", lib.display()));
    }
    Ok(std::mem::transmute_copy(&p))
}

impl Fmu {
    /// Unzip `path`, read its modelDescription.xml, refuse anything but a
    /// Co-Simulation FMU of FMI 2.0 or 3.0, and load its binary.
    pub fn load(path: &Path) -> Result<Fmu, String> {
        let dir = private_dir()?;
        let fmu = Self::load_into(path, &dir);
        if fmu.is_err() {
            let _ = std::fs::remove_dir_all(&dir);
        }
        fmu
    }

    fn load_into(path: &Path, dir: &Path) -> Result<Fmu, String> {
        unzip(path, dir)?;
        let md_path = dir.join("modelDescription.xml");
        let xml = std::fs::read_to_string(&md_path)
            .map_err(|e| format!("{}: no modelDescription.xml ({e})", path.display()))?;
        let md = Description::parse(&xml).map_err(|e| format!("{}: {e}", path.display()))?;
        let id = md.co_simulation(path)?.to_string();
        let lib = dir
            .join("binaries")
            .join(platform_folder(md.version)?)
            .join(format!("{id}{}", std::env::consts::DLL_SUFFIX));
        if !lib.exists() {
            return Err(format!(
                "{}: no binary for this platform ({} missing)",
                path.display(),
                lib.strip_prefix(dir).unwrap_or(&lib).display()
            ));
        }
        Self::open(path, &lib, md, dir, true)
    }

    /// A binary outside any archive with its description, e.g. a library
    /// Cargo built and modelDescription/*.xml (benches/fmi_master.rs); its
    /// folder is the resource folder's parent, and nothing is removed.
    pub fn from_parts(lib: &Path, md: Description) -> Result<Fmu, String> {
        let dir = lib
            .parent()
            .ok_or_else(|| format!("{}: no folder", lib.display()))?;
        Self::open(lib, lib, md, dir, false)
    }

    fn open(
        path: &Path,
        lib: &Path,
        md: Description,
        dir: &Path,
        owned: bool,
    ) -> Result<Fmu, String> {
        let c = CString::new(lib.to_string_lossy().as_bytes()).map_err(|e| e.to_string())?;
        // SAFETY: dlopen of a path; the handle stays open for the process
        // (an FMU's library may keep thread-local state a dlclose would
        // tear down under its feet).
        let h = unsafe { libc::dlopen(c.as_ptr(), libc::RTLD_NOW | libc::RTLD_LOCAL) };
        if h.is_null() {
            let why = unsafe { CStr::from_ptr(libc::dlerror()) }.to_string_lossy();
            return Err(format!("{}: dlopen: {why}", path.display()));
        }
        // SAFETY: the symbols have the types the standard declares.
        let api = unsafe {
            match md.version {
                FmiVersion::V2 => Api::V2(Fmi2Api {
                    instantiate: symbol(h, "fmi2Instantiate", lib)?,
                    free_instance: symbol(h, "fmi2FreeInstance", lib)?,
                    setup_experiment: symbol(h, "fmi2SetupExperiment", lib)?,
                    enter_initialization_mode: symbol(h, "fmi2EnterInitializationMode", lib)?,
                    exit_initialization_mode: symbol(h, "fmi2ExitInitializationMode", lib)?,
                    terminate: symbol(h, "fmi2Terminate", lib)?,
                    get_real: symbol(h, "fmi2GetReal", lib)?,
                    set_real: symbol(h, "fmi2SetReal", lib)?,
                    get_integer: symbol(h, "fmi2GetInteger", lib)?,
                    set_integer: symbol(h, "fmi2SetInteger", lib)?,
                    get_boolean: symbol(h, "fmi2GetBoolean", lib)?,
                    set_boolean: symbol(h, "fmi2SetBoolean", lib)?,
                    do_step: symbol(h, "fmi2DoStep", lib)?,
                }),
                FmiVersion::V3 => Api::V3(Fmi3Api {
                    instantiate: symbol(h, "fmi3InstantiateCoSimulation", lib)?,
                    free_instance: symbol(h, "fmi3FreeInstance", lib)?,
                    enter_initialization_mode: symbol(h, "fmi3EnterInitializationMode", lib)?,
                    exit_initialization_mode: symbol(h, "fmi3ExitInitializationMode", lib)?,
                    terminate: symbol(h, "fmi3Terminate", lib)?,
                    get_float64: symbol(h, "fmi3GetFloat64", lib)?,
                    set_float64: symbol(h, "fmi3SetFloat64", lib)?,
                    get_int32: symbol(h, "fmi3GetInt32", lib)?,
                    set_int32: symbol(h, "fmi3SetInt32", lib)?,
                    get_boolean: symbol(h, "fmi3GetBoolean", lib)?,
                    set_boolean: symbol(h, "fmi3SetBoolean", lib)?,
                    do_step: symbol(h, "fmi3DoStep", lib)?,
                }),
            }
        };
        Ok(Fmu {
            path: path.to_path_buf(),
            md,
            dir: dir.to_path_buf(),
            owned,
            api,
        })
    }

    /// A new instance, in initialization mode from start time 0 (FMI 2.0:
    /// fmi2Instantiate, fmi2SetupExperiment without tolerance or stop time,
    /// fmi2EnterInitializationMode; FMI 3.0: fmi3InstantiateCoSimulation,
    /// fmi3EnterInitializationMode), as fmpy's FMU2Slave does it.
    pub fn instantiate(&self, name: &str) -> Result<Instance<'_>, String> {
        let log = Box::new(Log {
            messages: RefCell::new(Vec::new()),
        });
        let env = &*log as *const Log as *mut c_void;
        let name_c = CString::new(name).map_err(|e| e.to_string())?;
        let token = CString::new(self.md.token.as_str()).map_err(|e| e.to_string())?;
        let resources = self.dir.join("resources");
        let mut inst = Instance {
            fmu: self,
            handle: std::ptr::null_mut(),
            log,
            callbacks: None,
            terminated: false,
        };
        match &self.api {
            Api::V2(a) => {
                let uri = CString::new(format!("file://{}/", resources.display()))
                    .map_err(|e| e.to_string())?;
                // fmi2CallbackFunctions must outlive the instance (2.1.5).
                let cb = Box::new(Fmi2Callbacks {
                    logger: fmi2_logger,
                    allocate_memory: allocate,
                    free_memory: release,
                    step_finished: std::ptr::null(),
                    component_environment: env,
                });
                // SAFETY: valid C strings and a callbacks struct owned by the instance.
                inst.handle = unsafe {
                    (a.instantiate)(
                        name_c.as_ptr(),
                        1, // fmi2CoSimulation
                        token.as_ptr(),
                        uri.as_ptr(),
                        &*cb,
                        0,
                        0,
                    )
                };
                inst.callbacks = Some(cb);
                if inst.handle.is_null() {
                    return Err(inst.failure("fmi2Instantiate", "returned NULL"));
                }
                let st = unsafe { (a.setup_experiment)(inst.handle, 0, 0.0, 0.0, 0, 0.0) };
                inst.check(st, "fmi2SetupExperiment")?;
                let st = unsafe { (a.enter_initialization_mode)(inst.handle) };
                inst.check(st, "fmi2EnterInitializationMode")?;
            }
            Api::V3(a) => {
                let path =
                    CString::new(format!("{}/", resources.display())).map_err(|e| e.to_string())?;
                // SAFETY: valid C strings; the environment outlives the instance.
                inst.handle = unsafe {
                    (a.instantiate)(
                        name_c.as_ptr(),
                        token.as_ptr(),
                        path.as_ptr(),
                        false,
                        false,
                        false,
                        false,
                        std::ptr::null(),
                        0,
                        env,
                        Some(fmi3_logger),
                        std::ptr::null(),
                    )
                };
                if inst.handle.is_null() {
                    return Err(inst.failure("fmi3InstantiateCoSimulation", "returned NULL"));
                }
                let st = unsafe {
                    (a.enter_initialization_mode)(inst.handle, false, 0.0, 0.0, false, 0.0)
                };
                inst.check(st, "fmi3EnterInitializationMode")?;
            }
        }
        Ok(inst)
    }
}

impl Drop for Fmu {
    fn drop(&mut self) {
        // The library stays mapped (see load); its files are no longer needed.
        if self.owned {
            let _ = std::fs::remove_dir_all(&self.dir);
        }
    }
}

/// What an instance logged: (status, category, message).
struct Log {
    messages: RefCell<Vec<(String, String, String)>>,
}

fn text(p: *const c_char) -> String {
    if p.is_null() {
        String::new()
    } else {
        // SAFETY: the FMU passes a NUL-terminated string.
        unsafe { CStr::from_ptr(p) }.to_string_lossy().into_owned()
    }
}

fn record(env: *mut c_void, status: c_int, category: *const c_char, message: *const c_char) {
    let _ = std::panic::catch_unwind(|| {
        if env.is_null() {
            return;
        }
        // SAFETY: env is the instance's Log, alive while the instance is.
        let log = unsafe { &*(env as *const Log) };
        // The message is read as the format alone (C varargs are out of
        // reach): our FMUs pass it formatted with '%' escaped as %%
        // (fmi/logging.rs), so %% is %; a foreign FMU passing arguments
        // shows its format.
        let m = text(message).replace("%%", "%");
        if let Ok(mut v) = log.messages.try_borrow_mut() {
            v.push((status_name(status), text(category), m));
        }
    });
}

unsafe extern "C" fn fmi2_logger(
    env: *mut c_void,
    _name: *const c_char,
    status: c_int,
    category: *const c_char,
    message: *const c_char,
) {
    record(env, status, category, message)
}

unsafe extern "C" fn fmi3_logger(
    env: *mut c_void,
    status: c_int,
    category: *const c_char,
    message: *const c_char,
) {
    record(env, status, category, message)
}

unsafe extern "C" fn allocate(n: usize, size: usize) -> *mut c_void {
    libc::calloc(n, size)
}

unsafe extern "C" fn release(p: *mut c_void) {
    libc::free(p)
}

/// The largest number of values one Boolean or Integer call moves (the
/// conversion buffer lives on the stack: no allocation per step).
pub const MAX_VALUES: usize = 32;

/// One instance of an FMU; terminated and freed when dropped.
pub struct Instance<'a> {
    pub fmu: &'a Fmu,
    handle: *mut c_void,
    log: Box<Log>,
    callbacks: Option<Box<Fmi2Callbacks>>,
    terminated: bool,
}

impl Instance<'_> {
    #[cold]
    #[inline(never)]
    fn failure(&self, call: &str, what: &str) -> String {
        let why = self.errors();
        let sep = if why.is_empty() { "" } else { ": " };
        format!(
            "{} ({}): {call} {what}{sep}{why}",
            self.fmu.md.model_name,
            self.fmu.path.display()
        )
    }

    /// Warning and OK pass (as in fmpy); Discard, Error and Fatal are errors.
    #[inline(always)]
    fn check(&self, st: c_int, call: &str) -> Result<(), String> {
        if st == 0 || st == 1 {
            Ok(())
        } else {
            Err(self.failure(call, &format!("returned {}", status_name(st))))
        }
    }

    /// The messages logged with status discard, error or fatal, joined.
    pub fn errors(&self) -> String {
        let v = self.log.messages.borrow();
        let e: Vec<&str> = v
            .iter()
            .filter(|(s, _, _)| matches!(s.as_str(), "discard" | "error" | "fatal"))
            .map(|(_, _, m)| m.as_str())
            .collect();
        e.join("; ")
    }

    /// Everything the instance logged: (status, category, message).
    pub fn messages(&self) -> Vec<(String, String, String)> {
        self.log.messages.borrow().clone()
    }

    pub fn exit_initialization_mode(&mut self) -> Result<(), String> {
        let st = match &self.fmu.api {
            Api::V2(a) => unsafe { (a.exit_initialization_mode)(self.handle) },
            Api::V3(a) => unsafe { (a.exit_initialization_mode)(self.handle) },
        };
        self.check(st, "exitInitializationMode")
    }

    #[inline]
    pub fn get_real(&self, vr: &[Vr], out: &mut [f64]) -> Result<(), String> {
        let n = vr.len().min(out.len());
        let st = match &self.fmu.api {
            Api::V2(a) => unsafe { (a.get_real)(self.handle, vr.as_ptr(), n, out.as_mut_ptr()) },
            Api::V3(a) => unsafe {
                (a.get_float64)(self.handle, vr.as_ptr(), n, out.as_mut_ptr(), n)
            },
        };
        self.check(st, "getReal")
    }

    #[inline]
    pub fn set_real(&mut self, vr: &[Vr], v: &[f64]) -> Result<(), String> {
        let n = vr.len().min(v.len());
        let st = match &self.fmu.api {
            Api::V2(a) => unsafe { (a.set_real)(self.handle, vr.as_ptr(), n, v.as_ptr()) },
            Api::V3(a) => unsafe { (a.set_float64)(self.handle, vr.as_ptr(), n, v.as_ptr(), n) },
        };
        self.check(st, "setReal")
    }

    pub fn get_integer(&self, vr: &[Vr], out: &mut [i32]) -> Result<(), String> {
        let n = vr.len().min(out.len());
        let st = match &self.fmu.api {
            Api::V2(a) => unsafe { (a.get_integer)(self.handle, vr.as_ptr(), n, out.as_mut_ptr()) },
            Api::V3(a) => unsafe {
                (a.get_int32)(self.handle, vr.as_ptr(), n, out.as_mut_ptr(), n)
            },
        };
        self.check(st, "getInteger")
    }

    pub fn set_integer(&mut self, vr: &[Vr], v: &[i32]) -> Result<(), String> {
        let n = vr.len().min(v.len());
        let st = match &self.fmu.api {
            Api::V2(a) => unsafe { (a.set_integer)(self.handle, vr.as_ptr(), n, v.as_ptr()) },
            Api::V3(a) => unsafe { (a.set_int32)(self.handle, vr.as_ptr(), n, v.as_ptr(), n) },
        };
        self.check(st, "setInteger")
    }

    #[inline]
    pub fn get_boolean(&self, vr: &[Vr], out: &mut [bool]) -> Result<(), String> {
        let n = vr.len().min(out.len()).min(MAX_VALUES);
        let st = match &self.fmu.api {
            Api::V2(a) => {
                let mut b = [0 as c_int; MAX_VALUES];
                let st = unsafe { (a.get_boolean)(self.handle, vr.as_ptr(), n, b.as_mut_ptr()) };
                for (o, x) in out.iter_mut().zip(&b[..n]) {
                    *o = *x != 0;
                }
                st
            }
            Api::V3(a) => unsafe {
                (a.get_boolean)(self.handle, vr.as_ptr(), n, out.as_mut_ptr(), n)
            },
        };
        self.check(st, "getBoolean")
    }

    #[inline]
    pub fn set_boolean(&mut self, vr: &[Vr], v: &[bool]) -> Result<(), String> {
        let n = vr.len().min(v.len()).min(MAX_VALUES);
        let st = match &self.fmu.api {
            Api::V2(a) => {
                let mut b = [0 as c_int; MAX_VALUES];
                for (o, x) in b.iter_mut().zip(&v[..n]) {
                    *o = c_int::from(*x);
                }
                unsafe { (a.set_boolean)(self.handle, vr.as_ptr(), n, b.as_ptr()) }
            }
            Api::V3(a) => unsafe { (a.set_boolean)(self.handle, vr.as_ptr(), n, v.as_ptr(), n) },
        };
        self.check(st, "setBoolean")
    }

    /// One communication step [t, t + h) (noSetFMUStatePriorToCurrentPoint:
    /// true, fmpy's default). An FMI 3.0 FMU asking to terminate is an error.
    #[inline]
    pub fn do_step(&mut self, t: f64, h: f64) -> Result<(), String> {
        match &self.fmu.api {
            Api::V2(a) => {
                let st = unsafe { (a.do_step)(self.handle, t, h, 1) };
                self.check(st, "doStep")
            }
            Api::V3(a) => {
                let (mut event, mut term, mut early, mut last) = (false, false, false, t);
                let st = unsafe {
                    (a.do_step)(
                        self.handle,
                        t,
                        h,
                        true,
                        &mut event,
                        &mut term,
                        &mut early,
                        &mut last,
                    )
                };
                self.check(st, "doStep")?;
                if term {
                    return Err(self.failure("doStep", "asked to terminate the simulation"));
                }
                Ok(())
            }
        }
    }
}

impl Drop for Instance<'_> {
    fn drop(&mut self) {
        if self.handle.is_null() || self.terminated {
            return;
        }
        self.terminated = true;
        // Statuses ignored: an instance in the error state may refuse to
        // terminate; it is freed either way.
        unsafe {
            match &self.fmu.api {
                Api::V2(a) => {
                    (a.terminate)(self.handle);
                    (a.free_instance)(self.handle);
                }
                Api::V3(a) => {
                    (a.terminate)(self.handle);
                    (a.free_instance)(self.handle);
                }
            }
        }
        let _ = &self.callbacks;
    }
}
