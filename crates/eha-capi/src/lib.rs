//! The EHA controller-filters as a C library (`include/eha_controller.h`,
//! `libeha_controller.a`): the controller of the controller FMU, for
//! firmware and for other hosts.
//!
//! * a configuration holds the FMU's parameters by the FMU's names, with
//!   the same type checks (eha_core::params) and, when a controller is
//!   built from it, the same validation (ControllerFilter::new, as the
//!   FMU's exitInitializationMode);
//! * a controller executes one sample per `eha_controller_step`, as the
//!   FMU does at each sample instant of its grid: the same inputs (a
//!   measurement marked invalid is missing; marked valid it must be
//!   finite) and the same outputs, bit for bit (tests/c_example.rs);
//! * its state can be saved to bytes and restored (checked as the FMU
//!   checks a deserialized state: ControllerFilter::restored).
//!
//! Every function returns a status and, on error, writes a NUL-terminated
//! message naming what is wrong into the caller's buffer (truncated to its
//! length); NULL pointers are errors, never dereferenced; no panic crosses
//! the C boundary. A step allocates nothing.

use core::ffi::{c_char, CStr};
use core::panic::AssertUnwindSafe;
use eha_core::controller_filter::config::ControllerConfig;
use eha_core::controller_filter::{ControllerFilter, ControllerInputs, ControllerOutputs};
use eha_core::models::State;
use eha_core::params::{ParamTable, ParamValue};
use std::panic::catch_unwind;

/// The result of every call.
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum EhaStatus {
    Ok = 0,
    /// Nothing changed; the message says why.
    Error = 1,
    /// The controller diverged (u or its estimate stopped being finite): it
    /// keeps its previous outputs, as the FMU's fmi2Discard.
    Diverged = 2,
}

/// The inputs of one sample: the FMU's inputs, by the same names.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct EhaInputs {
    /// Measured position (m) and velocity (m/s).
    pub z_pos: f64,
    pub z_vel: f64,
    /// Whether each measurement is one; false: missing (the filter predicts
    /// only). A measurement marked valid must be finite.
    pub z_pos_valid: bool,
    pub z_vel_valid: bool,
    /// Measured acceleration (m/s^2), read only by algorithm 7.
    pub z_acc: f64,
    /// The desired state x_d (m, m/s, m/s^2), read with reference = 0.
    pub xd_pos: f64,
    pub xd_vel: f64,
    pub xd_acc: f64,
    /// The input applied with input_mode = external (rad/s).
    pub u_ext: f64,
}

/// The outputs of a sample: the FMU's outputs, by the same names.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct EhaOutputs {
    /// The pump speed command (rad/s).
    pub u: f64,
    /// The estimated state.
    pub xhat_pos: f64,
    pub xhat_vel: f64,
    pub xhat_acc: f64,
    /// The desired state of this sample.
    pub ref_pos: f64,
    pub ref_vel: f64,
    pub ref_acc: f64,
    /// The sliding variable.
    pub s: f64,
    /// The filter's gains.
    pub k_pos: f64,
    pub k_vel: f64,
    pub k_acc: f64,
    /// The fault status bits (0: healthy; docs/faults.md).
    pub fault: i32,
}

/// A configuration: the controller FMU's parameters at their start values.
pub struct EhaConfig {
    cfg: ControllerConfig,
}

/// A controller built from a configuration.
pub struct EhaController {
    cfg: ControllerConfig,
    core: ControllerFilter,
}

/// Write `msg` into the caller's buffer, NUL-terminated, truncated to fit
/// (at a character boundary).
fn report(error: *mut c_char, len: usize, msg: &str) {
    if error.is_null() || len == 0 {
        return;
    }
    let mut n = msg.len().min(len - 1);
    while !msg.is_char_boundary(n) {
        n -= 1;
    }
    // SAFETY: the caller gives a buffer of `len` bytes; n + 1 <= len.
    unsafe {
        core::ptr::copy_nonoverlapping(msg.as_ptr(), error.cast::<u8>(), n);
        *error.add(n) = 0;
    }
}

