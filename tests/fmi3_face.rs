//! What only FMI 3.0 has, through its C ABI (the rlib's exports, the
//! dlopen'ed library built with the tests, and the FMI 3.0-only library of
//! scripts/build_fmus.sh when it has been built): the function x state
//! table of FMI 3.0 Co-Simulation over every function, NULL and foreign
//! instances (an FMI 2.0 instance passed to FMI 3.0 functions) for every
//! function, instantiation, nValues, the independent variable `time`, the
//! output flags of a discarded step, and every not-provided function
//! returning fmi3Error with a message.
//!
//! Everything FMI 3.0 shares with FMI 2.0 (NULL arguments, unknown
//! references, wrong types, values, FMU states, instances, threads, reset,
//! loading) is in fmi_robustness.rs, run on both faces.
#![allow(non_snake_case, clippy::type_complexity)]

mod fmi_support;

use std::collections::HashMap;
use std::ffi::{c_void, CString};
use std::ptr::{null, null_mut};

use eha_fmu::fmi::fmi3::exports::TIME_VR;
use eha_fmu::fmi::fmi3::types::*;
use eha_fmu::fmi::model::{Causality, VarType};
use fmi_support::*;

fn rlib3() -> Api {
    Api::rlib(Face::Fmi3)
}

fn a3(f: &Fmu) -> Api3 {
    *f.api.v3()
}

// ----- the function x state table ---------------------------------------------

/// The FMI 3.0 Co-Simulation table (section 4.2, no Event Mode, no
/// Configuration Mode), written out here independently of the
/// implementation: per function, whether a call is legal in a state. In
/// Error only FMU-state operations, fmi3Reset, fmi3SetDebugLogging and
/// fmi3FreeInstance (section 2.2.3).
fn standard_allows(op: &str, s: St) -> bool {
    use St::*;
    let get = matches!(
        s,
        InitializationMode | StepComplete | StepFailed | Terminated
    );
    let set = matches!(s, Instantiated | InitializationMode | StepComplete);
    match op {
        "fmi3SetDebugLogging" | "fmi3Reset" => true,
        "fmi3GetFMUState" | "fmi3SetFMUState" | "fmi3FreeFMUState" => true,
        "fmi3SerializedFMUStateSize" | "fmi3SerializeFMUState" | "fmi3DeserializeFMUState" => true,
        "fmi3EnterInitializationMode" => s == Instantiated,
        "fmi3ExitInitializationMode" => s == InitializationMode,
        "fmi3DoStep" => s == StepComplete,
        "fmi3Terminate" => matches!(s, StepComplete | StepFailed),
        "fmi3GetNumberOfVariableDependencies" | "fmi3GetVariableDependencies" => s != Error,
        "fmi3GetDirectionalDerivative" | "fmi3GetAdjointDerivative" => get,
        "fmi3GetOutputDerivatives" => matches!(s, StepComplete | StepFailed | Terminated),
        op if op.starts_with("fmi3Get") => get,
        op if op.starts_with("fmi3Set") => set,
        _ => unreachable!("{op}"),
    }
}

/// Exported, not provided: fmi3Error with the reason wherever the call is
/// legal (everywhere for the functions of other interfaces and modes).
const NOT_PROVIDED_IN_CS: [&str; 3] = [
    "fmi3GetDirectionalDerivative",
    "fmi3GetAdjointDerivative",
    "fmi3GetOutputDerivatives",
];

/// One call with valid arguments: (instance, API, helper, state, time).
type Call = Box<dyn Fn(fmi3Instance, Api3, &Helper, St, f64) -> fmi3Status>;

fn call(f: impl Fn(fmi3Instance, Api3, &Helper, St, f64) -> fmi3Status + 'static) -> Call {
    Box::new(f)
}

