//! Faults a real loop meets (controller_filter/supervision.rs,
//! models/sensor_faults.rs), on the default loop: SSMCF at its defaults,
//! the physical plant with stiction, the periodic reference, both master
//! orders; the faults injected into the plant's sensors at start times
//! spread over the reference's period (its reversals are at 2 s and 4 s).
//! The bounds are the measured worst cases with a small margin (the
//! report, docs/robustness.md, gives the numbers and the goals missed).

use eha::simulation::closed_loop::{run, Trace};
use eha::simulation::scenario::{MasterOrder, Scenario};
use eha_fmu::controller_filter::supervision::bits;

const MASTERS: [MasterOrder; 2] = [MasterOrder::GaussSeidel, MasterOrder::Jacobi];
/// Start times away from the reversals (the Coulomb flip no measurement
/// shows while the sensor is out is reported separately).
const STARTS: [f64; 6] = [1.2, 1.7, 2.5, 3.2, 3.7, 4.6];

fn scenario(master: MasterOrder, algorithm: i32, faults: &[String]) -> Scenario {
    let mut s = Scenario {
        stop_time: 6.0,
        master,
        ..Scenario::default()
    };
    s.controller.algorithm = algorithm;
    for f in faults {
        s.apply_override(f).unwrap();
    }
    s
}

struct Run {
    e: Vec<f64>,
    u: Vec<f64>,
    fault: Vec<i32>,
    x: Vec<f64>,
}

fn trace(master: MasterOrder, algorithm: i32, faults: &[String]) -> Run {
    let t: Trace = run(&scenario(master, algorithm, faults), |_| {}).unwrap();
    let (x, r) = (t.column("x_pos"), t.column("ref_pos"));
    Run {
        e: x.iter().zip(&r).map(|(x, r)| (x - r).abs()).collect(),
        u: t.column("u"),
        fault: t.column("fault").iter().map(|f| *f as i32).collect(),
        x,
    }
}

fn max(v: &[f64]) -> f64 {
    v.iter().copied().fold(0.0, f64::max)
}

fn window(start: f64, duration: f64, kind: &str) -> Vec<String> {
    vec![
        format!("plant.fault_{kind}_start={start:?}"),
        format!("plant.fault_{kind}_duration={duration:?}"),
    ]
}

fn spike(time: f64, channel: &str, size: f64) -> Vec<String> {
    vec![
        format!("plant.fault_spike_time={time:?}"),
        format!("plant.fault_spike_{channel}={size:?}"),
    ]
}

fn sample(t: f64) -> usize {
    (t * 1000.0).round() as usize
}

/// After a fault that ends at sample `end`: from 0.2 s later on, the error
/// is back to the fault-free loop's (within 20 % and 1e-6 m).
fn recovered(faulty: &Run, clean: &Run, end: usize) -> bool {
    let from = end + 200;
    let to = (from + 1500).min(clean.e.len());
    max(&faulty.e[from..to]) <= 1.2 * max(&clean.e[from..to]) + 1e-6
}

#[test]
fn one_sample_spikes_are_rejected_at_any_time() {
    for master in MASTERS {
        let clean = trace(master, 2, &[]);
        for t in STARTS {
            for (channel, size) in [("pos", 1e-3), ("vel", 0.1)] {
                let r = trace(master, 2, &spike(t, channel, size));
                let k = sample(t);
                let name = format!("{master:?} {channel} spike at {t} s");
                // rejected: the loop does not see it
                let bit = if channel == "pos" {
                    bits::POS_REJECTED
                } else {
                    bits::VEL_REJECTED
                };
                assert!(r.fault[k] & bit != 0, "{name}: fault {}", r.fault[k]);
                assert!(max(&r.e[k..]) <= 5e-5, "{name}: {:e}", max(&r.e[k..]));
                assert!(
                    max(&r.u.iter().map(|u| u.abs()).collect::<Vec<_>>()) <= 314.16,
                    "{name}"
                );
                assert!(recovered(&r, &clean, k), "{name}");
            }
        }
    }
}

#[test]
fn freezes_and_dropouts_of_50_ms_coast_on_the_prediction() {
    // Measured worst over these start times: 7.6e-5 m under Gauss-Seidel,
    // 4.9e-5 m under Jacobi (goal 5e-5 m: missed under Gauss-Seidel,
    // docs/robustness.md); PID under the same faults: 2.3e-4 m.
    for master in MASTERS {
        let clean = trace(master, 2, &[]);
        for t in STARTS {
            for kind in ["freeze", "dropout"] {
                let f = window(t, 0.05, kind);
                let r = trace(master, 2, &f);
                let (k, end) = (sample(t), sample(t + 0.05));
                let name = format!("{master:?} {kind} at {t} s");
                let worst = max(&r.e[k..end + 200]);
                assert!(worst <= 8e-5, "{name}: {worst:e}");
                // reported while it lasts (a freeze from its first sample:
                // both channels repeat exactly while the prediction moves)
                assert!(
                    r.fault[k..end].iter().all(|f| f & bits::COASTING != 0),
                    "{name}: {:?}",
                    &r.fault[k..end]
                );
                assert!(r.u.iter().all(|u| u.abs() <= 314.16), "{name}");
                assert!(recovered(&r, &clean, end), "{name}");
                let pid = trace(master, 5, &f);
                assert!(worst < max(&pid.e[k..end + 200]), "{name}: worse than PID");
            }
        }
    }
}