/// Run `f`, turning an error into its message and a panic into an error:
/// nothing unwinds into C.
fn guard(
    error: *mut c_char,
    len: usize,
    f: impl FnOnce() -> Result<EhaStatus, (EhaStatus, String)>,
) -> EhaStatus {
    match catch_unwind(AssertUnwindSafe(f)) {
        Ok(Ok(s)) => s,
        Ok(Err((s, msg))) => {
            report(error, len, &msg);
            s
        }
        Err(_) => {
            report(
                error,
                len,
                "internal error (a panic, caught): please report it",
            );
            EhaStatus::Error
        }
    }
}

fn fail(msg: impl Into<String>) -> (EhaStatus, String) {
    (EhaStatus::Error, msg.into())
}

/// A reference from a pointer, or an error naming the argument.
///
/// # Safety
/// `p` is NULL or points to a live `T`.
unsafe fn arg<'a, T>(p: *const T, what: &str) -> Result<&'a T, (EhaStatus, String)> {
    p.as_ref().ok_or_else(|| fail(format!("{what} is NULL")))
}

/// # Safety
/// `p` is NULL or points to a live `T` nothing else uses during the call.
unsafe fn arg_mut<'a, T>(p: *mut T, what: &str) -> Result<&'a mut T, (EhaStatus, String)> {
    p.as_mut().ok_or_else(|| fail(format!("{what} is NULL")))
}

/// # Safety
/// `name` is NULL or a NUL-terminated string.
unsafe fn name_of<'a>(name: *const c_char) -> Result<&'a str, (EhaStatus, String)> {
    if name.is_null() {
        return Err(fail("name is NULL"));
    }
    CStr::from_ptr(name)
        .to_str()
        .map_err(|_| fail("name is not UTF-8"))
}

fn outputs_of(o: &ControllerOutputs) -> EhaOutputs {
    EhaOutputs {
        u: o.u,
        xhat_pos: o.xhat[0],
        xhat_vel: o.xhat[1],
        xhat_acc: o.xhat[2],
        ref_pos: o.xd[0],
        ref_vel: o.xd[1],
        ref_acc: o.xd[2],
        s: o.s,
        k_pos: o.k[0],
        k_vel: o.k[1],
        k_acc: o.k[2],
        fault: o.fault,
    }
}

/// A new configuration at the controller FMU's start values (SSMCF);
/// NULL only if memory runs out. Free it with `eha_config_free`.
#[no_mangle]
pub extern "C" fn eha_config_new() -> *mut EhaConfig {
    catch_unwind(|| {
        Box::into_raw(Box::new(EhaConfig {
            cfg: ControllerConfig::default(),
        }))
    })
    .unwrap_or(core::ptr::null_mut())
}

/// Free a configuration (NULL: nothing).
///
/// # Safety
/// `config` is NULL or from `eha_config_new`, not freed before.
#[no_mangle]
pub unsafe extern "C" fn eha_config_free(config: *mut EhaConfig) {
    if !config.is_null() {
        drop(Box::from_raw(config));
    }
}

unsafe fn set(
    config: *mut EhaConfig,
    name: *const c_char,
    value: ParamValue,
    error: *mut c_char,
    error_len: usize,
) -> EhaStatus {
    guard(error, error_len, || {
        let c = arg_mut(config, "config")?;
        let name = name_of(name)?;
        c.cfg.set_by_name(name, value).map_err(fail)?;
        Ok(EhaStatus::Ok)
    })
}

/// Set a Real parameter by its FMU name (e.g. "Ts", "dob_gain"); an
/// unknown name, a parameter of another type or a non-finite value is an
/// error naming it. Ranges are checked by `eha_controller_new`.
///
/// # Safety
/// `config` from `eha_config_new`; `name` NUL-terminated; `error` NULL or
/// a buffer of `error_len` bytes.
#[no_mangle]
pub unsafe extern "C" fn eha_config_set_real(
    config: *mut EhaConfig,
    name: *const c_char,
    value: f64,
    error: *mut c_char,
    error_len: usize,
) -> EhaStatus {
    set(config, name, ParamValue::Real(value), error, error_len)
}

