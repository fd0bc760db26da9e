//! modelDescription.xml (FMI 2.0 section 2.2 and 4.3.1) generated from a
//! `ModelInfo`: the variable table gives the variables, a freshly
//! instantiated model gives the start values, `guid` gives the GUID that
//! fmi2Instantiate checks.
//!
//! The output is deterministic (no generation date) so it can be committed
//! and compared in a test.

use std::collections::BTreeSet;
use std::io;

use quick_xml::events::{BytesDecl, BytesText, Event};
use quick_xml::Writer;

use crate::xml::{bool_text, initial};

pub use crate::guid::guid;
use crate::logging::CATEGORIES;
use crate::model::{Causality, ModelInfo, VarType};
use crate::units::{base_unit, BASE_NAMES};
use crate::variables::{causality_name, start_value, validate_table, variability_name, StartValue};

use crate::xml::{empty, format_real, nested, Attrs, GENERATION_TOOL};

/// The complete modelDescription.xml for `info`.
pub fn model_description_xml(info: &ModelInfo) -> Result<String, String> {
    let vars = (info.variables)();
    validate_table(vars).map_err(|e| format!("{}: {e}", info.model_identifier))?;
    let model = (info.instantiate)();
    let starts: Vec<Option<StartValue>> = vars
        .iter()
        .map(|v| start_value(model.as_ref(), v))
        .collect();
    let units: BTreeSet<&str> = vars
        .iter()
        .filter(|v| v.ty == VarType::Real && !v.unit.is_empty())
        .map(|v| v.unit)
        .collect();
    // 1-based indices into ModelVariables (FMI 2.0 section 2.2.8).
    let outputs: Vec<usize> = vars
        .iter()
        .enumerate()
        .filter(|(_, v)| v.causality == Causality::Output)
        .map(|(i, _)| i + 1)
        .collect();

    let mut w = Writer::new_with_indent(Vec::new(), b' ', 2);
    let io_err = |e: io::Error| format!("writing modelDescription.xml: {e}");
    w.write_event(Event::Decl(BytesDecl::new("1.0", Some("UTF-8"), None)))
        .map_err(io_err)?;

    let root: Attrs = vec![
        ("fmiVersion", "2.0".into()),
        ("modelName", info.model_name.into()),
        ("guid", guid(info).into()),
        ("description", info.description.into()),
        ("generationTool", GENERATION_TOOL.into()),
        ("variableNamingConvention", "flat".into()),
        ("numberOfEventIndicators", "0".into()),
    ];
    nested(&mut w, "fmiModelDescription", &root, |w| {
        let cs: Attrs = vec![
            ("modelIdentifier", info.model_identifier.into()),
            ("needsExecutionTool", "false".into()),
            ("canHandleVariableCommunicationStepSize", "true".into()),
            ("canInterpolateInputs", "false".into()),
            ("maxOutputDerivativeOrder", "0".into()),
            // Sic: the standard's own spelling of this attribute.
            ("canRunAsynchronuously", "false".into()),
            ("canBeInstantiatedOnlyOncePerProcess", "false".into()),
            ("canNotUseMemoryManagementFunctions", "true".into()),
            ("canGetAndSetFMUstate", "true".into()),
            ("canSerializeFMUstate", "true".into()),
            ("providesDirectionalDerivative", "false".into()),
        ];
        empty(w, "CoSimulation", &cs)?;

        if !units.is_empty() {
            nested(w, "UnitDefinitions", &vec![], |w| {
                for &unit in &units {
                    let attrs: Attrs = vec![("name", unit.into())];
                    match base_unit(unit) {
                        Some(b) => nested(w, "Unit", &attrs, |w| {
                            let mut base: Attrs = BASE_NAMES
                                .iter()
                                .zip(b.exponents)
                                .filter(|(_, e)| *e != 0)
                                .map(|(n, e)| (*n, e.to_string()))
                                .collect();
                            if b.factor != 1.0 {
                                base.push(("factor", format_real(b.factor)));
                            }
                            empty(w, "BaseUnit", &base)
                        })?,
                        None => empty(w, "Unit", &attrs)?,
                    }
                }
                Ok(())
            })?;
        }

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
                nested(w, "ScalarVariable", &attrs, |w| {
                    let mut t: Attrs = Vec::new();
                    if v.ty == VarType::Real && !v.unit.is_empty() {
                        t.push(("unit", v.unit.into()));
                    }
                    match start {
                        Some(StartValue::Real(x)) => t.push(("start", format_real(*x))),
                        Some(StartValue::Integer(n)) => t.push(("start", n.to_string())),
                        Some(StartValue::Boolean(b)) => t.push(("start", bool_text(*b).into())),
                        None => {}
                    }
                    let name = match v.ty {
                        VarType::Real => "Real",
                        VarType::Integer => "Integer",
                        VarType::Boolean => "Boolean",
                    };
                    empty(w, name, &t)
                })?;
            }
            Ok(())
        })?;

        // Outputs change only in fmi2DoStep: no direct feedthrough from any
        // input, hence empty dependency lists (a missing attribute would mean
        // "depends on everything" and fake algebraic loops in masters).
        nested(w, "ModelStructure", &vec![], |w| {
            let unknown = |w: &mut Writer<Vec<u8>>, i: usize| {
                empty(
                    w,
                    "Unknown",
                    &vec![
                        ("index", i.to_string()),
                        ("dependencies", String::new()),
                        ("dependenciesKind", String::new()),
                    ],
                )
            };
            if !outputs.is_empty() {
                nested(w, "Outputs", &vec![], |w| {
                    outputs.iter().try_for_each(|&i| unknown(w, i))
                })?;
                // Outputs are initial="calculated", so they are initial unknowns.
                nested(w, "InitialUnknowns", &vec![], |w| {
                    outputs.iter().try_for_each(|&i| unknown(w, i))
                })?;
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::test_support::{COUNTER_INFO, OTHER_INFO};
    use quick_xml::events::BytesStart;
    use quick_xml::Reader;
    use std::collections::HashMap;

    fn attrs(e: &BytesStart) -> HashMap<String, String> {
        e.attributes()
            .map(|a| {
                let a = a.expect("well-formed attribute");
                (
                    a.key.as_ref().to_string(),
                    a.normalized_value(quick_xml::XmlVersion::Explicit1_0)
                        .expect("valid escape")
                        .into_owned(),
                )
            })
            .collect()
    }

    /// (element path, attributes) for every element, in document order.
    fn parse(xml: &str) -> Vec<(String, HashMap<String, String>)> {
        let mut r = Reader::from_str(xml);
        r.config_mut().trim_text(true);
        let mut stack: Vec<String> = Vec::new();
        let mut out = Vec::new();
        loop {
            match r.read_event().expect("well-formed XML") {
                Event::Start(e) => {
                    stack.push(e.name().as_ref().to_string());
                    out.push((stack.join("/"), attrs(&e)));
                }
                Event::Empty(e) => {
                    stack.push(e.name().as_ref().to_string());
                    out.push((stack.join("/"), attrs(&e)));
                    stack.pop();
                }
                Event::End(_) => {
                    stack.pop();
                }
                Event::Eof => break,
                _ => {}
            }
        }
        assert!(stack.is_empty());
        out
    }

    fn find<'a>(
        els: &'a [(String, HashMap<String, String>)],
        path: &str,
    ) -> Vec<&'a HashMap<String, String>> {
        els.iter()
            .filter(|(p, _)| p == path)
            .map(|(_, a)| a)
            .collect()
    }

    #[test]
    fn real_formatting_round_trips() {
        for x in [
            0.0,
            -0.0,
            1.0,
            0.1,
            1e-8,
            1.5e5,
            39165.0,
            1e300,
            5e-324,
            1.0 / 3.0,
            -2.5e-12,
            123456789.123,
        ] {
            let s = format_real(x);
            assert_eq!(s.parse::<f64>().unwrap().to_bits(), x.to_bits(), "{s}");
        }
        assert_eq!(format_real(1e-8), "1e-8");
        assert_eq!(format_real(f64::INFINITY), "INF");
    }

    #[test]
    fn model_description_has_the_expected_structure() {
        let xml = model_description_xml(&COUNTER_INFO).unwrap();
        let els = parse(&xml);
        let root = &find(&els, "fmiModelDescription")[0];
        assert_eq!(root["fmiVersion"], "2.0");
        assert_eq!(root["guid"], guid(&COUNTER_INFO));
        assert_eq!(root["modelName"], COUNTER_INFO.model_name);
        assert_eq!(root["variableNamingConvention"], "flat");
        assert_eq!(root["numberOfEventIndicators"], "0");
        assert!(root["generationTool"].starts_with("eha_fmu "));

        let cs = &find(&els, "fmiModelDescription/CoSimulation")[0];
        assert_eq!(cs["modelIdentifier"], COUNTER_INFO.model_identifier);
        for (k, v) in [
            ("canHandleVariableCommunicationStepSize", "true"),
            ("canGetAndSetFMUstate", "true"),
            ("canSerializeFMUstate", "true"),
            ("canNotUseMemoryManagementFunctions", "true"),
            ("canInterpolateInputs", "false"),
            ("needsExecutionTool", "false"),
        ] {
            assert_eq!(cs[k], v, "{k}");
        }

        let units = find(&els, "fmiModelDescription/UnitDefinitions/Unit");
        let names: Vec<&str> = units.iter().map(|u| u["name"].as_str()).collect();
        assert_eq!(names, ["1/s", "Pa", "furlong/fortnight", "m", "m/s2"]);
        let bases = find(&els, "fmiModelDescription/UnitDefinitions/Unit/BaseUnit");
        assert_eq!(bases.len(), 4, "the unknown unit has no BaseUnit");
        let pa = bases.iter().find(|b| b.get("kg").is_some()).unwrap();
        assert_eq!(
            (pa["kg"].as_str(), pa["m"].as_str(), pa["s"].as_str()),
            ("1", "-1", "-2")
        );

        let cats: Vec<&str> = find(&els, "fmiModelDescription/LogCategories/Category")
            .iter()
            .map(|c| c["name"].as_str())
            .collect();
        assert_eq!(
            cats,
            [
                "logEvents",
                "logStatusWarning",
                "logStatusDiscard",
                "logStatusError",
                "logStatusFatal",
                "logAll",
                "logFaults"
            ]
        );

        let de = &find(&els, "fmiModelDescription/DefaultExperiment")[0];
        assert_eq!(
            de["stepSize"].parse::<f64>().unwrap(),
            COUNTER_INFO.default_step_size
        );
        assert_eq!(
            de["stopTime"].parse::<f64>().unwrap(),
            COUNTER_INFO.default_stop_time
        );

        let svs = find(&els, "fmiModelDescription/ModelVariables/ScalarVariable");
        let table = (COUNTER_INFO.variables)();
        assert_eq!(svs.len(), table.len());
        let mut k = 0;
        let mut output_indices = Vec::new();
        for (path, a) in &els {
            if !path.starts_with("fmiModelDescription/ModelVariables/ScalarVariable/") {
                continue;
            }
            let v = &table[k];
            let sv = svs[k];
            assert_eq!(sv["name"], v.name);
            assert_eq!(sv["valueReference"], v.vr.to_string());
            assert_eq!(sv["causality"], causality_name(v.causality));
            assert_eq!(sv["variability"], variability_name(v.variability));
            match v.causality {
                Causality::Parameter => {
                    assert_eq!(sv["initial"], "exact");
                    assert!(a.contains_key("start"));
                }
                Causality::Input => {
                    assert!(!sv.contains_key("initial"));
                    assert!(a.contains_key("start"));
                }
                Causality::Output => {
                    assert_eq!(sv["initial"], "calculated");
                    assert!(
                        !a.contains_key("start"),
                        "{}: no start for calculated",
                        v.name
                    );
                    output_indices.push((k + 1).to_string());
                }
            }
            let ty = path.rsplit('/').next().unwrap();
            assert_eq!(ty, crate::variables::type_name(v.ty));
            if v.ty == VarType::Real && !v.unit.is_empty() {
                assert_eq!(a["unit"], v.unit);
            }
            k += 1;
        }
        assert_eq!(k, table.len());

        // Start values as written parse back to the model's start values.
        let eps = svs.iter().position(|s| s["name"] == "eps").unwrap();
        let eps_start = els
            .iter()
            .filter(|(p, _)| p.starts_with("fmiModelDescription/ModelVariables/ScalarVariable/"))
            .nth(eps)
            .map(|(_, a)| a["start"].clone())
            .unwrap();
        assert_eq!(eps_start, "1e-8");
        let descr = svs.iter().find(|s| s["name"] == "eps").unwrap()["description"].clone();
        assert_eq!(descr, "a 100% small value & <tricky> \"text\"");

        for part in ["Outputs", "InitialUnknowns"] {
            let unknowns = find(
                &els,
                &format!("fmiModelDescription/ModelStructure/{part}/Unknown"),
            );
            let idx: Vec<String> = unknowns.iter().map(|u| u["index"].clone()).collect();
            assert_eq!(idx, output_indices, "{part}");
            for u in unknowns {
                assert_eq!(u["dependencies"], "");
                assert_eq!(u["dependenciesKind"], "");
            }
        }
        assert!(xml.starts_with("<?xml version=\"1.0\" encoding=\"UTF-8\"?>"));
    }

    #[test]
    fn generation_is_deterministic_and_per_model() {
        assert_eq!(
            model_description_xml(&COUNTER_INFO).unwrap(),
            model_description_xml(&COUNTER_INFO).unwrap()
        );
        let other = model_description_xml(&OTHER_INFO).unwrap();
        assert!(other.contains(guid(&OTHER_INFO)));
        assert!(!other.contains(guid(&COUNTER_INFO)));
    }
}
