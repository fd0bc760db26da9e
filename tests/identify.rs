//! Identification from logs of the plant with known coefficients, design
//! from the identified model, closed loop on the plant that produced the
//! log, and the refusals of bad logs (src/identify, docs/identify.md).
//!
//! Seeds: the plant's noise seed and the excitation's phase seed differ
//! from the committed design's; `EHA_IDENTIFY_SEEDS=3,17,...` runs others.

use eha::identify::design::{design, Requirements};
use eha::identify::excitation::{self, Design};
use eha::identify::fit::{identify, FitError, Identification, Options};
use eha::identify::log::{Log, LogError};
use eha::simulation::closed_loop::run;
use eha::simulation::metrics::Metrics;
use eha::simulation::scenario::Scenario;
use eha_fmu::models::physical::PhysicalEha;
use eha_fmu::params::{ParamTable, ParamValue};

const DESIGN: &str = include_str!("../scenarios/identify/excitation.toml");

fn seeds() -> Vec<u64> {
    match std::env::var("EHA_IDENTIFY_SEEDS") {
        Ok(s) => s.split(',').filter_map(|x| x.trim().parse().ok()).collect(),
        Err(_) => vec![101, 2024],
    }
}

fn set(s: &mut Scenario, kv: &[(&str, ParamValue)]) {
    for (k, v) in kv {
        s.plant.set_by_name(k, *v).unwrap();
    }
}

/// The committed experiment on a plant (overrides by FMU name), seeded.
fn experiment(plant: &[(&str, ParamValue)], seed: u64) -> (Design, Log) {
    let mut d = Design::parse(DESIGN).unwrap();
    d.excitation.seed = seed;
    d.scenario.plant.seed = seed as i32;
    set(&mut d.scenario, plant);
    let log = excitation::run(&d).unwrap();
    (d, log)
}

fn rel(id: &Identification, name: &str, truth: f64) -> f64 {
    (id.value(name) - truth).abs() / truth.abs()
}

use ParamValue::{Boolean as B, Integer as I, Real as R};

fn check(id: &Identification, truth: &[(&str, f64, f64)], what: &str) {
    let failed = misses(id, truth, what);
    assert!(failed.is_empty(), "{what}: {}", failed.join("; "));
}

fn misses(id: &Identification, truth: &[(&str, f64, f64)], what: &str) -> Vec<String> {
    let mut failed = Vec::new();
    for &(name, t, tol) in truth {
        let e = rel(id, name, t);
        eprintln!(
            "{what}: {name} = {:.6e} (truth {t:.6e}, error {:.2} %, tolerance {:.0} %, 95 % CI [{:.4e}, {:.4e}])",
            id.value(name),
            100.0 * e,
            100.0 * tol,
            id.coefficient(name).unwrap().ci95_low,
            id.coefficient(name).unwrap().ci95_high
        );
        if e > tol {
            failed.push(format!(
                "{what}: {name}: {:.2} % > {:.0} %",
                100.0 * e,
                100.0 * tol
            ));
        }
    }
    failed
}

#[test]
fn reduced_plant_coefficients_within_tolerance() {
    // Thesis set (2.3), sign friction, "low" noise + 50 nm quantisation.
    for seed in seeds() {
        let (_, log) = experiment(&[("model", I(2))], seed);
        let id = identify(&log, &Options::default()).unwrap();
        check(
            &id,
            &[
                ("b", 13.1, 0.02),
                ("a2", 39000.0, 0.02),
                ("a3", -71.0, 0.10),
                ("a11", 2100.0, 0.10),
                ("a12", 1610.0, 0.10),
                ("a13", 3.5, 0.10),
            ],
            &format!("reduced, seed {seed}"),
        );
        // No reversal impulse on the reduced model: 0 within 0.05 m/s^2.
        assert!(
            id.value("reversal").abs() < 0.05,
            "{}",
            id.value("reversal")
        );
        assert!(id.fit.free_run_pos_fit_percent > 95.0, "{:?}", id.fit);
    }
}

