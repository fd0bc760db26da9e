//! Value references are stable across releases: every variable of both
//! FMUs has a fixed reference, every reference listed in
//! modelDescription/value_references.txt (the released ones) still names
//! the same variable, and a variable without a reference, or missing from
//! that list, fails with the lines to add.

use eha_fmu::fmi::{Causality, ModelInfo, Variable};
use eha_fmu::fmus::value_references::UNASSIGNED;
use std::collections::BTreeMap;

fn models() -> [&'static ModelInfo; 3] {
    [
        &eha_fmu::fmus::controller::INFO,
        &eha_fmu::fmus::plant::INFO,
        &eha_fmu::fmus::load::INFO,
    ]
}

/// (model, variable) -> reference, from the released list.
fn parse(text: &str) -> Result<BTreeMap<(String, String), u32>, String> {
    let mut out = BTreeMap::new();
    for (i, line) in text.lines().enumerate() {
        let line = line.trim();
        if line.is_empty() || line.starts_with('#') {
            continue;
        }
        let f: Vec<&str> = line.split_whitespace().collect();
        let [model, name, vr] = f[..] else {
            return Err(format!(
                "value_references.txt line {}: expected 'model variable reference', got {line:?}",
                i + 1
            ));
        };
        let vr: u32 = vr
            .parse()
            .map_err(|e| format!("value_references.txt line {}: {vr:?}: {e}", i + 1))?;
        if out
            .insert((model.to_string(), name.to_string()), vr)
            .is_some()
        {
            return Err(format!(
                "value_references.txt line {}: {model} {name} listed twice",
                i + 1
            ));
        }
    }
    Ok(out)
}

fn range_of(v: &Variable) -> &'static str {
    match v.causality {
        Causality::Input => "inputs 1-9",
        Causality::Output => "outputs 10-99",
        Causality::Parameter => "parameters from 100",
    }
}

/// Every problem with `tables` against the `released` list, each with
/// what to do about it.
fn problems(
    released: &BTreeMap<(String, String), u32>,
    tables: &[(&str, &[Variable])],
) -> Vec<String> {
    let mut out = Vec::new();
    for (model, vars) in tables {
        let next_free = |c: Causality| {
            vars.iter()
                .filter(|v| v.causality == c && v.vr < UNASSIGNED)
                .map(|v| v.vr)
                .chain(
                    released
                        .iter()
                        .filter(|((m, _), _)| m == model)
                        .map(|(_, &vr)| vr)
                        .filter(|&vr| match c {
                            Causality::Parameter => vr >= 100,
                            _ => vr < 100,
                        }),
                )
                .max()
                .map_or(100, |m| m + 1)
        };
        for v in vars.iter() {
            let key = (model.to_string(), v.name.clone());
            if v.vr >= UNASSIGNED {
                let n = next_free(v.causality);
                out.push(format!(
                    "{model} parameter '{}' has no value reference: add (\"{}\", {n}), to the {} list in \
                     crates/eha-fmu/src/fmus/value_references.rs and append the line \"{model} {} {n}\" to \
                     modelDescription/value_references.txt",
                    v.name,
                    v.name,
                    if *model == "EhaController" { "CONTROLLER" } else { "PLANT" },
                    v.name
                ));
            } else if !released.contains_key(&key) {
                out.push(format!(
                    "{model} variable '{}' (reference {}) is not in the released list: append the line \
                     \"{model} {} {}\" to modelDescription/value_references.txt ({})",
                    v.name,
                    v.vr,
                    v.name,
                    v.vr,
                    range_of(v)
                ));
            }
        }
        for ((m, name), &vr) in released.iter().filter(|((m, _), _)| m == model) {
            match vars.iter().find(|v| &v.name == name) {
                None => out.push(format!(
                    "released variable {m} '{name}' (reference {vr}) no longer exists: a released \
                     reference is never removed or reused; keep the variable"
                )),
                Some(v) if v.vr != vr => out.push(format!(
                    "released value reference of {m} '{name}' changed from {vr} to {}: released \
                     references never change; restore {vr} in crates/eha-fmu/src/fmus/value_references.rs",
                    v.vr
                )),
                Some(_) => {}
            }
        }
    }
    out
}

