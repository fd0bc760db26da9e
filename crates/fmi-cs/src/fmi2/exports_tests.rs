//! Tests of the exported C functions, called directly from Rust with the
//! test models of `test_support`.

use std::ffi::CString;
use std::ptr;

use super::*;
use crate::state_machine::FmiState;
use crate::test_support::*;

fn guid_c(info: &'static ModelInfo) -> CString {
    CString::new(crate::guid::guid(info)).unwrap()
}

#[test]
fn fmi2_version_and_platform() {
    unsafe {
        assert_eq!(CStr::from_ptr(fmi2GetVersion()).to_str().unwrap(), "2.0");
        assert_eq!(
            CStr::from_ptr(fmi2GetTypesPlatform()).to_str().unwrap(),
            "default"
        );
    }
}

#[test]
fn fmi2_whole_legal_sequence() {
    let f = Fmu::new(&COUNTER_INFO);
    assert_eq!(f.state(), FmiState::Instantiated);
    assert_eq!(
        f.set_real(VR_GAIN, 3.0),
        fmi2OK,
        "parameters can be set when instantiated"
    );
    assert_eq!(f.setup(0.0, Some(1.0)), fmi2OK);
    assert_eq!(f.enter(), fmi2OK);
    assert_eq!(f.set_integer(VR_N_MAX, 1000), fmi2OK);
    assert_eq!(f.set_boolean(VR_ENABLED, true), fmi2OK);
    assert_eq!(f.set_real(VR_U, 1.0), fmi2OK);
    assert_eq!(
        f.get_real(VR_Y),
        (fmi2OK, 0.0),
        "outputs can be read in initialization mode"
    );
    assert_eq!(f.exit(), fmi2OK);
    assert_eq!(f.state(), FmiState::StepComplete);

    let h = 0.01;
    for k in 0..100 {
        // Drift-free communication points, as a careful master computes them.
        assert_eq!(
            f.step(k as f64 * h, h),
            fmi2OK,
            "step {k}: {:?}",
            f.cap.take()
        );
        if k == 49 {
            assert_eq!(
                f.set_real(VR_GAIN, 1.0),
                fmi2OK,
                "tunable parameter between steps"
            );
            assert_eq!(f.set_boolean(VR_HOLD, false), fmi2OK, "input between steps");
        }
    }
    let (s, y) = f.get_real(VR_Y);
    assert_eq!(s, fmi2OK);
    assert!(
        (y - (50.0 * 3.0 * h + 50.0 * 1.0 * h)).abs() < 1e-12,
        "y = {y}"
    );
    assert_eq!(f.get_integer(VR_COUNT), (fmi2OK, 100));
    assert_eq!(f.get_boolean(VR_ENABLED), (fmi2OK, fmi2True));

    // Several references at once, in any order.
    let vrs = [VR_Y, VR_GAIN, VR_U];
    let mut out = [0.0; 3];
    assert_eq!(
        unsafe { fmi2GetReal(f.c, vrs.as_ptr(), 3, out.as_mut_ptr()) },
        fmi2OK
    );
    assert_eq!(out[1..], [1.0, 1.0]);

    let mut t = 0.0;
    assert_eq!(
        unsafe { fmi2GetRealStatus(f.c, fmi2LastSuccessfulTime, &mut t) },
        fmi2OK
    );
    assert!((t - 1.0).abs() < 1e-12);
    let mut term = -1;
    assert_eq!(
        unsafe { fmi2GetBooleanStatus(f.c, fmi2Terminated, &mut term) },
        fmi2OK
    );
    assert_eq!(term, fmi2False);

    assert_eq!(f.terminate(), fmi2OK);
    assert_eq!(f.state(), FmiState::Terminated);
    assert_eq!(
        f.get_real(VR_Y).0,
        fmi2OK,
        "values can be read after terminate"
    );
    let errors: Vec<_> = f
        .cap
        .take()
        .into_iter()
        .filter(|m| m.status != fmi2OK)
        .collect();
    assert!(errors.is_empty(), "{errors:?}");
}

#[test]
fn fmi2_illegal_calls_name_function_and_state() {
    // Instantiated
    let f = Fmu::new(&COUNTER_INFO);
    assert_eq!(f.step(0.0, 0.1), fmi2Error);
    assert!(
        f.last()
            .contains("fmi2DoStep: illegal call sequence in state Instantiated"),
        "{}",
        f.last()
    );
    assert_eq!(
        f.state(),
        FmiState::Error,
        "after fmi2Error only reset/terminate/free"
    );
    assert_eq!(f.step(0.0, 0.1), fmi2Error);
    assert!(f.last().contains("in state Error"));
    assert_eq!(f.reset(), fmi2OK);
    assert_eq!(f.state(), FmiState::Instantiated);
    assert_eq!(f.get_real(VR_Y).0, fmi2Error);
    assert!(f
        .last()
        .contains("fmi2GetReal: illegal call sequence in state Instantiated"));
    assert_eq!(f.reset(), fmi2OK);
    assert_eq!(f.exit(), fmi2Error);
    assert!(f
        .last()
        .contains("fmi2ExitInitializationMode: illegal call sequence in state Instantiated"));
    assert_eq!(f.reset(), fmi2OK);
    assert_eq!(f.terminate(), fmi2Error);

    // InitializationMode
    let f = Fmu::new(&COUNTER_INFO);
    assert_eq!(f.enter(), fmi2OK);
    assert_eq!(f.setup(0.0, None), fmi2Error);
    assert!(f
        .last()
        .contains("fmi2SetupExperiment: illegal call sequence in state InitializationMode"));
    assert_eq!(f.reset(), fmi2OK);
    assert_eq!(f.enter(), fmi2OK);
    assert_eq!(f.step(0.0, 0.1), fmi2Error);
    assert!(f.last().contains("in state InitializationMode"));

    // StepComplete
    let f = Fmu::new(&COUNTER_INFO);
    f.initialize();
    assert_eq!(f.enter(), fmi2Error);
    assert!(f
        .last()
        .contains("fmi2EnterInitializationMode: illegal call sequence in state StepComplete"));
    assert_eq!(f.reset(), fmi2OK);
    f.initialize();
    assert_eq!(f.exit(), fmi2Error);

    // Terminated
    let f = Fmu::new(&COUNTER_INFO);
    f.initialize();
    assert_eq!(f.terminate(), fmi2OK);
    assert_eq!(f.set_real(VR_U, 1.0), fmi2Error);
    assert!(f
        .last()
        .contains("fmi2SetReal: illegal call sequence in state Terminated"));
    assert_eq!(f.reset(), fmi2OK);
    f.initialize();
    assert_eq!(f.terminate(), fmi2OK);
    assert_eq!(f.step(0.0, 0.1), fmi2Error);
    assert!(f.last().contains("in state Terminated"));

    // Error: terminate is allowed (checklist), values stay readable.
    let f = Fmu::new(&COUNTER_INFO);
    f.initialize();
    assert_eq!(f.step(5.0, 0.1), fmi2Error);
    assert_eq!(f.state(), FmiState::Error);
    assert_eq!(f.get_real(VR_Y).0, fmi2OK);
    assert_eq!(f.terminate(), fmi2OK);
    assert_eq!(f.state(), FmiState::Terminated);

    // Messages go to the logger with the instance name and the error category.
    let m = f
        .cap
        .take()
        .into_iter()
        .find(|m| m.status == fmi2Error)
        .unwrap();
    assert_eq!(m.instance, "inst");
    assert_eq!(m.category, "logStatusError");
}