/// Every FMI 3.0 function that takes an instance (fmi3FreeInstance is
/// tested from every state in fmi_robustness.rs), with valid arguments for
/// the states where it is legal: the functions this FMU provides, then
/// those it does not.
fn calls(w: Which) -> (Vec<(&'static str, Call)>, Vec<(&'static str, Call)>) {
    let out = w.outputs()[0];
    let input = w.vr(w.an_input());
    let int_vr = w.first_of_type(VarType::Integer).vr;
    let bool_vr = w.first_of_type(VarType::Boolean).vr;
    // Fixed parameters may be set before initialization only: none after.
    let n_param = |st: St| matches!(st, St::Instantiated | St::InitializationMode) as usize;
    let (int0, bool0) = (start_int(w, int_vr), start_bool(w, bool_vr) as u8);
    let provided: Vec<(&'static str, Call)> = vec![
        (
            "fmi3SetDebugLogging",
            call(|c, a, _, _, _| unsafe { (a.fmi3SetDebugLogging)(c, fmi3True, 0, null()) }),
        ),
        (
            "fmi3EnterInitializationMode",
            call(|c, a, _, _, _| unsafe {
                (a.fmi3EnterInitializationMode)(c, fmi3False, 0.0, 0.0, fmi3False, 0.0)
            }),
        ),
        (
            "fmi3ExitInitializationMode",
            call(|c, a, _, _, _| unsafe { (a.fmi3ExitInitializationMode)(c) }),
        ),
        (
            "fmi3Terminate",
            call(|c, a, _, _, _| unsafe { (a.fmi3Terminate)(c) }),
        ),
        (
            "fmi3Reset",
            call(|c, a, _, _, _| unsafe { (a.fmi3Reset)(c) }),
        ),
        (
            "fmi3GetFloat64",
            call(move |c, a, _, _, _| unsafe { (a.fmi3GetFloat64)(c, &out, 1, &mut 0.0, 1) }),
        ),
        (
            "fmi3GetInt32",
            call(move |c, a, _, _, _| unsafe { (a.fmi3GetInt32)(c, &int_vr, 1, &mut 0, 1) }),
        ),
        (
            "fmi3GetBoolean",
            call(move |c, a, _, _, _| unsafe { (a.fmi3GetBoolean)(c, &bool_vr, 1, &mut 0, 1) }),
        ),
        (
            "fmi3SetFloat64",
            call(move |c, a, _, _, _| unsafe { (a.fmi3SetFloat64)(c, &input, 1, &0.0, 1) }),
        ),
        (
            "fmi3SetInt32",
            call(move |c, a, _, st, _| unsafe {
                (a.fmi3SetInt32)(c, &int_vr, n_param(st), &int0, n_param(st))
            }),
        ),
        (
            "fmi3SetBoolean",
            call(move |c, a, _, st, _| unsafe {
                (a.fmi3SetBoolean)(c, &bool_vr, n_param(st), &bool0, n_param(st))
            }),
        ),
        // The types without variables: no references, only the state check.
        (
            "fmi3GetFloat32",
            call(|c, a, _, _, _| unsafe { (a.fmi3GetFloat32)(c, null(), 0, null_mut(), 0) }),
        ),
        (
            "fmi3GetInt8",
            call(|c, a, _, _, _| unsafe { (a.fmi3GetInt8)(c, null(), 0, null_mut(), 0) }),
        ),
        (
            "fmi3GetUInt8",
            call(|c, a, _, _, _| unsafe { (a.fmi3GetUInt8)(c, null(), 0, null_mut(), 0) }),
        ),
        (
            "fmi3GetInt16",
            call(|c, a, _, _, _| unsafe { (a.fmi3GetInt16)(c, null(), 0, null_mut(), 0) }),
        ),
        (
            "fmi3GetUInt16",
            call(|c, a, _, _, _| unsafe { (a.fmi3GetUInt16)(c, null(), 0, null_mut(), 0) }),
        ),
        (
            "fmi3GetUInt32",
            call(|c, a, _, _, _| unsafe { (a.fmi3GetUInt32)(c, null(), 0, null_mut(), 0) }),
        ),
        (
            "fmi3GetInt64",
            call(|c, a, _, _, _| unsafe { (a.fmi3GetInt64)(c, null(), 0, null_mut(), 0) }),
        ),
        (
            "fmi3GetUInt64",
            call(|c, a, _, _, _| unsafe { (a.fmi3GetUInt64)(c, null(), 0, null_mut(), 0) }),
        ),
        (
            "fmi3GetString",
            call(|c, a, _, _, _| unsafe { (a.fmi3GetString)(c, null(), 0, null_mut(), 0) }),
        ),
        (
            "fmi3GetBinary",
            call(|c, a, _, _, _| unsafe {
                (a.fmi3GetBinary)(c, null(), 0, null_mut(), null_mut(), 0)
            }),
        ),
        (
            "fmi3GetClock",
            call(|c, a, _, _, _| unsafe { (a.fmi3GetClock)(c, null(), 0, null_mut()) }),
        ),
        (
            "fmi3SetFloat32",
            call(|c, a, _, _, _| unsafe { (a.fmi3SetFloat32)(c, null(), 0, null(), 0) }),
        ),
        (
            "fmi3SetInt8",
            call(|c, a, _, _, _| unsafe { (a.fmi3SetInt8)(c, null(), 0, null(), 0) }),
        ),
        (
            "fmi3SetUInt8",
            call(|c, a, _, _, _| unsafe { (a.fmi3SetUInt8)(c, null(), 0, null(), 0) }),
        ),
        (
            "fmi3SetInt16",
            call(|c, a, _, _, _| unsafe { (a.fmi3SetInt16)(c, null(), 0, null(), 0) }),
        ),
        (
            "fmi3SetUInt16",
            call(|c, a, _, _, _| unsafe { (a.fmi3SetUInt16)(c, null(), 0, null(), 0) }),
        ),
        (
            "fmi3SetUInt32",
            call(|c, a, _, _, _| unsafe { (a.fmi3SetUInt32)(c, null(), 0, null(), 0) }),
        ),
        (
            "fmi3SetInt64",
            call(|c, a, _, _, _| unsafe { (a.fmi3SetInt64)(c, null(), 0, null(), 0) }),
        ),
        (
            "fmi3SetUInt64",
            call(|c, a, _, _, _| unsafe { (a.fmi3SetUInt64)(c, null(), 0, null(), 0) }),
        ),
        (
            "fmi3SetString",
            call(|c, a, _, _, _| unsafe { (a.fmi3SetString)(c, null(), 0, null(), 0) }),
        ),
        (
            "fmi3SetBinary",
            call(|c, a, _, _, _| unsafe { (a.fmi3SetBinary)(c, null(), 0, null(), null(), 0) }),
        ),
        (
            "fmi3SetClock",
            call(|c, a, _, _, _| unsafe { (a.fmi3SetClock)(c, null(), 0, null()) }),
        ),
        (
            "fmi3GetNumberOfVariableDependencies",
            call(move |c, a, _, _, _| unsafe {
                let mut n = 7usize;
                let s = (a.fmi3GetNumberOfVariableDependencies)(c, out, &mut n);
                if s == fmi3OK {
                    assert_eq!(n, 0, "outputs have no direct feedthrough");
                }
                s
            }),
        ),
        (
            "fmi3GetVariableDependencies",
            call(move |c, a, _, _, _| unsafe {
                (a.fmi3GetVariableDependencies)(
                    c,
                    out,
                    null_mut(),
                    null_mut(),
                    null_mut(),
                    null_mut(),
                    0,
                )
            }),
        ),
        (
            "fmi3GetFMUState",
            call(|c, a, _, _, _| unsafe {
                let mut s = null_mut();
                let r = (a.fmi3GetFMUState)(c, &mut s);
                if !s.is_null() {
                    assert_eq!((a.fmi3FreeFMUState)(c, &mut s), fmi3OK);
                }
                r
            }),
        ),
        (
            "fmi3SetFMUState",
            call(|c, a, h, _, _| unsafe { (a.fmi3SetFMUState)(c, h.state) }),
        ),
        (
            "fmi3FreeFMUState",
            call(|c, a, h, _, _| unsafe {
                let mut s = h.fmu.get_state();
                let r = (a.fmi3FreeFMUState)(c, &mut s);
                if !s.is_null() {
                    h.fmu.free_state(s);
                }
                r
            }),
        ),
        (
            "fmi3SerializedFMUStateSize",
            call(|c, a, h, _, _| unsafe { (a.fmi3SerializedFMUStateSize)(c, h.state, &mut 0) }),
        ),
        (
            "fmi3SerializeFMUState",
            call(|c, a, h, _, _| unsafe {
                let mut buf = vec![0u8; h.bytes.len()];
                (a.fmi3SerializeFMUState)(c, h.state, buf.as_mut_ptr(), buf.len())
            }),
        ),
        (
            "fmi3DeserializeFMUState",
            call(|c, a, h, _, _| unsafe {
                let mut s = null_mut();
                let r = (a.fmi3DeserializeFMUState)(c, h.bytes.as_ptr(), h.bytes.len(), &mut s);
                if !s.is_null() {
                    h.fmu.free_state(s);
                }
                r
            }),
        ),
        (
            "fmi3DoStep",
            call(|c, a, _, _, t| unsafe {
                let (mut b, mut l) = ([0u8; 3], 0.0);
                let [e, x, r] = &mut b;
                (a.fmi3DoStep)(c, t, 1e-3, fmi3False, e, x, r, &mut l)
            }),
        ),
        (
            "fmi3GetDirectionalDerivative",
            call(move |c, a, _, _, _| unsafe {
                (a.fmi3GetDirectionalDerivative)(c, &out, 1, &input, 1, &1.0, 1, &mut 0.0, 1)
            }),
        ),
        (
            "fmi3GetAdjointDerivative",
            call(move |c, a, _, _, _| unsafe {
                (a.fmi3GetAdjointDerivative)(c, &input, 1, &out, 1, &1.0, 1, &mut 0.0, 1)
            }),
        ),
        (
            "fmi3GetOutputDerivatives",
            call(move |c, a, _, _, _| unsafe {
                (a.fmi3GetOutputDerivatives)(c, &out, 1, &1, &mut 0.0, 1)
            }),
        ),
    ];
    let not_provided: Vec<(&'static str, Call)> = vec![
        (
            "fmi3EnterEventMode",
            call(|c, a, _, _, _| unsafe { (a.fmi3EnterEventMode)(c) }),
        ),
        (
            "fmi3EnterStepMode",
            call(|c, a, _, _, _| unsafe { (a.fmi3EnterStepMode)(c) }),
        ),
        (
            "fmi3EvaluateDiscreteStates",
            call(|c, a, _, _, _| unsafe { (a.fmi3EvaluateDiscreteStates)(c) }),
        ),
        (
            "fmi3UpdateDiscreteStates",
            call(|c, a, _, _, _| unsafe {
                let mut b = [0u8; 5];
                let [p, q, r, s, u] = &mut b;
                (a.fmi3UpdateDiscreteStates)(c, p, q, r, s, u, &mut 0.0)
            }),
        ),
        (
            "fmi3EnterConfigurationMode",
            call(|c, a, _, _, _| unsafe { (a.fmi3EnterConfigurationMode)(c) }),
        ),
        (
            "fmi3ExitConfigurationMode",
            call(|c, a, _, _, _| unsafe { (a.fmi3ExitConfigurationMode)(c) }),
        ),
        (
            "fmi3GetIntervalDecimal",
            call(|c, a, _, _, _| unsafe { (a.fmi3GetIntervalDecimal)(c, &1, 1, &mut 0.0, &mut 0) }),
        ),
        (
            "fmi3GetIntervalFraction",
            call(|c, a, _, _, _| unsafe {
                (a.fmi3GetIntervalFraction)(c, &1, 1, &mut 0, &mut 0, &mut 0)
            }),
        ),
        (
            "fmi3GetShiftDecimal",
            call(|c, a, _, _, _| unsafe { (a.fmi3GetShiftDecimal)(c, &1, 1, &mut 0.0) }),
        ),
        (
            "fmi3GetShiftFraction",
            call(|c, a, _, _, _| unsafe { (a.fmi3GetShiftFraction)(c, &1, 1, &mut 0, &mut 0) }),
        ),
        (
            "fmi3SetIntervalDecimal",
            call(|c, a, _, _, _| unsafe { (a.fmi3SetIntervalDecimal)(c, &1, 1, &0.0) }),
        ),
        (
            "fmi3SetIntervalFraction",
            call(|c, a, _, _, _| unsafe { (a.fmi3SetIntervalFraction)(c, &1, 1, &0, &1) }),
        ),
        (
            "fmi3SetShiftDecimal",
            call(|c, a, _, _, _| unsafe { (a.fmi3SetShiftDecimal)(c, &1, 1, &0.0) }),
        ),
        (
            "fmi3SetShiftFraction",
            call(|c, a, _, _, _| unsafe { (a.fmi3SetShiftFraction)(c, &1, 1, &0, &1) }),
        ),
        (
            "fmi3ActivateModelPartition",
            call(|c, a, _, _, _| unsafe { (a.fmi3ActivateModelPartition)(c, 1, 0.0) }),
        ),
        (
            "fmi3EnterContinuousTimeMode",
            call(|c, a, _, _, _| unsafe { (a.fmi3EnterContinuousTimeMode)(c) }),
        ),
        (
            "fmi3CompletedIntegratorStep",
            call(|c, a, _, _, _| unsafe {
                (a.fmi3CompletedIntegratorStep)(c, fmi3True, &mut 0, &mut 0)
            }),
        ),
        (
            "fmi3SetTime",
            call(|c, a, _, _, _| unsafe { (a.fmi3SetTime)(c, 0.0) }),
        ),
        (
            "fmi3SetContinuousStates",
            call(|c, a, _, _, _| unsafe { (a.fmi3SetContinuousStates)(c, &0.0, 1) }),
        ),
        (
            "fmi3GetContinuousStateDerivatives",
            call(|c, a, _, _, _| unsafe { (a.fmi3GetContinuousStateDerivatives)(c, &mut 0.0, 1) }),
        ),
        (
            "fmi3GetEventIndicators",
            call(|c, a, _, _, _| unsafe { (a.fmi3GetEventIndicators)(c, &mut 0.0, 1) }),
        ),
        (
            "fmi3GetContinuousStates",
            call(|c, a, _, _, _| unsafe { (a.fmi3GetContinuousStates)(c, &mut 0.0, 1) }),
        ),
        (
            "fmi3GetNominalsOfContinuousStates",
            call(|c, a, _, _, _| unsafe { (a.fmi3GetNominalsOfContinuousStates)(c, &mut 0.0, 1) }),
        ),
        (
            "fmi3GetNumberOfEventIndicators",
            call(|c, a, _, _, _| unsafe { (a.fmi3GetNumberOfEventIndicators)(c, &mut 0) }),
        ),
        (
            "fmi3GetNumberOfContinuousStates",
            call(|c, a, _, _, _| unsafe { (a.fmi3GetNumberOfContinuousStates)(c, &mut 0) }),
        ),
    ];
    (provided, not_provided)
}

