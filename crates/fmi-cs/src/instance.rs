//! One FMU instance: everything the layer keeps between calls, and the
//! behaviour of every FMI function once the C arguments have been turned
//! into Rust values by `exports`. Nothing here knows what the model computes.
//!
//! Error policy: every function that returns Status::Error has logged why
//! (naming the function, and for an illegal call the state). `exports` then
//! moves the instance to the Error state, in which FMI 2.0 section 2.1.3
//! only allows reset, terminate, restoring an FMU state, reading values for
//! debugging, and freeing.

use std::ffi::CStr;
use std::os::raw::c_int;

use super::access::Access;
use super::face::Face;
use super::logging::{Category, Logger};
use super::model::{Model, ModelInfo, StepError, VarType, Variability, Variable};
use super::state_machine::{self as sm, FmiState, States};
use super::status::Status;
use super::variables::VrIndex;

/// A handle to an FMU state as the C ABI passes it (fmi2FMUstate,
/// fmi3FMUState).
pub type FmuStatePtr = *mut std::os::raw::c_void;

/// A C boolean as a face receives and returns it: `c_int` in FMI 2.0, a
/// one-byte C99 `bool` (read as `u8`) in FMI 3.0. Any non-zero value is true.
pub trait CBool: Copy + std::fmt::Debug {
    fn from_bool(b: bool) -> Self;
    fn is_true(self) -> bool;
}

impl CBool for c_int {
    fn from_bool(b: bool) -> Self {
        b as c_int
    }
    fn is_true(self) -> bool {
        self != 0
    }
}

impl CBool for u8 {
    fn from_bool(b: bool) -> Self {
        b as u8
    }
    fn is_true(self) -> bool {
        self != 0
    }
}

/// The layer's own per-instance values; also what an FMU state saves besides
/// the model (never callbacks, names or pointers).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LayerFields {
    pub state: FmiState,
    /// The FMU's own time: start time, then the end of the last good step.
    pub time: f64,
    pub start_time: f64,
    pub stop_time: Option<f64>,
    /// Stored for completeness; the models have no tolerance to honour.
    pub tolerance: Option<f64>,
    /// fmi2GetRealStatus(fmi2LastSuccessfulTime).
    pub last_successful_time: f64,
    /// fmi2GetBooleanStatus(fmi2Terminated): set when a step was discarded.
    pub terminated: bool,
}

impl LayerFields {
    pub fn after_instantiate() -> LayerFields {
        LayerFields {
            state: FmiState::Instantiated,
            time: 0.0,
            start_time: 0.0,
            stop_time: None,
            tolerance: None,
            last_successful_time: 0.0,
            terminated: false,
        }
    }
}

/// `repr(C)` so that `magic` is the first word and can be checked through a
/// raw pointer before the rest is trusted.
#[repr(C)]
pub struct Instance {
    magic: u64,
    pub face: &'static Face,
    pub info: &'static ModelInfo,
    pub guid: &'static str,
    pub index: VrIndex,
    /// The same table packed for the Get/Set fast path.
    access: Access,
    pub log: Logger,
    /// fmuResourceLocation as given (copied: importers free it after the call).
    pub resource_location: Option<String>,
    /// The same as a local path, if it was a file URI.
    pub resource_path: Option<String>,
    pub fields: LayerFields,
    pub model: Box<dyn Model>,
}

/// Relative closeness of two time instants, for communication points and the
/// stop time. A master computing t_k = t0 + k h and this FMU computing
/// t_{k-1} + h differ by a few ulps, so 1e-9 relative is far above rounding
/// and far below a real mismatch. The tolerance is capped at h / 1000 so a
/// step much smaller than |t| cannot hide a skipped step, but never drops
/// below 16 ulps of |t|. No absolute floor: at t = 0 only 0 matches, and
/// tiny steps (h = 1e-12) stay checkable.
///
/// Plain comparisons rather than `f64::max`/`min`: with a NaN anywhere the
/// final `<=` is false whatever `tol` is, so their NaN rules buy nothing
/// here, and on the per-step path they are a chain of dependent operations.
#[inline]
pub fn times_match(a: f64, b: f64, h: f64) -> bool {
    let scale = if a.abs() > b.abs() { a.abs() } else { b.abs() };
    let mut tol = 1e-9 * scale;
    if tol > 1e-3 * h {
        tol = 1e-3 * h;
    }
    if tol < 16.0 * f64::EPSILON * scale {
        tol = 16.0 * f64::EPSILON * scale;
    }
    (a - b).abs() <= tol
}

