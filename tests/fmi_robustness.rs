//! FMI robustness of both FMUs through the C ABI: misuse (the full function x
//! state table of FMI 2.0 section 4.2.4; FMI 3.0's is in fmi3_face.rs), bad
//! arguments, bad values, FMU state rollback and serialization, many
//! instances and threads, reset, freeing from every state, and
//! loading/unloading the built library.
//!
//! Every check that means the same in FMI 3.0 is written once, as
//! `fn check(face: Face)`, and run on both faces (`on_both_faces!` makes the
//! tests `check::fmi2` and `check::fmi3`) through `fmi_support::Fmu`; what
//! only one standard has (FMI 2.0's table, statuses and instantiation
//! arguments) stays FMI 2.0-only here.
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
use eha_fmu::fmi::fmi3::types::{fmi3False, fmi3True};
use eha_fmu::fmi::model::{Causality, VarType, Variability};
use fmi_support::*;

/// The FMI 2.0 API of the rlib.
fn rlib2() -> Api {
    Api::rlib(Face::Fmi2)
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

/// Call `func` with valid arguments (valid for the state where it is legal).
unsafe fn call(f: &Fmu, func: Func, st: St, h: &Helper) -> fmi2Status {
    use Func::*;
    let a = f.api.v2();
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
fn check_call_sequence_table(api: Api2) -> usize {
    let api = Api::Fmi2(api);
    let mut failures = Vec::new();
    let mut cells = 0;
    for w in MODELS {
        let helper = Helper::new(api, w);
        for st in STATES {
            for func in FUNCS {
                cells += 1;
                let f = reach(api, w, st);
                let r = unsafe { call(&f, func, st, &helper) };
                let expect = if !(standard_allows(func, st) || lenient(func, st)) {
                    Expect::Illegal
                } else if unsupported(func) {
                    Expect::NotProvided
                } else {
                    Expect::Allowed
                };
                if let Some(e) = check_cell(&f, &func.name(), st, r, expect) {
                    failures.push(format!("{} {} in {st:?}: {e}", w.name(), func.name()));
                }
            }
        }
    }
    assert_no_failed_cells(&failures, cells);
    cells
}

#[test]
fn every_function_in_every_state_follows_the_standard_table() {
    let cells = check_call_sequence_table(Api2::rlib());
    assert_eq!(cells, MODELS.len() * STATES.len() * FUNCS.len());
}

#[test]
fn the_built_library_follows_the_standard_table() {
    let lib = Library::open(Face::Fmi2);
    check_call_sequence_table(*lib.api.v2());
}

#[test]
fn terminate_after_an_error_is_accepted_on_purpose() {
    for w in MODELS {
        let mut f = reach(rlib2(), w, St::Error);
        assert_eq!(f.terminate(), fmi2OK, "{}", f.log.text());
        assert_eq!(f.get_vr(w.outputs()[0]).0, fmi2OK);
        assert_eq!(f.step(), fmi2Error, "and still no step after it");
    }
}

on_both_faces!(
    free_instance_from_every_state_and_null,
    version_and_instantiation_from_start_and_end,
);

fn free_instance_from_every_state_and_null(face: Face) {
    let lib = Library::open(face);
    for api in [Api::rlib(face), lib.api] {
        for w in MODELS {
            for st in STATES {
                let f = reach(api, w, st);
                // An outstanding FMU state is the importer's to free; free it first.
                let s = f.get_state();
                f.free_state(s);
                drop(f); // FreeInstance
                drop(reach(api, w, st)); // with no state taken
            }
        }
        unsafe { api.free_instance(null_mut()) };
    }
}

fn version_and_instantiation_from_start_and_end(face: Face) {
    let lib = Library::open(face);
    for api in [Api::rlib(face), lib.api] {
        assert_eq!(api.version(), face.version());
        if let Api::Fmi2(a) = api {
            assert_eq!(
                unsafe { std::ffi::CStr::from_ptr((a.fmi2GetTypesPlatform)()) }.to_str(),
                Ok("default")
            );
        }
        for w in MODELS {
            drop(Fmu::new(api, w));
        }
    }
}

// ----- arguments ------------------------------------------------------------------

#[test]
fn null_component_and_foreign_pointers_are_refused() {
    let api = Api2::rlib();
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
    let api = Api2::rlib();
    for w in MODELS {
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

/// A call refused with the function and the words its message must contain.
type Case<'a> = (String, String, Box<dyn Fn(&Fmu) -> Status + 'a>);

fn case<'a>(func: &str, words: &str, run: impl Fn(&Fmu) -> Status + 'a) -> Case<'a> {
    (func.to_string(), words.to_string(), Box::new(run))
}

/// NULL arrays and pointers of the functions both faces have, named as the
/// face's headers name them.
fn null_cases_common<'a>(face: Face, w: Which, h: &'a Helper) -> Vec<Case<'a>> {
    let (vr_arg, value_arg) = face.array_args();
    let state_null = format!("{} must not be NULL", face.state_arg());
    let state_is_null = format!("{} is NULL", face.state_arg());
    let func = |op: &str| face.func(op);
    let nb = h.bytes.len();
    let mut cases = Vec::new();
    for ty in Ty::ALL {
        // A reference of the type, so only the NULL is wrong.
        let vr = match ty {
            Ty::Real | Ty::String => w.vr(w.an_input()),
            Ty::Integer => w.first_of_type(VarType::Integer).vr,
            Ty::Boolean => w.first_of_type(VarType::Boolean).vr,
        };
        let get = func(&format!("Get{}", ty.op()));
        let set = func(&format!("Set{}", ty.op()));
        let vr_null = format!("{vr_arg} must not be NULL");
        let value_null = format!("{value_arg} must not be NULL");
        cases.extend([
            case(&get, &vr_null, move |f: &Fmu| unsafe {
                f.get_raw(ty, null(), 1, [0u64; 1].as_mut_ptr().cast())
            }),
            case(&get, &value_null, move |f: &Fmu| unsafe {
                f.get_raw(ty, &vr, 1, null_mut())
            }),
            case(&set, &vr_null, move |f: &Fmu| unsafe {
                f.set_raw(ty, null(), 1, [0u64; 1].as_ptr().cast())
            }),
            case(&set, &value_null, move |f: &Fmu| unsafe {
                f.set_raw(ty, &vr, 1, null())
            }),
        ]);
    }
    let logging = func("SetDebugLogging");
    cases.extend([
        case(&logging, "categories must not be NULL", |f: &Fmu| unsafe {
            f.set_debug_logging_raw(true, 1, null())
        }),
        case(&logging, "categories[0] is NULL", |f: &Fmu| unsafe {
            f.set_debug_logging_raw(true, 1, &null())
        }),
        case(
            &logging,
            "unknown log category \"nope\"",
            |f: &Fmu| unsafe { f.set_debug_logging_raw(true, 1, &c"nope".as_ptr()) },
        ),
        case(&func("GetFMUstate"), &state_null, |f: &Fmu| unsafe {
            f.get_state_raw(null_mut())
        }),
        case(&func("SetFMUstate"), &state_is_null, |f: &Fmu| {
            f.set_state(null_mut())
        }),
        case(
            &func("SerializedFMUstateSize"),
            &state_is_null,
            |f: &Fmu| unsafe { f.serialized_size_raw(null_mut(), &mut 0) },
        ),
        case(
            &func("SerializedFMUstateSize"),
            "size must not be NULL",
            |f: &Fmu| unsafe { f.serialized_size_raw(h.state, null_mut()) },
        ),
        case(
            &func("SerializeFMUstate"),
            &state_is_null,
            move |f: &Fmu| unsafe { f.serialize_raw(null_mut(), vec![0; nb].as_mut_ptr(), nb) },
        ),
        case(
            &func("SerializeFMUstate"),
            "serializedState must not be NULL",
            move |f: &Fmu| unsafe { f.serialize_raw(h.state, null_mut(), nb) },
        ),
        case(
            &func("SerializeFMUstate"),
            "too small",
            move |f: &Fmu| unsafe { f.serialize_raw(h.state, vec![0; nb].as_mut_ptr(), nb - 1) },
        ),
        case(
            &func("DeSerializeFMUstate"),
            "serializedState must not be NULL",
            move |f: &Fmu| unsafe { f.deserialize_raw(null(), nb, &mut null_mut()) },
        ),
        case(
            &func("DeSerializeFMUstate"),
            &state_null,
            move |f: &Fmu| unsafe { f.deserialize_raw(h.bytes.as_ptr(), nb, null_mut()) },
        ),
    ]);
    cases
}