fn released() -> BTreeMap<(String, String), u32> {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("modelDescription/value_references.txt");
    let text = std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    parse(&text).unwrap_or_else(|e| panic!("{e}"))
}

fn tables() -> Vec<(&'static str, &'static [Variable])> {
    models()
        .iter()
        .map(|m| (m.model_name, (m.variables)()))
        .collect()
}

#[test]
fn every_variable_keeps_its_released_reference() {
    let p = problems(&released(), &tables());
    assert!(p.is_empty(), "{}", p.join("\n"));
    // Every released line names a variable of one of the models.
    for (m, _) in released().keys() {
        assert!(
            models().iter().any(|i| i.model_name == m),
            "value_references.txt names an unknown model {m}"
        );
    }
}

#[test]
fn the_reference_list_has_no_stale_or_duplicate_entries() {
    use eha_fmu::controller_filter::config::ControllerConfig;
    use eha_fmu::fmus::value_references::{CONTROLLER, LOAD, PLANT};
    use eha_fmu::models::mechanical_load::LoadConfig;
    use eha_fmu::models::plant_config::PlantConfig;
    use eha_fmu::params::ParamTable;
    for (list, specs, model) in [
        (CONTROLLER, ControllerConfig::specs(), "EhaController"),
        (PLANT, PlantConfig::specs(), "EhaPlant"),
        (LOAD, LoadConfig::specs(), "EhaLoad"),
    ] {
        for (i, (name, vr)) in list.iter().enumerate() {
            assert!(
                specs.iter().any(|s| s.name == *name),
                "{model}: crates/eha-fmu/src/fmus/value_references.rs lists '{name}', which is no parameter"
            );
            assert!(
                *vr >= 100,
                "{model} '{name}': parameters have references from 100"
            );
            assert!(
                list[i + 1..].iter().all(|(n, v)| n != name && v != vr),
                "{model}: '{name}' or reference {vr} listed twice"
            );
        }
    }
}

/// The checks above can fail: a renumbered, a removed and an unassigned
/// variable are each reported with what to do.
#[test]
fn a_changed_or_missing_reference_is_reported() {
    let rel = released();
    let vars: Vec<Variable> = (eha_fmu::fmus::plant::INFO.variables)().to_vec();
    let ts = vars.iter().position(|v| v.name == "Ts").unwrap();

    let mut renumbered = vars.clone();
    renumbered[ts].vr = 999;
    let p = problems(&rel, &[("EhaPlant", &renumbered)]);
    assert!(
        p.iter().any(|m| m.contains("'Ts' changed from 100 to 999")),
        "{p:?}"
    );

    let mut removed = vars.clone();
    removed.remove(ts);
    let p = problems(&rel, &[("EhaPlant", &removed)]);
    assert!(
        p.iter()
            .any(|m| m.contains("'Ts' (reference 100) no longer exists")),
        "{p:?}"
    );

    let mut added = vars.clone();
    let mut new = vars[ts].clone();
    new.name = "new_param".into();
    new.vr = UNASSIGNED + 40;
    added.push(new.clone());
    let p = problems(&rel, &[("EhaPlant", &added)]);
    let max = vars.iter().map(|v| v.vr).max().unwrap();
    assert!(
        p.iter().any(|m| m.contains(&format!(
            "add (\"new_param\", {}), to the PLANT list",
            max + 1
        )) && m.contains(&format!("\"EhaPlant new_param {}\"", max + 1))),
        "{p:?}"
    );

    new.vr = max + 1;
    added.pop();
    added.push(new);
    let p = problems(&rel, &[("EhaPlant", &added)]);
    assert!(
        p.iter().any(|m| m.contains(&format!(
            "append the line \"EhaPlant new_param {}\"",
            max + 1
        ))),
        "{p:?}"
    );
}