/// Run every function in every reachable state of both FMUs; return the
/// number of cells checked.
fn check_call_sequence_table(api: Api) -> usize {
    let mut failures = Vec::new();
    let mut cells = 0;
    for w in MODELS {
        let helper = Helper::new(api, w);
        let (provided, not_provided) = calls(w);
        let all = provided
            .iter()
            .map(|(n, c)| (*n, c, NOT_PROVIDED_IN_CS.contains(n)))
            .chain(not_provided.iter().map(|(n, c)| (*n, c, true)));
        for (func, call, unsupported) in all {
            for st in STATES {
                cells += 1;
                let f = reach(api, w, st);
                let r = call(f.c, a3(&f), &helper, st, f.t());
                // The functions of other interfaces and modes give their
                // reason in every state.
                let everywhere = unsupported && !NOT_PROVIDED_IN_CS.contains(&func);
                let expect = if !(everywhere || standard_allows(func, st)) {
                    Expect::Illegal
                } else if unsupported {
                    Expect::NotProvided
                } else {
                    Expect::Allowed
                };
                if let Some(e) = check_cell(&f, func, st, r, expect) {
                    failures.push(format!("{} {func} in {st:?}: {e}", w.name()));
                }
            }
        }
    }
    assert_no_failed_cells(&failures, cells);
    cells
}