#[test]
fn fmi2_null_and_foreign_components_are_refused() {
    let n: fmi2Component = ptr::null_mut();
    let mut junk = [0u64; 64]; // not an instance: no magic
    let foreign = junk.as_mut_ptr() as fmi2Component;
    for c in [n, foreign] {
        unsafe {
            assert_eq!(fmi2SetDebugLogging(c, fmi2True, 0, ptr::null()), fmi2Error);
            assert_eq!(fmi2SetupExperiment(c, 0, 0.0, 0.0, 0, 0.0), fmi2Error);
            assert_eq!(fmi2EnterInitializationMode(c), fmi2Error);
            assert_eq!(fmi2ExitInitializationMode(c), fmi2Error);
            assert_eq!(fmi2Terminate(c), fmi2Error);
            assert_eq!(fmi2Reset(c), fmi2Error);
            assert_eq!(fmi2GetReal(c, ptr::null(), 0, ptr::null_mut()), fmi2Error);
            assert_eq!(fmi2SetInteger(c, ptr::null(), 0, ptr::null()), fmi2Error);
            assert_eq!(fmi2DoStep(c, 0.0, 0.1, 0), fmi2Error);
            assert_eq!(fmi2CancelStep(c), fmi2Error);
            let mut s = ptr::null_mut();
            assert_eq!(fmi2GetFMUstate(c, &mut s), fmi2Error);
            assert_eq!(fmi2FreeFMUstate(c, &mut s), fmi2Error);
            let mut st = fmi2OK;
            assert_eq!(fmi2GetStatus(c, fmi2DoStepStatus, &mut st), fmi2Error);
            fmi2FreeInstance(c); // ignored, no crash
        }
    }
    assert_eq!(junk, [0u64; 64], "a foreign object is never written to");
}

#[test]
fn fmi2_instantiate_refuses_bad_arguments() {
    let cap = Capture::default();
    let cb = callbacks(&cap);
    let g = guid_c(&COUNTER_INFO);
    let res = c"file:///tmp".as_ptr();
    let inst = |name: fmi2String,
                ty: fmi2Type,
                guid: fmi2String,
                cb: *const fmi2CallbackFunctions| unsafe {
        instantiate_from(&MODELS, name, ty, guid, res, cb, 0, 0)
    };
    assert!(inst(c"a".as_ptr(), fmi2CoSimulation, g.as_ptr(), ptr::null()).is_null());
    let no_logger = fmi2CallbackFunctions { logger: None, ..cb };
    assert!(inst(c"a".as_ptr(), fmi2CoSimulation, g.as_ptr(), &no_logger).is_null());

    assert!(inst(ptr::null(), fmi2CoSimulation, g.as_ptr(), &cb).is_null());
    assert!(cap
        .last_text()
        .contains("instanceName must not be NULL or empty"));
    assert!(inst(c"".as_ptr(), fmi2CoSimulation, g.as_ptr(), &cb).is_null());
    assert!(cap.last_text().contains("instanceName"));

    assert!(inst(c"a".as_ptr(), fmi2ModelExchange, g.as_ptr(), &cb).is_null());
    assert!(
        cap.last_text().contains("Co-Simulation only"),
        "{}",
        cap.last_text()
    );
    assert!(inst(c"a".as_ptr(), fmi2Type(7), g.as_ptr(), &cb).is_null());

    assert!(inst(c"a".as_ptr(), fmi2CoSimulation, ptr::null(), &cb).is_null());
    assert!(cap.last_text().contains("fmuGUID must not be NULL"));
    // '%' and '#' in importer-provided text reach the logger escaped.
    assert!(inst(c"a".as_ptr(), fmi2CoSimulation, c"{%s%n#r1#}".as_ptr(), &cb).is_null());
    let t = cap.last_text();
    assert!(t.contains("unknown fmuGUID \"{%%s%%n##r1##}\""), "{t}");
    assert!(
        t.contains("TestCounter"),
        "the message lists what this binary provides: {t}"
    );
    assert!(cap
        .take()
        .iter()
        .all(|m| m.status == fmi2Error && m.instance != "<NULL>"));

    // The GUID selects the model.
    let go = guid_c(&OTHER_INFO);
    let c = inst(c"o".as_ptr(), fmi2CoSimulation, go.as_ptr(), &cb);
    assert!(!c.is_null());
    unsafe {
        assert!(ptr::eq((*(c as *const Instance)).info, &OTHER_INFO));
        fmi2FreeInstance(c);
    }
}

