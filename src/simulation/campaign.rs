//! Batches of runs for uncertainty campaigns: each run is a base scenario
//! plus parameter overrides (by their table names, the FMU variable names),
//! executed in the native closed loop (`closed_loop::run`) and reduced to
//! one metrics row (`metrics::Metrics`). A run the configuration refuses or
//! that diverges is an outcome with a status and a message, never an error
//! of the batch.
//!
//! A batch is TOML:
//!
//! ```toml
//! base = "scenarios/default.toml"   # optional: the embedded default
//! [[run]]
//! id = 0
//! master = "jacobi"                 # optional: the base's order
//! stop_time = 2.0                   # optional: the base's stop time
//! controller = { dsmc_kc = 30.0 }
//! plant = { param_set = 0, b = 11.79 }
//! ```
//!
//! Each outcome is one line of JSON (floats in Rust's shortest round-trip
//! form, so a reader gets the same f64 bit for bit; non-finite as null).

use super::closed_loop::{run, Loop, RunError};
use super::metrics::Metrics;
use super::scenario::{apply, MasterOrder, Scenario};
use crate::models::nonlinear::{ParameterSet, COEFFICIENT_NAMES};
use crate::params::{ParamTable, ParamValue};

#[derive(Clone, Debug, PartialEq)]
pub struct RunSpec {
    pub id: i64,
    /// The run's complete scenario (base + overrides).
    pub scenario: Scenario,
}

#[derive(Clone, Debug, PartialEq, Eq)]
pub enum Status {
    Ok,
    /// The configuration was refused (as an FMU refuses it at initialisation).
    Refused,
    /// The loop diverged; the metrics are those of the samples before it.
    Diverged,
    /// Anything else went wrong (the FMU engine: an FMU that cannot be
    /// instantiated, ...), as eha_fmu.campaign's fmpy engine reports it.
    Error,
}

impl Status {
    pub fn name(&self) -> &'static str {
        match self {
            Status::Ok => "ok",
            Status::Refused => "refused",
            Status::Diverged => "diverged",
            Status::Error => "error",
        }
    }
}

#[derive(Clone, Debug, PartialEq)]
pub struct Outcome {
    pub id: i64,
    pub status: Status,
    pub message: String,
    /// Samples executed.
    pub samples: usize,
    pub metrics: Option<Metrics>,
}

/// Parse a batch; `load_base` reads the scenario named by `base`.
pub fn parse_batch(
    text: &str,
    load_base: impl Fn(&str) -> Result<Scenario, String>,
) -> Result<Vec<RunSpec>, String> {
    let doc: toml::Table = text
        .parse()
        .map_err(|e| format!("batch is not valid TOML: {e}"))?;
    for key in doc.keys() {
        if !["base", "run"].contains(&key.as_str()) {
            return Err(format!("unknown batch key '{key}'"));
        }
    }
    let base = match doc.get("base") {
        None => Scenario::default(),
        Some(v) => load_base(
            v.as_str()
                .ok_or("base must be a string (a scenario path)")?,
        )?,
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
        for key in t.keys() {
            if !["id", "master", "stop_time", "controller", "plant"].contains(&key.as_str()) {
                return Err(ctx(format!("unknown run key '{key}'")));
            }
        }
        let mut s = base.clone();
        if let Some(m) = t.get("master") {
            s.master =
                MasterOrder::parse(m.as_str().ok_or("master must be a string")?).map_err(ctx)?;
        }
        if let Some(v) = t.get("stop_time") {
            let st = v
                .as_float()
                .or_else(|| v.as_integer().map(|i| i as f64))
                .filter(|x| *x > 0.0 && x.is_finite())
                .ok_or_else(|| ctx("stop_time must be a number > 0".into()))?;
            s.stop_time = st;
        }
        apply(&mut s.controller, "controller", t.get("controller")).map_err(ctx)?;
        apply(&mut s.plant, "plant", t.get("plant")).map_err(ctx)?;
        out.push(RunSpec { id, scenario: s });
    }
    Ok(out)
}

