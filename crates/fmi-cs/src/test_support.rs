//! Test-only: two small models and a capturing logger, to drive the
//! exported C functions directly from Rust.
#![allow(clippy::missing_safety_doc)]

use std::ffi::{CStr, CString};
use std::os::raw::c_void;
use std::sync::{Mutex, OnceLock};

use super::fmi2::exports::instantiate_from;
use super::fmi2::types::*;
use super::model::*;
use super::status::Status;

/// GUID of COUNTER_INFO, pinned by `guid::tests::guid_is_pinned`.
pub const COUNTER_GUID: &str = "{fe11da40-4867-8eb6-abbd-c5e2b4b90284}";

// ----- Counter: a tunable gain integrating an input, with a step counter ---

#[derive(Clone, Debug, PartialEq)]
pub struct Counter {
    pub gain: f64,
    pub u: f64,
    pub y: f64,
    pub n_max: i32,
    pub enabled: bool,
    pub count: i32,
    pub eps: f64,
    pub hold: bool,
    pub pressure: f64,
    pub speed: f64,
    pub initialized: bool,
    /// Pending warnings for `take_warnings` (not part of the FMU state).
    pub warnings: Vec<String>,
}

impl Default for Counter {
    fn default() -> Self {
        Counter {
            gain: 2.0,
            u: 0.0,
            y: 0.0,
            n_max: 100,
            enabled: true,
            count: 0,
            eps: 1e-8,
            hold: false,
            pressure: 1.5e5,
            speed: 0.5,
            initialized: false,
            warnings: Vec::new(),
        }
    }
}

pub const VR_GAIN: u32 = 0;
pub const VR_U: u32 = 1;
pub const VR_Y: u32 = 2;
pub const VR_N_MAX: u32 = 3;
pub const VR_ENABLED: u32 = 4;
pub const VR_COUNT: u32 = 5;
pub const VR_EPS: u32 = 6;
pub const VR_HOLD: u32 = 7;
pub const VR_PRESSURE: u32 = 10;
pub const VR_SPEED: u32 = 11;

/// `u` that makes do_step panic, to test the Fatal path.
pub const U_PANIC: f64 = 666.0;

/// A gain above this is accepted with a warning, at initialization and when
/// tuned later (tests the layer's logging of model warnings).
pub const GAIN_WARN: f64 = 100.0;

fn var(
    name: &str,
    vr: u32,
    ty: VarType,
    c: Causality,
    v: Variability,
    unit: &'static str,
    d: &str,
) -> Variable {
    Variable {
        name: name.into(),
        vr,
        ty,
        causality: c,
        variability: v,
        unit,
        description: d.into(),
    }
}

fn counter_variables() -> &'static [Variable] {
    static T: OnceLock<Vec<Variable>> = OnceLock::new();
    T.get_or_init(|| {
        use Causality::*;
        use VarType::*;
        use Variability::*;
        vec![
            var(
                "gain",
                VR_GAIN,
                Real,
                Parameter,
                Tunable,
                "1/s",
                "integration gain",
            ),
            var("u", VR_U, Real, Input, Continuous, "m", "input"),
            var(
                "y",
                VR_Y,
                Real,
                Output,
                Continuous,
                "m",
                "integral of gain*u",
            ),
            var(
                "n_max",
                VR_N_MAX,
                Integer,
                Parameter,
                Fixed,
                "",
                "steps before the model gives up",
            ),
            var("enabled", VR_ENABLED, Boolean, Parameter, Fixed, "", ""),
            var(
                "count",
                VR_COUNT,
                Integer,
                Output,
                Discrete,
                "",
                "steps done",
            ),
            var(
                "eps",
                VR_EPS,
                Real,
                Parameter,
                Fixed,
                "m/s2",
                "a 100% small value & <tricky> \"text\"",
            ),
            var("hold", VR_HOLD, Boolean, Input, Discrete, "", "freeze y"),
            var("pressure", VR_PRESSURE, Real, Parameter, Fixed, "Pa", ""),
            var(
                "speed",
                VR_SPEED,
                Real,
                Parameter,
                Tunable,
                "furlong/fortnight",
                "",
            ),
        ]
    })
}

impl Counter {
    fn warn_gain(&mut self) {
        if self.gain > GAIN_WARN {
            self.warnings
                .push(format!("gain = {} is above {GAIN_WARN}", self.gain));
        }
    }
}

