//! Do the identification's 95 % intervals hold? Fresh seeded logs of the
//! committed experiment (scenarios/identify/excitation.toml) per plant,
//! each identified; per coefficient, how often the interval contains the
//! plant's true coefficient. A coefficient marked `not identifiable` makes
//! no claim and counts as covered; how often that happens is reported
//! apart. "before" is the interval of the statistical (Newey-West) error
//! alone, the model taken as exact; "after" adds the structural error
//! (src/identify/fit.rs, `identify`).
//!
//! Plants: the reduced model (thesis set, sign friction), the physical
//! model with stiction (truth: the equivalent reduced coefficients of
//! SPEC 2.2 and a3f / M, as tests/identify.rs), and a physical plant with
//! other coefficients (heavier load, more friction: b = 9.74, a13 = 3.13).
//!
//! Seeds: `EHA_COVERAGE_SEEDS=FIRST,COUNT` (default 9101,20; the method was
//! developed on 2001-2016, 3000-3019, 4000-4015, 5000-5019, 6000-6019,
//! 9101-9120 and 9301-9320). `EHA_COVERAGE_PLANTS=reduced,physical,...`
//! selects plants (also `physical-1` .. `physical-4`, other coefficients);
//! `EHA_COVERAGE_TABLE=FILE` writes the table (docs/identify.md's is
//! docs/metrics/identify_coverage.md, from fresh seeds 9501-9520).

use eha::identify::excitation::{self, Design};
use eha::identify::fit::{identify, Identification, Options, PARAMS};
use eha_fmu::models::physical::PhysicalEha;
use eha_fmu::params::{ParamTable, ParamValue};

const DESIGN: &str = include_str!("../scenarios/identify/excitation.toml");

use ParamValue::{Boolean as B, Integer as I, Real as R};

struct Plant {
    name: &'static str,
    overrides: Vec<(&'static str, ParamValue)>,
    truth: [f64; 7],
}

/// A physical plant with stiction: the thesis' physics with `changes`.
fn physical(name: &'static str, changes: &[(&'static str, f64)]) -> Plant {
    let mut p = PhysicalEha::THESIS;
    let mut overrides = vec![("model", I(3)), ("stiction", B(true))];
    for &(k, v) in changes {
        overrides.push((k, R(v)));
        let field = match k {
            "mass" => &mut p.mass,
            "area" => &mut p.area,
            "displacement" => &mut p.displacement,
            "volume" => &mut p.volume,
            "bulk_modulus" => &mut p.bulk_modulus,
            "leakage" => &mut p.leakage,
            "a1f" => &mut p.a1f,
            "a2f" => &mut p.a2f,
            "a3f" => &mut p.a3f,
            _ => panic!("{k}"),
        };
        *field = v;
    }
    let r = p.reduced();
    Plant {
        name,
        overrides,
        truth: [r.a3, r.a2, r.a11, r.a12, r.a13, r.b, p.a3f / p.mass],
    }
}

fn plant(name: &str) -> Plant {
    match name {
        "reduced" => Plant {
            name: "reduced",
            overrides: vec![("model", I(2))],
            truth: [-71.0, 39000.0, 2100.0, 1610.0, 3.5, 13.1, 0.0],
        },
        "physical" => physical("physical", &[]),
        "physical-heavy" => physical("physical-heavy", &[("mass", 26.9), ("a3f", 55.0)]),
        "physical-1" => physical(
            "physical-1",
            &[
                ("mass", 26.0),
                ("a3f", 60.0),
                ("leakage", 8e-13),
                ("a1f", 1.5e4),
                ("a2f", -1100.0),
                ("volume", 7.5e-5),
            ],
        ),
        "physical-2" => physical(
            "physical-2",
            &[
                ("mass", 14.0),
                ("area", 4.5e-4),
                ("displacement", 1.4e-7),
                ("bulk_modulus", 1.6e8),
                ("a3f", 35.0),
                ("a2f", -1800.0),
                ("leakage", 3e-13),
            ],
        ),
        "physical-3" => physical(
            "physical-3",
            &[
                ("a3f", 80.0),
                ("a1f", 3.0e4),
                ("a2f", -1000.0),
                ("leakage", 1.2e-12),
            ],
        ),
        "physical-4" => physical(
            "physical-4",
            &[
                ("bulk_modulus", 3.0e8),
                ("a3f", 30.0),
                ("a1f", 1.0e4),
                ("volume", 6.0e-5),
            ],
        ),
        other => panic!("unknown plant {other}"),
    }
}

fn log_of(p: &Plant, seed: u64) -> eha::identify::log::Log {
    let mut d = Design::parse(DESIGN).unwrap();
    d.excitation.seed = seed;
    d.scenario.plant.seed = seed as i32;
    for (k, v) in &p.overrides {
        d.scenario.plant.set_by_name(k, *v).unwrap();
    }
    excitation::run(&d).unwrap()
}