/// Set an Integer parameter by its FMU name (e.g. "algorithm").
///
/// # Safety
/// As `eha_config_set_real`.
#[no_mangle]
pub unsafe extern "C" fn eha_config_set_integer(
    config: *mut EhaConfig,
    name: *const c_char,
    value: i32,
    error: *mut c_char,
    error_len: usize,
) -> EhaStatus {
    set(config, name, ParamValue::Integer(value), error, error_len)
}

/// Set a Boolean parameter by its FMU name.
///
/// # Safety
/// As `eha_config_set_real`.
#[no_mangle]
pub unsafe extern "C" fn eha_config_set_boolean(
    config: *mut EhaConfig,
    name: *const c_char,
    value: bool,
    error: *mut c_char,
    error_len: usize,
) -> EhaStatus {
    set(config, name, ParamValue::Boolean(value), error, error_len)
}

/// A controller built from `config` (which stays the caller's), validated
/// as the FMU validates it when it leaves initialisation; NULL on error,
/// with the message. Free it with `eha_controller_free`.
///
/// # Safety
/// `config` from `eha_config_new`; `error` NULL or a buffer of
/// `error_len` bytes.
#[no_mangle]
pub unsafe extern "C" fn eha_controller_new(
    config: *const EhaConfig,
    error: *mut c_char,
    error_len: usize,
) -> *mut EhaController {
    let mut out = core::ptr::null_mut();
    guard(error, error_len, || {
        let c = arg(config, "config")?;
        let core = ControllerFilter::new(&c.cfg).map_err(|e| fail(e.to_string()))?;
        out = Box::into_raw(Box::new(EhaController {
            cfg: c.cfg.clone(),
            core,
        }));
        Ok(EhaStatus::Ok)
    });
    out
}

/// Free a controller (NULL: nothing).
///
/// # Safety
/// `controller` is NULL or from `eha_controller_new`, not freed before.
#[no_mangle]
pub unsafe extern "C" fn eha_controller_free(controller: *mut EhaController) {
    if !controller.is_null() {
        drop(Box::from_raw(controller));
    }
}

/// Execute one sample with `inputs`; `outputs` receives its outputs (on
/// Diverged: the previous ones, which the controller keeps).
///
/// # Safety
/// `controller` from `eha_controller_new`; `inputs`, `outputs` valid;
/// `error` NULL or a buffer of `error_len` bytes.
#[no_mangle]
pub unsafe extern "C" fn eha_controller_step(
    controller: *mut EhaController,
    inputs: *const EhaInputs,
    outputs: *mut EhaOutputs,
    error: *mut c_char,
    error_len: usize,
) -> EhaStatus {
    guard(error, error_len, || {
        let c = arg_mut(controller, "controller")?;
        let i = arg(inputs, "inputs")?;
        let o = arg_mut(outputs, "outputs")?;
        // As the FMU: a measurement marked invalid is missing (NaN, the
        // core's "predict only"); one marked valid must be finite.
        let measured = |v: f64, valid: bool, name: &str| {
            match (valid, v.is_finite()) {
            (true, true) => Ok(v),
            (false, _) => Ok(f64::NAN),
            (true, false) => Err(fail(format!(
                "input '{name}' = {v}: a measurement must be finite while {name}_valid is true (set {name}_valid = false for a missing measurement)"
            ))),
        }
        };
        let inputs = ControllerInputs {
            z_pos: measured(i.z_pos, i.z_pos_valid, "z_pos")?,
            z_vel: measured(i.z_vel, i.z_vel_valid, "z_vel")?,
            z_acc: i.z_acc,
            xd: State::new(i.xd_pos, i.xd_vel, i.xd_acc),
            u_ext: i.u_ext,
        };
        let r = c.core.step_with(&inputs).map(|_| ());
        *o = outputs_of(c.core.outputs());
        match r {
            Ok(()) => Ok(EhaStatus::Ok),
            Err(e) => Err((EhaStatus::Diverged, format!("controller diverged: {e:?}"))),
        }
    })
}

