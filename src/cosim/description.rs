//! What a master needs from an FMU's modelDescription.xml (FMI 2.0 section
//! 2.2, FMI 3.0 section 2.4): the version, the Co-Simulation model
//! identifier, the GUID / instantiation token and every variable's name,
//! value reference, causality, type and unit (its own `unit` attribute, else
//! the unit of its declared type).

use quick_xml::events::{BytesStart, Event};
use quick_xml::Reader;
use std::collections::{BTreeMap, HashMap};
use std::path::Path;

/// The FMI standard an FMU implements.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum FmiVersion {
    V2,
    V3,
}

impl FmiVersion {
    pub fn name(self) -> &'static str {
        match self {
            FmiVersion::V2 => "2.0",
            FmiVersion::V3 => "3.0",
        }
    }
}

/// A variable's type in the master's terms: FMI 2.0 Real / Integer /
/// Boolean are FMI 3.0 Float64 / Int32 / Boolean; anything else (String,
/// Float32, Int64, ...) keeps its element name and connects to nothing.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum Kind {
    Real,
    Integer,
    Boolean,
    Other(String),
}

impl Kind {
    fn of(element: &str) -> Kind {
        match element {
            "Real" | "Float64" => Kind::Real,
            "Integer" | "Int32" => Kind::Integer,
            "Boolean" => Kind::Boolean,
            other => Kind::Other(other.to_string()),
        }
    }
    /// The name in both standards, e.g. "Real/Float64".
    pub fn name(&self) -> String {
        match self {
            Kind::Real => "Real/Float64".into(),
            Kind::Integer => "Integer/Int32".into(),
            Kind::Boolean => "Boolean".into(),
            Kind::Other(s) => s.clone(),
        }
    }
}

#[derive(Clone, Debug, PartialEq)]
pub struct Var {
    pub name: String,
    pub vr: u32,
    /// "parameter", "input", "output", "local", ... as written (default "local").
    pub causality: String,
    pub kind: Kind,
    /// The declared unit ("" when none is declared).
    pub unit: String,
}

/// A unit's BaseUnit (FMI 2.0 section 2.2.2, FMI 3.0 section 2.4.3; the
/// attributes SSC 1.0's BaseUnit has too): value_SI = factor * value + offset,
/// in the SI base units kg, m, s, A, K, mol, cd, rad to these exponents
/// (units::BASE_NAMES order).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SiUnit {
    pub exponents: [i32; 8],
    pub factor: f64,
    pub offset: f64,
}

impl SiUnit {
    /// A BaseUnit element's attributes; a malformed number names the unit.
    fn parse(unit: &str, a: &HashMap<String, String>) -> Result<SiUnit, String> {
        let mut u = SiUnit {
            exponents: [0; 8],
            factor: 1.0,
            offset: 0.0,
        };
        let bad =
            |k: &str, v: &str| format!("unit \"{unit}\": BaseUnit {k}=\"{v}\" is not a number");
        for (i, k) in crate::fmi::units::BASE_NAMES.iter().enumerate() {
            if let Some(v) = a.get(*k) {
                u.exponents[i] = v.trim().parse().map_err(|_| bad(k, v))?;
            }
        }
        for (k, x) in [("factor", &mut u.factor), ("offset", &mut u.offset)] {
            if let Some(v) = a.get(k) {
                *x = v.trim().parse().map_err(|_| bad(k, v))?;
            }
        }
        Ok(u)
    }
}

#[derive(Clone, Debug, PartialEq)]
pub struct Description {
    pub version: FmiVersion,
    pub model_name: String,
    /// FMI 2.0 guid, FMI 3.0 instantiationToken.
    pub token: String,
    /// The CoSimulation element's modelIdentifier; None: not Co-Simulation.
    pub cs_identifier: Option<String>,
    /// DefaultExperiment's stepSize, if given.
    pub default_step: Option<f64>,
    pub vars: Vec<Var>,
    /// UnitDefinitions that carry a BaseUnit, by unit name (a Unit without
    /// one has no known decomposition and is not listed).
    pub units: BTreeMap<String, SiUnit>,
    index: HashMap<String, usize>,
}