/// Execute one run. With `check_only` the configuration is built (and so
/// validated exactly as the FMUs validate it at initialisation) but not run.
pub fn execute(spec: &RunSpec, check_only: bool) -> Outcome {
    let outcome = |status, message: String, samples, metrics| Outcome {
        id: spec.id,
        status,
        message,
        samples,
        metrics,
    };
    if check_only {
        return match Loop::new(&spec.scenario) {
            Ok(_) => outcome(Status::Ok, String::new(), 0, None),
            Err(e) => outcome(Status::Refused, e.to_string(), 0, None),
        };
    }
    match run(&spec.scenario, |_| {}) {
        Ok(trace) => outcome(
            Status::Ok,
            String::new(),
            trace.rows(),
            Some(Metrics::of(&trace)),
        ),
        Err(RunError::Config(e)) => outcome(Status::Refused, e, 0, None),
        Err(e @ RunError::Diverged { .. }) => {
            let RunError::Diverged { ref trace, .. } = e else {
                unreachable!()
            };
            let m = (trace.rows() > 0).then(|| Metrics::of(trace));
            outcome(Status::Diverged, e.to_string(), trace.rows(), m)
        }
    }
}

fn json_f64(x: f64) -> String {
    if x.is_finite() {
        format!("{x:?}")
    } else {
        "null".into()
    }
}

fn json_str(s: &str) -> String {
    let mut o = String::with_capacity(s.len() + 2);
    o.push('"');
    for c in s.chars() {
        match c {
            '"' => o.push_str("\\\""),
            '\\' => o.push_str("\\\\"),
            c if (c as u32) < 0x20 => o.push_str(&format!("\\u{:04x}", c as u32)),
            c => o.push(c),
        }
    }
    o.push('"');
    o
}

/// The metric columns of an outcome, in the names of eha_fmu.cosim.
pub const METRIC_NAMES: [&str; 16] = [
    "tracking_max_pos",
    "tracking_max_vel",
    "tracking_max_acc",
    "tracking_rms_pos",
    "tracking_rms_vel",
    "tracking_rms_acc",
    "estimation_max_pos",
    "estimation_max_vel",
    "estimation_max_acc",
    "estimation_rms_pos",
    "estimation_rms_vel",
    "estimation_rms_acc",
    "u_rms",
    "u_max",
    "converge_steps_pos",
    "converge_steps_acc",
];

fn metric_values(m: &Metrics) -> [f64; 16] {
    let t = |a: &[f64; 3]| *a;
    let [a, b, c] = t(&m.tracking_max);
    let [d, e, f] = t(&m.tracking_rms);
    let [g, h, i] = t(&m.estimation_max);
    let [j, k, l] = t(&m.estimation_rms);
    [
        a,
        b,
        c,
        d,
        e,
        f,
        g,
        h,
        i,
        j,
        k,
        l,
        m.u_rms,
        m.u_max,
        m.converge_steps_pos as f64,
        m.converge_steps_acc as f64,
    ]
}

impl Outcome {
    pub fn to_json(&self) -> String {
        let mut s = format!(
            "{{\"id\": {}, \"status\": {}, \"message\": {}, \"samples\": {}",
            self.id,
            json_str(self.status.name()),
            json_str(&self.message),
            self.samples
        );
        for (i, name) in METRIC_NAMES.iter().enumerate() {
            let v = match &self.metrics {
                Some(m) if i >= 14 => format!("{}", metric_values(m)[i] as usize),
                Some(m) => json_f64(metric_values(m)[i]),
                None => "null".into(),
            };
            s += &format!(", \"{name}\": {v}");
        }
        s.push('}');
        s
    }
}

fn param_json(v: Option<ParamValue>) -> String {
    match v {
        Some(ParamValue::Real(x)) => json_f64(x),
        Some(ParamValue::Integer(i)) => i.to_string(),
        Some(ParamValue::Boolean(b)) => b.to_string(),
        None => "null".into(),
    }
}

