//! The runtime through both ABI faces: every test here runs once through
//! the FMI 2.0 exports and once through the FMI 3.0 exports, with the
//! test models of `test_support`, so what the faces share is held to the
//! same behaviour in both. What only one face has (fmi2SetupExperiment,
//! the status queries, fmi3DoStep's flags, instantiation arguments) is
//! tested beside that face's exports.

use std::ptr;

use crate::model::VarType;
use crate::state_machine::FmiState;
use crate::status::Status::{self, Discard, Error, Fatal, Warning, OK};
use crate::test_support::*;

fn each_face(test: impl Fn(TestFace)) {
    for face in FACES {
        test(face);
    }
}

fn counter(face: TestFace) -> Fmu {
    Fmu::on(face, &COUNTER_INFO, false)
}

fn run(f: &Fmu, from: usize, to: usize, h: f64) {
    for k in from..to {
        assert_eq!(f.step(k as f64 * h, h), OK, "{:?}", f.cap.take());
    }
}

/// The face's message for an illegal call of `op` in `state`.
fn illegal(f: &Fmu, op: &str, state: FmiState) -> String {
    format!(
        "{}: illegal call sequence in state {}",
        f.func(op),
        f.face.state_name(state)
    )
}

fn assert_logged(f: &Fmu, needle: &str) {
    assert!(
        f.last().contains(needle),
        "{:?}: expected {needle:?} in {:?}",
        f.face,
        f.last()
    );
}

#[test]
fn the_whole_legal_sequence() {
    each_face(|face| {
        let f = counter(face);
        assert_eq!(f.state(), FmiState::Instantiated);
        assert_eq!(f.set_real(VR_GAIN, 3.0), OK, "parameters when instantiated");
        assert_eq!(f.setup(0.0, Some(1.0)), OK);
        assert_eq!(f.enter(), OK);
        assert_eq!(f.set_integer(VR_N_MAX, 1000), OK);
        assert_eq!(f.set_boolean(VR_ENABLED, true), OK);
        assert_eq!(f.set_real(VR_U, 1.0), OK);
        assert_eq!(
            f.get_real(VR_Y),
            (OK, 0.0),
            "outputs in initialization mode"
        );
        assert_eq!(f.exit(), OK);
        assert_eq!(f.state(), FmiState::StepComplete);
        let h = 0.01;
        for k in 0..100 {
            assert_eq!(f.step(k as f64 * h, h), OK, "step {k}: {:?}", f.cap.take());
            if k == 49 {
                assert_eq!(f.set_real(VR_GAIN, 1.0), OK, "tunable between steps");
                assert_eq!(f.set_boolean(VR_HOLD, false), OK, "input between steps");
            }
        }
        let (s, y) = f.get_real(VR_Y);
        assert_eq!(s, OK);
        assert!(
            (y - (50.0 * 3.0 * h + 50.0 * h)).abs() < 1e-12,
            "{face:?}: y = {y}"
        );
        assert_eq!(f.get_integer(VR_COUNT), (OK, 100));
        assert_eq!(f.get_boolean(VR_ENABLED), (OK, 1));
        assert_eq!(f.step(1.0, h), Error, "past the stop time");
        assert_eq!(f.reset(), OK);
        f.initialize();
        assert_eq!(f.terminate(), OK);
        assert_eq!(f.state(), FmiState::Terminated);
        assert_eq!(
            f.get_real(VR_Y).0,
            OK,
            "values are readable after terminate"
        );
    });
}

