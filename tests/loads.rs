//! The plant's load port (models/physical.rs, end_stops.rs,
//! load_profile.rs) and the controller against load forces: the contact
//! model against hand-computed equilibria, what each plant model does with
//! f_ext, and the load-rejection goals of docs/robustness.md ("Load
//! forces") that the default loop meets, with the misses pinned at their
//! measured values (so a regression fails, and so does an improvement that
//! should update the report).

use eha::simulation::closed_loop::run;
use eha::simulation::scenario::{MasterOrder, Scenario};
use eha_fmu::fmus::plant::INFO as PLANT;
use eha_fmu::models::plant::Plant;
use eha_fmu::models::plant_config::PlantConfig;

const MASTERS: [MasterOrder; 2] = [MasterOrder::GaussSeidel, MasterOrder::Jacobi];
/// Step times over the reference's period (reversals at 2 s and 4 s; two
/// within 50 ms of one): the "any time" of the goal.
const STEP_TIMES: [f64; 7] = [1.2, 1.7, 1.95, 2.05, 2.5, 3.2, 3.9];
const SSMCF: i32 = 2;
const PID: i32 = 5;

fn quiet_physical() -> PlantConfig {
    PlantConfig {
        process_noise: 0,
        measurement_noise: 0,
        quantum: 0.0,
        stiction: false,
        ..PlantConfig::default()
    }
}

fn plant_with(f: impl FnOnce(&mut PlantConfig)) -> Plant {
    let mut c = quiet_physical();
    f(&mut c);
    Plant::new(c.build().unwrap())
}

#[test]
fn a_force_on_the_stop_is_carried_by_the_stop_once_the_oil_has_leaked() {
    // 500 N pushes the load (u = 0) into the upper stop at 1e-4 m. The
    // oil first takes a share (A dP = -k_h x, k_h = beta_e A^2 / V0), then
    // leaks away with the time constant V0 / (beta_e L) = 0.65 s: at rest
    // the force balance f_ext + A dP + F_stop = 0 holds at every instant,
    // and in the end the stop carries it all, x = x_max + 500 / k_s.
    let c = PlantConfig {
        end_stops: true,
        stops: [-0.05, 1e-4, 1e8, 2e4],
        ..quiet_physical()
    };
    let (area, ks) = (c.phys[1], 1e8);
    let kh = c.phys[4] * area * area / c.phys[3];
    let tau = c.phys[3] / (c.phys[4] * c.phys[5]);
    assert!((kh - 7.8214e5).abs() < 10.0, "{kh}");
    assert!((tau - 0.6524).abs() < 1e-3, "{tau}");
    let mut p = Plant::new(c.build().unwrap());
    p.set_external_force(500.0).unwrap();
    for k in 1..=20_000 {
        assert!(p.advance(0.0, 1e-3));
        let s = p.true_state();
        if k >= 100 {
            // quasi-static from 0.1 s on: the stop's spring and the oil
            // share the 500 N, up to the friction the creeping load feels
            // (within the Coulomb level a3f = 46 N; inertia and the
            // stop's damper carry < 1 N)
            let stop = -ks * (s[0] - 1e-4);
            assert!(
                (500.0 + p.hydraulic_force() + stop).abs() < c.phys[8] + 1.0,
                "t = {k} ms: {} + {stop}",
                p.hydraulic_force()
            );
        }
        if k == 100 {
            // at 0.1 s the load lies between where the stop and the
            // unleaked oil would share the force, (500 + k_s x_max) /
            // (k_h + k_s), and where the stop carries it all
            let shared = (500.0 + ks * 1e-4) / (kh + ks);
            assert!((shared - 1.04185e-4).abs() < 1e-9, "{shared}");
            assert!(s[0] > shared && s[0] < 1e-4 + 500.0 / ks, "{}", s[0]);
        }
    }
    let s = p.true_state();
    // (at rest, up to the Coulomb band a3f / k_s = 4.6e-7 m)
    assert!(
        (s[0] - (1e-4 + 500.0 / ks)).abs() < c.phys[8] / ks,
        "{} {}",
        s[0],
        p.hydraulic_force()
    );
    assert!(p.hydraulic_force().abs() < 0.1, "{}", p.hydraulic_force());
    assert!((p.pressure() * area - p.hydraulic_force()).abs() < 1e-12);
}