impl Instance {
    #[allow(clippy::too_many_arguments)]
    pub fn new(
        face: &'static Face,
        info: &'static ModelInfo,
        guid: &'static str,
        index: VrIndex,
        log: Logger,
        resource_location: Option<String>,
        resource_path: Option<String>,
        model: Box<dyn Model>,
    ) -> Instance {
        let access = Access::build(index.variables(), face, model.signals().len());
        Instance {
            magic: face.magic,
            face,
            info,
            guid,
            index,
            access,
            log,
            resource_location,
            resource_path,
            fields: LayerFields::after_instantiate(),
            model,
        }
    }

    /// Called by the face's FreeInstance just before the memory is released.
    pub fn invalidate(&mut self) {
        self.magic = 0;
    }

    pub fn state(&self) -> FmiState {
        self.fields.state
    }

    /// Log `func: msg` as an error and return Status::Error.
    pub fn error(&self, func: &str, msg: &str) -> Status {
        self.log.log(Status::Error, &format!("{func}: {msg}"));
        Status::Error
    }

    /// Refuse a call that is not legal in the current state. Inlined: one
    /// load and a bit test on the legal path; the messages are out of line.
    #[inline]
    pub fn check(&self, func: &str, allowed: States) -> Result<(), Status> {
        let state = self.fields.state;
        if state != FmiState::Fatal && allowed.contains(state) {
            Ok(())
        } else {
            Err(self.refuse(func, state))
        }
    }

    #[cold]
    #[inline(never)]
    fn refuse(&self, func: &str, state: FmiState) -> Status {
        if state == FmiState::Fatal {
            self.log.log(
                Status::Fatal,
                &format!(
                    "{func}: the instance is unusable after a fatal error; only {} is allowed",
                    self.face.free_instance
                ),
            );
            return Status::Fatal;
        }
        self.error(
            func,
            &format!(
                "illegal call sequence in state {}",
                (self.face.state_name)(state)
            ),
        )
    }