#[test]
fn illegal_calls_name_the_function_and_the_state() {
    each_face(|face| {
        let f = counter(face);
        assert_eq!(f.step(0.0, 0.1), Error);
        assert_logged(&f, &illegal(&f, "DoStep", FmiState::Instantiated));
        assert_eq!(f.state(), FmiState::Error);
        assert_eq!(f.step(0.0, 0.1), Error);
        assert_logged(&f, "in state Error");
        assert_eq!(f.reset(), OK);
        assert_eq!(f.get_real(VR_Y).0, Error);
        assert_logged(&f, &illegal(&f, "GetReal", FmiState::Instantiated));
        assert_eq!(f.reset(), OK);
        assert_eq!(f.exit(), Error);
        assert_logged(
            &f,
            &illegal(&f, "ExitInitializationMode", FmiState::Instantiated),
        );
        assert_eq!(f.reset(), OK);
        assert_eq!(f.terminate(), Error);

        let f = counter(face);
        f.initialize();
        assert_eq!(f.enter(), Error);
        assert_logged(
            &f,
            &illegal(&f, "EnterInitializationMode", FmiState::StepComplete),
        );
        assert_eq!(f.reset(), OK);
        f.initialize();
        assert_eq!(f.terminate(), OK);
        assert_eq!(f.set_real(VR_U, 1.0), Error);
        assert_logged(&f, &illegal(&f, "SetReal", FmiState::Terminated));
        assert_eq!(f.reset(), OK);
        f.initialize();
        assert_eq!(f.terminate(), OK);
        assert_eq!(f.step(0.0, 0.1), Error);
        assert_logged(&f, &illegal(&f, "DoStep", FmiState::Terminated));

        // Messages go to the logger with the error category.
        let m = f
            .cap
            .take()
            .into_iter()
            .find(|m| m.status == Error)
            .unwrap();
        assert_eq!(m.category, "logStatusError");
        if face == TestFace::Fmi2 {
            assert_eq!(m.instance, "inst");
        }
    });
}

#[test]
fn references_types_and_causalities_are_checked_by_name() {
    each_face(|face| {
        let type_name = face.face().type_name;
        let (real, int, boolean) = (
            type_name(VarType::Real),
            type_name(VarType::Integer),
            type_name(VarType::Boolean),
        );
        let f = counter(face);
        f.initialize();
        let check = |status: Status, needle: String| {
            assert_eq!(status, Error, "{needle}");
            assert_logged(&f, &needle);
            assert_eq!(f.reset(), OK);
            f.initialize();
        };
        check(
            f.get_real(99).0,
            format!("{}: unknown value reference 99", f.func("GetReal")),
        );
        check(
            f.set_real(99, 1.0),
            format!("{}: unknown value reference 99", f.func("SetReal")),
        );
        check(
            f.get_real(VR_N_MAX).0,
            format!("variable \"n_max\" (vr=3) is {int}, not {real}"),
        );
        check(
            f.get_integer(VR_Y).0,
            format!("variable \"y\" (vr=2) is {real}, not {int}"),
        );
        check(
            f.set_boolean(VR_GAIN, true),
            format!("variable \"gain\" (vr=0) is {real}, not {boolean}"),
        );
        let step = face.state_name(FmiState::StepComplete);
        check(
            f.set_real(VR_Y, 1.0),
            format!("cannot set \"y\" (vr=2) in state {step}: it is an output"),
        );
        check(
            f.set_integer(VR_N_MAX, 5),
            format!("cannot set \"n_max\" (vr=3) in state {step}: it is a fixed parameter"),
        );
        check(
            f.set_real(VR_GAIN, -1.0),
            format!("{}: gain must be >= 0, got -1", f.func("SetReal")),
        );
        // Outputs cannot be set before initialization either.
        let g = counter(face);
        assert_eq!(g.set_integer(VR_COUNT, 1), Error);
        assert_logged(&g, "\"count\"");
    });
}

#[test]
fn initialization_errors_from_the_model_and_reset() {
    each_face(|face| {
        let f = counter(face);
        assert_eq!(f.enter(), OK);
        assert_eq!(f.set_integer(VR_N_MAX, -1), OK);
        assert_eq!(f.exit(), Error);
        assert_logged(
            &f,
            &format!(
                "{}: n_max must be >= 0, got -1",
                f.func("ExitInitializationMode")
            ),
        );
        assert_eq!(f.state(), FmiState::Error);
        assert_eq!(f.reset(), OK);
        assert_eq!(f.enter(), OK);
        assert_eq!(
            f.get_integer(VR_N_MAX),
            (OK, 100),
            "reset restored the start value"
        );

        let f = counter(face);
        assert_eq!(f.setup(0.0, Some(1.0)), OK);
        assert_eq!(f.enter(), OK);
        assert_eq!(f.set_real(VR_GAIN, 7.0), OK);
        assert_eq!(f.set_real(VR_U, 1.0), OK);
        assert_eq!(f.exit(), OK);
        assert_eq!(f.step(0.0, 0.5), OK);
        assert_eq!(f.reset(), OK);
        assert_eq!(f.state(), FmiState::Instantiated);
        assert_eq!(f.setup(0.0, None), OK);
        assert_eq!(f.enter(), OK);
        assert_eq!(f.get_real(VR_GAIN), (OK, 2.0));
        assert_eq!(f.get_real(VR_U), (OK, 0.0));
        assert_eq!(f.exit(), OK);
        // Time and stop time were cleared too.
        assert_eq!(f.step(0.0, 5.0), OK);
        assert_eq!(f.get_integer(VR_COUNT), (OK, 1));
    });
}