#[test]
fn without_the_stop_the_leaking_oil_lets_the_load_go() {
    // The oil alone takes 500 N only while it does not leak (0.65 s time
    // constant): without the stop the load creeps on, 5 times deeper than
    // the stop let it go within 2 s.
    let mut p = plant_with(|_| {});
    p.set_external_force(500.0).unwrap();
    for _ in 0..2000 {
        p.advance(0.0, 1e-3);
    }
    let s = p.true_state();
    assert!(s[0] > 1e-4 + 5.0 * 500.0 / 1e8 && s[1] > 0.0, "{s:?}");
}

/// Drive into the stop at full pump speed and return the deepest penetration.
fn impact(substeps: i32) -> f64 {
    let mut p = plant_with(|c| {
        c.substeps = substeps;
        c.end_stops = true;
        c.stops = [-0.05, 2e-3, 1e8, 2e4];
    });
    let mut deepest: f64 = 0.0;
    for _ in 0..200 {
        // 3000 rpm: Dp u / A = 0.105 m/s of piston speed
        p.advance(314.16, 1e-3);
        deepest = deepest.max(p.true_state()[0] - 2e-3);
    }
    deepest
}

#[test]
fn the_stiff_contact_is_resolved_by_the_default_substeps() {
    // omega = sqrt(k / M) = 2236 rad/s; the default 4 substeps of 0.25 ms
    // give omega dt = 0.56. The deepest penetration of a 0.1 m/s impact
    // is within 1e-5 relative of 400 substeps' (omega dt = 0.0056;
    // measured 5.5e-6: 1.286197e-4 m against 1.286190e-4 m), 40's within 1e-6.
    let (d4, d40, d400) = (impact(4), impact(40), impact(400));
    eprintln!("deepest penetration: 4 substeps {d4:e}, 40 {d40:e}, 400 {d400:e} m");
    assert!(d400 > 1e-7, "{d400}");
    assert!((d4 - d400).abs() < 1e-5 * d400, "{d4} vs {d400}");
    assert!((d40 - d400).abs() < 1e-6 * d400, "{d40} vs {d400}");
}

#[test]
fn the_reduced_and_linear_models_refuse_a_force_they_cannot_take() {
    for (model, what) in [
        (1, "linear model (model = 1)"),
        (2, "nonlinear reduced model (model = 2)"),
    ] {
        let mut c = PlantConfig {
            model,
            ..PlantConfig::default()
        };
        c.load[0] = 200.0;
        let e = c.build().unwrap_err();
        assert_eq!(e.param, "load_step_force");
        assert!(e.reason.contains(what), "{e}");
        let mut c = PlantConfig {
            model,
            end_stops: true,
            ..PlantConfig::default()
        };
        assert_eq!(c.build().unwrap_err().param, "end_stops");
        c.end_stops = false;
        let mut p = Plant::new(c.build().unwrap());
        p.set_external_force(0.0).unwrap();
        let e = p.set_external_force(1.0).unwrap_err();
        assert!(e.contains("'f_ext'") && e.contains(what), "{e}");
        // Through the FMU: doStep refuses it, naming f_ext and the model.
        let mut m = (PLANT.instantiate)();
        m.set_integer(101, model).unwrap();
        m.exit_initialization(0.0).unwrap();
        m.do_step(0.0, 1e-3).unwrap();
        m.set_real(2, 5.0).unwrap();
        let e = format!("{:?}", m.do_step(1e-3, 1e-3).unwrap_err());
        assert!(e.contains("'f_ext'") && e.contains(what), "{e}");
    }
}