/// FMI 2.0's statuses and derivatives.
fn null_cases_fmi2(api: Api2) -> Vec<Case<'static>> {
    unsafe {
        vec![
            case("fmi2GetStatus", "value must not be NULL", move |f: &Fmu| {
                (api.fmi2GetStatus)(f.c, fmi2DoStepStatus, null_mut())
            }),
            case(
                "fmi2GetRealStatus",
                "value must not be NULL",
                move |f: &Fmu| (api.fmi2GetRealStatus)(f.c, fmi2LastSuccessfulTime, null_mut()),
            ),
            case(
                "fmi2GetIntegerStatus",
                "value must not be NULL",
                move |f: &Fmu| (api.fmi2GetIntegerStatus)(f.c, fmi2DoStepStatus, null_mut()),
            ),
            case(
                "fmi2GetBooleanStatus",
                "value must not be NULL",
                move |f: &Fmu| (api.fmi2GetBooleanStatus)(f.c, fmi2Terminated, null_mut()),
            ),
            case(
                "fmi2GetStringStatus",
                "value must not be NULL",
                move |f: &Fmu| (api.fmi2GetStringStatus)(f.c, fmi2PendingStatus, null_mut()),
            ),
            case(
                "fmi2GetDirectionalDerivative",
                "not provided",
                move |f: &Fmu| {
                    (api.fmi2GetDirectionalDerivative)(
                        f.c,
                        null(),
                        1,
                        null(),
                        1,
                        null(),
                        null_mut(),
                    )
                },
            ),
            case(
                "fmi2SetRealInputDerivatives",
                "cannot be interpolated",
                move |f: &Fmu| (api.fmi2SetRealInputDerivatives)(f.c, null(), 1, null(), null()),
            ),
            case(
                "fmi2GetRealOutputDerivatives",
                "not provided",
                move |f: &Fmu| {
                    (api.fmi2GetRealOutputDerivatives)(f.c, null(), 1, null(), null_mut())
                },
            ),
        ]
    }
}

