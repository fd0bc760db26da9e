//! The FMI 3.0 face through its C ABI (the rlib's exports and the
//! dlopen'ed FMI 3.0-only library of scripts/build_fmus.sh): the
//! function x state table of FMI 3.0 Co-Simulation, foreign pointers (an
//! FMI 2.0 instance passed to FMI 3.0 functions), nValues, wrong types,
//! unknown references, the output flags of a discarded step, FMU-state
//! rollback, bad serialized bytes, and every not-provided function
//! returning fmi3Error with a message.
#![allow(non_snake_case)]

use std::collections::HashMap;
use std::ffi::{c_void, CStr, CString};
use std::ptr::{null, null_mut};
use std::sync::Mutex;

use eha_fmu::fmi::fmi3::exports::*;
use eha_fmu::fmi::fmi3::types::*;
use eha_fmu::fmi::model::{Causality, ModelInfo, VarType};

static LOGS: Mutex<Vec<(usize, fmi3Status, String, String)>> = Mutex::new(Vec::new());

unsafe extern "C" fn log_message(
    env: *mut c_void,
    status: fmi3Status,
    cat: fmi3String,
    msg: fmi3String,
) {
    let s = |p: fmi3String| CStr::from_ptr(p).to_string_lossy().into_owned();
    LOGS.lock()
        .unwrap()
        .push((env as usize, status, s(cat), s(msg)));
}

/// One instance with its own log (keyed by the environment pointer).
struct Fmu {
    c: fmi3Instance,
    env: Box<u8>,
    info: &'static ModelInfo,
    t: f64,
}

const H: f64 = 1e-3;

fn models() -> [&'static ModelInfo; 2] {
    [
        &eha_fmu::fmus::controller::INFO,
        &eha_fmu::fmus::plant::INFO,
    ]
}

impl Fmu {
    fn new(info: &'static ModelInfo) -> Fmu {
        let env = Box::new(0u8);
        let name = CString::new(info.model_identifier).unwrap();
        let token = CString::new(eha_fmu::fmi::guid(info)).unwrap();
        let c = unsafe {
            fmi3InstantiateCoSimulation(
                name.as_ptr(),
                token.as_ptr(),
                null(),
                fmi3False,
                fmi3False,
                fmi3False,
                fmi3False,
                null(),
                0,
                &*env as *const u8 as *mut c_void,
                Some(log_message),
                None,
            )
        };
        assert!(!c.is_null());
        Fmu {
            c,
            env,
            info,
            t: 0.0,
        }
    }
    fn key(&self) -> usize {
        &*self.env as *const u8 as usize
    }
    fn log(&self) -> Vec<(fmi3Status, String, String)> {
        LOGS.lock()
            .unwrap()
            .iter()
            .filter(|m| m.0 == self.key())
            .map(|m| (m.1, m.2.clone(), m.3.clone()))
            .collect()
    }
    fn text(&self) -> String {
        self.log()
            .iter()
            .map(|m| m.2.clone())
            .collect::<Vec<_>>()
            .join("\n")
    }
    fn enter(&mut self) -> fmi3Status {
        unsafe { fmi3EnterInitializationMode(self.c, fmi3False, 0.0, 0.0, fmi3False, 0.0) }
    }
    fn init_with(&mut self, params: &[(&str, f64)]) {
        assert_eq!(self.enter(), fmi3OK, "{}", self.text());
        for &(n, x) in params {
            let v = (self.info.variables)()
                .iter()
                .find(|v| v.name == n)
                .unwrap();
            let s = unsafe {
                match v.ty {
                    VarType::Real => fmi3SetFloat64(self.c, &v.vr, 1, &x, 1),
                    VarType::Integer => fmi3SetInt32(self.c, &v.vr, 1, &(x as i32), 1),
                    VarType::Boolean => fmi3SetBoolean(self.c, &v.vr, 1, &((x != 0.0) as u8), 1),
                }
            };
            assert_eq!(s, fmi3OK, "{}", self.text());
        }
        let s = unsafe { fmi3ExitInitializationMode(self.c) };
        assert!(matches!(s, fmi3OK | fmi3Warning), "{}", self.text());
    }
    /// One fmi3DoStep: (status, terminateSimulation, lastSuccessfulTime).
    fn step(&mut self) -> (fmi3Status, bool, f64) {
        let (mut e, mut term, mut early, mut last) = (9u8, 9u8, 9u8, f64::NAN);
        let s = unsafe {
            fmi3DoStep(
                self.c, self.t, H, fmi3False, &mut e, &mut term, &mut early, &mut last,
            )
        };
        if s == fmi3OK {
            assert_eq!((e, early), (0, 0));
            self.t += H;
        }
        (s, term == 1, last)
    }
    fn outputs(&self) -> Vec<u64> {
        let vrs: Vec<u32> = (self.info.variables)()
            .iter()
            .filter(|v| v.causality == Causality::Output)
            .map(|v| v.vr)
            .collect();
        let mut out = vec![0.0; vrs.len()];
        let s =
            unsafe { fmi3GetFloat64(self.c, vrs.as_ptr(), vrs.len(), out.as_mut_ptr(), out.len()) };
        assert_eq!(s, fmi3OK, "{}", self.text());
        out.iter().map(|x| x.to_bits()).collect()
    }
}

