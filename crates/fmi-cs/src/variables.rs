//! The variable table as the layer uses it: consistency checks, the names
//! FMI gives to causality/variability/type, and the value-reference index.

use std::collections::HashSet;

use super::model::{Causality, Model, VarType, Variability, Variable};

pub fn type_name(t: VarType) -> &'static str {
    match t {
        VarType::Real => "Real",
        VarType::Integer => "Integer",
        VarType::Boolean => "Boolean",
    }
}

pub fn causality_name(c: Causality) -> &'static str {
    match c {
        Causality::Parameter => "parameter",
        Causality::Input => "input",
        Causality::Output => "output",
    }
}

pub fn variability_name(v: Variability) -> &'static str {
    match v {
        Variability::Fixed => "fixed",
        Variability::Tunable => "tunable",
        Variability::Discrete => "discrete",
        Variability::Continuous => "continuous",
    }
}

/// A start value as written to modelDescription.xml.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum StartValue {
    Real(f64),
    Integer(i32),
    Boolean(bool),
}

/// The start value of `var` read from a freshly instantiated `model`, or None
/// for outputs: they are initial="calculated", which forbids a start value
/// (FMI 2.0 section 2.2.7).
pub fn start_value(model: &dyn Model, var: &Variable) -> Option<StartValue> {
    if var.causality == Causality::Output {
        return None;
    }
    Some(match var.ty {
        VarType::Real => StartValue::Real(model.get_real(var.vr)),
        VarType::Integer => StartValue::Integer(model.get_integer(var.vr)),
        VarType::Boolean => StartValue::Boolean(model.get_boolean(var.vr)),
    })
}

/// Check a table against the combinations FMI 2.0 allows (section 2.2.7,
/// the causality/variability table) and for unique names and references.
/// A failure is a bug in the model's table, reported at fmi2Instantiate and
/// when modelDescription.xml is generated.
pub fn validate_table(vars: &[Variable]) -> Result<(), String> {
    let mut names = HashSet::new();
    let mut vrs = HashSet::new();
    for v in vars {
        if v.name.is_empty() {
            return Err(format!(
                "variable with value reference {} has an empty name",
                v.vr
            ));
        }
        if !names.insert(v.name.as_str()) {
            return Err(format!("variable name \"{}\" is used twice", v.name));
        }
        if !vrs.insert(v.vr) {
            return Err(format!(
                "value reference {} is used twice (again by \"{}\")",
                v.vr, v.name
            ));
        }
        let ok = match v.causality {
            Causality::Parameter => {
                matches!(v.variability, Variability::Fixed | Variability::Tunable)
            }
            Causality::Input | Causality::Output => {
                matches!(
                    v.variability,
                    Variability::Discrete | Variability::Continuous
                )
            }
        };
        if !ok {
            return Err(format!(
                "variable \"{}\": causality {} cannot have variability {}",
                v.name,
                causality_name(v.causality),
                variability_name(v.variability)
            ));
        }
        if v.ty != VarType::Real && v.variability == Variability::Continuous {
            return Err(format!(
                "variable \"{}\": only Real variables can be continuous, not {}",
                v.name,
                type_name(v.ty)
            ));
        }
    }
    Ok(())
}

/// Value reference -> table row, built once per instance at fmi2Instantiate.
/// References of small tables are dense, so the index is a direct table
/// (one load per lookup: Get*/Set* sit in every master's per-step path);
/// a table with references above `DENSE_LIMIT` falls back to a binary search.
pub struct VrIndex {
    vars: &'static [Variable],
    /// Row in `vars` for each value reference below `dense.len()` (u32::MAX: none).
    dense: Vec<u32>,
    /// (value reference, row in `vars`), sorted, for references past `dense`.
    sorted: Vec<(u32, u32)>,
}

const DENSE_LIMIT: u32 = 1 << 16;

impl VrIndex {
    pub fn build(vars: &'static [Variable]) -> Result<VrIndex, String> {
        validate_table(vars)?;
        if u32::try_from(vars.len()).is_err() {
            return Err("the variable table is too large".into());
        }
        let dense_len = vars
            .iter()
            .map(|v| v.vr)
            .filter(|&vr| vr < DENSE_LIMIT)
            .max()
            .map_or(0, |m| m as usize + 1);
        let mut dense = vec![u32::MAX; dense_len];
        let mut sorted = Vec::new();
        for (i, v) in vars.iter().enumerate() {
            match dense.get_mut(v.vr as usize) {
                Some(slot) => *slot = i as u32,
                None => sorted.push((v.vr, i as u32)),
            }
        }
        sorted.sort_unstable();
        Ok(VrIndex {
            vars,
            dense,
            sorted,
        })
    }

    #[inline]
    pub fn get(&self, vr: u32) -> Option<&'static Variable> {
        let vars = self.vars;
        let row = match self.dense.get(vr as usize) {
            Some(&row) if row != u32::MAX => row,
            Some(_) => return None,
            None => {
                let i = self.sorted.binary_search_by_key(&vr, |&(k, _)| k).ok()?;
                self.sorted[i].1
            }
        };
        vars.get(row as usize)
    }

    pub fn variables(&self) -> &'static [Variable] {
        self.vars
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn v(name: &str, vr: u32, ty: VarType, c: Causality, var: Variability) -> Variable {
        Variable {
            name: name.into(),
            vr,
            ty,
            causality: c,
            variability: var,
            unit: "",
            description: String::new(),
        }
    }

    #[test]
    fn table_checks() {
        use Causality::*;
        use Variability::*;
        let good = [
            v("a", 10, VarType::Real, Input, Continuous),
            v("b", 3, VarType::Integer, Parameter, Fixed),
        ];
        assert!(validate_table(&good).is_ok());
        let dup_vr = [
            v("a", 1, VarType::Real, Input, Continuous),
            v("b", 1, VarType::Real, Input, Continuous),
        ];
        assert!(validate_table(&dup_vr).unwrap_err().contains("used twice"));
        let dup_name = [
            v("a", 1, VarType::Real, Input, Continuous),
            v("a", 2, VarType::Real, Input, Continuous),
        ];
        assert!(validate_table(&dup_name).unwrap_err().contains("\"a\""));
        assert!(validate_table(&[v("p", 1, VarType::Real, Parameter, Continuous)]).is_err());
        assert!(validate_table(&[v("i", 1, VarType::Real, Input, Tunable)]).is_err());
        assert!(validate_table(&[v("n", 1, VarType::Integer, Output, Continuous)]).is_err());
        assert!(validate_table(&[v("", 1, VarType::Real, Output, Continuous)]).is_err());
    }

    #[test]
    fn index_finds_every_reference_and_nothing_else() {
        let vars: &'static [Variable] = Box::leak(Box::new([
            v(
                "a",
                7,
                VarType::Real,
                Causality::Input,
                Variability::Continuous,
            ),
            v(
                "b",
                2,
                VarType::Real,
                Causality::Output,
                Variability::Continuous,
            ),
            v(
                "c",
                1000,
                VarType::Boolean,
                Causality::Parameter,
                Variability::Fixed,
            ),
        ]));
        let idx = VrIndex::build(vars).unwrap();
        assert_eq!(idx.get(7).map(|v| v.name.as_str()), Some("a"));
        assert_eq!(idx.get(2).map(|v| v.name.as_str()), Some("b"));
        assert_eq!(idx.get(1000).map(|v| v.name.as_str()), Some("c"));
        assert!(idx.get(0).is_none() && idx.get(3).is_none() && idx.get(u32::MAX).is_none());
    }
}