/// FMI 3.0's own pointer arguments: the output flags of fmi3DoStep, the
/// variable dependencies, the types without variables, and every function
/// not provided (which says why before looking at its pointers).
fn null_cases_fmi3(api: Api3, w: Which) -> Vec<Case<'static>> {
    let out = w.outputs()[0];
    let vr = w.vr(w.an_input());
    let mut cases = Vec::new();
    for (i, flag) in [
        "eventHandlingNeeded",
        "terminateSimulation",
        "earlyReturn",
        "lastSuccessfulTime",
    ]
    .into_iter()
    .enumerate()
    {
        cases.push(case(
            "fmi3DoStep",
            &format!("{flag} must not be NULL"),
            move |f: &Fmu| unsafe {
                let mut b = [0u8; 3];
                let mut last = 0.0;
                let mut p = [
                    &mut b[0] as *mut u8,
                    &mut b[1] as *mut u8,
                    &mut b[2] as *mut u8,
                ];
                let mut lp = &mut last as *mut f64;
                if i < 3 {
                    p[i] = null_mut();
                } else {
                    lp = null_mut();
                }
                (api.fmi3DoStep)(f.c, f.t(), f.h, fmi3False, p[0], p[1], p[2], lp)
            },
        ));
    }
    for (func, derivative) in [
        (
            "fmi3GetDirectionalDerivative",
            api.fmi3GetDirectionalDerivative,
        ),
        ("fmi3GetAdjointDerivative", api.fmi3GetAdjointDerivative),
    ] {
        cases.push(case(func, "not provided", move |f: &Fmu| unsafe {
            derivative(f.c, null(), 1, null(), 1, null(), 1, null_mut(), 1)
        }));
    }
    cases.push(case(
        "fmi3GetNumberOfVariableDependencies",
        "nDependencies must not be NULL",
        move |f: &Fmu| unsafe { (api.fmi3GetNumberOfVariableDependencies)(f.c, out, null_mut()) },
    ));
    macro_rules! absent {
        ($($get:ident / $set:ident),*) => {$(
            cases.push(case(stringify!($get), "valueReferences must not be NULL", move |f: &Fmu| unsafe {
                (api.$get)(f.c, null(), 1, [0u64; 1].as_mut_ptr().cast(), 1)
            }));
            cases.push(case(stringify!($get), "values must not be NULL", move |f: &Fmu| unsafe {
                (api.$get)(f.c, &vr, 1, null_mut(), 1)
            }));
            cases.push(case(stringify!($set), "valueReferences must not be NULL", move |f: &Fmu| unsafe {
                (api.$set)(f.c, null(), 1, [0u64; 1].as_ptr().cast(), 1)
            }));
            cases.push(case(stringify!($set), "values must not be NULL", move |f: &Fmu| unsafe {
                (api.$set)(f.c, &vr, 1, null(), 1)
            }));
        )*};
    }
    absent!(
        fmi3GetFloat32 / fmi3SetFloat32,
        fmi3GetInt8 / fmi3SetInt8,
        fmi3GetUInt8 / fmi3SetUInt8,
        fmi3GetInt16 / fmi3SetInt16,
        fmi3GetUInt16 / fmi3SetUInt16,
        fmi3GetUInt32 / fmi3SetUInt32,
        fmi3GetInt64 / fmi3SetInt64,
        fmi3GetUInt64 / fmi3SetUInt64
    );
    unsafe {
        cases.extend([
            case(
                "fmi3GetBinary",
                "valueReferences must not be NULL",
                move |f: &Fmu| (api.fmi3GetBinary)(f.c, null(), 1, &mut 0, &mut null(), 1),
            ),
            case(
                "fmi3GetBinary",
                "valueSizes must not be NULL",
                move |f: &Fmu| (api.fmi3GetBinary)(f.c, &vr, 1, null_mut(), &mut null(), 1),
            ),
            case(
                "fmi3GetBinary",
                "values must not be NULL",
                move |f: &Fmu| (api.fmi3GetBinary)(f.c, &vr, 1, &mut 0, null_mut(), 1),
            ),
            case(
                "fmi3SetBinary",
                "valueReferences must not be NULL",
                move |f: &Fmu| (api.fmi3SetBinary)(f.c, null(), 1, &0, &null(), 1),
            ),
            case(
                "fmi3SetBinary",
                "valueSizes must not be NULL",
                move |f: &Fmu| (api.fmi3SetBinary)(f.c, &vr, 1, null(), &null(), 1),
            ),
            case(
                "fmi3SetBinary",
                "values must not be NULL",
                move |f: &Fmu| (api.fmi3SetBinary)(f.c, &vr, 1, &0, null(), 1),
            ),
            case(
                "fmi3GetClock",
                "valueReferences must not be NULL",
                move |f: &Fmu| (api.fmi3GetClock)(f.c, null(), 1, &mut 0),
            ),
            case("fmi3GetClock", "values must not be NULL", move |f: &Fmu| {
                (api.fmi3GetClock)(f.c, &vr, 1, null_mut())
            }),
            case(
                "fmi3SetClock",
                "valueReferences must not be NULL",
                move |f: &Fmu| (api.fmi3SetClock)(f.c, null(), 1, &0),
            ),
            case("fmi3SetClock", "values must not be NULL", move |f: &Fmu| {
                (api.fmi3SetClock)(f.c, &vr, 1, null())
            }),
        ]);
        let (n, m) = (null_mut(), null_mut());
        cases.extend([
            case(
                "fmi3UpdateDiscreteStates",
                "no Event Mode",
                move |f: &Fmu| (api.fmi3UpdateDiscreteStates)(f.c, n, n, n, n, n, m),
            ),
            case("fmi3GetIntervalDecimal", "no clocks", move |f: &Fmu| {
                (api.fmi3GetIntervalDecimal)(f.c, null(), 1, null_mut(), null_mut())
            }),
            case("fmi3GetIntervalFraction", "no clocks", move |f: &Fmu| {
                (api.fmi3GetIntervalFraction)(f.c, null(), 1, null_mut(), null_mut(), null_mut())
            }),
            case("fmi3GetShiftDecimal", "no clocks", move |f: &Fmu| {
                (api.fmi3GetShiftDecimal)(f.c, null(), 1, null_mut())
            }),
            case("fmi3GetShiftFraction", "no clocks", move |f: &Fmu| {
                (api.fmi3GetShiftFraction)(f.c, null(), 1, null_mut(), null_mut())
            }),
            case("fmi3SetIntervalDecimal", "no clocks", move |f: &Fmu| {
                (api.fmi3SetIntervalDecimal)(f.c, null(), 1, null())
            }),
            case("fmi3SetIntervalFraction", "no clocks", move |f: &Fmu| {
                (api.fmi3SetIntervalFraction)(f.c, null(), 1, null(), null())
            }),
            case("fmi3SetShiftDecimal", "no clocks", move |f: &Fmu| {
                (api.fmi3SetShiftDecimal)(f.c, null(), 1, null())
            }),
            case("fmi3SetShiftFraction", "no clocks", move |f: &Fmu| {
                (api.fmi3SetShiftFraction)(f.c, null(), 1, null(), null())
            }),
            case(
                "fmi3GetOutputDerivatives",
                "not provided",
                move |f: &Fmu| {
                    (api.fmi3GetOutputDerivatives)(f.c, null(), 1, null(), null_mut(), 1)
                },
            ),
            case(
                "fmi3CompletedIntegratorStep",
                "Co-Simulation only",
                move |f: &Fmu| (api.fmi3CompletedIntegratorStep)(f.c, fmi3True, n, n),
            ),
            case(
                "fmi3SetContinuousStates",
                "Co-Simulation only",
                move |f: &Fmu| (api.fmi3SetContinuousStates)(f.c, null(), 1),
            ),
            case(
                "fmi3GetContinuousStateDerivatives",
                "Co-Simulation only",
                move |f: &Fmu| (api.fmi3GetContinuousStateDerivatives)(f.c, m, 1),
            ),
            case(
                "fmi3GetEventIndicators",
                "Co-Simulation only",
                move |f: &Fmu| (api.fmi3GetEventIndicators)(f.c, m, 1),
            ),
            case(
                "fmi3GetContinuousStates",
                "Co-Simulation only",
                move |f: &Fmu| (api.fmi3GetContinuousStates)(f.c, m, 1),
            ),
            case(
                "fmi3GetNominalsOfContinuousStates",
                "Co-Simulation only",
                move |f: &Fmu| (api.fmi3GetNominalsOfContinuousStates)(f.c, m, 1),
            ),
            case(
                "fmi3GetNumberOfEventIndicators",
                "Co-Simulation only",
                move |f: &Fmu| (api.fmi3GetNumberOfEventIndicators)(f.c, null_mut()),
            ),
            case(
                "fmi3GetNumberOfContinuousStates",
                "Co-Simulation only",
                move |f: &Fmu| (api.fmi3GetNumberOfContinuousStates)(f.c, null_mut()),
            ),
        ]);
    }
    cases
}

