//! The three FMUs: thin adapters between the numerical core and the generic
//! FMI 2.0 layer. Each has one variable table — its inputs and outputs
//! listed here, its parameters taken from the core's parameter table — from
//! which its modelDescription.xml is generated.
//!
//! Value references are fixed per variable (`value_references`): inputs
//! from 1, outputs from 10, parameters from 100, never renumbered.

// (before the adapters: a macro is visible below its definition)
/// What makes an adapter an FMU model, from its `SIGNALS` rows, its
/// configuration type (the core's parameter table) and its parameters'
/// references: `TABLE`, `variables()` (the variable table every
/// modelDescription is generated from), `param(vr)` (a parameter
/// reference's index in the configuration), `INFO` (the model the library
/// exports), and `LAYOUT` / `N_SIGNALS` (where each signal lives).
macro_rules! fmu_model {
    (
        model: $model:ty,
        config: $config:ty,
        references: $refs:expr,
        identifier: $id:literal,
        description: $description:literal $(,)?
    ) => {
        pub(super) static TABLE: $crate::fmus::Table = $crate::fmus::Table::new();

        fn variables() -> &'static [$crate::fmi::Variable] {
            TABLE.get_or_init(|| {
                $crate::fmus::variable_table(SIGNALS, <$config as ParamTable>::specs(), $refs)
            })
        }

        /// The configuration's parameter index of a parameter value reference.
        fn param(vr: u32) -> Option<usize> {
            $crate::fmus::param_index(variables(), SIGNALS.len(), vr)
        }

        fn instantiate() -> Box<dyn $crate::fmi::Model> {
            Box::new(<$model>::default())
        }

        pub static INFO: $crate::fmi::ModelInfo = $crate::fmi::ModelInfo {
            model_identifier: $id,
            model_name: $id,
            description: $description,
            variables,
            instantiate,
            default_step_size: 1e-3,
            default_stop_time: 8.0,
        };

        /// Where each signal lives (the signal array and the scalar rows).
        const LAYOUT: $crate::fmus::Layout = $crate::fmus::Layout::of(SIGNALS);
        const N_SIGNALS: usize = LAYOUT.signals();
    };
}

pub mod controller;
pub mod load;
pub mod plant;
pub mod value_references;

use crate::fmi::{Causality, VarType, Variability, Variable};
use crate::params::{ParamSpec, ParamTable, ParamType, ParamValue};
use std::sync::atomic::{AtomicPtr, Ordering};

/// The most samples (controller) or integration substeps (plant) one
/// fmi2DoStep executes. FMI 2.0 doStep is synchronous and cannot be
/// cancelled, so a step far beyond this (h = 1e300, or Ts = 1e-300) would
/// hang the importer; it is refused with fmi2Error and a message instead.
/// 1e7 is 10^4 s of a 1 ms controller in one call.
pub const MAX_SAMPLES_PER_STEP: f64 = 1e7;

/// `*x` by one load of exactly its 8 bytes, for the per-step copies
/// between a model's signal array and its core: inputs the master has just
/// set and outputs the core has just written. The compiler would otherwise
/// merge two neighbouring values into one 16-byte load, and a load that
/// spans two separate 8-byte stores still in the CPU's store buffer cannot
/// be forwarded from them: it waits until both have reached the cache.
/// On the native master (`benches/fmi_master.rs`) the controller's doStep
/// above its core step took 13 ns with the merged loads and 10 ns without,
/// in paired runs of the same master. Volatile fixes only the width of the
/// load; the value is the same.
#[inline(always)]
pub fn load(x: &f64) -> f64 {
    // SAFETY: a reference is valid and aligned for reads.
    unsafe { std::ptr::read_volatile(x) }
}

/// Refuse a step that needs `needed` periods of `period` (NaN counts as too many).
#[inline]
pub fn check_step_work(what: &str, needed: f64, period: f64, h: f64) -> Result<(), String> {
    if needed <= MAX_SAMPLES_PER_STEP && period > 0.0 {
        Ok(())
    } else {
        Err(too_much_work(what, needed, period, h))
    }
}

#[cold]
#[inline(never)]
fn too_much_work(what: &str, needed: f64, period: f64, h: f64) -> String {
    format!(
        "a communication step of h = {h:?} s needs {needed:.3e} {what} of {period:?} s; \
         at most {MAX_SAMPLES_PER_STEP:e} per doStep call: use shorter communication steps"
    )
}

