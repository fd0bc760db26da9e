//! Native runner: the command line of the numerical core (`eha --help`,
//! `eha SUBCOMMAND --help` for every option and its meaning).
//! * `eha run [SCENARIO.toml] [--out DIR] [--set SECTION.NAME=VALUE ...]`
//!   runs a scenario in the native closed loop, prints the metrics table and
//!   writes DIR/NAME_native.csv;
//! * `eha params` lists every controller and plant parameter;
//! * `eha campaign BATCH.toml|- [--check]` runs a batch of runs (scenario +
//!   overrides) and prints one JSON metrics line per run (see
//!   simulation::campaign); `eha campaign --describe [SCENARIO.toml]` prints
//!   a scenario's parameters;
//! * `eha cosim [SCENARIO.toml] [--master ORDER] [--out DIR]` runs the
//!   scenario's FMUs (ours or foreign, `[fmus]`) in the Rust FMU master
//!   (src/cosim/) and writes DIR/NAME_fmu.csv as eha-cosim does;
//!   `eha campaign ... --engine fmu` runs a batch on it;
//! * `eha surface TS Q_POS Q_VEL Q_ACC`, `eha ekf-check IN.csv OUT.csv` and
//!   `eha kf-check IN.csv OUT.csv` print the LQ surface and run the filters
//!   for cross-checks (scipy, filterpy);
//! * `eha identify LOG.csv`, `eha design REPORT.toml` and `eha excitation
//!   DESIGN.toml` identify the reduced model, design the SSMCF from it and
//!   run the excitation experiment (src/identify/).
//!
//! Exit codes: 0 done; 2 a usage error (clap's code) or a scenario, batch or
//! requirement refused before anything ran; 1 any other failure (a run
//! diverged, I/O, a log or a design the checks refuse).

use clap::{Args, Parser, Subcommand};
use eha::controller_filter::config::ControllerConfig;
use eha::identify::{design, fit};
use eha::models::plant_config::PlantConfig;
use eha::params::ParamTable;
use eha::simulation::closed_loop::{run, RunError};
use eha::simulation::metrics::Metrics;
use eha::simulation::scenario::Scenario;
use std::io::Write;
use std::path::{Path, PathBuf};
use std::process::ExitCode;

/// Electrohydraulic actuator controller-filters: the native closed loop,
/// its parameters, campaigns, cross-checks, identification and design.
///
/// Exit codes: 0 done; 2 a usage error or a scenario, batch or requirement
/// refused before anything ran; 1 any other failure (a run diverged, I/O, a
/// log or a design the checks refuse).
#[derive(Parser)]
#[command(name = "eha", version, propagate_version = true)]
// The hand parser this replaced let a repeated option's last value win;
// scripts may rely on it.
#[command(args_override_self = true)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

// Each first paragraph is the line in `eha --help`; the rest shows in
// `eha SUBCOMMAND --help`.
#[derive(Subcommand)]
enum Command {
    /// Run a scenario in the native closed loop
    ///
    /// Prints the metrics table and writes the trace as DIR/NAME_native.csv
    /// (NAME: the scenario's name).
    Run(RunArgs),
    /// List every controller and plant parameter
    ///
    /// One line each: name, type, unit, tunable or fixed, meaning.
    Params,
    /// Run a batch of runs (scenario + overrides), one JSON line per run
    ///
    /// Every run of the batch, one JSON outcome line each on stdout, in batch
    /// order, refused and diverged runs included (src/simulation/campaign.rs).
    /// Exit 2 when the batch itself is malformed (nothing runs then).
    Campaign(CampaignArgs),
    /// Co-simulate a scenario's FMUs in the Rust FMU master
    ///
    /// Our two FMUs, or those the scenario's [fmus] section names (FMI 2.0
    /// or 3.0 Co-Simulation, connected by our names through its maps; every
    /// check is made before anything runs). Prints the connections made and
    /// the metrics table and writes DIR/NAME_fmu.csv, the columns and rows
    /// eha-cosim writes (src/cosim/).
    Cosim(CosimArgs),
    /// Print the LQ sliding surface for Q = diag(Q_POS, Q_VEL, Q_ACC) at TS
    ///
    /// Two lines: `c C1 C2 C3` (the surface) and `p P11 P12 P21 P22` (the
    /// Riccati solution), for cross-checks against scipy.
    Surface(SurfaceArgs),
    /// Run the DSMC + EKF filter (M = 2) over logged rows, for filterpy
    ///
    /// The EKF of DSMC + EKF on the thesis plant, D's tuning; per row
    /// predict(u_prev), then correct(z).
    EkfCheck(FilterCheckArgs),
    /// Run the linear KF of SMC + KF (M = 1) over logged rows, for filterpy
    ///
    /// The linear KF on the seed's linear model, D's tuning; per row
    /// predict(u_prev), then correct(z_pos).
    KfCheck(FilterCheckArgs),
    /// Identify the reduced model from a logged experiment
    ///
    /// Writes DIR/NAME.toml (a scenario with both FMUs' coefficients),
    /// DIR/NAME.ssv (the same as an SSP parameter set) and
    /// DIR/NAME.report.toml (estimates, 95 % intervals, fit); prints the
    /// coefficient table (src/identify/fit.rs).
    Identify(IdentifyArgs),
    /// Design the SSMCF from an identification report
    ///
    /// Writes the controller parameter file FILE.toml, FILE.ssv and
    /// FILE.report.toml and prints the parameters (src/identify/design.rs).
    /// Exit 1 when a check the seed requires (E(26), layer stability) fails.
    Design(DesignArgs),
    /// Write the excitation reference and/or run the experiment natively
    ///
    /// The reference: time, xd_pos, xd_vel, xd_acc; the log of the native
    /// run: time, u, z_pos, z_vel. Neither option: only the design is checked.
    Excitation(ExcitationArgs),
}