    /// The row of `vr` if it is a variable of type `ty`. The fast path is
    /// inlined into every Get/Set loop (it is the layer's largest per-call
    /// item); the message is built out of line, only on failure.
    #[inline]
    fn lookup(&self, func: &str, vr: u32, ty: VarType) -> Result<&'static Variable, Status> {
        match self.index.get(vr) {
            Some(v) if v.ty == ty => Ok(v),
            other => Err(self.lookup_error(func, vr, ty, other)),
        }
    }

    #[cold]
    #[inline(never)]
    fn lookup_error(&self, func: &str, vr: u32, ty: VarType, found: Option<&Variable>) -> Status {
        match found {
            Some(v) => self.error(
                func,
                &format!(
                    "variable \"{}\" (vr={vr}) is {}, not {}",
                    v.name,
                    (self.face.type_name)(v.ty),
                    (self.face.type_name)(ty)
                ),
            ),
            None => match self.time_error(func, vr, (self.face.type_name)(ty)) {
                Some(s) => s,
                None => self.error(func, &format!("unknown value reference {vr}")),
            },
        }
    }

    /// The refusal of `vr` as a `ty` value when it is the face's
    /// independent variable (FMI 3.0's `time`, outside the variable
    /// table): only its getter of the face's Real type reads it, nothing
    /// sets it.
    #[cold]
    fn time_error(&self, func: &str, vr: u32, ty: &str) -> Option<Status> {
        if self.face.time_vr != Some(vr) {
            return None;
        }
        let real = (self.face.type_name)(VarType::Real);
        Some(if ty == real {
            self.error(
                func,
                &format!("cannot set \"time\" (vr={vr}): it is the independent variable"),
            )
        } else {
            self.error(
                func,
                &format!("variable \"time\" (vr={vr}) is {real}, not {ty}"),
            )
        })
    }

    // ----- life cycle -------------------------------------------------------

    pub fn set_debug_logging(
        &mut self,
        func: &str,
        logging_on: bool,
        names: &[Option<&CStr>],
    ) -> Status {
        if let Err(s) = self.check(func, self.face.table.set_debug_logging) {
            return s;
        }
        match self.log.set_debug_logging(logging_on, names) {
            Ok(()) => Status::OK,
            Err(msg) => self.error(func, &msg),
        }
    }

    pub fn setup_experiment(
        &mut self,
        func: &str,
        tolerance: Option<f64>,
        start_time: f64,
        stop_time: Option<f64>,
    ) -> Status {
        if let Err(s) = self.check(func, self.face.table.setup_experiment) {
            return s;
        }
        self.log.trace(|| {
            let opt = |x: Option<f64>| x.map_or("undefined".to_string(), |v| format!("{v:?}"));
            format!(
                "{func}(tolerance={}, startTime={start_time:?}, stopTime={})",
                opt(tolerance),
                opt(stop_time)
            )
        });
        if !start_time.is_finite() {
            return self.error(func, &format!("startTime {start_time} is not finite"));
        }
        if let Some(stop) = stop_time {
            if !stop.is_finite() || stop < start_time {
                return self.error(
                    func,
                    &format!("stopTime {stop} must be finite and >= startTime {start_time}"),
                );
            }
        }
        self.fields.tolerance = tolerance;
        self.fields.start_time = start_time;
        self.fields.stop_time = stop_time;
        self.fields.time = start_time;
        self.fields.last_successful_time = start_time;
        Status::OK
    }

    pub fn enter_initialization_mode(&mut self, func: &str) -> Status {
        if let Err(s) = self.check(func, self.face.table.enter_initialization_mode) {
            return s;
        }
        self.fields.state = FmiState::InitializationMode;
        self.fields.time = self.fields.start_time;
        self.log.event(|| {
            format!(
                "{func}: entered initialization mode at t = {:?}",
                self.fields.start_time
            )
        });
        Status::OK
    }

    pub fn exit_initialization_mode(&mut self, func: &str) -> Status {
        if let Err(s) = self.check(func, self.face.table.exit_initialization_mode) {
            return s;
        }
        let t0 = self.fields.start_time;
        match self.model.exit_initialization(t0) {
            Ok(()) => {
                self.fields.state = FmiState::StepComplete;
                self.fields.time = t0;
                self.fields.last_successful_time = t0;
                self.fields.terminated = false;
                self.log
                    .event(|| format!("{func}: initialized at t = {t0:?}"));
                // FMI 2.0 section 2.1.3: Status::Warning means "the logger was
                // called with a warning, the computation can continue".
                self.log_model_warnings(func)
            }
            Err(msg) => self.error(func, &msg),
        }
    }

    pub fn terminate(&mut self, func: &str) -> Status {
        if let Err(s) = self.check(func, self.face.table.terminate) {
            return s;
        }
        self.fields.state = FmiState::Terminated;
        self.log
            .event(|| format!("{func}: terminated at t = {:?}", self.fields.time));
        Status::OK
    }

    /// Back to Instantiated with every start value: a fresh model, the
    /// layer's fields as after fmi2Instantiate. Callbacks, name, resource
    /// location and logging settings stay (FMI 2.0 section 2.1.6).
    pub fn reset(&mut self, func: &str) -> Status {
        if let Err(s) = self.check(func, self.face.table.reset) {
            return s;
        }
        self.model = (self.info.instantiate)();
        self.fields = LayerFields::after_instantiate();
        self.log
            .event(|| format!("{func}: reset to the start values"));
        Status::OK
    }

    // ----- values -----------------------------------------------------------

    /// The per-step Get (`abi::get_reals`): true when it has answered the
    /// whole call, because the state allows a Get (`allowed`, the face's
    /// table), no trace is on and every reference is an input or output.
    /// False leaves the call to `get_real`.
    #[inline(always)]
    pub fn get_signals(&self, allowed: States, vrs: &[u32], out: &mut [f64]) -> bool {
        let state = self.fields.state;
        state != FmiState::Fatal
            && allowed.contains(state)
            && !self.log.tracing()
            && self.access.get_signals(vrs, self.model.signals(), out)
    }

    /// The per-step Set (`abi::set_reals`): true when it has set every
    /// value, because the state allows a Set, no trace is on, every
    /// reference is an input that may be set now and every value is
    /// finite. False changes nothing and leaves the call to `set_real`.
    #[inline(always)]
    pub fn set_inputs(&mut self, allowed: States, vrs: &[u32], values: &[f64]) -> bool {
        let state = self.fields.state;
        state != FmiState::Fatal
            && allowed.contains(state)
            && !self.log.tracing()
            && self
                .access
                .set_all_inputs(vrs, values, state, self.model.signals_mut())
    }

    /// The checked Get of Real values (the per-step one is `get_signals`):
    /// value by value, each reference checked; the FMI 3.0 time answered
    /// by the layer.
    pub fn get_real(&mut self, func: &str, vrs: &[u32], out: &mut [f64]) -> Status {
        if let Err(s) = self.check(func, self.face.table.get_values) {
            return s;
        }
        for (&vr, slot) in vrs.iter().zip(out.iter_mut()) {
            if self.index.get(vr).is_none() && self.face.time_vr == Some(vr) {
                *slot = self.fields.time;
                continue;
            }
            if let Err(s) = self.lookup(func, vr, VarType::Real) {
                return s;
            }
            *slot = self.model.get_real(vr);
        }
        self.log.trace(|| format!("{func}(vr={vrs:?}) -> {out:?}"));
        Status::OK
    }

    pub fn get_integer(&mut self, func: &str, vrs: &[u32], out: &mut [i32]) -> Status {
        if let Err(s) = self.check(func, self.face.table.get_values) {
            return s;
        }
        for (&vr, slot) in vrs.iter().zip(out.iter_mut()) {
            if let Err(s) = self.lookup(func, vr, VarType::Integer) {
                return s;
            }
            *slot = self.model.get_integer(vr);
        }
        self.log.trace(|| format!("{func}(vr={vrs:?}) -> {out:?}"));
        Status::OK
    }

    pub fn get_boolean<B: CBool>(&mut self, func: &str, vrs: &[u32], out: &mut [B]) -> Status {
        if let Err(s) = self.check(func, self.face.table.get_values) {
            return s;
        }
        for (&vr, slot) in vrs.iter().zip(out.iter_mut()) {
            if let Err(s) = self.lookup(func, vr, VarType::Boolean) {
                return s;
            }
            *slot = B::from_bool(self.model.get_boolean(vr));
        }
        self.log.trace(|| format!("{func}(vr={vrs:?}) -> {out:?}"));
        Status::OK
    }

    /// Access to a type this FMU has no variables of (String; in FMI 3.0
    /// also Float32, the other integer types, Binary, Clock): any reference
    /// is unknown or of another type, so the call is an error naming it.
    pub fn no_variables_of(
        &mut self,
        func: &str,
        allowed: States,
        vrs: &[u32],
        ty: &str,
    ) -> Status {
        if let Err(s) = self.check(func, allowed) {
            return s;
        }
        let Some(&vr) = vrs.first() else {
            return Status::OK;
        };
        match self.index.get(vr) {
            Some(v) => self.error(
                func,
                &format!(
                    "variable \"{}\" (vr={vr}) is {}, not {ty}",
                    v.name,
                    (self.face.type_name)(v.ty)
                ),
            ),
            None => match self.time_error(func, vr, ty) {
                Some(s) => s,
                None => self.error(
                    func,
                    &format!("unknown value reference {vr} (this FMU has no {ty} variables)"),
                ),
            },
        }
    }

    /// First pass of every Set*: all references known, of the right type and
    /// settable now, so an invalid array changes nothing.
    /// Ok(true) when a tunable parameter is among `vrs` (see `after_set`).
    #[inline]
    fn check_settable(&self, func: &str, vrs: &[u32], ty: VarType) -> Result<bool, Status> {
        self.check(func, self.face.table.set_values)?;
        match self.access.all_settable(vrs, ty, self.fields.state) {
            Some(tunable) => Ok(tunable),
            None => self.refuse_set(func, vrs, ty),
        }
    }

    /// The checked path of `check_settable`: finds the first reference the
    /// fast path turned down and says why.
    #[cold]
    #[inline(never)]
    fn refuse_set(&self, func: &str, vrs: &[u32], ty: VarType) -> Result<bool, Status> {
        let state = self.fields.state;
        let mut tunable = false;
        for &vr in vrs {
            let var = self.lookup(func, vr, ty)?;
            tunable |= var.variability == Variability::Tunable;
            if let Err(why) = sm::may_set(var, state, self.face.table.set_values) {
                return Err(self.error(
                    func,
                    &format!(
                        "cannot set \"{}\" (vr={vr}) in state {}: it {why}",
                        var.name,
                        (self.face.state_name)(state)
                    ),
                ));
            }
        }
        Ok(tunable)
    }

    fn model_result(&self, func: &str, r: Result<(), String>) -> Result<(), Status> {
        r.map_err(|msg| self.refused_value(func, &msg))
    }

    #[cold]
    #[inline(never)]
    fn refused_value(&self, func: &str, msg: &str) -> Status {
        self.error(func, msg)
    }

    /// Log the warnings the model has collected, each with Status::Warning in
    /// logStatusWarning and prefixed by `func`; Status::Warning if there were
    /// any, else Status::OK. Allocates nothing when there are none.
    fn log_model_warnings(&mut self, func: &str) -> Status {
        let warnings = self.model.take_warnings();
        if warnings.is_empty() {
            return Status::OK;
        }
        for w in &warnings {
            self.log.log(Status::Warning, &format!("{func}: {w}"));
        }
        Status::Warning
    }

    /// After a successful Set*: report the model's warnings if a tunable
    /// parameter was among the variables set (a retune may have produced
    /// some); inputs and fixed parameters never do, so the per-step input
    /// path stays as it was.
    #[inline]
    fn after_set(&mut self, func: &str, tunable: bool) -> Status {
        if tunable {
            self.log_model_warnings(func)
        } else {
            Status::OK
        }
    }

    /// The checked Set of Real values (the per-step one is `set_inputs`):
    /// every reference checked first, then value by value through the
    /// model, which validates each.
    pub fn set_real(&mut self, func: &str, vrs: &[u32], values: &[f64]) -> Status {
        let tunable = match self.check_settable(func, vrs, VarType::Real) {
            Ok(t) => t,
            Err(s) => return s,
        };
        self.log
            .trace(|| format!("{func}(vr={vrs:?}, value={values:?})"));
        for (&vr, &x) in vrs.iter().zip(values) {
            if let Err(msg) = self.model.set_real(vr, x) {
                return self.refused_value(func, &msg);
            }
        }
        self.after_set(func, tunable)
    }

    pub fn set_integer(&mut self, func: &str, vrs: &[u32], values: &[i32]) -> Status {
        let tunable = match self.check_settable(func, vrs, VarType::Integer) {
            Ok(t) => t,
            Err(s) => return s,
        };
        self.log
            .trace(|| format!("{func}(vr={vrs:?}, value={values:?})"));
        for (&vr, &x) in vrs.iter().zip(values) {
            let r = self.model.set_integer(vr, x);
            if let Err(s) = self.model_result(func, r) {
                return s;
            }
        }
        self.after_set(func, tunable)
    }

    pub fn set_boolean<B: CBool>(&mut self, func: &str, vrs: &[u32], values: &[B]) -> Status {
        let tunable = match self.check_settable(func, vrs, VarType::Boolean) {
            Ok(t) => t,
            Err(s) => return s,
        };
        self.log
            .trace(|| format!("{func}(vr={vrs:?}, value={values:?})"));
        for (&vr, &x) in vrs.iter().zip(values) {
            // C truth: any non-zero int is true.
            let r = self.model.set_boolean(vr, x.is_true());
            if let Err(s) = self.model_result(func, r) {
                return s;
            }
        }
        self.after_set(func, tunable)
    }

    // ----- stepping ---------------------------------------------------------

    /// fmi2DoStep (FMI 2.0 section 4.2.2), always synchronous.
    ///
    /// A discarded step (the model cannot continue) returns Status::Discard,
    /// sets Terminated = true, keeps LastSuccessfulTime at `t` and enters
    /// StepFailed, as the standard's state machine prescribes: from there the
    /// importer may read values and statuses, terminate, reset, restore an
    /// FMU state, or free; another fmi2DoStep is an illegal call (Status::Error).
    #[inline(always)]
    pub fn do_step(&mut self, func: &str, t: f64, h: f64) -> Status {
        if let Err(s) = self.check(func, self.face.table.do_step) {
            return s;
        }
        if self.log.tracing() {
            self.trace_step(func, t, h);
        }
        // Every argument check in one expression on the legal path; the
        // first one that fails is named by `refuse_step`, out of line.
        let end = t + h;
        // Finiteness as float comparisons (`is_finite` compiles to integer
        // classification here); NaN fails every one of them.
        let legal = t.abs() < f64::INFINITY
            && h > 0.0
            && h < f64::INFINITY
            && times_match(t, self.fields.time, h)
            && end != t
            && self
                .fields
                .stop_time
                .is_none_or(|stop| end <= stop || times_match(end, stop, h));
        if !legal {
            return self.refuse_step(func, t, h);
        }
        match self.model.do_step(t, h) {
            Ok(()) => {
                self.fields.time = end;
                self.fields.last_successful_time = end;
                if let Some(notice) = self.model.take_notice() {
                    self.log_notice(func, &notice);
                }
                let wanted = self.log.is_enabled(Category::Faults);
                if let Some(notice) = self.model.take_fault_notice(wanted) {
                    self.log_fault(func, &notice);
                }
                Status::OK
            }
            Err(e) => self.step_failed(func, t, e),
        }
    }

    #[cold]
    #[inline(never)]
    fn log_fault(&self, func: &str, notice: &str) {
        self.log
            .log_in(Status::OK, Category::Faults, &format!("{func}: {notice}"));
    }

    #[cold]
    #[inline(never)]
    fn log_notice(&self, func: &str, notice: &str) {
        self.log.log(Status::OK, &format!("{func}: {notice}"));
    }

    #[cold]
    #[inline(never)]
    fn trace_step(&self, func: &str, t: f64, h: f64) {
        self.log.trace(|| {
            format!("{func}(currentCommunicationPoint={t:?}, communicationStepSize={h:?})")
        });
    }

    /// Why `do_step`'s arguments are illegal, in the order it checks them.
    #[cold]
    #[inline(never)]
    fn refuse_step(&self, func: &str, t: f64, h: f64) -> Status {
        let now = self.fields.time;
        let end = t + h;
        let msg = if !t.is_finite() {
            format!("currentCommunicationPoint {t} is not finite")
        } else if !(h > 0.0 && h.is_finite()) {
            format!("communicationStepSize must be > 0 and finite, got {h:?}")
        } else if !times_match(t, now, h) {
            format!(
                "currentCommunicationPoint {t:?} does not match the FMU's time {now:?} (difference {:e}); \
                 a step must start where the previous one ended",
                t - now
            )
        } else if end == t {
            format!("communicationStepSize {h:e} is too small to advance the time {t:?}")
        } else {
            let stop = self.fields.stop_time.unwrap_or(f64::NAN);
            format!(
                "a step from {t:?} by {h:?} would end after the stop time {stop:?} set in {}",
                self.face.setup_experiment
            )
        };
        self.error(func, &msg)
    }

    /// A step the model could not complete: Discard (the FMU terminates,
    /// LastSuccessfulTime stays at `t`) or Error.
    #[cold]
    #[inline(never)]
    fn step_failed(&mut self, func: &str, t: f64, e: StepError) -> Status {
        match e {
            StepError::Discard(msg) => {
                self.fields.time = t;
                self.fields.last_successful_time = t;
                self.fields.terminated = true;
                self.fields.state = FmiState::StepFailed;
                self.log.log(
                    Status::Discard,
                    &format!(
                        "{func}: step from {t:?} discarded, the FMU has terminated ({}): {msg}",
                        (self.face.discard_note)(t)
                    ),
                );
                Status::Discard
            }
            StepError::Error(msg) => self.error(func, &msg),
        }
    }

    // ----- unsupported ------------------------------------------------------

    /// A function this FMU exports but does not provide (the capability
    /// flags say so): Status::Error with the reason.
    pub fn unsupported(&self, func: &str, allowed: States, why: &str) -> Status {
        if let Err(s) = self.check(func, allowed) {
            return s;
        }
        self.error(func, why)
    }
}