impl Model for Counter {
    fn get_real(&self, vr: u32) -> f64 {
        match vr {
            VR_GAIN => self.gain,
            VR_U => self.u,
            VR_Y => self.y,
            VR_EPS => self.eps,
            VR_PRESSURE => self.pressure,
            VR_SPEED => self.speed,
            _ => f64::NAN,
        }
    }
    fn get_integer(&self, vr: u32) -> i32 {
        match vr {
            VR_N_MAX => self.n_max,
            VR_COUNT => self.count,
            _ => i32::MIN,
        }
    }
    fn get_boolean(&self, vr: u32) -> bool {
        match vr {
            VR_ENABLED => self.enabled,
            VR_HOLD => self.hold,
            _ => false,
        }
    }
    fn set_real(&mut self, vr: u32, value: f64) -> Result<(), String> {
        match vr {
            VR_GAIN if value.is_nan() || value < 0.0 => {
                return Err(format!("gain must be >= 0, got {value}"))
            }
            VR_GAIN => {
                self.gain = value;
                if self.initialized {
                    self.warn_gain();
                }
            }
            VR_U => self.u = value,
            VR_EPS => self.eps = value,
            VR_PRESSURE => self.pressure = value,
            VR_SPEED => self.speed = value,
            _ => return Err(format!("Counter: no Real vr {vr}")),
        }
        Ok(())
    }
    fn set_integer(&mut self, vr: u32, value: i32) -> Result<(), String> {
        match vr {
            VR_N_MAX => self.n_max = value,
            _ => return Err(format!("Counter: no Integer vr {vr}")),
        }
        Ok(())
    }
    fn set_boolean(&mut self, vr: u32, value: bool) -> Result<(), String> {
        match vr {
            VR_ENABLED => self.enabled = value,
            VR_HOLD => self.hold = value,
            _ => return Err(format!("Counter: no Boolean vr {vr}")),
        }
        Ok(())
    }
    fn exit_initialization(&mut self, _start_time: f64) -> Result<(), String> {
        if self.n_max < 0 {
            return Err(format!("n_max must be >= 0, got {}", self.n_max));
        }
        self.y = 0.0;
        self.count = 0;
        self.initialized = true;
        self.warn_gain();
        if self.eps > 1.0 {
            self.warnings
                .push(format!("eps = {} is not small (100% sure)", self.eps));
        }
        Ok(())
    }
    fn do_step(&mut self, _t: f64, h: f64) -> Result<(), StepError> {
        if self.u == U_PANIC {
            panic!("Counter: the input is {U_PANIC}");
        }
        if self.u.is_nan() {
            return Err(StepError::Error("u is NaN".into()));
        }
        if self.count >= self.n_max {
            return Err(StepError::Discard(format!(
                "reached n_max = {} steps (100% done)",
                self.n_max
            )));
        }
        if self.enabled && !self.hold {
            self.y += self.gain * self.u * h;
        }
        self.count += 1;
        Ok(())
    }
    fn clone_box(&self) -> Box<dyn Model> {
        Box::new(self.clone())
    }
    fn serialize(&self, out: &mut Vec<u8>) -> Result<(), String> {
        for x in [
            self.gain,
            self.u,
            self.y,
            self.eps,
            self.pressure,
            self.speed,
        ] {
            out.extend_from_slice(&x.to_le_bytes());
        }
        out.extend_from_slice(&self.n_max.to_le_bytes());
        out.extend_from_slice(&self.count.to_le_bytes());
        out.extend_from_slice(&[self.enabled as u8, self.hold as u8, self.initialized as u8]);
        Ok(())
    }
    fn take_warnings(&mut self) -> Vec<String> {
        std::mem::take(&mut self.warnings)
    }
    fn deserialize(&mut self, b: &[u8]) -> Result<(), String> {
        if b.len() != 6 * 8 + 2 * 4 + 3 {
            return Err(format!("Counter state must be 59 bytes, got {}", b.len()));
        }
        let f = |i: usize| f64::from_le_bytes(b[i * 8..i * 8 + 8].try_into().unwrap_or([0; 8]));
        let n = |i: usize| i32::from_le_bytes(b[i..i + 4].try_into().unwrap_or([0; 4]));
        *self = Counter {
            gain: f(0),
            u: f(1),
            y: f(2),
            eps: f(3),
            pressure: f(4),
            speed: f(5),
            n_max: n(48),
            count: n(52),
            enabled: b[56] != 0,
            hold: b[57] != 0,
            initialized: b[58] != 0,
            warnings: Vec::new(),
        };
        Ok(())
    }
}