impl Drop for Fmu {
    fn drop(&mut self) {
        unsafe { fmi3FreeInstance(self.c) }
    }
}

/// Parameters with which the first step diverges (fmi3Discard).
fn diverging(info: &ModelInfo) -> &'static [(&'static str, f64)] {
    if info.model_identifier == "EhaPlant" {
        &[("x0_vel", 1e200)]
    } else {
        &[("algorithm", 4.0), ("xhat0_vel", 1e300)]
    }
}

#[derive(Clone, Copy, Debug, PartialEq)]
enum St {
    Instantiated,
    InitializationMode,
    StepMode,
    Discarded,
    Terminated,
    Error,
}

fn reach(info: &'static ModelInfo, st: St) -> Fmu {
    let mut f = Fmu::new(info);
    match st {
        St::Instantiated => {}
        St::InitializationMode => assert_eq!(f.enter(), fmi3OK),
        St::StepMode => {
            f.init_with(&[]);
            assert_eq!(f.step().0, fmi3OK);
        }
        St::Discarded => {
            f.init_with(diverging(info));
            assert_eq!(f.step(), (fmi3Discard, true, 0.0), "{}", f.text());
        }
        St::Terminated => {
            f.init_with(&[]);
            assert_eq!(f.step().0, fmi3OK);
            assert_eq!(unsafe { fmi3Terminate(f.c) }, fmi3OK);
        }
        St::Error => {
            f.init_with(&[]);
            let mut b = [0u8; 3];
            let mut l = 0.0;
            let s = unsafe { fmi3DoStep(f.c, 99.0, H, 0, &mut b[0], &mut b[1], &mut b[2], &mut l) };
            assert_eq!(s, fmi3Error);
        }
    }
    f
}

const STATES: [St; 6] = [
    St::Instantiated,
    St::InitializationMode,
    St::StepMode,
    St::Discarded,
    St::Terminated,
    St::Error,
];

/// The FMI 3.0 Co-Simulation table (section 4.2, no Event Mode) for the
/// operations this FMU provides; in Error only FMU-state operations, Reset,
/// SetDebugLogging and FreeInstance.
fn allowed(op: &str, s: St) -> bool {
    use St::*;
    match op {
        "EnterInitializationMode" => s == Instantiated,
        "ExitInitializationMode" => s == InitializationMode,
        "DoStep" => s == StepMode,
        "Terminate" => matches!(s, StepMode | Discarded),
        "GetFloat64" => matches!(s, InitializationMode | StepMode | Discarded | Terminated),
        "SetFloat64(input)" => matches!(s, Instantiated | InitializationMode | StepMode),
        "GetFMUState" | "Reset" | "SetDebugLogging" => true,
        "GetNumberOfVariableDependencies" => s != Error,
        _ => unreachable!("{op}"),
    }
}