#[cfg(test)]
mod tests {
    use super::times_match;

    /// The form with f64::max/min this replaced, for the test below.
    fn times_match_nan_aware(a: f64, b: f64, h: f64) -> bool {
        let scale = a.abs().max(b.abs());
        let tol = (1e-9 * scale)
            .min(1e-3 * h)
            .max(16.0 * f64::EPSILON * scale);
        (a - b).abs() <= tol
    }

    #[test]
    fn plain_comparisons_decide_like_the_nan_aware_form() {
        let special = [
            0.0,
            -0.0,
            1e-300,
            1e-3,
            8.0,
            8.0 + 1e-12,
            -3.5,
            1e300,
            f64::INFINITY,
            f64::NEG_INFINITY,
            f64::NAN,
        ];
        let mut s = 0x2545_F491_4F6C_DD1D_u64;
        let mut next = || {
            s ^= s << 13;
            s ^= s >> 7;
            s ^= s << 17;
            f64::from_bits(s)
        };
        for _ in 0..200_000 {
            let a = next();
            // Near a, exactly a, or anything.
            let b = match a.to_bits() % 3 {
                0 => a,
                1 => a * (1.0 + 1e-10 * (next().to_bits() % 100) as f64),
                _ => next(),
            };
            let h = next().abs();
            assert_eq!(
                times_match(a, b, h),
                times_match_nan_aware(a, b, h),
                "{a:e} {b:e} {h:e}"
            );
        }
        for a in special {
            for b in special {
                for h in special {
                    assert_eq!(
                        times_match(a, b, h),
                        times_match_nan_aware(a, b, h),
                        "{a:e} {b:e} {h:e}"
                    );
                }
            }
        }
    }