fn physical_truth() -> Vec<(&'static str, f64, f64)> {
    let r = PhysicalEha::THESIS.reduced();
    let p = PhysicalEha::THESIS;
    vec![
        ("b", r.b, 0.02),
        ("a2", r.a2, 0.02),
        ("a3", r.a3, 0.10),
        ("a11", r.a11, 0.10),
        ("reversal", p.a3f / p.mass, 0.25),
        // a12 = kL a1f / M and a13 = kL a3f / M are the friction terms
        // scaled by the leakage rate kL = 1.5 1/s, the weakest terms of the
        // fit on the physical plant, and the reversal jump is seen only at
        // the reversals that do not stick. Measured over 8 runs (seeds 101,
        // 2024, 7, 88, with and without stiction): a3 <= 2.3 %, a11 <= 1.8 %,
        // b, a2 <= 0.1 %, reversal <= 15.4 %, a12 <= 22 %, a13 <= 16.5 %.
        ("a12", r.a12, 0.40),
        ("a13", r.a13, 0.40),
    ]
}

#[test]
fn physical_plant_coefficients_within_tolerance() {
    let mut failed = Vec::new();
    for stiction in [false, true] {
        for seed in seeds() {
            let (_, log) = experiment(&[("model", I(3)), ("stiction", B(stiction))], seed);
            let id = identify(&log, &Options::default()).unwrap();
            failed.extend(misses(
                &id,
                &physical_truth(),
                &format!("physical, stiction {stiction}, seed {seed}"),
            ));
        }
    }
    assert!(failed.is_empty(), "{}", failed.join("\n"));
}

/// Identify, design with default requirements, and run the designed
/// controller on `plant` with the default periodic reference.
fn closed_loop(plant: &[(&str, ParamValue)], seed: u64) -> (f64, f64) {
    let (d, log) = experiment(plant, seed);
    let id = identify(&log, &Options::default()).unwrap();
    let des = design(&id, &Requirements::default()).unwrap();
    assert!(des.e26_ok && des.layer_stable, "{des:?}");
    let mut s = Scenario::default();
    des.apply(&mut s.controller).unwrap();
    s.plant = d.scenario.plant.clone();
    s.plant.seed = seed as i32 + 1;
    let trace = run(&s, |_| {}).unwrap();
    (Metrics::of(&trace).tracking_max[0], des.predicted_max_error)
}

#[test]
fn designed_loop_tracks_on_the_plant_that_produced_the_log() {
    // The robust goal of the robustness work: max |e_pos| <= 1e-4 m.
    let seed = seeds()[0];
    for (what, plant, limit) in [
        ("reduced", vec![("model", I(2))], 1e-4),
        (
            "physical + stiction",
            vec![("model", I(3)), ("stiction", B(true))],
            1e-4,
        ),
    ] {
        let (e, predicted) = closed_loop(&plant, seed);
        eprintln!(
            "{what}: max |e_pos| = {e:.3e} m (predicted on the identified model {predicted:.3e} m)"
        );
        assert!(e <= limit, "{what}: {e:e} > {limit:e}");
    }
}

#[test]
fn plant_changed_by_20_percent_is_reidentified_and_tracked() {
    // Every reduced coefficient +20 % (b -20 %: the harder direction).
    let seed = seeds()[0];
    let truth = [
        -71.0 * 1.2,
        39000.0 * 1.2,
        2100.0 * 1.2,
        1610.0 * 1.2,
        3.5 * 1.2,
        13.1 * 0.8,
    ];
    let names = ["a3", "a2", "a11", "a12", "a13", "b"];
    let mut plant = vec![("model", I(2)), ("param_set", I(0))];
    for (n, t) in names.iter().zip(truth) {
        plant.push((n, R(t)));
    }
    let (_, log) = experiment(&plant, seed);
    let id = identify(&log, &Options::default()).unwrap();
    let tol = [0.10, 0.02, 0.10, 0.10, 0.10, 0.02];
    let spec: Vec<(&str, f64, f64)> = names
        .iter()
        .zip(truth)
        .zip(tol)
        .map(|((n, t), tol)| (*n, t, tol))
        .collect();
    check(&id, &spec, "reduced +20 %");
    let (e, predicted) = closed_loop(&plant, seed);
    eprintln!("reduced +20 %: max |e_pos| = {e:.3e} m (predicted {predicted:.3e} m)");
    assert!(e <= 1e-4, "{e:e}");
}

fn csv_of(log: &Log) -> String {
    log.to_csv()
}

