//! Campaign batches on the FMU loop (`eha campaign BATCH --engine fmu`):
//! the batch format of simulation::campaign (what eha_fmu.campaign's
//! batch_toml writes), each run the base scenario with its overrides by
//! the FMUs' variable names; the FMUs are loaded once per batch and
//! instantiated per run. The outcomes are the native engine's JSON lines.

use super::master::{Engine, FmuScenario, RunError};
use crate::simulation::campaign::{Outcome, Status};
use crate::simulation::metrics::Metrics;
use crate::simulation::scenario::MasterOrder;
use std::path::Path;

/// One run: its id and complete scenario.
#[derive(Clone, Debug, PartialEq)]
pub struct FmuRun {
    pub id: i64,
    pub scenario: FmuScenario,
}

/// Parse a batch: `base` (a scenario path, else the embedded default: our
/// two FMUs from `fmu_dir`, no overrides) and its [[run]] tables.
/// `base_dir`: the folder the base's relative [fmus] paths start from
/// (None: the base file's folder).
pub fn parse_batch(
    text: &str,
    fmu_dir: &Path,
    base_dir: Option<&Path>,
) -> Result<Vec<FmuRun>, String> {
    let doc: toml::Table = text
        .parse()
        .map_err(|e| format!("batch is not valid TOML: {e}"))?;
    for key in doc.keys() {
        if !["base", "run"].contains(&key.as_str()) {
            return Err(format!("unknown batch key '{key}'"));
        }
    }
    let base = match doc.get("base") {
        None => FmuScenario::parse("", None, fmu_dir)?,
        Some(v) => {
            let p = Path::new(
                v.as_str()
                    .ok_or("base must be a string (a scenario path)")?,
            );
            match base_dir {
                Some(d) => FmuScenario::load_in(p, d, fmu_dir)?,
                None => FmuScenario::load(p, fmu_dir)?,
            }
        }
    };
    let runs = match doc.get("run") {
        None => return Ok(Vec::new()),
        Some(v) => v
            .as_array()
            .ok_or("run must be an array of tables [[run]]")?,
    };
    let mut out = Vec::with_capacity(runs.len());
    for (n, r) in runs.iter().enumerate() {
        let t = r
            .as_table()
            .ok_or_else(|| format!("run {n}: must be a table"))?;
        let id = t
            .get("id")
            .and_then(|v| v.as_integer())
            .ok_or_else(|| format!("run {n}: id must be an integer"))?;
        let ctx = |e: String| format!("run {id}: {e}");
        let mut s = base.clone();
        for (key, v) in t {
            match key.as_str() {
                "id" => {}
                "master" => {
                    s.master = MasterOrder::parse(v.as_str().ok_or("master must be a string")?)
                        .map_err(ctx)?
                }
                "stop_time" => {
                    s.stop_time = v
                        .as_float()
                        .or_else(|| v.as_integer().map(|i| i as f64))
                        .filter(|x| *x > 0.0 && x.is_finite())
                        .ok_or_else(|| ctx("stop_time must be a number > 0".into()))?
                }
                "controller" | "plant" | "load" => {
                    let o = v
                        .as_table()
                        .ok_or_else(|| ctx(format!("{key} must be a table")))?;
                    let role = s
                        .params
                        .keys()
                        .copied()
                        .find(|r| r.name() == key)
                        .ok_or_else(|| ctx(format!("no {key}")))?;
                    if key == "load" && s.fmus.load.is_none() && !o.is_empty() {
                        return Err(ctx(
                            "sets load parameters but [fmus] names no load FMU".into()
                        ));
                    }
                    let p = s.params.entry(role).or_default();
                    for (k, x) in o {
                        p.insert(k.clone(), x.clone());
                    }
                }
                other => return Err(ctx(format!("unknown run key '{other}'"))),
            }
        }
        out.push(FmuRun { id, scenario: s });
    }
    Ok(out)
}

/// Execute one run on a loaded engine (`check_only`: instantiate and
/// initialise only).
pub fn execute(engine: &Engine, run: &FmuRun, check_only: bool) -> Outcome {
    let outcome = |status, message: String, samples, metrics| Outcome {
        id: run.id,
        status,
        message,
        samples,
        metrics,
    };
    if check_only {
        return match engine.check(&run.scenario) {
            Ok(()) => outcome(Status::Ok, String::new(), 0, None),
            Err(RunError::Refused(e)) => outcome(Status::Refused, e, 0, None),
            Err(e) => outcome(Status::Error, e.to_string(), 0, None),
        };
    }
    match engine.run(&run.scenario, |_, _| {}) {
        Ok(t) => outcome(Status::Ok, String::new(), t.rows(), Some(Metrics::of(&t))),
        Err(RunError::Refused(e)) => outcome(Status::Refused, e, 0, None),
        Err(RunError::Error(e)) => outcome(Status::Error, e, 0, None),
        Err(RunError::Diverged { message, trace, .. }) => {
            let m = (trace.rows() > 0).then(|| Metrics::of(&trace));
            outcome(Status::Diverged, message, trace.rows(), m)
        }
    }
}
