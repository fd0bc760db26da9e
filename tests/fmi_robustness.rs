//! FMI robustness of both FMUs through the C ABI: misuse (the full function x
//! state table of FMI 2.0 section 4.2.4), bad arguments, bad values, FMU
//! state rollback and serialization, many instances and threads, reset,
//! freeing from every state, and loading/unloading the built library.
//!
//! The large tables call the `extern "C"` exports of the rlib directly;
//! the same table and the load/unload tests go through the built
//! libeha_fmu.so opened with dlopen (the cdylib Cargo builds with these
//! tests, `fmi_support::so_path`).
//!
//! Value references are looked up by name in the adapters' variable tables,
//! so the tests follow the tables as they grow.

#![allow(clippy::type_complexity)]

mod fmi_support;

use std::ptr::{null, null_mut};

use eha_fmu::fmi::fmi2::types::*;
use eha_fmu::fmi::model::{Causality, VarType, Variability};
use fmi_support::*;

fn ok(s: fmi2Status, f: &Fmu) {
    assert!(matches!(s, fmi2OK | fmi2Warning), "{s:?}: {}", f.log.text());
}

// ----- states -------------------------------------------------------------------

/// The states an instance can be brought to through the API. StartAndEnd has
/// no component and StepInProgress/StepCanceled cannot be reached: doStep is
/// always synchronous.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum St {
    Instantiated,
    InitializationMode,
    StepComplete,
    StepFailed,
    Terminated,
    Error,
}

const STATES: [St; 6] = [
    St::Instantiated,
    St::InitializationMode,
    St::StepComplete,
    St::StepFailed,
    St::Terminated,
    St::Error,
];

impl St {
    fn name(self) -> String {
        format!("{self:?}")
    }
}

/// Parameters with which the first doStep diverges (fmi2Discard).
fn diverging(w: Which) -> &'static [(&'static str, f64)] {
    match w {
        // a12 x2^2 overflows at once.
        Which::Plant => &[("x0_vel", 1e200)],
        // The EKF's first prediction overflows: u = NaN.
        Which::Controller => &[("algorithm", 4.0), ("xhat0_vel", 1e300)],
    }
}

/// A fresh instance brought to `st`, with an empty log.
fn reach(api: Api, w: Which, st: St) -> Fmu {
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
            assert_eq!(f.step(), fmi2Discard, "{}", f.log.text());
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
            let s = unsafe { (f.api.fmi2DoStep)(f.c, 99.0, f.h, fmi2True) };
            assert_eq!(s, fmi2Error, "{}", f.log.text());
        }
    }
    f.log.clear();
    f
}

// ----- the function x state table ---------------------------------------------

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Func {
    SetDebugLogging,
    SetupExperiment,
    EnterInitializationMode,
    ExitInitializationMode,
    Terminate,
    Reset,
    GetReal,
    GetInteger,
    GetBoolean,
    GetString,
    SetReal,
    SetInteger,
    SetBoolean,
    SetString,
    GetFMUstate,
    SetFMUstate,
    FreeFMUstate,
    SerializedFMUstateSize,
    SerializeFMUstate,
    DeSerializeFMUstate,
    GetDirectionalDerivative,
    SetRealInputDerivatives,
    GetRealOutputDerivatives,
    DoStep,
    CancelStep,
    GetStatus,
    GetRealStatus,
    GetIntegerStatus,
    GetBooleanStatus,
    GetStringStatus,
}

/// Every function that takes a component, except fmi2FreeInstance (tested
/// from every state separately).
const FUNCS: [Func; 30] = {
    use Func::*;
    [
        SetDebugLogging,
        SetupExperiment,
        EnterInitializationMode,
        ExitInitializationMode,
        Terminate,
        Reset,
        GetReal,
        GetInteger,
        GetBoolean,
        GetString,
        SetReal,
        SetInteger,
        SetBoolean,
        SetString,
        GetFMUstate,
        SetFMUstate,
        FreeFMUstate,
        SerializedFMUstateSize,
        SerializeFMUstate,
        DeSerializeFMUstate,
        GetDirectionalDerivative,
        SetRealInputDerivatives,
        GetRealOutputDerivatives,
        DoStep,
        CancelStep,
        GetStatus,
        GetRealStatus,
        GetIntegerStatus,
        GetBooleanStatus,
        GetStringStatus,
    ]
};

impl Func {
    fn name(self) -> String {
        format!("fmi2{self:?}")
    }
}

/// The calling-sequence table of FMI 2.0 for Co-Simulation (section 4.2.4),
/// written out here independently of the implementation's own tables.
fn standard_allows(f: Func, s: St) -> bool {
    use Func::*;
    use St::*;
    match f {
        SetDebugLogging | Reset => true,
        GetFMUstate
        | SetFMUstate
        | FreeFMUstate
        | SerializedFMUstateSize
        | SerializeFMUstate
        | DeSerializeFMUstate => true,
        SetupExperiment | EnterInitializationMode => s == Instantiated,
        ExitInitializationMode => s == InitializationMode,
        Terminate => matches!(s, StepComplete | StepFailed),
        GetReal | GetInteger | GetBoolean | GetString | GetDirectionalDerivative => {
            s != Instantiated
        }
        SetReal | SetInteger | SetBoolean | SetString | SetRealInputDerivatives => {
            matches!(s, Instantiated | InitializationMode | StepComplete)
        }
        GetRealOutputDerivatives => matches!(s, StepComplete | StepFailed | Terminated | Error),
        DoStep => s == StepComplete,
        // Only in StepInProgress.
        CancelStep => false,
        GetStatus | GetRealStatus | GetIntegerStatus | GetBooleanStatus | GetStringStatus => {
            matches!(s, StepComplete | StepFailed | Terminated)
        }
    }
}

/// Where this FMU is deliberately more lenient than the table: fmi2Terminate
/// after fmi2Error (FMI-CHECKLIST: "after fmi2Error the instance may only be
/// terminated, reset or freed"; masters such as fmpy terminate in a finally).
fn lenient(f: Func, s: St) -> bool {
    matches!((f, s), (Func::Terminate, St::Error))
}

/// Exported but not provided (capability flags false): fmi2Error with the
/// reason wherever the call itself is legal.
fn unsupported(f: Func) -> bool {
    matches!(
        f,
        Func::GetDirectionalDerivative
            | Func::SetRealInputDerivatives
            | Func::GetRealOutputDerivatives
    )
}

/// A valid FMU state of the same model, and its serialized bytes, from a
/// helper instance; freed on drop.
struct Helper {
    fmu: Fmu,
    state: fmi2FMUstate,
    bytes: Vec<u8>,
}

