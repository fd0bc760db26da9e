//! A fuzz driver: interprets bytes as a sequence of FMI 2.0 calls with
//! arbitrary arguments against up to four instances of both models, and
//! checks after every call that
//! * nothing returns fmi2Fatal or logs a fatal message (a fatal status
//!   means a Rust panic was caught: a bug);
//! * every fmi2Error and fmi2Discard was explained to the logger, and every
//!   logged message is a safe printf format (no lone '%');
//! * a call the standard forbids in the current state returns fmi2Error
//!   naming the function ("illegal call sequence");
//! * the instance ends up in the state the standard's state machine
//!   predicts (the state is read from the instance itself);
//! * fmi2Instantiate with valid arguments succeeds and with invalid ones
//!   returns NULL.
//!
//! Shared by fuzz/fuzz_targets/fmi_calls.rs (cargo fuzz, coverage-guided)
//! and tests/fmi_fuzz.rs (a bounded random run inside `cargo test`). It calls
//! the rlib's exports directly. A failed check panics.
#![allow(
    dead_code,
    clippy::missing_safety_doc,
    clippy::manual_is_multiple_of,
    clippy::manual_range_patterns
)]

use std::ffi::{CStr, CString};
use std::os::raw::{c_char, c_void};
use std::ptr::{null, null_mut};
use std::sync::Mutex;

use eha_fmu::fmi::fmi2::exports::*;
use eha_fmu::fmi::fmi2::types::*;
use eha_fmu::fmi::instance::Instance;
use eha_fmu::fmi::model::{Causality, ModelInfo, VarType, Variable};
use eha_fmu::fmi::state_machine::FmiState;
use eha_fmu::fmi2Instantiate;

// ----- input ---------------------------------------------------------------------

struct Input<'a> {
    data: &'a [u8],
    pos: usize,
}

impl Input<'_> {
    fn done(&self) -> bool {
        self.pos >= self.data.len()
    }
    fn u8(&mut self) -> u8 {
        let b = self.data.get(self.pos).copied().unwrap_or(0);
        self.pos += 1;
        b
    }
    fn u32(&mut self) -> u32 {
        u32::from_le_bytes([self.u8(), self.u8(), self.u8(), self.u8()])
    }
    fn u64(&mut self) -> u64 {
        (self.u32() as u64) << 32 | self.u32() as u64
    }
    fn pick<T: Copy>(&mut self, xs: &[T]) -> T {
        xs[self.u8() as usize % xs.len()]
    }
    fn below(&mut self, n: usize) -> usize {
        self.u8() as usize % n.max(1)
    }
    fn bool(&mut self) -> bool {
        self.u8() & 1 == 1
    }
}

const REALS: [f64; 22] = [
    0.0,
    -0.0,
    1.0,
    -1.0,
    1e-3,
    0.5,
    2.0,
    10.0,
    0.01,
    1e4,
    1e-300,
    1e300,
    -1e300,
    f64::NAN,
    f64::INFINITY,
    f64::NEG_INFINITY,
    f64::MIN_POSITIVE,
    5e-324,
    f64::MAX,
    0.999,
    1e-6,
    3.0,
];

const INTS: [i32; 14] = [0, 1, 2, 3, 4, 5, 6, 7, 8, 9, -1, i32::MIN, i32::MAX, 1000];

const STEPS: [f64; 12] = [
    1e-3,
    1e-3,
    1e-3,
    0.5e-3,
    2.5e-3,
    2e-3,
    0.1,
    1e-12,
    0.0,
    -1e-3,
    f64::NAN,
    1e300,
];

// ----- logger ------------------------------------------------------------------------

#[derive(Default)]
struct Log {
    messages: Mutex<Vec<(fmi2Status, String, String)>>,
}

unsafe extern "C" fn collect(
    env: fmi2ComponentEnvironment,
    _instance: fmi2String,
    status: fmi2Status,
    category: fmi2String,
    message: fmi2String,
) {
    let log = &*(env as *const Log);
    let text = if message.is_null() {
        String::new()
    } else {
        CStr::from_ptr(message).to_string_lossy().into_owned()
    };
    let cat = if category.is_null() {
        String::new()
    } else {
        CStr::from_ptr(category).to_string_lossy().into_owned()
    };
    // A printf format without arguments: every '%' must be "%%".
    let raw = text.as_bytes();
    let mut i = 0;
    while i < raw.len() {
        if raw[i] == b'%' {
            assert!(
                raw.get(i + 1) == Some(&b'%'),
                "unescaped '%' in a log message: {text}"
            );
            i += 1;
        }
        i += 1;
    }
    if let Ok(mut m) = log.messages.lock() {
        m.push((status, cat, text));
    }
}

