//! The per-step Get/Set fast path: the variable table packed, per value
//! reference, into exactly the facts a Get or Set of it checks (its type,
//! the states in which it may be set, whether it is a tunable parameter)
//! and, for an input or output, its position in the model's signal array
//! (`Model::signals`). Built once per instance from the table, the face
//! and the model, so one reference of the per-step Get is a bounds-checked
//! load of four facts and of its value, with no call into the model. Two
//! derived tables make the closed loop's calls cheaper still: the length
//! of the block of consecutive signals each reference starts (a Get of the
//! outputs in modelDescription order is one checked copy), and one byte per
//! reference for the inputs that may be set wherever the face allows a Set.
//!
//! It only ever answers "every reference of this call is fine": when any
//! is not, the caller takes the checked path (`Instance::lookup`,
//! `state_machine::may_set`, the model's scalar methods), which finds the
//! same answer and says why. `tests::agrees_with_the_checked_path` holds
//! the two against each other for every reference, type and state, and
//! the adapters' tests hold each model's signals to its scalar getters.

use super::face::Face;
use super::model::{Causality, VarType, Variability, Variable};
use super::state_machine::{self as sm, FmiState, States};

/// Type code of a reference that is no model variable (or the face's
/// `time`, which the layer, not the model, answers).
const NONE: u8 = u8::MAX;
/// Signal position of a variable that is no input or output.
const NO_SIGNAL: u16 = u16::MAX;

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
struct Slot {
    ty: u8,
    tunable: bool,
    /// The states in which `state_machine::may_set` allows setting it.
    settable: States,
    /// Position in `Model::signals` (inputs and outputs only).
    signal: u16,
    /// How many references from this one on are signals at consecutive
    /// positions (0 for a variable that is no signal): a Get of such a
    /// block is one copy (`get_signals`).
    run: u16,
    input: bool,
}

const EMPTY: Slot = Slot {
    ty: NONE,
    tunable: false,
    settable: States::of(&[]),
    signal: NO_SIGNAL,
    run: 0,
    input: false,
};

pub(crate) const ALL_STATES: [FmiState; 9] = [
    FmiState::StartAndEnd,
    FmiState::Instantiated,
    FmiState::InitializationMode,
    FmiState::StepComplete,
    FmiState::StepFailed,
    FmiState::StepCanceled,
    FmiState::Terminated,
    FmiState::Error,
    FmiState::Fatal,
];

/// References at or above this are never on the fast path (the checked
/// path's sorted index serves them), so the table stays small.
const DENSE_LIMIT: usize = 1 << 16;

pub struct Access {
    slots: Box<[Slot]>,
    /// Per reference, the signal position of an input that may be set in
    /// every state in which the face allows a Set (`NO_INPUT` otherwise):
    /// the per-step Set's one lookup per value.
    inputs: Box<[u8]>,
    /// The length of the signal array the positions index.
    n_signals: usize,
    /// The states in which the face allows a Set.
    set_states: States,
}

/// `Access::inputs` of a reference that is no such input.
const NO_INPUT: u8 = u8::MAX;

pub(crate) fn is_signal(v: &Variable) -> bool {
    v.ty == VarType::Real && matches!(v.causality, Causality::Input | Causality::Output)
}

impl Access {
    /// `n_signals`: the length of the model's `signals()`. Signal positions
    /// are given only when it equals the number of Real inputs and outputs
    /// of the table (a model without signals keeps the checked path).
    pub fn build(vars: &[Variable], face: &Face, n_signals: usize) -> Access {
        let len = vars
            .iter()
            .map(|v| v.vr as usize)
            .filter(|&vr| vr < DENSE_LIMIT)
            .max()
            .map_or(0, |m| m + 1);
        let with_signals = vars.iter().filter(|v| is_signal(v)).count() == n_signals
            && n_signals < NO_SIGNAL as usize;
        let mut slots = vec![EMPTY; len].into_boxed_slice();
        let mut next_signal = 0u16;
        for v in vars {
            let signal = if with_signals && is_signal(v) {
                next_signal += 1;
                next_signal - 1
            } else {
                NO_SIGNAL
            };
            if let Some(slot) = slots.get_mut(v.vr as usize) {
                let settable: Vec<FmiState> = ALL_STATES
                    .into_iter()
                    .filter(|&s| sm::may_set(v, s, face.table.set_values).is_ok())
                    .collect();
                *slot = Slot {
                    ty: v.ty as u8,
                    tunable: v.variability == Variability::Tunable,
                    settable: States::of(&settable),
                    signal,
                    run: 0,
                    input: v.causality == Causality::Input,
                };
            }
        }
        // The face's `time` is not the model's: leave it to the checked path.
        if let Some(slot) = face.time_vr.and_then(|vr| slots.get_mut(vr as usize)) {
            *slot = EMPTY;
        }
        // Blocks, from the last reference back.
        for vr in (0..slots.len()).rev() {
            if slots[vr].signal == NO_SIGNAL {
                continue;
            }
            let next = slots.get(vr + 1).filter(|n| {
                n.signal != NO_SIGNAL && n.signal == slots[vr].signal + 1 && n.run < u16::MAX
            });
            slots[vr].run = next.map_or(1, |n| n.run + 1);
        }
        let inputs = slots
            .iter()
            .map(|s| {
                let everywhere = ALL_STATES
                    .into_iter()
                    .filter(|&state| face.table.set_values.contains(state))
                    .all(|state| s.settable.contains(state));
                if s.input && s.signal < NO_INPUT as u16 && everywhere {
                    s.signal as u8
                } else {
                    NO_INPUT
                }
            })
            .collect();
        Access {
            slots,
            inputs,
            n_signals: if with_signals { n_signals } else { 0 },
            set_states: face.table.set_values,
        }
    }