#[test]
fn fmi2_instance_copies_its_strings() {
    let cap = Capture::default();
    let cb = callbacks(&cap);
    let name = CString::new("temporary name").unwrap();
    let g = guid_c(&COUNTER_INFO);
    let res = CString::new("file:///tmp/my%20fmu/resources").unwrap();
    let c = unsafe {
        instantiate_from(
            &MODELS,
            name.as_ptr(),
            fmi2CoSimulation,
            g.as_ptr(),
            res.as_ptr(),
            &cb,
            0,
            0,
        )
    };
    assert!(!c.is_null());
    drop((name, res, g)); // the importer frees its strings
    unsafe {
        let inst = &*(c as *const Instance);
        assert_eq!(inst.resource_path.as_deref(), Some("/tmp/my fmu/resources"));
        assert_eq!(
            inst.resource_location.as_deref(),
            Some("file:///tmp/my%20fmu/resources")
        );
        assert_eq!(fmi2DoStep(c, 0.0, 1.0, 0), fmi2Error);
        fmi2FreeInstance(c);
    }
    assert_eq!(cap.take().last().unwrap().instance, "temporary name");

    // A NULL resource location is fine.
    let g = guid_c(&COUNTER_INFO);
    let c = unsafe {
        instantiate_from(
            &MODELS,
            c"x".as_ptr(),
            fmi2CoSimulation,
            g.as_ptr(),
            ptr::null(),
            &cb,
            0,
            0,
        )
    };
    assert!(!c.is_null());
    unsafe { fmi2FreeInstance(c) };
}

#[test]
fn fmi2_value_arrays_are_checked() {
    let f = Fmu::new(&COUNTER_INFO);
    f.initialize();
    unsafe {
        // nvr == 0: OK before any pointer check.
        assert_eq!(fmi2GetReal(f.c, ptr::null(), 0, ptr::null_mut()), fmi2OK);
        assert_eq!(fmi2SetReal(f.c, ptr::null(), 0, ptr::null()), fmi2OK);
        assert_eq!(fmi2GetBoolean(f.c, ptr::null(), 0, ptr::null_mut()), fmi2OK);
        assert_eq!(fmi2SetString(f.c, ptr::null(), 0, ptr::null()), fmi2OK);
        let vr = VR_Y;
        let mut x = 0.0;
        assert_eq!(fmi2GetReal(f.c, ptr::null(), 1, &mut x), fmi2Error);
        assert!(
            f.last()
                .contains("fmi2GetReal: vr must not be NULL (length 1)"),
            "{}",
            f.last()
        );
        assert_eq!(f.reset(), fmi2OK);
        f.initialize();
        assert_eq!(fmi2GetReal(f.c, &vr, 1, ptr::null_mut()), fmi2Error);
        assert!(f.last().contains("value must not be NULL"));
        assert_eq!(f.reset(), fmi2OK);
        f.initialize();
        assert_eq!(fmi2SetInteger(f.c, &vr, 1, ptr::null()), fmi2Error);
        assert!(f.last().contains("fmi2SetInteger: value must not be NULL"));
    }
}

#[test]
fn fmi2_references_types_and_causalities() {
    let f = Fmu::new(&COUNTER_INFO);
    f.initialize();
    let check = |status: fmi2Status, needle: &str| {
        assert_eq!(status, fmi2Error);
        assert!(
            f.last().contains(needle),
            "expected {needle:?} in {:?}",
            f.last()
        );
        assert_eq!(f.reset(), fmi2OK);
        f.initialize();
    };
    check(f.get_real(99).0, "fmi2GetReal: unknown value reference 99");
    check(
        f.set_real(99, 1.0),
        "fmi2SetReal: unknown value reference 99",
    );
    check(
        f.get_real(VR_N_MAX).0,
        "variable \"n_max\" (vr=3) is Integer, not Real",
    );
    check(
        f.get_integer(VR_Y).0,
        "variable \"y\" (vr=2) is Real, not Integer",
    );
    check(
        f.set_boolean(VR_GAIN, true),
        "variable \"gain\" (vr=0) is Real, not Boolean",
    );
    check(
        f.set_real(VR_Y, 1.0),
        "cannot set \"y\" (vr=2) in state StepComplete: it is an output",
    );
    check(
        f.set_integer(VR_N_MAX, 5),
        "cannot set \"n_max\" (vr=3) in state StepComplete: it is a fixed parameter",
    );
    check(
        f.set_real(VR_GAIN, -1.0),
        "fmi2SetReal: gain must be >= 0, got -1",
    );

    // Outputs cannot be set before initialisation either.
    let g = Fmu::new(&COUNTER_INFO);
    assert_eq!(g.set_integer(VR_COUNT, 1), fmi2Error);
    assert!(g.last().contains("\"count\""));

    // An invalid array changes nothing: the first pass checks every reference.
    let f = Fmu::new(&COUNTER_INFO);
    f.initialize();
    let vrs = [VR_U, VR_Y];
    let vals = [5.0, 6.0];
    assert_eq!(
        unsafe { fmi2SetReal(f.c, vrs.as_ptr(), 2, vals.as_ptr()) },
        fmi2Error
    );
    unsafe { (*(f.c as *mut Instance)).fields.state = FmiState::StepComplete };
    assert_eq!(f.get_real(VR_U), (fmi2OK, 0.0));

    // Strings: there are none.
    let f = Fmu::new(&COUNTER_INFO);
    f.initialize();
    let mut s: fmi2String = ptr::null();
    let vr = 42u32;
    assert_eq!(unsafe { fmi2GetString(f.c, &vr, 1, &mut s) }, fmi2Error);
    assert!(f
        .last()
        .contains("unknown value reference 42 (this FMU has no String variables)"));
    assert_eq!(f.reset(), fmi2OK);
    f.initialize();
    let vr = VR_GAIN;
    let v = c"x".as_ptr();
    assert_eq!(unsafe { fmi2SetString(f.c, &vr, 1, &v) }, fmi2Error);
    assert!(f.last().contains("\"gain\" (vr=0) is Real, not String"));
}

#[test]
fn fmi2_boolean_is_c_truth() {
    let f = Fmu::new(&COUNTER_INFO);
    let vr = VR_ENABLED;
    let seven: fmi2Boolean = 7;
    assert_eq!(unsafe { fmi2SetBoolean(f.c, &vr, 1, &seven) }, fmi2OK);
    f.initialize();
    assert_eq!(f.get_boolean(VR_ENABLED), (fmi2OK, fmi2True));
}

