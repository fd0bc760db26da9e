//! The closed loop as an SSP 1.0 package (Modelica Association, "System
//! Structure and Parameterization" 1.0, 2019): `EhaLoop.ssp` holds
//!
//! * `SystemStructure.ssd` — both FMI 2.0 FMUs as components, every FMU
//!   variable as a typed connector with its unit, the three connections of
//!   the loop (plant z_pos, z_vel -> controller; controller u -> plant), a
//!   default experiment, and the fixed-step annotation OMSimulator reads;
//! * `EhaLoopFullState.ssd` — the same system plus plant x_acc ->
//!   controller z_acc for algorithm 7 (a variant: SSP 1.0 section 6 lets a
//!   package carry further .ssd files in its root next to the default one);
//! * `EhaLoopLoad.ssd` — the loop with a third component, EhaLoad (a mass
//!   on a compliant coupling): plant x_pos, x_vel -> load; load f_ext ->
//!   plant f_ext (the plant's load port), stepped at the communication step
//!   the coupling needs (LOAD_STEP);
//! * `resources/EhaController.fmu`, `resources/EhaPlant.fmu`,
//!   `resources/EhaLoad.fmu` — the FMUs;
//! * `resources/<scenario>.ssv` — one parameter set per scenario file, the
//!   controller and plant parameters the scenario sets, named
//!   `controller.<variable>` and `plant.<variable>`.
//!
//! Everything is generated from the FMUs' variable tables and the scenario
//! files; the XML goes through quick-xml. The package is deterministic (zip
//! entries are stored and carry the 1980 DOS epoch, no generation date is
//! written), so two builds from the same sources are byte-identical.
//!
//! `scenario` packages one scenario's loop instead, foreign FMUs included.

// Any scenario's loop (foreign FMUs included) reads its FMUs through the
// importer's code (src/cosim), a Unix host tool like it.
#[cfg(unix)]
pub mod scenario;

use std::collections::BTreeSet;
use std::io::{self, Write};
use std::path::Path;

use quick_xml::events::{BytesDecl, Event};
use quick_xml::Writer;

use crate::fmi::fmi2::model_description_xml;
use crate::fmi::units::{base_unit, BASE_NAMES};
use crate::fmi::xml::{format_real, GENERATION_TOOL};
use crate::fmi::{Causality, ModelInfo, VarType, Variable};
use crate::simulation::scenario::Scenario;

pub const NS_SSC: &str = "http://ssp-standard.org/SSP1/SystemStructureCommon";
pub const NS_SSD: &str = "http://ssp-standard.org/SSP1/SystemStructureDescription";
pub const NS_SSV: &str = "http://ssp-standard.org/SSP1/SystemStructureParameterValues";
/// The namespace OMSimulator writes and reads for its annotations.
pub const NS_OMS: &str =
    "https://raw.githubusercontent.com/OpenModelica/OMSimulator/master/schema/oms.xsd";

/// One FMU of the system: its element name in the SSD (also the prefix of
/// its parameters in every .ssv) and the model it instantiates.
pub struct Component {
    pub name: &'static str,
    /// The scenario-file section holding this component's parameters.
    pub section: &'static str,
    pub info: &'static ModelInfo,
}

pub fn components() -> [Component; 3] {
    [
        Component {
            name: "controller",
            section: "controller",
            info: &eha_fmu::fmus::controller::INFO,
        },
        Component {
            name: "plant",
            section: "plant",
            info: &eha_fmu::fmus::plant::INFO,
        },
        Component {
            name: "load",
            section: "load",
            info: &eha_fmu::fmus::load::INFO,
        },
    ]
}

/// The load's coupling to the plant's load port: position and velocity
/// out, the load's force on the actuator back.
pub const LOAD_PORT: [Connection; 3] = [
    ("plant", "x_pos", "load", "x_pos"),
    ("plant", "x_vel", "load", "x_vel"),
    ("load", "f_ext", "plant", "f_ext"),
];

/// The plant's load port as an input of the system (SSD connector of the
/// system itself, connected to plant.f_ext) in the variants without a
/// load: unconnected, it is 0 by SSP's default, and a larger system can
/// connect its own load to it. Left unconnected inside, fmpy.ssp 0.3's
/// get_connections would wire plant.f_ext to the previous input's source
/// (controller.u, a force of u newtons): it reuses the last start
/// connector for an input without a connection.
pub const PORT_INPUT: (&str, &str, &str) = ("f_ext", "plant", "f_ext");