    #[test]
    fn communication_point_tolerance_is_relative() {
        assert!(times_match(0.0, 0.0, 1e-3));
        assert!(
            !times_match(0.0, 1e-300, 1e-3),
            "no absolute floor at t = 0"
        );
        // Accumulated t += h versus k * h.
        let h = 1e-3;
        let mut acc: f64 = 0.0;
        for _ in 0..100_000 {
            acc += h;
        }
        let exact = 100_000.0 * h;
        assert!(
            (acc - exact).abs() > 0.0,
            "the test needs a rounding difference"
        );
        assert!(times_match(acc, exact, h));
        // One ulp apart always matches.
        let t = 12345.678;
        assert!(times_match(t, f64::from_bits(t.to_bits() + 1), 1e-3));
        // Small steps stay checkable: a skipped step of 1e-9 at t = 1 is refused.
        assert!(!times_match(1.0, 1.0 + 1e-9, 1e-9));
        assert!(times_match(1.0, 1.0 + 1e-13, 1e-9));
        // An absolute 1e-5 would accept this; a relative check does not.
        assert!(!times_match(1e-6, 2e-6, 1e-6));
        // Large times: rounding-sized differences pass.
        assert!(times_match(1e6, 1e6 + 1e-9, 1e-3));
        assert!(!times_match(1e6, 1e6 + 1e-3, 1e-3));
    }
}