#[test]
fn fmi2_initialization_errors_from_the_model() {
    let f = Fmu::new(&COUNTER_INFO);
    assert_eq!(f.enter(), fmi2OK);
    assert_eq!(f.set_integer(VR_N_MAX, -1), fmi2OK);
    assert_eq!(f.exit(), fmi2Error);
    assert!(f
        .last()
        .contains("fmi2ExitInitializationMode: n_max must be >= 0, got -1"));
    assert_eq!(f.state(), FmiState::Error);
    assert_eq!(f.reset(), fmi2OK);
    assert_eq!(
        f.get_integer(VR_N_MAX).0,
        fmi2Error,
        "not readable when instantiated"
    );
    assert_eq!(f.reset(), fmi2OK);
    assert_eq!(f.enter(), fmi2OK);
    assert_eq!(
        f.get_integer(VR_N_MAX),
        (fmi2OK, 100),
        "reset restored the start value"
    );
}

#[test]
fn fmi2_setup_experiment_checks() {
    let f = Fmu::new(&COUNTER_INFO);
    assert_eq!(f.setup(0.0, Some(-1.0)), fmi2Error);
    assert!(f.last().contains("stopTime"));
    assert_eq!(f.reset(), fmi2OK);
    assert_eq!(f.setup(f64::NAN, None), fmi2Error);
    assert_eq!(f.reset(), fmi2OK);
    // A start time other than 0 is where the first step must begin.
    assert_eq!(f.setup(2.0, None), fmi2OK);
    assert_eq!(f.enter(), fmi2OK);
    assert_eq!(f.exit(), fmi2OK);
    assert_eq!(f.step(0.0, 0.1), fmi2Error);
    assert_eq!(f.reset(), fmi2OK);
    assert_eq!(f.setup(2.0, None), fmi2OK);
    assert_eq!(f.enter(), fmi2OK);
    assert_eq!(f.exit(), fmi2OK);
    assert_eq!(f.step(2.0, 0.1), fmi2OK);
}

#[test]
fn fmi2_do_step_checks_time() {
    let f = Fmu::new(&COUNTER_INFO);
    let again = |f: &Fmu| {
        assert_eq!(f.reset(), fmi2OK);
        assert_eq!(f.setup(0.0, Some(1.0)), fmi2OK);
        assert_eq!(f.enter(), fmi2OK);
        assert_eq!(f.exit(), fmi2OK);
    };
    again(&f);
    for h in [0.0, -0.1, f64::NAN, f64::INFINITY] {
        assert_eq!(f.step(0.0, h), fmi2Error, "h = {h}");
        assert!(f
            .last()
            .contains("communicationStepSize must be > 0 and finite"));
        again(&f);
    }
    assert_eq!(f.step(f64::NAN, 0.1), fmi2Error);
    again(&f);
    // Gap or overlap between steps.
    assert_eq!(f.step(0.0, 0.1), fmi2OK);
    assert_eq!(f.step(0.2, 0.1), fmi2Error);
    assert!(
        f.last().contains("does not match the FMU's time 0.1"),
        "{}",
        f.last()
    );
    again(&f);
    // Tiny steps: a relative check, no absolute 1e-5 that would hide a gap.
    assert_eq!(f.step(0.0, 1e-9), fmi2OK);
    assert_eq!(f.step(1e-9, 1e-9), fmi2OK);
    assert_eq!(f.step(3e-9, 1e-9), fmi2Error);
    again(&f);
    // Rounding-level differences are accepted: t_k = k * h versus t + h.
    let h = 0.1;
    for k in 0..10 {
        assert_eq!(f.step(k as f64 * h, h), fmi2OK, "k = {k}");
    }
    // Exactly at the stop time (accumulated rounding: 10 * 0.1 != 1.0).
    let mut t = f64::NAN;
    unsafe { fmi2GetRealStatus(f.c, fmi2LastSuccessfulTime, &mut t) };
    assert!((t - 1.0).abs() < 1e-12);
    assert_eq!(f.step(t, h), fmi2Error, "past the stop time");
    assert!(f.last().contains("stop time 1.0"), "{}", f.last());
    // Without a stop time there is no such limit.
    assert_eq!(f.reset(), fmi2OK);
    f.initialize();
    assert_eq!(f.step(0.0, 1e6), fmi2OK);
}

#[test]
fn fmi2_discard_terminates_with_status() {
    let f = Fmu::with_logging(&COUNTER_INFO, false);
    assert_eq!(f.enter(), fmi2OK);
    assert_eq!(f.set_integer(VR_N_MAX, 3), fmi2OK);
    assert_eq!(f.exit(), fmi2OK);
    let h = 0.5;
    for k in 0..3 {
        assert_eq!(f.step(k as f64 * h, h), fmi2OK);
    }
    assert_eq!(f.step(1.5, h), fmi2Discard);
    assert_eq!(f.state(), FmiState::StepFailed);
    let m = f.cap.take().pop().unwrap();
    assert_eq!(m.status, fmi2Discard);
    assert_eq!(m.category, "logStatusDiscard");
    assert!(
        m.text.contains("(100%% done)"),
        "'%' is escaped for printf: {}",
        m.text
    );

    let mut term = 0;
    let mut t = 0.0;
    unsafe {
        assert_eq!(fmi2GetBooleanStatus(f.c, fmi2Terminated, &mut term), fmi2OK);
        assert_eq!(
            fmi2GetRealStatus(f.c, fmi2LastSuccessfulTime, &mut t),
            fmi2OK
        );
    }
    assert_eq!(term, fmi2True);
    assert_eq!(t, 1.5);
    assert_eq!(f.get_integer(VR_COUNT), (fmi2OK, 3), "values stay readable");
    assert_eq!(f.step(1.5, h), fmi2Error, "no further step after a discard");
    assert!(f
        .last()
        .contains("illegal call sequence in state StepFailed"));

    // From StepFailed terminate is legal.
    let g = Fmu::new(&COUNTER_INFO);
    assert_eq!(g.enter(), fmi2OK);
    assert_eq!(g.set_integer(VR_N_MAX, 0), fmi2OK);
    assert_eq!(g.exit(), fmi2OK);
    assert_eq!(g.step(0.0, 0.1), fmi2Discard);
    assert_eq!(g.terminate(), fmi2OK);
    // Discard messages can be switched off by category; errors cannot.
    let g = Fmu::new(&COUNTER_INFO);
    let cat = [c"logStatusDiscard".as_ptr()];
    assert_eq!(
        unsafe { fmi2SetDebugLogging(g.c, fmi2False, 1, cat.as_ptr()) },
        fmi2OK
    );
    assert_eq!(g.enter(), fmi2OK);
    assert_eq!(g.set_integer(VR_N_MAX, 0), fmi2OK);
    assert_eq!(g.exit(), fmi2OK);
    assert_eq!(g.step(0.0, 0.1), fmi2Discard);
    assert!(g.cap.take().is_empty());
}

