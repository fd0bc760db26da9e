//! The C boundary both faces share: checking an instance pointer, running
//! a call under the panic guard and the error policy, and turning C arrays
//! into slices only after checking them. Each face's exports are one call
//! into these with its own `Face`.
//!
//! Policy, for every function of every face:
//! * a NULL or foreign instance (or one of the other face) gets Error
//!   (nothing to log to);
//! * nvr == 0 is OK before any pointer check;
//! * a panic becomes Fatal with a logged message, and the instance goes to
//!   Fatal, where only FreeInstance is allowed;
//! * a function that returns Error moves the instance to the Error state.
#![allow(clippy::missing_safety_doc)]

use std::any::Any;
use std::os::raw::c_void;
use std::panic::{catch_unwind, AssertUnwindSafe};
use std::ptr;

use super::face::Face;
use super::guid::guid;
use super::instance::Instance;
use super::logging::Logger;
use super::model::ModelInfo;
use super::state_machine::FmiState;
use super::status::Status;
use super::variables::VrIndex;

// ----- the boundary ----------------------------------------------------------

/// The instance behind a component pointer, if it looks like one of this
/// face's.
pub unsafe fn instance_ptr(face: &Face, c: *mut c_void) -> Option<*mut Instance> {
    if c.is_null() {
        return None;
    }
    let p = c as *mut Instance;
    // Read only the first word (`Instance` is repr(C), the magic comes
    // first): no reference to a whole `Instance` exists before it checks out.
    if !p.is_aligned() || ptr::read(c as *const u64) != face.magic {
        return None;
    }
    Some(p)
}

pub fn panic_message(payload: &(dyn Any + Send)) -> String {
    if let Some(s) = payload.downcast_ref::<&str>() {
        (*s).to_string()
    } else if let Some(s) = payload.downcast_ref::<String>() {
        s.clone()
    } else {
        "unknown panic payload".to_string()
    }
}

/// Run `f` on the instance behind `c` with the error and panic policy of
/// this module.
#[inline]
pub unsafe fn with_instance(
    face: &Face,
    c: *mut c_void,
    func: &'static str,
    f: impl FnOnce(&mut Instance) -> Status,
) -> Status {
    let Some(p) = instance_ptr(face, c) else {
        return Status::Error;
    };
    let result = catch_unwind(AssertUnwindSafe(|| f(&mut *p)));
    // The closure's borrow has ended, whether it returned or unwound.
    let inst = &mut *p;
    match result {
        Ok(status) => {
            if status == Status::Error
                && !matches!(inst.fields.state, FmiState::Fatal | FmiState::StartAndEnd)
            {
                inst.fields.state = FmiState::Error;
            }
            status
        }
        Err(payload) => panicked(inst, func, payload),
    }
}

/// A caught panic: the instance goes to Fatal, with a logged message.
#[cold]
#[inline(never)]
fn panicked(inst: &mut Instance, func: &str, payload: Box<dyn Any + Send>) -> Status {
    inst.fields.state = FmiState::Fatal;
    let msg = panic_message(payload.as_ref());
    let _ = catch_unwind(AssertUnwindSafe(|| {
        inst.log.log(
            Status::Fatal,
            &format!(
                "{func}: internal error (Rust panic: {msg}); the instance is unusable, only {} is allowed",
                inst.face.free_instance
            ),
        );
        drop(payload);
    }));
    Status::Fatal
}

/// True when `p` and `q` can be read as C arrays of `n > 0` elements of
/// `T` and `U`: not NULL, aligned, and not longer than a Rust slice may
/// be. The tests `slice_in` makes, as one expression (the length bound of
/// the larger element for both, so at most stricter): a call that fails
/// here goes to the checked path, which names what is wrong.
#[inline(always)]
fn arrays_fit<T, U>(p: *const T, q: *const U, n: usize) -> bool {
    let limit = isize::MAX as usize
        / std::mem::size_of::<T>()
            .max(std::mem::size_of::<U>())
            .max(1);
    n != 0 && n <= limit && !p.is_null() && !q.is_null() && p.is_aligned() && q.is_aligned()
}

// ----- the per-step Get and Set -------------------------------------------------
//
// A closed loop's Get and Set touch only inputs and outputs, in a state that
// allows them, with no trace on. `get_reals` and `set_reals` answer exactly
// that case in a few loads and tests (`Instance::get_signals`,
// `Instance::set_inputs`) and send every other call, whole, to the checked
// path (`get_values`, `set_values`), which finds the same answer or says
// why. Both run under the same panic guard.