on_both_faces!(null_pointer_arguments_are_refused_naming_the_argument);

fn null_pointer_arguments_are_refused_naming_the_argument(face: Face) {
    let lib = Library::open(face);
    for api in [Api::rlib(face), lib.api] {
        for w in MODELS {
            let helper = Helper::new(api, w);
            let mut cases = null_cases_common(face, w, &helper);
            cases.extend(match api {
                Api::Fmi2(a) => null_cases_fmi2(a),
                Api::Fmi3(a) => null_cases_fmi3(a, w),
            });
            for (func, words, run) in &cases {
                let f = reach(api, w, St::StepComplete);
                let r = run(&f);
                refused(&f, r, func, &[words]);
            }
            // FreeFMUstate ignores NULL (both levels).
            let f = reach(api, w, St::StepComplete);
            unsafe {
                assert_eq!(f.free_state_raw(null_mut()), Status::OK);
                assert_eq!(f.free_state_raw(&mut null_mut()), Status::OK);
            }
        }
    }
}

on_both_faces!(
    zero_references_are_ok_even_with_null_arrays,
    unknown_references_are_refused_naming_the_reference,
    wrong_types_are_refused_naming_the_variable,
    outputs_cannot_be_set_in_any_state,
    fixed_parameters_are_frozen_after_initialization_tunable_ones_are_not,
);

fn zero_references_are_ok_even_with_null_arrays(face: Face) {
    let api = Api::rlib(face);
    for w in MODELS {
        for st in [St::InitializationMode, St::StepComplete] {
            let f = reach(api, w, st);
            for ty in Ty::ALL {
                unsafe {
                    assert_eq!(f.get_raw(ty, null(), 0, null_mut()), Status::OK, "{ty:?}");
                    assert_eq!(f.set_raw(ty, null(), 0, null()), Status::OK, "{ty:?}");
                }
            }
            assert!(f.log.errors().is_empty(), "{}", f.log.text());
        }
    }
}

fn unknown_references_are_refused_naming_the_reference(face: Face) {
    let api = Api::rlib(face);
    for w in MODELS {
        for vr in face.unknown_vrs(w) {
            let word = format!("unknown value reference {vr}");
            for ty in Ty::ALL {
                let f = reach(api, w, St::StepComplete);
                let r = f.get_any(ty, vr).0;
                refused(&f, r, &face.func(&format!("Get{}", ty.op())), &[&word]);
                let f = reach(api, w, St::StepComplete);
                let r = f.set_any(ty, vr, 0.0);
                refused(&f, r, &face.func(&format!("Set{}", ty.op())), &[&word]);
            }
        }
    }
}

fn wrong_types_are_refused_naming_the_variable(face: Face) {
    let api = Api::rlib(face);
    for w in MODELS {
        for v in w.variables() {
            let words = |as_: Ty| {
                format!(
                    "variable \"{}\" (vr={}) is {}, not {}",
                    v.name,
                    v.vr,
                    face.type_name(v.ty),
                    as_.name(face)
                )
            };
            for ty in Ty::ALL.into_iter().filter(|&t| t != Ty::of(v.ty)) {
                let g = reach(api, w, St::StepComplete);
                let r = g.get_any(ty, v.vr).0;
                refused(&g, r, &face.func(&format!("Get{}", ty.op())), &[&words(ty)]);
                // Set* need a settable state: a fresh instance each time.
                if v.causality != Causality::Output {
                    let f = Fmu::new(api, w);
                    let r = f.set_any(ty, v.vr, 1.0);
                    refused(&f, r, &face.func(&format!("Set{}", ty.op())), &[&words(ty)]);
                }
            }
        }
    }
}