#[test]
fn fmi2_model_step_error_goes_to_error_state() {
    let f = Fmu::new(&COUNTER_INFO);
    f.initialize();
    assert_eq!(f.set_real(VR_U, f64::NAN), fmi2OK);
    assert_eq!(f.step(0.0, 0.1), fmi2Error);
    assert!(f.last().contains("fmi2DoStep: u is NaN"));
    assert_eq!(f.state(), FmiState::Error);
}

#[test]
fn fmi2_panic_becomes_fatal() {
    let f = Fmu::new(&COUNTER_INFO);
    f.initialize();
    assert_eq!(f.set_real(VR_U, U_PANIC), fmi2OK);
    assert_eq!(f.step(0.0, 0.1), fmi2Fatal);
    let m = f.cap.take().pop().unwrap();
    assert_eq!(m.status, fmi2Fatal);
    assert!(
        m.text
            .contains("fmi2DoStep: internal error (Rust panic: Counter: the input is 666)"),
        "{}",
        m.text
    );
    assert_eq!(f.state(), FmiState::Fatal);
    // Only fmi2FreeInstance is left.
    assert_eq!(f.get_real(VR_Y).0, fmi2Fatal);
    assert_eq!(f.reset(), fmi2Fatal);
    assert_eq!(f.terminate(), fmi2Fatal);
    let mut s = ptr::null_mut();
    assert_eq!(unsafe { fmi2GetFMUstate(f.c, &mut s) }, fmi2Fatal);
    assert!(s.is_null());
    assert!(f.last().contains("only fmi2FreeInstance is allowed"));
    // Drop frees it.
}

#[test]
fn fmi2_reset_restores_start_values() {
    let f = Fmu::new(&COUNTER_INFO);
    assert_eq!(f.setup(0.0, Some(1.0)), fmi2OK);
    assert_eq!(f.enter(), fmi2OK);
    assert_eq!(f.set_real(VR_GAIN, 7.0), fmi2OK);
    assert_eq!(f.set_real(VR_U, 1.0), fmi2OK);
    assert_eq!(f.exit(), fmi2OK);
    assert_eq!(f.step(0.0, 0.5), fmi2OK);
    assert_eq!(f.reset(), fmi2OK);
    assert_eq!(f.state(), FmiState::Instantiated);
    assert_eq!(f.enter(), fmi2OK);
    assert_eq!(f.get_real(VR_GAIN), (fmi2OK, 2.0));
    assert_eq!(f.get_real(VR_U), (fmi2OK, 0.0));
    assert_eq!(f.exit(), fmi2OK);
    // Time and stop time were cleared too.
    assert_eq!(f.step(0.0, 5.0), fmi2OK);
    assert_eq!(f.get_integer(VR_COUNT), (fmi2OK, 1));
}

#[test]
fn fmi2_debug_logging() {
    let f = Fmu::new(&COUNTER_INFO);
    unsafe {
        assert_eq!(fmi2SetDebugLogging(f.c, fmi2True, 0, ptr::null()), fmi2OK);
        f.cap.take();
        f.initialize();
        assert_eq!(f.step(0.0, 0.1), fmi2OK);
        let msgs = f.cap.take();
        assert!(
            msgs.iter()
                .any(|m| m.category == "logAll" && m.text.contains("fmi2DoStep(")),
            "{msgs:?}"
        );
        assert!(msgs.iter().any(|m| m.category == "logEvents"));

        let bad = [c"logAll".as_ptr(), c"logNonsense".as_ptr()];
        assert_eq!(
            fmi2SetDebugLogging(f.c, fmi2True, 2, bad.as_ptr()),
            fmi2Error
        );
        assert!(f.last().contains("unknown log category \"logNonsense\""));
        assert_eq!(f.reset(), fmi2OK);
        assert_eq!(
            fmi2SetDebugLogging(f.c, fmi2True, 1, ptr::null()),
            fmi2Error
        );
        assert_eq!(f.reset(), fmi2OK);
        let null_entry = [ptr::null()];
        assert_eq!(
            fmi2SetDebugLogging(f.c, fmi2True, 1, null_entry.as_ptr()),
            fmi2Error
        );
        assert_eq!(f.reset(), fmi2OK);

        assert_eq!(fmi2SetDebugLogging(f.c, fmi2False, 0, ptr::null()), fmi2OK);
        f.cap.take();
        f.initialize();
        assert_eq!(f.step(0.0, 0.1), fmi2OK);
        assert!(f.cap.take().is_empty(), "nothing logged with logging off");
    }
}

#[test]
fn fmi2_status_queries() {
    let f = Fmu::new(&COUNTER_INFO);
    unsafe {
        let mut st = fmi2OK;
        assert_eq!(
            fmi2GetStatus(f.c, fmi2DoStepStatus, &mut st),
            fmi2Error,
            "illegal before init"
        );
        assert_eq!(f.reset(), fmi2OK);
        f.initialize();
        assert_eq!(fmi2GetStatus(f.c, fmi2DoStepStatus, &mut st), fmi2Discard);
        assert!(f.last().contains("never returns fmi2Pending"));
        let mut n = 0;
        assert_eq!(
            fmi2GetIntegerStatus(f.c, fmi2LastSuccessfulTime, &mut n),
            fmi2Discard
        );
        let mut s: fmi2String = ptr::null();
        assert_eq!(
            fmi2GetStringStatus(f.c, fmi2PendingStatus, &mut s),
            fmi2Discard
        );
        let mut x = 0.0;
        assert_eq!(fmi2GetRealStatus(f.c, fmi2Terminated, &mut x), fmi2Discard);
        let mut b = 0;
        assert_eq!(
            fmi2GetBooleanStatus(f.c, fmi2StatusKind(99), &mut b),
            fmi2Discard
        );
        assert_eq!(
            f.state(),
            FmiState::StepComplete,
            "a status query does not end the instance"
        );
        assert_eq!(
            fmi2GetRealStatus(f.c, fmi2LastSuccessfulTime, ptr::null_mut()),
            fmi2Error
        );
        assert!(f
            .last()
            .contains("fmi2GetRealStatus: value must not be NULL"));
    }
}

