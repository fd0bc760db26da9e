//! One step of each estimator, of SMCF and SSMCF, and one closed-loop step.
use criterion::{criterion_group, criterion_main, Criterion};
use eha_fmu::controller_filter::config::ControllerConfig;
use eha_fmu::controller_filter::ControllerFilter;
use eha_fmu::estimators::ekf::Ekf;
use eha_fmu::estimators::svsf::{Svsf, SvsfDesign};
use eha_fmu::estimators::vsf::{Vsf, VsfDesign};
use eha_fmu::estimators::Estimator;
use eha_fmu::models::linear::{LinearEha, LinearEuler};
use eha_fmu::models::nonlinear::{Friction, NonlinearEha, NonlinearEuler, ParameterSet};
use eha_fmu::models::State;
use eha_fmu::simulation::closed_loop::Loop;
use eha_fmu::simulation::scenario::Scenario;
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

criterion_group!(step, benches);
criterion_main!(step);