#[derive(Args)]
struct RunArgs {
    /// The scenario [default: the embedded default, SSMCF on the physical
    /// plant with stiction]
    #[arg(value_name = "SCENARIO.toml")]
    scenario: Option<PathBuf>,
    /// Directory the trace CSV is written to
    #[arg(long, value_name = "DIR", default_value = "out")]
    out: PathBuf,
    /// Override one parameter, e.g. controller.smc_kc=5 or
    /// plant.stiction=true (TOML value syntax); repeatable, applied in order
    #[arg(long = "set", value_name = "SECTION.NAME=VALUE")]
    overrides: Vec<String>,
}

#[derive(Args)]
struct CampaignArgs {
    /// The batch (src/simulation/campaign.rs), - for stdin
    #[arg(
        value_name = "BATCH.toml|-",
        required_unless_present = "describe",
        conflicts_with = "describe"
    )]
    batch: Option<String>,
    /// Validate each run's configuration without running it
    #[arg(long, conflicts_with = "describe")]
    check: bool,
    /// Print the scenario's parameters as JSON instead of running a batch
    /// [default scenario: the embedded default]
    #[arg(long, value_name = "SCENARIO.toml")]
    describe: Option<Option<PathBuf>>,
    /// The loop that runs each run: the native closed loop, or the FMUs
    /// through the Rust FMU master (the base scenario's [fmus], else ours)
    #[arg(
        long,
        value_enum,
        default_value = "native",
        conflicts_with = "describe"
    )]
    engine: Engine,
    /// The folder of our FMUs [default: $EHA_FMU_DIR, else fmu/ of the checkout]
    #[arg(long, value_name = "DIR")]
    fmu_dir: Option<PathBuf>,
    /// The folder the base scenario's relative [fmus] paths start from
    /// [default: the base file's folder]
    #[arg(long, value_name = "DIR")]
    base_dir: Option<PathBuf>,
}

#[derive(Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
enum Engine {
    Native,
    Fmu,
}

#[derive(Args)]
struct CosimArgs {
    /// The scenario [default: the embedded default on our two FMUs]
    #[arg(value_name = "SCENARIO.toml")]
    scenario: Option<PathBuf>,
    /// Master order [default: the scenario's, else gauss-seidel]
    #[arg(long, value_name = "ORDER", value_parser = ["gauss-seidel", "jacobi"])]
    master: Option<String>,
    /// Directory the trace CSV is written to
    #[arg(long, value_name = "DIR", default_value = "out")]
    out: PathBuf,
    /// Communication step h [default: the controller's Ts]
    #[arg(long, value_name = "H")]
    step: Option<f64>,
    /// The folder of our FMUs [default: $EHA_FMU_DIR, else fmu/ of the checkout]
    #[arg(long, value_name = "DIR")]
    fmu_dir: Option<PathBuf>,
}