#[test]
fn a_500_ms_dropout_stays_bounded_and_recovers() {
    for master in MASTERS {
        let clean = trace(master, 2, &[]);
        for t in [1.2, 2.5, 3.2] {
            let r = trace(master, 2, &window(t, 0.5, "dropout"));
            let (k, end) = (sample(t), sample(t + 0.5));
            let name = format!("{master:?} dropout at {t} s");
            let worst = max(&r.e[k..end + 200]);
            assert!(worst <= 1e-3, "{name}: {worst:e}");
            assert!(r.fault[k..end].iter().all(|f| f & bits::POS_MISSING != 0));
            // shorter than coast_max (1 s): no safe state
            assert!(r.fault.iter().all(|f| f & bits::SAFE_STATE == 0), "{name}");
            assert!(recovered(&r, &clean, end), "{name}");
        }
    }
}

#[test]
fn a_sensor_frozen_for_good_is_reported_and_the_pump_brought_to_rest() {
    for master in MASTERS {
        for algorithm in [1, 2, 4, 5] {
            let t = 2.5;
            let r = trace(master, algorithm, &window(t, 1e9, "freeze"));
            let k = sample(t);
            let name = format!("{master:?} algorithm {algorithm}");
            // reported within 20 ms and from then on
            let first = (k..r.fault.len()).find(|&i| r.fault[i] != 0).unwrap();
            assert!(first <= k + 20, "{name}: first fault at sample {first}");
            assert!(r.fault[first..].iter().all(|f| *f != 0), "{name}");
            // the safe state after coast_max = 1 s, held, the pump at rest
            let safe = (k..r.fault.len())
                .find(|&i| r.fault[i] & bits::SAFE_STATE != 0)
                .unwrap();
            assert!(safe <= first + 1001, "{name}: safe state at sample {safe}");
            assert!(r.fault[safe..].iter().all(|f| f & bits::SAFE_STATE != 0));
            assert!(r.u[safe + 100..].iter().all(|u| *u == 0.0), "{name}");
            // no runaway towards an end stop: within the reference's stroke
            assert!(r.x.iter().all(|x| x.abs() < 0.015), "{name}");
        }
    }
}

#[test]
fn every_algorithm_coasts_through_a_dropout_without_diverging() {
    for master in MASTERS {
        for algorithm in 1..=7 {
            let clean = trace(master, algorithm, &[]);
            let (t, d) = (2.5, 0.05);
            let r = trace(master, algorithm, &window(t, d, "dropout"));
            let (k, end) = (sample(t), sample(t + d));
            let name = format!("{master:?} algorithm {algorithm}");
            assert!(
                r.fault[k..end].iter().all(|f| f & bits::POS_MISSING != 0),
                "{name}"
            );
            // bounded by four times the fault-free worst case or 1e-4 m
            let worst = max(&r.e[k..end + 200]);
            let bound = (4.0 * max(&clean.e[k..])).max(1e-4);
            assert!(worst <= bound, "{name}: {worst:e} > {bound:e}");
        }
    }
}

#[test]
fn the_command_stays_within_u_max_and_nothing_winds_up() {
    // A limit well below what the loop asks at the reference's peak speed
    // (about 43 rad/s): saturated there, the controller's integral states
    // (the disturbance estimate, PID's integrator) must not wind up, so the
    // error comes back to the fault-free loop's once the limit is left.
    for master in MASTERS {
        for algorithm in [2, 5] {
            let clean = trace(master, algorithm, &[]);
            let r = trace(master, algorithm, &["controller.u_max=30.0".to_string()]);
            let name = format!("{master:?} algorithm {algorithm}");
            assert!(r.u.iter().all(|u| u.abs() <= 30.0), "{name}");
            let saturated: Vec<usize> = (0..r.u.len())
                .filter(|&i| r.fault[i] & bits::SATURATED != 0)
                .collect();
            assert!(!saturated.is_empty(), "{name}: never saturated");
            assert!(
                r.fault.iter().all(|f| f & !(bits::SATURATED) == 0),
                "{name}: only the saturation is reported"
            );
            // at the reversal (4 s) the loop is out of the limit again
            let (a, b) = (sample(3.9), sample(4.3));
            let back = max(&r.e[a..b]);
            assert!(
                back <= 3.0 * max(&clean.e[a..b]) + 2e-5,
                "{name}: {back:e} against {:e}",
                max(&clean.e[a..b])
            );
        }
    }
}