impl Helper {
    fn new(api: Api, w: Which) -> Helper {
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
fn start_int(w: Which, vr: u32) -> i32 {
    (w.info().instantiate)().get_integer(vr)
}

fn start_bool(w: Which, vr: u32) -> bool {
    (w.info().instantiate)().get_boolean(vr)
}

/// Call `func` with valid arguments (valid for the state where it is legal).
unsafe fn call(f: &Fmu, func: Func, st: St, h: &Helper) -> fmi2Status {
    use Func::*;
    let a = f.api;
    let c = f.c;
    let w = f.which;
    let out_vr = w.outputs()[0];
    let in_vr = w.vr(w.an_input());
    let int_vr = w.first_of_type(VarType::Integer).vr;
    let bool_vr = w.first_of_type(VarType::Boolean).vr;
    // Fixed parameters may be set before initialization only: nvr = 0 after.
    let before_init = matches!(st, St::Instantiated | St::InitializationMode);
    let n_param = before_init as usize;
    let order = [1 as fmi2Integer];
    match func {
        SetDebugLogging => (a.fmi2SetDebugLogging)(c, fmi2True, 0, null()),
        SetupExperiment => (a.fmi2SetupExperiment)(c, fmi2False, 0.0, 0.0, fmi2False, 0.0),
        EnterInitializationMode => (a.fmi2EnterInitializationMode)(c),
        ExitInitializationMode => (a.fmi2ExitInitializationMode)(c),
        Terminate => (a.fmi2Terminate)(c),
        Reset => (a.fmi2Reset)(c),
        GetReal => {
            let mut x = 0.0;
            (a.fmi2GetReal)(c, &out_vr, 1, &mut x)
        }
        GetInteger => {
            let mut x = 0;
            (a.fmi2GetInteger)(c, &int_vr, 1, &mut x)
        }
        GetBoolean => {
            let mut x = 0;
            (a.fmi2GetBoolean)(c, &bool_vr, 1, &mut x)
        }
        GetString => {
            let mut s: fmi2String = null();
            (a.fmi2GetString)(c, &out_vr, 0, &mut s)
        }
        SetReal => (a.fmi2SetReal)(c, &in_vr, 1, &0.0),
        SetInteger => {
            let v = start_int(w, int_vr);
            (a.fmi2SetInteger)(c, &int_vr, n_param, &v)
        }
        SetBoolean => {
            let v = start_bool(w, bool_vr) as fmi2Boolean;
            (a.fmi2SetBoolean)(c, &bool_vr, n_param, &v)
        }
        SetString => {
            let s: fmi2String = c"x".as_ptr();
            (a.fmi2SetString)(c, &in_vr, 0, &s)
        }
        GetFMUstate => {
            let mut s: fmi2FMUstate = null_mut();
            let r = (a.fmi2GetFMUstate)(c, &mut s);
            if !s.is_null() {
                h.fmu.free_state(s);
            }
            r
        }
        SetFMUstate => (a.fmi2SetFMUstate)(c, h.state),
        FreeFMUstate => {
            let mut s = h.fmu.get_state();
            let r = (a.fmi2FreeFMUstate)(c, &mut s);
            if !s.is_null() {
                h.fmu.free_state(s);
            }
            r
        }
        SerializedFMUstateSize => {
            let mut n = 0usize;
            (a.fmi2SerializedFMUstateSize)(c, h.state, &mut n)
        }
        SerializeFMUstate => {
            let mut buf = vec![0u8; h.bytes.len()];
            (a.fmi2SerializeFMUstate)(c, h.state, buf.as_mut_ptr() as *mut fmi2Byte, buf.len())
        }
        DeSerializeFMUstate => {
            let mut s: fmi2FMUstate = null_mut();
            let r = (a.fmi2DeSerializeFMUstate)(
                c,
                h.bytes.as_ptr() as *const fmi2Byte,
                h.bytes.len(),
                &mut s,
            );
            if !s.is_null() {
                h.fmu.free_state(s);
            }
            r
        }
        GetDirectionalDerivative => {
            let dv = [1.0];
            let mut out = [0.0];
            (a.fmi2GetDirectionalDerivative)(
                c,
                &out_vr,
                1,
                &in_vr,
                1,
                dv.as_ptr(),
                out.as_mut_ptr(),
            )
        }
        SetRealInputDerivatives => {
            (a.fmi2SetRealInputDerivatives)(c, &in_vr, 1, order.as_ptr(), &0.0)
        }
        GetRealOutputDerivatives => {
            let mut out = [0.0];
            (a.fmi2GetRealOutputDerivatives)(c, &out_vr, 1, order.as_ptr(), out.as_mut_ptr())
        }
        DoStep => (a.fmi2DoStep)(c, f.t(), f.h, fmi2True),
        CancelStep => (a.fmi2CancelStep)(c),
        GetStatus => {
            let mut s = fmi2OK;
            (a.fmi2GetStatus)(c, fmi2DoStepStatus, &mut s)
        }
        GetRealStatus => {
            let mut t = 0.0;
            (a.fmi2GetRealStatus)(c, fmi2LastSuccessfulTime, &mut t)
        }
        GetIntegerStatus => {
            let mut i = 0;
            (a.fmi2GetIntegerStatus)(c, fmi2DoStepStatus, &mut i)
        }
        GetBooleanStatus => {
            let mut b = 0;
            (a.fmi2GetBooleanStatus)(c, fmi2Terminated, &mut b)
        }
        GetStringStatus => {
            let mut s: fmi2String = null();
            (a.fmi2GetStringStatus)(c, fmi2PendingStatus, &mut s)
        }
    }
}

/// Run every function in every reachable state of both FMUs; return the
/// number of cells checked.
fn check_call_sequence_table(api: Api) -> usize {
    let mut failures = Vec::new();
    let mut cells = 0;
    for w in BOTH {
        let helper = Helper::new(api, w);
        for st in STATES {
            for func in FUNCS {
                cells += 1;
                let f = reach(api, w, st);
                let r = unsafe { call(&f, func, st, &helper) };
                let msgs = f.log.snapshot();
                let cell = format!("{} {} in {}", w.name(), func.name(), st.name());
                let log = f.log.text();
                if r == fmi2Fatal || msgs.iter().any(|m| m.status == fmi2Fatal) {
                    failures.push(format!("{cell}: fatal: {log}"));
                    continue;
                }
                let errors: Vec<&Message> = msgs.iter().filter(|m| m.status == fmi2Error).collect();
                if r == fmi2Error && errors.is_empty() {
                    failures.push(format!("{cell}: fmi2Error without a logged message"));
                }
                let fname = func.name();
                if standard_allows(func, st) || lenient(func, st) {
                    if unsupported(func) {
                        let told = errors.iter().any(|m| {
                            m.text.starts_with(&format!("{fname}: "))
                                && !m.text.contains("illegal call sequence")
                        });
                        if r != fmi2Error || !told {
                            failures.push(format!(
                                "{cell}: an unsupported function must say why with fmi2Error, got {r:?}: {log}"
                            ));
                        }
                    } else if r == fmi2Error {
                        failures.push(format!("{cell}: allowed, but fmi2Error: {log}"));
                    }
                } else {
                    let named = errors.iter().any(|m| {
                        m.text.starts_with(&format!("{fname}: "))
                            && m.text.contains("illegal call sequence")
                            && m.text.contains(&format!("in state {}", st.name()))
                    });
                    if r != fmi2Error || !named {
                        failures.push(format!(
                            "{cell}: forbidden by the standard, expected fmi2Error naming the function and the state, got {r:?}: {log}"
                        ));
                    } else if st != St::Error {
                        // ... and the instance is now in the Error state.
                        f.log.clear();
                        let s = unsafe { (api.fmi2DoStep)(f.c, f.t(), f.h, fmi2True) };
                        if s != fmi2Error || !f.log.text().contains("in state Error") {
                            failures.push(format!(
                                "{cell}: not in the Error state afterwards: {}",
                                f.log.text()
                            ));
                        }
                    }
                }
            }
        }
    }
    assert!(
        failures.is_empty(),
        "{} of {cells} cells failed:\n{}",
        failures.len(),
        failures.join("\n")
    );
    cells
}

#[test]
fn every_function_in_every_state_follows_the_standard_table() {
    let cells = check_call_sequence_table(Api::rlib());
    assert_eq!(cells, 2 * STATES.len() * FUNCS.len());
}

#[test]
fn the_built_library_follows_the_standard_table() {
    let lib = Library::open();
    check_call_sequence_table(lib.api);
}

#[test]
fn terminate_after_an_error_is_accepted_on_purpose() {
    for w in BOTH {
        let mut f = reach(Api::rlib(), w, St::Error);
        assert_eq!(f.terminate(), fmi2OK, "{}", f.log.text());
        let mut x = 0.0;
        let vr = w.outputs()[0];
        assert_eq!(unsafe { (f.api.fmi2GetReal)(f.c, &vr, 1, &mut x) }, fmi2OK);
        assert_eq!(f.step(), fmi2Error, "and still no step after it");
    }
}

#[test]
fn free_instance_from_every_state_and_null() {
    let api = Api::rlib();
    for w in BOTH {
        for st in STATES {
            let f = reach(api, w, st);
            // An outstanding FMU state is the importer's to free; free it first.
            let s = f.get_state();
            f.free_state(s);
            drop(f); // fmi2FreeInstance
        }
    }
    unsafe { (api.fmi2FreeInstance)(null_mut()) };
    let lib = Library::open();
    for w in BOTH {
        for st in STATES {
            drop(reach(lib.api, w, st));
        }
    }
    unsafe { (lib.api.fmi2FreeInstance)(null_mut()) };
}

#[test]
fn version_platform_and_instantiation_from_start_and_end() {
    for api in [Api::rlib(), Library::open().api] {
        unsafe {
            assert_eq!(
                std::ffi::CStr::from_ptr((api.fmi2GetVersion)()).to_str(),
                Ok("2.0")
            );
            assert_eq!(
                std::ffi::CStr::from_ptr((api.fmi2GetTypesPlatform)()).to_str(),
                Ok("default")
            );
        }
    }
}

// ----- arguments ------------------------------------------------------------------

/// Check that `r` is fmi2Error and an error message starts with `func` and
/// contains every one of `words`.
fn refused(f: &Fmu, r: fmi2Status, func: &str, words: &[&str]) {
    assert_eq!(r, fmi2Error, "{func}: {}", f.log.text());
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
        f.log.snapshot().iter().all(|m| m.status != fmi2Fatal),
        "{}",
        f.log.text()
    );
}

#[test]
fn null_component_and_foreign_pointers_are_refused() {
    let api = Api::rlib();
    let junk = [0u64; 64];
    let foreign = junk.as_ptr() as fmi2Component;
    for c in [null_mut(), foreign] {
        unsafe {
            let vr = 1u32;
            let mut x = 0.0;
            let mut i = 0;
            let mut s: fmi2FMUstate = null_mut();
            let mut n = 0usize;
            let mut st = fmi2OK;
            let mut p: fmi2String = null();
            let e = fmi2Error;
            assert_eq!((api.fmi2SetDebugLogging)(c, 1, 0, null()), e);
            assert_eq!((api.fmi2SetupExperiment)(c, 0, 0.0, 0.0, 0, 0.0), e);
            assert_eq!((api.fmi2EnterInitializationMode)(c), e);
            assert_eq!((api.fmi2ExitInitializationMode)(c), e);
            assert_eq!((api.fmi2Terminate)(c), e);
            assert_eq!((api.fmi2Reset)(c), e);
            assert_eq!((api.fmi2GetReal)(c, &vr, 1, &mut x), e);
            assert_eq!((api.fmi2GetInteger)(c, &vr, 1, &mut i), e);
            assert_eq!((api.fmi2GetBoolean)(c, &vr, 1, &mut i), e);
            assert_eq!((api.fmi2GetString)(c, &vr, 1, &mut p), e);
            assert_eq!((api.fmi2SetReal)(c, &vr, 1, &x), e);
            assert_eq!((api.fmi2SetInteger)(c, &vr, 1, &i), e);
            assert_eq!((api.fmi2SetBoolean)(c, &vr, 1, &i), e);
            assert_eq!((api.fmi2SetString)(c, &vr, 1, &p), e);
            assert_eq!((api.fmi2GetFMUstate)(c, &mut s), e);
            assert_eq!((api.fmi2SetFMUstate)(c, s), e);
            assert_eq!((api.fmi2FreeFMUstate)(c, &mut s), e);
            assert_eq!((api.fmi2SerializedFMUstateSize)(c, s, &mut n), e);
            assert_eq!((api.fmi2SerializeFMUstate)(c, s, null_mut(), 0), e);
            assert_eq!((api.fmi2DeSerializeFMUstate)(c, null(), 0, &mut s), e);
            assert_eq!(
                (api.fmi2GetDirectionalDerivative)(c, &vr, 1, &vr, 1, &x, &mut x),
                e
            );
            assert_eq!((api.fmi2SetRealInputDerivatives)(c, &vr, 1, &i, &x), e);
            assert_eq!((api.fmi2GetRealOutputDerivatives)(c, &vr, 1, &i, &mut x), e);
            assert_eq!((api.fmi2DoStep)(c, 0.0, 1e-3, 1), e);
            assert_eq!((api.fmi2CancelStep)(c), e);
            assert_eq!((api.fmi2GetStatus)(c, fmi2DoStepStatus, &mut st), e);
            assert_eq!(
                (api.fmi2GetRealStatus)(c, fmi2LastSuccessfulTime, &mut x),
                e
            );
            assert_eq!((api.fmi2GetIntegerStatus)(c, fmi2DoStepStatus, &mut i), e);
            assert_eq!((api.fmi2GetBooleanStatus)(c, fmi2Terminated, &mut i), e);
            assert_eq!((api.fmi2GetStringStatus)(c, fmi2PendingStatus, &mut p), e);
            (api.fmi2FreeInstance)(c);
        }
    }
    assert!(
        junk.iter().all(|&x| x == 0),
        "a foreign object must not be written to"
    );
}

#[test]
fn instantiate_refuses_bad_arguments_and_says_why() {
    let api = Api::rlib();
    for w in BOTH {
        let log = Log::default();
        let cb = callbacks(&log);
        let guid = std::ffi::CString::new(w.guid()).unwrap();
        let inst = |name: fmi2String,
                    ty: fmi2Type,
                    guid: fmi2String,
                    res: fmi2String,
                    cb: *const fmi2CallbackFunctions| unsafe {
            (api.fmi2Instantiate)(name, ty, guid, res, cb, fmi2False, fmi2False)
        };
        type Make<'a> = Box<dyn Fn() -> fmi2Component + 'a>;
        let cases: [(&str, Make, &str); 6] = [
            (
                "NULL instanceName",
                Box::new(|| inst(null(), fmi2CoSimulation, guid.as_ptr(), null(), &cb)),
                "instanceName",
            ),
            (
                "empty instanceName",
                Box::new(|| inst(c"".as_ptr(), fmi2CoSimulation, guid.as_ptr(), null(), &cb)),
                "instanceName",
            ),
            (
                "NULL GUID",
                Box::new(|| inst(c"x".as_ptr(), fmi2CoSimulation, null(), null(), &cb)),
                "fmuGUID",
            ),
            (
                "unknown GUID",
                Box::new(|| {
                    inst(
                        c"x".as_ptr(),
                        fmi2CoSimulation,
                        c"{nope}".as_ptr(),
                        null(),
                        &cb,
                    )
                }),
                "unknown fmuGUID \"{nope}\"",
            ),
            (
                "Model Exchange",
                Box::new(|| inst(c"x".as_ptr(), fmi2ModelExchange, guid.as_ptr(), null(), &cb)),
                "Co-Simulation only",
            ),
            (
                "fmuType 7",
                Box::new(|| inst(c"x".as_ptr(), fmi2Type(7), guid.as_ptr(), null(), &cb)),
                "fmuType = 7",
            ),
        ];
        for (what, make, word) in cases {
            log.clear();
            let c = make();
            assert!(c.is_null(), "{what}");
            let errors = log.errors();
            assert!(
                errors
                    .iter()
                    .any(|m| m.starts_with("fmi2Instantiate: ") && m.contains(word)),
                "{what}: {errors:?}"
            );
        }
        // No callbacks or no logger: NULL, nothing to report to.
        assert!(inst(
            c"x".as_ptr(),
            fmi2CoSimulation,
            guid.as_ptr(),
            null(),
            null()
        )
        .is_null());
        let mut no_logger = cb;
        no_logger.logger = None;
        assert!(inst(
            c"x".as_ptr(),
            fmi2CoSimulation,
            guid.as_ptr(),
            null(),
            &no_logger
        )
        .is_null());
        // A NULL or odd resource location is not needed by these models.
        for res in [
            null(),
            c"".as_ptr(),
            c"http://example.com/x".as_ptr(),
            c"file:///%zz".as_ptr(),
        ] {
            let c = inst(c"x".as_ptr(), fmi2CoSimulation, guid.as_ptr(), res, &cb);
            assert!(!c.is_null(), "{}", log.text());
            unsafe { (api.fmi2FreeInstance)(c) };
        }
    }
}

#[test]
fn null_pointer_arguments_are_refused_naming_the_argument() {
    let api = Api::rlib();
    for w in BOTH {
        let helper = Helper::new(api, w);
        let vr = w.outputs()[0];
        let ivr = w.first_of_type(VarType::Integer).vr;
        let bvr = w.first_of_type(VarType::Boolean).vr;
        let in_vr = w.vr(w.an_input());
        let bytes = helper.bytes.as_ptr() as *const fmi2Byte;
        let nb = helper.bytes.len();
        type Case<'a> = (&'a str, &'a str, Box<dyn Fn(&Fmu) -> fmi2Status + 'a>);
        let cases: Vec<Case> = unsafe {
            vec![
                (
                    "fmi2GetReal",
                    "vr must not be NULL",
                    Box::new(|f: &Fmu| (api.fmi2GetReal)(f.c, null(), 1, &mut 0.0)),
                ),
                (
                    "fmi2GetReal",
                    "value must not be NULL",
                    Box::new(|f: &Fmu| (api.fmi2GetReal)(f.c, &vr, 1, null_mut())),
                ),
                (
                    "fmi2GetInteger",
                    "vr must not be NULL",
                    Box::new(|f: &Fmu| (api.fmi2GetInteger)(f.c, null(), 1, &mut 0)),
                ),
                (
                    "fmi2GetInteger",
                    "value must not be NULL",
                    Box::new(|f: &Fmu| (api.fmi2GetInteger)(f.c, &ivr, 1, null_mut())),
                ),
                (
                    "fmi2GetBoolean",
                    "vr must not be NULL",
                    Box::new(|f: &Fmu| (api.fmi2GetBoolean)(f.c, null(), 1, &mut 0)),
                ),
                (
                    "fmi2GetBoolean",
                    "value must not be NULL",
                    Box::new(|f: &Fmu| (api.fmi2GetBoolean)(f.c, &bvr, 1, null_mut())),
                ),
                (
                    "fmi2GetString",
                    "vr must not be NULL",
                    Box::new(|f: &Fmu| (api.fmi2GetString)(f.c, null(), 1, &mut null())),
                ),
                (
                    "fmi2GetString",
                    "value must not be NULL",
                    Box::new(|f: &Fmu| (api.fmi2GetString)(f.c, &vr, 1, null_mut())),
                ),
                (
                    "fmi2SetReal",
                    "vr must not be NULL",
                    Box::new(|f: &Fmu| (api.fmi2SetReal)(f.c, null(), 1, &0.0)),
                ),
                (
                    "fmi2SetReal",
                    "value must not be NULL",
                    Box::new(|f: &Fmu| (api.fmi2SetReal)(f.c, &in_vr, 1, null())),
                ),
                (
                    "fmi2SetInteger",
                    "vr must not be NULL",
                    Box::new(|f: &Fmu| (api.fmi2SetInteger)(f.c, null(), 1, &0)),
                ),
                (
                    "fmi2SetInteger",
                    "value must not be NULL",
                    Box::new(|f: &Fmu| (api.fmi2SetInteger)(f.c, &ivr, 1, null())),
                ),
                (
                    "fmi2SetBoolean",
                    "vr must not be NULL",
                    Box::new(|f: &Fmu| (api.fmi2SetBoolean)(f.c, null(), 1, &0)),
                ),
                (
                    "fmi2SetBoolean",
                    "value must not be NULL",
                    Box::new(|f: &Fmu| (api.fmi2SetBoolean)(f.c, &bvr, 1, null())),
                ),
                (
                    "fmi2SetString",
                    "vr must not be NULL",
                    Box::new(|f: &Fmu| (api.fmi2SetString)(f.c, null(), 1, &null())),
                ),
                (
                    "fmi2SetString",
                    "value must not be NULL",
                    Box::new(|f: &Fmu| (api.fmi2SetString)(f.c, &vr, 1, null())),
                ),
                (
                    "fmi2SetDebugLogging",
                    "categories must not be NULL",
                    Box::new(|f: &Fmu| (api.fmi2SetDebugLogging)(f.c, 1, 1, null())),
                ),
                (
                    "fmi2SetDebugLogging",
                    "categories[0] is NULL",
                    Box::new(|f: &Fmu| (api.fmi2SetDebugLogging)(f.c, 1, 1, &null())),
                ),
                (
                    "fmi2SetDebugLogging",
                    "unknown log category \"nope\"",
                    Box::new(|f: &Fmu| (api.fmi2SetDebugLogging)(f.c, 1, 1, &c"nope".as_ptr())),
                ),
                (
                    "fmi2GetFMUstate",
                    "FMUstate must not be NULL",
                    Box::new(|f: &Fmu| (api.fmi2GetFMUstate)(f.c, null_mut())),
                ),
                (
                    "fmi2SetFMUstate",
                    "FMUstate is NULL",
                    Box::new(|f: &Fmu| (api.fmi2SetFMUstate)(f.c, null_mut())),
                ),
                (
                    "fmi2SerializedFMUstateSize",
                    "FMUstate is NULL",
                    Box::new(|f: &Fmu| (api.fmi2SerializedFMUstateSize)(f.c, null_mut(), &mut 0)),
                ),
                (
                    "fmi2SerializedFMUstateSize",
                    "size must not be NULL",
                    Box::new(|f: &Fmu| {
                        (api.fmi2SerializedFMUstateSize)(f.c, helper.state, null_mut())
                    }),
                ),
                (
                    "fmi2SerializeFMUstate",
                    "FMUstate is NULL",
                    Box::new(|f: &Fmu| {
                        (api.fmi2SerializeFMUstate)(f.c, null_mut(), vec![0; nb].as_mut_ptr(), nb)
                    }),
                ),
                (
                    "fmi2SerializeFMUstate",
                    "serializedState must not be NULL",
                    Box::new(|f: &Fmu| {
                        (api.fmi2SerializeFMUstate)(f.c, helper.state, null_mut(), nb)
                    }),
                ),
                (
                    "fmi2SerializeFMUstate",
                    "too small",
                    Box::new(|f: &Fmu| {
                        (api.fmi2SerializeFMUstate)(
                            f.c,
                            helper.state,
                            vec![0; nb].as_mut_ptr(),
                            nb - 1,
                        )
                    }),
                ),
                (
                    "fmi2DeSerializeFMUstate",
                    "serializedState must not be NULL",
                    Box::new(|f: &Fmu| {
                        (api.fmi2DeSerializeFMUstate)(f.c, null(), nb, &mut null_mut())
                    }),
                ),
                (
                    "fmi2DeSerializeFMUstate",
                    "FMUstate must not be NULL",
                    Box::new(|f: &Fmu| (api.fmi2DeSerializeFMUstate)(f.c, bytes, nb, null_mut())),
                ),
                (
                    "fmi2GetStatus",
                    "value must not be NULL",
                    Box::new(|f: &Fmu| (api.fmi2GetStatus)(f.c, fmi2DoStepStatus, null_mut())),
                ),
                (
                    "fmi2GetRealStatus",
                    "value must not be NULL",
                    Box::new(|f: &Fmu| {
                        (api.fmi2GetRealStatus)(f.c, fmi2LastSuccessfulTime, null_mut())
                    }),
                ),
                (
                    "fmi2GetIntegerStatus",
                    "value must not be NULL",
                    Box::new(|f: &Fmu| {
                        (api.fmi2GetIntegerStatus)(f.c, fmi2DoStepStatus, null_mut())
                    }),
                ),
                (
                    "fmi2GetBooleanStatus",
                    "value must not be NULL",
                    Box::new(|f: &Fmu| (api.fmi2GetBooleanStatus)(f.c, fmi2Terminated, null_mut())),
                ),
                (
                    "fmi2GetStringStatus",
                    "value must not be NULL",
                    Box::new(|f: &Fmu| {
                        (api.fmi2GetStringStatus)(f.c, fmi2PendingStatus, null_mut())
                    }),
                ),
                (
                    "fmi2GetDirectionalDerivative",
                    "not provided",
                    Box::new(|f: &Fmu| {
                        (api.fmi2GetDirectionalDerivative)(
                            f.c,
                            null(),
                            1,
                            null(),
                            1,
                            null(),
                            null_mut(),
                        )
                    }),
                ),
                (
                    "fmi2SetRealInputDerivatives",
                    "cannot be interpolated",
                    Box::new(|f: &Fmu| {
                        (api.fmi2SetRealInputDerivatives)(f.c, null(), 1, null(), null())
                    }),
                ),
                (
                    "fmi2GetRealOutputDerivatives",
                    "not provided",
                    Box::new(|f: &Fmu| {
                        (api.fmi2GetRealOutputDerivatives)(f.c, null(), 1, null(), null_mut())
                    }),
                ),
            ]
        };
        for (func, words, run) in &cases {
            let f = reach(api, w, St::StepComplete);
            let r = run(&f);
            refused(&f, r, func, &[words]);
        }
        // fmi2FreeFMUstate ignores NULL (both levels).
        let f = reach(api, w, St::StepComplete);
        unsafe {
            assert_eq!((api.fmi2FreeFMUstate)(f.c, null_mut()), fmi2OK);
            assert_eq!((api.fmi2FreeFMUstate)(f.c, &mut null_mut()), fmi2OK);
        }
    }
}