#[test]
fn every_operation_in_every_state_follows_the_fmi3_table() {
    let mut cells = 0;
    for info in models() {
        let out_vr = (info.variables)()
            .iter()
            .find(|v| v.causality == Causality::Output)
            .unwrap()
            .vr;
        let in_vr = (info.variables)()
            .iter()
            .find(|v| v.causality == Causality::Input && v.ty == VarType::Real)
            .unwrap()
            .vr;
        for st in STATES {
            for op in [
                "EnterInitializationMode",
                "ExitInitializationMode",
                "DoStep",
                "Terminate",
                "GetFloat64",
                "SetFloat64(input)",
                "GetFMUState",
                "Reset",
                "SetDebugLogging",
                "GetNumberOfVariableDependencies",
            ] {
                let mut f = reach(info, st);
                let t0 = f.t;
                let s = unsafe {
                    match op {
                        "EnterInitializationMode" => f.enter(),
                        "ExitInitializationMode" => fmi3ExitInitializationMode(f.c),
                        "DoStep" => {
                            let mut b = [0u8; 3];
                            let mut l = 0.0;
                            fmi3DoStep(f.c, t0, H, 0, &mut b[0], &mut b[1], &mut b[2], &mut l)
                        }
                        "Terminate" => fmi3Terminate(f.c),
                        "GetFloat64" => {
                            let mut x = 0.0;
                            fmi3GetFloat64(f.c, &out_vr, 1, &mut x, 1)
                        }
                        "SetFloat64(input)" => fmi3SetFloat64(f.c, &in_vr, 1, &0.0, 1),
                        "GetFMUState" => {
                            let mut p: fmi3FMUState = null_mut();
                            let s = fmi3GetFMUState(f.c, &mut p);
                            if !p.is_null() {
                                fmi3FreeFMUState(f.c, &mut p);
                            }
                            s
                        }
                        "Reset" => fmi3Reset(f.c),
                        "SetDebugLogging" => fmi3SetDebugLogging(f.c, fmi3True, 0, null()),
                        "GetNumberOfVariableDependencies" => {
                            let mut n = 7usize;
                            let s = fmi3GetNumberOfVariableDependencies(f.c, out_vr, &mut n);
                            if s == fmi3OK {
                                assert_eq!(n, 0, "outputs have no direct feedthrough");
                            }
                            s
                        }
                        _ => unreachable!(),
                    }
                };
                let cell = format!("{} {op} in {st:?}", info.model_identifier);
                if allowed(op, st) {
                    assert!(
                        matches!(s, fmi3OK | fmi3Warning),
                        "{cell}: {s:?}\n{}",
                        f.text()
                    );
                } else {
                    assert_eq!(s, fmi3Error, "{cell}");
                    assert!(
                        f.text().contains("illegal call sequence in state"),
                        "{cell}: {}",
                        f.text()
                    );
                }
                cells += 1;
            }
        }
    }
    assert_eq!(cells, 2 * 6 * 10);
}

#[test]
fn foreign_and_null_instances_are_refused() {
    unsafe {
        let mut x = 0.0;
        assert_eq!(fmi3GetFloat64(null_mut(), &10, 1, &mut x, 1), fmi3Error);
        assert_eq!(fmi3Reset(null_mut()), fmi3Error);
        fmi3FreeInstance(null_mut());
        // An FMI 2.0 instance of the same library is foreign to FMI 3.0.
        use eha_fmu::fmi::fmi2::exports as f2;
        use eha_fmu::fmi::fmi2::types as t2;
        unsafe extern "C" fn lg(
            _: *mut c_void,
            _: t2::fmi2String,
            _: t2::fmi2Status,
            _: t2::fmi2String,
            _: t2::fmi2String,
        ) {
        }
        let cb = t2::fmi2CallbackFunctions {
            logger: Some(std::mem::transmute::<
                _,
                unsafe extern "C" fn(
                    *mut c_void,
                    t2::fmi2String,
                    t2::fmi2Status,
                    t2::fmi2String,
                    t2::fmi2String,
                    ...
                ),
            >(lg as unsafe extern "C" fn(_, _, _, _, _))),
            allocateMemory: None,
            freeMemory: None,
            stepFinished: None,
            componentEnvironment: null_mut(),
        };
        let name = CString::new("c2").unwrap();
        let guid = CString::new(eha_fmu::fmi::guid(models()[0])).unwrap();
        let c2 = f2::fmi2Instantiate(
            name.as_ptr(),
            t2::fmi2CoSimulation,
            guid.as_ptr(),
            null(),
            &cb,
            0,
            0,
        );
        assert!(!c2.is_null());
        assert_eq!(
            fmi3EnterInitializationMode(c2, 0, 0.0, 0.0, 0, 0.0),
            fmi3Error
        );
        fmi3FreeInstance(c2); // ignored: not an FMI 3.0 instance
        assert_eq!(
            f2::fmi2SetupExperiment(c2, 0, 0.0, 0.0, 0, 0.0),
            t2::fmi2OK,
            "still alive"
        );
        f2::fmi2FreeInstance(c2);
    }
}

