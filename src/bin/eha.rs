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
    eprintln!("usage: eha run [SCENARIO.toml] [--out DIR] [--set controller.NAME=VALUE ...]\n       eha params\n       eha campaign BATCH.toml|- [--check]   (one JSON outcome line per run)\n       eha campaign --describe [SCENARIO.toml]\n       eha surface TS Q_POS Q_VEL Q_ACC\n       eha identify LOG.csv [--out DIR] [--name NAME] [--u-max U] [--filter-hz F] [--holdout X]\n       eha design REPORT.toml [--out FILE.toml] [--bandwidth-hz F | --q Q1,Q2,Q3] [--uncertainty X] [--u-max U]\n       eha excitation DESIGN.toml [--reference REF.csv] [--log LOG.csv]");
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
        Some("identify") => identify_cmd(&args[1..]),
        Some("design") => design_cmd(&args[1..]),
        Some("excitation") => excitation_cmd(&args[1..]),
        _ => usage(),
    }
}

/// `--name VALUE` pairs after positional arguments; an unknown option or a
/// missing or unparsable value is an error naming it.
fn options<'a>(
    args: &'a [String],
    known: &[&str],
) -> Result<(Vec<&'a str>, std::collections::BTreeMap<&'a str, &'a str>), String> {
    let mut pos = Vec::new();
    let mut opts = std::collections::BTreeMap::new();
    let mut it = args.iter();
    while let Some(a) = it.next() {
        if let Some(name) = a.strip_prefix("--") {
            if !known.contains(&name) {
                return Err(format!(
                    "unknown option --{name} (known: --{})",
                    known.join(", --")
                ));
            }
            let v = it.next().ok_or_else(|| format!("--{name} needs a value"))?;
            opts.insert(name, v.as_str());
        } else {
            pos.push(a.as_str());
        }
    }
    Ok((pos, opts))
}

fn num(
    opts: &std::collections::BTreeMap<&str, &str>,
    name: &str,
    default: f64,
) -> Result<f64, String> {
    match opts.get(name) {
        Some(v) => v.parse().map_err(|_| format!("--{name} {v}: not a number")),
        None => Ok(default),
    }
}

fn fail(cmd: &str, e: impl std::fmt::Display, code: u8) -> ExitCode {
    eprintln!("error: {cmd}: {e}");
    ExitCode::from(code)
}