#[test]
fn every_function_in_every_state_follows_the_fmi3_table() {
    let cells = check_call_sequence_table(rlib3());
    let (p, n) = calls(Which::Controller);
    assert_eq!(cells, MODELS.len() * STATES.len() * (p.len() + n.len()));
    // Every function with an instance but fmi3FreeInstance.
    let instantiate = SYMBOLS3
        .iter()
        .filter(|s| s.starts_with("fmi3Instantiate"))
        .count();
    assert_eq!(p.len() + n.len(), SYMBOLS3.len() - 2 - instantiate);
}

#[test]
fn the_built_library_follows_the_fmi3_table() {
    let lib = Library::open(Face::Fmi3);
    check_call_sequence_table(lib.api);
}

// ----- instances ----------------------------------------------------------------

/// Every function that takes an instance refuses NULL, a pointer to
/// something else and an FMI 2.0 instance of the same library with
/// fmi3Error (fmi3FreeInstance ignores them), and writes to none of them.
#[test]
fn null_and_foreign_instances_are_refused_by_every_function() {
    let lib = Library::open(Face::Fmi3);
    for api in [rlib3(), lib.api] {
        let a = *api.v3();
        let helper = Helper::new(api, Which::Controller);
        let (provided, not_provided) = calls(Which::Controller);
        let junk = [0u64; 64];
        let fmi2 = Fmu::new(Api::rlib(Face::Fmi2), Which::Controller);
        for c in [null_mut(), junk.as_ptr() as fmi3Instance, fmi2.c] {
            for (func, call) in provided.iter().chain(&not_provided) {
                assert_eq!(
                    call(c, a, &helper, St::StepComplete, 0.0),
                    fmi3Error,
                    "{func}"
                );
            }
            unsafe { (a.fmi3FreeInstance)(c) };
        }
        assert!(
            junk.iter().all(|&x| x == 0),
            "a foreign object must not be written to"
        );
        // The FMI 2.0 instance is untouched and alive.
        assert_eq!(fmi2.setup(None), fmi3OK, "{}", fmi2.log.text());
        assert!(fmi2.log.errors().is_empty(), "{}", fmi2.log.text());
    }
}

