//! Native runner: `eha run [SCENARIO.toml] [--out DIR]` runs a scenario in
//! the native closed loop, prints the metrics table and writes a CSV;
//! `eha params` lists every controller and plant parameter;
//! `eha campaign BATCH.toml` runs a batch of runs (scenario + overrides) and
//! prints one JSON metrics line per run (see simulation::campaign).

use eha_fmu::controller_filter::config::ControllerConfig;
use eha_fmu::models::plant_config::PlantConfig;
use eha_fmu::params::ParamTable;
use eha_fmu::simulation::closed_loop::{run, RunError};
use eha_fmu::simulation::metrics::Metrics;
use eha_fmu::simulation::scenario::Scenario;
use std::io::Write;
use std::path::PathBuf;
use std::process::ExitCode;

fn usage() -> ExitCode {
    eprintln!("usage: eha run [SCENARIO.toml] [--out DIR] [--set controller.NAME=VALUE ...]\n       eha params\n       eha campaign BATCH.toml|- [--check]   (one JSON outcome line per run)\n       eha campaign --describe [SCENARIO.toml]\n       eha surface TS Q_POS Q_VEL Q_ACC");
    ExitCode::from(2)
}

fn print_params<T: ParamTable>(title: &str) {
    println!("{title}");
    for s in T::specs() {
        println!(
            "  {:<22} {:<8?} {:<10} {:<8} {}",
            s.name,
            s.ty,
            s.unit,
            if s.tunable { "tunable" } else { "fixed" },
            s.description
        );
    }
}

