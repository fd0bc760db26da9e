//! modelDescription.xml for FMI 3.0 Co-Simulation (FMI 3.0 sections 2.4 and
//! 4.3), from the same `ModelInfo` and variable table as the FMI 2.0 one:
//! same names, value references, causalities, variabilities and start
//! values, so a system model can swap one FMU for the other.
//!
//! What FMI 3.0 lets this file say better than 2.0:
//! * typed variable elements (`Float64`, `Int32`, `Boolean`);
//! * display units: lengths, speeds and accelerations in millimetres for
//!   plotting (`DisplayUnit name="mm" factor="1000"`), the SI unit stays the
//!   unit of the value; each unit is a `Float64Type` the variables declare;
//! * the model structure by value reference.
//!
//! The instantiation token is the GUID of the FMI 2.0 description (the same
//! hash of the same table: `guid`), so both FMUs of a model identify the
//! same interface and an FMU state serialized by one is accepted by the
//! other.
//!
//! The controller's sample period is `Ts`, a parameter, and the
//! DefaultExperiment stepSize is its default. It is not declared as a
//! periodic Clock: clocks in Co-Simulation need hasEventMode="true" and an
//! importer that drives Event Mode, and fmpy (the importer tested here)
//! runs Co-Simulation FMUs without Event Mode. Neither is it
//! `fixedInternalStepSize`, which would be wrong as soon as `Ts` is set.

use std::collections::BTreeSet;
use std::io;

use quick_xml::events::{BytesDecl, BytesText, Event};
use quick_xml::Writer;

use crate::guid::guid;
use crate::logging::CATEGORIES;
use crate::model::{Causality, ModelInfo, VarType};
use crate::units::{base_unit, BASE_NAMES};
use crate::variables::{causality_name, start_value, validate_table, variability_name, StartValue};
use crate::xml::{bool_text, empty, format_real, initial, nested, Attrs, GENERATION_TOOL};

use super::exports::{type_name, TIME_VR};

/// The display unit offered for an SI unit: millimetres for lengths and
/// their time derivatives (the seed plots positions in mm).
pub fn display_unit(unit: &str) -> Option<(&'static str, f64)> {
    Some(match unit {
        "m" => ("mm", 1e3),
        "m/s" => ("mm/s", 1e3),
        "m/s2" => ("mm/s2", 1e3),
        "m/s3" => ("mm/s3", 1e3),
        _ => return None,
    })
}