type PlainLogger =
    unsafe extern "C" fn(fmi2ComponentEnvironment, fmi2String, fmi2Status, fmi2String, fmi2String);

fn callbacks(log: &Log) -> fmi2CallbackFunctions {
    let f: PlainLogger = collect;
    fmi2CallbackFunctions {
        // SAFETY: the FMU never passes variadic arguments (see logging.rs);
        // on x86-64 SysV a non-variadic callee reads the same registers.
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

// ----- the standard's table (as in tests/fmi_robustness.rs) ----------------------

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum F {
    SetDebugLogging,
    SetupExperiment,
    Enter,
    Exit,
    Terminate,
    Reset,
    Get,
    Set,
    FmuState,
    GetDirectionalDerivative,
    SetRealInputDerivatives,
    GetRealOutputDerivatives,
    DoStep,
    CancelStep,
    Status,
}

fn allowed(f: F, s: FmiState) -> bool {
    use FmiState::*;
    match f {
        F::SetDebugLogging | F::Reset | F::FmuState => true,
        F::SetupExperiment | F::Enter => s == Instantiated,
        F::Exit => s == InitializationMode,
        // Terminate after Error: accepted on purpose (FMI-CHECKLIST).
        F::Terminate => matches!(s, StepComplete | StepFailed | Error),
        F::Get | F::GetDirectionalDerivative => s != Instantiated,
        F::Set | F::SetRealInputDerivatives => {
            matches!(s, Instantiated | InitializationMode | StepComplete)
        }
        F::GetRealOutputDerivatives => matches!(s, StepComplete | StepFailed | Terminated | Error),
        F::DoStep => s == StepComplete,
        F::CancelStep => false,
        F::Status => matches!(s, StepComplete | StepFailed | Terminated),
    }
}

// ----- instances -------------------------------------------------------------------

fn models() -> [&'static ModelInfo; 2] {
    [
        &eha_fmu::fmus::controller::INFO,
        &eha_fmu::fmus::plant::INFO,
    ]
}

struct Inst {
    c: fmi2Component,
    model: usize,
    log: Box<Log>,
    discard_logged: bool,
}

impl Inst {
    fn info(&self) -> &'static ModelInfo {
        models()[self.model]
    }
    fn vars(&self) -> &'static [Variable] {
        (self.info().variables)()
    }
    /// The instance's own FMI state and time (this is the rlib's own type).
    fn peek(&self) -> (FmiState, f64) {
        // SAFETY: `c` is a live instance created by fmi2Instantiate.
        let i = unsafe { &*(self.c as *const Instance) };
        (i.fields.state, i.fields.time)
    }
    fn real(&self, name: &str) -> Option<f64> {
        let v = self.vars().iter().find(|v| v.name == name)?;
        let mut x = 0.0;
        let s = unsafe { fmi2GetReal(self.c, &v.vr, 1, &mut x) };
        (s == fmi2OK).then_some(x)
    }
    fn int(&self, name: &str) -> Option<i32> {
        let v = self.vars().iter().find(|v| v.name == name)?;
        let mut x = 0;
        let s = unsafe { fmi2GetInteger(self.c, &v.vr, 1, &mut x) };
        (s == fmi2OK).then_some(x)
    }
}

struct State {
    p: fmi2FMUstate,
    model: usize,
}

#[derive(Default, Debug, Clone, Copy)]
pub struct Stats {
    pub calls: u64,
    pub errors: u64,
    pub discards: u64,
    pub steps_ok: u64,
    pub instances: u64,
    /// fmi2DeSerializeFMUstate of coherently edited bytes (checksum fixed):
    /// accepted as a valid state / refused with fmi2Error.
    pub edited_accepted: u64,
    pub edited_refused: u64,
}

struct Driver {
    inst: [Option<Inst>; 4],
    states: [Option<State>; 4],
    buffers: [Vec<u8>; 2],
    stats: Stats,
    junk: Box<[u64; 32]>,
}