/// The communication step of the three-component loop: the load's
/// coupling (1e6 N/m between 10 kg and the 20 kg actuator) is an explicit
/// coupling across each step, stable and within 1e-6 m of a step of
/// Ts / 10 at Ts / 2 (docs/robustness.md, "The coupled load loop"); the
/// controller still samples at Ts (several communication steps per sample).
pub const LOAD_STEP: f64 = 5e-4;

/// (start element, start connector, end element, end connector).
pub type Connection = (&'static str, &'static str, &'static str, &'static str);

/// The loop of SPEC 5 / the README: measured position and velocity (and
/// whether each is a measurement: false during a sensor dropout) to the
/// controller, the pump-speed command to the plant.
pub const LOOP: [Connection; 5] = [
    ("plant", "z_pos", "controller", "z_pos"),
    ("plant", "z_vel", "controller", "z_vel"),
    ("plant", "z_pos_valid", "controller", "z_pos_valid"),
    ("plant", "z_vel_valid", "controller", "z_vel_valid"),
    ("controller", "u", "plant", "u"),
];

/// Algorithm 7 (the full-state DSMC of B's simulations) also reads the
/// plant's true acceleration.
pub const FULL_STATE: Connection = ("plant", "x_acc", "controller", "z_acc");

/// One .ssd of the package.
pub struct Variant {
    pub file: &'static str,
    pub name: &'static str,
    pub description: &'static str,
    pub connections: &'static [Connection],
    /// Parameters this variant needs whatever the scenario (inline
    /// ParameterValues on the system).
    pub fixed: &'static [(&'static str, i32)],
    /// The components it holds (by name), and its communication step
    /// (None: the controller's default step, Ts).
    pub elements: &'static [&'static str],
    pub step: Option<f64>,
    /// Inputs of the system itself: (its connector, element, element's
    /// input connected from it).
    pub system_inputs: &'static [(&'static str, &'static str, &'static str)],
}

pub const VARIANTS: [Variant; 3] = [
    Variant {
        file: "SystemStructure.ssd",
        name: "EhaLoop",
        description: "EHA closed loop: EhaPlant z_pos, z_vel -> EhaController; EhaController u -> EhaPlant",
        connections: &LOOP,
        fixed: &[],
        elements: &["controller", "plant"],
        step: None,
        system_inputs: &[PORT_INPUT],
    },
    Variant {
        file: "EhaLoopFullState.ssd",
        name: "EhaLoopFullState",
        description: "EHA closed loop for algorithm 7 (full-state DSMC): EhaPlant z_pos, z_vel, x_acc -> EhaController z_pos, z_vel, z_acc; EhaController u -> EhaPlant",
        connections: &[LOOP[0], LOOP[1], LOOP[2], LOOP[3], LOOP[4], FULL_STATE],
        fixed: &[("controller.algorithm", FULL_STATE_ALGORITHM)],
        elements: &["controller", "plant"],
        step: None,
        system_inputs: &[PORT_INPUT],
    },
    Variant {
        file: "EhaLoopLoad.ssd",
        name: "EhaLoopLoad",
        description: "EHA closed loop with a mechanical load on the plant's load port: EhaPlant z_pos, z_vel -> EhaController; EhaController u -> EhaPlant; EhaPlant x_pos, x_vel -> EhaLoad; EhaLoad f_ext -> EhaPlant",
        connections: &[
            LOOP[0],
            LOOP[1],
            LOOP[2],
            LOOP[3],
            LOOP[4],
            LOAD_PORT[0],
            LOAD_PORT[1],
            LOAD_PORT[2],
        ],
        fixed: &[],
        elements: &["controller", "plant", "load"],
        step: Some(LOAD_STEP),
        system_inputs: &[],
    },
];

/// The parameter set the default .ssd binds: the embedded default scenario.
pub const DEFAULT_SET: &str = "default";

/// The controller algorithm that reads z_acc (the full-state DSMC).
const FULL_STATE_ALGORITHM: i32 = 7;

/// Resource path of a scenario's parameter set inside the package.
pub fn ssv_path(stem: &str) -> String {
    format!("resources/{stem}.ssv")
}