#[test]
fn instantiation_refuses_what_the_fmu_cannot_do_and_says_why() {
    let info = models()[0];
    let name = CString::new("x").unwrap();
    let token = CString::new(eha_fmu::fmi::guid(info)).unwrap();
    let bad = CString::new("{00000000-0000-0000-0000-000000000000}").unwrap();
    let mut env = 1u8;
    let envp = &mut env as *mut u8 as *mut c_void;
    let vr = 1u32;
    let cases: [(&CString, u8, usize, &str); 3] = [
        (&bad, 0, 0, "unknown instantiationToken"),
        (&token, 1, 0, "eventModeUsed"),
        (&token, 0, 1, "requiredIntermediateVariables"),
    ];
    for (tok, event, n_req, words) in cases {
        let c = unsafe {
            fmi3InstantiateCoSimulation(
                name.as_ptr(),
                tok.as_ptr(),
                null(),
                0,
                0,
                event,
                0,
                &vr,
                n_req,
                envp,
                Some(log_message),
                None,
            )
        };
        assert!(c.is_null(), "{words}");
        let logs = LOGS.lock().unwrap();
        assert!(
            logs.iter()
                .any(|m| m.0 == envp as usize && m.1 == fmi3Error && m.3.contains(words)),
            "{words}"
        );
    }
    let me = unsafe {
        fmi3InstantiateModelExchange(
            name.as_ptr(),
            token.as_ptr(),
            null(),
            0,
            0,
            envp,
            Some(log_message),
        )
    };
    assert!(me.is_null());
    // A NULL logMessage is accepted.
    let c = unsafe {
        fmi3InstantiateCoSimulation(
            name.as_ptr(),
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
        )
    };
    assert!(!c.is_null());
    unsafe { fmi3FreeInstance(c) };
}

#[test]
fn values_arguments_are_checked_naming_what_is_wrong() {
    for info in models() {
        let mut f = reach(info, St::StepMode);
        let out = (info.variables)()
            .iter()
            .find(|v| v.causality == Causality::Output)
            .unwrap();
        let int_par = (info.variables)()
            .iter()
            .find(|v| v.ty == VarType::Integer)
            .unwrap();
        unsafe {
            let mut x = [0.0; 2];
            // nValues must equal nValueReferences (all variables are scalars).
            assert_eq!(
                fmi3GetFloat64(f.c, &out.vr, 1, x.as_mut_ptr(), 2),
                fmi3Error
            );
            assert!(f.text().contains("nValues = 2"), "{}", f.text());
            let _ = fmi3Reset(f.c);
            f = reach(info, St::StepMode);
            // nValueReferences = 0 is fine even with NULL arrays.
            assert_eq!(fmi3GetFloat64(f.c, null(), 0, null_mut(), 0), fmi3OK);
            // Wrong type, named with FMI 3.0's type names.
            let mut n = 0i32;
            assert_eq!(fmi3GetInt32(f.c, &out.vr, 1, &mut n, 1), fmi3Error);
            assert!(
                f.text().contains(&format!(
                    "\"{}\" (vr={}) is Float64, not Int32",
                    out.name, out.vr
                )),
                "{}",
                f.text()
            );
            f = reach(info, St::StepMode);
            let mut y = 0.0f32;
            assert_eq!(fmi3GetFloat32(f.c, &int_par.vr, 1, &mut y, 1), fmi3Error);
            assert!(f.text().contains("is Int32, not Float32"), "{}", f.text());
            f = reach(info, St::StepMode);
            assert_eq!(fmi3GetFloat64(f.c, &99999, 1, x.as_mut_ptr(), 1), fmi3Error);
            assert!(
                f.text().contains("unknown value reference 99999"),
                "{}",
                f.text()
            );
            f = reach(info, St::StepMode);
            // Outputs cannot be set.
            assert_eq!(fmi3SetFloat64(f.c, &out.vr, 1, &1.0, 1), fmi3Error);
            assert!(f.text().contains("is an output"), "{}", f.text());
            // The independent variable reads the FMU's time.
            f = reach(info, St::StepMode);
            let mut t = f64::NAN;
            assert_eq!(fmi3GetFloat64(f.c, &TIME_VR, 1, &mut t, 1), fmi3OK);
            assert_eq!(t, f.t);
            // Inputs are not unknowns of the model structure.
            let mut nd = 0usize;
            let input = (info.variables)()
                .iter()
                .find(|v| v.causality == Causality::Input)
                .unwrap();
            assert_eq!(
                fmi3GetNumberOfVariableDependencies(f.c, input.vr, &mut nd),
                fmi3Error
            );
        }
    }
}

