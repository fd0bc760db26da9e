//! Any scenario's loop as an SSP 1.0 package (`fmu_package ssp-scenario`):
//! the components and connections of the scenario's `[fmus]` table, ours
//! for the roles it does not name and foreign ones by path, read and
//! checked by the FMU engine's own code (cosim::connect, cosim::parameters:
//! the same errors as `eha cosim`, naming the component, the FMU, our name
//! and theirs), so the package holds exactly the loop `eha cosim` and
//! eha_fmu.cosim run.
//!
//! * `SystemStructure.ssd`: one component per role (elements in the order
//!   controller, load, plant), its FMU embedded as it is under
//!   `resources/`; its connectors from its own modelDescription: every
//!   output and parameter of a type SSC 1.0 has, and every input a
//!   connection feeds; the connections in the FMUs' own variable names; a
//!   DefaultExperiment (0 to the scenario's stop time) and the fixed-step
//!   annotation (as ssp.rs) at the communication step the engine uses
//!   (FmuScenario::communication_step);
//! * `resources/<stem>.ssv`: the scenario's parameter values, named
//!   `<role>.<their variable>` (through the map), bound at system level.
//!
//! An input nothing feeds is not a connector: every importer then leaves it
//! at its start value (or the parameter set's value), as the engine does.
//! As a connector it would be driven by the importer: fmpy.ssp sets every
//! input connector at every step (0 for a system input, and an input
//! without a connection gets another input's source: ssp.rs, PORT_INPUT),
//! which would turn our controller's z_vel_valid (start true) false when a
//! foreign plant has no velocity flag.
//!
//! A unit is written on a connector with its SSC Unit definition (the
//! BaseUnit of the FMU's UnitDefinitions, else the SI decomposition of the
//! symbol, fmi::units); a unit with neither is left off the connector,
//! which SSC 1.0 reads as the FMU variable's own unit.

use std::collections::BTreeMap;
use std::io::Write;
use std::path::{Path, PathBuf};

use super::{document, empty, nested, Attrs, Xml, NS_OMS, NS_SSC, NS_SSD, NS_SSV};
use crate::cosim::connect::{connections, ports, Connection, Role};
use crate::cosim::description::{Description, Kind, SiUnit, Var};
use crate::cosim::parameters::{self, Value};
use crate::cosim::FmuScenario;
use crate::fmi::units::{base_unit, BASE_NAMES};
use crate::fmi::xml::{format_real, GENERATION_TOOL};

/// One component: its role (the element's name), the FMU file it came from
/// and its bytes, its modelDescription and where the package holds it.
pub struct Member {
    pub role: Role,
    pub path: PathBuf,
    pub bytes: Vec<u8>,
    pub md: Description,
    pub resource: String,
}

/// One scenario's package, checked and ready to write.
pub struct Package {
    pub name: String,
    /// The scenario file's stem: the parameter set is `resources/<stem>.ssv`.
    pub stem: String,
    pub stop_time: f64,
    /// The communication step (the fixed-step annotation).
    pub step: f64,
    pub members: Vec<Member>,
    pub connections: Vec<Connection>,
    /// (`role.variable`, its value, its unit ("" for none)).
    pub parameters: Vec<(String, Value, String)>,
    /// Every unit the .ssd and .ssv name, with its decomposition.
    pub units: BTreeMap<String, SiUnit>,
}

/// SSP connector kind of an FMI causality other than input; None: not a
/// connector (local, independent).
fn connector_kind(causality: &str) -> Option<&'static str> {
    match causality {
        "output" => Some("output"),
        // FMI 3.0's structural parameters are parameters to an importer.
        "parameter" | "structuralParameter" => Some("parameter"),
        "calculatedParameter" => Some("calculatedParameter"),
        _ => None,
    }
}

/// The SSC type element of a variable, and whether it carries a unit;
/// None: a type SSC 1.0 has no plain element for (Enumeration needs its
/// type definition, Clock has none, the 32-bit ssc:Integer does not hold
/// UInt32, Int64, UInt64): not written as a connector.
fn ssc_type(kind: &Kind) -> Option<(&'static str, bool)> {
    match kind {
        Kind::Real => Some(("ssc:Real", true)),
        Kind::Integer => Some(("ssc:Integer", false)),
        Kind::Boolean => Some(("ssc:Boolean", false)),
        Kind::Other(t) => match t.as_str() {
            "Float32" => Some(("ssc:Real", true)),
            "Int8" | "UInt8" | "Int16" | "UInt16" => Some(("ssc:Integer", false)),
            "String" => Some(("ssc:String", false)),
            "Binary" => Some(("ssc:Binary", false)),
            _ => None,
        },
    }
}

