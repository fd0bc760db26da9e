//! Checks of the runtime against the models a library exports, for the
//! adapters' tests (eha_fmu's tests call them on the models it exports;
//! this crate's test models have no signals). Above both faces: it builds
//! each face's fast path.

use crate::access::{is_signal, Access, ALL_STATES};
use crate::model::{Causality, ModelInfo, VarType, Variability};
use crate::state_machine::{self as sm, FmiState};
use crate::variables::VrIndex;

/// On every model of `models`, both faces' fast path (`Access`) answers
/// every reference, block and state as the checked path (the variable
/// index and state_machine::may_set) does; panics naming the model and
/// the reference where not.
pub fn fast_path(models: &[&'static ModelInfo]) {
    let faces = [&crate::fmi2::exports::FACE, &crate::fmi3::exports::FACE];
    for info in models {
        let vars = (info.variables)();
        let index = VrIndex::build(vars).unwrap();
        let model = (info.instantiate)();
        let signals = model.signals();
        let name = info.model_identifier;
        for face in faces {
            let access = Access::build(vars, face, signals.len());
            let max = vars.iter().map(|v| v.vr).max().unwrap() + 3;
            for vr in 0..max {
                let is_time = face.time_vr == Some(vr);
                let var = index.get(vr).filter(|_| !is_time);
                // Get: exactly the Real inputs and outputs, with the
                // value the scalar getter gives.
                let mut out = [f64::NAN];
                let fast = access.get_signals(&[vr], signals, &mut out);
                assert_eq!(fast, var.is_some_and(is_signal), "{name} vr {vr}");
                if fast {
                    assert_eq!(
                        out[0].to_bits(),
                        model.get_real(vr).to_bits(),
                        "{name} vr {vr}"
                    );
                }
                assert_eq!(
                    access.input_signal(vr).is_some(),
                    var.is_some_and(|v| is_signal(v) && v.causality == Causality::Input),
                    "{name} vr {vr}"
                );
                // Set: the states of state_machine::may_set.
                for ty in [VarType::Real, VarType::Integer, VarType::Boolean] {
                    for state in ALL_STATES {
                        let checked = var
                            .filter(|v| v.ty == ty)
                            .filter(|v| sm::may_set(v, state, face.table.set_values).is_ok())
                            .map(|v| v.variability == Variability::Tunable);
                        assert_eq!(
                            access.all_settable(&[vr], ty, state),
                            checked,
                            "{name} vr {vr} {ty:?} {state:?}"
                        );
                    }
                }
            }
            // Every input and output is on the fast path, and one bad
            // reference anywhere sends the whole call to the checked path.
            let good: Vec<u32> = vars.iter().filter(|v| is_signal(v)).map(|v| v.vr).collect();
            assert!(!good.is_empty(), "{name} has signals");
            let mut out = vec![0.0; good.len() + 1];
            assert!(access.get_signals(&good, signals, &mut out));
            let mut bad = good.clone();
            bad.insert(good.len() / 2, u32::MAX);
            assert!(!access.get_signals(&bad, signals, &mut out));
            assert!(access
                .all_settable(&bad, VarType::Real, FmiState::Instantiated)
                .is_none());
        }
        // Blocks: every run of consecutive references answers like the
        // references one by one, and only when all are signals.
        for face in faces {
            let max = vars.iter().map(|v| v.vr).max().unwrap() + 3;
            let access = Access::build(vars, face, signals.len());
            let is_sig = |vr: u32| face.time_vr != Some(vr) && index.get(vr).is_some_and(is_signal);
            for start in 0..max {
                for len in 1..=24u32 {
                    let vrs: Vec<u32> = (start..start + len).collect();
                    let mut out = vec![f64::NAN; vrs.len()];
                    let fast = access.get_signals(&vrs, signals, &mut out);
                    assert_eq!(fast, vrs.iter().all(|&v| is_sig(v)), "{name} {start}+{len}");
                    if fast {
                        for (&vr, x) in vrs.iter().zip(&out) {
                            assert_eq!(x.to_bits(), model.get_real(vr).to_bits(), "{name} vr {vr}");
                        }
                    }
                }
            }
            // A block start with a longer or broken request.
            let outs: Vec<u32> = vars
                .iter()
                .filter(|v| is_signal(v) && v.causality == Causality::Output)
                .map(|v| v.vr)
                .collect();
            let mut out = vec![0.0; outs.len() + 1];
            let mut broken = outs.clone();
            broken.swap(0, 1);
            assert!(access.get_signals(&broken, signals, &mut out[..broken.len()]));
            assert_eq!(out[0].to_bits(), model.get_real(outs[1]).to_bits());
            let mut long = outs.clone();
            long.push(outs[outs.len() - 1] + 1);
            assert_eq!(
                access.get_signals(&long, signals, &mut out),
                is_sig(outs[outs.len() - 1] + 1)
            );

            // Set: everything or nothing.
            let ins: Vec<u32> = vars
                .iter()
                .filter(|v| is_signal(v) && v.causality == Causality::Input)
                .map(|v| v.vr)
                .collect();
            let candidates: Vec<u32> = (0..max).collect();
            for state in ALL_STATES {
                for (k, &a) in candidates.iter().enumerate() {
                    for &b in [ins[0], candidates[(k * 7 + 3) % candidates.len()]].iter() {
                        for bad in [None, Some(0), Some(1)] {
                            let vrs = [b, a];
                            let mut values = [1.5 + a as f64, -2.5 - b as f64];
                            if let Some(i) = bad {
                                values[i] = f64::NAN;
                            }
                            let mut sig = signals.to_vec();
                            let before = sig.clone();
                            let ok = access.set_all_inputs(&vrs, &values, state, &mut sig);
                            let may = |vr: u32, x: f64| {
                                x.is_finite()
                                    && index.get(vr).is_some_and(|v| {
                                        is_signal(v)
                                            && v.causality == Causality::Input
                                            && sm::may_set(v, state, face.table.set_values).is_ok()
                                    })
                            };
                            let expect = vrs.iter().zip(&values).all(|(&vr, &x)| may(vr, x));
                            assert_eq!(ok, expect, "{name} {vrs:?} {values:?} {state:?}");
                            if ok {
                                let mut want = before.clone();
                                for (&vr, &x) in vrs.iter().zip(&values) {
                                    want[access.input_signal(vr).unwrap()] = x;
                                }
                                assert_eq!(sig, want, "{name} {vrs:?}");
                            } else {
                                assert_eq!(
                                    sig, before,
                                    "{name} {vrs:?}: a refused Set changed nothing"
                                );
                            }
                        }
                    }
                }
            }
        }
        // A model without signals keeps the checked path.
        let none = Access::build(vars, faces[0], 0);
        let vr = vars.iter().find(|v| is_signal(v)).unwrap().vr;
        assert!(!none.get_signals(&[vr], &[], &mut [0.0]));
        assert!(none.input_signal(vr).is_none());
    }
}
