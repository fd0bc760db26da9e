//! Checks for state restored from bytes (a deserialized FMU state).
//!
//! A restored object is never trusted as a whole: each type rebuilds its
//! derived fields from its validated parameters (a fresh build) and adopts
//! only its dynamic fields from the bytes (`adopt`), each checked here to
//! be a value the type's own steps can produce. Errors name the field.

use crate::prelude::*;

/// Every value finite.
pub fn finite(what: &str, values: &[f64]) -> Result<(), String> {
    match values.iter().find(|v| !v.is_finite()) {
        None => Ok(()),
        Some(v) => Err(format!("{what} holds {v:?}, not a finite number")),
    }
}