type Attrs = Vec<(&'static str, String)>;
type Xml = Writer<Vec<u8>>;

fn empty(w: &mut Xml, name: &str, attrs: &Attrs) -> io::Result<()> {
    w.create_element(name)
        .with_attributes(attrs.iter().map(|(k, v)| (*k, v.as_str())))
        .write_empty()?;
    Ok(())
}

fn nested(
    w: &mut Xml,
    name: &str,
    attrs: &Attrs,
    inner: impl FnOnce(&mut Xml) -> io::Result<()>,
) -> io::Result<()> {
    w.create_element(name)
        .with_attributes(attrs.iter().map(|(k, v)| (*k, v.as_str())))
        .write_inner_content(inner)?;
    Ok(())
}

fn document(root: impl FnOnce(&mut Xml) -> io::Result<()>) -> Result<String, String> {
    let mut w = Writer::new_with_indent(Vec::new(), b' ', 2);
    w.write_event(Event::Decl(BytesDecl::new("1.0", Some("UTF-8"), None)))
        .and_then(|_| root(&mut w))
        .map_err(|e| format!("writing SSP XML: {e}"))?;
    String::from_utf8(w.into_inner()).map_err(|e| format!("SSP XML is not UTF-8: {e}"))
}

/// `<ssc:Unit>` definitions for `units`. SSC requires a BaseUnit for every
/// unit, so a unit symbol without an SI decomposition is an error here
/// (modelDescription.xml may leave it undecomposed; an SSP may not).
fn write_units(w: &mut Xml, element: &str, units: &BTreeSet<&str>) -> io::Result<()> {
    if units.is_empty() {
        return Ok(());
    }
    nested(w, element, &vec![], |w| {
        for &unit in units {
            let b = base_unit(unit).ok_or_else(|| {
                io::Error::other(format!("unit \"{unit}\" has no SI decomposition"))
            })?;
            nested(w, "ssc:Unit", &vec![("name", unit.into())], |w| {
                let mut base: Attrs = BASE_NAMES
                    .iter()
                    .zip(b.exponents)
                    .filter(|(_, e)| *e != 0)
                    .map(|(n, e)| (*n, e.to_string()))
                    .collect();
                if b.factor != 1.0 {
                    base.push(("factor", format_real(b.factor)));
                }
                empty(w, "ssc:BaseUnit", &base)
            })?;
        }
        Ok(())
    })
}

/// SSP connector kind of an FMI 2.0 causality (SSD Connector/@kind: "for
/// FMI 2.0 the causality of the variable must match the kind").
fn kind(c: Causality) -> &'static str {
    match c {
        Causality::Input => "input",
        Causality::Output => "output",
        Causality::Parameter => "parameter",
    }
}

fn type_element(v: &Variable) -> (&'static str, Attrs) {
    match v.ty {
        VarType::Real if !v.unit.is_empty() => ("ssc:Real", vec![("unit", v.unit.into())]),
        VarType::Real => ("ssc:Real", vec![]),
        VarType::Integer => ("ssc:Integer", vec![]),
        VarType::Boolean => ("ssc:Boolean", vec![]),
    }
}

fn find<'a>(comps: &'a [Component], name: &str) -> Result<&'a Component, String> {
    comps
        .iter()
        .find(|c| c.name == name)
        .ok_or_else(|| format!("connection names unknown element \"{name}\""))
}

fn variable<'a>(c: &Component, name: &str) -> Result<&'a Variable, String> {
    (c.info.variables)()
        .iter()
        .find(|v| v.name == name)
        .ok_or_else(|| format!("{} has no variable \"{name}\"", c.info.model_identifier))
}

/// Check a connection against the tables: output to input, same type and unit.
fn check_connection(comps: &[Component], &(se, sc, ee, ec): &Connection) -> Result<(), String> {
    let (from, to) = (
        variable(find(comps, se)?, sc)?,
        variable(find(comps, ee)?, ec)?,
    );
    let what = format!("connection {se}.{sc} -> {ee}.{ec}");
    if from.causality != Causality::Output || to.causality != Causality::Input {
        return Err(format!("{what}: must run from an output to an input"));
    }
    if from.ty != to.ty || from.unit != to.unit {
        return Err(format!(
            "{what}: type/unit {:?} [{}] vs {:?} [{}]",
            from.ty, from.unit, to.ty, to.unit
        ));
    }
    Ok(())
}

