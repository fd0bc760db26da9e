//! One FMU instance: everything the layer keeps between calls, and the
//! behaviour of every FMI function once the C arguments have been turned
//! into Rust values by `exports`. Nothing here knows what the model computes.
//!
//! Error policy: every function that returns fmi2Error has logged why
//! (naming the function, and for an illegal call the state). `exports` then
//! moves the instance to the Error state, in which FMI 2.0 section 2.1.3
//! only allows reset, terminate, restoring an FMU state, reading values for
//! debugging, and freeing.

use std::ffi::CStr;

use super::fmi2::types::*;
use super::logging::Logger;
use super::model::{Model, ModelInfo, StepError, VarType, Variability, Variable};
use super::state_machine::{self as sm, FmiState, States};
use super::variables::{type_name, VrIndex};

/// First field of every instance, checked before a component pointer is
/// used, so a stale or foreign pointer is refused instead of misread (best
/// effort: it cannot make a dangling pointer safe).
pub const INSTANCE_MAGIC: u64 = u64::from_le_bytes(*b"ehaFMU2i");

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
    pub info: &'static ModelInfo,
    pub guid: &'static str,
    pub index: VrIndex,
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
pub fn times_match(a: f64, b: f64, h: f64) -> bool {
    let scale = a.abs().max(b.abs());
    let tol = (1e-9 * scale)
        .min(1e-3 * h)
        .max(16.0 * f64::EPSILON * scale);
    (a - b).abs() <= tol
}

impl Instance {
    pub fn new(
        info: &'static ModelInfo,
        guid: &'static str,
        index: VrIndex,
        log: Logger,
        resource_location: Option<String>,
        resource_path: Option<String>,
        model: Box<dyn Model>,
    ) -> Instance {
        Instance {
            magic: INSTANCE_MAGIC,
            info,
            guid,
            index,
            log,
            resource_location,
            resource_path,
            fields: LayerFields::after_instantiate(),
            model,
        }
    }

    /// Called by fmi2FreeInstance just before the memory is released.
    pub fn invalidate(&mut self) {
        self.magic = 0;
    }

    pub fn state(&self) -> FmiState {
        self.fields.state
    }

    /// Log `func: msg` as an error and return fmi2Error.
    pub fn error(&self, func: &str, msg: &str) -> fmi2Status {
        self.log.log(fmi2Error, &format!("{func}: {msg}"));
        fmi2Error
    }

    /// Refuse a call that is not legal in the current state.
    pub fn check(&self, func: &str, allowed: States) -> Result<(), fmi2Status> {
        let state = self.fields.state;
        if state == FmiState::Fatal {
            self.log.log(
                fmi2Fatal,
                &format!("{func}: the instance is unusable after a fatal error; only fmi2FreeInstance is allowed"),
            );
            return Err(fmi2Fatal);
        }
        if allowed.contains(state) {
            Ok(())
        } else {
            Err(self.error(
                func,
                &format!("illegal call sequence in state {}", state.name()),
            ))
        }
    }