#[test]
fn do_step_checks_the_communication_points() {
    each_face(|face| {
        let f = counter(face);
        let again = |f: &Fmu| {
            assert_eq!(f.reset(), OK);
            assert_eq!(f.setup(0.0, Some(1.0)), OK);
            assert_eq!(f.enter(), OK);
            assert_eq!(f.exit(), OK);
        };
        again(&f);
        for h in [0.0, -0.1, f64::NAN, f64::INFINITY] {
            assert_eq!(f.step(0.0, h), Error, "h = {h}");
            assert_logged(&f, "communicationStepSize must be > 0 and finite");
            again(&f);
        }
        assert_eq!(f.step(f64::NAN, 0.1), Error);
        again(&f);
        assert_eq!(f.step(0.0, 0.1), OK);
        assert_eq!(f.step(0.2, 0.1), Error);
        assert_logged(&f, "does not match the FMU's time 0.1");
        again(&f);
        // Tiny steps: a relative check, no absolute 1e-5 that would hide a gap.
        assert_eq!(f.step(0.0, 1e-9), OK);
        assert_eq!(f.step(1e-9, 1e-9), OK);
        assert_eq!(f.step(3e-9, 1e-9), Error);
        again(&f);
        // Rounding-level differences are accepted: t_k = k h against t + h.
        let h = 0.1;
        let mut last = f64::NAN;
        for k in 0..10 {
            let (s, _, t) = f.step_flags(k as f64 * h, h);
            assert_eq!(s, OK, "k = {k}");
            last = t;
        }
        assert!((last - 1.0).abs() < 1e-12);
        assert_eq!(f.step(last, h), Error, "past the stop time");
        assert_logged(&f, "stop time 1.0");
        assert_eq!(f.reset(), OK);
        f.initialize();
        assert_eq!(f.step(0.0, 1e6), OK, "no stop time, no limit");
    });
}

#[test]
fn a_discarded_step_terminates_with_its_time() {
    each_face(|face| {
        let f = counter(face);
        assert_eq!(f.enter(), OK);
        assert_eq!(f.set_integer(VR_N_MAX, 3), OK);
        assert_eq!(f.exit(), OK);
        let h = 0.5;
        for k in 0..3 {
            assert_eq!(f.step(k as f64 * h, h), OK);
        }
        let (s, terminated, last) = f.step_flags(1.5, h);
        assert_eq!(s, Discard);
        assert!(terminated);
        assert_eq!(last, 1.5);
        assert_eq!(f.state(), FmiState::StepFailed);
        let m = f.cap.take().pop().unwrap();
        assert_eq!(m.status, Discard);
        assert_eq!(m.category, "logStatusDiscard");
        if face == TestFace::Fmi2 {
            // FMI 2.0's logger is printf-like: '%' is escaped; FMI 3.0's is plain text.
            assert!(m.text.contains("(100%% done)"), "{}", m.text);
        } else {
            assert!(m.text.contains("(100% done)"), "{}", m.text);
        }
        assert_eq!(f.get_integer(VR_COUNT), (OK, 3), "values stay readable");
        assert_eq!(f.step(1.5, h), Error, "no further step after a discard");
        assert_logged(&f, &illegal(&f, "DoStep", FmiState::StepFailed));

        // From a discarded step, terminate is legal.
        let g = counter(face);
        assert_eq!(g.enter(), OK);
        assert_eq!(g.set_integer(VR_N_MAX, 0), OK);
        assert_eq!(g.exit(), OK);
        assert_eq!(g.step(0.0, 0.1), Discard);
        assert_eq!(g.terminate(), OK);
        // Discard messages can be switched off by category; the status stays.
        let g = counter(face);
        assert_eq!(g.set_debug_logging(false, &[c"logStatusDiscard"]), OK);
        assert_eq!(g.enter(), OK);
        assert_eq!(g.set_integer(VR_N_MAX, 0), OK);
        assert_eq!(g.exit(), OK);
        assert_eq!(g.step(0.0, 0.1), Discard);
        assert!(g.cap.take().is_empty());
    });
}