/// fmi2GetReal, fmi3GetFloat64.
#[inline(always)]
pub unsafe fn get_reals(
    face: &'static Face,
    c: *mut c_void,
    func: &'static str,
    vr: *const u32,
    nvr: usize,
    value: *mut f64,
    n_values: usize,
) -> Status {
    if let Some(p) = instance_ptr(face, c) {
        if n_values == nvr && arrays_fit(vr, value, nvr) {
            let vrs = std::slice::from_raw_parts(vr, nvr);
            let out = std::slice::from_raw_parts_mut(value, nvr);
            if let Some(s) = per_step(p, func, |inst| {
                inst.get_signals(face.table.get_values, vrs, out)
            }) {
                return s;
            }
        }
    }
    get_values(face, c, func, vr, nvr, value, n_values, Instance::get_real)
}

/// fmi2SetReal, fmi3SetFloat64.
#[inline(always)]
pub unsafe fn set_reals(
    face: &'static Face,
    c: *mut c_void,
    func: &'static str,
    vr: *const u32,
    nvr: usize,
    value: *const f64,
    n_values: usize,
) -> Status {
    if let Some(p) = instance_ptr(face, c) {
        if n_values == nvr && arrays_fit(vr, value, nvr) {
            let vrs = std::slice::from_raw_parts(vr, nvr);
            let values = std::slice::from_raw_parts(value, nvr);
            if let Some(s) = per_step(p, func, |inst| {
                inst.set_inputs(face.table.set_values, vrs, values)
            }) {
                return s;
            }
        }
    }
    set_values(face, c, func, vr, nvr, value, n_values, Instance::set_real)
}

/// Run a per-step fast path under the panic guard: Some(OK) when it
/// answered the call, None when it declined (the caller takes the checked
/// path), Some(Fatal) when it panicked.
#[inline(always)]
unsafe fn per_step(
    p: *mut Instance,
    func: &str,
    fast: impl FnOnce(&mut Instance) -> bool,
) -> Option<Status> {
    match catch_unwind(AssertUnwindSafe(|| fast(&mut *p))) {
        Ok(true) => Some(Status::OK),
        Ok(false) => None,
        Err(payload) => Some(panicked(&mut *p, func, payload)),
    }
}

/// A C array the importer passes in, as a slice. Inlined into every
/// Get/Set: two tests on the legal path, the messages out of line.
#[inline(always)]
pub unsafe fn slice_in<'a, T>(
    inst: &Instance,
    func: &str,
    what: &str,
    p: *const T,
    n: usize,
) -> Result<&'a [T], Status> {
    if p.is_null() || !p.is_aligned() || n > isize::MAX as usize / std::mem::size_of::<T>().max(1) {
        return Err(bad_array(inst, func, what, p.is_null(), n));
    }
    Ok(std::slice::from_raw_parts(p, n))
}

#[cold]
#[inline(never)]
fn bad_array(inst: &Instance, func: &str, what: &str, null: bool, n: usize) -> Status {
    if null {
        inst.error(func, &format!("{what} must not be NULL (length {n})"))
    } else {
        inst.error(
            func,
            &format!("{what} is not a valid array of {n} elements"),
        )
    }
}

/// The category names of fmi2SetDebugLogging / fmi3SetDebugLogging (an
/// array of C strings, none when n = 0); a NULL entry stays `None` for
/// `Instance::set_debug_logging` to refuse by name.
pub unsafe fn category_names<'a>(
    inst: &Instance,
    func: &str,
    p: *const *const std::os::raw::c_char,
    n: usize,
) -> Result<Vec<Option<&'a std::ffi::CStr>>, Status> {
    let names: &[*const std::os::raw::c_char] = if n == 0 {
        &[]
    } else {
        slice_in(inst, func, "categories", p, n)?
    };
    Ok(names
        .iter()
        .map(|&c| (!c.is_null()).then(|| std::ffi::CStr::from_ptr(c)))
        .collect())
}

/// A C array the FMU writes into, as a slice.
#[inline(always)]
pub unsafe fn slice_out<'a, T>(
    inst: &Instance,
    func: &str,
    what: &str,
    p: *mut T,
    n: usize,
) -> Result<&'a mut [T], Status> {
    slice_in(inst, func, what, p as *const T, n)?;
    Ok(std::slice::from_raw_parts_mut(p, n))
}