fn counter_new() -> Box<dyn Model> {
    Box::new(Counter::default())
}

pub static COUNTER_INFO: ModelInfo = ModelInfo {
    model_identifier: "TestCounter",
    model_name: "Test counter",
    description: "A counter for testing the FMI layer",
    variables: counter_variables,
    instantiate: counter_new,
    default_step_size: 1e-3,
    default_stop_time: 2.5,
};

// ----- Other: a second model, for foreign-GUID and foreign-state checks ----

#[derive(Clone, Default)]
pub struct Other {
    pub w: f64,
}

impl Model for Other {
    fn get_real(&self, _vr: u32) -> f64 {
        self.w
    }
    fn get_integer(&self, _vr: u32) -> i32 {
        0
    }
    fn get_boolean(&self, _vr: u32) -> bool {
        false
    }
    fn set_real(&mut self, _vr: u32, value: f64) -> Result<(), String> {
        self.w = value;
        Ok(())
    }
    fn set_integer(&mut self, _vr: u32, _value: i32) -> Result<(), String> {
        Err("no Integer".into())
    }
    fn set_boolean(&mut self, _vr: u32, _value: bool) -> Result<(), String> {
        Err("no Boolean".into())
    }
    fn exit_initialization(&mut self, _t: f64) -> Result<(), String> {
        Ok(())
    }
    fn do_step(&mut self, _t: f64, _h: f64) -> Result<(), StepError> {
        Ok(())
    }
    fn clone_box(&self) -> Box<dyn Model> {
        Box::new(self.clone())
    }
    fn serialize(&self, out: &mut Vec<u8>) -> Result<(), String> {
        out.extend_from_slice(&self.w.to_le_bytes());
        Ok(())
    }
    fn deserialize(&mut self, b: &[u8]) -> Result<(), String> {
        let a: [u8; 8] = b
            .try_into()
            .map_err(|_| "Other state must be 8 bytes".to_string())?;
        self.w = f64::from_le_bytes(a);
        Ok(())
    }
}

fn other_variables() -> &'static [Variable] {
    static T: OnceLock<Vec<Variable>> = OnceLock::new();
    T.get_or_init(|| {
        vec![
            var(
                "w",
                0,
                VarType::Real,
                Causality::Input,
                Variability::Continuous,
                "",
                "",
            ),
            var(
                "z",
                1,
                VarType::Real,
                Causality::Output,
                Variability::Continuous,
                "",
                "",
            ),
        ]
    })
}

fn other_new() -> Box<dyn Model> {
    Box::new(Other::default())
}

pub static OTHER_INFO: ModelInfo = ModelInfo {
    model_identifier: "TestOther",
    model_name: "Other",
    description: "",
    variables: other_variables,
    instantiate: other_new,
    default_step_size: 0.1,
    default_stop_time: 1.0,
};

pub static MODELS: [&ModelInfo; 2] = [&COUNTER_INFO, &OTHER_INFO];

// ----- a logger that records what it receives --------------------------------

#[derive(Clone, Debug)]
pub struct Message {
    pub instance: String,
    pub status: fmi2Status,
    pub category: String,
    /// Exactly as received, i.e. with '%' and '#' still escaped.
    pub text: String,
}

#[derive(Default)]
pub struct Capture {
    pub messages: Mutex<Vec<Message>>,
}

impl Capture {
    pub fn take(&self) -> Vec<Message> {
        std::mem::take(&mut *self.messages.lock().unwrap())
    }
    pub fn last_text(&self) -> String {
        self.messages
            .lock()
            .unwrap()
            .last()
            .map(|m| m.text.clone())
            .unwrap_or_default()
    }
}

unsafe fn lossy(p: fmi2String) -> String {
    if p.is_null() {
        "<NULL>".into()
    } else {
        CStr::from_ptr(p).to_string_lossy().into_owned()
    }
}

/// Non-variadic on purpose (stable Rust cannot define a variadic function);
/// on x86_64 SysV and AArch64 a call through the variadic pointer type with
/// only the fixed arguments is ABI-compatible.
unsafe extern "C" fn capture_logger(
    env: fmi2ComponentEnvironment,
    instance: fmi2String,
    status: fmi2Status,
    category: fmi2String,
    message: fmi2String,
) {
    let cap = &*(env as *const Capture);
    let m = Message {
        instance: lossy(instance),
        status,
        category: lossy(category),
        text: lossy(message),
    };
    if let Ok(mut v) = cap.messages.lock() {
        v.push(m);
    }
}