#[test]
fn zero_references_are_ok_even_with_null_arrays() {
    let api = Api::rlib();
    for w in BOTH {
        for st in [St::InitializationMode, St::StepComplete] {
            let f = reach(api, w, st);
            unsafe {
                assert_eq!((api.fmi2GetReal)(f.c, null(), 0, null_mut()), fmi2OK);
                assert_eq!((api.fmi2GetInteger)(f.c, null(), 0, null_mut()), fmi2OK);
                assert_eq!((api.fmi2GetBoolean)(f.c, null(), 0, null_mut()), fmi2OK);
                assert_eq!((api.fmi2GetString)(f.c, null(), 0, null_mut()), fmi2OK);
                assert_eq!((api.fmi2SetReal)(f.c, null(), 0, null()), fmi2OK);
                assert_eq!((api.fmi2SetInteger)(f.c, null(), 0, null()), fmi2OK);
                assert_eq!((api.fmi2SetBoolean)(f.c, null(), 0, null()), fmi2OK);
                assert_eq!((api.fmi2SetString)(f.c, null(), 0, null()), fmi2OK);
            }
            assert!(f.log.errors().is_empty(), "{}", f.log.text());
        }
    }
}

#[test]
fn unknown_references_are_refused_naming_the_reference() {
    let api = Api::rlib();
    for w in BOTH {
        for vr in [0, w.unknown_vr(), 99, u32::MAX] {
            let f = reach(api, w, St::StepComplete);
            let word = format!("unknown value reference {vr}");
            unsafe {
                // Get* stay legal in the Error state, so one instance serves.
                refused(
                    &f,
                    (api.fmi2GetReal)(f.c, &vr, 1, &mut 0.0),
                    "fmi2GetReal",
                    &[&word],
                );
                refused(
                    &f,
                    (api.fmi2GetInteger)(f.c, &vr, 1, &mut 0),
                    "fmi2GetInteger",
                    &[&word],
                );
                refused(
                    &f,
                    (api.fmi2GetBoolean)(f.c, &vr, 1, &mut 0),
                    "fmi2GetBoolean",
                    &[&word],
                );
                refused(
                    &f,
                    (api.fmi2GetString)(f.c, &vr, 1, &mut null()),
                    "fmi2GetString",
                    &[&word],
                );
            }
            type Setter = unsafe fn(&Fmu, u32) -> fmi2Status;
            let setters: [(&str, Setter); 4] = [
                ("fmi2SetReal", |f, vr| unsafe {
                    (f.api.fmi2SetReal)(f.c, &vr, 1, &0.0)
                }),
                ("fmi2SetInteger", |f, vr| unsafe {
                    (f.api.fmi2SetInteger)(f.c, &vr, 1, &0)
                }),
                ("fmi2SetBoolean", |f, vr| unsafe {
                    (f.api.fmi2SetBoolean)(f.c, &vr, 1, &0)
                }),
                ("fmi2SetString", |f, vr| unsafe {
                    (f.api.fmi2SetString)(f.c, &vr, 1, &c"x".as_ptr())
                }),
            ];
            for (func, set) in setters {
                let f = reach(api, w, St::StepComplete);
                refused(&f, unsafe { set(&f, vr) }, func, &[&word]);
            }
        }
    }
}