/// The .ssd of `variant`.
pub fn system_structure(variant: &Variant) -> Result<String, String> {
    let comps: Vec<Component> = components()
        .into_iter()
        .filter(|c| variant.elements.contains(&c.name))
        .collect();
    for c in variant.connections {
        check_connection(&comps, c)?;
    }
    let mut system_inputs = Vec::new();
    for &(name, element, connector) in variant.system_inputs {
        let v = variable(find(&comps, element)?, connector)?;
        if v.causality != Causality::Input {
            return Err(format!(
                "system input {name} -> {element}.{connector}: not an input"
            ));
        }
        system_inputs.push((name, element, connector, v));
    }
    let units: BTreeSet<&str> = comps
        .iter()
        .flat_map(|c| (c.info.variables)().iter())
        .filter(|v| v.ty == VarType::Real && !v.unit.is_empty())
        .map(|v| v.unit)
        .collect();
    let controller = comps[0].info;
    let default = Scenario::default();
    let root: Attrs = vec![
        ("xmlns:ssc", NS_SSC.into()),
        ("xmlns:ssd", NS_SSD.into()),
        ("xmlns:ssv", NS_SSV.into()),
        ("xmlns:oms", NS_OMS.into()),
        ("version", "1.0".into()),
        ("name", variant.name.into()),
        ("description", variant.description.into()),
        ("generationTool", GENERATION_TOOL.into()),
    ];
    document(|w| {
        nested(w, "ssd:SystemStructureDescription", &root, |w| {
            let system: Attrs = vec![
                ("name", variant.name.into()),
                ("description", variant.description.into()),
            ];
            nested(w, "ssd:System", &system, |w| {
                if !system_inputs.is_empty() {
                    nested(w, "ssd:Connectors", &vec![], |w| {
                        for (name, _, _, v) in &system_inputs {
                            let mut attrs: Attrs =
                                vec![("name", (*name).into()), ("kind", "input".into())];
                            if !v.description.is_empty() {
                                attrs.push(("description", v.description.clone()));
                            }
                            nested(w, "ssd:Connector", &attrs, |w| {
                                let (t, a) = type_element(v);
                                empty(w, t, &a)
                            })?;
                        }
                        Ok(())
                    })?;
                }
                nested(w, "ssd:ParameterBindings", &vec![], |w| {
                    // The default scenario's values, then what the variant
                    // itself needs; a scenario's .ssv replaces the first.
                    empty(
                        w,
                        "ssd:ParameterBinding",
                        &vec![("source", ssv_path(DEFAULT_SET))],
                    )?;
                    if variant.fixed.is_empty() {
                        return Ok(());
                    }
                    nested(w, "ssd:ParameterBinding", &vec![], |w| {
                        nested(w, "ssd:ParameterValues", &vec![], |w| {
                            let set: Attrs =
                                vec![("version", "1.0".into()), ("name", variant.name.into())];
                            nested(w, "ssv:ParameterSet", &set, |w| {
                                nested(w, "ssv:Parameters", &vec![], |w| {
                                    for (name, value) in variant.fixed {
                                        nested(
                                            w,
                                            "ssv:Parameter",
                                            &vec![("name", (*name).into())],
                                            |w| {
                                                empty(
                                                    w,
                                                    "ssv:Integer",
                                                    &vec![("value", value.to_string())],
                                                )
                                            },
                                        )?;
                                    }
                                    Ok(())
                                })
                            })
                        })
                    })
                })?;
                nested(w, "ssd:Elements", &vec![], |w| {
                    for c in &comps {
                        let attrs: Attrs = vec![
                            ("name", c.name.into()),
                            ("type", "application/x-fmu-sharedlibrary".into()),
                            (
                                "source",
                                format!("resources/{}.fmu", c.info.model_identifier),
                            ),
                            ("implementation", "CoSimulation".into()),
                            ("description", c.info.description.into()),
                        ];
                        nested(w, "ssd:Component", &attrs, |w| {
                            nested(w, "ssd:Connectors", &vec![], |w| {
                                for v in (c.info.variables)() {
                                    let mut attrs: Attrs = vec![
                                        ("name", v.name.clone()),
                                        ("kind", kind(v.causality).into()),
                                    ];
                                    if !v.description.is_empty() {
                                        attrs.push(("description", v.description.clone()));
                                    }
                                    nested(w, "ssd:Connector", &attrs, |w| {
                                        let (t, a) = type_element(v);
                                        empty(w, t, &a)
                                    })?;
                                }
                                Ok(())
                            })
                        })?;
                    }
                    Ok(())
                })?;
                nested(w, "ssd:Connections", &vec![], |w| {
                    for &(se, sc, ee, ec) in variant.connections {
                        let attrs: Attrs = vec![
                            ("startElement", se.into()),
                            ("startConnector", sc.into()),
                            ("endElement", ee.into()),
                            ("endConnector", ec.into()),
                        ];
                        empty(w, "ssd:Connection", &attrs)?;
                    }
                    // from the system's own connector: no startElement
                    for (name, element, connector, _) in &system_inputs {
                        let attrs: Attrs = vec![
                            ("startConnector", (*name).into()),
                            ("endElement", (*element).into()),
                            ("endConnector", (*connector).into()),
                        ];
                        empty(w, "ssd:Connection", &attrs)?;
                    }
                    Ok(())
                })?;
                // OMSimulator makes a system with a FixedStepMaster "oms-ma"
                // annotation a weakly coupled (co-simulation) system stepped
                // at stepSize: one controller sample per communication step.
                nested(w, "ssd:Annotations", &vec![], |w| {
                    let a: Attrs = vec![("type", "org.openmodelica".into())];
                    nested(w, "ssc:Annotation", &a, |w| {
                        nested(w, "oms:Annotations", &vec![], |w| {
                            nested(w, "oms:SimulationInformation", &vec![], |w| {
                                let m: Attrs = vec![
                                    ("description", "oms-ma".into()),
                                    (
                                        "stepSize",
                                        format_real(
                                            variant.step.unwrap_or(controller.default_step_size),
                                        ),
                                    ),
                                ];
                                empty(w, "oms:FixedStepMaster", &m)
                            })
                        })
                    })
                })
            })?;
            write_units(w, "ssd:Units", &units)?;
            let exp: Attrs = vec![
                ("startTime", "0.0".into()),
                ("stopTime", format_real(default.stop_time)),
            ];
            // OMSimulator's reader warns ("Wrong/deprecated content
            // detected") when the experiment carries no org.openmodelica
            // annotation with its simulation settings: the result file, a
            // logging interval of 0 (every communication point), and every
            // signal in the result.
            nested(w, "ssd:DefaultExperiment", &exp, |w| {
                nested(w, "ssd:Annotations", &vec![], |w| {
                    let a: Attrs = vec![("type", "org.openmodelica".into())];
                    nested(w, "ssc:Annotation", &a, |w| {
                        nested(w, "oms:Annotations", &vec![], |w| {
                            let info: Attrs = vec![
                                ("resultFile", "EhaLoop_res.mat".into()),
                                ("loggingInterval", "0.0".into()),
                                ("bufferSize", "10".into()),
                                ("signalFilter", ".*".into()),
                            ];
                            empty(w, "oms:SimulationInformation", &info)
                        })
                    })
                })
            })
        })
    })
}