type FixedLogger =
    unsafe extern "C" fn(fmi2ComponentEnvironment, fmi2String, fmi2Status, fmi2String, fmi2String);

pub fn callbacks(cap: &Capture) -> fmi2CallbackFunctions {
    // SAFETY: see `capture_logger`; test-only.
    let logger = unsafe {
        std::mem::transmute::<
            FixedLogger,
            unsafe extern "C" fn(
                fmi2ComponentEnvironment,
                fmi2String,
                fmi2Status,
                fmi2String,
                fmi2String,
                ...
            ),
        >(capture_logger)
    };
    fmi2CallbackFunctions {
        logger: Some(logger),
        allocateMemory: None,
        freeMemory: None,
        stepFinished: None,
        componentEnvironment: cap as *const Capture as *mut c_void,
    }
}

unsafe extern "C" fn capture_logger3(
    env: crate::fmi3::types::fmi3InstanceEnvironment,
    status: Status,
    category: crate::fmi3::types::fmi3String,
    message: crate::fmi3::types::fmi3String,
) {
    let cap = &*(env as *const Capture);
    let m = Message {
        // FMI 3.0's callback carries no instance name.
        instance: String::new(),
        status,
        category: lossy(category),
        text: lossy(message),
    };
    if let Ok(mut v) = cap.messages.lock() {
        v.push(m);
    }
}

/// The ABI face a test drives: the same test runs through both.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum TestFace {
    Fmi2,
    Fmi3,
}

pub const FACES: [TestFace; 2] = [TestFace::Fmi2, TestFace::Fmi3];

impl TestFace {
    pub fn face(self) -> &'static crate::face::Face {
        match self {
            TestFace::Fmi2 => &crate::fmi2::exports::FACE,
            TestFace::Fmi3 => &crate::fmi3::exports::FACE,
        }
    }

    /// The face's name of a function, given by its FMI 2.0 name without
    /// the prefix ("GetReal" is fmi3GetFloat64).
    pub fn func(self, op: &str) -> String {
        match self {
            TestFace::Fmi2 => format!("fmi2{op}"),
            TestFace::Fmi3 => {
                let op = match op {
                    "GetReal" => "GetFloat64",
                    "SetReal" => "SetFloat64",
                    "GetInteger" => "GetInt32",
                    "SetInteger" => "SetInt32",
                    "GetFMUstate" => "GetFMUState",
                    "SetFMUstate" => "SetFMUState",
                    "FreeFMUstate" => "FreeFMUState",
                    "SerializedFMUstateSize" => "SerializedFMUStateSize",
                    "SerializeFMUstate" => "SerializeFMUState",
                    "DeSerializeFMUstate" => "DeserializeFMUState",
                    "SetupExperiment" => "EnterInitializationMode",
                    op => op,
                };
                format!("fmi3{op}")
            }
        }
    }

    pub fn state_name(self, s: crate::state_machine::FmiState) -> &'static str {
        (self.face().state_name)(s)
    }
}

/// An instance of a test model on one face, with its own capture; freed
/// on drop.
pub struct Fmu {
    pub cap: Box<Capture>,
    pub c: *mut c_void,
    pub face: TestFace,
    /// FMI 3.0 takes the experiment in fmi3EnterInitializationMode: what
    /// `setup` was given, for `enter`.
    experiment: std::cell::Cell<(f64, Option<f64>)>,
}

impl Fmu {
    pub fn new(info: &'static ModelInfo) -> Fmu {
        Self::on(TestFace::Fmi2, info, false)
    }

    pub fn on(face: TestFace, info: &'static ModelInfo, logging_on: bool) -> Fmu {
        let cap = Box::<Capture>::default();
        let guid = CString::new(super::guid::guid(info)).unwrap();
        let c = unsafe {
            match face {
                TestFace::Fmi2 => {
                    let cb = callbacks(&cap);
                    instantiate_from(
                        &MODELS,
                        c"inst".as_ptr(),
                        fmi2CoSimulation,
                        guid.as_ptr(),
                        c"file:///tmp/resources".as_ptr(),
                        &cb,
                        fmi2False,
                        logging_on as fmi2Boolean,
                    )
                }
                TestFace::Fmi3 => crate::fmi3::exports::instantiate_from(
                    &MODELS,
                    c"inst".as_ptr(),
                    guid.as_ptr(),
                    c"/tmp/resources/".as_ptr(),
                    0,
                    logging_on as u8,
                    0,
                    0,
                    std::ptr::null(),
                    0,
                    &*cap as *const Capture as *mut c_void,
                    Some(capture_logger3),
                    None,
                ),
            }
        };
        assert!(!c.is_null(), "instantiate failed: {:?}", cap.take());
        Fmu {
            cap,
            c,
            face,
            experiment: std::cell::Cell::new((0.0, None)),
        }
    }