impl Driver {
    fn check_call(&mut self, slot: usize, f: F, before: FmiState, r: fmi2Status, what: &str) {
        self.stats.calls += 1;
        let Some(inst) = &self.inst[slot] else { return };
        let msgs = std::mem::take(&mut *inst.log.messages.lock().unwrap());
        let ctx = || format!("{what} in {before:?} -> {r:?}: {msgs:?}");
        assert_ne!(r, fmi2Fatal, "{}", ctx());
        assert!(msgs.iter().all(|m| m.0 != fmi2Fatal), "{}", ctx());
        match r {
            fmi2Error => {
                self.stats.errors += 1;
                assert!(
                    msgs.iter().any(|m| m.0 == fmi2Error),
                    "unexplained fmi2Error: {}",
                    ctx()
                );
            }
            fmi2Discard => {
                self.stats.discards += 1;
                if inst.discard_logged {
                    assert!(
                        msgs.iter().any(|m| m.0 == fmi2Discard),
                        "unexplained fmi2Discard: {}",
                        ctx()
                    );
                }
            }
            _ => {}
        }
        if !allowed(f, before) {
            assert_eq!(r, fmi2Error, "forbidden call accepted: {}", ctx());
            assert!(
                msgs.iter().any(|m| m.2.contains("illegal call sequence")),
                "forbidden call without 'illegal call sequence': {}",
                ctx()
            );
        }
        // The state machine.
        let (after, _) = inst.peek();
        let expected = if r == fmi2Error {
            Some(FmiState::Error)
        } else {
            match (f, r) {
                (F::Enter, _) => Some(FmiState::InitializationMode),
                (F::Exit, _) => Some(FmiState::StepComplete),
                (F::DoStep, fmi2OK) => Some(FmiState::StepComplete),
                (F::DoStep, fmi2Discard) => Some(FmiState::StepFailed),
                (F::Terminate, _) => Some(FmiState::Terminated),
                (F::Reset, _) => Some(FmiState::Instantiated),
                // fmi2SetFMUstate restores the state the copy was taken in.
                (F::FmuState, _) => None,
                _ => Some(before),
            }
        };
        if let Some(e) = expected {
            assert_eq!(after, e, "state machine: {}", ctx());
        }
        assert!(
            !matches!(after, FmiState::Fatal | FmiState::StartAndEnd),
            "{}",
            ctx()
        );
    }

    fn any_component(&mut self, inp: &mut Input) -> (Option<usize>, fmi2Component) {
        match inp.u8() % 16 {
            0 => (None, null_mut()),
            1 => (None, self.junk.as_mut_ptr() as fmi2Component),
            _ => {
                let s = inp.below(4);
                match &self.inst[s] {
                    Some(i) => (Some(s), i.c),
                    None => (None, null_mut()),
                }
            }
        }
    }

    /// A value reference: mostly one of the model's, sometimes unknown.
    fn vr(inp: &mut Input, vars: &[Variable]) -> u32 {
        match inp.u8() % 8 {
            0 => inp.u32(),
            1 => inp.pick(&[0u32, 6, 9, 21, 99, 999, u32::MAX]),
            _ => vars[inp.below(vars.len())].vr,
        }
    }

    fn real_value(inp: &mut Input) -> f64 {
        match inp.u8() % 8 {
            0 => f64::from_bits(inp.u64()),
            _ => inp.pick(&REALS),
        }
    }

    fn op(&mut self, inp: &mut Input) {
        let op = inp.u8() % 24;
        let slot = inp.below(4);
        match op {
            0 | 1 => self.instantiate(inp, slot),
            2 => {
                if let Some(i) = self.inst[slot].take() {
                    unsafe { fmi2FreeInstance(i.c) };
                } else {
                    unsafe { fmi2FreeInstance(null_mut()) };
                }
            }
            _ => {
                let (s, c) = self.any_component(inp);
                let Some(s) = s else {
                    // NULL or foreign component: fmi2Error, nothing written.
                    let r = unsafe { fmi2DoStep(c, 0.0, 1e-3, 0) };
                    assert_eq!(r, fmi2Error);
                    let r = unsafe { fmi2Reset(c) };
                    assert_eq!(r, fmi2Error);
                    assert!(self.junk.iter().all(|&x| x == 0));
                    return;
                };
                let inst = self.inst[s].as_ref().unwrap();
                let (before, time) = inst.peek();
                let (f, r, what) = self.call(inp, s, op, before, time);
                self.check_call(s, f, before, r, what);
            }
        }
    }