/// One scenario file as a parameter set.
#[derive(Debug)]
pub struct ParameterSet {
    /// The scenario file's stem: the .ssv is `resources/<stem>.ssv`.
    pub stem: String,
    pub xml: String,
    /// Whether the scenario needs the full-state variant (algorithm 7).
    pub full_state: bool,
}

fn toml_value(
    section: &str,
    v: &Variable,
    value: &toml::Value,
) -> Result<(&'static str, String), String> {
    let bad = || format!("[{section}] {}: {value} is not a {:?} value", v.name, v.ty);
    Ok(match (v.ty, value) {
        (VarType::Real, toml::Value::Float(x)) => ("ssv:Real", format_real(*x)),
        // Scenario files write 3 for 3.0 (ParamTable::set_by_name accepts it too).
        (VarType::Real, toml::Value::Integer(i)) => ("ssv:Real", format_real(*i as f64)),
        (VarType::Integer, toml::Value::Integer(i)) => {
            let i = i32::try_from(*i).map_err(|_| bad())?;
            ("ssv:Integer", i.to_string())
        }
        (VarType::Boolean, toml::Value::Boolean(b)) => ("ssv:Boolean", b.to_string()),
        _ => return Err(bad()),
    })
}

/// The parameter set of scenario file `stem` with contents `text`: each
/// `[controller]` and `[plant]` entry becomes `controller.<name>` /
/// `plant.<name>` with the type and unit of that FMU parameter. The
/// scenario is also parsed as the native runner parses it, so a set that
/// the runner would refuse is refused here, with the same message.
pub fn parameter_set(stem: &str, text: &str) -> Result<ParameterSet, String> {
    let scenario = Scenario::parse(text).map_err(|e| format!("scenarios/{stem}.toml: {e}"))?;
    let doc: toml::Table = text
        .parse()
        .map_err(|e| format!("scenarios/{stem}.toml: {e}"))?;
    let comps = components();
    let mut params: Vec<(String, &'static str, String, &'static str)> = Vec::new();
    let mut units = BTreeSet::new();
    let full_state = scenario.controller.algorithm == FULL_STATE_ALGORITHM;
    for c in &comps {
        let Some(section) = doc.get(c.section) else {
            continue;
        };
        let section = section
            .as_table()
            .ok_or_else(|| format!("scenarios/{stem}.toml: [{}] must be a table", c.section))?;
        // Variable-table order, so a set reads like the FMU's parameter list.
        for v in (c.info.variables)() {
            let Some(value) = section.get(&v.name) else {
                continue;
            };
            if v.causality != Causality::Parameter {
                return Err(format!(
                    "scenarios/{stem}.toml: [{}] {} is not a parameter of {}",
                    c.section, v.name, c.info.model_identifier
                ));
            }
            let (element, text) = toml_value(c.section, v, value)
                .map_err(|e| format!("scenarios/{stem}.toml: {e}"))?;
            let unit = if v.ty == VarType::Real { v.unit } else { "" };
            if !unit.is_empty() {
                units.insert(unit);
            }
            params.push((format!("{}.{}", c.name, v.name), element, text, unit));
        }
        // Every key must have become a parameter (Scenario::parse has already
        // named unknown keys; this guards the two tables against drifting).
        for key in section.keys() {
            if !(c.info.variables)().iter().any(|v| &v.name == key) {
                return Err(format!(
                    "scenarios/{stem}.toml: [{}] {key} is not a variable of {}",
                    c.section, c.info.model_identifier
                ));
            }
        }
    }
    let variant = if full_state {
        &VARIANTS[1]
    } else {
        &VARIANTS[0]
    };
    let description = format!(
        "{} (scenario file scenarios/{stem}.toml; stop time {} s; system {})",
        scenario.description,
        format_real(scenario.stop_time),
        variant.file
    );
    let root: Attrs = vec![
        ("xmlns:ssc", NS_SSC.into()),
        ("xmlns:ssv", NS_SSV.into()),
        ("version", "1.0".into()),
        ("name", scenario.name.clone()),
        ("description", description),
        ("generationTool", GENERATION_TOOL.into()),
    ];
    let xml = document(|w| {
        nested(w, "ssv:ParameterSet", &root, |w| {
            nested(w, "ssv:Parameters", &vec![], |w| {
                for (name, element, value, unit) in &params {
                    nested(w, "ssv:Parameter", &vec![("name", name.clone())], |w| {
                        let mut a: Attrs = vec![("value", value.clone())];
                        if !unit.is_empty() {
                            a.push(("unit", (*unit).into()));
                        }
                        empty(w, element, &a)
                    })?;
                }
                Ok(())
            })?;
            write_units(w, "ssv:Units", &units)
        })
    })?;
    Ok(ParameterSet {
        stem: stem.into(),
        xml,
        full_state,
    })
}