/// Identify the logs of `seeds` on two threads (the machine's cores are
/// shared; each identification is single-threaded).
fn identifications(p: &Plant, seeds: &[u64]) -> Vec<(u64, Identification)> {
    let half = seeds.len().div_ceil(2).max(1);
    std::thread::scope(|s| {
        let jobs: Vec<_> = seeds
            .chunks(half)
            .map(|chunk| {
                s.spawn(move || {
                    chunk
                        .iter()
                        .map(|&seed| {
                            let id = identify(&log_of(p, seed), &Options::default())
                                .unwrap_or_else(|e| panic!("{}, seed {seed}: {e}", p.name));
                            (seed, id)
                        })
                        .collect::<Vec<_>>()
                })
            })
            .collect();
        jobs.into_iter().flat_map(|j| j.join().unwrap()).collect()
    })
}

fn median(mut x: Vec<f64>) -> f64 {
    if x.is_empty() {
        return f64::NAN;
    }
    x.sort_by(f64::total_cmp);
    x[x.len() / 2]
}

struct Row {
    name: &'static str,
    covered_before: f64,
    covered: f64,
    not_identifiable: f64,
    width_before: f64,
    width: f64,
}

fn coverage(p: &Plant, ids: &[(u64, Identification)]) -> Vec<Row> {
    let n = ids.len() as f64;
    (0..PARAMS.len())
        .map(|j| {
            let truth = p.truth[j];
            let (mut before, mut after, mut marked) = (0usize, 0usize, 0usize);
            let (mut wb, mut wa) = (Vec::new(), Vec::new());
            for (_, id) in ids {
                let c = &id.coefficients[j];
                let hb = 1.96 * c.statistical_std_error;
                if (c.estimate - truth).abs() <= hb {
                    before += 1;
                }
                let inside = c.ci95_low <= truth && truth <= c.ci95_high;
                if !c.identifiable {
                    marked += 1;
                }
                if inside || !c.identifiable {
                    after += 1;
                }
                // Width relative to the estimate (the reversal term of the
                // reduced plant, truth 0, has no scale: relative to 1 m/s^2).
                let scale = if truth == 0.0 { 1.0 } else { c.estimate.abs() };
                wb.push(2.0 * hb / scale);
                wa.push((c.ci95_high - c.ci95_low) / scale);
            }
            Row {
                name: PARAMS[j].0,
                covered_before: 100.0 * before as f64 / n,
                covered: 100.0 * after as f64 / n,
                not_identifiable: 100.0 * marked as f64 / n,
                width_before: median(wb),
                width: median(wa),
            }
        })
        .collect()
}

#[test]
fn intervals_cover_the_true_coefficients() {
    let (first, count) = match std::env::var("EHA_COVERAGE_SEEDS") {
        Ok(s) => {
            let v: Vec<u64> = s.split(',').filter_map(|x| x.trim().parse().ok()).collect();
            (v[0], v.get(1).copied().unwrap_or(20))
        }
        Err(_) => (9101, 20),
    };
    let seeds: Vec<u64> = (first..first + count).collect();
    let plants: Vec<Plant> = match std::env::var("EHA_COVERAGE_PLANTS") {
        Ok(s) => s.split(',').map(|x| plant(x.trim())).collect(),
        Err(_) => vec![plant("reduced"), plant("physical"), plant("physical-heavy")],
    };
    let t0 = std::time::Instant::now();
    let mut failed = Vec::new();
    let mut table = String::new();
    println!(
        "{} seeded logs per plant (seeds {first}..{}); covered: the 95 % interval contains the truth or the coefficient is marked not identifiable; width: median interval width / |estimate|",
        seeds.len(),
        first + count - 1
    );
    println!("| plant | coefficient | truth | covered before | covered | not identifiable | width before | width |");
    println!("|---|---|---|---|---|---|---|---|");
    for p in &plants {
        let ids = identifications(p, &seeds);
        for (j, r) in coverage(p, &ids).iter().enumerate() {
            let line = format!(
                "| {} | {} | {:.5} | {:.0} % | {:.0} % | {:.0} % | {:.2e} | {:.2e} |",
                p.name,
                r.name,
                p.truth[j],
                r.covered_before,
                r.covered,
                r.not_identifiable,
                r.width_before,
                r.width
            );
            println!("{line}");
            table.push_str(&line);
            table.push('\n');
            if r.covered < 90.0 {
                failed.push(format!("{} {}: covered {:.0} %", p.name, r.name, r.covered));
            }
        }
        // The input gain and the linear terms are what a design needs.
        for name in ["b", "a2", "a3"] {
            for (seed, id) in &ids {
                let c = id.coefficient(name).unwrap();
                if !c.identifiable {
                    failed.push(format!(
                        "{} seed {seed}: {name} = {:e} marked not identifiable ([{:e}, {:e}])",
                        p.name, c.estimate, c.ci95_low, c.ci95_high
                    ));
                }
            }
        }
    }
    println!("({:.1} s)", t0.elapsed().as_secs_f64());
    // The measured table for docs/identify.md (eha-report identify embeds
    // docs/metrics/identify_coverage.md).
    if let Ok(path) = std::env::var("EHA_COVERAGE_TABLE") {
        let head = format!(
            "{} seeded logs per plant (seeds {first}..{}).\n\n| plant | coefficient | truth | covered before | covered | not identifiable | width before | width |\n|---|---|---|---|---|---|---|---|\n",
            seeds.len(),
            first + count - 1
        );
        std::fs::write(&path, head + &table).unwrap();
    }
    assert!(failed.is_empty(), "{}", failed.join("\n"));
}
