//! What distinguishes the ABI faces inside the shared runtime. Each face
//! (fmi2, fmi3) defines one `Face`; the runtime (`instance`, `access`,
//! `abi`) reads it and knows no face otherwise.

use super::model::VarType;
use super::state_machine::{FmiState, Table};

/// One face of the runtime: the
/// calling-sequence table, the names the standard gives to states and
/// functions in messages, and the instance magic (so an instance of one face
/// passed to the other face's functions is refused like a foreign pointer).
pub struct Face {
    /// "2.0", "3.0".
    pub version: &'static str,
    /// First field of every instance of this face, checked before a
    /// component pointer is used, so a stale or foreign pointer is refused
    /// instead of misread (best effort: it cannot make a dangling pointer safe).
    pub magic: u64,
    pub table: Table,
    pub state_name: fn(FmiState) -> &'static str,
    /// The standard's name of a variable type (Real / Float64, ...).
    pub type_name: fn(VarType) -> &'static str,
    /// The value reference of the independent variable `time`, if this
    /// face's modelDescription declares one (FMI 3.0 requires exactly one;
    /// FMI 2.0 has none). Reading it gives the FMU's time.
    pub time_vr: Option<u32>,
    /// The function that frees an instance (for the message after Fatal).
    pub free_instance: &'static str,
    /// The function that sets the start and stop time (for messages).
    pub setup_experiment: &'static str,
    /// The headers' names of the value-reference and value arrays of
    /// Get/Set (vr, value / valueReferences, values), for messages.
    pub array_args: (&'static str, &'static str),
    /// The headers' name of the number of value references (nvr /
    /// nValueReferences), for messages.
    pub count_arg: &'static str,
    /// The headers' name of the FMU-state argument (FMUstate / FMUState).
    pub fmu_state_arg: &'static str,
    /// What the standard calls the model's identity string (GUID /
    /// instantiationToken; the same string in both versions).
    pub id_name: &'static str,
    /// How the importer learns, after a discarded step, that the FMU has
    /// terminated and where the last good step ended (`{t}` is replaced).
    pub discard_note: fn(f64) -> String,
}