/// The parameter sets of every `*.toml` in `dir`, sorted by file name.
pub fn parameter_sets(dir: &Path) -> Result<Vec<ParameterSet>, String> {
    let mut files: Vec<_> = std::fs::read_dir(dir)
        .map_err(|e| format!("{}: {e}", dir.display()))?
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.extension().is_some_and(|x| x == "toml"))
        .collect();
    files.sort();
    let mut sets = Vec::new();
    for path in files {
        let stem = path
            .file_stem()
            .and_then(|s| s.to_str())
            .ok_or_else(|| format!("{}: file name is not UTF-8", path.display()))?;
        let text =
            std::fs::read_to_string(&path).map_err(|e| format!("{}: {e}", path.display()))?;
        sets.push(parameter_set(stem, &text)?);
    }
    if !sets.iter().any(|s| s.stem == DEFAULT_SET) {
        return Err(format!(
            "{}: no {DEFAULT_SET}.toml (the set the system binds by default)",
            dir.display()
        ));
    }
    Ok(sets)
}

/// The modelDescription.xml inside an FMU archive.
fn embedded_model_description(fmu: &[u8]) -> Result<String, String> {
    let mut zip = zip::ZipArchive::new(io::Cursor::new(fmu)).map_err(|e| e.to_string())?;
    let mut f = zip
        .by_name("modelDescription.xml")
        .map_err(|e| format!("modelDescription.xml: {e}"))?;
    let mut s = String::new();
    io::Read::read_to_string(&mut f, &mut s).map_err(|e| e.to_string())?;
    Ok(s)
}

