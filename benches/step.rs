//! One step of each estimator, of SMCF and SSMCF, and one closed-loop step.
//!
//! The `peer_*` benchmarks replay the measurements of a native closed-loop
//! run of a scenario (the same samples `target/release/eha run` writes to
//! its CSV) into one controller, so that they do the work the numpy and
//! filterpy peers of benches/python/peers.py do on that CSV (issue 6;
//! scripts/bench.sh puts them side by side).
use criterion::{criterion_group, criterion_main, Criterion};
use eha::simulation::closed_loop::{run, Loop, Trace};
use eha::simulation::scenario::Scenario;
use eha_fmu::controller_filter::config::ControllerConfig;
use eha_fmu::controller_filter::ControllerFilter;
use eha_fmu::estimators::ekf::Ekf;
use eha_fmu::estimators::svsf::{Svsf, SvsfDesign};
use eha_fmu::estimators::vsf::{Vsf, VsfDesign};
use eha_fmu::estimators::Estimator;
use eha_fmu::models::linear::{LinearEha, LinearEuler};
use eha_fmu::models::nonlinear::{Friction, NonlinearEha, NonlinearEuler, ParameterSet};
use eha_fmu::models::State;
use nalgebra::Vector2;
use std::hint::black_box;

fn estimator<E: Estimator>(c: &mut Criterion, name: &str, mut e: E) {
    let mut k = 0u64;
    c.bench_function(name, |b| {
        b.iter(|| {
            k += 1;
            e.predict(black_box(1.0));
            e.correct(&black_box(Vector2::new(1e-6 * (k % 100) as f64, 1e-4)));
        })
    });
}

fn benches(c: &mut Criterion) {
    let lin = LinearEuler::new(LinearEha::SEED, 1e-3);
    let nl = NonlinearEuler {
        model: NonlinearEha::from_set(ParameterSet::Thesis, Friction::Tanh { lambda: 100.0 }),
        ts: 1e-3,
    };
    estimator(
        c,
        "vsf_step",
        Vsf::new(lin, VsfDesign::SEED, State::zeros()).unwrap(),
    );
    estimator(
        c,
        "svsf_revised_step",
        Svsf::new(
            nl,
            SvsfDesign {
                gamma: [0.1; 3],
                psi: [2e-7, 2e-4, 0.1],
                revised: true,
                unmeasured_scale: Some(1.0),
            },
            State::zeros(),
        ),
    );
    estimator(
        c,
        "ekf_step",
        Ekf::<_, 2>::new(nl, 1.0, [1e-4, 1e-7, 1e-11], [1e-9, 1e-9], State::zeros()),
    );
    for (name, algorithm) in [("smcf_step", 1), ("ssmcf_step", 2), ("dsmc_ekf_step", 4)] {
        let mut f = ControllerFilter::new(&ControllerConfig {
            algorithm,
            ..ControllerConfig::default()
        })
        .unwrap();
        c.bench_function(name, |b| {
            b.iter(|| {
                black_box(
                    f.step(black_box(1e-6), black_box(1e-4), &State::zeros())
                        .map(|o| o.u)
                        .unwrap_or(0.0),
                )
            })
        });
    }
    let mut lp = Loop::new(&Scenario::default()).unwrap();
    c.bench_function("closed_loop_step_ssmcf_nonlinear_rk4", |b| {
        b.iter(|| {
            if lp.step().is_err() {
                lp = Loop::new(&Scenario::default()).unwrap();
            }
        })
    });
}

/// A scenario of scenarios/ and its native closed-loop trace.
fn recorded(name: &str) -> (Scenario, Trace) {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("scenarios")
        .join(format!("{name}.toml"));
    let s = Scenario::load(&path).unwrap();
    let trace = run(&s, |_| {}).unwrap();
    (s, trace)
}

fn peers(c: &mut Criterion) {
    for (bench, scenario) in [
        ("peer_smcf_step", "smcf_linear"),
        ("peer_ssmcf_step", "default"),
        ("peer_dsmc_ekf_step", "dsmc_ekf"),
    ] {
        let (s, trace) = recorded(scenario);
        let (zp, zv) = (trace.column("z_pos"), trace.column("z_vel"));
        let mut f = ControllerFilter::new(&s.controller).unwrap();
        let mut k = 0usize;
        // The trace spans whole reference periods, so replaying it in a
        // cycle keeps the filter on a realistic trajectory.
        c.bench_function(bench, |b| {
            b.iter(|| {
                let i = k % zp.len();
                k += 1;
                black_box(
                    f.step(black_box(zp[i]), black_box(zv[i]), &State::zeros())
                        .map(|o| o.u)
                        .unwrap_or(f64::NAN),
                )
            })
        });
        assert!(f.outputs().u.is_finite(), "{bench}: the replay diverged");
    }
    // The EKF of the DSMC + EKF run alone (predict + correct on the run's
    // u_{k-1} and z_k): what filterpy's ExtendedKalmanFilter does per step.
    let (s, trace) = recorded("dsmc_ekf");
    let cfg = &s.controller;
    let set = ParameterSet::from_code(cfg.param_set).expect("a named param_set");
    let model = NonlinearEuler {
        model: NonlinearEha::from_set(
            set,
            Friction::Tanh {
                lambda: cfg.tanh_lambda,
            },
        ),
        ts: cfg.ts,
    };
    let mut ekf = Ekf::<_, 2>::new(
        model,
        cfg.ekf_p0,
        cfg.ekf_q,
        cfg.ekf_r,
        State::from(cfg.xhat0),
    );
    let (u, zp, zv) = (
        trace.column("u"),
        trace.column("z_pos"),
        trace.column("z_vel"),
    );
    let mut k = 1usize;
    c.bench_function("peer_ekf_predict_update", |b| {
        b.iter(|| {
            let i = k % zp.len();
            k += 1;
            ekf.predict(black_box(u[(i + u.len() - 1) % u.len()]));
            ekf.correct(&black_box(Vector2::new(zp[i], zv[i])));
            black_box(ekf.posterior()[0])
        })
    });
    assert!(ekf.posterior()[0].is_finite(), "EKF replay diverged");
}

criterion_group!(step, benches);
criterion_group!(peer, peers);
criterion_main!(step, peer);