#[test]
fn fmi2_unsupported_functions() {
    let f = Fmu::new(&COUNTER_INFO);
    f.initialize();
    unsafe {
        assert_eq!(
            fmi2GetDirectionalDerivative(
                f.c,
                ptr::null(),
                0,
                ptr::null(),
                0,
                ptr::null(),
                ptr::null_mut()
            ),
            fmi2Error
        );
        assert!(f
            .last()
            .contains("fmi2GetDirectionalDerivative: directional derivatives are not provided"));
        assert_eq!(f.reset(), fmi2OK);
        f.initialize();
        assert_eq!(
            fmi2SetRealInputDerivatives(f.c, ptr::null(), 0, ptr::null(), ptr::null()),
            fmi2Error
        );
        assert!(f.last().contains("canInterpolateInputs"));
        assert_eq!(f.reset(), fmi2OK);
        f.initialize();
        assert_eq!(
            fmi2GetRealOutputDerivatives(f.c, ptr::null(), 0, ptr::null(), ptr::null_mut()),
            fmi2Error
        );
        assert!(f.last().contains("maxOutputDerivativeOrder"));
        assert_eq!(f.reset(), fmi2OK);
        f.initialize();
        assert_eq!(fmi2CancelStep(f.c), fmi2Error);
        assert!(f
            .last()
            .contains("fmi2CancelStep: illegal call sequence in state StepComplete"));
    }
}

#[test]
fn fmi2_instances_are_independent() {
    let a = Fmu::new(&COUNTER_INFO);
    let b = Fmu::new(&COUNTER_INFO);
    a.initialize();
    assert_eq!(a.set_real(VR_U, 1.0), fmi2OK);
    assert_eq!(a.step(0.0, 1.0), fmi2OK);
    assert_eq!(b.get_real(VR_Y).0, fmi2Error, "b is still instantiated");
    assert_eq!(a.get_real(VR_Y), (fmi2OK, 2.0));
    assert!(b.cap.take().iter().all(|m| m.instance == "inst"));
    assert!(a.cap.take().is_empty(), "b's messages went to b's logger");
}

// ----- FMU state --------------------------------------------------------------

fn run(f: &Fmu, from: usize, to: usize, h: f64) {
    for k in from..to {
        assert_eq!(f.step(k as f64 * h, h), fmi2OK, "{:?}", f.cap.take());
    }
}

#[test]
fn fmi2_get_set_fmu_state_round_trip() {
    let f = Fmu::new(&COUNTER_INFO);
    f.initialize();
    assert_eq!(f.set_real(VR_U, 1.0), fmi2OK);
    let h = 0.1;
    run(&f, 0, 5, h);
    let mut s: fmi2FMUstate = ptr::null_mut();
    unsafe {
        assert_eq!(fmi2GetFMUstate(f.c, &mut s), fmi2OK);
        assert!(!s.is_null());
        let y5 = f.get_real(VR_Y).1;
        run(&f, 5, 10, h);
        assert_eq!(f.set_real(VR_GAIN, 9.0), fmi2OK);
        assert_ne!(f.get_real(VR_Y).1, y5);
        assert_eq!(fmi2SetFMUstate(f.c, s), fmi2OK);
        assert_eq!(f.get_real(VR_Y).1, y5);
        assert_eq!(f.get_real(VR_GAIN).1, 2.0);
        assert_eq!(f.get_integer(VR_COUNT).1, 5);
        // Time was restored: the next step starts at 0.5 again.
        run(&f, 5, 6, h);

        // Overwrite in place: same pointer, new content.
        let before = s;
        assert_eq!(fmi2GetFMUstate(f.c, &mut s), fmi2OK);
        assert_eq!(s, before);
        run(&f, 6, 8, h);
        assert_eq!(fmi2SetFMUstate(f.c, s), fmi2OK);
        assert_eq!(f.get_integer(VR_COUNT).1, 6);

        // Recovery after an error: restore a state taken in StepComplete.
        assert_eq!(f.step(123.0, h), fmi2Error);
        assert_eq!(f.state(), FmiState::Error);
        assert_eq!(fmi2SetFMUstate(f.c, s), fmi2OK);
        assert_eq!(f.state(), FmiState::StepComplete);
        run(&f, 6, 7, h);

        assert_eq!(fmi2FreeFMUstate(f.c, &mut s), fmi2OK);
        assert!(s.is_null());
        assert_eq!(
            fmi2FreeFMUstate(f.c, &mut s),
            fmi2OK,
            "*FMUstate == NULL is accepted"
        );
        assert_eq!(fmi2FreeFMUstate(f.c, ptr::null_mut()), fmi2OK);
        assert_eq!(fmi2GetFMUstate(f.c, ptr::null_mut()), fmi2Error);
        assert_eq!(f.reset(), fmi2OK);
        assert_eq!(fmi2SetFMUstate(f.c, ptr::null_mut()), fmi2Error);
        assert!(f.last().contains("fmi2SetFMUstate: FMUstate is NULL"));
    }
}

#[test]
fn fmi2_fmu_state_in_other_states_and_instances() {
    let f = Fmu::new(&COUNTER_INFO);
    let mut s: fmi2FMUstate = ptr::null_mut();
    unsafe {
        // Taken in Instantiated, after a parameter change.
        assert_eq!(f.set_real(VR_GAIN, 4.0), fmi2OK);
        assert_eq!(fmi2GetFMUstate(f.c, &mut s), fmi2OK);
        f.initialize();
        // Set into another instance of the same model.
        let g = Fmu::new(&COUNTER_INFO);
        assert_eq!(fmi2SetFMUstate(g.c, s), fmi2OK);
        assert_eq!(g.state(), FmiState::Instantiated);
        assert_eq!(g.enter(), fmi2OK);
        assert_eq!(g.get_real(VR_GAIN).1, 4.0);

        // Refused by an instance of another model, and never freed by it.
        let o = Fmu::new(&OTHER_INFO);
        assert_eq!(fmi2SetFMUstate(o.c, s), fmi2Error);
        assert!(
            o.last().contains("belongs to the FMU with GUID"),
            "{}",
            o.last()
        );
        assert_eq!(fmi2Reset(o.c), fmi2OK);
        assert_eq!(fmi2FreeFMUstate(o.c, &mut s), fmi2Error);
        assert!(!s.is_null());
        assert_eq!(fmi2Reset(o.c), fmi2OK);
        let mut os: fmi2FMUstate = ptr::null_mut();
        assert_eq!(fmi2GetFMUstate(o.c, &mut os), fmi2OK);
        assert_eq!(
            fmi2GetFMUstate(f.c, &mut os),
            fmi2Error,
            "a foreign non-NULL *FMUstate is not overwritten"
        );
        assert_eq!(f.reset(), fmi2OK);
        // Not an FMU state at all.
        let mut junk = [0u64; 32];
        assert_eq!(
            fmi2SetFMUstate(f.c, junk.as_mut_ptr() as fmi2FMUstate),
            fmi2Error
        );
        assert!(f.last().contains("not created by this FMU"));
        assert_eq!(fmi2FreeFMUstate(o.c, &mut os), fmi2OK);
        assert_eq!(fmi2FreeFMUstate(f.c, &mut s), fmi2OK);
    }
}