fn outputs_cannot_be_set_in_any_state(face: Face) {
    let api = Api::rlib(face);
    for w in MODELS {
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
                    face.state_name(st)
                );
                let ty = Ty::of(v.ty);
                refused(
                    &f,
                    f.set_any(ty, v.vr, 0.0),
                    &face.func(&format!("Set{}", ty.op())),
                    &[&words],
                );
            }
        }
    }
}

/// The current value of a parameter, set again with its own type.
fn set_same(f: &Fmu, v: &eha_fmu::fmi::model::Variable) -> (String, Status) {
    let ty = Ty::of(v.ty);
    let (s, x) = f.get_any(ty, v.vr);
    assert_eq!(s, Status::OK, "{}", f.log.text());
    let x = match ty {
        Ty::Real => f64::from_bits(x),
        _ => x as i64 as f64,
    };
    (f.func(&format!("Set{}", ty.op())), f.set_any(ty, v.vr, x))
}

fn fixed_parameters_are_frozen_after_initialization_tunable_ones_are_not(face: Face) {
    let api = Api::rlib(face);
    for w in MODELS {
        let mut f = Fmu::new(api, w);
        let params = w
            .variables()
            .iter()
            .filter(|v| v.causality == Causality::Parameter);
        for v in params {
            assert_eq!(f.reset(), Status::OK);
            f.init();
            ok(f.step(), &f);
            f.log.clear();
            let (func, r) = set_same(&f, v);
            if v.variability == Variability::Fixed {
                let words = format!(
                    "cannot set \"{}\" (vr={}) in state {}: it is a fixed parameter",
                    v.name,
                    v.vr,
                    face.state_name(St::StepComplete)
                );
                refused(&f, r, &func, &[&words]);
            } else {
                assert!(
                    matches!(r, Status::OK | Status::Warning),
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

on_both_faces!(
    non_finite_parameters_and_inputs_are_refused_naming_the_variable,
    invalid_parameter_values_are_refused_at_exit_naming_the_parameter,
    a_degenerate_linear_surface_is_refused,
    invalid_tunable_values_between_steps_are_refused_and_change_nothing,
    a_diverging_closed_loop_is_reported_with_discard_and_terminated,
    a_step_beyond_the_work_bound_is_refused_not_hung,
    the_seed_euler_plant_moves_at_sample_instants_for_off_grid_steps,
    closed_loop_rollback_and_serialization_are_bitwise_exact,
    a_state_restores_the_fmi_state_too_and_recovers_from_errors,
    bad_serialized_bytes_are_refused_never_crash,
    tampered_states_with_a_valid_checksum_never_crash_or_hang,
    sixteen_instances_of_each_fmu_stay_independent,
    concurrent_instances_on_threads_match_sequential_runs,
    first_use_of_a_freshly_loaded_library_from_many_threads,
    reset_restores_everything,
    load_use_free_unload_many_times_leaks_nothing,
);

fn non_finite_parameters_and_inputs_are_refused_naming_the_variable(face: Face) {
    let api = Api::rlib(face);
    for w in MODELS {
        let mut f = Fmu::new(api, w);
        // The controller's measurements are the exception: a NaN there is a
        // missing measurement when its z_*_valid is false, which the master
        // may set after it; doStep refuses one marked valid
        // (measurements_are_checked_at_do_step, below).
        let reals = w
            .variables()
            .iter()
            .filter(|v| v.ty == VarType::Real && v.causality != Causality::Output)
            .filter(|v| !is_measurement(w, v));
        for v in reals {
            for x in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
                for st in [St::Instantiated, St::InitializationMode] {
                    assert_eq!(f.reset(), Status::OK);
                    if st == St::InitializationMode {
                        ok(f.setup(None), &f);
                        ok(f.enter(), &f);
                    }
                    f.log.clear();
                    let r = f.set_real_vr(v.vr, x);
                    refused(&f, r, &face.func("SetReal"), &[&format!("'{}'", v.name)]);
                    // Nothing changed: the value reads back as before.
                    if st == St::InitializationMode {
                        if face == Face::Fmi2 {
                            let fresh = (w.info().instantiate)().get_real(v.vr);
                            assert_eq!(f.get_vr(v.vr).1.to_bits(), fresh.to_bits(), "{}", v.name);
                        }
                        let twin = Fmu::new(api, w);
                        ok(twin.setup(None), &twin);
                        ok(twin.enter(), &twin);
                        unchanged_by_refusal(&f, &twin, &v.name);
                    }
                }
            }
        }
        // Inputs also between steps.
        for input in w
            .variables()
            .iter()
            .filter(|v| v.causality == Causality::Input && v.ty == VarType::Real)
            .filter(|v| !is_measurement(w, v))
        {
            let f = reach(api, w, St::StepComplete);
            refused(
                &f,
                f.set_real_vr(input.vr, f64::NAN),
                &face.func("SetReal"),
                &[&format!("'{}'", input.name), "finite"],
            );
        }
        // A measurement: NaN is taken, and refused by doStep while its
        // valid flag is true, naming both.
        for input in w.variables().iter().filter(|v| is_measurement(w, v)) {
            let f = reach(api, w, St::StepComplete);
            ok(f.set_real_vr(input.vr, f64::NAN), &f);
            f.log.clear();
            let r = f.step_at(f.t());
            refused(
                &f,
                r,
                &face.func("DoStep"),
                &[
                    &format!("'{}'", input.name),
                    &format!("{}_valid", input.name),
                ],
            );
        }
    }
}

/// The controller's measurement inputs, z_pos and z_vel (each with a
/// z_*_valid flag).
fn is_measurement(w: Which, v: &eha_fmu::fmi::model::Variable) -> bool {
    w.info().model_identifier == "EhaController" && (v.name == "z_pos" || v.name == "z_vel")
}

/// The serialized FMU state of `f` (available in every state, Error too).
fn state_bytes(f: &Fmu) -> Vec<u8> {
    let s = f.get_state();
    let bytes = f.serialize(s);
    f.free_state(s);
    bytes
}

/// A refused Set changed nothing: the FMU state of `f` (now in the Error
/// state) is that of `twin`, an instance brought to the same point without
/// the refused call and then into the Error state by an illegal one. (FMI
/// 3.0 allows no getter after an error, FMI 2.0 also reads the value back.)
fn unchanged_by_refusal(f: &Fmu, twin: &Fmu, name: &str) {
    assert_eq!(twin.step_at(99.0), Status::Error, "{}", twin.log.text());
    assert!(
        state_bytes(f) == state_bytes(twin),
        "a refused value of {name} changed the FMU state"
    );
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

fn invalid_parameter_values_are_refused_at_exit_naming_the_parameter(face: Face) {
    let api = Api::rlib(face);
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
            &face.func("ExitInitializationMode"),
            &[&format!("parameter '{name}'")],
        );
        // ... and no step is possible.
        assert_eq!(f.step_at(0.0), Status::Error, "{}", f.log.text());
    }
}

/// The linear SMC's "C G = 0" names c_acc: G = (0, 0, g3).
fn a_degenerate_linear_surface_is_refused(face: Face) {
    for alg in [1.0, 3.0] {
        let f = Fmu::new(Api::rlib(face), Which::Controller);
        ok(f.setup(None), &f);
        ok(f.enter(), &f);
        for (n, v) in [("algorithm", alg), ("surface", 0.0), ("c_acc", 0.0)] {
            ok(f.set_param(n, v), &f);
        }
        let r = f.exit();
        assert_eq!(r, Status::Error);
        let e = f.log.errors().join("\n");
        assert!(
            e.contains("C G = c_acc Ts gain = 0") && e.contains("'c_acc'"),
            "{e}"
        );
    }
}

fn invalid_tunable_values_between_steps_are_refused_and_change_nothing(face: Face) {
    let api = Api::rlib(face);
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
        refused(&f, r, &face.func("SetReal"), &[&format!("'{name}'")]);
        if face == Face::Fmi2 {
            assert_eq!(
                f.get(name).to_bits(),
                before.to_bits(),
                "{name} must keep its value"
            );
        }
        let mut twin = Fmu::new(api, w);
        twin.init_with(init);
        ok(twin.step(), &twin);
        unchanged_by_refusal(&f, &twin, name);
    }
}

fn a_diverging_closed_loop_is_reported_with_discard_and_terminated(face: Face) {
    let api = Api::rlib(face);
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
            Status::OK => {}
            Status::Discard => {
                discarded = Some((k, t, c));
                break;
            }
            s => panic!("{s:?}: {}", c.log.text()),
        }
        ok(p.set("u", c.get("u")), &p);
        match p.step() {
            Status::OK => {}
            Status::Discard => {
                discarded = Some((k, t, p));
                break;
            }
            s => panic!("{s:?}: {}", p.log.text()),
        }
    }
    // Whichever notices first (the controller's estimate leaves the
    // physical range, or the plant overflows) must say so.
    let (k, t, mut f) = discarded.expect("the loop must diverge and say so");
    // (measured: sample 10 with the default input-delay compensation)
    assert!(k > 5, "diverged only after a while: k = {k}");
    assert_eq!(f.terminated(), (Status::OK, true));
    assert_eq!(f.last_successful_time(), (Status::OK, t));
    let log = f.log.text();
    assert!(
        log.contains(&format!("{}: step from {t:?} discarded", f.func("DoStep")))
            && log.contains("diverged"),
        "{log}"
    );
    assert!(f
        .log
        .snapshot()
        .iter()
        .any(|m| m.status == Status::Discard && m.category == "logStatusDiscard"));
    // The last good outputs stay readable; no further step.
    assert!(f
        .output_bits()
        .iter()
        .all(|b| f64::from_bits(*b).is_finite()));
    assert_eq!(f.step(), Status::Error);
    assert!(f.log.text().contains(&format!(
        "illegal call sequence in state {}",
        face.state_name(St::StepFailed)
    )));
}