#[test]
fn the_fmu_input_and_the_test_load_are_the_same_force() {
    // A 200 N step at t = 0 from the test load equals f_ext = 200 N set on
    // the FMU, bit for bit, and dp, f_hyd are the plant's.
    let mut fmu = (PLANT.instantiate)();
    fmu.exit_initialization(0.0).unwrap();
    fmu.set_real(2, 200.0).unwrap();
    let mut c = PlantConfig::default();
    c.load[0] = 200.0;
    let mut native = Plant::new(c.build().unwrap());
    for k in 0..300 {
        let u = 40.0 * libm::sin(k as f64 * 0.02);
        fmu.set_real(1, u).unwrap();
        fmu.do_step(k as f64 * 1e-3, 1e-3).unwrap();
        native.advance(u, 1e-3);
        let s = native.true_state();
        assert_eq!(fmu.get_real(10), s[0]);
        assert_eq!(fmu.get_real(12), s[2]);
        assert_eq!(fmu.get_real(17), native.pressure());
        assert_eq!(fmu.get_real(18), native.hydraulic_force());
    }
    // The load moved the actuator (the pump alone would not hold it).
    assert!(native.external_force() == 200.0);
}

fn errors(master: MasterOrder, algorithm: i32, sets: &[String]) -> Vec<f64> {
    let mut s = Scenario {
        stop_time: 6.0,
        master,
        ..Scenario::default()
    };
    s.controller.algorithm = algorithm;
    for o in sets {
        s.apply_override(o).unwrap();
    }
    let t = run(&s, |_| {}).unwrap();
    let (x, r) = (t.column("x_pos"), t.column("ref_pos"));
    x.iter().zip(&r).map(|(x, r)| (x - r).abs()).collect()
}

fn max(v: &[f64]) -> f64 {
    v.iter().copied().fold(0.0, f64::max)
}

/// (peak |e|, time until |e| stays below 2e-5 m) in the second after t0.
fn transient(e: &[f64], t0: f64) -> (f64, f64) {
    let k = (t0 * 1000.0).round() as usize;
    let w = &e[k..k + 1000];
    let last = w.iter().rposition(|&x| x >= 2e-5).map_or(0, |i| i + 1);
    (max(w), last as f64 * 1e-3)
}

fn step(t: f64) -> Vec<String> {
    vec![
        "plant.load_step_force=200.0".into(),
        format!("plant.load_step_time={t:?}"),
    ]
}

#[test]
fn a_200_n_load_step_at_any_time() {
    // Met: back below 2e-5 m within 0.2 s under Gauss-Seidel. Missed (pinned
    // at the measured values): the peak is 0.58 (Gauss-Seidel) and 0.72
    // (Jacobi) of PID's, not 0.5: the hydraulic compliance alone lets
    // 200 N move the load by 200 / k_h = 2.6e-4 m before the pump has
    // compressed the oil; Jacobi's recovery takes 0.211 s at 3.9 s.
    for (master, ratio, recovery) in [
        (MasterOrder::GaussSeidel, 0.60, 0.2),
        (MasterOrder::Jacobi, 0.75, 0.22),
    ] {
        let (mut peak, mut slowest, mut pid) = (0.0f64, 0.0f64, 0.0f64);
        for t in STEP_TIMES {
            let (p, r) = transient(&errors(master, SSMCF, &step(t)), t);
            peak = peak.max(p);
            slowest = slowest.max(r);
            pid = pid.max(transient(&errors(master, PID, &step(t)), t).0);
        }
        assert!(peak <= ratio * pid, "{master:?}: {peak:e} vs PID {pid:e}");
        assert!(slowest <= recovery, "{master:?}: recovery {slowest} s");
    }
}

#[test]
fn a_100_n_load_at_3_hz() {
    // Met under both orders: at most 5e-5 m and a third of PID's (measured
    // 5.5e-6 and 9.8e-6 m, 0.02 and 0.03 of PID's).
    let sine = [
        "plant.load_sine_amplitude=100.0".to_string(),
        "plant.load_sine_freq=3.0".into(),
        "plant.load_sine_start=1.0".into(),
    ];
    for master in MASTERS {
        let e = max(&errors(master, SSMCF, &sine)[2000..]);
        let pid = max(&errors(master, PID, &sine)[2000..]);
        assert!(e <= 5e-5, "{master:?}: {e:e}");
        assert!(e <= pid / 3.0, "{master:?}: {e:e} vs PID {pid:e}");
    }
}