    fn instantiate(&mut self, inp: &mut Input, slot: usize) {
        if let Some(i) = self.inst[slot].take() {
            unsafe { fmi2FreeInstance(i.c) };
        }
        let model = inp.below(2);
        let log = Box::<Log>::default();
        let cb = callbacks(&log);
        let guid = CString::new(eha_fmu::fmi::guid(models()[model])).unwrap();
        let other = CString::new(eha_fmu::fmi::guid(models()[1 - model])).unwrap();
        let v = inp.u8();
        let (name, name_ok): (*const c_char, bool) = match v % 16 {
            0 => (null(), false),
            1 => (c"".as_ptr(), false),
            2 => (c"100% #r1# {}".as_ptr(), true),
            _ => (c"inst".as_ptr(), true),
        };
        let (g, guid_ok): (*const c_char, bool) = match (v >> 4) % 16 {
            0 => (null(), false),
            1 => (c"{00000000-0000-0000-0000-000000000000}".as_ptr(), false),
            2 => (other.as_ptr(), true), // the other model: valid too
            _ => (guid.as_ptr(), true),
        };
        let model = if (v >> 4) % 16 == 2 { 1 - model } else { model };
        let w = inp.u8();
        let (ty, ty_ok) = match w % 8 {
            0 => (fmi2ModelExchange, false),
            1 => (fmi2Type(w as i32 - 100), false),
            _ => (fmi2CoSimulation, true),
        };
        let res: *const c_char = match (w >> 3) % 4 {
            0 => null(),
            1 => c"file:///tmp/x%20y/".as_ptr(),
            2 => c"not a uri %s".as_ptr(),
            _ => c"file:/tmp".as_ptr(),
        };
        let no_cb = (w >> 5) % 8 == 0;
        let logging = inp.bool() as fmi2Boolean;
        let c = unsafe {
            fmi2Instantiate(
                name,
                ty,
                g,
                res,
                if no_cb { null() } else { &cb },
                fmi2False,
                logging,
            )
        };
        self.stats.calls += 1;
        let valid = name_ok && guid_ok && ty_ok && !no_cb;
        assert_eq!(!c.is_null(), valid, "fmi2Instantiate validity");
        let msgs = std::mem::take(&mut *log.messages.lock().unwrap());
        assert!(msgs.iter().all(|m| m.0 != fmi2Fatal), "{msgs:?}");
        if !valid && !no_cb {
            assert!(
                msgs.iter().any(|m| m.0 == fmi2Error),
                "unexplained NULL: {msgs:?}"
            );
        }
        if !c.is_null() {
            self.stats.instances += 1;
            let inst = Inst {
                c,
                model,
                log,
                discard_logged: true,
            };
            assert_eq!(inst.peek().0, FmiState::Instantiated);
            self.inst[slot] = Some(inst);
        }
    }