    pub fn func(&self, op: &str) -> String {
        self.face.func(op)
    }

    pub fn set_real(&self, vr: u32, x: f64) -> Status {
        unsafe {
            match self.face {
                TestFace::Fmi2 => super::fmi2::exports::fmi2SetReal(self.c, &vr, 1, &x),
                TestFace::Fmi3 => super::fmi3::exports::fmi3SetFloat64(self.c, &vr, 1, &x, 1),
            }
        }
    }
    pub fn get_real(&self, vr: u32) -> (Status, f64) {
        let mut x = f64::NAN;
        let s = unsafe {
            match self.face {
                TestFace::Fmi2 => super::fmi2::exports::fmi2GetReal(self.c, &vr, 1, &mut x),
                TestFace::Fmi3 => super::fmi3::exports::fmi3GetFloat64(self.c, &vr, 1, &mut x, 1),
            }
        };
        (s, x)
    }
    pub fn set_integer(&self, vr: u32, x: i32) -> Status {
        unsafe {
            match self.face {
                TestFace::Fmi2 => super::fmi2::exports::fmi2SetInteger(self.c, &vr, 1, &x),
                TestFace::Fmi3 => super::fmi3::exports::fmi3SetInt32(self.c, &vr, 1, &x, 1),
            }
        }
    }
    pub fn get_integer(&self, vr: u32) -> (Status, i32) {
        let mut x = 0;
        let s = unsafe {
            match self.face {
                TestFace::Fmi2 => super::fmi2::exports::fmi2GetInteger(self.c, &vr, 1, &mut x),
                TestFace::Fmi3 => super::fmi3::exports::fmi3GetInt32(self.c, &vr, 1, &mut x, 1),
            }
        };
        (s, x)
    }
    pub fn set_boolean(&self, vr: u32, x: bool) -> Status {
        unsafe {
            match self.face {
                TestFace::Fmi2 => {
                    super::fmi2::exports::fmi2SetBoolean(self.c, &vr, 1, &(x as fmi2Boolean))
                }
                TestFace::Fmi3 => {
                    super::fmi3::exports::fmi3SetBoolean(self.c, &vr, 1, &(x as u8), 1)
                }
            }
        }
    }
    /// The Boolean as an fmi2Boolean (an FMI 3.0 bool widened).
    pub fn get_boolean(&self, vr: u32) -> (Status, fmi2Boolean) {
        unsafe {
            match self.face {
                TestFace::Fmi2 => {
                    let mut x = -1;
                    let s = super::fmi2::exports::fmi2GetBoolean(self.c, &vr, 1, &mut x);
                    (s, x)
                }
                TestFace::Fmi3 => {
                    let mut x = 0xff;
                    let s = super::fmi3::exports::fmi3GetBoolean(self.c, &vr, 1, &mut x, 1);
                    (s, x as fmi2Boolean)
                }
            }
        }
    }
    /// FMI 2.0: fmi2SetupExperiment; FMI 3.0: kept for `enter`.
    pub fn setup(&self, start: f64, stop: Option<f64>) -> Status {
        match self.face {
            TestFace::Fmi2 => unsafe {
                super::fmi2::exports::fmi2SetupExperiment(
                    self.c,
                    fmi2False,
                    0.0,
                    start,
                    stop.is_some() as fmi2Boolean,
                    stop.unwrap_or(0.0),
                )
            },
            TestFace::Fmi3 => {
                self.experiment.set((start, stop));
                Status::OK
            }
        }
    }
    pub fn enter(&self) -> Status {
        unsafe {
            match self.face {
                TestFace::Fmi2 => super::fmi2::exports::fmi2EnterInitializationMode(self.c),
                TestFace::Fmi3 => {
                    let (start, stop) = self.experiment.get();
                    super::fmi3::exports::fmi3EnterInitializationMode(
                        self.c,
                        0,
                        0.0,
                        start,
                        stop.is_some() as u8,
                        stop.unwrap_or(0.0),
                    )
                }
            }
        }
    }
    pub fn exit(&self) -> Status {
        unsafe {
            match self.face {
                TestFace::Fmi2 => super::fmi2::exports::fmi2ExitInitializationMode(self.c),
                TestFace::Fmi3 => super::fmi3::exports::fmi3ExitInitializationMode(self.c),
            }
        }
    }
    /// Setup (start 0, no stop time), enter, exit: StepComplete.
    pub fn initialize(&self) {
        assert_eq!(self.setup(0.0, None), Status::OK);
        assert_eq!(self.enter(), Status::OK);
        assert_eq!(self.exit(), Status::OK);
    }
    pub fn step(&self, t: f64, h: f64) -> Status {
        match self.face {
            TestFace::Fmi2 => unsafe { super::fmi2::exports::fmi2DoStep(self.c, t, h, fmi2True) },
            TestFace::Fmi3 => self.step_flags(t, h).0,
        }
    }
    /// The step and, for a step that ended (OK or Discard), whether the
    /// FMU terminated and its last successful time: fmi3DoStep's output
    /// arguments, or fmi2GetBooleanStatus / fmi2GetRealStatus after it.
    pub fn step_flags(&self, t: f64, h: f64) -> (Status, bool, f64) {
        unsafe {
            match self.face {
                TestFace::Fmi2 => {
                    use super::fmi2::exports::*;
                    let s = fmi2DoStep(self.c, t, h, fmi2True);
                    let (mut term, mut last) = (0, f64::NAN);
                    if matches!(s, Status::OK | Status::Discard) {
                        fmi2GetBooleanStatus(self.c, fmi2Terminated, &mut term);
                        fmi2GetRealStatus(self.c, fmi2LastSuccessfulTime, &mut last);
                    }
                    (s, term != 0, last)
                }
                TestFace::Fmi3 => {
                    let (mut event, mut term, mut early, mut last) = (1u8, 0xffu8, 1u8, f64::NAN);
                    let s = super::fmi3::exports::fmi3DoStep(
                        self.c, t, h, 1, &mut event, &mut term, &mut early, &mut last,
                    );
                    if !matches!(s, Status::OK | Status::Discard) {
                        (term, last) = (0, f64::NAN);
                    }
                    (s, term != 0, last)
                }
            }
        }
    }
    pub fn terminate(&self) -> Status {
        unsafe {
            match self.face {
                TestFace::Fmi2 => super::fmi2::exports::fmi2Terminate(self.c),
                TestFace::Fmi3 => super::fmi3::exports::fmi3Terminate(self.c),
            }
        }
    }
    pub fn reset(&self) -> Status {
        unsafe {
            match self.face {
                TestFace::Fmi2 => super::fmi2::exports::fmi2Reset(self.c),
                TestFace::Fmi3 => super::fmi3::exports::fmi3Reset(self.c),
            }
        }
    }
    pub fn get_state(&self, state: &mut *mut c_void) -> Status {
        unsafe {
            match self.face {
                TestFace::Fmi2 => super::fmi2::exports::fmi2GetFMUstate(self.c, state),
                TestFace::Fmi3 => super::fmi3::exports::fmi3GetFMUState(self.c, state),
            }
        }
    }
    pub fn set_state(&self, state: *mut c_void) -> Status {
        unsafe {
            match self.face {
                TestFace::Fmi2 => super::fmi2::exports::fmi2SetFMUstate(self.c, state),
                TestFace::Fmi3 => super::fmi3::exports::fmi3SetFMUState(self.c, state),
            }
        }
    }
    pub fn free_state(&self, state: &mut *mut c_void) -> Status {
        unsafe {
            match self.face {
                TestFace::Fmi2 => super::fmi2::exports::fmi2FreeFMUstate(self.c, state),
                TestFace::Fmi3 => super::fmi3::exports::fmi3FreeFMUState(self.c, state),
            }
        }
    }
    /// The serialized bytes of `state` (size query, then serialize).
    pub fn serialize(&self, state: *mut c_void) -> Result<Vec<u8>, Status> {
        unsafe {
            let mut n = 0usize;
            let s = match self.face {
                TestFace::Fmi2 => {
                    super::fmi2::exports::fmi2SerializedFMUstateSize(self.c, state, &mut n)
                }
                TestFace::Fmi3 => {
                    super::fmi3::exports::fmi3SerializedFMUStateSize(self.c, state, &mut n)
                }
            };
            if s != Status::OK {
                return Err(s);
            }
            let mut buf = vec![0u8; n];
            let s = match self.face {
                TestFace::Fmi2 => super::fmi2::exports::fmi2SerializeFMUstate(
                    self.c,
                    state,
                    buf.as_mut_ptr() as *mut fmi2Byte,
                    n,
                ),
                TestFace::Fmi3 => {
                    super::fmi3::exports::fmi3SerializeFMUState(self.c, state, buf.as_mut_ptr(), n)
                }
            };
            if s == Status::OK {
                Ok(buf)
            } else {
                Err(s)
            }
        }
    }
    pub fn deserialize(&self, bytes: &[u8], state: &mut *mut c_void) -> Status {
        unsafe {
            match self.face {
                TestFace::Fmi2 => super::fmi2::exports::fmi2DeSerializeFMUstate(
                    self.c,
                    bytes.as_ptr() as *const fmi2Byte,
                    bytes.len(),
                    state,
                ),
                TestFace::Fmi3 => super::fmi3::exports::fmi3DeserializeFMUState(
                    self.c,
                    bytes.as_ptr(),
                    bytes.len(),
                    state,
                ),
            }
        }
    }
    /// SetDebugLogging with the given categories (none: all).
    pub fn set_debug_logging(&self, on: bool, categories: &[&CStr]) -> Status {
        let cats: Vec<*const std::os::raw::c_char> =
            categories.iter().map(|c| c.as_ptr()).collect();
        unsafe {
            match self.face {
                TestFace::Fmi2 => super::fmi2::exports::fmi2SetDebugLogging(
                    self.c,
                    on as fmi2Boolean,
                    cats.len(),
                    cats.as_ptr(),
                ),
                TestFace::Fmi3 => super::fmi3::exports::fmi3SetDebugLogging(
                    self.c,
                    on as u8,
                    cats.len(),
                    cats.as_ptr(),
                ),
            }
        }
    }
    pub fn state(&self) -> super::state_machine::FmiState {
        unsafe { (*(self.c as *const super::instance::Instance)).state() }
    }
    /// The last message's text, for asserting on what was logged.
    pub fn last(&self) -> String {
        self.cap.last_text()
    }
}