fn attrs(e: &BytesStart) -> Result<HashMap<String, String>, String> {
    let mut out = HashMap::new();
    for a in e.attributes() {
        let a = a.map_err(|e| format!("malformed attribute: {e}"))?;
        let v = a
            .normalized_value(quick_xml::XmlVersion::Explicit1_0)
            .map_err(|e| format!("bad attribute value: {e}"))?;
        out.insert(a.key.as_ref().to_string(), v.into_owned());
    }
    Ok(out)
}

/// A variable as read: its attributes, its type element's name and that
/// element's attributes (FMI 3.0: the same element twice).
type RawVar = (HashMap<String, String>, String, HashMap<String, String>);

const FMI3_TYPES: [&str; 13] = [
    "Float32", "Float64", "Int8", "UInt8", "Int16", "UInt16", "Int32", "UInt32", "Int64", "UInt64",
    "Boolean", "String", "Binary",
];

impl Description {
    pub fn parse(xml: &str) -> Result<Description, String> {
        let mut r = Reader::from_str(xml);
        r.config_mut().trim_text(true);
        let mut stack: Vec<String> = Vec::new();
        let mut version = None;
        let (mut model_name, mut token, mut cs) = (String::new(), String::new(), None);
        let mut default_step = None;
        // declared type name -> unit
        let mut type_units: HashMap<String, String> = HashMap::new();
        let mut pending_type: Option<String> = None;
        // FMI 2.0: ScalarVariable's attributes wait for their type element
        let mut scalar: Option<HashMap<String, String>> = None;
        let mut raw: Vec<RawVar> = Vec::new();
        let mut units: BTreeMap<String, SiUnit> = BTreeMap::new();
        let mut pending_unit: Option<String> = None;
        loop {
            let ev = r
                .read_event()
                .map_err(|e| format!("modelDescription.xml is not well-formed XML: {e}"))?;
            let (e, empty) = match &ev {
                Event::Start(e) => (e, false),
                Event::Empty(e) => (e, true),
                Event::End(_) => {
                    if stack.pop().as_deref() == Some("ScalarVariable") {
                        scalar = None;
                    }
                    continue;
                }
                Event::Eof => break,
                _ => continue,
            };
            let name = e.name().as_ref().to_string();
            let a = attrs(e)?;
            let parent = stack.last().map(String::as_str);
            match (parent, name.as_str()) {
                (None, "fmiModelDescription") => {
                    let v = a.get("fmiVersion").map(String::as_str).unwrap_or("");
                    version = Some(if v.starts_with("2.") {
                        FmiVersion::V2
                    } else if v.starts_with("3.") {
                        FmiVersion::V3
                    } else {
                        return Err(format!("fmiVersion \"{v}\" is neither FMI 2.0 nor FMI 3.0"));
                    });
                    model_name = a.get("modelName").cloned().unwrap_or_default();
                    token = a
                        .get("guid")
                        .or_else(|| a.get("instantiationToken"))
                        .cloned()
                        .unwrap_or_default();
                }
                (Some("fmiModelDescription"), "CoSimulation") => {
                    cs =
                        Some(a.get("modelIdentifier").cloned().ok_or(
                            "the CoSimulation element has no modelIdentifier".to_string(),
                        )?);
                }
                (Some("fmiModelDescription"), "DefaultExperiment") => {
                    default_step = a.get("stepSize").and_then(|v| v.parse().ok());
                }
                (Some("UnitDefinitions"), "Unit") => {
                    pending_unit = a.get("name").cloned();
                }
                (Some("Unit"), "BaseUnit") => {
                    if let Some(u) = pending_unit.take() {
                        let b = SiUnit::parse(&u, &a)?;
                        units.insert(u, b);
                    }
                }
                (Some("TypeDefinitions"), "SimpleType") => {
                    pending_type = a.get("name").cloned();
                }
                (Some("SimpleType"), _) => {
                    if let (Some(t), Some(u)) = (pending_type.take(), a.get("unit")) {
                        type_units.insert(t, u.clone());
                    }
                }
                (Some("TypeDefinitions"), t) if t.ends_with("Type") => {
                    if let (Some(n), Some(u)) = (a.get("name"), a.get("unit")) {
                        type_units.insert(n.clone(), u.clone());
                    }
                }
                (Some("ModelVariables"), "ScalarVariable") => scalar = Some(a),
                (Some("ScalarVariable"), t) => {
                    if let Some(s) = scalar.take() {
                        raw.push((s, t.to_string(), a));
                    }
                }
                (Some("ModelVariables"), t) if FMI3_TYPES.contains(&t) => {
                    raw.push((a.clone(), t.to_string(), a));
                }
                _ => {}
            }
            if !empty {
                stack.push(name);
            }
        }
        let version = version.ok_or("no fmiModelDescription element")?;
        let mut vars = Vec::with_capacity(raw.len());
        for (var, element, ty) in raw {
            let name = var.get("name").cloned().ok_or("a variable has no name")?;
            let vr = var
                .get("valueReference")
                .and_then(|v| v.parse().ok())
                .ok_or_else(|| format!("variable \"{name}\" has no valid valueReference"))?;
            let unit = ty
                .get("unit")
                .cloned()
                .or_else(|| {
                    ty.get("declaredType")
                        .and_then(|d| type_units.get(d))
                        .cloned()
                })
                .unwrap_or_default();
            vars.push(Var {
                name,
                vr,
                causality: var
                    .get("causality")
                    .cloned()
                    .unwrap_or_else(|| "local".into()),
                kind: Kind::of(&element),
                unit,
            });
        }
        let index = vars
            .iter()
            .enumerate()
            .map(|(i, v)| (v.name.clone(), i))
            .collect();
        Ok(Description {
            version,
            model_name,
            token,
            cs_identifier: cs,
            default_step,
            vars,
            units,
            index,
        })
    }