    fn call(
        &mut self,
        inp: &mut Input,
        s: usize,
        op: u8,
        before: FmiState,
        time: f64,
    ) -> (F, fmi2Status, &'static str) {
        let inst = self.inst[s].as_ref().unwrap();
        let c = inst.c;
        let vars = inst.vars();
        let model = inst.model;
        unsafe {
            match op {
                3 => {
                    let t0 = inp.pick(&[0.0, 0.0, 0.0, 1.5, -2.0, 1e9, f64::NAN]);
                    let stop = inp.pick(&[8.0, 0.01, 0.0, -1.0, 1e300, f64::INFINITY]);
                    let r = fmi2SetupExperiment(
                        c,
                        inp.bool() as i32,
                        inp.pick(&REALS),
                        t0,
                        inp.bool() as i32,
                        stop,
                    );
                    (F::SetupExperiment, r, "fmi2SetupExperiment")
                }
                4 => (
                    F::Enter,
                    fmi2EnterInitializationMode(c),
                    "fmi2EnterInitializationMode",
                ),
                5 | 6 => (
                    F::Exit,
                    fmi2ExitInitializationMode(c),
                    "fmi2ExitInitializationMode",
                ),
                7 => (F::Terminate, fmi2Terminate(c), "fmi2Terminate"),
                8 => (F::Reset, fmi2Reset(c), "fmi2Reset"),
                9 | 10 | 11 => {
                    // Set 0..3 variables of one type, sometimes with NULL arrays.
                    let n = inp.below(4);
                    let vrs: Vec<u32> = (0..n).map(|_| Self::vr(inp, vars)).collect();
                    let null_vr = inp.u8() % 16 == 0;
                    let null_val = inp.u8() % 16 == 0;
                    let vp = if null_vr { null() } else { vrs.as_ptr() };
                    let ty = inp.pick(&[
                        VarType::Real,
                        VarType::Real,
                        VarType::Integer,
                        VarType::Boolean,
                    ]);
                    let r = match ty {
                        VarType::Real => {
                            let xs: Vec<f64> = (0..n).map(|_| Self::real_value(inp)).collect();
                            fmi2SetReal(c, vp, n, if null_val { null() } else { xs.as_ptr() })
                        }
                        VarType::Integer => {
                            let xs: Vec<i32> = (0..n)
                                .map(|_| {
                                    if inp.bool() {
                                        inp.pick(&INTS)
                                    } else {
                                        inp.u32() as i32
                                    }
                                })
                                .collect();
                            fmi2SetInteger(c, vp, n, if null_val { null() } else { xs.as_ptr() })
                        }
                        VarType::Boolean => {
                            let xs: Vec<i32> = (0..n).map(|_| inp.pick(&[0, 1, -1, 2])).collect();
                            fmi2SetBoolean(c, vp, n, if null_val { null() } else { xs.as_ptr() })
                        }
                    };
                    (F::Set, r, "fmi2Set*")
                }
                12 => {
                    let n = inp.below(4);
                    let vrs: Vec<u32> = (0..n).map(|_| Self::vr(inp, vars)).collect();
                    let null_vr = inp.u8() % 16 == 0;
                    let null_val = inp.u8() % 16 == 0;
                    let vp = if null_vr { null() } else { vrs.as_ptr() };
                    let r = match inp.u8() % 4 {
                        0 => {
                            let mut xs = vec![0.0; n];
                            fmi2GetReal(
                                c,
                                vp,
                                n,
                                if null_val {
                                    null_mut()
                                } else {
                                    xs.as_mut_ptr()
                                },
                            )
                        }
                        1 => {
                            let mut xs = vec![0; n];
                            fmi2GetInteger(
                                c,
                                vp,
                                n,
                                if null_val {
                                    null_mut()
                                } else {
                                    xs.as_mut_ptr()
                                },
                            )
                        }
                        2 => {
                            let mut xs = vec![0; n];
                            fmi2GetBoolean(
                                c,
                                vp,
                                n,
                                if null_val {
                                    null_mut()
                                } else {
                                    xs.as_mut_ptr()
                                },
                            )
                        }
                        _ => {
                            let mut xs = vec![null(); n];
                            fmi2GetString(
                                c,
                                vp,
                                n,
                                if null_val {
                                    null_mut()
                                } else {
                                    xs.as_mut_ptr()
                                },
                            )
                        }
                    };
                    (F::Get, r, "fmi2Get*")
                }
                13 => {
                    let n = inp.below(3);
                    let vrs: Vec<u32> = (0..n).map(|_| Self::vr(inp, vars)).collect();
                    let strs = [c"x".as_ptr(); 3];
                    let r = fmi2SetString(
                        c,
                        vrs.as_ptr(),
                        n,
                        if inp.bool() { strs.as_ptr() } else { null() },
                    );
                    (F::Set, r, "fmi2SetString")
                }
                14 | 15 | 16 => {
                    // doStep, mostly from the FMU's own time by a sane h.
                    let mut h = inp.pick(&STEPS);
                    let t = match inp.u8() % 8 {
                        0 => time + 1e-3,
                        1 => Self::real_value(inp),
                        _ => time,
                    };
                    // Keep one execution short: a valid but tiny Ts with a
                    // long step is legal work (up to 1e7 samples), not a bug.
                    if h.is_finite() && h > 0.0 && h < 1e100 && allowed(F::Get, before) {
                        let ts = inst.real("Ts").unwrap_or(1e-3);
                        let sub = if model == 1 {
                            inst.int("substeps").unwrap_or(10)
                        } else {
                            1
                        };
                        if ts.is_finite() && ts > 0.0 && h / ts * sub.max(1) as f64 > 2e4 {
                            h = 1e-3;
                        }
                    }
                    let r = fmi2DoStep(c, t, h, inp.bool() as i32);
                    if r == fmi2OK {
                        self.stats.steps_ok += 1;
                    }
                    (F::DoStep, r, "fmi2DoStep")
                }
                17 | 18 => self.fmu_state(inp, s),
                19 => {
                    let kind = fmi2StatusKind(inp.pick(&[0, 1, 2, 3, 4, -1]));
                    let null_out = inp.u8() % 8 == 0;
                    let r = match inp.u8() % 5 {
                        0 => {
                            let mut v = fmi2OK;
                            fmi2GetStatus(c, kind, if null_out { null_mut() } else { &mut v })
                        }
                        1 => {
                            let mut v = 0.0;
                            let r = fmi2GetRealStatus(
                                c,
                                kind,
                                if null_out { null_mut() } else { &mut v },
                            );
                            if r == fmi2OK {
                                assert!(v.is_finite());
                            }
                            r
                        }
                        2 => {
                            let mut v = 0;
                            fmi2GetIntegerStatus(
                                c,
                                kind,
                                if null_out { null_mut() } else { &mut v },
                            )
                        }
                        3 => {
                            let mut v = 7;
                            let r = fmi2GetBooleanStatus(
                                c,
                                kind,
                                if null_out { null_mut() } else { &mut v },
                            );
                            if r == fmi2OK {
                                assert!(v == 0 || v == 1);
                            }
                            r
                        }
                        _ => {
                            let mut v = null();
                            fmi2GetStringStatus(c, kind, if null_out { null_mut() } else { &mut v })
                        }
                    };
                    (F::Status, r, "fmi2Get*Status")
                }
                20 => {
                    let names: [*const c_char; 8] = [
                        c"logEvents".as_ptr(),
                        c"logStatusWarning".as_ptr(),
                        c"logStatusDiscard".as_ptr(),
                        c"logStatusError".as_ptr(),
                        c"logStatusFatal".as_ptr(),
                        c"logAll".as_ptr(),
                        c"nonsense %s".as_ptr(),
                        null(),
                    ];
                    let n = inp.below(4);
                    let cats: Vec<*const c_char> = (0..n).map(|_| inp.pick(&names)).collect();
                    let on = inp.bool();
                    let null_arr = n > 0 && inp.u8() % 8 == 0;
                    let r = fmi2SetDebugLogging(
                        c,
                        on as i32,
                        n,
                        if null_arr { null() } else { cats.as_ptr() },
                    );
                    if r == fmi2OK {
                        let has = cats.contains(&names[2]);
                        let inst = self.inst[s].as_mut().unwrap();
                        if n == 0 {
                            inst.discard_logged = on;
                        } else if on {
                            inst.discard_logged = has;
                        } else if has {
                            inst.discard_logged = false;
                        }
                    }
                    (F::SetDebugLogging, r, "fmi2SetDebugLogging")
                }
                21 => {
                    let vr = Self::vr(inp, vars);
                    let mut out = [0.0; 2];
                    let r = fmi2GetDirectionalDerivative(
                        c,
                        &vr,
                        1,
                        &vr,
                        1,
                        out.as_ptr(),
                        out.as_mut_ptr(),
                    );
                    assert_eq!(r, fmi2Error);
                    (
                        F::GetDirectionalDerivative,
                        r,
                        "fmi2GetDirectionalDerivative",
                    )
                }
                22 => {
                    let vr = Self::vr(inp, vars);
                    let ord = [1, 2];
                    let mut out = [0.0; 2];
                    if inp.bool() {
                        let r = fmi2SetRealInputDerivatives(c, &vr, 1, ord.as_ptr(), out.as_ptr());
                        (F::SetRealInputDerivatives, r, "fmi2SetRealInputDerivatives")
                    } else {
                        let r =
                            fmi2GetRealOutputDerivatives(c, &vr, 1, ord.as_ptr(), out.as_mut_ptr());
                        (
                            F::GetRealOutputDerivatives,
                            r,
                            "fmi2GetRealOutputDerivatives",
                        )
                    }
                }
                _ => {
                    let r = fmi2CancelStep(c);
                    assert_eq!(r, fmi2Error);
                    let _ = (before, fmi2GetVersion(), fmi2GetTypesPlatform());
                    (F::CancelStep, r, "fmi2CancelStep")
                }
            }
        }
    }