#[test]
fn instantiation_refuses_what_the_fmu_cannot_do_and_says_why() {
    let a = Api3::rlib();
    let info = Which::Controller;
    let token = CString::new(info.guid()).unwrap();
    let bad = c"{00000000-0000-0000-0000-000000000000}";
    let log = Log::default();
    let env = &log as *const Log as *mut c_void;
    let vr = 1u32;
    let name = c"x".as_ptr();
    let cases: [(fmi3String, fmi3String, u8, usize, &str); 6] = [
        (
            null(),
            token.as_ptr(),
            0,
            0,
            "instanceName must not be NULL or empty",
        ),
        (
            c"".as_ptr(),
            token.as_ptr(),
            0,
            0,
            "instanceName must not be NULL or empty",
        ),
        (name, null(), 0, 0, "instantiationToken must not be NULL"),
        (name, bad.as_ptr(), 0, 0, "unknown instantiationToken"),
        (name, token.as_ptr(), 1, 0, "eventModeUsed"),
        (name, token.as_ptr(), 0, 1, "requiredIntermediateVariables"),
    ];
    for (name, tok, event, n_req, words) in cases {
        log.clear();
        let c = unsafe {
            (a.fmi3InstantiateCoSimulation)(
                name,
                tok,
                null(),
                0,
                0,
                event,
                0,
                &vr,
                n_req,
                env,
                LOG_MESSAGE,
                None,
            )
        };
        assert!(c.is_null(), "{words}");
        assert!(
            log.errors()
                .iter()
                .any(|m| m.starts_with("fmi3InstantiateCoSimulation: ") && m.contains(words)),
            "{words}: {}",
            log.text()
        );
    }
    unsafe {
        log.clear();
        let me =
            (a.fmi3InstantiateModelExchange)(name, token.as_ptr(), null(), 0, 0, env, LOG_MESSAGE);
        assert!(me.is_null());
        let se = (a.fmi3InstantiateScheduledExecution)(
            name,
            token.as_ptr(),
            null(),
            0,
            0,
            env,
            LOG_MESSAGE,
            None,
            None,
            None,
        );
        assert!(se.is_null());
        let errors = log.errors();
        assert!(
            errors.len() == 2 && errors.iter().all(|m| m.contains("Co-Simulation only")),
            "{}",
            log.text()
        );
        // All NULL: nothing to report to, no instance, no crash.
        assert!(
            (a.fmi3InstantiateModelExchange)(null(), null(), null(), 0, 0, null_mut(), None)
                .is_null()
        );
        assert!((a.fmi3InstantiateScheduledExecution)(
            null(),
            null(),
            null(),
            0,
            0,
            null_mut(),
            None,
            None,
            None,
            None
        )
        .is_null());
        assert!((a.fmi3InstantiateCoSimulation)(
            null(),
            null(),
            null(),
            0,
            0,
            0,
            0,
            null(),
            0,
            null_mut(),
            None,
            None
        )
        .is_null());
        // A NULL logMessage is accepted.
        let c = (a.fmi3InstantiateCoSimulation)(
            name,
            token.as_ptr(),
            null(),
            0,
            0,
            0,
            0,
            null(),
            0,
            null_mut(),
            None,
            None,
        );
        assert!(!c.is_null());
        (a.fmi3FreeInstance)(c);
    }
}

