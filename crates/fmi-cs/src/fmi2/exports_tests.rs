//! Tests of what only the FMI 2.0 face has (fmi2SetupExperiment, the
//! status queries, fmi2Instantiate's arguments, the printf-style logger),
//! called directly from Rust with the test models of `test_support`. What
//! both faces share is tested through both in `crate::faces_tests`.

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
fn fmi2_arrays_and_strings() {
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

// ----- FMU state --------------------------------------------------------------

fn run(f: &Fmu, from: usize, to: usize, h: f64) {
    for k in from..to {
        assert_eq!(f.step(k as f64 * h, h), fmi2OK, "{:?}", f.cap.take());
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
fn fmi2_state_functions_check_their_pointers() {
    let f = Fmu::new(&COUNTER_INFO);
    f.initialize();
    run(&f, 0, 3, 0.1);
    let o = Fmu::new(&OTHER_INFO);
    o.initialize();
    unsafe {
        let mut s: fmi2FMUstate = ptr::null_mut();
        assert_eq!(fmi2GetFMUstate(f.c, &mut s), fmi2OK);
        let good = serialize(&f, s);
        // Too small a buffer is refused.
        let mut small = vec![0u8; good.len() - 1];
        assert_eq!(
            fmi2SerializeFMUstate(f.c, s, small.as_mut_ptr() as *mut fmi2Byte, small.len()),
            fmi2Error
        );
        assert!(f.last().contains("too small"));
        assert_eq!(f.reset(), fmi2OK);
        // A foreign non-NULL *FMUstate is not overwritten.
        let mut os: fmi2FMUstate = ptr::null_mut();
        assert_eq!(fmi2GetFMUstate(o.c, &mut os), fmi2OK);
        assert_eq!(fmi2GetFMUstate(f.c, &mut os), fmi2Error);
        assert_eq!(f.reset(), fmi2OK);
        assert_eq!(fmi2FreeFMUstate(o.c, &mut os), fmi2OK);
        assert_eq!(fmi2GetFMUstate(f.c, ptr::null_mut()), fmi2Error);
        assert_eq!(f.reset(), fmi2OK);
        assert_eq!(fmi2FreeFMUstate(f.c, ptr::null_mut()), fmi2OK);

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