// Every number may be negative (allow_negative_numbers; the list `--q`:
// allow_hyphen_values): the hand parser took any next word as the value,
// and a negative one reaches the check that says why it is refused.

#[derive(Args)]
struct SurfaceArgs {
    /// Sample time, s
    #[arg(allow_negative_numbers = true)]
    ts: f64,
    /// LQ weight on the position error
    #[arg(allow_negative_numbers = true)]
    q_pos: f64,
    /// LQ weight on the velocity error
    #[arg(allow_negative_numbers = true)]
    q_vel: f64,
    /// LQ weight on the acceleration error
    #[arg(allow_negative_numbers = true)]
    q_acc: f64,
}

#[derive(Args)]
struct FilterCheckArgs {
    /// Rows u_prev,z_pos,z_vel (an optional header line first)
    #[arg(value_name = "IN.csv")]
    input: PathBuf,
    /// One row per input row: the prior x_{k|k-1}, P_{k|k-1} (row-major),
    /// the posterior x_{k|k} and P_{k|k}
    #[arg(value_name = "OUT.csv")]
    output: PathBuf,
}

#[derive(Args)]
struct IdentifyArgs {
    /// The logged experiment: time,u,z_pos[,z_vel] at a fixed period
    #[arg(value_name = "LOG.csv")]
    log: PathBuf,
    /// Directory the scenario, parameter set and report are written to
    #[arg(long, value_name = "DIR", default_value = "out")]
    out: PathBuf,
    /// Base name of the files written (NAME.toml, NAME.ssv, NAME.report.toml)
    #[arg(long, default_value = "identified")]
    name: String,
    /// Cut-off of the state-variable filters that differentiate the log, Hz
    #[arg(long, value_name = "F", allow_negative_numbers = true,
          default_value_t = fit::Options::default().filter_hz)]
    filter_hz: f64,
    /// Fraction of the log (its end) held out for validation
    #[arg(long, value_name = "X", allow_negative_numbers = true,
          default_value_t = fit::Options::default().holdout)]
    holdout: f64,
    /// Pump limit, rad/s: rows whose |u| reaches it are refused (the pump
    /// clipped them) [default: not checked]
    #[arg(long, value_name = "U", allow_negative_numbers = true)]
    u_max: Option<f64>,
    /// Refuse fits whose scaled regressor matrix is worse conditioned
    #[arg(long, value_name = "C", allow_negative_numbers = true,
          default_value_t = fit::Options::default().max_condition)]
    max_condition: f64,
    /// Length of the free-run windows on the held-out part, samples
    // Counts are read as numbers and truncated, as the hand parser did
    // (a script may pass 50.0).
    #[arg(long, value_name = "SAMPLES", allow_negative_numbers = true,
          default_value_t = fit::Options::default().free_run_window as f64)]
    window: f64,
    /// Fewest velocity reversals the estimation part must contain
    #[arg(long, value_name = "N", allow_negative_numbers = true,
          default_value_t = fit::Options::default().min_reversals as f64)]
    min_reversals: f64,
    /// Also write the free-run trace (time, z_pos, pred_pos, vel, pred_vel,
    /// window) to this file
    #[arg(long, value_name = "FREE_RUN.csv")]
    free_run: Option<PathBuf>,
}