// ----- values ---------------------------------------------------------------------

#[test]
fn n_values_the_time_and_the_model_structure_are_checked() {
    for w in MODELS {
        let f = reach(rlib3(), w, St::StepComplete);
        let a = a3(&f);
        let out = w.outputs()[0];
        unsafe {
            let mut x = [0.0; 2];
            // nValues must equal nValueReferences (all variables are scalars).
            let r = (a.fmi3GetFloat64)(f.c, &out, 1, x.as_mut_ptr(), 2);
            refused(&f, r, "fmi3GetFloat64", &["nValues = 2"]);
            let f = reach(rlib3(), w, St::StepComplete);
            let r = (a.fmi3SetFloat64)(f.c, &f.vr(w.an_input()), 1, x.as_ptr(), 2);
            refused(&f, r, "fmi3SetFloat64", &["nValues = 2"]);
            // The independent variable reads the FMU's time, as a Float64
            // only, and cannot be set.
            let f = reach(rlib3(), w, St::StepComplete);
            let (s, t) = f.get_vr(TIME_VR);
            assert_eq!((s, t), (fmi3OK, f.t()), "{}", f.log.text());
            for ty in [Ty::Integer, Ty::Boolean, Ty::String] {
                let words = format!(
                    "variable \"time\" (vr=0) is Float64, not {}",
                    ty.name(Face::Fmi3)
                );
                let f = reach(rlib3(), w, St::StepComplete);
                let r = f.get_any(ty, TIME_VR).0;
                refused(&f, r, &f.func(&format!("Get{}", ty.op())), &[&words]);
                let f = reach(rlib3(), w, St::StepComplete);
                let r = f.set_any(ty, TIME_VR, 1.0);
                refused(&f, r, &f.func(&format!("Set{}", ty.op())), &[&words]);
            }
            let f = reach(rlib3(), w, St::StepComplete);
            let r = (a.fmi3GetFloat32)(f.c, &TIME_VR, 1, &mut 0.0, 1);
            refused(
                &f,
                r,
                "fmi3GetFloat32",
                &["variable \"time\" (vr=0) is Float64, not Float32"],
            );
            let f = reach(rlib3(), w, St::StepComplete);
            let r = f.set_real_vr(TIME_VR, 1.0);
            refused(
                &f,
                r,
                "fmi3SetFloat64",
                &["cannot set \"time\" (vr=0): it is the independent variable"],
            );
            let f = reach(rlib3(), w, St::StepComplete);
            // Inputs are not unknowns of the model structure.
            let mut nd = 0usize;
            let input = w
                .variables()
                .iter()
                .find(|v| v.causality == Causality::Input)
                .unwrap();
            let r = (a.fmi3GetNumberOfVariableDependencies)(f.c, input.vr, &mut nd);
            refused(
                &f,
                r,
                "fmi3GetNumberOfVariableDependencies",
                &["is not an unknown of the model structure"],
            );
        }
    }
}