/// `eha identify LOG.csv [--out DIR] [--name NAME] [--filter-hz F]
/// [--holdout FRACTION] [--u-max U] [--max-condition C] [--window SAMPLES]
/// [--min-reversals N] [--free-run FREE_RUN.csv]`: the reduced model from a log (src/identify/fit.rs),
/// written as DIR/NAME.toml (a scenario) and DIR/NAME.report.toml.
fn identify_cmd(args: &[String]) -> ExitCode {
    use eha_fmu::identify::{fit, log::Log, output};
    let known = [
        "out",
        "name",
        "filter-hz",
        "holdout",
        "u-max",
        "max-condition",
        "window",
        "min-reversals",
        "free-run",
    ];
    let (pos, opts) = match options(args, &known) {
        Ok(v) => v,
        Err(e) => return fail("identify", e, 2),
    };
    let [log_path] = pos[..] else {
        return fail("identify", "expected one LOG.csv", 2);
    };
    let d = fit::Options::default();
    let parsed = (|| -> Result<fit::Options, String> {
        Ok(fit::Options {
            filter_hz: num(&opts, "filter-hz", d.filter_hz)?,
            holdout: num(&opts, "holdout", d.holdout)?,
            u_max: opts
                .get("u-max")
                .map(|_| num(&opts, "u-max", 0.0))
                .transpose()?,
            max_condition: num(&opts, "max-condition", d.max_condition)?,
            free_run_window: num(&opts, "window", d.free_run_window as f64)? as usize,
            min_reversals: num(&opts, "min-reversals", d.min_reversals as f64)? as usize,
        })
    })();
    let o = match parsed {
        Ok(o) => o,
        Err(e) => return fail("identify", e, 2),
    };
    let log = match Log::load(std::path::Path::new(log_path)) {
        Ok(l) => l,
        Err(e) => return fail("identify", format!("{log_path}: {e}"), 1),
    };
    let id = match fit::identify(&log, &o) {
        Ok(id) => id,
        Err(e) => return fail("identify", format!("{log_path}: {e}"), 1),
    };
    let out = PathBuf::from(opts.get("out").copied().unwrap_or("out"));
    let name = opts.get("name").copied().unwrap_or("identified");
    let source = std::path::Path::new(log_path)
        .file_name()
        .map(|f| f.to_string_lossy().into_owned())
        .unwrap_or_default();
    let scenario = out.join(format!("{name}.toml"));
    let report = out.join(format!("{name}.report.toml"));
    let written = std::fs::create_dir_all(&out)
        .and_then(|_| std::fs::write(&scenario, output::identified_scenario(&id, &source)))
        .map_err(|e| e.to_string())
        .and_then(|_| output::report_toml(&id))
        .and_then(|r| std::fs::write(&report, r).map_err(|e| e.to_string()));
    if let Err(e) = written {
        return fail("identify", format!("{}: {e}", out.display()), 1);
    }
    if let Some(path) = opts.get("free-run") {
        let mut s = String::from("time,z_pos,pred_pos,vel,pred_vel,window\n");
        for r in &id.free_run_trace {
            s.push_str(&format!(
                "{:e},{:e},{:e},{:e},{:e},{}\n",
                r[0], r[1], r[2], r[3], r[4], r[5]
            ));
        }
        if let Err(e) = std::fs::write(path, s) {
            return fail("identify", format!("{path}: {e}"), 1);
        }
    }
    println!(
        "{source}: {} samples, Ts = {} s, velocity from {}, {} reversals, condition number {:.3e}",
        id.samples, id.ts, id.velocity_source, id.reversals, id.condition_number
    );
    println!("| coefficient | estimate | 95 % interval | unit |\n|---|---|---|---|");
    for c in &id.coefficients {
        println!(
            "| {} | {:.6e} | [{:.6e}, {:.6e}] | {} |",
            c.name, c.estimate, c.ci95_low, c.ci95_high, c.unit
        );
    }
    println!(
        "linear (at |x2| = {:.3e} m/s): omega_n = {:.4} rad/s, zeta = {:.4}, gain = {:.4}",
        id.linear.at_speed, id.linear.omega_n, id.linear.zeta, id.linear.gain
    );
    println!(
        "held-out fit: one-step NRMSE {:.4} (estimation {:.4}); free run over {} windows of {} s: position fit {:.2} % (RMSE {:.3e} m), velocity fit {:.2} % (RMSE {:.3e} m/s)",
        id.fit.one_step_nrmse_holdout,
        id.fit.one_step_nrmse_estimation,
        id.fit.free_run_windows,
        id.fit.free_run_window_s,
        id.fit.free_run_pos_fit_percent,
        id.fit.free_run_pos_rmse,
        id.fit.free_run_vel_fit_percent,
        id.fit.free_run_vel_rmse
    );
    println!(
        "scenario: {}\nreport: {}",
        scenario.display(),
        report.display()
    );
    ExitCode::SUCCESS
}