/// The controller's current outputs (before its first sample: those the
/// FMU reports after initialisation).
///
/// # Safety
/// `controller` from `eha_controller_new`; `outputs` valid.
#[no_mangle]
pub unsafe extern "C" fn eha_controller_outputs(
    controller: *const EhaController,
    outputs: *mut EhaOutputs,
) -> EhaStatus {
    guard(core::ptr::null_mut(), 0, || {
        let c = arg(controller, "controller")?;
        *arg_mut(outputs, "outputs")? = outputs_of(c.core.outputs());
        Ok(EhaStatus::Ok)
    })
}

/// The saved state: the configuration and the controller-filter.
fn encode(c: &EhaController) -> Result<Vec<u8>, (EhaStatus, String)> {
    postcard::to_allocvec(&(&c.cfg, &c.core)).map_err(|e| fail(format!("cannot save: {e}")))
}

/// The number of bytes `eha_controller_save` writes (0 on error).
///
/// # Safety
/// `controller` from `eha_controller_new`.
#[no_mangle]
pub unsafe extern "C" fn eha_controller_state_size(controller: *const EhaController) -> usize {
    let mut n = 0;
    guard(core::ptr::null_mut(), 0, || {
        n = encode(arg(controller, "controller")?)?.len();
        Ok(EhaStatus::Ok)
    });
    n
}

/// Save the controller's state into `buffer` (`length` bytes, at least
/// `eha_controller_state_size`); `written` receives the bytes written.
///
/// # Safety
/// `controller` from `eha_controller_new`; `buffer` NULL or `length`
/// bytes; `written` valid; `error` NULL or `error_len` bytes.
#[no_mangle]
pub unsafe extern "C" fn eha_controller_save(
    controller: *const EhaController,
    buffer: *mut u8,
    length: usize,
    written: *mut usize,
    error: *mut c_char,
    error_len: usize,
) -> EhaStatus {
    guard(error, error_len, || {
        let bytes = encode(arg(controller, "controller")?)?;
        let w = arg_mut(written, "written")?;
        if buffer.is_null() {
            return Err(fail("buffer is NULL"));
        }
        if length < bytes.len() {
            return Err(fail(format!(
                "buffer of {length} bytes: the state needs {} (eha_controller_state_size)",
                bytes.len()
            )));
        }
        core::ptr::copy_nonoverlapping(bytes.as_ptr(), buffer, bytes.len());
        *w = bytes.len();
        Ok(EhaStatus::Ok)
    })
}

/// Restore a state saved by `eha_controller_save` (this controller's or
/// another's): its configuration validated and the controller rebuilt from
/// it, adopting only the checked dynamic state, as the FMU restores an FMU
/// state. On error the controller is unchanged.
///
/// # Safety
/// `controller` from `eha_controller_new`; `buffer` `length` bytes;
/// `error` NULL or `error_len` bytes.
#[no_mangle]
pub unsafe extern "C" fn eha_controller_restore(
    controller: *mut EhaController,
    buffer: *const u8,
    length: usize,
    error: *mut c_char,
    error_len: usize,
) -> EhaStatus {
    guard(error, error_len, || {
        let c = arg_mut(controller, "controller")?;
        if buffer.is_null() {
            return Err(fail("buffer is NULL"));
        }
        let bytes = core::slice::from_raw_parts(buffer, length);
        let (cfg, core): (ControllerConfig, ControllerFilter) = postcard::from_bytes(bytes)
            .map_err(|e| fail(format!("the saved state is not valid: {e}")))?;
        eha_core::params::check_restored(&cfg)
            .map_err(|e| fail(format!("the saved state is not valid: {e}")))?;
        let core = ControllerFilter::restored(&cfg, &core)
            .map_err(|e| fail(format!("the saved state is not valid: {e}")))?;
        *c = EhaController { cfg, core };
        Ok(EhaStatus::Ok)
    })
}