#[test]
fn a_model_error_is_an_error_state_and_a_panic_is_fatal() {
    each_face(|face| {
        let f = counter(face);
        f.initialize();
        assert_eq!(f.set_real(VR_U, f64::NAN), OK);
        assert_eq!(f.step(0.0, 0.1), Error);
        assert_logged(&f, &format!("{}: u is NaN", f.func("DoStep")));
        assert_eq!(f.state(), FmiState::Error);

        let f = counter(face);
        f.initialize();
        assert_eq!(f.set_real(VR_U, U_PANIC), OK);
        assert_eq!(f.step(0.0, 0.1), Fatal);
        let m = f.cap.take().pop().unwrap();
        assert_eq!(m.status, Fatal);
        let want = format!(
            "{}: internal error (Rust panic: Counter: the input is 666)",
            f.func("DoStep")
        );
        assert!(m.text.contains(&want), "{}", m.text);
        assert_eq!(f.state(), FmiState::Fatal);
        // Only FreeInstance is left.
        assert_eq!(f.get_real(VR_Y).0, Fatal);
        assert_eq!(f.reset(), Fatal);
        let mut s = ptr::null_mut();
        assert_eq!(f.get_state(&mut s), Fatal);
        assert!(s.is_null());
        assert_logged(&f, &format!("only {} is allowed", f.func("FreeInstance")));
    });
}

#[test]
fn instances_are_independent() {
    each_face(|face| {
        let a = counter(face);
        let b = counter(face);
        a.initialize();
        assert_eq!(a.set_real(VR_U, 1.0), OK);
        assert_eq!(a.step(0.0, 1.0), OK);
        assert_eq!(b.get_real(VR_Y).0, Error, "b is still instantiated");
        assert_eq!(a.get_real(VR_Y), (OK, 2.0));
        assert!(!b.cap.take().is_empty());
        assert!(a.cap.take().is_empty(), "b's messages went to b's logger");
    });
}

#[test]
fn an_instance_of_one_face_is_foreign_to_the_other() {
    let f2 = counter(TestFace::Fmi2);
    let f3 = counter(TestFace::Fmi3);
    unsafe {
        assert_eq!(crate::fmi3::exports::fmi3Reset(f2.c), Error);
        assert_eq!(crate::fmi2::exports::fmi2Reset(f3.c), Error);
    }
    assert!(f2.cap.take().is_empty() && f3.cap.take().is_empty());
    assert_eq!(f2.state(), FmiState::Instantiated);
    assert_eq!(f3.state(), FmiState::Instantiated);
}