impl Package {
    /// The connectors of member `m`, in its modelDescription's order.
    pub fn connectors<'a>(&self, m: &'a Member) -> Vec<(&'a Var, &'static str)> {
        m.md.vars
            .iter()
            .filter(|v| ssc_type(&v.kind).is_some())
            .filter_map(|v| {
                if v.causality == "input" {
                    let fed = self
                        .connections
                        .iter()
                        .any(|c| c.to.role == m.role && c.to.theirs == v.name);
                    fed.then_some((v, "input"))
                } else {
                    connector_kind(&v.causality).map(|k| (v, k))
                }
            })
            .collect()
    }

    /// The unit written for `v` ("" for none): its unit where the package
    /// defines it.
    fn unit_of<'a>(&self, v: &'a Var) -> &'a str {
        match ssc_type(&v.kind) {
            Some((_, true)) if self.units.contains_key(&v.unit) => &v.unit,
            _ => "",
        }
    }
}

/// The decomposition of `unit` for member `m`: its own UnitDefinition,
/// else the SI decomposition of the symbol; None: neither is known.
fn decomposition(m: &Member, unit: &str) -> Option<SiUnit> {
    m.md.units.get(unit).copied().or_else(|| {
        base_unit(unit).map(|b| SiUnit {
            exponents: b.exponents,
            factor: b.factor,
            offset: 0.0,
        })
    })
}

/// Read, check and connect the scenario's loop. `fmu_dir` holds our FMUs
/// for the roles `[fmus]` does not name. Each check is the engine's
/// (Engine::load, then check_names), in its order, with its message.
pub fn package(scenario: &Path, fmu_dir: &Path) -> Result<Package, String> {
    let sc = FmuScenario::load(scenario, fmu_dir)?;
    let stem = scenario
        .file_stem()
        .and_then(|s| s.to_str())
        .ok_or_else(|| format!("{}: file name is not UTF-8", scenario.display()))?
        .to_string();
    let roles = sc.fmus.roles();
    let mut members: Vec<Member> = Vec::new();
    for (role, spec) in &roles {
        let within = |e: String| format!("{} FMU: {e}", role.name());
        let bytes = std::fs::read(&spec.path)
            .map_err(|e| within(format!("{}: {e}", spec.path.display())))?;
        let md = Description::from_archive(&bytes, &spec.path).map_err(within)?;
        md.co_simulation(&spec.path).map_err(within)?;
        let file = spec
            .path
            .file_name()
            .and_then(|s| s.to_str())
            .ok_or_else(|| within(format!("{}: file name is not UTF-8", spec.path.display())))?;
        // Two roles' FMUs of the same file name go to their role's folder.
        let shared = roles
            .iter()
            .filter(|(_, s)| s.path.file_name() == spec.path.file_name())
            .count()
            > 1;
        let resource = if shared {
            format!("resources/{}/{file}", role.name())
        } else {
            format!("resources/{file}")
        };
        members.push(Member {
            role: *role,
            path: spec.path.clone(),
            bytes,
            md,
            resource,
        });
    }
    let with_md: Vec<_> = roles
        .iter()
        .zip(&members)
        .map(|((role, spec), m)| (*role, *spec, &m.md))
        .collect();
    let conns = connections(&ports(&with_md)?);
    let step = sc.communication_step(members[0].md.default_step)?;
    let mut params = Vec::new();
    let mut parameter_vars: Vec<(usize, &Var)> = Vec::new();
    for (i, ((role, spec), m)) in roles.iter().zip(&members).enumerate() {
        for (var, value) in parameters::resolve(*role, spec, &m.md, sc.params.get(role))? {
            params.push((format!("{}.{}", role.name(), var.name), value));
            parameter_vars.push((i, var));
        }
    }
    // SSD: one connection per input. The engine sets an input fed twice
    // (two of our names mapped to one of theirs) from both; a package
    // can't. Checked after the engine's checks: a scenario the engine
    // refuses gets the engine's message.
    for (i, a) in conns.iter().enumerate() {
        if let Some(b) = conns[..i]
            .iter()
            .find(|b| b.to.role == a.to.role && b.to.theirs == a.to.theirs)
        {
            return Err(format!(
                "{} FMU {}: its input '{}' would be fed twice, as our '{}' ({b}) and our '{}' ({a}); an SSP input has one connection",
                a.to.role.name(),
                members.iter().find(|m| m.role == a.to.role).map_or(String::new(), |m| m.path.display().to_string()),
                a.to.theirs,
                b.to.ours,
                a.to.ours,
            ));
        }
    }
    let mut p = Package {
        name: sc.name.clone(),
        stem,
        stop_time: sc.stop_time,
        step,
        members: Vec::new(),
        connections: conns,
        parameters: Vec::new(),
        units: BTreeMap::new(),
    };
    // Every unit named, defined once: two FMUs defining one unit name
    // differently would make the package's Units ambiguous.
    let mut named: Vec<(usize, String)> = Vec::new();
    for (i, m) in members.iter().enumerate() {
        for (v, _) in p.connectors(m) {
            named.push((i, v.unit.clone()));
        }
    }
    named.extend(parameter_vars.iter().map(|(i, v)| (*i, v.unit.clone())));
    let mut units: BTreeMap<String, (SiUnit, usize)> = BTreeMap::new();
    for (i, unit) in named {
        if unit.is_empty() {
            continue;
        }
        let Some(d) = decomposition(&members[i], &unit) else {
            continue;
        };
        match units.get(&unit) {
            Some((prev, j)) if *prev != d => {
                return Err(format!(
                    "unit \"{unit}\" means {} in the {} FMU {} but {} in the {} FMU {}: one package cannot define both",
                    describe(prev),
                    members[*j].role.name(),
                    members[*j].path.display(),
                    describe(&d),
                    members[i].role.name(),
                    members[i].path.display()
                ))
            }
            Some(_) => {}
            None => {
                units.insert(unit, (d, i));
            }
        }
    }
    p.units = units.into_iter().map(|(u, (d, _))| (u, d)).collect();
    // A value carries its variable's unit where the package defines it
    // (Real variables only: ssc_type).
    p.parameters = params
        .into_iter()
        .zip(&parameter_vars)
        .map(|((name, value), (_, var))| {
            let unit = p.unit_of(var).to_string();
            (name, value, unit)
        })
        .collect();
    p.members = members;
    Ok(p)
}