#[derive(Args)]
struct DesignArgs {
    /// The identification report (NAME.report.toml from `eha identify`)
    #[arg(value_name = "REPORT.toml")]
    report: PathBuf,
    /// The controller parameter file written; FILE.ssv (its SSP parameter
    /// set) and FILE.report.toml beside it
    #[arg(long, value_name = "FILE.toml", default_value = "out/designed.toml")]
    out: PathBuf,
    /// Controller sample time, s [default: the log's, from the report]
    #[arg(long, value_name = "S", allow_negative_numbers = true)]
    ts: Option<f64>,
    /// Pump limit, rad/s, written as the controller's u_max (a warning when
    /// the equivalent control needs more) [default: the report's, from the
    /// log's scenario, else EhaPlant's 314.16]
    #[arg(long, value_name = "U", allow_negative_numbers = true)]
    u_max: Option<f64>,
    /// Sliding bandwidth, Hz: the surface's continuous poles at
    /// s^2 + 2 zeta w s + w^2 (the LQ weights follow from it)
    #[arg(long, value_name = "F", allow_negative_numbers = true, conflicts_with = "q",
          default_value_t = design::Requirements::default().bandwidth_hz)]
    bandwidth_hz: f64,
    /// Damping zeta of the sliding poles, > 1/sqrt(2)
    #[arg(long, value_name = "Z", allow_negative_numbers = true, conflicts_with = "q",
          default_value_t = design::Requirements::default().damping)]
    damping: f64,
    /// Explicit LQ weights Q = diag(QPOS, QVEL, QACC) instead of a bandwidth
    #[arg(long, value_name = "QPOS,QVEL,QACC", value_parser = weights,
          allow_hyphen_values = true)]
    q: Option<[f64; 3]>,
    /// Relative coefficient error to be robust to on top of the 95 %
    /// intervals, in [0, 1)
    #[arg(long, value_name = "X", allow_negative_numbers = true,
          default_value_t = design::Requirements::default().uncertainty)]
    uncertainty: f64,
    /// Boundary-layer width eps as a fraction of Sigma (Kc = Sigma + 2 eps,
    /// E(26))
    #[arg(long, value_name = "X", allow_negative_numbers = true,
          default_value_t = design::Requirements::default().eps_fraction)]
    eps_fraction: f64,
    /// DSMC boundary-layer adjusting gain, 0 < mu < 1, E(27)
    #[arg(long, value_name = "X", allow_negative_numbers = true,
          default_value_t = design::Requirements::default().mu)]
    mu: f64,
    /// The reference the loop will track, for the envelope of Sigma: 1
    /// periodic, 2 sine, 3 quasi-step, 4 constant
    // Read as a number and truncated, as the hand parser did.
    #[arg(long, value_name = "N", allow_negative_numbers = true,
          default_value_t = f64::from(design::Requirements::default().reference))]
    reference: f64,
    /// Reference peak position, m (constant: its value)
    #[arg(long, value_name = "M", allow_negative_numbers = true,
          default_value_t = design::Requirements::default().ref_amplitude)]
    ref_amplitude: f64,
    /// Reference period (periodic, sine) or rise time (quasi-step), s
    #[arg(long, value_name = "S", allow_negative_numbers = true,
          default_value_t = design::Requirements::default().ref_period)]
    ref_period: f64,
}

#[derive(Args)]
struct ExcitationArgs {
    /// The experiment: a scenario (the loop) with an [excitation] table, see
    /// scenarios/identify/excitation.toml
    #[arg(value_name = "DESIGN.toml")]
    design: PathBuf,
    /// Write the reference to track (time, xd_pos, xd_vel, xd_acc) here
    #[arg(long, value_name = "REF.csv")]
    reference: Option<PathBuf>,
    /// Run the experiment natively and write its log (time, u, z_pos, z_vel)
    /// here
    #[arg(long, value_name = "LOG.csv")]
    log: Option<PathBuf>,
}

/// `--q QPOS,QVEL,QACC`: three comma-separated numbers.
fn weights(s: &str) -> Result<[f64; 3], String> {
    let v: Result<Vec<f64>, _> = s.split(',').map(|x| x.trim().parse::<f64>()).collect();
    match v {
        Ok(v) if v.len() == 3 => Ok([v[0], v[1], v[2]]),
        _ => Err("expected three numbers QPOS,QVEL,QACC".into()),
    }
}

fn main() -> ExitCode {
    match Cli::parse().command {
        Command::Run(a) => run_cmd(&a),
        Command::Params => {
            print_params::<ControllerConfig>("EhaController parameters");
            print_params::<PlantConfig>("EhaPlant parameters");
            ExitCode::SUCCESS
        }
        Command::Campaign(a) => campaign_cmd(&a),
        Command::Cosim(a) => cosim_cmd(&a),
        Command::Surface(a) => surface_cmd(&a),
        Command::EkfCheck(a) => match ekf_check(&a) {
            Ok(()) => ExitCode::SUCCESS,
            Err(e) => fail("ekf-check", e, 1),
        },
        Command::KfCheck(a) => match kf_check(&a) {
            Ok(()) => ExitCode::SUCCESS,
            Err(e) => fail("kf-check", e, 1),
        },
        Command::Identify(a) => identify_cmd(&a),
        Command::Design(a) => design_cmd(&a),
        Command::Excitation(a) => excitation_cmd(&a),
    }
}