/// `eha design REPORT.toml [--out FILE.toml] [--ts S] [--u-max U]
/// [--bandwidth-hz F] [--damping Z] [--q QPOS,QVEL,QACC] [--uncertainty X]
/// [--eps-fraction X] [--mu X] [--reference N] [--ref-amplitude M]
/// [--ref-period S]`: the SSMCF design from an identification report
/// (src/identify/design.rs), written as a controller parameter file and
/// FILE.report.toml.
fn design_cmd(args: &[String]) -> ExitCode {
    use eha_fmu::identify::{design, fit::Identification, output};
    let known = [
        "out",
        "ts",
        "u-max",
        "bandwidth-hz",
        "damping",
        "q",
        "uncertainty",
        "eps-fraction",
        "mu",
        "reference",
        "ref-amplitude",
        "ref-period",
    ];
    let (pos, opts) = match options(args, &known) {
        Ok(v) => v,
        Err(e) => return fail("design", e, 2),
    };
    let [report_path] = pos[..] else {
        return fail("design", "expected one identification REPORT.toml", 2);
    };
    let id: Identification = match std::fs::read_to_string(report_path)
        .map_err(|e| e.to_string())
        .and_then(|t| toml::from_str(&t).map_err(|e| format!("not an identification report: {e}")))
    {
        Ok(id) => id,
        Err(e) => return fail("design", format!("{report_path}: {e}"), 1),
    };
    let d = design::Requirements {
        ts: id.ts,
        ..design::Requirements::default()
    };
    let req = (|| -> Result<design::Requirements, String> {
        let q = match opts.get("q") {
            Some(q) => {
                let v: Result<Vec<f64>, _> =
                    q.split(',').map(|x| x.trim().parse::<f64>()).collect();
                match v {
                    Ok(v) if v.len() == 3 => Some([v[0], v[1], v[2]]),
                    _ => return Err(format!("--q {q}: expected three numbers QPOS,QVEL,QACC")),
                }
            }
            None => None,
        };
        Ok(design::Requirements {
            ts: num(&opts, "ts", d.ts)?,
            u_max: num(&opts, "u-max", d.u_max)?,
            bandwidth_hz: num(&opts, "bandwidth-hz", d.bandwidth_hz)?,
            damping: num(&opts, "damping", d.damping)?,
            q,
            uncertainty: num(&opts, "uncertainty", d.uncertainty)?,
            eps_fraction: num(&opts, "eps-fraction", d.eps_fraction)?,
            mu: num(&opts, "mu", d.mu)?,
            reference: num(&opts, "reference", d.reference as f64)? as i32,
            ref_amplitude: num(&opts, "ref-amplitude", d.ref_amplitude)?,
            ref_period: num(&opts, "ref-period", d.ref_period)?,
        })
    })();
    let req = match req {
        Ok(r) => r,
        Err(e) => return fail("design", e, 2),
    };
    let des = match design::design(&id, &req) {
        Ok(d) => d,
        Err(e) => return fail("design", e, 1),
    };
    let out = PathBuf::from(opts.get("out").copied().unwrap_or("out/designed.toml"));
    let report = out.with_extension("report.toml");
    let source = std::path::Path::new(report_path)
        .file_name()
        .map(|f| f.to_string_lossy().into_owned())
        .unwrap_or_default();
    let written = out
        .parent()
        .map(|p| std::fs::create_dir_all(p).map_err(|e| e.to_string()))
        .unwrap_or(Ok(()))
        .and_then(|_| {
            std::fs::write(&out, output::designed_scenario(&des, &source))
                .map_err(|e| e.to_string())
        })
        .and_then(|_| output::report_toml(&des))
        .and_then(|r| std::fs::write(&report, r).map_err(|e| e.to_string()));
    if let Err(e) = written {
        return fail("design", format!("{}: {e}", out.display()), 1);
    }
    print!("{}", output::designed_scenario(&des, &source));
    println!(
        "controller: {}\nreport: {}",
        out.display(),
        report.display()
    );
    if des.e26_ok && des.layer_stable {
        ExitCode::SUCCESS
    } else {
        fail("design", "a check the seed requires failed (see above)", 1)
    }
}

/// `eha excitation DESIGN.toml [--reference REF.csv] [--log LOG.csv]`:
/// write the excitation reference (time, xd_pos, xd_vel, xd_acc) and/or run
/// the experiment natively and write its log (time, u, z_pos, z_vel).
fn excitation_cmd(args: &[String]) -> ExitCode {
    use eha_fmu::identify::excitation::{self, Design};
    let (pos, opts) = match options(args, &["reference", "log"]) {
        Ok(v) => v,
        Err(e) => return fail("excitation", e, 2),
    };
    let [path] = pos[..] else {
        return fail("excitation", "expected one DESIGN.toml", 2);
    };
    let design = match Design::load(std::path::Path::new(path)) {
        Ok(d) => d,
        Err(e) => return fail("excitation", e, 2),
    };
    if let Some(r) = opts.get("reference") {
        let ts = design.scenario.controller.ts;
        let mut s = String::from("time,xd_pos,xd_vel,xd_acc\n");
        for (k, x) in design.reference().iter().enumerate() {
            s.push_str(&format!(
                "{:e},{:e},{:e},{:e}\n",
                k as f64 * ts,
                x[0],
                x[1],
                x[2]
            ));
        }
        if let Err(e) = std::fs::write(r, s) {
            return fail("excitation", format!("{r}: {e}"), 1);
        }
        println!("reference: {r}");
    }
    if let Some(l) = opts.get("log") {
        let log = match excitation::run(&design) {
            Ok(l) => l,
            Err(e) => return fail("excitation", e, 1),
        };
        if let Err(e) = std::fs::write(l, log.to_csv()) {
            return fail("excitation", format!("{l}: {e}"), 1);
        }
        println!("log: {l} ({} samples)", log.len());
    }
    ExitCode::SUCCESS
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