fn type_name(t: VarType) -> &'static str {
    match t {
        VarType::Real => "Real",
        VarType::Integer => "Integer",
        VarType::Boolean => "Boolean",
    }
}

#[test]
fn wrong_types_are_refused_naming_the_variable() {
    let api = Api::rlib();
    for w in BOTH {
        // Get* in the Error state: one instance for all reads.
        let g = reach(api, w, St::StepComplete);
        for v in w.variables() {
            let words = |as_: &str| {
                format!(
                    "variable \"{}\" (vr={}) is {}, not {as_}",
                    v.name,
                    v.vr,
                    type_name(v.ty)
                )
            };
            unsafe {
                if v.ty != VarType::Real {
                    refused(
                        &g,
                        (api.fmi2GetReal)(g.c, &v.vr, 1, &mut 0.0),
                        "fmi2GetReal",
                        &[&words("Real")],
                    );
                }
                if v.ty != VarType::Integer {
                    refused(
                        &g,
                        (api.fmi2GetInteger)(g.c, &v.vr, 1, &mut 0),
                        "fmi2GetInteger",
                        &[&words("Integer")],
                    );
                }
                if v.ty != VarType::Boolean {
                    refused(
                        &g,
                        (api.fmi2GetBoolean)(g.c, &v.vr, 1, &mut 0),
                        "fmi2GetBoolean",
                        &[&words("Boolean")],
                    );
                }
                refused(
                    &g,
                    (api.fmi2GetString)(g.c, &v.vr, 1, &mut null()),
                    "fmi2GetString",
                    &[&words("String")],
                );
            }
        }
        // Set* need a settable state: reset to Instantiated each time.
        let mut f = Fmu::new(api, w);
        for v in w
            .variables()
            .iter()
            .filter(|v| v.causality != Causality::Output)
        {
            let words = |as_: &str| {
                format!(
                    "variable \"{}\" (vr={}) is {}, not {as_}",
                    v.name,
                    v.vr,
                    type_name(v.ty)
                )
            };
            let tries: [(&str, VarType, unsafe fn(&Fmu, u32) -> fmi2Status); 3] = [
                ("fmi2SetReal", VarType::Real, |f, vr| unsafe {
                    (f.api.fmi2SetReal)(f.c, &vr, 1, &1.0)
                }),
                ("fmi2SetInteger", VarType::Integer, |f, vr| unsafe {
                    (f.api.fmi2SetInteger)(f.c, &vr, 1, &1)
                }),
                ("fmi2SetBoolean", VarType::Boolean, |f, vr| unsafe {
                    (f.api.fmi2SetBoolean)(f.c, &vr, 1, &1)
                }),
            ];
            for (func, ty, set) in tries {
                if ty == v.ty {
                    continue;
                }
                f.log.clear();
                refused(&f, unsafe { set(&f, v.vr) }, func, &[&words(type_name(ty))]);
                assert_eq!(f.reset(), fmi2OK);
            }
            f.log.clear();
            let s = unsafe { (api.fmi2SetString)(f.c, &v.vr, 1, &c"1".as_ptr()) };
            refused(&f, s, "fmi2SetString", &[&words("String")]);
            assert_eq!(f.reset(), fmi2OK);
        }
    }
}

