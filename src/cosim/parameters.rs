//! A scenario's parameter values for one FMU of the loop: each name of its
//! section ([controller], [load], [plant]) through the role's map, else the
//! FMU's own name; the variable must be a parameter or an input, and the
//! value of its type. The FMU engine sets them at initialisation
//! (master.rs); the SSP packager writes them as a parameter set
//! (ssp/scenario.rs), so both refuse the same scenarios with the same
//! message.

use super::connect::{FmuSpec, Role};
use super::description::{Description, Kind, Var};

/// A parameter value for one variable of an FMU.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Value {
    Real(f64),
    Integer(i32),
    Boolean(bool),
}

/// A TOML number as f64 (scenario files write 3 for 3.0).
pub fn number(v: &toml::Value) -> Option<f64> {
    v.as_float().or_else(|| v.as_integer().map(|i| i as f64))
}

/// The values of `table` resolved against the role's FMU, in the table's
/// order; an unknown name, a variable that cannot be set or a value of the
/// wrong type is an error naming the section, the FMU and the variable.
pub fn resolve<'a>(
    role: Role,
    spec: &FmuSpec,
    md: &'a Description,
    table: Option<&toml::Table>,
) -> Result<Vec<(&'a Var, Value)>, String> {
    let mut v = Vec::new();
    for (k, val) in table.into_iter().flatten() {
        let theirs = spec.map.get(k).map_or(k.as_str(), String::as_str);
        let what = || {
            format!(
                "[{}] {k}: {} FMU {}",
                role.name(),
                role.name(),
                spec.path.display()
            )
        };
        let var = md
            .var(theirs)
            .ok_or_else(|| format!("{}: has no variable '{theirs}'", what()))?;
        if !["parameter", "input", "structuralParameter"].contains(&var.causality.as_str()) {
            return Err(format!(
                "{}: '{theirs}' has causality {}: only parameters and inputs can be set",
                what(),
                var.causality
            ));
        }
        let x =
            match &var.kind {
                Kind::Real => Value::Real(number(val).ok_or_else(|| {
                    format!("{}: '{theirs}' is Real, {val} is not a number", what())
                })?),
                Kind::Integer => Value::Integer(
                    val.as_integer()
                        .and_then(|i| i32::try_from(i).ok())
                        .ok_or_else(|| {
                            format!("{}: '{theirs}' is Integer, {val} is not one", what())
                        })?,
                ),
                Kind::Boolean => Value::Boolean(val.as_bool().ok_or_else(|| {
                    format!("{}: '{theirs}' is Boolean, {val} is not one", what())
                })?),
                Kind::Other(t) => {
                    return Err(format!(
                        "{}: '{theirs}' is of type {t}, which is not set",
                        what()
                    ))
                }
            };
        v.push((var, x));
    }
    Ok(v)
}