/// A model's variable table, built on first use and freed when the library
/// is unloaded. Importers dlclose the library after use (fmpy at every
/// fmi2FreeInstance), and a `OnceLock` static is never dropped, so each load
/// of the library used to leak both tables (about 16 kB).
pub struct Table(AtomicPtr<Vec<Variable>>);

impl Default for Table {
    fn default() -> Table {
        Table::new()
    }
}

impl Table {
    pub const fn new() -> Table {
        Table(AtomicPtr::new(std::ptr::null_mut()))
    }

    pub fn get_or_init(
        &'static self,
        build: impl FnOnce() -> Vec<Variable>,
    ) -> &'static [Variable] {
        let p = self.0.load(Ordering::Acquire);
        if !p.is_null() {
            // SAFETY: set once below, freed only at unload.
            return unsafe { &*p };
        }
        let new = Box::into_raw(Box::new(build()));
        match self.0.compare_exchange(
            std::ptr::null_mut(),
            new,
            Ordering::AcqRel,
            Ordering::Acquire,
        ) {
            // SAFETY: `new` is ours and now published.
            Ok(_) => unsafe { &*new },
            Err(first) => {
                // Another thread won the race: keep its table.
                // SAFETY: `new` was never published.
                drop(unsafe { Box::from_raw(new) });
                unsafe { &*first }
            }
        }
    }

    /// # Safety
    /// Nothing may use a table returned before (the library is being unloaded).
    // macOS has no unload hook here (the tables stay until the process exits).
    #[cfg_attr(not(any(target_os = "linux", windows)), allow(dead_code))]
    unsafe fn free(&self) {
        let p = self.0.swap(std::ptr::null_mut(), Ordering::AcqRel);
        if !p.is_null() {
            drop(Box::from_raw(p));
        }
    }
}

/// Runs when the library is unloaded (dlclose) or the process exits.
#[cfg(target_os = "linux")]
#[used]
#[link_section = ".fini_array"]
static FREE_TABLES_AT_UNLOAD: extern "C" fn() = free_tables;

/// Windows has no .fini_array: a TLS callback in `.CRT$XLB` (the mechanism
/// std uses for its own thread-local destructors, and which needs no export,
/// so the DLL still exports exactly the fmi2 functions) is called by the
/// loader with DLL_PROCESS_DETACH when FreeLibrary unloads the DLL.
#[cfg(windows)]
#[used]
#[link_section = ".CRT$XLB"]
static FREE_TABLES_AT_UNLOAD: unsafe extern "system" fn(*mut u8, u32, *mut u8) = on_dll_event;

#[cfg(windows)]
unsafe extern "system" fn on_dll_event(_module: *mut u8, reason: u32, reserved: *mut u8) {
    const DLL_PROCESS_DETACH: u32 = 0;
    // `reserved` is null for FreeLibrary and non-null at process exit, when
    // other threads were stopped wherever they were: then the OS reclaims
    // the memory and nothing is freed here. No panic can occur (a swap and
    // two deallocations), so none crosses into the loader.
    if reason == DLL_PROCESS_DETACH && reserved.is_null() {
        free_tables();
    }
}

#[cfg(any(target_os = "linux", windows))]
extern "C" fn free_tables() {
    // SAFETY: after the library's destructors, no code of it runs any more.
    unsafe {
        controller::TABLE.free();
        load::TABLE.free();
        plant::TABLE.free();
    }
}

/// One fixed row of an adapter's own table (an input or an output).
pub struct Signal {
    pub name: &'static str,
    pub vr: u32,
    /// Real signals live in the model's signal array (`Model::signals`);
    /// Boolean and Integer ones are served by its scalar methods.
    pub ty: VarType,
    pub causality: Causality,
    pub variability: Variability,
    pub unit: &'static str,
    pub description: &'static str,
}

/// The first reference no signal may reach (parameters start at 100).
const SIGNAL_VR_END: usize = 100;
const NO_SLOT: u8 = u8::MAX;

/// Where an adapter's signals live, derived from its `SIGNALS` rows when
/// the crate is compiled, so the rows are the only place a reference or an
/// order is written: the Real rows hold positions 0, 1, ... of the model's
/// signal array (`Model::signals`) in table order, which is the order the
/// layer's fast path reads them in; Integer and Boolean rows are served by
/// the scalar methods, by the references `vr_of` names.
pub struct Layout {
    signals: &'static [Signal],
    /// Per reference below `SIGNAL_VR_END`, its Real signal's position.
    slots: [u8; SIGNAL_VR_END],
    /// Per reference, whether it is an input.
    input: [bool; SIGNAL_VR_END],
    len: usize,
}