#[test]
fn outputs_cannot_be_set_in_any_state() {
    let api = Api::rlib();
    for w in BOTH {
        for st in [St::Instantiated, St::InitializationMode, St::StepComplete] {
            for v in w
                .variables()
                .iter()
                .filter(|v| v.causality == Causality::Output)
            {
                let f = reach(api, w, st);
                let words = format!(
                    "cannot set \"{}\" (vr={}) in state {}: it is an output",
                    v.name,
                    v.vr,
                    st.name()
                );
                refused(&f, f.set_real_vr(v.vr, 0.0), "fmi2SetReal", &[&words]);
            }
        }
    }
}

/// The current value of a parameter, set again with its own type.
unsafe fn set_same(f: &Fmu, v: &eha_fmu::fmi::model::Variable) -> (&'static str, fmi2Status) {
    let api = f.api;
    match v.ty {
        VarType::Real => {
            let mut x = 0.0;
            assert_eq!((api.fmi2GetReal)(f.c, &v.vr, 1, &mut x), fmi2OK);
            ("fmi2SetReal", (api.fmi2SetReal)(f.c, &v.vr, 1, &x))
        }
        VarType::Integer => {
            let mut x = 0;
            assert_eq!((api.fmi2GetInteger)(f.c, &v.vr, 1, &mut x), fmi2OK);
            ("fmi2SetInteger", (api.fmi2SetInteger)(f.c, &v.vr, 1, &x))
        }
        VarType::Boolean => {
            let mut x = 0;
            assert_eq!((api.fmi2GetBoolean)(f.c, &v.vr, 1, &mut x), fmi2OK);
            ("fmi2SetBoolean", (api.fmi2SetBoolean)(f.c, &v.vr, 1, &x))
        }
    }
}

#[test]
fn fixed_parameters_are_frozen_after_initialization_tunable_ones_are_not() {
    let api = Api::rlib();
    for w in BOTH {
        let mut f = Fmu::new(api, w);
        let params = w
            .variables()
            .iter()
            .filter(|v| v.causality == Causality::Parameter);
        for v in params {
            assert_eq!(f.reset(), fmi2OK);
            f.init();
            ok(f.step(), &f);
            f.log.clear();
            let (func, r) = unsafe { set_same(&f, v) };
            if v.variability == Variability::Fixed {
                let words = format!(
                    "cannot set \"{}\" (vr={}) in state StepComplete: it is a fixed parameter",
                    v.name, v.vr
                );
                refused(&f, r, func, &[&words]);
            } else {
                assert!(
                    matches!(r, fmi2OK | fmi2Warning),
                    "{}: {r:?} {}",
                    v.name,
                    f.log.text()
                );
                ok(f.step(), &f);
            }
        }
    }
}

// ----- values ---------------------------------------------------------------------

#[test]
fn non_finite_parameters_and_inputs_are_refused_naming_the_variable() {
    let api = Api::rlib();
    for w in BOTH {
        let mut f = Fmu::new(api, w);
        let reals = w
            .variables()
            .iter()
            .filter(|v| v.ty == VarType::Real && v.causality != Causality::Output);
        for v in reals {
            for x in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
                for st in [St::Instantiated, St::InitializationMode] {
                    assert_eq!(f.reset(), fmi2OK);
                    if st == St::InitializationMode {
                        ok(f.setup(None), &f);
                        ok(f.enter(), &f);
                    }
                    f.log.clear();
                    let r = f.set_real_vr(v.vr, x);
                    refused(&f, r, "fmi2SetReal", &[&format!("'{}'", v.name)]);
                    // Nothing changed: the value reads back as before.
                    if st == St::InitializationMode {
                        let fresh = (w.info().instantiate)().get_real(v.vr);
                        assert_eq!(f.get_vr(v.vr).1.to_bits(), fresh.to_bits(), "{}", v.name);
                    }
                }
            }
        }
        // Inputs also between steps.
        for input in w
            .variables()
            .iter()
            .filter(|v| v.causality == Causality::Input)
        {
            let f = reach(api, w, St::StepComplete);
            refused(
                &f,
                f.set_real_vr(input.vr, f64::NAN),
                "fmi2SetReal",
                &[&format!("'{}'", input.name), "finite"],
            );
        }
    }
}

/// (FMU, parameters, the parameter the refusal must name)
type Refusal = (Which, &'static [(&'static str, f64)], &'static str);