/// A single out-parameter: None if NULL or misaligned.
pub unsafe fn opt_mut<'a, T>(p: *mut T) -> Option<&'a mut T> {
    if p.is_null() || !p.is_aligned() {
        None
    } else {
        Some(&mut *p)
    }
}

/// A Get of scalars: `n_values` must equal `nvr` (FMI 3.0's nValues; FMI
/// 2.0 passes nvr). Out of line: the per-step Get (`get_reals`) falls back
/// to it.
#[allow(clippy::too_many_arguments)]
#[inline]
pub unsafe fn get_values<T>(
    face: &Face,
    c: *mut c_void,
    func: &'static str,
    vr: *const u32,
    nvr: usize,
    value: *mut T,
    n_values: usize,
    get: fn(&mut Instance, &str, &[u32], &mut [T]) -> Status,
) -> Status {
    with_instance(face, c, func, |inst| {
        if let Err(s) = inst.check(func, inst.face.table.get_values) {
            return s;
        }
        if n_values != nvr {
            return inst.error(func, &format!("nValues = {n_values} but {nvr} value references are given: every variable of this FMU is a scalar"));
        }
        if nvr == 0 {
            return Status::OK;
        }
        let vrs = match slice_in(inst, func, inst.face.array_args.0, vr, nvr) {
            Ok(v) => v,
            Err(s) => return s,
        };
        let out = match slice_out(inst, func, inst.face.array_args.1, value, nvr) {
            Ok(v) => v,
            Err(s) => return s,
        };
        get(inst, func, vrs, out)
    })
}

/// A Set of scalars, like `get_values`.
#[allow(clippy::too_many_arguments)]
#[inline]
pub unsafe fn set_values<T>(
    face: &Face,
    c: *mut c_void,
    func: &'static str,
    vr: *const u32,
    nvr: usize,
    value: *const T,
    n_values: usize,
    set: fn(&mut Instance, &str, &[u32], &[T]) -> Status,
) -> Status {
    with_instance(face, c, func, |inst| {
        if let Err(s) = inst.check(func, inst.face.table.set_values) {
            return s;
        }
        if n_values != nvr {
            return inst.error(func, &format!("nValues = {n_values} but {nvr} value references are given: every variable of this FMU is a scalar"));
        }
        if nvr == 0 {
            return Status::OK;
        }
        let vrs = match slice_in(inst, func, inst.face.array_args.0, vr, nvr) {
            Ok(v) => v,
            Err(s) => return s,
        };
        let values = match slice_in(inst, func, inst.face.array_args.1, value, nvr) {
            Ok(v) => v,
            Err(s) => return s,
        };
        set(inst, func, vrs, values)
    })
}

// ----- instantiation ----------------------------------------------------------

/// The model whose GUID (FMI 2.0) or instantiation token (FMI 3.0, the same
/// string) is `wanted`; Err names what this binary provides.
pub fn find_model(
    models: &[&'static ModelInfo],
    id_name: &str,
    wanted: &[u8],
) -> Result<&'static ModelInfo, String> {
    match models.iter().find(|m| guid(m).as_bytes() == wanted) {
        Some(&info) => Ok(info),
        None => {
            let offered: Vec<String> = models
                .iter()
                .map(|m| format!("{} {}", m.model_identifier, guid(m)))
                .collect();
            Err(format!(
                "unknown {id_name} \"{}\": it does not match the modelDescription.xml this binary was built with (this binary provides: {})",
                String::from_utf8_lossy(wanted),
                if offered.is_empty() { "no models".to_string() } else { offered.join(", ") }
            ))
        }
    }
}

/// A new instance of `info` for `face`, after the face has checked its own
/// arguments. Err if the variable table is inconsistent.
pub fn create_instance(
    face: &'static Face,
    func: &str,
    info: &'static ModelInfo,
    log: Logger,
    resource_location: Option<String>,
    resource_path: Option<String>,
) -> Result<Instance, (Logger, String)> {
    let index = match VrIndex::build((info.variables)()) {
        Ok(i) => i,
        Err(msg) => {
            return Err((
                log,
                format!(
                    "the variable table of {} is inconsistent: {msg}",
                    info.model_identifier
                ),
            ))
        }
    };
    let model = (info.instantiate)();
    log.event(|| {
        format!(
            "{func}: instance of {} created (FMI {}, GUID {})",
            info.model_identifier,
            face.version,
            guid(info)
        )
    });
    Ok(Instance::new(
        face,
        info,
        guid(info),
        index,
        log,
        resource_location,
        resource_path,
        model,
    ))
}