/// Byte equality of two names, usable in constants.
const fn same(a: &str, b: &str) -> bool {
    let (a, b) = (a.as_bytes(), b.as_bytes());
    if a.len() != b.len() {
        return false;
    }
    let mut i = 0;
    while i < a.len() {
        if a[i] != b[i] {
            return false;
        }
        i += 1;
    }
    true
}

/// The reference of the row named `name` (a compile error when there is none).
pub const fn vr_of(signals: &[Signal], name: &str) -> u32 {
    let mut i = 0;
    while i < signals.len() {
        if same(signals[i].name, name) {
            return signals[i].vr;
        }
        i += 1;
    }
    panic!("no signal of that name")
}

impl Layout {
    /// The layout of `signals`; a compile error when a reference is
    /// outside 1..100 or repeated.
    pub const fn of(signals: &'static [Signal]) -> Layout {
        let mut slots = [NO_SLOT; SIGNAL_VR_END];
        let mut input = [false; SIGNAL_VR_END];
        let mut seen = [false; SIGNAL_VR_END];
        let (mut len, mut i) = (0, 0);
        while i < signals.len() {
            let s = &signals[i];
            let vr = s.vr as usize;
            assert!(vr > 0 && vr < SIGNAL_VR_END, "signal references are 1..99");
            assert!(!seen[vr], "a signal reference is repeated");
            seen[vr] = true;
            input[vr] = matches!(s.causality, Causality::Input);
            if matches!(s.ty, VarType::Real) {
                slots[vr] = len as u8;
                len += 1;
            }
            i += 1;
        }
        Layout {
            signals,
            slots,
            input,
            len,
        }
    }

    /// The length of the signal array.
    pub const fn signals(&self) -> usize {
        self.len
    }

    /// The position of the Real signal named `name` (a compile error when
    /// there is none).
    pub const fn slot_of(&self, name: &str) -> usize {
        let slot = self.slots[vr_of(self.signals, name) as usize];
        assert!(slot != NO_SLOT, "that signal is not Real");
        slot as usize
    }

    /// The position of reference `vr`'s Real signal, if it is one.
    #[inline]
    pub fn slot(&self, vr: u32) -> Option<usize> {
        match self.slots.get(vr as usize) {
            Some(&s) if s != NO_SLOT => Some(s as usize),
            _ => None,
        }
    }

    /// The position of reference `vr`'s Real input, if it is one.
    #[inline]
    pub fn input(&self, vr: u32) -> Option<usize> {
        self.slot(vr).filter(|_| self.input[vr as usize])
    }

    /// The Real inputs' positions and names, in table order.
    pub fn inputs(&self) -> impl Iterator<Item = (usize, &'static str)> + '_ {
        self.signals
            .iter()
            .filter_map(|s| self.input(s.vr).map(|i| (i, s.name)))
    }

    /// The name of the signal at `slot` (for messages).
    pub fn name(&self, slot: usize) -> &'static str {
        self.signals
            .iter()
            .find(|s| self.slot(s.vr) == Some(slot))
            .map_or("?", |s| s.name)
    }
}

/// The table: the adapter's signals followed by the core's parameters,
/// each parameter with its fixed reference from `refs`
/// (`value_references`; one missing gets `UNASSIGNED` + its position).
pub fn variable_table(
    signals: &[Signal],
    params: &[ParamSpec],
    refs: &[(&str, u32)],
) -> Vec<Variable> {
    let mut v: Vec<Variable> = signals
        .iter()
        .map(|s| Variable {
            name: s.name.into(),
            vr: s.vr,
            ty: s.ty,
            causality: s.causality,
            variability: s.variability,
            unit: s.unit,
            description: s.description.into(),
        })
        .collect();
    v.extend(params.iter().enumerate().map(|(i, p)| Variable {
        name: p.name.into(),
        vr: value_references::of(refs, p.name).unwrap_or(value_references::UNASSIGNED + i as u32),
        ty: match p.ty {
            ParamType::Real => VarType::Real,
            ParamType::Integer => VarType::Integer,
            ParamType::Boolean => VarType::Boolean,
        },
        causality: Causality::Parameter,
        variability: if p.tunable {
            Variability::Tunable
        } else {
            Variability::Fixed
        },
        unit: p.unit,
        description: p.description.into(),
    }));
    v
}