fn main() -> ExitCode {
    let args: Vec<String> = std::env::args().skip(1).collect();
    match args.first().map(String::as_str) {
        Some("params") => {
            print_params::<ControllerConfig>("EhaController parameters");
            print_params::<PlantConfig>("EhaPlant parameters");
            ExitCode::SUCCESS
        }
        // LQ surface for diag(Q) at Ts, printed for cross-checks (scipy).
        Some("surface") if args.len() == 5 => {
            let v: Vec<f64> = match args[1..].iter().map(|a| a.parse()).collect() {
                Ok(v) => v,
                Err(_) => return usage(),
            };
            let q = nalgebra::Matrix3::from_diagonal(&nalgebra::Vector3::new(v[1], v[2], v[3]));
            match eha_fmu::surface::design(v[0], &q) {
                Ok(d) => {
                    println!("c {:?} {:?} {:?}", d.c[0], d.c[1], d.c[2]);
                    println!(
                        "p {:?} {:?} {:?} {:?}",
                        d.p[(0, 0)],
                        d.p[(0, 1)],
                        d.p[(1, 0)],
                        d.p[(1, 1)]
                    );
                    ExitCode::SUCCESS
                }
                Err(e) => {
                    eprintln!("error: {e:?}");
                    ExitCode::from(1)
                }
            }
        }
        Some("campaign") => campaign(&args[1..]),
        Some("run") => {
            let mut scenario_path = None;
            let mut out = PathBuf::from("out");
            let mut overrides: Vec<String> = Vec::new();
            let mut it = args[1..].iter();
            while let Some(a) = it.next() {
                match a.as_str() {
                    "--out" => match it.next() {
                        Some(d) => out = PathBuf::from(d),
                        None => return usage(),
                    },
                    "--set" => match it.next() {
                        Some(kv) => overrides.push(kv.clone()),
                        None => return usage(),
                    },
                    p => scenario_path = Some(PathBuf::from(p)),
                }
            }
            let scenario = match &scenario_path {
                Some(p) => match Scenario::load(p) {
                    Ok(s) => s,
                    Err(e) => {
                        eprintln!("error: {e}");
                        return ExitCode::from(2);
                    }
                },
                None => Scenario::default(),
            };
            let mut scenario = scenario;
            for kv in &overrides {
                if let Err(e) = scenario.apply_override(kv) {
                    eprintln!("error: --set {kv}: {e}");
                    return ExitCode::from(2);
                }
            }
            let mut stderr = std::io::stderr();
            let result = run(&scenario, |f| {
                let _ = write!(stderr, "\r{}: {:>3.0} %", scenario.name, f * 100.0);
            });
            eprintln!();
            let trace = match result {
                Ok(t) => t,
                Err(RunError::Config(e)) => {
                    eprintln!("error: {e}");
                    return ExitCode::from(2);
                }
                Err(e @ RunError::Diverged { .. }) => {
                    eprintln!("error: {e}");
                    return ExitCode::from(1);
                }
            };
            if let Err(e) = std::fs::create_dir_all(&out) {
                eprintln!("error: {}: {e}", out.display());
                return ExitCode::from(1);
            }
            let csv = out.join(format!("{}_native.csv", scenario.name));
            if let Err(e) = trace.write_csv(&csv) {
                eprintln!("error: {}: {e}", csv.display());
                return ExitCode::from(1);
            }
            print!(
                "{}",
                Metrics::of(&trace).table(&format!(
                    "{} (native, {} samples)",
                    scenario.name,
                    trace.rows()
                ))
            );
            println!("trace: {}", csv.display());
            ExitCode::SUCCESS
        }
        // EKF / KF cross-check (filterpy): `eha ekf-check IN.csv OUT.csv`
        // (the DSMC + EKF filter, M = 2) or `eha kf-check IN.csv OUT.csv`
        // (the linear KF of SMC + KF, M = 1), D's tuning; see filter_check.
        Some(cmd @ ("ekf-check" | "kf-check")) if args.len() == 3 => {
            use eha_fmu::estimators::ekf::Ekf;
            use eha_fmu::models::linear::{LinearEha, LinearEuler};
            use eha_fmu::models::nonlinear::{
                Friction, NonlinearEha, NonlinearEuler, ParameterSet,
            };
            const TS: f64 = 1e-3;
            const Q: [f64; 3] = [1e-4, 1e-7, 1e-11];
            let x0 = eha_fmu::models::State::zeros();
            let r = if cmd == "ekf-check" {
                let model = NonlinearEuler {
                    model: NonlinearEha::from_set(
                        ParameterSet::Thesis,
                        Friction::Tanh { lambda: 100.0 },
                    ),
                    ts: TS,
                };
                filter_check(
                    Ekf::<_, 2>::new(model, 1.0, Q, [1e-9; 2], x0),
                    &args[1],
                    &args[2],
                )
            } else {
                let model = LinearEuler::new(LinearEha::SEED, TS);
                filter_check(
                    Ekf::<_, 1>::new(model, 1.0, Q, [1e-9], x0),
                    &args[1],
                    &args[2],
                )
            };
            match r {
                Ok(()) => ExitCode::SUCCESS,
                Err(e) => {
                    eprintln!("error: {cmd}: {e}");
                    ExitCode::from(1)
                }
            }
        }
        _ => usage(),
    }
}