fn fail(cmd: &str, e: impl std::fmt::Display, code: u8) -> ExitCode {
    eprintln!("error: {cmd}: {e}");
    ExitCode::from(code)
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

fn run_cmd(a: &RunArgs) -> ExitCode {
    let mut scenario = match &a.scenario {
        Some(p) => match Scenario::load(p) {
            Ok(s) => s,
            Err(e) => {
                eprintln!("error: {e}");
                return ExitCode::from(2);
            }
        },
        None => Scenario::default(),
    };
    for kv in &a.overrides {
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
    if let Err(e) = std::fs::create_dir_all(&a.out) {
        eprintln!("error: {}: {e}", a.out.display());
        return ExitCode::from(1);
    }
    let csv = a.out.join(format!("{}_native.csv", scenario.name));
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

/// LQ surface for diag(Q) at Ts, printed for cross-checks (scipy).
fn surface_cmd(a: &SurfaceArgs) -> ExitCode {
    let q = nalgebra::Matrix3::from_diagonal(&nalgebra::Vector3::new(a.q_pos, a.q_vel, a.q_acc));
    match eha::surface::design(a.ts, &q) {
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

// EKF / KF cross-check (filterpy): the DSMC + EKF filter (M = 2) or the
// linear KF of SMC + KF (M = 1), both with D's tuning; see filter_check.
const FILTER_CHECK_TS: f64 = 1e-3;
const FILTER_CHECK_Q: [f64; 3] = [1e-4, 1e-7, 1e-11];

fn ekf_check(a: &FilterCheckArgs) -> Result<(), String> {
    use eha::estimators::ekf::Ekf;
    use eha::models::nonlinear::{Friction, NonlinearEha, NonlinearEuler, ParameterSet};
    let model = NonlinearEuler {
        model: NonlinearEha::from_set(ParameterSet::Thesis, Friction::Tanh { lambda: 100.0 }),
        ts: FILTER_CHECK_TS,
    };
    let x0 = eha::models::State::zeros();
    filter_check(
        Ekf::<_, 2>::new(model, 1.0, FILTER_CHECK_Q, [1e-9; 2], x0),
        &a.input,
        &a.output,
    )
}

fn kf_check(a: &FilterCheckArgs) -> Result<(), String> {
    use eha::estimators::ekf::Ekf;
    use eha::models::linear::{LinearEha, LinearEuler};
    let model = LinearEuler::new(LinearEha::SEED, FILTER_CHECK_TS);
    let x0 = eha::models::State::zeros();
    filter_check(
        Ekf::<_, 1>::new(model, 1.0, FILTER_CHECK_Q, [1e-9], x0),
        &a.input,
        &a.output,
    )
}

impl IdentifyArgs {
    fn options(&self) -> fit::Options {
        fit::Options {
            filter_hz: self.filter_hz,
            holdout: self.holdout,
            u_max: self.u_max,
            max_condition: self.max_condition,
            free_run_window: self.window as usize,
            min_reversals: self.min_reversals as usize,
        }
    }
}

/// The reduced model from a log (src/identify/fit.rs), written as
/// DIR/NAME.toml (a scenario), DIR/NAME.ssv and DIR/NAME.report.toml.
fn identify_cmd(a: &IdentifyArgs) -> ExitCode {
    use eha::identify::{log::Log, output};
    let log_path = a.log.display();
    let log = match Log::load(&a.log) {
        Ok(l) => l,
        Err(e) => return fail("identify", format!("{log_path}: {e}"), 1),
    };
    // The pump limit: --u-max, else the scenario beside the log (both
    // also refuse rows at the limit); the report keeps it for `eha design`.
    let mut options = a.options();
    let mut limit_source = a.u_max.map(|_| "--u-max".to_string());
    if a.u_max.is_none() {
        match eha::identify::log::scenario_pump_limit(&a.log) {
            Ok(Some((u, path))) => {
                options.u_max = Some(u);
                limit_source = Some(format!("the log's scenario {}", path.display()));
            }
            Ok(None) => {}
            Err(e) => return fail("identify", e, 1),
        }
    }
    let mut id = match fit::identify(&log, &options) {
        Ok(id) => id,
        Err(e) => return fail("identify", format!("{log_path}: {e}"), 1),
    };
    id.pump_limit_source = limit_source.clone().unwrap_or_default();
    let (out, name) = (&a.out, a.name.as_str());
    let source = a
        .log
        .file_name()
        .map(|f| f.to_string_lossy().into_owned())
        .unwrap_or_default();
    let scenario = out.join(format!("{name}.toml"));
    let report = out.join(format!("{name}.report.toml"));
    let scenario_text = output::identified_scenario(&id, &source);
    let ssv = out.join(format!("{name}.ssv"));
    let written = std::fs::create_dir_all(out)
        .and_then(|_| std::fs::write(&scenario, &scenario_text))
        .map_err(|e| e.to_string())
        // The same parameters as an SSP parameter set (src/ssp.rs).
        .and_then(|_| eha::ssp::parameter_set(name, &scenario_text))
        .and_then(|set| std::fs::write(&ssv, set.xml).map_err(|e| e.to_string()))
        .and_then(|_| output::report_toml(&id))
        .and_then(|r| std::fs::write(&report, r).map_err(|e| e.to_string()));
    if let Err(e) = written {
        return fail("identify", format!("{}: {e}", out.display()), 1);
    }
    if let Some(path) = &a.free_run {
        let mut s = String::from("time,z_pos,pred_pos,vel,pred_vel,window\n");
        for r in &id.free_run_trace {
            s.push_str(&format!(
                "{:e},{:e},{:e},{:e},{:e},{}\n",
                r[0], r[1], r[2], r[3], r[4], r[5]
            ));
        }
        if let Err(e) = std::fs::write(path, s) {
            return fail("identify", format!("{}: {e}", path.display()), 1);
        }
    }
    println!(
        "{source}: {} samples, Ts = {} s, velocity from {}, {} reversals, condition number {:.3e}",
        id.samples, id.ts, id.velocity_source, id.reversals, id.condition_number
    );
    println!("| coefficient | estimate | 95 % interval | unit |\n|---|---|---|---|");
    for c in &id.coefficients {
        // An interval that contains 0 does not determine the coefficient
        // (not even its sign): said instead of the interval.
        let interval = if c.identifiable {
            format!("[{:.6e}, {:.6e}]", c.ci95_low, c.ci95_high)
        } else {
            "not identifiable".to_string()
        };
        println!(
            "| {} | {:.6e} | {interval} | {} |",
            c.name, c.estimate, c.unit
        );
    }
    match (id.pump_limit, &limit_source) {
        (Some(u), Some(src)) => println!("pump limit {u} rad/s (from {src})"),
        _ => println!(
            "pump limit: not known (no --u-max, no {} beside the log); saturation not checked",
            eha::identify::log::scenario_path(&a.log).display()
        ),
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
        "scenario: {}\nparameter set: {}\nreport: {}",
        scenario.display(),
        ssv.display(),
        report.display()
    );
    ExitCode::SUCCESS
}

impl DesignArgs {
    /// The requirements, the sample time defaulting to the log's.
    fn requirements(&self, id: &fit::Identification) -> design::Requirements {
        let (u_max, u_max_source) = design::pump_limit(self.u_max, id);
        design::Requirements {
            ts: self.ts.unwrap_or(id.ts),
            u_max,
            u_max_source,
            bandwidth_hz: self.bandwidth_hz,
            damping: self.damping,
            q: self.q,
            uncertainty: self.uncertainty,
            eps_fraction: self.eps_fraction,
            mu: self.mu,
            reference: self.reference as i32,
            ref_amplitude: self.ref_amplitude,
            ref_period: self.ref_period,
        }
    }
}

/// The SSMCF design from an identification report (src/identify/design.rs),
/// written as a controller parameter file, FILE.ssv and FILE.report.toml.
fn design_cmd(a: &DesignArgs) -> ExitCode {
    use eha::identify::{fit::Identification, output};
    let report_path = a.report.display();
    let id: Identification = match std::fs::read_to_string(&a.report)
        .map_err(|e| e.to_string())
        .and_then(|t| toml::from_str(&t).map_err(|e| format!("not an identification report: {e}")))
    {
        Ok(id) => id,
        Err(e) => return fail("design", format!("{report_path}: {e}"), 1),
    };
    let des = match design::design(&id, &a.requirements(&id)) {
        Ok(d) => d,
        Err(e) => return fail("design", e, 1),
    };
    let out = &a.out;
    let report = out.with_extension("report.toml");
    let source = a
        .report
        .file_name()
        .map(|f| f.to_string_lossy().into_owned())
        .unwrap_or_default();
    let written = out
        .parent()
        .map(|p| std::fs::create_dir_all(p).map_err(|e| e.to_string()))
        .unwrap_or(Ok(()))
        .and_then(|_| {
            std::fs::write(out, output::designed_scenario(&des, &source)).map_err(|e| e.to_string())
        })
        .and_then(|_| {
            let stem = out
                .file_stem()
                .map(|f| f.to_string_lossy().into_owned())
                .unwrap_or_default();
            eha::ssp::parameter_set(&stem, &output::designed_scenario(&des, &source))
        })
        .and_then(|set| {
            std::fs::write(out.with_extension("ssv"), set.xml).map_err(|e| e.to_string())
        })
        .and_then(|_| output::report_toml(&des))
        .and_then(|r| std::fs::write(&report, r).map_err(|e| e.to_string()));
    if let Err(e) = written {
        return fail("design", format!("{}: {e}", out.display()), 1);
    }
    print!("{}", output::designed_scenario(&des, &source));
    println!(
        "pump limit {} rad/s (from {})\nfriction_comp {:.4} m/s2 ({})",
        des.u_max, des.u_max_source, des.friction_comp, des.friction_comp_source
    );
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

/// Write the excitation reference (time, xd_pos, xd_vel, xd_acc) and/or run
/// the experiment natively and write its log (time, u, z_pos, z_vel).
fn excitation_cmd(a: &ExcitationArgs) -> ExitCode {
    use eha::identify::excitation::{self, Design};
    let design = match Design::load(&a.design) {
        Ok(d) => d,
        Err(e) => return fail("excitation", e, 2),
    };
    if let Some(r) = &a.reference {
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
            return fail("excitation", format!("{}: {e}", r.display()), 1);
        }
        println!("reference: {}", r.display());
    }
    if let Some(l) = &a.log {
        let log = match excitation::run(&design) {
            Ok(l) => l,
            Err(e) => return fail("excitation", e, 1),
        };
        // The design beside the log: `eha identify` reads the pump limit
        // from it (src/identify/log.rs, scenario_path).
        let scenario = eha::identify::log::scenario_path(l);
        let written = std::fs::write(l, log.to_csv()).and_then(|_| {
            std::fs::read_to_string(&a.design).and_then(|t| std::fs::write(&scenario, t))
        });
        if let Err(e) = written {
            return fail("excitation", format!("{}: {e}", l.display()), 1);
        }
        println!("log: {} ({} samples)", l.display(), log.len());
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
    mut filter: eha::estimators::ekf::Ekf<Mo, M>,
    input: &Path,
    output: &Path,
) -> Result<(), String>
where
    Mo: eha::models::DiscreteModel + Clone,
{
    use eha::estimators::Estimator;
    let text = std::fs::read_to_string(input).map_err(|e| format!("{}: {e}", input.display()))?;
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
            _ => {
                return Err(format!(
                    "{}:{}: expected u_prev,z_pos,z_vel",
                    input.display(),
                    n + 1
                ))
            }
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
    std::fs::write(output, out).map_err(|e| format!("{}: {e}", output.display()))
}

/// Every run of the batch, one JSON line each on stdout, in batch order
/// (refused and diverged runs included), or with `--check` each run's
/// configuration validated without running it; with `--describe` the
/// scenario's parameters. Exit 2 when the batch itself is malformed.
fn campaign_cmd(a: &CampaignArgs) -> ExitCode {
    use eha::simulation::campaign::{execute, parse_batch, scenario_json};
    if let Some(scenario) = &a.describe {
        let s = match scenario {
            Some(p) => Scenario::load(p),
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
    // clap requires the batch when --describe is absent.
    let path = a.batch.as_deref().unwrap_or("-");
    let text = if path == "-" {
        let mut t = String::new();
        match std::io::Read::read_to_string(&mut std::io::stdin(), &mut t) {
            Ok(_) => Ok(t),
            Err(e) => Err(format!("stdin: {e}")),
        }
    } else {
        std::fs::read_to_string(path).map_err(|e| format!("{path}: {e}"))
    };
    if a.engine == Engine::Fmu {
        return fmu_campaign(a, text);
    }
    let runs = match text.and_then(|t| parse_batch(&t, |p| Scenario::load(Path::new(p)))) {
        Ok(r) => r,
        Err(e) => {
            eprintln!("error: {e}");
            return ExitCode::from(2);
        }
    };
    let mut out = std::io::BufWriter::new(std::io::stdout().lock());
    for r in &runs {
        if writeln!(out, "{}", execute(r, a.check).to_json()).is_err() {
            return ExitCode::from(1);
        }
    }
    match out.flush() {
        Ok(()) => ExitCode::SUCCESS,
        Err(_) => ExitCode::from(1),
    }
}

/// `eha campaign --engine fmu`: the FMUs loaded once, every run's names
/// checked before the first runs (exit 2 naming what is wrong).
fn fmu_campaign(a: &CampaignArgs, text: Result<String, String>) -> ExitCode {
    use eha::cosim::campaign::{execute, parse_batch};
    let dir = a
        .fmu_dir
        .clone()
        .unwrap_or_else(eha::cosim::default_fmu_dir);
    let prepared = text.and_then(|t| {
        let runs = parse_batch(&t, &dir, a.base_dir.as_deref())?;
        let Some(first) = runs.first() else {
            return Ok(None);
        };
        let engine = eha::cosim::Engine::load(&first.scenario.fmus)?;
        for r in &runs {
            engine
                .check_names(&r.scenario)
                .map_err(|e| format!("run {}: {e}", r.id))?;
        }
        Ok(Some((engine, runs)))
    });
    let (engine, runs) = match prepared {
        Ok(Some(p)) => p,
        Ok(None) => return ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e}");
            return ExitCode::from(2);
        }
    };
    let mut out = std::io::BufWriter::new(std::io::stdout().lock());
    for r in &runs {
        if writeln!(out, "{}", execute(&engine, r, a.check).to_json()).is_err() {
            return ExitCode::from(1);
        }
    }
    match out.flush() {
        Ok(()) => ExitCode::SUCCESS,
        Err(_) => ExitCode::from(1),
    }
}

/// `eha cosim`: one scenario through the Rust FMU master.
fn cosim_cmd(a: &CosimArgs) -> ExitCode {
    use eha::cosim::{default_fmu_dir, write_cosim_csv, Engine as Master, FmuScenario, RunError};
    use eha::simulation::scenario::MasterOrder;
    let dir = a.fmu_dir.clone().unwrap_or_else(default_fmu_dir);
    let sc = match &a.scenario {
        Some(p) => FmuScenario::load(p, &dir),
        None => FmuScenario::parse("", None, &dir),
    };
    let prepared = sc.and_then(|mut sc| {
        if let Some(m) = &a.master {
            sc.master = MasterOrder::parse(m)?;
        }
        sc.step = a.step;
        let engine = Master::load(&sc.fmus)?;
        engine.check_names(&sc)?;
        Ok((sc, engine))
    });
    let (sc, engine) = match prepared {
        Ok(p) => p,
        Err(e) => return fail("cosim", e, 2),
    };
    eprintln!("connections:\n{}", engine.describe_connections());
    let name = sc.name.clone();
    let tty = std::io::IsTerminal::is_terminal(&std::io::stderr());
    let trace = engine.run(&sc, |k, n| {
        if tty {
            eprint!("\r{name}: {:3.0} %", 100.0 * k as f64 / n as f64);
        }
    });
    if tty {
        eprintln!("\r{name}: 100 %");
    }
    let trace = match trace {
        Ok(t) => t,
        Err(e @ RunError::Refused(_)) => return fail("cosim", e, 2),
        Err(e) => return fail("cosim", e, 1),
    };
    if let Err(e) = std::fs::create_dir_all(&a.out) {
        return fail("cosim", format!("{}: {e}", a.out.display()), 1);
    }
    let csv = a.out.join(format!("{name}_fmu.csv"));
    if let Err(e) = write_cosim_csv(&trace, &csv) {
        return fail("cosim", format!("{}: {e}", csv.display()), 1);
    }
    print!(
        "{}",
        Metrics::of(&trace).table(&format!(
            "{name} (Rust FMU co-simulation, {}, {} steps)",
            sc.master.name(),
            trace.rows()
        ))
    );
    println!("trace: {}", csv.display());
    ExitCode::SUCCESS
}