/// Write the package to `out` from the FMUs in `fmu_dir` and the scenario
/// files in `scenario_dir`. Each FMU must carry exactly the
/// modelDescription.xml its table generates, so the connectors of the SSD
/// are those of the embedded FMUs.
pub fn write_package(fmu_dir: &Path, scenario_dir: &Path, out: &Path) -> Result<(), String> {
    let mut fmus = Vec::new();
    for c in components() {
        let path = fmu_dir.join(format!("{}.fmu", c.info.model_identifier));
        let bytes = std::fs::read(&path).map_err(|e| format!("{}: {e}", path.display()))?;
        let embedded =
            embedded_model_description(&bytes).map_err(|e| format!("{}: {e}", path.display()))?;
        if embedded != model_description_xml(c.info)? {
            return Err(format!(
                "{}: its modelDescription.xml is not what the variable table generates (rebuild the FMUs)",
                path.display()
            ));
        }
        fmus.push((c.info.model_identifier, bytes));
    }
    let sets = parameter_sets(scenario_dir)?;
    let file = std::fs::File::create(out).map_err(|e| format!("{}: {e}", out.display()))?;
    let err = |e: &dyn std::fmt::Display| format!("{}: {e}", out.display());
    let mut zip = zip::ZipWriter::new(file);
    // Every entry is stored: the FMUs are zip archives already, and the XML
    // is small. Deflate output depends on the compression backend Cargo's
    // feature unification picks, stored entries do not, so the package is
    // the same byte for byte whichever build of the packager wrote it.
    let stored =
        zip::write::SimpleFileOptions::default().compression_method(zip::CompressionMethod::Stored);
    for variant in &VARIANTS {
        zip.start_file(variant.file, stored).map_err(|e| err(&e))?;
        zip.write_all(system_structure(variant)?.as_bytes())
            .map_err(|e| err(&e))?;
    }
    for (id, bytes) in &fmus {
        zip.start_file(format!("resources/{id}.fmu"), stored)
            .map_err(|e| err(&e))?;
        zip.write_all(bytes).map_err(|e| err(&e))?;
    }
    for s in &sets {
        zip.start_file(ssv_path(&s.stem), stored)
            .map_err(|e| err(&e))?;
        zip.write_all(s.xml.as_bytes()).map_err(|e| err(&e))?;
    }
    zip.finish().map_err(|e| err(&e))?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_default_system_declares_every_variable_and_the_three_connections() {
        let xml = system_structure(&VARIANTS[0]).unwrap();
        assert!(!xml.contains("EhaLoad"), "the default loop has no load");
        for c in components().into_iter().filter(|c| c.name != "load") {
            for v in (c.info.variables)() {
                assert!(
                    xml.contains(&format!(
                        "<ssd:Connector name=\"{}\" kind=\"{}\"",
                        v.name,
                        kind(v.causality)
                    )),
                    "{}.{} missing",
                    c.name,
                    v.name
                );
            }
        }
        assert_eq!(xml.matches("<ssd:Connection ").count(), 6);
        assert!(xml.contains(
            "<ssd:Connection startConnector=\"f_ext\" endElement=\"plant\" endConnector=\"f_ext\"/>"
        ));
        assert!(xml.contains(
            "<ssd:Connection startElement=\"controller\" startConnector=\"u\" endElement=\"plant\" endConnector=\"u\"/>"
        ));
        assert!(!xml.contains("endConnector=\"z_acc\""));
        assert!(xml.contains("<oms:FixedStepMaster description=\"oms-ma\" stepSize=\"0.001\"/>"));
        assert!(xml.contains("<ssd:DefaultExperiment startTime=\"0.0\" stopTime=\"8.0\">"));
        assert!(xml.contains("<oms:SimulationInformation resultFile=\"EhaLoop_res.mat\""));
        // m/s2 in SI base units
        assert!(xml.contains("<ssc:Unit name=\"m/s2\">\n      <ssc:BaseUnit m=\"1\" s=\"-2\"/>"));
    }

    #[test]
    fn the_load_variant_adds_the_load_and_its_three_connections() {
        let xml = system_structure(&VARIANTS[2]).unwrap();
        for v in (eha_fmu::fmus::load::INFO.variables)() {
            assert!(xml.contains(&format!("<ssd:Connector name=\"{}\"", v.name)));
        }
        assert!(xml.contains("source=\"resources/EhaLoad.fmu\""));
        assert_eq!(xml.matches("<ssd:Component ").count(), 3);
        assert_eq!(xml.matches("<ssd:Connection ").count(), 8);
        for (se, sc, ee, ec) in LOAD_PORT {
            assert!(xml.contains(&format!(
                "<ssd:Connection startElement=\"{se}\" startConnector=\"{sc}\" endElement=\"{ee}\" endConnector=\"{ec}\"/>"
            )));
        }
        assert!(xml.contains("<oms:FixedStepMaster description=\"oms-ma\" stepSize=\"0.0005\"/>"));
    }

    #[test]
    fn the_full_state_variant_adds_z_acc_and_selects_algorithm_7() {
        let xml = system_structure(&VARIANTS[1]).unwrap();
        assert_eq!(xml.matches("<ssd:Connection ").count(), 7);
        assert!(xml.contains(
            "startElement=\"plant\" startConnector=\"x_acc\" endElement=\"controller\" endConnector=\"z_acc\""
        ));
        assert!(xml.contains("<ssv:Parameter name=\"controller.algorithm\">\n"));
        assert!(xml.contains("<ssv:Integer value=\"7\"/>"));
    }

    #[test]
    fn connections_are_checked_against_the_tables() {
        let comps = components();
        assert!(check_connection(&comps, &("controller", "u", "plant", "u")).is_ok());
        let e = check_connection(&comps, &("plant", "u", "controller", "u")).unwrap_err();
        assert!(e.contains("from an output to an input"), "{e}");
        let e = check_connection(&comps, &("plant", "x_pos", "controller", "z_vel")).unwrap_err();
        assert!(e.contains("[m]") && e.contains("[m/s]"), "{e}");
        let e = check_connection(&comps, &("plant", "nope", "controller", "z_pos")).unwrap_err();
        assert!(e.contains("EhaPlant has no variable \"nope\""), "{e}");
    }

    #[test]
    fn a_parameter_set_types_and_prefixes_the_scenario_values() {
        let s = parameter_set(
            "x",
            "name = \"x\"\nstop_time = 2\n[controller]\nalgorithm = 7\nc_pos = 3\nTs = 0.002\n[plant]\nstiction = false\nTs = 0.002\n",
        )
        .unwrap();
        assert!(s.full_state);
        let x = &s.xml;
        assert!(x.contains("<ssv:Parameter name=\"controller.Ts\">\n      <ssv:Real value=\"0.002\" unit=\"s\"/>"), "{x}");
        // integer written for a Real parameter becomes a Real
        assert!(x.contains("<ssv:Real value=\"3.0\" unit=\"1/s2\"/>"), "{x}");
        assert!(
            x.contains(
                "<ssv:Parameter name=\"controller.algorithm\">\n      <ssv:Integer value=\"7\"/>"
            ),
            "{x}"
        );
        assert!(
            x.contains(
                "<ssv:Parameter name=\"plant.stiction\">\n      <ssv:Boolean value=\"false\"/>"
            ),
            "{x}"
        );
        assert!(
            x.contains("stop time 2.0 s; system EhaLoopFullState.ssd"),
            "{x}"
        );
        // table order: Ts (first parameter) before algorithm
        assert!(x.find("controller.Ts").unwrap() < x.find("controller.algorithm").unwrap());
        assert_eq!(x.matches("<ssv:Parameter ").count(), 5);
    }

    #[test]
    fn bad_scenarios_are_refused_with_the_key_named() {
        let e = parameter_set("bad", "[controller]\nnope = 1\n").unwrap_err();
        assert!(e.contains("bad.toml") && e.contains("nope"), "{e}");
        let e = parameter_set("bad", "[plant]\nmodel = 1.5\n").unwrap_err();
        assert!(e.contains("model"), "{e}");
        let e = parameter_set("bad", "[controller]\nalgorithm = 4294967296\n").unwrap_err();
        assert!(e.contains("algorithm"), "{e}");
        let e = parameter_set("bad", "[plant]\nstiction = 1\n").unwrap_err();
        assert!(e.contains("stiction"), "{e}");
    }

    #[test]
    fn every_committed_scenario_becomes_a_parameter_set() {
        let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios");
        let sets = parameter_sets(&dir).unwrap();
        let n = std::fs::read_dir(&dir)
            .unwrap()
            .filter(|e| {
                e.as_ref()
                    .unwrap()
                    .path()
                    .extension()
                    .is_some_and(|x| x == "toml")
            })
            .count();
        assert_eq!(sets.len(), n);
        assert!(sets.iter().any(|s| s.full_state));
    }

    #[test]
    fn the_package_refuses_fmus_that_are_not_the_tables() {
        let dir = std::env::temp_dir().join(format!("eha_ssp_test_{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let scenarios = Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios");
        let out = dir.join("x.ssp");
        let e = write_package(&dir, &scenarios, &out).unwrap_err();
        assert!(e.contains("EhaController.fmu"), "{e}");
        for id in ["EhaController", "EhaPlant"] {
            let f = std::fs::File::create(dir.join(format!("{id}.fmu"))).unwrap();
            let mut z = zip::ZipWriter::new(f);
            z.start_file(
                "modelDescription.xml",
                zip::write::SimpleFileOptions::default(),
            )
            .unwrap();
            z.write_all(b"<fmiModelDescription/>").unwrap();
            z.finish().unwrap();
        }
        let e = write_package(&dir, &scenarios, &out).unwrap_err();
        assert!(
            e.contains("EhaController.fmu") && e.contains("not what the variable table generates"),
            "{e}"
        );
        assert!(!out.exists());
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