fn table_json<T: ParamTable>(cfg: &T, param_set: i32) -> String {
    // The coefficients a3..b in effect: a named parameter set replaces the
    // six custom values (param_set != 0), so the nominal a campaign scales
    // is the set's (ParameterSet::coefficients, what from_params uses).
    let resolved = (param_set != 0)
        .then(|| ParameterSet::from_code(param_set).map(|s| s.coefficients()))
        .flatten();
    let mut fields = Vec::new();
    for (i, spec) in T::specs().iter().enumerate() {
        let kind = match spec.ty {
            crate::params::ParamType::Real => "Real",
            crate::params::ParamType::Integer => "Integer",
            crate::params::ParamType::Boolean => "Boolean",
        };
        let coeff = COEFFICIENT_NAMES.iter().position(|n| *n == spec.name);
        let eff = match (&resolved, coeff) {
            (Some(c), Some(j)) => Some(ParamValue::Real(c[j])),
            _ => cfg.get(i),
        };
        fields.push(format!(
            "{}: {{\"type\": \"{kind}\", \"value\": {}, \"effective\": {}, \"tunable\": {}}}",
            json_str(spec.name),
            param_json(cfg.get(i)),
            param_json(eff),
            spec.tunable
        ));
    }
    format!("{{{}}}", fields.join(", "))
}

/// Every parameter of a scenario as JSON: type, value and the value in
/// effect (`effective` differs from `value` only for a3..b under a named
/// param_set), the stop time, the sample count and the master order.
pub fn scenario_json(s: &Scenario) -> String {
    format!(
        "{{\"name\": {}, \"stop_time\": {}, \"samples\": {}, \"master\": \"{}\", \"controller\": {}, \"plant\": {}}}",
        json_str(&s.name),
        json_f64(s.stop_time),
        s.samples(),
        s.master.name(),
        table_json(&s.controller, s.controller.param_set),
        table_json(&s.plant, s.plant.param_set)
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    fn no_base(_: &str) -> Result<Scenario, String> {
        Err("no base".into())
    }

    #[test]
    fn batch_names_bad_keys_and_values() {
        let e = parse_batch("[[run]]\nid = 1\nplant = { nope = 1.0 }\n", no_base).unwrap_err();
        assert!(e.contains("run 1") && e.contains("nope"), "{e}");
        let e = parse_batch("[[run]]\nid = 2\nspeed = 1\n", no_base).unwrap_err();
        assert!(e.contains("speed"), "{e}");
        let e = parse_batch("[[run]]\nplant = {}\n", no_base).unwrap_err();
        assert!(e.contains("id"), "{e}");
        let e = parse_batch("[[run]]\nid = 3\nmaster = \"x\"\n", no_base).unwrap_err();
        assert!(e.contains("run 3") && e.contains("master"), "{e}");
        assert!(parse_batch("base = \"x.toml\"\n", no_base).is_err());
    }

    #[test]
    fn refused_and_diverged_runs_are_outcomes() {
        let runs = parse_batch(
            "[[run]]\nid = 7\nstop_time = 0.01\nplant = { mass = -1.0 }\n\
             [[run]]\nid = 8\nstop_time = 0.5\ncontroller = { algorithm = 5, pid_kp = -1e7, u_max = 1e11 }\nplant = { u_max = 1e12 }\n\
             [[run]]\nid = 9\nstop_time = 0.01\n",
            no_base,
        )
        .unwrap();
        let o: Vec<Outcome> = runs.iter().map(|r| execute(r, false)).collect();
        assert_eq!(o[0].status, Status::Refused);
        assert!(o[0].message.contains("mass"), "{}", o[0].message);
        assert_eq!(o[1].status, Status::Diverged, "{:?}", o[1]);
        assert!(o[1].samples < 500);
        assert_eq!(o[2].status, Status::Ok);
        assert_eq!(o[2].samples, 10);
        // The outcome's metrics are the metrics of the same scenario's run.
        let direct = Metrics::of(&run(&runs[2].scenario, |_| {}).unwrap());
        assert_eq!(o[2].metrics.as_ref(), Some(&direct));
        let j = o[2].to_json();
        assert!(j.contains(&format!(
            "\"tracking_max_pos\": {:?}",
            direct.tracking_max[0]
        )));
        assert!(o[0].to_json().contains("\"tracking_max_pos\": null"));
    }

    #[test]
    fn effective_coefficients_follow_the_param_set() {
        let mut s = Scenario::default();
        s.plant.model = 2; // the reduced model reads the coefficients
        s.plant.param_set = 4;
        let j = scenario_json(&s);
        // ssmcf-perturbed: a2 = 46800 in effect, 39000 in the custom slot
        assert!(
            j.contains("\"a2\": {\"type\": \"Real\", \"value\": 39000.0, \"effective\": 46800.0"),
            "{j}"
        );
    }
}