unsafe fn serialize(f: &Fmu, s: fmi2FMUstate) -> Vec<u8> {
    let mut n = 0usize;
    assert_eq!(fmi2SerializedFMUstateSize(f.c, s, &mut n), fmi2OK);
    let mut buf = vec![0u8; n];
    assert_eq!(
        fmi2SerializeFMUstate(f.c, s, buf.as_mut_ptr() as *mut fmi2Byte, n),
        fmi2OK
    );
    buf
}

#[test]
fn fmi2_serialize_into_a_fresh_instance() {
    let h = 0.1;
    let bytes = unsafe {
        let f = Fmu::new(&COUNTER_INFO);
        f.initialize();
        assert_eq!(f.set_real(VR_U, 1.5), fmi2OK);
        run(&f, 0, 7, h);
        let mut s: fmi2FMUstate = ptr::null_mut();
        assert_eq!(fmi2GetFMUstate(f.c, &mut s), fmi2OK);
        let bytes = serialize(&f, s);
        // Too small a buffer is refused.
        let mut small = vec![0u8; bytes.len() - 1];
        assert_eq!(
            fmi2SerializeFMUstate(f.c, s, small.as_mut_ptr() as *mut fmi2Byte, small.len()),
            fmi2Error
        );
        assert!(f.last().contains("too small"));
        bytes
        // f and its state are gone: as if in another process.
    };

    // A reference run that never stopped.
    let r = Fmu::new(&COUNTER_INFO);
    r.initialize();
    assert_eq!(r.set_real(VR_U, 1.5), fmi2OK);
    run(&r, 0, 10, h);

    let g = Fmu::new(&COUNTER_INFO);
    unsafe {
        let mut s: fmi2FMUstate = ptr::null_mut();
        assert_eq!(
            fmi2DeSerializeFMUstate(g.c, bytes.as_ptr() as *const fmi2Byte, bytes.len(), &mut s),
            fmi2OK
        );
        assert_eq!(fmi2SetFMUstate(g.c, s), fmi2OK);
        assert_eq!(g.state(), FmiState::StepComplete);
        run(&g, 7, 10, h);
        assert_eq!(g.get_real(VR_Y), r.get_real(VR_Y));
        assert_eq!(g.get_integer(VR_COUNT), (fmi2OK, 10));
        // Deserializing again into the existing state overwrites it.
        let before = s;
        assert_eq!(
            fmi2DeSerializeFMUstate(g.c, bytes.as_ptr() as *const fmi2Byte, bytes.len(), &mut s),
            fmi2OK
        );
        assert_eq!(s, before);
        // Serializing the deserialized state gives the same bytes.
        assert_eq!(serialize(&g, s), bytes);
        assert_eq!(fmi2FreeFMUstate(g.c, &mut s), fmi2OK);
    }
}

#[test]
fn fmi2_bad_serialized_bytes_are_refused() {
    let f = Fmu::new(&COUNTER_INFO);
    f.initialize();
    run(&f, 0, 3, 0.1);
    let o = Fmu::new(&OTHER_INFO);
    o.initialize();
    unsafe {
        let mut s: fmi2FMUstate = ptr::null_mut();
        assert_eq!(fmi2GetFMUstate(f.c, &mut s), fmi2OK);
        let good = serialize(&f, s);
        let mut os: fmi2FMUstate = ptr::null_mut();
        assert_eq!(fmi2GetFMUstate(o.c, &mut os), fmi2OK);
        let foreign = serialize(&o, os);
        assert_eq!(fmi2FreeFMUstate(o.c, &mut os), fmi2OK);

        let try_bytes = |b: &[u8], needle: &str| {
            let g = Fmu::new(&COUNTER_INFO);
            let mut out: fmi2FMUstate = ptr::null_mut();
            let st = fmi2DeSerializeFMUstate(g.c, b.as_ptr() as *const fmi2Byte, b.len(), &mut out);
            assert_eq!(st, fmi2Error, "{needle}");
            assert!(out.is_null());
            assert!(
                g.last().contains(needle),
                "expected {needle:?} in {:?}",
                g.last()
            );
        };
        try_bytes(&good[..good.len() / 2], "truncated");
        try_bytes(&good[..good.len() - 1], "truncated");
        try_bytes(&[], "magic");
        let mut corrupt = good.clone();
        let i = corrupt.len() - 20;
        corrupt[i] ^= 0x40;
        try_bytes(&corrupt, "checksum");
        try_bytes(&foreign, "belongs to the FMU with GUID");
        let mut v9 = good.clone();
        v9[8..12].copy_from_slice(&9u32.to_le_bytes());
        try_bytes(&v9, "version 9");

        // NULL arguments.
        let mut out: fmi2FMUstate = ptr::null_mut();
        assert_eq!(
            fmi2DeSerializeFMUstate(f.c, ptr::null(), 10, &mut out),
            fmi2Error
        );
        assert_eq!(f.reset(), fmi2OK);
        assert_eq!(
            fmi2DeSerializeFMUstate(
                f.c,
                good.as_ptr() as *const fmi2Byte,
                good.len(),
                ptr::null_mut()
            ),
            fmi2Error
        );
        assert_eq!(f.reset(), fmi2OK);
        let mut n = 0usize;
        assert_eq!(
            fmi2SerializedFMUstateSize(f.c, ptr::null_mut(), &mut n),
            fmi2Error
        );
        assert_eq!(f.reset(), fmi2OK);
        assert_eq!(
            fmi2SerializedFMUstateSize(f.c, s, ptr::null_mut()),
            fmi2Error
        );
        assert_eq!(f.reset(), fmi2OK);
        assert_eq!(fmi2FreeFMUstate(f.c, &mut s), fmi2OK);
    }
}