/// Run `filter` over the rows `u_prev,z_pos,z_vel` of the CSV `input` (an
/// optional header line first): per row predict(u_prev) (D(21)-(22): the
/// Jacobian at the previous posterior with u_{k-1}; row 0 predicts from x0),
/// then correct(z) (D(23)-(25), Joseph form; M = 1 reads z_pos only).
/// Writes one row per input row to `output`: the prior x_{k|k-1}, its
/// covariance P_{k|k-1} (row-major), the posterior x_{k|k} and P_{k|k}, in
/// Rust's shortest round-trip `{:e}` format.
fn filter_check<Mo, const M: usize>(
    mut filter: eha_fmu::estimators::ekf::Ekf<Mo, M>,
    input: &str,
    output: &str,
) -> Result<(), String>
where
    Mo: eha_fmu::models::DiscreteModel + Clone,
{
    use eha_fmu::estimators::Estimator;
    let text = std::fs::read_to_string(input).map_err(|e| format!("{input}: {e}"))?;
    let mut out = String::from("x_prior_pos,x_prior_vel,x_prior_acc");
    for p in ["p_prior", "p_post"] {
        if p == "p_post" {
            out.push_str(",x_post_pos,x_post_vel,x_post_acc");
        }
        for r in 0..3 {
            for c in 0..3 {
                out.push_str(&format!(",{p}_{r}{c}"));
            }
        }
    }
    out.push('\n');
    for (n, line) in text.lines().enumerate() {
        let line = line.trim();
        if line.is_empty() {
            continue;
        }
        let v: Result<Vec<f64>, _> = line.split(',').map(|f| f.trim().parse::<f64>()).collect();
        let v = match v {
            Ok(v) if v.len() == 3 => v,
            Err(_) if n == 0 => continue, // the header
            _ => return Err(format!("{input}:{}: expected u_prev,z_pos,z_vel", n + 1)),
        };
        filter.predict(v[0]);
        let (x_prior, p_prior) = (filter.prior(), filter.covariance());
        filter.correct(&nalgebra::Vector2::new(v[1], v[2]));
        let (x_post, p_post) = (filter.posterior(), filter.covariance());
        let mut row: Vec<String> = x_prior.iter().map(|x| format!("{x:e}")).collect();
        for (x, p) in [(None, p_prior), (Some(x_post), p_post)] {
            row.extend(x.iter().flat_map(|x| x.iter().map(|v| format!("{v:e}"))));
            row.extend((0..9).map(|i| format!("{:e}", p[(i / 3, i % 3)])));
        }
        out.push_str(&row.join(","));
        out.push('\n');
    }
    std::fs::write(output, out).map_err(|e| format!("{output}: {e}"))
}

/// `eha campaign BATCH.toml|- [--check]`: every run of the batch, one JSON
/// line each on stdout, in batch order (refused and diverged runs included);
/// `--check` validates each run's configuration without running it.
/// `eha campaign --describe [SCENARIO.toml]`: the scenario's parameters.
/// Exit 2 when the batch itself is malformed (nothing runs then).
fn campaign(args: &[String]) -> ExitCode {
    use eha_fmu::simulation::campaign::{execute, parse_batch, scenario_json};
    if args.first().map(String::as_str) == Some("--describe") {
        let s = match args.get(1) {
            Some(p) => Scenario::load(std::path::Path::new(p)),
            None => Ok(Scenario::default()),
        };
        return match s {
            Ok(s) => {
                println!("{}", scenario_json(&s));
                ExitCode::SUCCESS
            }
            Err(e) => {
                eprintln!("error: {e}");
                ExitCode::from(2)
            }
        };
    }
    let check = args.iter().any(|a| a == "--check");
    let Some(path) = args.iter().find(|a| *a != "--check") else {
        return usage();
    };
    let text = if path == "-" {
        let mut t = String::new();
        match std::io::Read::read_to_string(&mut std::io::stdin(), &mut t) {
            Ok(_) => Ok(t),
            Err(e) => Err(format!("stdin: {e}")),
        }
    } else {
        std::fs::read_to_string(path).map_err(|e| format!("{path}: {e}"))
    };
    let runs = match text.and_then(|t| {
        parse_batch(&t, |p| Scenario::load(std::path::Path::new(p)))
    }) {
        Ok(r) => r,
        Err(e) => {
            eprintln!("error: {e}");
            return ExitCode::from(2);
        }
    };
    let mut out = std::io::BufWriter::new(std::io::stdout().lock());
    for r in &runs {
        if writeln!(out, "{}", execute(r, check).to_json()).is_err() {
            return ExitCode::from(1);
        }
    }
    match out.flush() {
        Ok(()) => ExitCode::SUCCESS,
        Err(_) => ExitCode::from(1),
    }
}
