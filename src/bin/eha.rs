//! Native runner: `eha run [SCENARIO.toml] [--out DIR]` runs a scenario in
//! the native closed loop, prints the metrics table and writes a CSV;
//! `eha params` lists every controller and plant parameter.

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
    eprintln!("usage: eha run [SCENARIO.toml] [--out DIR] [--set controller.NAME=VALUE ...]\n       eha params\n       eha surface TS Q_POS Q_VEL Q_ACC");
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
        _ => usage(),
    }
}