#[test]
fn bad_logs_are_refused_with_row_and_column() {
    let (_, log) = experiment(&[("model", I(2))], 5);
    let good = csv_of(&log);
    let mut lines: Vec<String> = good.lines().map(String::from).collect();
    // NaN in z_vel on data row 1000 (file row 1001 + header = 1002).
    let mut nan = lines.clone();
    let f: Vec<&str> = nan[1001].split(',').collect();
    nan[1001] = format!("{},{},{},NaN", f[0], f[1], f[2]);
    let e = Log::parse(&nan.join("\n")).unwrap_err();
    assert!(e.to_string().contains("row 1002, column 'z_vel'"), "{e}");
    // A gap: 5 samples missing after data row 2000.
    let mut gap = lines.clone();
    gap.drain(2001..2006);
    let e = Log::parse(&gap.join("\n")).unwrap_err();
    assert!(matches!(e, LogError::Gap { row: 2002, .. }), "{e}");
    // Saturation: the pump limit below the logged peak.
    let e = identify(
        &log,
        &Options {
            u_max: Some(0.5 * log.u.iter().fold(0.0f64, |m, x| m.max(x.abs()))),
            ..Options::default()
        },
    )
    .unwrap_err();
    assert!(
        e.to_string().contains("column 'u'") && e.to_string().contains("pump limit"),
        "{e}"
    );
    // Non-uniform time on one row.
    let f: Vec<String> = lines[3001].split(',').map(String::from).collect();
    let t: f64 = f[0].parse().unwrap();
    lines[3001] = format!("{},{},{},{}", t + 3e-4, f[1], f[2], f[3]);
    let e = Log::parse(&lines.join("\n")).unwrap_err();
    assert!(matches!(e, LogError::NonUniform { row: 3002, .. }), "{e}");
}

#[test]
fn too_little_excitation_is_named() {
    // Driven one way at constant pump speed (open loop, no reversal):
    // the friction terms cannot be seen.
    use eha_fmu::models::plant::Plant;
    use eha_fmu::models::plant_config::PlantConfig;
    let mut plant = Plant::new(PlantConfig::default().build().unwrap());
    let mut one_way = Log {
        ts: 1e-3,
        time: vec![],
        u: vec![],
        z_pos: vec![],
        z_vel: Some(vec![]),
        unused_columns: vec![],
    };
    for k in 0..4000 {
        let z = plant.measurement();
        let u = 200.0 + 20.0 * libm::sin(k as f64 * 0.05);
        one_way.time.push(k as f64 * 1e-3);
        one_way.u.push(u);
        one_way.z_pos.push(z[0]);
        one_way.z_vel.as_mut().unwrap().push(z[1]);
        assert!(plant.advance(u, 1e-3));
    }
    let e = identify(&one_way, &Options::default()).unwrap_err();
    assert!(matches!(e, FitError::Excitation(_)), "{e}");
    assert!(e.to_string().contains("reversals"), "{e}");
    eprintln!("one way: {e}");
    // A rich log fails the conditioning check when the limit is tight, and
    // the message carries the condition number.
    let (_, log) = experiment(&[("model", I(2))], 9);
    let e = identify(
        &log,
        &Options {
            max_condition: 2.0,
            ..Options::default()
        },
    )
    .unwrap_err();
    match e {
        FitError::IllConditioned { condition, .. } => {
            assert!(condition > 2.0);
            assert!(e.to_string().contains("condition number"));
        }
        other => panic!("{other}"),
    }
    // A constant input.
    let mut flat = log.clone();
    flat.u.iter_mut().for_each(|u| *u = 1.0);
    let e = identify(&flat, &Options::default()).unwrap_err();
    assert!(e.to_string().contains("constant"), "{e}");
}