    /// Read the modelDescription.xml inside the FMU archive `fmu` (the
    /// archive's bytes; `path` names it in errors, worded as the loader's,
    /// library.rs).
    pub fn from_archive(fmu: &[u8], path: &Path) -> Result<Description, String> {
        let mut zip = zip::ZipArchive::new(std::io::Cursor::new(fmu))
            .map_err(|e| format!("{} is not an FMU (zip) archive: {e}", path.display()))?;
        let mut f = zip
            .by_name("modelDescription.xml")
            .map_err(|e| format!("{}: no modelDescription.xml ({e})", path.display()))?;
        let mut xml = String::new();
        std::io::Read::read_to_string(&mut f, &mut xml)
            .map_err(|e| format!("{}: modelDescription.xml: {e}", path.display()))?;
        Description::parse(&xml).map_err(|e| format!("{}: {e}", path.display()))
    }

    /// The Co-Simulation model identifier; an FMU without a CoSimulation
    /// element is refused, naming it (`path`).
    pub fn co_simulation(&self, path: &Path) -> Result<&str, String> {
        self.cs_identifier.as_deref().ok_or_else(|| {
            format!(
                "{} (FMI {}) does not support Co-Simulation (no CoSimulation element)",
                path.display(),
                self.version.name()
            )
        })
    }