#[test]
fn a_discarded_step_sets_terminate_simulation_and_blocks_further_steps() {
    for info in models() {
        let mut f = reach(info, St::Discarded);
        let text = f.text();
        assert!(
            text.contains("fmi3DoStep: step from 0.0 discarded")
                && text.contains("terminateSimulation = true"),
            "{text}"
        );
        assert!(f
            .log()
            .iter()
            .any(|m| m.0 == fmi3Discard && m.1 == "logStatusDiscard"));
        assert_eq!(f.step().0, fmi3Error);
        assert!(
            f.text()
                .contains("illegal call sequence in state StepMode (after a discarded step"),
            "{}",
            f.text()
        );
        // That illegal call was an error: FMI 3.0 then allows no fmi3Terminate.
        assert_eq!(unsafe { fmi3Terminate(f.c) }, fmi3Error);
        let g = reach(info, St::Discarded);
        assert_eq!(unsafe { fmi3Terminate(g.c) }, fmi3OK, "{}", g.text());
    }
}

#[test]
fn rollback_and_serialization_are_bitwise_exact_and_bad_bytes_are_refused() {
    for info in models() {
        let mut f = reach(info, St::StepMode);
        unsafe {
            let mut st: fmi3FMUState = null_mut();
            assert_eq!(fmi3GetFMUState(f.c, &mut st), fmi3OK);
            let t_saved = f.t;
            let mut size = 0usize;
            assert_eq!(fmi3SerializedFMUStateSize(f.c, st, &mut size), fmi3OK);
            let mut bytes = vec![0u8; size];
            assert_eq!(
                fmi3SerializeFMUState(f.c, st, bytes.as_mut_ptr(), size),
                fmi3OK
            );
            let run = |f: &mut Fmu| {
                (0..20)
                    .map(|_| {
                        assert_eq!(f.step().0, fmi3OK);
                        f.outputs()
                    })
                    .collect::<Vec<_>>()
            };
            let first = run(&mut f);
            assert_eq!(fmi3SetFMUState(f.c, st), fmi3OK);
            f.t = t_saved;
            assert_eq!(run(&mut f), first);
            // Into a fresh instance, from bytes.
            let mut g = Fmu::new(info);
            let mut st2: fmi3FMUState = null_mut();
            assert_eq!(
                fmi3DeserializeFMUState(g.c, bytes.as_ptr(), size, &mut st2),
                fmi3OK
            );
            assert_eq!(fmi3SetFMUState(g.c, st2), fmi3OK);
            g.t = t_saved;
            assert_eq!(run(&mut g), first);
            // Every single-byte corruption is refused (checksum or a field check).
            for i in (0..size).step_by(7) {
                let mut b = bytes.clone();
                b[i] ^= 0x5a;
                let mut p: fmi3FMUState = null_mut();
                let h = Fmu::new(info);
                assert_eq!(
                    fmi3DeserializeFMUState(h.c, b.as_ptr(), size, &mut p),
                    fmi3Error,
                    "byte {i}"
                );
                assert!(p.is_null());
            }
            fmi3FreeFMUState(f.c, &mut st);
            fmi3FreeFMUState(g.c, &mut st2);
            assert!(st.is_null() && st2.is_null());
        }
    }
}