const REFUSED_AT_EXIT: &[Refusal] = &[
    (Which::Controller, &[("Ts", 0.0)], "Ts"),
    (Which::Controller, &[("Ts", -1e-3)], "Ts"),
    (Which::Controller, &[("Ts", 2.0)], "Ts"),
    (Which::Plant, &[("Ts", 0.0)], "Ts"),
    (Which::Plant, &[("Ts", -1e-3)], "Ts"),
    (Which::Plant, &[("Ts", 2.0)], "Ts"),
    (
        Which::Controller,
        &[("algorithm", 1.0), ("smc_psi_c", 0.0)],
        "smc_psi_c",
    ),
    (
        Which::Controller,
        &[("algorithm", 1.0), ("smc_psi_c", -1.0)],
        "smc_psi_c",
    ),
    (
        Which::Controller,
        &[("algorithm", 3.0), ("smc_psi_c", 0.0)],
        "smc_psi_c",
    ),
    (
        Which::Controller,
        &[("algorithm", 2.0), ("svsf_psi_pos", 0.0)],
        "svsf_psi_pos",
    ),
    (
        Which::Controller,
        &[("algorithm", 2.0), ("svsf_psi_vel", -1.0)],
        "svsf_psi_vel",
    ),
    (
        Which::Controller,
        &[("algorithm", 2.0), ("svsf_psi_acc", 0.0)],
        "svsf_psi_acc",
    ),
    (
        Which::Controller,
        &[("algorithm", 2.0), ("beta", 0.5)],
        "beta",
    ),
    (
        Which::Controller,
        &[("algorithm", 2.0), ("beta", -1.0)],
        "beta",
    ),
    (
        Which::Controller,
        &[("algorithm", 4.0), ("beta", 0.999)],
        "beta",
    ),
    (Which::Controller, &[("algorithm", 2.0), ("mu", 1.0)], "mu"),
    (
        Which::Controller,
        &[("algorithm", 2.0), ("surface", 0.0), ("c_acc", 0.0)],
        "c_acc",
    ),
    (
        Which::Controller,
        &[("algorithm", 4.0), ("surface", 0.0), ("c_acc", 0.0)],
        "c_acc",
    ),
    (Which::Controller, &[("algorithm", 9.0)], "algorithm"),
    (Which::Controller, &[("algorithm", 0.0)], "algorithm"),
    (Which::Controller, &[("algorithm", -1.0)], "algorithm"),
    (
        Which::Controller,
        &[("algorithm", 2.0), ("param_set", 7.0)],
        "param_set",
    ),
    (
        Which::Controller,
        &[("algorithm", 2.0), ("param_set", -1.0)],
        "param_set",
    ),
    (Which::Controller, &[("surface", 2.0)], "surface"),
    (Which::Controller, &[("reference", 9.0)], "reference"),
    (
        Which::Controller,
        &[("velocity_source", 5.0)],
        "velocity_source",
    ),
    (
        Which::Controller,
        &[("gain_feedforward", 2.0)],
        "gain_feedforward",
    ),
    (
        Which::Controller,
        &[("algorithm", 5.0), ("pid_filter_hz", 0.0)],
        "pid_filter_hz",
    ),
    (Which::Plant, &[("model", 7.0)], "model"),
    (Which::Plant, &[("model", 0.0)], "model"),
    (
        Which::Plant,
        &[("model", 2.0), ("param_set", 7.0)],
        "param_set",
    ),
    (Which::Plant, &[("integration", 3.0)], "integration"),
    (Which::Plant, &[("substeps", 0.0)], "substeps"),
    (Which::Plant, &[("u_max", 0.0)], "u_max"),
    (
        Which::Plant,
        &[("friction", 1.0), ("tanh_lambda", 0.0)],
        "tanh_lambda",
    ),
    (Which::Plant, &[("process_noise", 3.0)], "process_noise"),
    (Which::Plant, &[("mass", -20.0)], "mass"),
    (Which::Plant, &[("param_set", 0.0), ("b", 0.0)], "b"),
];

#[test]
fn invalid_parameter_values_are_refused_at_exit_naming_the_parameter() {
    let api = Api::rlib();
    for &(w, params, name) in REFUSED_AT_EXIT {
        let f = Fmu::new(api, w);
        ok(f.setup(None), &f);
        ok(f.enter(), &f);
        for &(n, v) in params {
            ok(f.set_param(n, v), &f);
        }
        let r = f.exit();
        refused(
            &f,
            r,
            "fmi2ExitInitializationMode",
            &[&format!("parameter '{name}'")],
        );
        // ... and no step is possible.
        assert_eq!(f.step_at(0.0), fmi2Error, "{}", f.log.text());
    }
}

/// The linear SMC's "C G = 0" names c_acc: G = (0, 0, g3).
#[test]
fn a_degenerate_linear_surface_is_refused() {
    for alg in [1.0, 3.0] {
        let f = Fmu::new(Api::rlib(), Which::Controller);
        ok(f.setup(None), &f);
        ok(f.enter(), &f);
        for (n, v) in [("algorithm", alg), ("surface", 0.0), ("c_acc", 0.0)] {
            ok(f.set_param(n, v), &f);
        }
        let r = f.exit();
        assert_eq!(r, fmi2Error);
        let e = f.log.errors().join("\n");
        assert!(
            e.contains("C G = c_acc Ts gain = 0") && e.contains("'c_acc'"),
            "{e}"
        );
    }
}

#[test]
fn invalid_tunable_values_between_steps_are_refused_and_change_nothing() {
    let api = Api::rlib();
    let cases: &[(Which, &[(&str, f64)], &str, f64)] = &[
        (Which::Controller, &[("algorithm", 1.0)], "smc_psi_c", 0.0),
        (Which::Controller, &[("algorithm", 1.0)], "smc_psi_c", -5.0),
        (Which::Controller, &[("algorithm", 2.0)], "beta", 0.5),
        (Which::Controller, &[("algorithm", 2.0)], "mu", 0.0),
        (
            Which::Controller,
            &[("algorithm", 2.0), ("surface", 0.0)],
            "c_acc",
            0.0,
        ),
        (
            Which::Controller,
            &[("algorithm", 5.0)],
            "pid_filter_hz",
            -1.0,
        ),
        (Which::Plant, &[], "u_max", 0.0),
        (Which::Plant, &[], "u_max", -1.0),
    ];
    for &(w, init, name, bad) in cases {
        let mut f = Fmu::new(api, w);
        f.init_with(init);
        ok(f.step(), &f);
        let before = f.get(name);
        f.log.clear();
        let r = f.set(name, bad);
        refused(&f, r, "fmi2SetReal", &[&format!("'{name}'")]);
        assert_eq!(
            f.get(name).to_bits(),
            before.to_bits(),
            "{name} must keep its value"
        );
    }
}

#[test]
fn a_diverging_closed_loop_is_reported_with_discard_and_terminated() {
    let api = Api::rlib();
    let mut c = Fmu::new(api, Which::Controller);
    let mut p = Fmu::new(api, Which::Plant);
    c.init();
    // An open-loop unstable reduced plant (a3 < 0) that the pump cannot hold.
    p.init_with(&[
        ("model", 2.0),
        ("param_set", 0.0),
        ("a3", -3000.0),
        ("u_max", 10.0),
    ]);
    let (zp, zv) = (p.vr("z_pos"), p.vr("z_vel"));
    let mut discarded = None;
    for k in 0..5000 {
        let z = p.get_many(&[zp, zv]);
        ok(c.set("z_pos", z[0]), &c);
        ok(c.set("z_vel", z[1]), &c);
        let t = c.t();
        match c.step() {
            fmi2OK => {}
            fmi2Discard => {
                discarded = Some((k, t, c));
                break;
            }
            s => panic!("{s:?}: {}", c.log.text()),
        }
        ok(p.set("u", c.get("u")), &p);
        match p.step() {
            fmi2OK => {}
            fmi2Discard => {
                discarded = Some((k, t, p));
                break;
            }
            s => panic!("{s:?}: {}", p.log.text()),
        }
    }
    // Whichever notices first (the controller's estimate leaves the
    // physical range, or the plant overflows) must say so.
    let (k, t, mut f) = discarded.expect("the loop must diverge and say so");
    assert!(k > 10, "diverged only after a while: k = {k}");
    assert_eq!(f.terminated(), (fmi2OK, true));
    assert_eq!(f.last_successful_time(), (fmi2OK, t));
    let log = f.log.text();
    assert!(
        log.contains(&format!("fmi2DoStep: step from {t:?} discarded")) && log.contains("diverged"),
        "{log}"
    );
    assert!(f
        .log
        .snapshot()
        .iter()
        .any(|m| m.status == fmi2Discard && m.category == "logStatusDiscard"));
    // The last good outputs stay readable; no further step.
    assert!(f
        .output_bits()
        .iter()
        .all(|b| f64::from_bits(*b).is_finite()));
    assert_eq!(f.step(), fmi2Error);
    assert!(f
        .log
        .text()
        .contains("illegal call sequence in state StepFailed"));
}

#[test]
fn a_step_beyond_the_work_bound_is_refused_not_hung() {
    let api = Api::rlib();
    for w in BOTH {
        // h = 1e300 with no stop time: far more samples than one doStep executes.
        let f = reach(api, w, St::StepComplete);
        let r = unsafe { (api.fmi2DoStep)(f.c, f.t(), 1e300, fmi2True) };
        refused(&f, r, "fmi2DoStep", &["per fmi2DoStep"]);
        // A long but bounded step is fine (10 s of 1 ms samples).
        let f = reach(api, w, St::StepComplete);
        let r = unsafe { (api.fmi2DoStep)(f.c, f.t(), 10.0, fmi2True) };
        assert_eq!(r, fmi2OK, "{}", f.log.text());
    }
    // A tiny but valid Ts makes every step huge.
    let mut f = Fmu::new(api, Which::Controller);
    f.init_with(&[("Ts", 1e-300), ("surface", 0.0)]);
    refused(&f, f.step_at(0.0), "fmi2DoStep", &["per fmi2DoStep"]);
}