    pub fn var(&self, name: &str) -> Option<&Var> {
        self.index.get(name).map(|&i| &self.vars[i])
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn reads_both_standards_with_declared_units() {
        let v2 = r#"<?xml version="1.0"?>
<fmiModelDescription fmiVersion="2.0" modelName="M" guid="{g}">
  <CoSimulation modelIdentifier="m2"/>
  <TypeDefinitions><SimpleType name="Len"><Real unit="mm"/></SimpleType></TypeDefinitions>
  <ModelVariables>
    <ScalarVariable name="a" valueReference="3" causality="input"><Real declaredType="Len"/></ScalarVariable>
    <ScalarVariable name="b" valueReference="4" causality="output"><Boolean/></ScalarVariable>
    <ScalarVariable name="c" valueReference="5"><Real unit="m" declaredType="Len"/></ScalarVariable>
  </ModelVariables>
</fmiModelDescription>"#;
        let d = Description::parse(v2).unwrap();
        assert_eq!(d.version, FmiVersion::V2);
        assert_eq!(d.cs_identifier.as_deref(), Some("m2"));
        assert_eq!(d.token, "{g}");
        let a = d.var("a").unwrap();
        assert_eq!(
            (a.vr, a.causality.as_str(), &a.kind),
            (3, "input", &Kind::Real)
        );
        assert_eq!(a.unit, "mm");
        assert_eq!(d.var("b").unwrap().kind, Kind::Boolean);
        assert_eq!(d.var("c").unwrap().unit, "m"); // its own unit wins
        assert_eq!(d.var("c").unwrap().causality, "local");
        let v3 = r#"<fmiModelDescription fmiVersion="3.0" modelName="N" instantiationToken="tok">
  <ModelExchange modelIdentifier="me"/>
  <TypeDefinitions><Float64Type name="P" unit="Pa"/></TypeDefinitions>
  <ModelVariables>
    <Float64 name="p" valueReference="1" causality="output" declaredType="P"/>
    <Int32 name="n" valueReference="2" causality="parameter" variability="fixed" start="1"/>
    <Float32 name="f" valueReference="3"/>
  </ModelVariables>
</fmiModelDescription>"#;
        let d = Description::parse(v3).unwrap();
        assert_eq!(d.version, FmiVersion::V3);
        assert_eq!(d.cs_identifier, None);
        assert_eq!(d.var("p").unwrap().unit, "Pa");
        assert_eq!(d.var("n").unwrap().kind, Kind::Integer);
        assert_eq!(d.var("f").unwrap().kind, Kind::Other("Float32".into()));
        assert!(
            Description::parse("<fmiModelDescription fmiVersion=\"1.0\"/>")
                .unwrap_err()
                .contains("1.0")
        );
    }

    #[test]
    fn reads_unit_definitions_with_a_base_unit_only() {
        let md = r#"<fmiModelDescription fmiVersion="2.0" modelName="M" guid="g">
  <UnitDefinitions>
    <Unit name="mm"><BaseUnit m="1" factor="0.001"/></Unit>
    <Unit name="degC"><BaseUnit K="1" offset="273.15"><!-- x --></BaseUnit><DisplayUnit name="x"/></Unit>
    <Unit name="N"><BaseUnit kg="1" m="1" s="-2"/></Unit>
    <Unit name="furlong"/>
  </UnitDefinitions>
  <ModelVariables/>
</fmiModelDescription>"#;
        let d = Description::parse(md).unwrap();
        let mm = SiUnit {
            exponents: [0, 1, 0, 0, 0, 0, 0, 0],
            factor: 0.001,
            offset: 0.0,
        };
        assert_eq!(d.units["mm"], mm);
        assert_eq!(d.units["degC"].exponents[4], 1);
        assert_eq!(d.units["degC"].offset, 273.15);
        assert_eq!(d.units["N"].exponents, [1, 1, -2, 0, 0, 0, 0, 0]);
        // declared without a BaseUnit: no decomposition known
        assert!(!d.units.contains_key("furlong"));
        let e = Description::parse(&md.replace("m=\"1\" factor", "m=\"one\" factor")).unwrap_err();
        assert!(e.contains("unit \"mm\"") && e.contains("m=\"one\""), "{e}");
    }
}