#[test]
fn a_discarded_step_sets_terminate_simulation_and_blocks_further_steps() {
    for w in MODELS {
        let mut f = Fmu::new(rlib3(), w);
        f.init_with(diverging(w));
        assert_eq!(f.step(), fmi3Discard, "{}", f.log.text());
        assert_eq!(f.terminated(), (fmi3OK, true));
        assert_eq!(f.last_successful_time(), (fmi3OK, 0.0));
        let text = f.log.text();
        assert!(
            text.contains("fmi3DoStep: step from 0.0 discarded")
                && text.contains("terminateSimulation = true"),
            "{text}"
        );
        assert!(f
            .log
            .snapshot()
            .iter()
            .any(|m| m.status == fmi3Discard && m.category == "logStatusDiscard"));
        assert_eq!(f.step(), fmi3Error);
        assert!(
            f.log
                .text()
                .contains("illegal call sequence in state StepMode (after a discarded step"),
            "{}",
            f.log.text()
        );
        // That illegal call was an error: FMI 3.0 then allows no fmi3Terminate.
        assert_eq!(f.terminate(), fmi3Error);
        let g = reach(rlib3(), w, St::StepFailed);
        assert_eq!(g.terminate(), fmi3OK, "{}", g.log.text());
    }
}

#[test]
fn every_function_not_provided_returns_error_with_a_reason() {
    let mut reasons: HashMap<&str, String> = HashMap::new();
    let helper = Helper::new(rlib3(), Which::Controller);
    for (name, call) in calls(Which::Controller).1 {
        let f = reach(rlib3(), Which::Controller, St::StepComplete);
        let r = call(f.c, a3(&f), &helper, St::StepComplete, f.t());
        assert_eq!(r, fmi3Error, "{name}");
        let text = f.log.errors().join("\n");
        assert!(text.starts_with(&format!("{name}: ")), "{name}: {text}");
        reasons.insert(name, text);
    }
    assert!(reasons["fmi3EnterEventMode"].contains("hasEventMode"));
    assert!(reasons["fmi3SetTime"].contains("Co-Simulation only"));
    assert!(reasons["fmi3GetShiftDecimal"].contains("no clocks"));
}

// ----- the FMI 3.0-only library ---------------------------------------------------

#[test]
fn the_fmi3_library_exports_every_fmi3_function_and_no_fmi2_one() {
    let Some(path) = fmi3_only_path() else {
        eprintln!("the FMI 3.0-only library is not built (scripts/build_fmus.sh): skipped");
        return;
    };
    let lib = Library::open_path(&path, Face::Fmi3);
    for sym in SYMBOLS3 {
        assert!(lib.exports(sym), "{}: {sym} missing", path.display());
    }
    for sym in SYMBOLS2 {
        assert!(
            !lib.exports(sym),
            "{}: the FMI 3.0 library must not export {sym}",
            path.display()
        );
    }
    // It follows the same table, and runs.
    check_call_sequence_table(lib.api);
    let mut f = Fmu::new(lib.api, Which::Plant);
    f.init();
    for _ in 0..10 {
        assert_eq!(f.step(), fmi3OK, "{}", f.log.text());
    }
}