#[test]
fn the_seed_euler_plant_moves_at_sample_instants_for_off_grid_steps() {
    // h = Ts/2: the map fires at each Ts grid crossing, so every other
    // communication point equals the h = Ts run.
    let mut half = Fmu::new(Api::rlib(), Which::Plant);
    half.init_with(&[
        ("integration", 2.0),
        ("model", 1.0),
        ("process_noise", 0.0),
        ("measurement_noise", 0.0),
    ]);
    half.h = 0.5e-3;
    let mut full = Fmu::new(Api::rlib(), Which::Plant);
    full.init_with(&[
        ("integration", 2.0),
        ("model", 1.0),
        ("process_noise", 0.0),
        ("measurement_noise", 0.0),
    ]);
    full.h = 1e-3;
    for f in [&half, &full] {
        ok(f.set("u", 5.0), f);
    }
    for _ in 0..20 {
        ok(half.step(), &half);
        ok(half.step(), &half);
        ok(full.step(), &full);
        assert_eq!(half.get("x_vel").to_bits(), full.get("x_vel").to_bits());
    }
    assert!(full.get("x_vel") > 0.0);
}

// ----- FMU state ------------------------------------------------------------------

/// A controller and a plant wired as in the README (Gauss-Seidel, plant
/// outputs -> controller -> plant).
struct Loop {
    c: Fmu,
    p: Fmu,
}

impl Loop {
    fn new(api: Api, ctrl: &[(&str, f64)], plant: &[(&str, f64)]) -> Loop {
        let mut c = Fmu::new(api, Which::Controller);
        let mut p = Fmu::new(api, Which::Plant);
        c.init_with(ctrl);
        p.init_with(plant);
        Loop { c, p }
    }

    /// `n` steps; every output of both at every step, as bits.
    fn run(&mut self, n: usize) -> Vec<u64> {
        let (zp, zv) = (self.p.vr("z_pos"), self.p.vr("z_vel"));
        let (izp, izv) = (self.c.vr("z_pos"), self.c.vr("z_vel"));
        let (u, iu) = (self.c.vr("u"), self.p.vr("u"));
        let mut trace = Vec::with_capacity(n * 20);
        for _ in 0..n {
            let z = self.p.get_many(&[zp, zv]);
            ok(self.c.set_real_vr(izp, z[0]), &self.c);
            ok(self.c.set_real_vr(izv, z[1]), &self.c);
            ok(self.c.step(), &self.c);
            ok(self.p.set_real_vr(iu, self.c.get_vr(u).1), &self.p);
            ok(self.p.step(), &self.p);
            trace.extend(self.c.output_bits());
            trace.extend(self.p.output_bits());
        }
        trace
    }
}

#[test]
fn closed_loop_rollback_and_serialization_are_bitwise_exact() {
    let api = Api::rlib();
    let mut lp = Loop::new(api, &[], &[]);
    lp.run(1000);
    let (sc, sp) = (lp.c.get_state(), lp.p.get_state());
    let first = lp.run(500);
    assert_eq!(lp.c.set_state(sc), fmi2OK);
    assert_eq!(lp.p.set_state(sp), fmi2OK);
    lp.c.steps = 1000;
    lp.p.steps = 1000;
    let again = lp.run(500);
    assert!(first == again, "restored run differs");

    // Serialize, deserialize into fresh instances, continue.
    let (bc, bp) = (lp.c.serialize(sc), lp.p.serialize(sp));
    lp.c.free_state(sc);
    lp.p.free_state(sp);
    for api2 in [api, Library::open().api] {
        let mut fresh = Loop {
            c: Fmu::new(api2, Which::Controller),
            p: Fmu::new(api2, Which::Plant),
        };
        for (f, bytes) in [(&mut fresh.c, &bc), (&mut fresh.p, &bp)] {
            let (r, s) = f.deserialize(bytes);
            assert_eq!(r, fmi2OK, "{}", f.log.text());
            assert_eq!(f.set_state(s), fmi2OK, "{}", f.log.text());
            f.free_state(s);
            f.steps = 1000;
            assert_eq!(f.last_successful_time().1, 1.0);
        }
        let cont = fresh.run(500);
        assert!(first == cont, "deserialized run differs");
        // The fresh pair can be terminated and reset like any other.
        ok(fresh.c.terminate(), &fresh.c);
        ok(fresh.p.terminate(), &fresh.p);
    }
}

#[test]
fn a_state_restores_the_fmi_state_too_and_recovers_from_errors() {
    let api = Api::rlib();
    for w in BOTH {
        let mut f = reach(api, w, St::StepComplete);
        let s = f.get_state();
        let bits = f.output_bits();
        // Break the instance, then roll back (FMI 2.0 section 2.1.3).
        assert_eq!(unsafe { (api.fmi2DoStep)(f.c, 5.0, 1e-3, 1) }, fmi2Error);
        assert_eq!(f.set_state(s), fmi2OK, "{}", f.log.text());
        assert_eq!(f.output_bits(), bits);
        ok(f.step(), &f);
        // A state of StepFailed restores StepFailed.
        let g = reach(api, w, St::StepFailed);
        let sf = g.get_state();
        assert_eq!(f.set_state(sf), fmi2OK);
        assert_eq!(f.terminated(), (fmi2OK, true));
        f.log.clear();
        assert_eq!(f.step_at(0.0), fmi2Error);
        assert!(
            f.log.text().contains("in state StepFailed"),
            "{}",
            f.log.text()
        );
        g.free_state(sf);
        f.free_state(s);
    }
}

#[test]
fn bad_serialized_bytes_are_refused_never_crash() {
    let api = Api::rlib();
    let mut serialized = Vec::new();
    for w in BOTH {
        let mut f = Fmu::new(api, w);
        f.init();
        for _ in 0..10 {
            ok(f.step(), &f);
        }
        let s = f.get_state();
        serialized.push(f.serialize(s));
        f.free_state(s);
    }
    for (i, w) in BOTH.into_iter().enumerate() {
        let good = &serialized[i];
        let other = &serialized[1 - i];
        // fmi2DeSerializeFMUstate stays legal in the Error state: one instance.
        let f = reach(api, w, St::StepComplete);
        let bad = |bytes: &[u8], why: &str, word: &str| {
            f.log.clear();
            let (r, s) = f.deserialize(bytes);
            assert!(s.is_null(), "{why}: no state on failure");
            refused(&f, r, "fmi2DeSerializeFMUstate", &[word]);
        };
        bad(other, "other FMU", "belongs to the FMU with GUID");
        let mut v2 = good.clone();
        v2[8..12].copy_from_slice(&2u32.to_le_bytes());
        let n = v2.len() - 8;
        let sum = eha_fmu::fmi::state::fnv1a64(&v2[..n]);
        v2[n..].copy_from_slice(&sum.to_le_bytes());
        bad(&v2, "other version", "format version 2");
        bad(b"", "empty", "magic");
        bad(b"PK\x03\x04 a zip file", "foreign", "magic");
        for n in 0..good.len() {
            bad(&good[..n], "truncated", "");
        }
        for i in 0..good.len() {
            for x in [0x01u8, 0x80, 0xff] {
                let mut b = good.clone();
                b[i] ^= x;
                bad(&b, "corrupted", "");
            }
        }
        let mut rng = 0x9e37_79b9_7f4a_7c15u64;
        for _ in 0..500 {
            let n = (xorshift(&mut rng) % 2048) as usize;
            let b: Vec<u8> = (0..n).map(|_| xorshift(&mut rng) as u8).collect();
            bad(&b, "random", "");
        }
        // A larger buffer than needed is fine (bytes after the checksum are ignored).
        let mut longer = good.clone();
        longer.extend_from_slice(&[0xab; 17]);
        f.log.clear();
        let (r, s) = f.deserialize(&longer);
        assert_eq!(r, fmi2OK, "{}", f.log.text());
        f.free_state(s);
    }
}

fn xorshift(s: &mut u64) -> u64 {
    *s ^= *s << 13;
    *s ^= *s >> 7;
    *s ^= *s << 17;
    *s
}

/// Bytes with a valid checksum but a tampered model payload (the checksum is
/// no security measure): refused, or restored into an instance that keeps
/// working; never fmi2Fatal, never a hang.
#[test]
fn tampered_states_with_a_valid_checksum_never_crash_or_hang() {
    let (tx, rx) = std::sync::mpsc::channel();
    std::thread::spawn(move || {
        let api = Api::rlib();
        let mut counts = [0usize; 2];
        for w in BOTH {
            let mut f = Fmu::new(api, w);
            f.init();
            for _ in 0..10 {
                ok(f.step(), &f);
            }
            let s = f.get_state();
            let good = f.serialize(s);
            f.free_state(s);
            let glen = u32::from_le_bytes(good[12..16].try_into().unwrap()) as usize;
            let payload = 8 + 4 + 4 + glen + 8;
            for i in payload..good.len() - 8 {
                for x in [0x01u8, 0x80, 0x7f] {
                    let mut b = good.clone();
                    b[i] ^= x;
                    let n = b.len() - 8;
                    let sum = eha_fmu::fmi::state::fnv1a64(&b[..n]);
                    b[n..].copy_from_slice(&sum.to_le_bytes());
                    let mut g = Fmu::new(api, w);
                    let (r, s) = g.deserialize(&b);
                    assert_ne!(r, fmi2Fatal);
                    if r != fmi2OK {
                        counts[0] += 1;
                        continue;
                    }
                    counts[1] += 1;
                    let r = g.set_state(s);
                    g.free_state(s);
                    assert_ne!(r, fmi2Fatal);
                    g.steps = 10;
                    for _ in 0..3 {
                        let r = g.step();
                        assert_ne!(r, fmi2Fatal, "byte {i} ^ {x:#x}: {}", g.log.text());
                        let vrs = w.outputs();
                        let mut out = vec![0.0; vrs.len()];
                        unsafe {
                            (api.fmi2GetReal)(g.c, vrs.as_ptr(), vrs.len(), out.as_mut_ptr())
                        };
                        if r != fmi2OK {
                            break;
                        }
                    }
                    assert!(
                        g.log.snapshot().iter().all(|m| m.status != fmi2Fatal),
                        "{}",
                        g.log.text()
                    );
                }
            }
        }
        let _ = tx.send(counts);
    });
    let counts = rx
        .recv_timeout(std::time::Duration::from_secs(120))
        .expect("a tampered FMU state made the FMU hang (or the checker panicked)");
    assert!(counts[0] > 0 && counts[1] > 0, "{counts:?}");
}