#[test]
fn every_function_not_provided_returns_error_with_a_reason() {
    let mut reasons: HashMap<&str, String> = HashMap::new();
    unsafe {
        let calls: Vec<(&str, Box<dyn Fn(fmi3Instance) -> fmi3Status>)> = vec![
            ("fmi3EnterEventMode", Box::new(|c| fmi3EnterEventMode(c))),
            ("fmi3EnterStepMode", Box::new(|c| fmi3EnterStepMode(c))),
            (
                "fmi3EnterConfigurationMode",
                Box::new(|c| fmi3EnterConfigurationMode(c)),
            ),
            (
                "fmi3ExitConfigurationMode",
                Box::new(|c| fmi3ExitConfigurationMode(c)),
            ),
            (
                "fmi3EvaluateDiscreteStates",
                Box::new(|c| fmi3EvaluateDiscreteStates(c)),
            ),
            (
                "fmi3EnterContinuousTimeMode",
                Box::new(|c| fmi3EnterContinuousTimeMode(c)),
            ),
            ("fmi3SetTime", Box::new(|c| fmi3SetTime(c, 0.0))),
            (
                "fmi3GetNumberOfContinuousStates",
                Box::new(|c| fmi3GetNumberOfContinuousStates(c, &mut 0usize)),
            ),
            (
                "fmi3GetShiftDecimal",
                Box::new(|c| fmi3GetShiftDecimal(c, &1, 1, &mut 0.0)),
            ),
            (
                "fmi3GetClock",
                Box::new(|c| fmi3GetClock(c, &1, 1, &mut 0u8)),
            ),
            (
                "fmi3ActivateModelPartition",
                Box::new(|c| fmi3ActivateModelPartition(c, 1, 0.0)),
            ),
        ];
        for (name, call) in calls {
            let f = reach(models()[0], St::StepMode);
            assert_eq!(call(f.c), fmi3Error, "{name}");
            let text = f.text();
            assert!(text.contains(name), "{name}: {text}");
            reasons.insert(name, text);
        }
    }
    assert!(reasons["fmi3EnterEventMode"].contains("hasEventMode"));
    assert!(reasons["fmi3SetTime"].contains("Co-Simulation only"));
}

#[test]
fn the_fmi3_library_exports_every_fmi3_function_and_no_fmi2_one() {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("target/fmi3/libeha_fmu.so");
    if !path.exists() {
        eprintln!(
            "{} missing (scripts/build_fmus.sh): skipped",
            path.display()
        );
        return;
    }
    let c = CString::new(path.to_str().unwrap()).unwrap();
    unsafe {
        let h = libc::dlopen(c.as_ptr(), libc::RTLD_NOW | libc::RTLD_LOCAL);
        assert!(!h.is_null());
        for sym in [
            "fmi3InstantiateCoSimulation",
            "fmi3DoStep",
            "fmi3GetFloat64",
            "fmi3SerializeFMUState",
            "fmi3GetVariableDependencies",
            "fmi3ActivateModelPartition",
        ] {
            let s = CString::new(sym).unwrap();
            assert!(!libc::dlsym(h, s.as_ptr()).is_null(), "{sym}");
        }
        let s = CString::new("fmi2Instantiate").unwrap();
        assert!(
            libc::dlsym(h, s.as_ptr()).is_null(),
            "the FMI 3.0 library must not export fmi2 functions"
        );
        // A closed step through the loaded library.
        type Inst = unsafe extern "C" fn(
            fmi3String,
            fmi3String,
            fmi3String,
            u8,
            u8,
            u8,
            u8,
            *const u32,
            usize,
            *mut c_void,
            fmi3LogMessageCallback,
            fmi3IntermediateUpdateCallback,
        ) -> fmi3Instance;
        let s = CString::new("fmi3InstantiateCoSimulation").unwrap();
        let inst: Inst = std::mem::transmute(libc::dlsym(h, s.as_ptr()));
        let name = CString::new("so").unwrap();
        let token = CString::new(eha_fmu::fmi::guid(models()[1])).unwrap();
        let c = inst(
            name.as_ptr(),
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
        let s = CString::new("fmi3FreeInstance").unwrap();
        let free: unsafe extern "C" fn(fmi3Instance) =
            std::mem::transmute(libc::dlsym(h, s.as_ptr()));
        free(c);
        libc::dlclose(h);
    }
}