    /// The six FMU-state functions with arbitrary, but never dangling, pointers.
    unsafe fn fmu_state(&mut self, inp: &mut Input, s: usize) -> (F, fmi2Status, &'static str) {
        let c = self.inst[s].as_ref().unwrap().c;
        let model = self.inst[s].as_ref().unwrap().model;
        let k = inp.below(4);
        // A state argument: one of ours (any model), NULL, an instance or junk.
        let arg = |d: &mut Driver, inp: &mut Input| -> fmi2FMUstate {
            match inp.u8() % 10 {
                0 => null_mut(),
                1 => d.junk.as_mut_ptr() as fmi2FMUstate,
                2 => c,
                _ => d.states[k].as_ref().map_or(null_mut(), |st| st.p),
            }
        };
        match inp.u8() % 6 {
            0 => {
                // Get: into a new slot, or over an existing state.
                let reuse = inp.bool();
                let mut p = if reuse {
                    self.states[k].as_ref().map_or(null_mut(), |st| st.p)
                } else {
                    null_mut()
                };
                let null_arg = inp.u8() % 16 == 0;
                let r = fmi2GetFMUstate(c, if null_arg { null_mut() } else { &mut p });
                if r == fmi2OK && !null_arg {
                    if !reuse {
                        self.drop_state(k);
                    }
                    self.states[k] = Some(State { p, model });
                }
                (F::FmuState, r, "fmi2GetFMUstate")
            }
            1 => {
                let p = arg(self, inp);
                (F::FmuState, fmi2SetFMUstate(c, p), "fmi2SetFMUstate")
            }
            2 => {
                let r = match inp.u8() % 8 {
                    0 => fmi2FreeFMUstate(c, null_mut()),
                    1 => {
                        let mut p = self.junk.as_mut_ptr() as fmi2FMUstate;
                        fmi2FreeFMUstate(c, &mut p)
                    }
                    _ => {
                        let mut p = self.states[k].as_ref().map_or(null_mut(), |st| st.p);
                        let r = fmi2FreeFMUstate(c, &mut p);
                        if r == fmi2OK && p.is_null() {
                            self.states[k] = None;
                        }
                        r
                    }
                };
                (F::FmuState, r, "fmi2FreeFMUstate")
            }
            3 => {
                let p = arg(self, inp);
                let mut n = 0usize;
                let null_out = inp.u8() % 16 == 0;
                let r =
                    fmi2SerializedFMUstateSize(c, p, if null_out { null_mut() } else { &mut n });
                if r == fmi2OK {
                    assert!(n > 0 && n < 1 << 20);
                }
                (F::FmuState, r, "fmi2SerializedFMUstateSize")
            }
            4 => {
                let p = arg(self, inp);
                let b = inp.below(2);
                let mut n = 0usize;
                let _ = fmi2SerializedFMUstateSize(c, p, &mut n);
                let _ = std::mem::take(
                    &mut *self.inst[s].as_ref().unwrap().log.messages.lock().unwrap(),
                );
                // Sometimes a buffer too small.
                let len = match inp.u8() % 8 {
                    0 => n / 2,
                    1 => 0,
                    _ => n + inp.below(3),
                };
                let mut buf = vec![0u8; len.min(1 << 20)];
                let ptr = if inp.u8() % 16 == 0 {
                    null_mut()
                } else {
                    buf.as_mut_ptr() as *mut fmi2Byte
                };
                let r = fmi2SerializeFMUstate(c, p, ptr, buf.len());
                if r == fmi2OK {
                    self.buffers[b] = buf;
                }
                (F::FmuState, r, "fmi2SerializeFMUstate")
            }
            _ => {
                let b = inp.below(2);
                let mut bytes = self.buffers[b].clone();
                let edited = mutate(&mut bytes, inp);
                let mut p: fmi2FMUstate = null_mut();
                let null_out = inp.u8() % 16 == 0;
                let null_in = inp.u8() % 16 == 0;
                let r = fmi2DeSerializeFMUstate(
                    c,
                    if null_in {
                        null()
                    } else {
                        bytes.as_ptr() as *const fmi2Byte
                    },
                    bytes.len(),
                    if null_out { null_mut() } else { &mut p },
                );
                if edited && !null_out && !null_in {
                    if r == fmi2OK {
                        self.stats.edited_accepted += 1;
                    } else {
                        self.stats.edited_refused += 1;
                    }
                }
                if r == fmi2OK {
                    assert!(!p.is_null());
                    self.drop_state(k);
                    self.states[k] = Some(State { p, model });
                } else {
                    assert!(p.is_null());
                }
                (F::FmuState, r, "fmi2DeSerializeFMUstate")
            }
        }
    }

