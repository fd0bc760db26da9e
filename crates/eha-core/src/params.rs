//! Named parameters of the core's configurations. One table per
//! configuration gives each parameter its name, type, unit, description and
//! whether it may change between steps; the native runner reads scenario
//! files through it and each FMU adapter builds its variable table from it,
//! so a parameter is declared exactly once.

use crate::prelude::*;

use core::fmt;

#[derive(Clone, Copy, Debug, PartialEq)]
pub enum ParamValue {
    Real(f64),
    Integer(i32),
    Boolean(bool),
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ParamType {
    Real,
    Integer,
    Boolean,
}

#[derive(Clone, Copy, Debug)]
pub struct ParamSpec {
    pub name: &'static str,
    pub ty: ParamType,
    pub unit: &'static str,
    /// May change between steps of a running simulation.
    pub tunable: bool,
    pub description: &'static str,
}

/// A parameter rejected by a configuration, named as in its table.
#[derive(Clone, Debug, PartialEq)]
pub struct ConfigError {
    pub param: &'static str,
    pub reason: String,
}

impl ConfigError {
    pub fn new(param: &'static str, reason: impl Into<String>) -> Self {
        ConfigError {
            param,
            reason: reason.into(),
        }
    }
}

impl fmt::Display for ConfigError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "parameter '{}': {}", self.param, self.reason)
    }
}

impl core::error::Error for ConfigError {}

pub trait ParamTable {
    fn specs() -> &'static [ParamSpec];
    fn get(&self, index: usize) -> Option<ParamValue>;
    /// Type-checks and rejects non-finite reals; range checks happen when
    /// the configuration is built.
    fn set(&mut self, index: usize, value: ParamValue) -> Result<(), ConfigError>;

    fn index_of(name: &str) -> Option<usize> {
        Self::specs().iter().position(|s| s.name == name)
    }

    fn set_by_name(&mut self, name: &str, value: ParamValue) -> Result<(), String> {
        let i = Self::index_of(name).ok_or_else(|| format!("unknown parameter '{name}'"))?;
        // Scenario files write 3 for 3.0: accept integers for reals.
        let value = match (Self::specs()[i].ty, value) {
            (ParamType::Real, ParamValue::Integer(v)) => ParamValue::Real(v as f64),
            (_, v) => v,
        };
        self.set(i, value).map_err(|e| e.to_string())
    }
}

/// Every parameter of a deserialized configuration is one a setter could
/// have stored: each has a value and every real is finite (the table's type
/// checks; ranges are the build's). The error names the parameter; the
/// caller says what was restored (an FMU state, the C library's state).
pub fn check_restored<T: ParamTable>(cfg: &T) -> Result<(), String> {
    for (i, spec) in T::specs().iter().enumerate() {
        match cfg.get(i) {
            Some(ParamValue::Real(x)) if !x.is_finite() => {
                return Err(format!("parameter '{}' = {x:?} is not finite", spec.name))
            }
            Some(_) => {}
            None => return Err(format!("parameter '{}' has no value", spec.name)),
        }
    }
    Ok(())
}

/// `format!` for the expansions of `param_table!` in crates without alloc
/// in scope.
#[doc(hidden)]
pub use alloc::format as __format;

/// Declare a configuration's parameter table:
/// `param_table!(Config { real "name" [unit] tunable field.path "description"; ... })`
/// with kinds `real`, `int`, `bool` and tunability `tunable` or `fixed`.
#[macro_export]
macro_rules! param_table {
    ($cfg:ty { $( $kind:ident $name:literal [$unit:literal] $tun:ident $($field:ident).+ $(($idx:literal))? $desc:literal ;)* }) => {
        impl $crate::params::ParamTable for $cfg {
            fn specs() -> &'static [$crate::params::ParamSpec] {
                const SPECS: &[$crate::params::ParamSpec] = &[ $( $crate::params::ParamSpec {
                    name: $name,
                    ty: $crate::param_table!(@ty $kind),
                    unit: $unit,
                    tunable: $crate::param_table!(@tun $tun),
                    description: $desc,
                } ),* ];
                SPECS
            }
            #[allow(unused_assignments)]
            fn get(&self, index: usize) -> Option<$crate::params::ParamValue> {
                let mut i = 0usize;
                $(
                    if index == i {
                        return Some($crate::param_table!(@wrap $kind self.$($field).+ $([$idx])?));
                    }
                    i += 1;
                )*
                None
            }
            #[allow(unused_assignments)]
            fn set(&mut self, index: usize, value: $crate::params::ParamValue) -> Result<(), $crate::params::ConfigError> {
                let mut i = 0usize;
                $(
                    if index == i {
                        self.$($field).+ $([$idx])? = $crate::param_table!(@unwrap $kind $name value)?;
                        return Ok(());
                    }
                    i += 1;
                )*
                Err($crate::params::ConfigError::new("?", $crate::params::__format!("no parameter with index {index}")))
            }
        }
    };
    (@ty real) => { $crate::params::ParamType::Real };
    (@ty int) => { $crate::params::ParamType::Integer };
    (@ty bool) => { $crate::params::ParamType::Boolean };
    (@tun tunable) => { true };
    (@tun fixed) => { false };
    (@wrap real $e:expr) => { $crate::params::ParamValue::Real($e) };
    (@wrap int $e:expr) => { $crate::params::ParamValue::Integer($e) };
    (@wrap bool $e:expr) => { $crate::params::ParamValue::Boolean($e) };
    (@unwrap real $name:literal $v:expr) => {
        match $v {
            $crate::params::ParamValue::Real(x) if x.is_finite() => Ok(x),
            $crate::params::ParamValue::Real(x) => Err($crate::params::ConfigError::new($name, $crate::params::__format!("{x} is not a finite number"))),
            other => Err($crate::params::ConfigError::new($name, $crate::params::__format!("expects a Real, got {other:?}"))),
        }
    };
    (@unwrap int $name:literal $v:expr) => {
        match $v {
            $crate::params::ParamValue::Integer(x) => Ok(x),
            other => Err($crate::params::ConfigError::new($name, $crate::params::__format!("expects an Integer, got {other:?}"))),
        }
    };
    (@unwrap bool $name:literal $v:expr) => {
        match $v {
            $crate::params::ParamValue::Boolean(x) => Ok(x),
            other => Err($crate::params::ConfigError::new($name, $crate::params::__format!("expects a Boolean, got {other:?}"))),
        }
    };
}