/// The BaseUnit attributes of `d`: the non-zero exponents in BASE_NAMES
/// order, then factor and offset where they are not 1 and 0.
fn base_attrs(d: &SiUnit) -> Attrs {
    let mut a: Attrs = BASE_NAMES
        .iter()
        .zip(d.exponents)
        .filter(|(_, e)| *e != 0)
        .map(|(n, e)| (*n, e.to_string()))
        .collect();
    if d.factor != 1.0 {
        a.push(("factor", format_real(d.factor)));
    }
    if d.offset != 0.0 {
        a.push(("offset", format_real(d.offset)));
    }
    a
}

fn describe(d: &SiUnit) -> String {
    let a = base_attrs(d);
    if a.is_empty() {
        return "1".into();
    }
    a.iter()
        .map(|(k, v)| format!("{k}={v}"))
        .collect::<Vec<_>>()
        .join(" ")
}

fn write_units<'a>(
    w: &mut Xml,
    element: &str,
    p: &Package,
    named: impl Iterator<Item = &'a str>,
) -> std::io::Result<()> {
    let named: std::collections::BTreeSet<&str> = named.filter(|u| !u.is_empty()).collect();
    if named.is_empty() {
        return Ok(());
    }
    nested(w, element, &vec![], |w| {
        for unit in named {
            nested(w, "ssc:Unit", &vec![("name", unit.to_string())], |w| {
                empty(w, "ssc:BaseUnit", &base_attrs(&p.units[unit]))
            })?;
        }
        Ok(())
    })
}

fn type_element(w: &mut Xml, p: &Package, v: &Var) -> std::io::Result<()> {
    let (t, _) = ssc_type(&v.kind).unwrap_or(("ssc:Real", false));
    let unit = p.unit_of(v);
    let a: Attrs = if unit.is_empty() {
        vec![]
    } else {
        vec![("unit", unit.to_string())]
    };
    empty(w, t, &a)
}