// ----- instances, threads, reset ------------------------------------------------

/// Parameter set `k` of the instance tests: a different plant noise seed
/// and a different DSMC boundary-layer gain per k.
fn params_k(k: usize) -> (Vec<(&'static str, f64)>, Vec<(&'static str, f64)>) {
    (
        vec![("mu", 0.3 + 0.05 * k as f64)],
        vec![("seed", 1.0 + k as f64)],
    )
}

#[test]
fn sixteen_instances_of_each_fmu_stay_independent() {
    let api = Api::rlib();
    let mut loops: Vec<Loop> = (0..16)
        .map(|i| {
            let (c, p) = params_k(i / 2);
            Loop::new(api, &c, &p)
        })
        .collect();
    // Interleaved: every loop advances one step per round.
    let mut traces = vec![Vec::new(); 16];
    for _ in 0..300 {
        for (i, lp) in loops.iter_mut().enumerate() {
            traces[i].extend(lp.run(1));
        }
    }
    for i in (0..16).step_by(2) {
        assert!(
            traces[i] == traces[i + 1],
            "same parameters, loops {i} and {} differ",
            i + 1
        );
        if i + 2 < 16 {
            assert!(
                traces[i] != traces[i + 2],
                "different parameters, same result: {i}"
            );
        }
    }
    // A loop alone gives the same as in the crowd.
    let (c, p) = params_k(3);
    let mut alone = Loop::new(api, &c, &p);
    assert!(alone.run(300) == traces[6]);
}

#[test]
fn concurrent_instances_on_threads_match_sequential_runs() {
    let api = Api::rlib();
    let sequential: Vec<Vec<u64>> = (0..8)
        .map(|k| {
            let (c, p) = params_k(k);
            Loop::new(api, &c, &p).run(400)
        })
        .collect();
    let concurrent: Vec<Vec<u64>> = std::thread::scope(|s| {
        let handles: Vec<_> = (0..8)
            .map(|k| {
                s.spawn(move || {
                    let (c, p) = params_k(k);
                    Loop::new(api, &c, &p).run(400)
                })
            })
            .collect();
        handles.into_iter().map(|h| h.join().unwrap()).collect()
    });
    assert!(sequential == concurrent);
}

#[test]
fn first_use_of_a_freshly_loaded_library_from_many_threads() {
    // The GUID and variable-table caches are initialised on first use.
    let lib = Library::open();
    let api = lib.api;
    let traces: Vec<Vec<u64>> = std::thread::scope(|s| {
        let handles: Vec<_> = (0..16)
            .map(|_| s.spawn(move || Loop::new(api, &[], &[]).run(50)))
            .collect();
        handles.into_iter().map(|h| h.join().unwrap()).collect()
    });
    assert!(traces.iter().all(|t| *t == traces[0]));
}

#[test]
fn reset_restores_everything() {
    let api = Api::rlib();
    let (cp, pp) = params_k(2);
    let mut lp = Loop::new(api, &cp, &pp);
    let first = lp.run(500);
    let default_run = Loop::new(api, &[], &[]).run(500);
    assert!(first != default_run);

    // Reset, same parameters again: the same run.
    for f in [&mut lp.c, &mut lp.p] {
        assert_eq!(f.reset(), fmi2OK);
    }
    lp.c.init_with(&cp);
    lp.p.init_with(&pp);
    assert!(lp.run(500) == first, "run after reset differs");

    // Reset without parameters: every start value is back.
    for f in [&mut lp.c, &mut lp.p] {
        assert_eq!(f.reset(), fmi2OK);
        ok(f.setup(None), f);
        ok(f.enter(), f);
        let fresh = Fmu::new(api, f.which);
        ok(fresh.setup(None), &fresh);
        ok(fresh.enter(), &fresh);
        for v in f.which.variables() {
            let vr = v.vr;
            let (a, b) = unsafe {
                match v.ty {
                    VarType::Real => {
                        let (mut a, mut b) = (0.0f64, 0.0f64);
                        (api.fmi2GetReal)(f.c, &vr, 1, &mut a);
                        (api.fmi2GetReal)(fresh.c, &vr, 1, &mut b);
                        (a.to_bits(), b.to_bits())
                    }
                    VarType::Integer => {
                        let (mut a, mut b) = (0, 0);
                        (api.fmi2GetInteger)(f.c, &vr, 1, &mut a);
                        (api.fmi2GetInteger)(fresh.c, &vr, 1, &mut b);
                        (a as u64, b as u64)
                    }
                    VarType::Boolean => {
                        let (mut a, mut b) = (0, 0);
                        (api.fmi2GetBoolean)(f.c, &vr, 1, &mut a);
                        (api.fmi2GetBoolean)(fresh.c, &vr, 1, &mut b);
                        (a as u64, b as u64)
                    }
                }
            };
            assert_eq!(a, b, "{} after reset", v.name);
        }
        ok(f.exit(), f);
        f.steps = 0;
    }
    assert!(
        lp.run(500) == default_run,
        "reset did not restore the start values"
    );

    // Reset from every state, then a normal run.
    for w in BOTH {
        for st in STATES {
            let mut f = reach(api, w, st);
            assert_eq!(f.reset(), fmi2OK, "{st:?}: {}", f.log.text());
            f.init();
            let mut g = Fmu::new(api, w);
            g.init();
            for _ in 0..50 {
                ok(f.step(), &f);
                ok(g.step(), &g);
            }
            assert_eq!(f.output_bits(), g.output_bits(), "{w:?} reset from {st:?}");
            assert_eq!(f.terminated(), (fmi2OK, false));
        }
    }
}

// ----- loading and unloading ------------------------------------------------------

fn library_is_mapped() -> bool {
    let maps = std::fs::read_to_string("/proc/self/maps").unwrap_or_default();
    let path = so_path();
    let p = path.to_string_lossy();
    maps.lines().any(|l| l.ends_with(&*p))
}

/// One load, use, free, unload cycle of the built library.
fn load_use_unload() {
    let lib = Library::open();
    let mut lp = Loop::new(lib.api, &[], &[]);
    lp.run(20);
    let s = lp.c.get_state();
    let b = lp.c.serialize(s);
    lp.c.free_state(s);
    let (r, s) = lp.c.deserialize(&b);
    assert_eq!(r, fmi2OK);
    lp.c.free_state(s);
    drop(lp); // fmi2FreeInstance x 2
    drop(lib); // dlclose
}

const CHILD: &str = "EHA_LOAD_UNLOAD_CHILD";

/// Run by the next test in a child process of its own, so that no other
/// test's allocations blur the measurement.
#[test]
fn load_unload_child() {
    if std::env::var_os(CHILD).is_none() {
        return;
    }
    for _ in 0..20 {
        load_use_unload();
    }
    let before = rss_bytes();
    for _ in 0..300 {
        load_use_unload();
    }
    let grown = rss_bytes().saturating_sub(before);
    println!(
        "\nRSS_GROWTH_KB={} MAPPED={}",
        grown >> 10,
        library_is_mapped()
    );
}

#[test]
fn load_use_free_unload_many_times_leaks_nothing() {
    let out = std::process::Command::new(std::env::current_exe().unwrap())
        .args([
            "--exact",
            "load_unload_child",
            "--nocapture",
            "--test-threads=1",
        ])
        .env(CHILD, "1")
        .output()
        .expect("run the child test");
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(
        out.status.success(),
        "{text}{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let line = text
        .lines()
        .find_map(|l| l.find("RSS_GROWTH_KB=").map(|i| &l[i..]))
        .unwrap_or_else(|| panic!("no measurement: {text}"));
    let kb: usize = line["RSS_GROWTH_KB=".len()..]
        .split_whitespace()
        .next()
        .and_then(|x| x.parse().ok())
        .unwrap();
    eprintln!("300 load/use/unload cycles: {line}");
    // A leaked pair of variable tables is ~16 kB a cycle (5 MB here); a
    // library copy that is never unmapped is megabytes each.
    assert!(kb < 1500, "RSS grew by {kb} kB over 300 load/unload cycles");
    assert!(
        line.ends_with("MAPPED=false"),
        "dlclose did not unload the library: {line}"
    );
}
