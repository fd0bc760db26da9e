//! A scenario is data: a TOML file with a name, a stop time and the values
//! of controller and plant parameters by their table names (the same names
//! as the FMU variables), read identically by the native runner and the
//! fmpy master.
//!
//! ```toml
//! name = "ssmcf_nominal"
//! description = "SSMCF on the nonlinear plant"
//! stop_time = 8.0
//! [controller]
//! algorithm = 2
//! [plant]
//! model = 2
//! ```

use super::external_reference::ExternalReference;
use crate::controller_filter::config::ControllerConfig;
use crate::models::plant_config::PlantConfig;
use crate::params::{ParamTable, ParamValue};

#[derive(Clone, Debug, PartialEq)]
pub struct Scenario {
    pub name: String,
    pub description: String,
    pub stop_time: f64,
    pub controller: ControllerConfig,
    pub plant: PlantConfig,
    /// The order in which the master exchanges values (SPEC 5).
    pub master: MasterOrder,
    /// The reference fed to the controller's xd_* inputs (controller
    /// `reference = 0`), if any (external_reference.rs).
    pub external_reference: Option<ExternalReference>,
}

pub use eha_core::closed_loop::MasterOrder;

impl Default for Scenario {
    /// The embedded default: SSMCF on the physical plant with stiction,
    /// periodic reference, "low" noise (SPEC 5.1).
    fn default() -> Self {
        Scenario {
            name: "default".into(),
            description:
                "SSMCF on the physical thesis plant with stiction, periodic reference, low noise"
                    .into(),
            stop_time: 8.0,
            controller: ControllerConfig::default(),
            plant: PlantConfig::default(),
            master: MasterOrder::GaussSeidel,
            external_reference: None,
        }
    }
}

pub(crate) fn value(v: &toml::Value) -> Option<ParamValue> {
    match v {
        toml::Value::Float(f) => Some(ParamValue::Real(*f)),
        toml::Value::Integer(i) => i32::try_from(*i).ok().map(ParamValue::Integer),
        toml::Value::Boolean(b) => Some(ParamValue::Boolean(*b)),
        _ => None,
    }
}

pub(crate) fn apply<T: ParamTable>(
    cfg: &mut T,
    section: &str,
    table: Option<&toml::Value>,
) -> Result<(), String> {
    let Some(table) = table else { return Ok(()) };
    let table = table
        .as_table()
        .ok_or_else(|| format!("[{section}] must be a table"))?;
    for (k, v) in table {
        let pv = value(v).ok_or_else(|| format!("[{section}] {k}: unsupported value {v}"))?;
        cfg.set_by_name(k, pv)
            .map_err(|e| format!("[{section}] {e}"))?;
    }
    Ok(())
}

impl Scenario {
    pub fn parse(text: &str) -> Result<Scenario, String> {
        let doc: toml::Table = text
            .parse()
            .map_err(|e| format!("scenario is not valid TOML: {e}"))?;
        let mut s = Scenario::default();
        for key in doc.keys() {
            if ![
                "name",
                "description",
                "stop_time",
                "controller",
                "plant",
                "master",
                "report",
                "external_reference",
            ]
            .contains(&key.as_str())
            {
                return Err(format!("unknown scenario key '{key}'"));
            }
        }
        if let Some(n) = doc.get("name").and_then(|v| v.as_str()) {
            s.name = n.into();
        }
        if let Some(d) = doc.get("description").and_then(|v| v.as_str()) {
            s.description = d.into();
        }
        if let Some(t) = doc.get("stop_time") {
            s.stop_time = t
                .as_float()
                .or_else(|| t.as_integer().map(|i| i as f64))
                .ok_or("stop_time must be a number")?;
        }
        if !(s.stop_time > 0.0 && s.stop_time.is_finite()) {
            return Err(format!("stop_time {} must be > 0", s.stop_time));
        }
        if let Some(m) = doc.get("master") {
            s.master = MasterOrder::parse(m.as_str().ok_or("master must be a string")?)?;
        }
        apply(&mut s.controller, "controller", doc.get("controller"))?;
        apply(&mut s.plant, "plant", doc.get("plant"))?;
        if let Some(r) = doc.get("external_reference") {
            let t = r.as_table().ok_or("external_reference must be a table")?;
            if s.controller.reference != 0 {
                return Err(format!(
                    "external_reference needs controller.reference = 0 (the xd_* inputs), not {}",
                    s.controller.reference
                ));
            }
            s.external_reference = Some(ExternalReference::parse(t, s.stop_time)?);
        }
        Ok(s)
    }

    pub fn load(path: &std::path::Path) -> Result<Scenario, String> {
        let text = std::fs::read_to_string(path).map_err(|e| format!("{}: {e}", path.display()))?;
        Scenario::parse(&text).map_err(|e| format!("{}: {e}", path.display()))
    }

    /// Apply `controller.NAME=VALUE` or `plant.NAME=VALUE` (TOML value syntax).
    pub fn apply_override(&mut self, kv: &str) -> Result<(), String> {
        let (key, val) = kv.split_once('=').ok_or("expected SECTION.NAME=VALUE")?;
        let (section, name) = key.split_once('.').ok_or("expected SECTION.NAME=VALUE")?;
        let doc: toml::Table = format!("v = {val}")
            .parse()
            .map_err(|e| format!("bad value: {e}"))?;
        let pv = value(&doc["v"]).ok_or("unsupported value")?;
        match section {
            "controller" => self.controller.set_by_name(name, pv),
            "plant" => self.plant.set_by_name(name, pv),
            _ => Err(format!("unknown section '{section}'")),
        }
    }

    /// Number of controller samples in [0, stop_time).
    pub fn samples(&self) -> usize {
        (self.stop_time / self.controller.ts - 1e-9).ceil() as usize
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn parses_and_names_bad_keys() {
        let s = Scenario::parse("name = \"x\"\nstop_time = 1\n[controller]\nalgorithm = 1\nsmc_kc = 5\n[plant]\nmodel = 1\n").unwrap();
        assert_eq!(s.controller.algorithm, 1);
        assert_eq!(s.controller.smc_kc, 5.0);
        assert_eq!(s.plant.model, 1);
        assert_eq!(s.samples(), 1000);
        assert!(Scenario::parse("[controller]\nnope = 1\n")
            .unwrap_err()
            .contains("nope"));
        assert!(Scenario::parse("[plant]\nmodel = 1.5\n")
            .unwrap_err()
            .contains("model"));
        assert!(Scenario::parse("stop_time = -1\n").is_err());
        assert_eq!(
            Scenario::parse("master = \"jacobi\"\n").unwrap().master,
            MasterOrder::Jacobi
        );
        assert!(Scenario::parse("master = \"parallel\"\n")
            .unwrap_err()
            .contains("parallel"));
    }
}