    /// Free a state through a live instance of its model (or a temporary one).
    fn drop_state(&mut self, k: usize) {
        let Some(st) = self.states[k].take() else {
            return;
        };
        let mut p = st.p;
        let live = self
            .inst
            .iter()
            .flatten()
            .find(|i| i.model == st.model)
            .map(|i| i.c);
        unsafe {
            match live {
                Some(c) => {
                    let r = fmi2FreeFMUstate(c, &mut p);
                    assert_eq!(r, fmi2OK);
                }
                None => {
                    let log = Box::<Log>::default();
                    let cb = callbacks(&log);
                    let guid = CString::new(eha_fmu::fmi::guid(models()[st.model])).unwrap();
                    let c = fmi2Instantiate(
                        c"tmp".as_ptr(),
                        fmi2CoSimulation,
                        guid.as_ptr(),
                        null(),
                        &cb,
                        0,
                        0,
                    );
                    assert!(!c.is_null());
                    assert_eq!(fmi2FreeFMUstate(c, &mut p), fmi2OK);
                    fmi2FreeInstance(c);
                }
            }
        }
    }

    fn teardown(&mut self) {
        for k in 0..4 {
            self.drop_state(k);
        }
        for i in self.inst.iter_mut() {
            if let Some(i) = i.take() {
                unsafe { fmi2FreeInstance(i.c) };
            }
        }
    }
}

/// Where the model payload starts in serialized state bytes (after the
/// layer's header and fields, fmi::state), if the bytes are that long.
fn model_payload_start(b: &[u8]) -> Option<usize> {
    let guid_len = u32::from_le_bytes(b.get(12..16)?.try_into().ok()?) as usize;
    let start = 16 + guid_len + 8 + 3 + 5 * 8 + 8;
    (start < b.len().saturating_sub(8)).then_some(start)
}