/// The package's SystemStructure.ssd.
pub fn system_structure(p: &Package) -> Result<String, String> {
    let description = format!(
        "The loop of scenario file {}.toml: {}",
        p.stem,
        p.members
            .iter()
            .map(|m| format!("{} {}", m.role.name(), m.md.model_name))
            .collect::<Vec<_>>()
            .join(", ")
    );
    let root: Attrs = vec![
        ("xmlns:ssc", NS_SSC.into()),
        ("xmlns:ssd", NS_SSD.into()),
        ("xmlns:ssv", NS_SSV.into()),
        ("xmlns:oms", NS_OMS.into()),
        ("version", "1.0".into()),
        ("name", p.name.clone()),
        ("description", description.clone()),
        ("generationTool", GENERATION_TOOL.into()),
    ];
    document(|w| {
        nested(w, "ssd:SystemStructureDescription", &root, |w| {
            let system: Attrs = vec![
                ("name", p.name.clone()),
                ("description", description.clone()),
            ];
            nested(w, "ssd:System", &system, |w| {
                nested(w, "ssd:ParameterBindings", &vec![], |w| {
                    empty(
                        w,
                        "ssd:ParameterBinding",
                        &vec![("source", super::ssv_path(&p.stem))],
                    )
                })?;
                nested(w, "ssd:Elements", &vec![], |w| {
                    for m in &p.members {
                        let attrs: Attrs = vec![
                            ("name", m.role.name().into()),
                            ("type", "application/x-fmu-sharedlibrary".into()),
                            ("source", m.resource.clone()),
                            ("implementation", "CoSimulation".into()),
                            (
                                "description",
                                format!("{} (FMI {})", m.md.model_name, m.md.version.name()),
                            ),
                        ];
                        nested(w, "ssd:Component", &attrs, |w| {
                            nested(w, "ssd:Connectors", &vec![], |w| {
                                for (v, kind) in p.connectors(m) {
                                    let a: Attrs =
                                        vec![("name", v.name.clone()), ("kind", kind.into())];
                                    nested(w, "ssd:Connector", &a, |w| type_element(w, p, v))?;
                                }
                                Ok(())
                            })
                        })?;
                    }
                    Ok(())
                })?;
                nested(w, "ssd:Connections", &vec![], |w| {
                    for c in &p.connections {
                        let attrs: Attrs = vec![
                            ("startElement", c.from.role.name().into()),
                            ("startConnector", c.from.theirs.clone()),
                            ("endElement", c.to.role.name().into()),
                            ("endConnector", c.to.theirs.clone()),
                        ];
                        empty(w, "ssd:Connection", &attrs)?;
                    }
                    Ok(())
                })?;
                // OMSimulator: a weakly coupled system stepped at the loop's
                // communication step (as ssp.rs's variants).
                nested(w, "ssd:Annotations", &vec![], |w| {
                    let a: Attrs = vec![("type", "org.openmodelica".into())];
                    nested(w, "ssc:Annotation", &a, |w| {
                        nested(w, "oms:Annotations", &vec![], |w| {
                            nested(w, "oms:SimulationInformation", &vec![], |w| {
                                let m: Attrs = vec![
                                    ("description", "oms-ma".into()),
                                    ("stepSize", format_real(p.step)),
                                ];
                                empty(w, "oms:FixedStepMaster", &m)
                            })
                        })
                    })
                })
            })?;
            let named: Vec<&str> = p
                .members
                .iter()
                .flat_map(|m| p.connectors(m).into_iter().map(|(v, _)| p.unit_of(v)))
                .collect();
            write_units(w, "ssd:Units", p, named.into_iter())?;
            let exp: Attrs = vec![
                ("startTime", "0.0".into()),
                ("stopTime", format_real(p.stop_time)),
            ];
            nested(w, "ssd:DefaultExperiment", &exp, |w| {
                nested(w, "ssd:Annotations", &vec![], |w| {
                    let a: Attrs = vec![("type", "org.openmodelica".into())];
                    nested(w, "ssc:Annotation", &a, |w| {
                        nested(w, "oms:Annotations", &vec![], |w| {
                            let info: Attrs = vec![
                                ("resultFile", format!("{}_res.mat", p.name)),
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

/// The scenario's parameter set (.ssv).
pub fn parameter_set(p: &Package) -> Result<String, String> {
    let root: Attrs = vec![
        ("xmlns:ssc", NS_SSC.into()),
        ("xmlns:ssv", NS_SSV.into()),
        ("version", "1.0".into()),
        ("name", p.name.clone()),
        (
            "description",
            format!(
                "The values scenario file {}.toml sets (stop time {} s, communication step {} s; system SystemStructure.ssd)",
                p.stem,
                format_real(p.stop_time),
                format_real(p.step)
            ),
        ),
        ("generationTool", GENERATION_TOOL.into()),
    ];
    document(|w| {
        nested(w, "ssv:ParameterSet", &root, |w| {
            nested(w, "ssv:Parameters", &vec![], |w| {
                for (name, value, unit) in &p.parameters {
                    nested(w, "ssv:Parameter", &vec![("name", name.clone())], |w| {
                        let (t, mut a): (&str, Attrs) = match value {
                            Value::Real(x) => ("ssv:Real", vec![("value", format_real(*x))]),
                            Value::Integer(i) => ("ssv:Integer", vec![("value", i.to_string())]),
                            Value::Boolean(b) => ("ssv:Boolean", vec![("value", b.to_string())]),
                        };
                        if !unit.is_empty() {
                            a.push(("unit", unit.clone()));
                        }
                        empty(w, t, &a)
                    })?;
                }
                Ok(())
            })?;
            write_units(
                w,
                "ssv:Units",
                p,
                p.parameters.iter().map(|(_, _, u)| u.as_str()),
            )
        })
    })
}

/// The package's bytes: the .ssd, the FMUs, the .ssv, each entry stored
/// with the DOS epoch (1980-01-01) as its time, so the same inputs give
/// the same bytes (ssp.rs).
pub fn archive(p: &Package) -> Result<Vec<u8>, String> {
    let ssd = system_structure(p)?;
    let ssv = parameter_set(p)?;
    let err = |e: zip::result::ZipError| format!("writing the SSP archive: {e}");
    let io = |e: std::io::Error| format!("writing the SSP archive: {e}");
    let mut zip = zip::ZipWriter::new(std::io::Cursor::new(Vec::new()));
    let stored = zip::write::SimpleFileOptions::default()
        .compression_method(zip::CompressionMethod::Stored)
        .last_modified_time(zip::DateTime::default());
    zip.start_file("SystemStructure.ssd", stored).map_err(err)?;
    zip.write_all(ssd.as_bytes()).map_err(io)?;
    for m in &p.members {
        zip.start_file(m.resource.as_str(), stored).map_err(err)?;
        zip.write_all(&m.bytes).map_err(io)?;
    }
    zip.start_file(super::ssv_path(&p.stem), stored)
        .map_err(err)?;
    zip.write_all(ssv.as_bytes()).map_err(io)?;
    Ok(zip.finish().map_err(err)?.into_inner())
}

/// Write the scenario's package to `out` (its folder made if missing, as
/// eha cosim's --out); nothing is written when a check fails.
pub fn write_package(scenario: &Path, fmu_dir: &Path, out: &Path) -> Result<Package, String> {
    let p = package(scenario, fmu_dir)?;
    let bytes = archive(&p)?;
    let failed = |e: std::io::Error| format!("{}: {e}", out.display());
    if let Some(dir) = out.parent().filter(|d| !d.as_os_str().is_empty()) {
        std::fs::create_dir_all(dir).map_err(failed)?;
    }
    std::fs::write(out, bytes).map_err(failed)?;
    Ok(p)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A folder of its own under the system's temporary folder.
    fn scratch(name: &str) -> PathBuf {
        let d =
            std::env::temp_dir().join(format!("eha_ssp_scenario_{name}_{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&d);
        std::fs::create_dir_all(&d).unwrap();
        d
    }

    /// An FMU archive holding only `xml` as its modelDescription.xml: all the
    /// packager reads (it runs nothing).
    fn fmu(dir: &Path, file: &str, xml: &str) -> PathBuf {
        let p = dir.join(file);
        let mut z = zip::ZipWriter::new(std::fs::File::create(&p).unwrap());
        z.start_file(
            "modelDescription.xml",
            zip::write::SimpleFileOptions::default(),
        )
        .unwrap();
        z.write_all(xml.as_bytes()).unwrap();
        z.finish().unwrap();
        p
    }

    const CONTROLLER: &str = r#"<fmiModelDescription fmiVersion="2.0" modelName="TheirController" guid="c">
  <CoSimulation modelIdentifier="c"/>
  <UnitDefinitions><Unit name="m"><BaseUnit m="1"/></Unit><Unit name="furlong"/></UnitDefinitions>
  <DefaultExperiment stepSize="0.002"/>
  <ModelVariables>
    <ScalarVariable name="pos" valueReference="1" causality="input"><Real unit="m"/></ScalarVariable>
    <ScalarVariable name="cmd" valueReference="2" causality="output"><Real unit="rad/s"/></ScalarVariable>
    <ScalarVariable name="spare" valueReference="3" causality="input"><Real unit="m" start="1.5"/></ScalarVariable>
    <ScalarVariable name="gain" valueReference="4" causality="parameter" variability="fixed"><Real unit="furlong" start="1"/></ScalarVariable>
    <ScalarVariable name="mode" valueReference="5" causality="parameter" variability="fixed"><Enumeration declaredType="E" start="1"/></ScalarVariable>
    <ScalarVariable name="inner" valueReference="6"><Real/></ScalarVariable>
    <ScalarVariable name="on" valueReference="7" causality="parameter" variability="fixed"><Boolean start="true"/></ScalarVariable>
  </ModelVariables>
</fmiModelDescription>"#;

    const PLANT: &str = r#"<fmiModelDescription fmiVersion="2.0" modelName="TheirPlant" guid="p">
  <CoSimulation modelIdentifier="p"/>
  <UnitDefinitions><Unit name="m"><BaseUnit m="1"/></Unit></UnitDefinitions>
  <ModelVariables>
    <ScalarVariable name="speed" valueReference="1" causality="input"><Real unit="rad/s"/></ScalarVariable>
    <ScalarVariable name="rod" valueReference="2" causality="output"><Real unit="m"/></ScalarVariable>
    <ScalarVariable name="force" valueReference="3" causality="input"><Real unit="N"/></ScalarVariable>
  </ModelVariables>
</fmiModelDescription>"#;

    const MAPS: &str = "[fmus.controller_map]\nz_pos = \"pos\"\nu = \"cmd\"\n\
        [fmus.plant_map]\nu = \"speed\"\nx_pos = \"rod\"\nz_pos = \"rod\"\nf_ext = \"force\"\n";

    /// The loop of two foreign FMUs (`controller`, `plant` modelDescriptions)
    /// with `extra` appended to the scenario.
    fn loop_of(name: &str, controller: &str, plant: &str, extra: &str) -> Result<Package, String> {
        loop_mapped(name, controller, plant, MAPS, extra)
    }

    fn loop_mapped(
        name: &str,
        controller: &str,
        plant: &str,
        maps: &str,
        extra: &str,
    ) -> Result<Package, String> {
        let d = scratch(name);
        fmu(&d, "TheirController.fmu", controller);
        fmu(&d, "TheirPlant.fmu", plant);
        let sc = d.join("loop.toml");
        std::fs::write(
            &sc,
            format!("name = \"x\"\nstop_time = 0.5\n[fmus]\ncontroller = \"TheirController.fmu\"\nplant = \"TheirPlant.fmu\"\n{maps}{extra}"),
        )
        .unwrap();
        let p = package(&sc, &d);
        let _ = std::fs::remove_dir_all(&d);
        p
    }

    #[test]
    fn connectors_are_outputs_parameters_and_the_inputs_a_connection_feeds() {
        let p = loop_of(
            "connectors",
            CONTROLLER,
            PLANT,
            "[controller]\ngain = 2.0\nspare = 0.5\n",
        )
        .unwrap();
        let names = |i: usize| -> Vec<(String, &str)> {
            p.connectors(&p.members[i])
                .into_iter()
                .map(|(v, k)| (v.name.clone(), k))
                .collect()
        };
        // spare: an input nothing feeds (stays at what the .ssv sets);
        // mode: an Enumeration; inner: a local
        assert_eq!(
            names(0),
            [
                ("pos".to_string(), "input"),
                ("cmd".into(), "output"),
                ("gain".into(), "parameter"),
                ("on".into(), "parameter")
            ]
        );
        // force: our f_ext, fed by no load
        assert_eq!(
            names(1),
            [("speed".to_string(), "input"), ("rod".into(), "output")]
        );
        // a foreign controller's step: its DefaultExperiment stepSize
        assert_eq!(p.step, 0.002);
        let ssd = system_structure(&p).unwrap();
        assert!(ssd.contains(
            "<ssd:Connection startElement=\"controller\" startConnector=\"cmd\" endElement=\"plant\" endConnector=\"speed\"/>"
        ));
        assert!(ssd.contains(
            "<ssd:Connection startElement=\"plant\" startConnector=\"rod\" endElement=\"controller\" endConnector=\"pos\"/>"
        ));
        assert_eq!(ssd.matches("<ssd:Connection ").count(), 2);
        assert!(!ssd.contains("name=\"spare\"") && !ssd.contains("name=\"force\""));
        // furlong has no BaseUnit: left off (the FMU's own unit applies)
        assert!(
            ssd.contains(
                "<ssd:Connector name=\"gain\" kind=\"parameter\">\n            <ssc:Real/>"
            ),
            "{ssd}"
        );
        assert!(!ssd.contains("furlong"));
        // rad/s from the SI table (no UnitDefinition in either FMU)
        assert!(
            ssd.contains("<ssc:Unit name=\"rad/s\">\n      <ssc:BaseUnit s=\"-1\" rad=\"1\"/>"),
            "{ssd}"
        );
        assert!(ssd.contains("<oms:FixedStepMaster description=\"oms-ma\" stepSize=\"0.002\"/>"));
        let ssv = parameter_set(&p).unwrap();
        assert!(
            ssv.contains(
                "<ssv:Parameter name=\"controller.gain\">\n      <ssv:Real value=\"2.0\"/>"
            ),
            "{ssv}"
        );
        // an input the scenario sets: in the set, with its unit defined
        assert!(
            ssv.contains("<ssv:Real value=\"0.5\" unit=\"m\"/>"),
            "{ssv}"
        );
        assert!(ssv.contains("<ssc:Unit name=\"m\">"), "{ssv}");
    }

    #[test]
    fn units_come_from_the_fmus_definitions_and_must_agree() {
        let mm = PLANT.replace(
            "<Unit name=\"m\"><BaseUnit m=\"1\"/></Unit>",
            "<Unit name=\"m\"><BaseUnit m=\"1\" factor=\"0.001\"/></Unit>",
        );
        let e = loop_of("conflict", CONTROLLER, &mm, "").err().unwrap();
        assert!(
            e.contains("unit \"m\" means m=1 in the controller FMU")
                && e.contains("TheirController.fmu")
                && e.contains("but m=1 factor=0.001 in the plant FMU")
                && e.contains("TheirPlant.fmu"),
            "{e}"
        );
        // an offset is kept
        let deg = CONTROLLER
            .replace(
                "<Unit name=\"furlong\"/>",
                "<Unit name=\"degC\"><BaseUnit K=\"1\" offset=\"273.15\"/></Unit>",
            )
            .replace("unit=\"furlong\"", "unit=\"degC\"");
        let p = loop_of("offset", &deg, PLANT, "").unwrap();
        assert!(system_structure(&p)
            .unwrap()
            .contains("<ssc:BaseUnit K=\"1\" offset=\"273.15\"/>"));
    }

    #[test]
    fn an_input_fed_twice_is_refused() {
        // two of our flags mapped to one input of theirs, both fed
        let ctrl = CONTROLLER.replace(
            "<ScalarVariable name=\"inner\"",
            "<ScalarVariable name=\"ok\" valueReference=\"8\" causality=\"input\"><Boolean/></ScalarVariable>\n    <ScalarVariable name=\"inner\"",
        );
        let plant = PLANT.replace(
            "<ScalarVariable name=\"force\"",
            "<ScalarVariable name=\"sensor_ok\" valueReference=\"4\" causality=\"output\"><Boolean/></ScalarVariable>\n    <ScalarVariable name=\"force\"",
        );
        let maps = "[fmus.controller_map]\nz_pos = \"pos\"\nu = \"cmd\"\nz_pos_valid = \"ok\"\nz_vel_valid = \"ok\"\n\
            [fmus.plant_map]\nu = \"speed\"\nx_pos = \"rod\"\nz_pos = \"rod\"\n\
            z_pos_valid = \"sensor_ok\"\nz_vel_valid = \"sensor_ok\"\n";
        let e = loop_mapped("twice", &ctrl, &plant, maps, "").err().unwrap();
        assert!(
            e.contains("controller FMU")
                && e.contains("TheirController.fmu")
                && e.contains("its input 'ok' would be fed twice")
                && e.contains("our 'z_pos_valid'")
                && e.contains("our 'z_vel_valid'"),
            "{e}"
        );
    }

    #[test]
    fn the_engines_checks_refuse_with_the_engines_words() {
        // a mapped name the FMU lacks (connect::resolve)
        let e = loop_of(
            "unknown",
            CONTROLLER,
            &PLANT.replace("\"speed\"", "\"speeed\""),
            "",
        )
        .err()
        .unwrap();
        assert!(
            e.contains("plant FMU")
                && e.contains("our 'u' is mapped to 'speed', which the FMU does not have"),
            "{e}"
        );
        // not Co-Simulation (Description::co_simulation)
        let me = PLANT.replace(
            "<CoSimulation modelIdentifier=\"p\"/>",
            "<ModelExchange modelIdentifier=\"p\"/>",
        );
        let e = loop_of("me", CONTROLLER, &me, "").err().unwrap();
        assert!(
            e.starts_with("plant FMU: ")
                && e.contains("TheirPlant.fmu (FMI 2.0) does not support Co-Simulation"),
            "{e}"
        );
        // a parameter that is not one (parameters::resolve)
        let e = loop_of("param", CONTROLLER, PLANT, "[plant]\nrod = 1.0\n")
            .err()
            .unwrap();
        assert!(
            e.contains("[plant] rod") && e.contains("only parameters and inputs can be set"),
            "{e}"
        );
        // a value of the wrong type
        let e = loop_of("bool", CONTROLLER, PLANT, "[controller]\non = 1\n")
            .err()
            .unwrap();
        assert!(e.contains("'on' is Boolean, 1 is not one"), "{e}");
    }

    #[test]
    fn two_writes_are_byte_identical() {
        let d = scratch("twice_written");
        fmu(&d, "TheirController.fmu", CONTROLLER);
        fmu(&d, "TheirPlant.fmu", PLANT);
        let sc = d.join("loop.toml");
        std::fs::write(&sc, format!("[fmus]\ncontroller = \"TheirController.fmu\"\nplant = \"TheirPlant.fmu\"\n{MAPS}[controller]\ngain = 3\n")).unwrap();
        let (a, b) = (d.join("a.ssp"), d.join("b.ssp"));
        let p = write_package(&sc, &d, &a).unwrap();
        write_package(&sc, &d, &b).unwrap();
        let bytes = std::fs::read(&a).unwrap();
        assert_eq!(bytes, std::fs::read(&b).unwrap());
        let mut z = zip::ZipArchive::new(std::io::Cursor::new(bytes)).unwrap();
        let names: Vec<String> = (0..z.len())
            .map(|i| z.by_index(i).unwrap().name().to_string())
            .collect();
        assert_eq!(
            names,
            [
                "SystemStructure.ssd",
                "resources/TheirController.fmu",
                "resources/TheirPlant.fmu",
                "resources/loop.ssv"
            ]
        );
        for i in 0..z.len() {
            let f = z.by_index(i).unwrap();
            assert_eq!(f.compression(), zip::CompressionMethod::Stored);
            assert_eq!(f.last_modified(), Some(zip::DateTime::default()));
        }
        // the FMUs as they are
        let mut c = Vec::new();
        std::io::Read::read_to_end(&mut z.by_name("resources/TheirPlant.fmu").unwrap(), &mut c)
            .unwrap();
        assert_eq!(c, std::fs::read(d.join("TheirPlant.fmu")).unwrap());
        assert_eq!(p.name, "loop");
        // a failed check writes nothing
        std::fs::write(&sc, "[fmus]\nplant = \"Missing.fmu\"\n").unwrap();
        let e = write_package(&sc, &d, &d.join("c.ssp")).err().unwrap();
        assert!(e.contains("FMU: ") && !d.join("c.ssp").exists(), "{e}");
        let _ = std::fs::remove_dir_all(&d);
    }
}