#[test]
fn fmi2_success_paths_do_not_allocate() {
    let f = Fmu::new(&COUNTER_INFO);
    f.initialize();
    let vrs = [VR_U, VR_GAIN];
    let vals = [1.0, 3.0];
    let mut out = [0.0; 2];
    let mut n = [0; 1];
    let mut b = [0; 1];
    let h = 1e-3;
    let allocations = count_allocations(|| unsafe {
        for k in 0..50 {
            assert_eq!(fmi2SetReal(f.c, vrs.as_ptr(), 2, vals.as_ptr()), fmi2OK);
            assert_eq!(fmi2DoStep(f.c, k as f64 * h, h, fmi2True), fmi2OK);
            assert_eq!(fmi2GetReal(f.c, vrs.as_ptr(), 2, out.as_mut_ptr()), fmi2OK);
            assert_eq!(fmi2GetInteger(f.c, &VR_COUNT, 1, n.as_mut_ptr()), fmi2OK);
            assert_eq!(fmi2GetBoolean(f.c, &VR_HOLD, 1, b.as_mut_ptr()), fmi2OK);
        }
    });
    assert_eq!(allocations, 0);
}

#[test]
fn fmi2_model_warnings_are_logged_after_initialization() {
    let f = Fmu::new(&COUNTER_INFO);
    assert_eq!(f.setup(0.0, None), fmi2OK);
    assert_eq!(f.enter(), fmi2OK);
    assert_eq!(
        f.set_real(VR_GAIN, 250.0),
        fmi2OK,
        "the model warns only once it is built"
    );
    assert_eq!(f.set_real(VR_EPS, 2.0), fmi2OK);
    f.cap.take();
    assert_eq!(f.exit(), fmi2Warning, "FMI allows fmi2Warning here");
    assert_eq!(
        f.state(),
        FmiState::StepComplete,
        "a warning is not an error"
    );
    let msgs = f.cap.take();
    assert_eq!(msgs.len(), 2, "{msgs:?}");
    for m in &msgs {
        assert_eq!(m.status, fmi2Warning);
        assert_eq!(m.category, "logStatusWarning");
        assert_eq!(m.instance, "inst");
        assert!(
            m.text.starts_with("fmi2ExitInitializationMode: "),
            "{}",
            m.text
        );
    }
    assert!(msgs[0].text.contains("gain = 250 is above 100"));
    assert!(
        msgs[1].text.contains("is not small (100%% sure)"),
        "escaped for printf: {}",
        msgs[1].text
    );
    // Drained: the next calls are quiet, and the model still steps.
    assert_eq!(f.step(0.0, 0.1), fmi2OK);
    assert!(f.cap.take().is_empty());

    // Without warnings the status stays fmi2OK.
    let g = Fmu::new(&COUNTER_INFO);
    assert_eq!(g.setup(0.0, None), fmi2OK);
    assert_eq!(g.enter(), fmi2OK);
    assert_eq!(g.exit(), fmi2OK);
    assert!(g.cap.take().is_empty());
}

#[test]
fn fmi2_model_warnings_are_logged_after_tuning() {
    let f = Fmu::new(&COUNTER_INFO);
    f.initialize();
    assert_eq!(f.step(0.0, 0.1), fmi2OK);
    f.cap.take();
    // A tunable parameter whose new value the model warns about.
    assert_eq!(f.set_real(VR_GAIN, 150.0), fmi2Warning);
    let msgs = f.cap.take();
    assert_eq!(msgs.len(), 1, "{msgs:?}");
    assert_eq!(msgs[0].status, fmi2Warning);
    assert_eq!(msgs[0].category, "logStatusWarning");
    assert_eq!(msgs[0].text, "fmi2SetReal: gain = 150 is above 100");
    assert_eq!(f.state(), FmiState::StepComplete);
    assert_eq!(f.get_real(VR_GAIN), (fmi2OK, 150.0), "the value was set");
    assert_eq!(f.step(0.1, 0.1), fmi2OK);
    // A quiet value, a quiet tunable and inputs: fmi2OK and nothing logged.
    assert_eq!(f.set_real(VR_GAIN, 50.0), fmi2OK);
    assert_eq!(f.set_real(VR_SPEED, 1.0), fmi2OK);
    assert_eq!(f.set_real(VR_U, 1.0), fmi2OK);
    assert!(f.cap.take().is_empty());
    // In an array with an input: one warning for the tunable.
    let vrs = [VR_U, VR_GAIN];
    let vals = [2.0, 101.0];
    assert_eq!(
        unsafe { fmi2SetReal(f.c, vrs.as_ptr(), 2, vals.as_ptr()) },
        fmi2Warning
    );
    assert_eq!(f.cap.take().len(), 1);
    // A failed set logs its error, no warning, and changes nothing.
    assert_eq!(f.set_real(VR_GAIN, -1.0), fmi2Error);
    let msgs = f.cap.take();
    assert_eq!(msgs.len(), 1, "{msgs:?}");
    assert_eq!(msgs[0].status, fmi2Error);
}

#[test]
fn fmi2_model_warnings_can_be_switched_off_but_keep_the_status() {
    let f = Fmu::new(&COUNTER_INFO);
    let cats = [c"logStatusWarning".as_ptr()];
    assert_eq!(
        unsafe { fmi2SetDebugLogging(f.c, fmi2False, 1, cats.as_ptr()) },
        fmi2OK
    );
    assert_eq!(f.set_real(VR_GAIN, 300.0), fmi2OK);
    assert_eq!(f.setup(0.0, None), fmi2OK);
    assert_eq!(f.enter(), fmi2OK);
    assert_eq!(f.exit(), fmi2Warning);
    assert!(f.cap.take().is_empty(), "logStatusWarning is off");
}