/// Values that break code which trusts a field: non-finite, signed zero,
/// extremes, denormals, and integer patterns (as the bytes of a u64 or a
/// varint: 0, all ones, a high bit).
const INTERESTING_F64: [f64; 12] = [
    f64::NAN,
    f64::INFINITY,
    f64::NEG_INFINITY,
    0.0,
    -0.0,
    1e300,
    -1e300,
    5e-324,
    1.0,
    -1.0,
    1e-3,
    4.5e15,
];
const INTERESTING_BYTES: [u8; 8] = [0x00, 0xff, 0x80, 0x7f, 0x01, 0xfe, 0x3f, 0xc0];

/// Fix the checksum after an edit, as a coherent editor would.
fn fix_checksum(b: &mut [u8]) {
    let n = b.len() - 8;
    let sum = eha_fmu::fmi::state::fnv1a64(&b[..n]);
    b[n..].copy_from_slice(&sum.to_le_bytes());
}

/// Damage serialized bytes: truncate, flip, splice, or tamper and fix the
/// checksum (so the model payload itself is decoded); or edit the model
/// payload coherently: an interesting value written over any field-sized
/// run of bytes, checksum fixed, so every field of the model state is
/// reached by values that a decoder which trusts it would choke on.
/// Returns whether the bytes were edited coherently (checksum fixed).
fn mutate(b: &mut Vec<u8>, inp: &mut Input) -> bool {
    match inp.u8() % 10 {
        8 | 9 => {
            let Some(start) = model_payload_start(b) else {
                return false;
            };
            let end = b.len() - 8;
            for _ in 0..1 + inp.below(3) {
                let i = start + inp.u32() as usize % (end - start);
                if inp.bool() && i + 8 <= end {
                    let v = INTERESTING_F64[inp.below(INTERESTING_F64.len())];
                    b[i..i + 8].copy_from_slice(&v.to_le_bytes());
                } else {
                    b[i] = INTERESTING_BYTES[inp.below(INTERESTING_BYTES.len())];
                }
            }
            fix_checksum(b);
            true
        }
        0 | 1 => false,
        2 => {
            let n = inp.u32() as usize % (b.len() + 1);
            b.truncate(n);
            false
        }
        3 if !b.is_empty() => {
            let i = inp.u32() as usize % b.len();
            b[i] ^= inp.u8() | 1;
            false
        }
        4 => {
            let n = inp.below(64);
            b.extend((0..n).map(|_| inp.u8()));
            false
        }
        _ if b.len() > 8 => {
            // Tamper with 1..4 bytes anywhere before the checksum, then fix it.
            for _ in 0..1 + inp.below(4) {
                let i = inp.u32() as usize % (b.len() - 8);
                b[i] ^= inp.u8() | 1;
            }
            fix_checksum(b);
            true
        }
        _ => false,
    }
}

/// Run one input. Panics when a check fails.
pub fn run(data: &[u8]) -> Stats {
    let mut inp = Input { data, pos: 0 };
    let mut d = Driver {
        inst: [None, None, None, None],
        states: [None, None, None, None],
        buffers: [Vec::new(), Vec::new()],
        stats: Stats::default(),
        junk: Box::new([0u64; 32]),
    };
    let mut ops = 0;
    while !inp.done() && ops < 400 {
        d.op(&mut inp);
        ops += 1;
    }
    d.teardown();
    d.stats
}

/// Inputs that bring instances of both models to StepComplete and step
/// them, followed by `tail`: good starting points for random mutations.
pub fn seed(tail: &[u8]) -> Vec<u8> {
    let mut v = Vec::new();
    for (slot, model) in [(0u8, 0u8), (1, 1)] {
        // instantiate: op, slot, model, name/GUID selector, type/resource/callbacks, logging
        v.extend([0, slot, model, 0x33, 0x22, 0]);
        // setup (start 0, stop 8), enter, exit: op, unused slot, component selector, slot, args
        v.extend([3, 0, 2, slot, 0, 0, 0, 0, 0]);
        v.extend([4, 0, 2, slot]);
        v.extend([5, 0, 2, slot]);
    }
    for k in 0..4 {
        // doStep(time, 1e-3) on each
        v.extend([14, 0, 2, k % 2, 0, 2, 0]);
    }
    v.extend_from_slice(tail);
    v
}

/// Outputs of a live instance, for a caller that wants to look at values.
pub fn output_refs(info: &ModelInfo) -> Vec<u32> {
    (info.variables)()
        .iter()
        .filter(|v| v.causality == Causality::Output)
        .map(|v| v.vr)
        .collect()
}