    /// Copy the signals `vrs` name from `signals` into `out`. False (with
    /// `out` partly written) when any reference is not a signal: the caller
    /// then answers the whole call by the checked path.
    ///
    /// A block (consecutive references of consecutive signals, as a master
    /// reading all outputs in the order of the modelDescription asks for)
    /// is checked and copied in one pass without a table lookup per value.
    #[inline]
    pub fn get_signals(&self, vrs: &[u32], signals: &[f64], out: &mut [f64]) -> bool {
        if let Some(block) = self.block(vrs, signals) {
            let mut next = vrs[0];
            for ((&vr, slot), &x) in vrs.iter().zip(out.iter_mut()).zip(block) {
                if vr != next {
                    return self.get_each(vrs, signals, out);
                }
                *slot = x;
                next = next.wrapping_add(1);
            }
            return true;
        }
        self.get_each(vrs, signals, out)
    }

    /// The signals of the block that starts at `vrs[0]` and is as long as
    /// `vrs`, if there is one (whether `vrs` is that block is for the
    /// caller to check).
    #[inline(always)]
    fn block<'a>(&self, vrs: &[u32], signals: &'a [f64]) -> Option<&'a [f64]> {
        let s = self.slots.get(*vrs.first()? as usize)?;
        if vrs.len() > s.run as usize {
            return None;
        }
        let at = s.signal as usize;
        signals.get(at..at + vrs.len())
    }

    #[inline]
    fn get_each(&self, vrs: &[u32], signals: &[f64], out: &mut [f64]) -> bool {
        for (&vr, slot) in vrs.iter().zip(out.iter_mut()) {
            match self
                .slots
                .get(vr as usize)
                .and_then(|s| signals.get(s.signal as usize))
            {
                Some(&x) => *slot = x,
                None => return false,
            }
        }
        true
    }

    /// The signal position of input `vr`, if it is one (what the tests
    /// hold `set_all_inputs` to).
    #[doc(hidden)]
    pub fn input_signal(&self, vr: u32) -> Option<usize> {
        self.slots
            .get(vr as usize)
            .filter(|s| s.input && s.signal != NO_SIGNAL)
            .map(|s| s.signal as usize)
    }

    /// Write every value into `signals` when every reference is an input
    /// that may be set in `state` and every value is finite (only inputs
    /// that may be set wherever the face allows a Set are taken here;
    /// any other goes to the checked path too); otherwise
    /// write nothing and return false (the checked path then takes the
    /// call, and an invalid array changes nothing).
    #[inline]
    pub fn set_all_inputs(
        &self,
        vrs: &[u32],
        values: &[f64],
        state: FmiState,
        signals: &mut [f64],
    ) -> bool {
        // `inputs` holds only inputs settable wherever a Set is allowed.
        if signals.len() != self.n_signals || !self.set_states.contains(state) {
            return false;
        }
        let position = |vr: u32| {
            self.inputs
                .get(vr as usize)
                .copied()
                .filter(|&at| at != NO_INPUT)
        };
        for (&vr, &x) in vrs.iter().zip(values) {
            if position(vr).is_none() || !x.is_finite() {
                return false;
            }
        }
        for (&vr, &x) in vrs.iter().zip(values) {
            if let Some(to) = position(vr).and_then(|at| signals.get_mut(at as usize)) {
                *to = x;
            }
        }
        true
    }

    /// Some(a tunable parameter is among them) when every reference is a
    /// variable of type `ty` that may be set in `state`; None otherwise.
    #[inline]
    pub fn all_settable(&self, vrs: &[u32], ty: VarType, state: FmiState) -> Option<bool> {
        let ty = ty as u8;
        let mut tunable = false;
        for &vr in vrs {
            let s = self.slots.get(vr as usize)?;
            if s.ty != ty || !s.settable.contains(state) {
                return None;
            }
            tunable |= s.tunable;
        }
        Some(tunable)
    }
}