/// The complete FMI 3.0 modelDescription.xml for `info`.
pub fn model_description_xml(info: &ModelInfo) -> Result<String, String> {
    let vars = (info.variables)();
    validate_table(vars).map_err(|e| format!("{}: {e}", info.model_identifier))?;
    if let Some(v) = vars.iter().find(|v| v.vr == TIME_VR || v.name == "time") {
        return Err(format!(
            "{}: variable \"{}\" (vr={}) collides with the independent variable time (vr={TIME_VR})",
            info.model_identifier, v.name, v.vr
        ));
    }
    let model = (info.instantiate)();
    let starts: Vec<Option<StartValue>> = vars
        .iter()
        .map(|v| start_value(model.as_ref(), v))
        .collect();
    let mut units: BTreeSet<&str> = vars
        .iter()
        .filter(|v| v.ty == VarType::Real && !v.unit.is_empty())
        .map(|v| v.unit)
        .collect();
    units.insert("s"); // the unit of time
    let outputs: Vec<u32> = vars
        .iter()
        .filter(|v| v.causality == Causality::Output)
        .map(|v| v.vr)
        .collect();

    let mut w = Writer::new_with_indent(Vec::new(), b' ', 2);
    let io_err = |e: io::Error| format!("writing modelDescription.xml: {e}");
    w.write_event(Event::Decl(BytesDecl::new("1.0", Some("UTF-8"), None)))
        .map_err(io_err)?;

    let root: Attrs = vec![
        ("fmiVersion", "3.0".into()),
        ("modelName", info.model_name.into()),
        ("instantiationToken", guid(info).into()),
        ("description", info.description.into()),
        ("generationTool", GENERATION_TOOL.into()),
        ("variableNamingConvention", "flat".into()),
    ];
    nested(&mut w, "fmiModelDescription", &root, |w| {
        let cs: Attrs = vec![
            ("modelIdentifier", info.model_identifier.into()),
            ("needsExecutionTool", "false".into()),
            ("canBeInstantiatedOnlyOncePerProcess", "false".into()),
            ("canGetAndSetFMUState", "true".into()),
            ("canSerializeFMUState", "true".into()),
            ("providesDirectionalDerivatives", "false".into()),
            ("providesAdjointDerivatives", "false".into()),
            ("providesPerElementDependencies", "false".into()),
            ("canHandleVariableCommunicationStepSize", "true".into()),
            ("maxOutputDerivativeOrder", "0".into()),
            ("providesIntermediateUpdate", "false".into()),
            ("mightReturnEarlyFromDoStep", "false".into()),
            ("canReturnEarlyAfterIntermediateUpdate", "false".into()),
            ("hasEventMode", "false".into()),
            ("providesEvaluateDiscreteStates", "false".into()),
        ];
        empty(w, "CoSimulation", &cs)?;

        if !units.is_empty() {
            nested(w, "UnitDefinitions", &vec![], |w| {
                for &unit in &units {
                    let attrs: Attrs = vec![("name", unit.into())];
                    nested(w, "Unit", &attrs, |w| {
                        if let Some(b) = base_unit(unit) {
                            let mut base: Attrs = BASE_NAMES
                                .iter()
                                .zip(b.exponents)
                                .filter(|(_, e)| *e != 0)
                                .map(|(n, e)| (*n, e.to_string()))
                                .collect();
                            if b.factor != 1.0 {
                                base.push(("factor", format_real(b.factor)));
                            }
                            empty(w, "BaseUnit", &base)?;
                        }
                        if let Some((name, factor)) = display_unit(unit) {
                            empty(
                                w,
                                "DisplayUnit",
                                &vec![("name", name.into()), ("factor", format_real(factor))],
                            )?;
                        }
                        Ok(())
                    })?;
                }
                Ok(())
            })?;
        }

        // One Float64Type per unit, named by the unit: variables refer to
        // it with declaredType, which every FMI 3.0 reader we test resolves
        // (the fmi crate 0.8 rejects a unit attribute on the variable itself).
        nested(w, "TypeDefinitions", &vec![], |w| {
            for &unit in &units {
                let mut attrs: Attrs = vec![("name", unit.into()), ("unit", unit.into())];
                if let Some((name, _)) = display_unit(unit) {
                    attrs.push(("displayUnit", name.into()));
                }
                empty(w, "Float64Type", &attrs)?;
            }
            Ok(())
        })?;

        nested(w, "LogCategories", &vec![], |w| {
            for c in &CATEGORIES {
                empty(
                    w,
                    "Category",
                    &vec![
                        ("name", c.name.into()),
                        ("description", c.description.into()),
                    ],
                )?;
            }
            Ok(())
        })?;

        let experiment: Attrs = vec![
            ("startTime", "0.0".into()),
            ("stopTime", format_real(info.default_stop_time)),
            ("stepSize", format_real(info.default_step_size)),
        ];
        empty(w, "DefaultExperiment", &experiment)?;

        nested(w, "ModelVariables", &vec![], |w| {
            // FMI 3.0 requires exactly one independent variable; reading it
            // gives the FMU's time.
            empty(
                w,
                "Float64",
                &vec![
                    ("name", "time".into()),
                    ("valueReference", TIME_VR.to_string()),
                    ("description", "Simulation time".into()),
                    ("causality", "independent".into()),
                    ("variability", "continuous".into()),
                    ("declaredType", "s".into()),
                ],
            )?;
            for (i, (v, start)) in vars.iter().zip(&starts).enumerate() {
                w.write_event(Event::Comment(BytesText::from_escaped(format!(
                    " index {} ",
                    i + 1
                ))))?;
                let mut attrs: Attrs = vec![
                    ("name", v.name.clone()),
                    ("valueReference", v.vr.to_string()),
                ];
                if !v.description.is_empty() {
                    attrs.push(("description", v.description.clone()));
                }
                attrs.push(("causality", causality_name(v.causality).into()));
                attrs.push(("variability", variability_name(v.variability).into()));
                if let Some(init) = initial(v.causality) {
                    attrs.push(("initial", init.into()));
                }
                match start {
                    Some(StartValue::Real(x)) => attrs.push(("start", format_real(*x))),
                    Some(StartValue::Integer(n)) => attrs.push(("start", n.to_string())),
                    Some(StartValue::Boolean(b)) => attrs.push(("start", bool_text(*b).into())),
                    None => {}
                }
                if v.ty == VarType::Real && !v.unit.is_empty() {
                    attrs.insert(2, ("declaredType", v.unit.into()));
                }
                empty(w, type_name(v.ty), &attrs)?;
            }
            Ok(())
        })?;

        // Outputs change only in fmi3DoStep: no direct feedthrough from any
        // input, hence empty dependency lists (a missing attribute would mean
        // "depends on everything" and fake algebraic loops in masters).
        nested(w, "ModelStructure", &vec![], |w| {
            let unknown = |w: &mut Writer<Vec<u8>>, element: &'static str, vr: u32| {
                empty(
                    w,
                    element,
                    &vec![
                        ("valueReference", vr.to_string()),
                        ("dependencies", String::new()),
                        ("dependenciesKind", String::new()),
                    ],
                )
            };
            for &vr in &outputs {
                unknown(w, "Output", vr)?;
            }
            // Outputs are initial="calculated", so they are initial unknowns.
            for &vr in &outputs {
                unknown(w, "InitialUnknown", vr)?;
            }
            Ok(())
        })
    })
    .map_err(io_err)?;

    let mut xml = String::from_utf8(w.into_inner())
        .map_err(|e| format!("modelDescription.xml is not UTF-8: {e}"))?;
    xml.push('\n');
    Ok(xml)
}