fn a_step_beyond_the_work_bound_is_refused_not_hung(face: Face) {
    let api = Api::rlib(face);
    for w in MODELS {
        // h = 1e300 with no stop time: far more samples than one doStep executes.
        let f = reach(api, w, St::StepComplete);
        let r = f.do_step(f.t(), 1e300);
        refused(&f, r, &face.func("DoStep"), &["per doStep call"]);
        // A long but bounded step is fine (10 s of 1 ms samples).
        let f = reach(api, w, St::StepComplete);
        let r = f.do_step(f.t(), 10.0);
        assert_eq!(r, Status::OK, "{}", f.log.text());
    }
    // A tiny but valid Ts makes every step huge.
    let mut f = Fmu::new(api, Which::Controller);
    f.init_with(&[("Ts", 1e-300), ("surface", 0.0)]);
    refused(
        &f,
        f.step_at(0.0),
        &face.func("DoStep"),
        &["per doStep call"],
    );
}

fn the_seed_euler_plant_moves_at_sample_instants_for_off_grid_steps(face: Face) {
    // h = Ts/2: the map fires at each Ts grid crossing, so every other
    // communication point equals the h = Ts run.
    let mut half = Fmu::new(Api::rlib(face), Which::Plant);
    half.init_with(&[
        ("integration", 2.0),
        ("model", 1.0),
        ("process_noise", 0.0),
        ("measurement_noise", 0.0),
    ]);
    half.h = 0.5e-3;
    let mut full = Fmu::new(Api::rlib(face), Which::Plant);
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

fn closed_loop_rollback_and_serialization_are_bitwise_exact(face: Face) {
    let api = Api::rlib(face);
    let mut lp = Loop::new(api, &[], &[]);
    lp.run(1000);
    let (sc, sp) = (lp.c.get_state(), lp.p.get_state());
    let first = lp.run(500);
    assert_eq!(lp.c.set_state(sc), Status::OK);
    assert_eq!(lp.p.set_state(sp), Status::OK);
    lp.c.steps = 1000;
    lp.p.steps = 1000;
    let again = lp.run(500);
    assert!(first == again, "restored run differs");

    // Serialize, deserialize into fresh instances, continue.
    let (bc, bp) = (lp.c.serialize(sc), lp.p.serialize(sp));
    lp.c.free_state(sc);
    lp.p.free_state(sp);
    let lib = Library::open(face);
    for api2 in [api, lib.api] {
        let mut fresh = Loop {
            c: Fmu::new(api2, Which::Controller),
            p: Fmu::new(api2, Which::Plant),
        };
        for (f, bytes) in [(&mut fresh.c, &bc), (&mut fresh.p, &bp)] {
            let (r, s) = f.deserialize(bytes);
            assert_eq!(r, Status::OK, "{}", f.log.text());
            assert_eq!(f.set_state(s), Status::OK, "{}", f.log.text());
            f.free_state(s);
            f.steps = 1000;
            if face == Face::Fmi2 {
                // FMI 3.0 reports lastSuccessfulTime only from fmi3DoStep
                // (the next step, from 1.0, checks the restored time).
                assert_eq!(f.last_successful_time().1, 1.0);
            }
        }
        let cont = fresh.run(500);
        assert!(first == cont, "deserialized run differs");
        // The fresh pair can be terminated and reset like any other.
        ok(fresh.c.terminate(), &fresh.c);
        ok(fresh.p.terminate(), &fresh.p);
    }
}

fn a_state_restores_the_fmi_state_too_and_recovers_from_errors(face: Face) {
    let api = Api::rlib(face);
    for w in MODELS {
        let mut f = reach(api, w, St::StepComplete);
        let s = f.get_state();
        let bits = f.output_bits();
        // Break the instance, then roll back (FMI 2.0 section 2.1.3, FMI 3.0
        // section 2.2.3).
        assert_eq!(f.step_at(5.0), Status::Error);
        assert_eq!(f.set_state(s), Status::OK, "{}", f.log.text());
        assert_eq!(f.output_bits(), bits);
        ok(f.step(), &f);
        // A state of StepFailed restores StepFailed.
        let g = reach(api, w, St::StepFailed);
        let sf = g.get_state();
        assert_eq!(f.set_state(sf), Status::OK);
        if face == Face::Fmi2 {
            // FMI 3.0 reports terminateSimulation only from fmi3DoStep.
            assert_eq!(f.terminated(), (Status::OK, true));
        }
        f.log.clear();
        assert_eq!(f.step_at(0.0), Status::Error);
        assert!(
            f.log
                .text()
                .contains(&format!("in state {}", face.state_name(St::StepFailed))),
            "{}",
            f.log.text()
        );
        g.free_state(sf);
        f.free_state(s);
    }
}

fn bad_serialized_bytes_are_refused_never_crash(face: Face) {
    let api = Api::rlib(face);
    let mut serialized = Vec::new();
    for w in MODELS {
        let mut f = Fmu::new(api, w);
        f.init();
        for _ in 0..10 {
            ok(f.step(), &f);
        }
        let s = f.get_state();
        serialized.push(f.serialize(s));
        f.free_state(s);
    }
    for (i, w) in MODELS.into_iter().enumerate() {
        let good = &serialized[i];
        let other = &serialized[(i + 1) % MODELS.len()];
        // Deserializing stays legal in the Error state: one instance.
        let f = reach(api, w, St::StepComplete);
        let bad = |bytes: &[u8], why: &str, word: &str| {
            f.log.clear();
            let (r, s) = f.deserialize(bytes);
            assert!(s.is_null(), "{why}: no state on failure");
            refused(&f, r, &face.func("DeSerializeFMUstate"), &[word]);
        };
        bad(
            other,
            "other FMU",
            &format!("belongs to the FMU with {}", face.id_name()),
        );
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
        assert_eq!(r, Status::OK, "{}", f.log.text());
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
/// working; never Status::Fatal, never a hang.
fn tampered_states_with_a_valid_checksum_never_crash_or_hang(face: Face) {
    let (tx, rx) = std::sync::mpsc::channel();
    std::thread::spawn(move || {
        let api = Api::rlib(face);
        let mut counts = [0usize; 2];
        for w in MODELS {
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
                    assert_ne!(r, Status::Fatal);
                    if r != Status::OK {
                        counts[0] += 1;
                        continue;
                    }
                    counts[1] += 1;
                    let r = g.set_state(s);
                    g.free_state(s);
                    assert_ne!(r, Status::Fatal);
                    g.steps = 10;
                    for _ in 0..3 {
                        let r = g.step();
                        assert_ne!(r, Status::Fatal, "byte {i} ^ {x:#x}: {}", g.log.text());
                        let vrs = w.outputs();
                        let mut out = vec![0.0; vrs.len()];
                        unsafe {
                            g.get_raw(Ty::Real, vrs.as_ptr(), vrs.len(), out.as_mut_ptr().cast())
                        };
                        if r != Status::OK {
                            break;
                        }
                    }
                    assert!(
                        g.log.snapshot().iter().all(|m| m.status != Status::Fatal),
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

fn sixteen_instances_of_each_fmu_stay_independent(face: Face) {
    let api = Api::rlib(face);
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

fn concurrent_instances_on_threads_match_sequential_runs(face: Face) {
    let api = Api::rlib(face);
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

fn first_use_of_a_freshly_loaded_library_from_many_threads(face: Face) {
    // The GUID and variable-table caches are initialised on first use.
    let lib = Library::open(face);
    let api = lib.api;
    let traces: Vec<Vec<u64>> = std::thread::scope(|s| {
        let handles: Vec<_> = (0..16)
            .map(|_| s.spawn(move || Loop::new(api, &[], &[]).run(50)))
            .collect();
        handles.into_iter().map(|h| h.join().unwrap()).collect()
    });
    assert!(traces.iter().all(|t| *t == traces[0]));
}

fn reset_restores_everything(face: Face) {
    let api = Api::rlib(face);
    let (cp, pp) = params_k(2);
    let mut lp = Loop::new(api, &cp, &pp);
    let first = lp.run(500);
    let default_run = Loop::new(api, &[], &[]).run(500);
    assert!(first != default_run);

    // Reset, same parameters again: the same run.
    for f in [&mut lp.c, &mut lp.p] {
        assert_eq!(f.reset(), Status::OK);
    }
    lp.c.init_with(&cp);
    lp.p.init_with(&pp);
    assert!(lp.run(500) == first, "run after reset differs");

    // Reset without parameters: every start value is back.
    for f in [&mut lp.c, &mut lp.p] {
        assert_eq!(f.reset(), Status::OK);
        ok(f.setup(None), f);
        ok(f.enter(), f);
        let fresh = Fmu::new(api, f.which);
        ok(fresh.setup(None), &fresh);
        ok(fresh.enter(), &fresh);
        for v in f.which.variables() {
            let vr = v.vr;
            let ty = Ty::of(v.ty);
            let (a, b) = (f.get_any(ty, vr).1, fresh.get_any(ty, vr).1);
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
    for w in MODELS {
        for st in STATES {
            let mut f = reach(api, w, st);
            assert_eq!(f.reset(), Status::OK, "{st:?}: {}", f.log.text());
            f.init();
            let mut g = Fmu::new(api, w);
            g.init();
            for _ in 0..50 {
                ok(f.step(), &f);
                ok(g.step(), &g);
            }
            assert_eq!(f.output_bits(), g.output_bits(), "{w:?} reset from {st:?}");
            assert_eq!(f.terminated(), (Status::OK, false));
        }
    }
}

// ----- loading and unloading ------------------------------------------------------

fn library_is_mapped(path: &std::path::Path) -> bool {
    let maps = std::fs::read_to_string("/proc/self/maps").unwrap_or_default();
    let p = path.to_string_lossy();
    maps.lines().any(|l| l.ends_with(&*p))
}

/// One load, use, free, unload cycle of a library through `face`.
fn load_use_unload(path: &std::path::Path, face: Face) {
    let lib = Library::open_path(path, face);
    let mut lp = Loop::new(lib.api, &[], &[]);
    lp.run(20);
    let s = lp.c.get_state();
    let b = lp.c.serialize(s);
    lp.c.free_state(s);
    let (r, s) = lp.c.deserialize(&b);
    assert_eq!(r, Status::OK);
    lp.c.free_state(s);
    drop(lp); // FreeInstance x 2
    drop(lib); // dlclose
}

const CHILD: &str = "EHA_LOAD_UNLOAD_CHILD";

/// Run by the next tests in a child process of its own, so that no other
/// test's allocations blur the measurement; CHILD names the face (2, 3) and
/// the library (3only: the FMI 3.0-only one, else the one built with the
/// tests).
#[test]
fn load_unload_child() {
    let (path, face) = match std::env::var(CHILD).as_deref() {
        Ok("2") => (so_path(), Face::Fmi2),
        Ok("3") => (so_path(), Face::Fmi3),
        Ok("3only") => (fmi3_only_path().expect("built"), Face::Fmi3),
        _ => return,
    };
    for _ in 0..20 {
        load_use_unload(&path, face);
    }
    let before = rss_bytes();
    for _ in 0..300 {
        load_use_unload(&path, face);
    }
    let grown = rss_bytes().saturating_sub(before);
    println!(
        "\nRSS_GROWTH_KB={} MAPPED={}",
        grown >> 10,
        library_is_mapped(&path)
    );
}

fn load_use_free_unload_many_times_leaks_nothing(face: Face) {
    check_load_unload_cycles(&face.version()[..1]);
}

#[test]
fn the_fmi3_only_library_loads_and_unloads_many_times_leaking_nothing() {
    if fmi3_only_path().is_none() {
        eprintln!("the FMI 3.0-only library is not built (scripts/build_fmus.sh): skipped");
        return;
    }
    check_load_unload_cycles("3only");
}

/// Run `load_unload_child` for `child` (see there) and check its measurement.
fn check_load_unload_cycles(child: &str) {
    let out = std::process::Command::new(std::env::current_exe().unwrap())
        .args([
            "--exact",
            "load_unload_child",
            "--nocapture",
            "--test-threads=1",
        ])
        .env(CHILD, child)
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
    eprintln!("300 load/use/unload cycles ({CHILD}={child}): {line}");
    // A leaked pair of variable tables is ~16 kB a cycle (5 MB here); a
    // library copy that is never unmapped is megabytes each.
    assert!(kb < 1500, "RSS grew by {kb} kB over 300 load/unload cycles");
    assert!(
        line.ends_with("MAPPED=false"),
        "dlclose did not unload the library: {line}"
    );
}