#[test]
fn design_checks_by_hand() {
    let (_, log) = experiment(&[("model", I(2))], 3);
    let id = identify(&log, &Options::default()).unwrap();
    let req = Requirements {
        uncertainty: 0.2,
        ..Requirements::default()
    };
    let d = design(&id, &req).unwrap();
    // beta from b +- 20 %: max(1.2, 1 / 0.8) = 1.25.
    assert!((d.beta - 1.25).abs() < 1e-12, "{}", d.beta);
    // E(26) at equality and the layer factor range of the module notes.
    assert!((d.kc - (d.sigma + 2.0 * d.eps)).abs() <= 1e-12 * d.kc);
    let b2 = d.beta * d.beta;
    let phi0 = 0.5 * d.ts * ((1.0 + b2) * d.sigma + 2.0 * b2 * d.eps);
    assert!((d.phi_min - phi0).abs() <= 1e-15);
    assert!((d.layer_factor_max - (1.0 - d.ts * d.kc / phi0)).abs() < 1e-12);
    assert!((d.layer_factor_min - (1.0 - b2 * d.ts * d.kc / phi0)).abs() < 1e-12);
    assert!(d.layer_stable && d.layer_factor_min > -1.0);
    // Sliding poles: zeta = 1 at 16 Hz -> a double real pole near
    // exp(-2 pi 16 Ts) (the DARE's discrete counterpart).
    let z = libm::exp(-2.0 * std::f64::consts::PI * 16.0 * 1e-3);
    for m in &d.sliding_pole_modulus {
        assert!((m - z).abs() < 0.01, "{m} vs {z}");
    }
    // The chosen Sigma is never below the analytic bound.
    assert!(d.sigma >= d.sigma_model);
    // Bad requirements are named.
    let e = design(
        &id,
        &Requirements {
            damping: 0.5,
            ..Requirements::default()
        },
    )
    .unwrap_err();
    assert!(e.contains("--damping"), "{e}");
    let e = design(
        &id,
        &Requirements {
            mu: 1.5,
            ..Requirements::default()
        },
    )
    .unwrap_err();
    assert!(e.contains("--mu"), "{e}");
}

#[test]
fn design_writes_friction_comp_from_the_reversal_term() {
    use eha::identify::design::{friction_comp, THESIS_REVERSAL};
    // The physical plant without stiction: every reversal is clean, so the
    // log determines c = a3f / M = 2.3 and the design keeps the SSMCF's
    // default share of it, 0.4 / 2.3 (src/identify/design.rs).
    let seed = seeds()[0];
    let (_, log) = experiment(&[("model", I(3)), ("stiction", B(false))], seed);
    let id = identify(&log, &Options::default()).unwrap();
    let c = id.coefficient("reversal").unwrap();
    assert!(c.identifiable, "{c:?}");
    let d = design(&id, &Requirements::default()).unwrap();
    let want = c.estimate * 0.4 / THESIS_REVERSAL;
    assert!(
        (d.friction_comp - want).abs() <= 1e-12 * want,
        "{} vs {want}",
        d.friction_comp
    );
    // c within 10 % of the truth: the feedforward within 10 % of 0.4.
    assert!((d.friction_comp - 0.4).abs() < 0.04, "{}", d.friction_comp);
    assert!(d.friction_comp_source.contains("identified reversal term"));
    let written = d.controller_params();
    assert!(written.contains(&("friction_comp", R(d.friction_comp))));
    // The reduced plant has no reversal jump: the log does not determine
    // c, the algorithm's default stays (-1) and the design says why.
    let (_, log) = experiment(&[("model", I(2))], seed);
    let id = identify(&log, &Options::default()).unwrap();
    let (fc, why) = friction_comp(&id, 2);
    assert_eq!(fc, -1.0, "{why}");
    assert!(why.contains("not identifiable"), "{why}");
    let d = design(&id, &Requirements::default()).unwrap();
    assert!(d.controller_params().contains(&("friction_comp", R(-1.0))));
}