impl Drop for Fmu {
    fn drop(&mut self) {
        unsafe {
            match self.face {
                TestFace::Fmi2 => super::fmi2::exports::fmi2FreeInstance(self.c),
                TestFace::Fmi3 => super::fmi3::exports::fmi3FreeInstance(self.c),
            }
        }
    }
}

// ----- allocation counting, for the "no allocation on success paths" rule ---

mod counting {
    use std::alloc::{GlobalAlloc, Layout, System};
    use std::cell::Cell;

    thread_local! {
        // Const-initialised, no destructor: safe to touch from the allocator.
        static ACTIVE: Cell<bool> = const { Cell::new(false) };
        static COUNT: Cell<usize> = const { Cell::new(0) };
    }

    fn note() {
        let _ = ACTIVE.try_with(|a| {
            if a.get() {
                let _ = COUNT.try_with(|n| n.set(n.get() + 1));
            }
        });
    }

    /// Counts allocations made by the current thread while a measurement is
    /// active; otherwise just the system allocator.
    pub struct Counting;

    unsafe impl GlobalAlloc for Counting {
        unsafe fn alloc(&self, l: Layout) -> *mut u8 {
            note();
            System.alloc(l)
        }
        unsafe fn alloc_zeroed(&self, l: Layout) -> *mut u8 {
            note();
            System.alloc_zeroed(l)
        }
        unsafe fn realloc(&self, p: *mut u8, l: Layout, n: usize) -> *mut u8 {
            note();
            System.realloc(p, l, n)
        }
        unsafe fn dealloc(&self, p: *mut u8, l: Layout) {
            System.dealloc(p, l)
        }
    }

    #[global_allocator]
    static ALLOC: Counting = Counting;

    pub fn count_allocations(f: impl FnOnce()) -> usize {
        COUNT.with(|n| n.set(0));
        ACTIVE.with(|a| a.set(true));
        f();
        ACTIVE.with(|a| a.set(false));
        COUNT.with(|n| n.get())
    }
}

pub use counting::count_allocations;