#[test]
fn fmu_states_round_trip_overwrite_and_recover() {
    each_face(|face| {
        let f = counter(face);
        f.initialize();
        assert_eq!(f.set_real(VR_U, 1.0), OK);
        let h = 0.1;
        run(&f, 0, 5, h);
        let mut s = ptr::null_mut();
        assert_eq!(f.get_state(&mut s), OK);
        assert!(!s.is_null());
        let y5 = f.get_real(VR_Y).1;
        run(&f, 5, 10, h);
        assert_eq!(f.set_real(VR_GAIN, 9.0), OK);
        assert_ne!(f.get_real(VR_Y).1, y5);
        assert_eq!(f.set_state(s), OK);
        assert_eq!(f.get_real(VR_Y).1, y5);
        assert_eq!(f.get_real(VR_GAIN).1, 2.0);
        assert_eq!(f.get_integer(VR_COUNT).1, 5);
        // Time was restored: the next step starts at 0.5 again.
        run(&f, 5, 6, h);
        // Overwrite in place: same pointer, new content.
        let before = s;
        assert_eq!(f.get_state(&mut s), OK);
        assert_eq!(s, before);
        run(&f, 6, 8, h);
        assert_eq!(f.set_state(s), OK);
        assert_eq!(f.get_integer(VR_COUNT).1, 6);
        // Recovery after an error: restore a state taken in Step Mode.
        assert_eq!(f.step(123.0, h), Error);
        assert_eq!(f.state(), FmiState::Error);
        assert_eq!(f.set_state(s), OK);
        assert_eq!(f.state(), FmiState::StepComplete);
        run(&f, 6, 7, h);
        assert_eq!(f.free_state(&mut s), OK);
        assert!(s.is_null());
        assert_eq!(f.free_state(&mut s), OK, "*FMUstate == NULL is accepted");
        assert_eq!(f.set_state(ptr::null_mut()), Error);
        assert_logged(
            &f,
            &format!(
                "{}: {} is NULL",
                f.func("SetFMUstate"),
                face.face().fmu_state_arg
            ),
        );
    });
}

#[test]
fn fmu_states_move_between_instances_of_one_model_only() {
    each_face(|face| {
        let f = counter(face);
        let mut s = ptr::null_mut();
        assert_eq!(f.set_real(VR_GAIN, 4.0), OK);
        assert_eq!(f.get_state(&mut s), OK, "taken in Instantiated");
        f.initialize();
        let g = counter(face);
        assert_eq!(g.set_state(s), OK, "set into another instance");
        assert_eq!(g.state(), FmiState::Instantiated);
        assert_eq!(g.enter(), OK);
        assert_eq!(g.get_real(VR_GAIN).1, 4.0);
        // Refused by an instance of another model, and never freed by it.
        let o = Fmu::on(face, &OTHER_INFO, false);
        assert_eq!(o.set_state(s), Error);
        assert_logged(
            &o,
            &format!("belongs to the FMU with {}", face.face().id_name),
        );
        assert_eq!(o.reset(), OK);
        assert_eq!(o.free_state(&mut s), Error);
        assert!(!s.is_null());
        assert_eq!(o.reset(), OK);
        // Not an FMU state at all.
        let mut junk = [0u64; 32];
        assert_eq!(f.set_state(junk.as_mut_ptr() as *mut _), Error);
        assert_logged(&f, "not created by this FMU");
        assert_eq!(f.reset(), OK);
        assert_eq!(f.free_state(&mut s), OK);
    });
}

#[test]
fn a_serialized_state_continues_in_a_fresh_instance_bit_for_bit() {
    each_face(|face| {
        let h = 0.1;
        let bytes = {
            let f = counter(face);
            f.initialize();
            assert_eq!(f.set_real(VR_U, 1.5), OK);
            run(&f, 0, 7, h);
            let mut s = ptr::null_mut();
            assert_eq!(f.get_state(&mut s), OK);
            let bytes = f.serialize(s).unwrap();
            assert_eq!(f.free_state(&mut s), OK);
            bytes
            // f is gone: as if in another process.
        };
        let r = counter(face);
        r.initialize();
        assert_eq!(r.set_real(VR_U, 1.5), OK);
        run(&r, 0, 10, h);

        let g = counter(face);
        let mut s = ptr::null_mut();
        assert_eq!(g.deserialize(&bytes, &mut s), OK);
        assert_eq!(g.set_state(s), OK);
        assert_eq!(g.state(), FmiState::StepComplete);
        run(&g, 7, 10, h);
        assert_eq!(g.get_real(VR_Y).1.to_bits(), r.get_real(VR_Y).1.to_bits());
        assert_eq!(g.get_integer(VR_COUNT), (OK, 10));
        // Deserializing again into the existing state overwrites it, and
        // serializing it gives the same bytes.
        let before = s;
        assert_eq!(g.deserialize(&bytes, &mut s), OK);
        assert_eq!(s, before);
        assert_eq!(g.serialize(s).unwrap(), bytes);
        assert_eq!(g.free_state(&mut s), OK);
    });
}