/// `eha excitation --log` writes the design beside the log, `eha identify`
/// reads the pump limit from it and prints `not identifiable` for what the
/// log does not determine, `eha design` takes the limit from `--u-max` or
/// the report and says which.
#[test]
fn pump_limit_and_not_identifiable_through_the_command_line() {
    use std::process::Command;
    let dir = std::env::temp_dir().join(format!("eha_identify_cli_{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let eha = |args: &[&str]| {
        let o = Command::new(env!("CARGO_BIN_EXE_eha"))
            .args(args)
            .output()
            .unwrap();
        let out = String::from_utf8_lossy(&o.stdout).into_owned();
        assert!(
            o.status.success(),
            "eha {args:?}: {out}{}",
            String::from_utf8_lossy(&o.stderr)
        );
        out
    };
    let p = |f: &str| dir.join(f).to_string_lossy().into_owned();
    let design = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/scenarios/identify/excitation.toml"
    );
    eha(&["excitation", design, "--log", &p("log.csv")]);
    assert!(dir.join("log.scenario.toml").exists());
    let out = eha(&["identify", &p("log.csv"), "--out", &p("id")]);
    // The committed design runs the reduced plant at EhaPlant's default
    // pump limit (it does not set u_max).
    assert!(
        out.contains("pump limit 314.159") && out.contains("rad/s (from the log's scenario"),
        "{out}"
    );
    // The reduced plant has no reversal jump: its row says so.
    let row = out.lines().find(|l| l.starts_with("| reversal |")).unwrap();
    assert!(row.contains("| not identifiable |"), "{row}");
    let report = std::fs::read_to_string(dir.join("id/identified.report.toml")).unwrap();
    assert!(report.contains("status = \"not identifiable\""), "{report}");
    assert!(report.contains("pump_limit = 314.159"), "{report}");
    let rep = p("id/identified.report.toml");
    let out = eha(&["design", &rep, "--out", &p("d1.toml")]);
    assert!(
        out.contains("pump limit 314.159") && out.contains("rad/s (from the log's scenario"),
        "{out}"
    );
    assert!(
        out.contains("friction_comp -1.0000 m/s2 (-1, the algorithm's default (0.4): the reversal term is not identifiable"),
        "{out}"
    );
    let written = std::fs::read_to_string(dir.join("d1.toml")).unwrap();
    assert!(written.contains("u_max = 314.159"), "{written}");
    assert!(written.contains("friction_comp = -1.0\n"), "{written}");
    let out = eha(&["design", &rep, "--out", &p("d2.toml"), "--u-max", "250"]);
    assert!(out.contains("pump limit 250 rad/s (from --u-max)"), "{out}");
    let written = std::fs::read_to_string(dir.join("d2.toml")).unwrap();
    assert!(written.contains("u_max = 250.0\n"), "{written}");
    // Without a scenario beside the log: EhaPlant's default, said so.
    std::fs::remove_file(dir.join("log.scenario.toml")).unwrap();
    let out = eha(&["identify", &p("log.csv"), "--out", &p("id2")]);
    assert!(out.contains("pump limit: not known"), "{out}");
    let out = eha(&[
        "design",
        &p("id2/identified.report.toml"),
        "--out",
        &p("d3.toml"),
    ]);
    assert!(out.contains("from EhaPlant's default"), "{out}");
    std::fs::remove_dir_all(&dir).unwrap();
}

/// The measurement behind the design's friction_comp (docs/identify.md):
/// the designed loop on physical plants with stiction, max |e_pos| with the
/// design's friction_comp, without feedforward, with the SSMCF default 0.4
/// and with the whole identified c. Run:
/// `cargo test --release --test identify friction_comp_choices -- --ignored --nocapture`
#[test]
#[ignore]
fn friction_comp_choices() {
    let plants: Vec<(&str, Vec<(&str, ParamValue)>)> = vec![
        ("thesis", vec![]),
        (
            "mass 26.9 kg, a3f 55 N",
            vec![("mass", R(26.9)), ("a3f", R(55.0))],
        ),
        (
            "a3f 80 N, a1f 3e4",
            vec![("a3f", R(80.0)), ("a1f", R(3.0e4))],
        ),
        (
            "a3f 30 N, bulk modulus 3e8",
            vec![("a3f", R(30.0)), ("bulk_modulus", R(3.0e8))],
        ),
    ];
    println!("| plant | seed | c estimate | c identifiable | design's friction_comp | max \\|e_pos\\| design's | 0 | 0.4 (default) | c |");
    println!("|---|---|---|---|---|---|---|---|---|");
    for (name, changes) in &plants {
        for seed in [7001u64, 7002, 7003] {
            let mut plant = vec![("model", I(3)), ("stiction", B(true))];
            plant.extend(changes.iter().cloned());
            let (d, log) = experiment(&plant, seed);
            let id = identify(&log, &Options::default()).unwrap();
            let des = design(&id, &Requirements::default()).unwrap();
            let c = id.coefficient("reversal").unwrap();
            let mut errs = Vec::new();
            for fc in [des.friction_comp, 0.0, 0.4, c.estimate.max(0.0)] {
                let mut s = Scenario::default();
                des.apply(&mut s.controller).unwrap();
                s.controller.friction_comp = fc;
                s.plant = d.scenario.plant.clone();
                s.plant.seed = seed as i32 + 1;
                errs.push(match run(&s, |_| {}) {
                    Ok(trace) => format!("{:.2e} m", Metrics::of(&trace).tracking_max[0]),
                    Err(_) => "diverged".into(),
                });
            }
            println!(
                "| {name} | {seed} | {:.3} | {} | {:.3} | {} |",
                c.estimate,
                c.identifiable,
                des.friction_comp,
                errs.join(" | ")
            );
        }
    }
}