/// Index into the core's parameter table for a parameter value reference:
/// the table lists the `signals` first, then the parameters in the core's
/// order. A scan of the static table, no allocation; parameters are read
/// and written rarely (the per-step inputs and outputs never get here).
pub fn param_index(vars: &[Variable], signals: usize, vr: u32) -> Option<usize> {
    vars.iter().skip(signals).position(|v| v.vr == vr)
}

pub fn real_of(v: Option<ParamValue>) -> f64 {
    match v {
        Some(ParamValue::Real(x)) => x,
        _ => f64::NAN,
    }
}

pub fn int_of(v: Option<ParamValue>) -> i32 {
    match v {
        Some(ParamValue::Integer(x)) => x,
        _ => 0,
    }
}

pub fn bool_of(v: Option<ParamValue>) -> bool {
    matches!(v, Some(ParamValue::Boolean(true)))
}

/// Every parameter of a deserialized configuration is one Set* could have
/// stored (eha_core::params::check_restored).
pub fn check_params<T: ParamTable>(cfg: &T) -> Result<(), String> {
    eha_core::params::check_restored(cfg)
        .map_err(|e| format!("the serialized model state is not valid: {e}"))
}

/// Serialize any serde value for the FMU state payload.
pub fn encode<T: serde::Serialize>(value: &T, out: &mut Vec<u8>) -> Result<(), String> {
    let bytes = postcard::to_allocvec(value)
        .map_err(|e| format!("cannot serialize the model state: {e}"))?;
    out.extend_from_slice(&bytes);
    Ok(())
}

pub fn decode<T: serde::de::DeserializeOwned>(bytes: &[u8]) -> Result<T, String> {
    postcard::from_bytes(bytes).map_err(|e| format!("the serialized model state is not valid: {e}"))
}

#[cfg(test)]
mod tests {
    use crate::fmi::{Causality, ModelInfo, VarType};

    fn signal_names(info: &ModelInfo) -> Vec<&'static str> {
        (info.variables)()
            .iter()
            .filter(|v| v.ty == VarType::Real && v.causality != Causality::Parameter)
            .map(|v| v.name.as_str())
            .collect()
    }

    /// `Model::signals` is what the layer's per-step Get reads (the steps
    /// themselves are held to the native loop bit for bit by the loop
    /// tests): one entry per input and output in table order, the initial
    /// values before initialization (following their parameters), and an
    /// earlier FMU state's outputs after restoring it.
    #[test]
    fn signals_hold_initial_values_and_restored_outputs() {
        for (info, initial, output, input, gain) in [
            (&super::controller::INFO, "xhat0_pos", "xhat_pos", 1, 1.0),
            (&super::plant::INFO, "x0_pos", "x_pos", 1, 50.0),
        ] {
            let name = info.model_identifier;
            let names = signal_names(info);
            let at = |n: &str| names.iter().position(|&x| x == n).unwrap();
            let vr_of = |n: &str| (info.variables)().iter().find(|v| v.name == n).unwrap().vr;
            let mut m = (info.instantiate)();
            assert_eq!(m.signals().len(), names.len(), "{name}");
            assert_eq!(
                m.signals()[at(output)],
                m.get_real(vr_of(initial)),
                "{name}"
            );
            m.set_real(vr_of(initial), 0.0123).unwrap();
            assert_eq!(
                m.signals()[at(output)],
                0.0123,
                "{name}: the initial value is an output"
            );
            m.exit_initialization(0.5).unwrap();
            let mut snapshot = Vec::new();
            let mut at_snapshot = Vec::new();
            for k in 0..50 {
                m.set_real(input, gain * libm::sin(k as f64 * 0.1)).unwrap();
                m.do_step(0.5 + k as f64 * 1e-3, 1e-3).unwrap();
                if k == 20 {
                    m.serialize(&mut snapshot).unwrap();
                    at_snapshot = m.signals().to_vec();
                }
            }
            assert_ne!(m.signals(), &at_snapshot[..], "{name}: the outputs moved");
            assert_eq!(m.clone_box().signals(), m.signals(), "{name}: a copy");
            m.deserialize(&snapshot).unwrap();
            assert_eq!(m.signals(), &at_snapshot[..], "{name}: restored");
        }
    }

    #[test]
    fn the_fast_get_set_path_agrees_with_the_checked_path() {
        // fmi_cs's own test runs it on its test models; these are ours
        crate::fmi::self_check::fast_path(crate::exported_models());
    }
}