#[test]
fn bad_serialized_bytes_are_refused_by_what_is_wrong() {
    each_face(|face| {
        let f = counter(face);
        f.initialize();
        run(&f, 0, 3, 0.1);
        let mut s = ptr::null_mut();
        assert_eq!(f.get_state(&mut s), OK);
        let good = f.serialize(s).unwrap();
        assert_eq!(f.free_state(&mut s), OK);
        let o = Fmu::on(face, &OTHER_INFO, false);
        o.initialize();
        let mut os = ptr::null_mut();
        assert_eq!(o.get_state(&mut os), OK);
        let foreign = o.serialize(os).unwrap();
        assert_eq!(o.free_state(&mut os), OK);

        let try_bytes = |b: &[u8], needle: &str| {
            let g = counter(face);
            let mut out = ptr::null_mut();
            assert_eq!(g.deserialize(b, &mut out), Error, "{needle}");
            assert!(out.is_null());
            assert_logged(&g, needle);
        };
        try_bytes(&good[..good.len() / 2], "truncated");
        try_bytes(&good[..good.len() - 1], "truncated");
        try_bytes(&[], "magic");
        let mut corrupt = good.clone();
        let i = corrupt.len() - 20;
        corrupt[i] ^= 0x40;
        try_bytes(&corrupt, "checksum");
        try_bytes(
            &foreign,
            &format!("belongs to the FMU with {}", face.face().id_name),
        );
        let mut v9 = good.clone();
        v9[8..12].copy_from_slice(&9u32.to_le_bytes());
        try_bytes(&v9, "version 9");
    });
}

#[test]
fn the_success_paths_do_not_allocate() {
    each_face(|face| {
        let f = counter(face);
        f.initialize();
        let h = 1e-3;
        let allocations = count_allocations(|| {
            for k in 0..50 {
                assert_eq!(f.set_real(VR_U, 1.0), OK);
                assert_eq!(f.set_real(VR_GAIN, 3.0), OK);
                assert_eq!(f.step(k as f64 * h, h), OK);
                assert_eq!(f.get_real(VR_Y).0, OK);
                assert_eq!(f.get_integer(VR_COUNT).0, OK);
                assert_eq!(f.get_boolean(VR_HOLD).0, OK);
            }
        });
        assert_eq!(allocations, 0, "{face:?}");
    });
}

#[test]
fn model_warnings_are_logged_after_initialization_and_tuning() {
    each_face(|face| {
        let f = counter(face);
        assert_eq!(f.setup(0.0, None), OK);
        assert_eq!(f.enter(), OK);
        assert_eq!(f.set_real(VR_GAIN, 250.0), OK, "the model warns once built");
        f.cap.take();
        assert_eq!(f.exit(), Warning);
        assert_eq!(
            f.state(),
            FmiState::StepComplete,
            "a warning is not an error"
        );
        let msgs = f.cap.take();
        assert_eq!(msgs.len(), 1, "{msgs:?}");
        assert_eq!(msgs[0].status, Warning);
        assert_eq!(msgs[0].category, "logStatusWarning");
        assert!(msgs[0]
            .text
            .starts_with(&format!("{}: ", f.func("ExitInitializationMode"))));
        assert!(msgs[0].text.contains("gain = 250 is above 100"));
        // Drained: the next calls are quiet, and the model still steps.
        assert_eq!(f.step(0.0, 0.1), OK);
        assert!(f.cap.take().is_empty());
        // A tunable parameter whose new value the model warns about.
        assert_eq!(f.set_real(VR_GAIN, 150.0), Warning);
        let msgs = f.cap.take();
        assert_eq!(msgs.len(), 1, "{msgs:?}");
        assert_eq!(
            msgs[0].text,
            format!("{}: gain = 150 is above 100", f.func("SetReal"))
        );
        assert_eq!(f.get_real(VR_GAIN), (OK, 150.0), "the value was set");
        // A quiet value: OK and nothing logged.
        assert_eq!(f.set_real(VR_GAIN, 50.0), OK);
        assert!(f.cap.take().is_empty());
    });
}
