//! The status every FMI function returns. FMI 2.0 (fmi2Status) and FMI 3.0
//! (fmi3Status) give OK, Warning, Discard, Error and Fatal the same values
//! 0 to 4, so one `repr(C)` enum is the return type of both faces and no
//! conversion runs per call. Pending (5) exists in FMI 2.0 only; the layer
//! never returns it (every step is synchronous).

/// Only ever produced by this crate, so a Rust enum is safe in the ABI;
/// `repr(C)` gives it the size of a C enum.
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord)]
pub enum Status {
    OK = 0,
    Warning = 1,
    Discard = 2,
    Error = 3,
    Fatal = 4,
    Pending = 5,
}