    fn lookup(&self, func: &str, vr: u32, ty: VarType) -> Result<&'static Variable, fmi2Status> {
        match self.index.get(vr) {
            Some(v) if v.ty == ty => Ok(v),
            Some(v) => Err(self.error(
                func,
                &format!(
                    "variable \"{}\" (vr={vr}) is {}, not {}",
                    v.name,
                    type_name(v.ty),
                    type_name(ty)
                ),
            )),
            None => Err(self.error(func, &format!("unknown value reference {vr}"))),
        }
    }

    // ----- life cycle -------------------------------------------------------

    pub fn set_debug_logging(&mut self, logging_on: bool, names: &[Option<&CStr>]) -> fmi2Status {
        const F: &str = "fmi2SetDebugLogging";
        if let Err(s) = self.check(F, sm::SET_DEBUG_LOGGING) {
            return s;
        }
        match self.log.set_debug_logging(logging_on, names) {
            Ok(()) => fmi2OK,
            Err(msg) => self.error(F, &msg),
        }
    }

    pub fn setup_experiment(
        &mut self,
        tolerance: Option<f64>,
        start_time: f64,
        stop_time: Option<f64>,
    ) -> fmi2Status {
        const F: &str = "fmi2SetupExperiment";
        if let Err(s) = self.check(F, sm::SETUP_EXPERIMENT) {
            return s;
        }
        self.log.trace(|| {
            let opt = |x: Option<f64>| x.map_or("undefined".to_string(), |v| format!("{v:?}"));
            format!(
                "{F}(tolerance={}, startTime={start_time:?}, stopTime={})",
                opt(tolerance),
                opt(stop_time)
            )
        });
        if !start_time.is_finite() {
            return self.error(F, &format!("startTime {start_time} is not finite"));
        }
        if let Some(stop) = stop_time {
            if !stop.is_finite() || stop < start_time {
                return self.error(
                    F,
                    &format!("stopTime {stop} must be finite and >= startTime {start_time}"),
                );
            }
        }
        self.fields.tolerance = tolerance;
        self.fields.start_time = start_time;
        self.fields.stop_time = stop_time;
        self.fields.time = start_time;
        self.fields.last_successful_time = start_time;
        fmi2OK
    }

    pub fn enter_initialization_mode(&mut self) -> fmi2Status {
        const F: &str = "fmi2EnterInitializationMode";
        if let Err(s) = self.check(F, sm::ENTER_INITIALIZATION_MODE) {
            return s;
        }
        self.fields.state = FmiState::InitializationMode;
        self.fields.time = self.fields.start_time;
        self.log.event(|| {
            format!(
                "{F}: entered initialization mode at t = {:?}",
                self.fields.start_time
            )
        });
        fmi2OK
    }

    pub fn exit_initialization_mode(&mut self) -> fmi2Status {
        const F: &str = "fmi2ExitInitializationMode";
        if let Err(s) = self.check(F, sm::EXIT_INITIALIZATION_MODE) {
            return s;
        }
        let t0 = self.fields.start_time;
        match self.model.exit_initialization(t0) {
            Ok(()) => {
                self.fields.state = FmiState::StepComplete;
                self.fields.time = t0;
                self.fields.last_successful_time = t0;
                self.fields.terminated = false;
                self.log.event(|| format!("{F}: initialized at t = {t0:?}"));
                // FMI 2.0 section 2.1.3: fmi2Warning means "the logger was
                // called with a warning, the computation can continue".
                self.log_model_warnings(F)
            }
            Err(msg) => self.error(F, &msg),
        }
    }

    pub fn terminate(&mut self) -> fmi2Status {
        const F: &str = "fmi2Terminate";
        if let Err(s) = self.check(F, sm::TERMINATE) {
            return s;
        }
        self.fields.state = FmiState::Terminated;
        self.log
            .event(|| format!("{F}: terminated at t = {:?}", self.fields.time));
        fmi2OK
    }

    /// Back to Instantiated with every start value: a fresh model, the
    /// layer's fields as after fmi2Instantiate. Callbacks, name, resource
    /// location and logging settings stay (FMI 2.0 section 2.1.6).
    pub fn reset(&mut self) -> fmi2Status {
        const F: &str = "fmi2Reset";
        if let Err(s) = self.check(F, sm::RESET) {
            return s;
        }
        self.model = (self.info.instantiate)();
        self.fields = LayerFields::after_instantiate();
        self.log.event(|| format!("{F}: reset to the start values"));
        fmi2OK
    }

    // ----- values -----------------------------------------------------------

    pub fn get_real(&mut self, vrs: &[u32], out: &mut [f64]) -> fmi2Status {
        const F: &str = "fmi2GetReal";
        if let Err(s) = self.check(F, sm::GET_VALUES) {
            return s;
        }
        for (&vr, slot) in vrs.iter().zip(out.iter_mut()) {
            if let Err(s) = self.lookup(F, vr, VarType::Real) {
                return s;
            }
            *slot = self.model.get_real(vr);
        }
        self.log.trace(|| format!("{F}(vr={vrs:?}) -> {out:?}"));
        fmi2OK
    }

    pub fn get_integer(&mut self, vrs: &[u32], out: &mut [fmi2Integer]) -> fmi2Status {
        const F: &str = "fmi2GetInteger";
        if let Err(s) = self.check(F, sm::GET_VALUES) {
            return s;
        }
        for (&vr, slot) in vrs.iter().zip(out.iter_mut()) {
            if let Err(s) = self.lookup(F, vr, VarType::Integer) {
                return s;
            }
            *slot = self.model.get_integer(vr);
        }
        self.log.trace(|| format!("{F}(vr={vrs:?}) -> {out:?}"));
        fmi2OK
    }

    pub fn get_boolean(&mut self, vrs: &[u32], out: &mut [fmi2Boolean]) -> fmi2Status {
        const F: &str = "fmi2GetBoolean";
        if let Err(s) = self.check(F, sm::GET_VALUES) {
            return s;
        }
        for (&vr, slot) in vrs.iter().zip(out.iter_mut()) {
            if let Err(s) = self.lookup(F, vr, VarType::Boolean) {
                return s;
            }
            *slot = if self.model.get_boolean(vr) {
                fmi2True
            } else {
                fmi2False
            };
        }
        self.log.trace(|| format!("{F}(vr={vrs:?}) -> {out:?}"));
        fmi2OK
    }

    /// There are no String variables: any reference is unknown or of
    /// another type.
    pub fn get_string(&mut self, vrs: &[u32]) -> fmi2Status {
        self.no_strings("fmi2GetString", sm::GET_VALUES, vrs)
    }

    pub fn set_string(&mut self, vrs: &[u32]) -> fmi2Status {
        self.no_strings("fmi2SetString", sm::SET_VALUES, vrs)
    }

    fn no_strings(&mut self, func: &str, allowed: States, vrs: &[u32]) -> fmi2Status {
        if let Err(s) = self.check(func, allowed) {
            return s;
        }
        let Some(&vr) = vrs.first() else {
            return fmi2OK;
        };
        match self.index.get(vr) {
            Some(v) => self.error(
                func,
                &format!(
                    "variable \"{}\" (vr={vr}) is {}, not String",
                    v.name,
                    type_name(v.ty)
                ),
            ),
            None => self.error(
                func,
                &format!("unknown value reference {vr} (this FMU has no String variables)"),
            ),
        }
    }

    /// First pass of every Set*: all references known, of the right type and
    /// settable now, so an invalid array changes nothing.
    /// Ok(true) when a tunable parameter is among `vrs` (see `after_set`).
    fn check_settable(&self, func: &str, vrs: &[u32], ty: VarType) -> Result<bool, fmi2Status> {
        self.check(func, sm::SET_VALUES)?;
        let state = self.fields.state;
        let mut tunable = false;
        for &vr in vrs {
            let var = self.lookup(func, vr, ty)?;
            tunable |= var.variability == Variability::Tunable;
            if let Err(why) = sm::may_set(var, state) {
                return Err(self.error(
                    func,
                    &format!(
                        "cannot set \"{}\" (vr={vr}) in state {}: it {why}",
                        var.name,
                        state.name()
                    ),
                ));
            }
        }
        Ok(tunable)
    }

    fn model_result(&self, func: &str, r: Result<(), String>) -> Result<(), fmi2Status> {
        r.map_err(|msg| self.error(func, &msg))
    }

    /// Log the warnings the model has collected, each with fmi2Warning in
    /// logStatusWarning and prefixed by `func`; fmi2Warning if there were
    /// any, else fmi2OK. Allocates nothing when there are none.
    fn log_model_warnings(&mut self, func: &str) -> fmi2Status {
        let warnings = self.model.take_warnings();
        if warnings.is_empty() {
            return fmi2OK;
        }
        for w in &warnings {
            self.log.log(fmi2Warning, &format!("{func}: {w}"));
        }
        fmi2Warning
    }

    /// After a successful Set*: report the model's warnings if a tunable
    /// parameter was among the variables set (a retune may have produced
    /// some); inputs and fixed parameters never do, so the per-step input
    /// path stays as it was.
    fn after_set(&mut self, func: &str, tunable: bool) -> fmi2Status {
        if tunable {
            self.log_model_warnings(func)
        } else {
            fmi2OK
        }
    }

    pub fn set_real(&mut self, vrs: &[u32], values: &[f64]) -> fmi2Status {
        const F: &str = "fmi2SetReal";
        let tunable = match self.check_settable(F, vrs, VarType::Real) {
            Ok(t) => t,
            Err(s) => return s,
        };
        self.log
            .trace(|| format!("{F}(vr={vrs:?}, value={values:?})"));
        for (&vr, &x) in vrs.iter().zip(values) {
            let r = self.model.set_real(vr, x);
            if let Err(s) = self.model_result(F, r) {
                return s;
            }
        }
        self.after_set(F, tunable)
    }

    pub fn set_integer(&mut self, vrs: &[u32], values: &[fmi2Integer]) -> fmi2Status {
        const F: &str = "fmi2SetInteger";
        let tunable = match self.check_settable(F, vrs, VarType::Integer) {
            Ok(t) => t,
            Err(s) => return s,
        };
        self.log
            .trace(|| format!("{F}(vr={vrs:?}, value={values:?})"));
        for (&vr, &x) in vrs.iter().zip(values) {
            let r = self.model.set_integer(vr, x);
            if let Err(s) = self.model_result(F, r) {
                return s;
            }
        }
        self.after_set(F, tunable)
    }

    pub fn set_boolean(&mut self, vrs: &[u32], values: &[fmi2Boolean]) -> fmi2Status {
        const F: &str = "fmi2SetBoolean";
        let tunable = match self.check_settable(F, vrs, VarType::Boolean) {
            Ok(t) => t,
            Err(s) => return s,
        };
        self.log
            .trace(|| format!("{F}(vr={vrs:?}, value={values:?})"));
        for (&vr, &x) in vrs.iter().zip(values) {
            // C truth: any non-zero int is true.
            let r = self.model.set_boolean(vr, x != fmi2False);
            if let Err(s) = self.model_result(F, r) {
                return s;
            }
        }
        self.after_set(F, tunable)
    }

    // ----- stepping ---------------------------------------------------------

    /// fmi2DoStep (FMI 2.0 section 4.2.2), always synchronous.
    ///
    /// A discarded step (the model cannot continue) returns fmi2Discard,
    /// sets Terminated = true, keeps LastSuccessfulTime at `t` and enters
    /// StepFailed, as the standard's state machine prescribes: from there the
    /// importer may read values and statuses, terminate, reset, restore an
    /// FMU state, or free; another fmi2DoStep is an illegal call (fmi2Error).
    pub fn do_step(&mut self, t: f64, h: f64) -> fmi2Status {
        const F: &str = "fmi2DoStep";
        if let Err(s) = self.check(F, sm::DO_STEP) {
            return s;
        }
        self.log
            .trace(|| format!("{F}(currentCommunicationPoint={t:?}, communicationStepSize={h:?})"));
        if !t.is_finite() {
            return self.error(F, &format!("currentCommunicationPoint {t} is not finite"));
        }
        if !(h > 0.0 && h.is_finite()) {
            return self.error(
                F,
                &format!("communicationStepSize must be > 0 and finite, got {h:?}"),
            );
        }
        let now = self.fields.time;
        if !times_match(t, now, h) {
            return self.error(
                F,
                &format!(
                    "currentCommunicationPoint {t:?} does not match the FMU's time {now:?} (difference {:e}); \
                     a step must start where the previous one ended",
                    t - now
                ),
            );
        }
        let end = t + h;
        if end == t {
            return self.error(
                F,
                &format!("communicationStepSize {h:e} is too small to advance the time {t:?}"),
            );
        }
        if let Some(stop) = self.fields.stop_time {
            if end > stop && !times_match(end, stop, h) {
                return self.error(
                    F,
                    &format!("a step from {t:?} by {h:?} would end after the stop time {stop:?} set in fmi2SetupExperiment"),
                );
            }
        }
        match self.model.do_step(t, h) {
            Ok(()) => {
                self.fields.time = end;
                self.fields.last_successful_time = end;
                fmi2OK
            }
            Err(StepError::Discard(msg)) => {
                self.fields.time = t;
                self.fields.last_successful_time = t;
                self.fields.terminated = true;
                self.fields.state = FmiState::StepFailed;
                self.log.log(
                    fmi2Discard,
                    &format!("{F}: step from {t:?} discarded, the FMU has terminated (fmi2Terminated = true, fmi2LastSuccessfulTime = {t:?}): {msg}"),
                );
                fmi2Discard
            }
            Err(StepError::Error(msg)) => self.error(F, &msg),
        }
    }

    // ----- status -----------------------------------------------------------

    /// A status this FMU cannot provide: fmi2Discard, which FMI 2.0 section
    /// 2.1.3 prescribes for "the slave is not able to return the required
    /// status information" (fmi2Error would end the instance over a query).
    #[allow(non_upper_case_globals)] // the standard's constant names
    fn status_unavailable(&self, func: &str, kind: fmi2StatusKind) -> fmi2Status {
        let why = match kind {
            fmi2DoStepStatus | fmi2PendingStatus => {
                "is only available while an asynchronous fmi2DoStep is pending, and this FMU never returns fmi2Pending"
            }
            fmi2LastSuccessfulTime => "is a Real status; use fmi2GetRealStatus",
            fmi2Terminated => "is a Boolean status; use fmi2GetBooleanStatus",
            _ => "is not a status kind of FMI 2.0",
        };
        self.log.log(
            fmi2Discard,
            &format!("{func}: status kind {} ({}) {why}", kind.name(), kind.0),
        );
        fmi2Discard
    }

    pub fn get_status(&self, kind: fmi2StatusKind, out: Option<&mut fmi2Status>) -> fmi2Status {
        const F: &str = "fmi2GetStatus";
        if let Err(s) = self.check(F, sm::GET_STATUS) {
            return s;
        }
        if out.is_none() {
            return self.error(F, "value must not be NULL");
        }
        self.status_unavailable(F, kind)
    }

    pub fn get_real_status(&self, kind: fmi2StatusKind, out: Option<&mut f64>) -> fmi2Status {
        const F: &str = "fmi2GetRealStatus";
        if let Err(s) = self.check(F, sm::GET_STATUS) {
            return s;
        }
        let Some(out) = out else {
            return self.error(F, "value must not be NULL");
        };
        if kind == fmi2LastSuccessfulTime {
            *out = self.fields.last_successful_time;
            fmi2OK
        } else {
            self.status_unavailable(F, kind)
        }
    }

    pub fn get_integer_status(
        &self,
        kind: fmi2StatusKind,
        out: Option<&mut fmi2Integer>,
    ) -> fmi2Status {
        const F: &str = "fmi2GetIntegerStatus";
        if let Err(s) = self.check(F, sm::GET_STATUS) {
            return s;
        }
        if out.is_none() {
            return self.error(F, "value must not be NULL");
        }
        self.status_unavailable(F, kind)
    }

    pub fn get_boolean_status(
        &self,
        kind: fmi2StatusKind,
        out: Option<&mut fmi2Boolean>,
    ) -> fmi2Status {
        const F: &str = "fmi2GetBooleanStatus";
        if let Err(s) = self.check(F, sm::GET_STATUS) {
            return s;
        }
        let Some(out) = out else {
            return self.error(F, "value must not be NULL");
        };
        if kind == fmi2Terminated {
            *out = if self.fields.terminated {
                fmi2True
            } else {
                fmi2False
            };
            fmi2OK
        } else {
            self.status_unavailable(F, kind)
        }
    }

    pub fn get_string_status(
        &self,
        kind: fmi2StatusKind,
        out: Option<&mut fmi2String>,
    ) -> fmi2Status {
        const F: &str = "fmi2GetStringStatus";
        if let Err(s) = self.check(F, sm::GET_STATUS) {
            return s;
        }
        if out.is_none() {
            return self.error(F, "value must not be NULL");
        }
        self.status_unavailable(F, kind)
    }

    // ----- unsupported ------------------------------------------------------

    /// A function this FMU exports but does not provide (the capability
    /// flags say so): fmi2Error with the reason.
    pub fn unsupported(&self, func: &str, allowed: States, why: &str) -> fmi2Status {
        if let Err(s) = self.check(func, allowed) {
            return s;
        }
        self.error(func, why)
    }

    pub fn cancel_step(&self) -> fmi2Status {
        const F: &str = "fmi2CancelStep";
        // Only the Fatal check: CancelStep is illegal in every state we have.
        if let Err(s) = self.check(F, sm::LIVE) {
            return s;
        }
        self.error(
            F,
            &format!(
                "illegal call sequence in state {}: no asynchronous step is in progress (fmi2DoStep never returns fmi2Pending)",
                self.fields.state.name()
            ),
        )
    }
}

#[cfg(test)]
mod tests {
    use super::times_match;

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
