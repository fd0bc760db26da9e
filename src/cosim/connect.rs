//! The loop's components by role (controller, plant, optional load), our
//! connector names with their causality, type and unit, the scenario's
//! `[fmus]` section (paths and the map from our names to an FMU's), and the
//! checks made before anything runs: each error names the component, the
//! FMU path, our name and theirs.
//!
//! Connections are by our names: every output of one component feeds the
//! input of the same name of another, when both exist after mapping; and
//! the plant's x_acc feeds the controller's z_acc (SPEC 5's wiring: the
//! acceleration only the full-state DSMC reads).

use super::description::{Description, Kind, Var};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord)]
pub enum Role {
    Controller,
    Load,
    Plant,
}

impl Role {
    pub fn name(self) -> &'static str {
        match self {
            Role::Controller => "controller",
            Role::Load => "load",
            Role::Plant => "plant",
        }
    }
    /// Our FMU for the role (none for the load: it must be named).
    pub fn default_file(self) -> Option<&'static str> {
        match self {
            Role::Controller => Some("EhaController.fmu"),
            Role::Plant => Some("EhaPlant.fmu"),
            Role::Load => None,
        }
    }
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Dir {
    Input,
    Output,
}

impl Dir {
    fn name(self) -> &'static str {
        match self {
            Dir::Input => "input",
            Dir::Output => "output",
        }
    }
}

/// One of our connectors: what the role's FMU must offer under our name (or
/// the name the map gives).
#[derive(Clone, Copy, Debug)]
pub struct Connector {
    pub role: Role,
    pub name: &'static str,
    pub dir: Dir,
    pub kind: ConnKind,
    /// Our unit ("" for none), that of our modelDescription.
    pub unit: &'static str,
    pub required: bool,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ConnKind {
    Real,
    Boolean,
}

impl ConnKind {
    fn matches(self, k: &Kind) -> bool {
        matches!(
            (self, k),
            (ConnKind::Real, Kind::Real) | (ConnKind::Boolean, Kind::Boolean)
        )
    }
    fn name(self) -> &'static str {
        match self {
            ConnKind::Real => "Real/Float64",
            ConnKind::Boolean => "Boolean",
        }
    }
}

const fn c(
    role: Role,
    name: &'static str,
    dir: Dir,
    kind: ConnKind,
    unit: &'static str,
    required: bool,
) -> Connector {
    Connector {
        role,
        name,
        dir,
        kind,
        unit,
        required,
    }
}

use ConnKind::{Boolean as B, Real as R};
use Dir::{Input as I, Output as O};
use Role::{Controller as C, Load as L, Plant as P};

/// Every connector of the three roles (units: modelDescription/*.xml).
pub const CONNECTORS: &[Connector] = &[
    c(C, "z_pos", I, R, "m", true),
    c(C, "z_vel", I, R, "m/s", false),
    c(C, "z_acc", I, R, "m/s2", false),
    c(C, "z_pos_valid", I, B, "", false),
    c(C, "z_vel_valid", I, B, "", false),
    c(C, "u", O, R, "rad/s", true),
    c(C, "xhat_pos", O, R, "m", false),
    c(C, "xhat_vel", O, R, "m/s", false),
    c(C, "xhat_acc", O, R, "m/s2", false),
    c(C, "ref_pos", O, R, "m", false),
    c(C, "ref_vel", O, R, "m/s", false),
    c(C, "ref_acc", O, R, "m/s2", false),
    c(C, "s", O, R, "", false),
    c(C, "k_pos", O, R, "m", false),
    c(C, "k_vel", O, R, "m/s", false),
    c(C, "k_acc", O, R, "m/s2", false),
    c(P, "u", I, R, "rad/s", true),
    c(P, "f_ext", I, R, "N", false),
    c(P, "x_pos", O, R, "m", true),
    c(P, "x_vel", O, R, "m/s", false),
    c(P, "x_acc", O, R, "m/s2", false),
    c(P, "z_pos", O, R, "m", true),
    c(P, "z_vel", O, R, "m/s", false),
    c(P, "z_pos_valid", O, B, "", false),
    c(P, "z_vel_valid", O, B, "", false),
    c(P, "dp", O, R, "Pa", false),
    c(P, "f_hyd", O, R, "N", false),
    c(L, "x_pos", I, R, "m", true),
    c(L, "x_vel", I, R, "m/s", false),
    c(L, "f_ext", O, R, "N", true),
];

/// The connections beyond equal names: (from role, our output, to role, our input).
const EXTRA: &[(Role, &str, Role, &str)] = &[(P, "x_acc", C, "z_acc")];

/// One FMU of the loop as the scenario names it.
#[derive(Clone, Debug, PartialEq, Default)]
pub struct FmuSpec {
    pub path: PathBuf,
    /// Our FMU of the role (no path in [fmus]).
    pub ours: bool,
    /// our name -> their name
    pub map: BTreeMap<String, String>,
}

/// The scenario's `[fmus]` section, resolved.
#[derive(Clone, Debug, PartialEq)]
pub struct FmuSet {
    pub controller: FmuSpec,
    pub plant: FmuSpec,
    pub load: Option<FmuSpec>,
}

impl FmuSet {
    /// Parse `[fmus]` (None: our two FMUs). Relative paths are relative to
    /// `base` (the scenario file's folder); a role not named is ours, from
    /// `fmu_dir`.
    pub fn parse(
        section: Option<&toml::Value>,
        base: &Path,
        fmu_dir: &Path,
    ) -> Result<FmuSet, String> {
        let empty = toml::Table::new();
        let t = match section {
            None => &empty,
            Some(v) => v.as_table().ok_or("[fmus] must be a table")?,
        };
        for k in t.keys() {
            if ![
                "controller",
                "plant",
                "load",
                "controller_map",
                "plant_map",
                "load_map",
            ]
            .contains(&k.as_str())
            {
                return Err(format!(
                    "[fmus] unknown key '{k}' (controller, plant, load and their _map tables)"
                ));
            }
        }
        let spec = |role: Role| -> Result<Option<FmuSpec>, String> {
            let r = role.name();
            let ours = !t.contains_key(r);
            let path = match t.get(r) {
                Some(v) => {
                    let p = PathBuf::from(
                        v.as_str()
                            .ok_or_else(|| format!("[fmus] {r} must be a path (a string)"))?,
                    );
                    Some(if p.is_absolute() { p } else { base.join(p) })
                }
                None => role.default_file().map(|f| fmu_dir.join(f)),
            };
            let mut map = BTreeMap::new();
            if let Some(m) = t.get(&format!("{r}_map")) {
                let m = m
                    .as_table()
                    .ok_or_else(|| format!("[fmus.{r}_map] must be a table"))?;
                for (ours, theirs) in m {
                    let s = theirs.as_str().ok_or_else(|| {
                        format!("[fmus.{r}_map] {ours} must name the FMU's variable (a string)")
                    })?;
                    map.insert(ours.clone(), s.to_string());
                }
            }
            match path {
                Some(path) => Ok(Some(FmuSpec { path, ours, map })),
                None if map.is_empty() => Ok(None),
                None => Err(format!("[fmus.{r}_map] is given but [fmus] names no {r}")),
            }
        };
        Ok(FmuSet {
            controller: spec(Role::Controller)?.ok_or("no controller FMU")?,
            plant: spec(Role::Plant)?.ok_or("no plant FMU")?,
            load: spec(Role::Load)?,
        })
    }

    /// The roles present, in the Gauss-Seidel order: controller, load, plant.
    pub fn roles(&self) -> Vec<(Role, &FmuSpec)> {
        let mut v = vec![(Role::Controller, &self.controller)];
        if let Some(l) = &self.load {
            v.push((Role::Load, l));
        }
        v.push((Role::Plant, &self.plant));
        v
    }
}

fn who(role: Role, path: &Path) -> String {
    format!("{} FMU {}", role.name(), path.display())
}

/// The FMU's variable for one of our names: through the map, else by our
/// name. Err when the map names a variable the FMU lacks.
pub fn resolve<'a>(
    role: Role,
    spec: &FmuSpec,
    md: &'a Description,
    ours: &str,
) -> Result<Option<&'a Var>, String> {
    match spec.map.get(ours) {
        Some(theirs) => md.var(theirs).map(Some).ok_or_else(|| {
            format!(
                "{}: our '{ours}' is mapped to '{theirs}', which the FMU does not have",
                who(role, &spec.path)
            )
        }),
        None => Ok(md.var(ours)),
    }
}

/// Check one connector against the FMU's variable: causality, type, unit.
fn check(conn: &Connector, spec: &FmuSpec, var: &Var) -> Result<(), String> {
    let w = who(conn.role, &spec.path);
    let (ours, theirs) = (conn.name, var.name.as_str());
    if var.causality != conn.dir.name() {
        return Err(format!(
            "{w}: our {} '{ours}' is their '{theirs}', whose causality is {} (must be {})",
            conn.dir.name(),
            var.causality,
            conn.dir.name()
        ));
    }
    if !conn.kind.matches(&var.kind) {
        return Err(format!(
            "{w}: our '{ours}' is {} but their '{theirs}' is {}",
            conn.kind.name(),
            var.kind.name()
        ));
    }
    // Our unitless connectors (s, the valid flags) take any unit.
    if !var.unit.is_empty() && !conn.unit.is_empty() && var.unit != conn.unit {
        return Err(format!(
            "{w}: our '{ours}' is in unit {} but their '{theirs}' is in unit {} (no conversion is made)",
            conn.unit, var.unit
        ));
    }
    Ok(())
}

/// A connector found in its FMU: our name and their value reference.
#[derive(Clone, Debug, PartialEq)]
pub struct Port {
    pub role: Role,
    pub ours: &'static str,
    pub theirs: String,
    pub vr: u32,
    pub dir: Dir,
    pub kind: ConnKind,
}

/// One connection made: from (role, our output) to (role, our input).
#[derive(Clone, Debug, PartialEq)]
pub struct Connection {
    pub from: Port,
    pub to: Port,
}

impl std::fmt::Display for Connection {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "{}.{} ({}) -> {}.{} ({})",
            self.from.role.name(),
            self.from.ours,
            self.from.theirs,
            self.to.role.name(),
            self.to.ours,
            self.to.theirs
        )
    }
}

/// Every connector each FMU has, checked; the required ones must be there;
/// every map entry must name a variable of the FMU.
pub fn ports(fmus: &[(Role, &FmuSpec, &Description)]) -> Result<Vec<Port>, String> {
    let mut out = Vec::new();
    for &(role, spec, md) in fmus {
        for (ours, theirs) in &spec.map {
            if md.var(theirs).is_none() {
                return Err(format!(
                    "{}: our '{ours}' is mapped to '{theirs}', which the FMU does not have",
                    who(role, &spec.path)
                ));
            }
        }
        for conn in CONNECTORS.iter().filter(|c| c.role == role) {
            match resolve(role, spec, md, conn.name)? {
                Some(var) => {
                    check(conn, spec, var)?;
                    out.push(Port {
                        role,
                        ours: conn.name,
                        theirs: var.name.clone(),
                        vr: var.vr,
                        dir: conn.dir,
                        kind: conn.kind,
                    });
                }
                None if conn.required => {
                    return Err(format!(
                        "{}: has no {} '{}' (required; map it in [fmus.{}_map])",
                        who(role, &spec.path),
                        conn.dir.name(),
                        conn.name,
                        role.name()
                    ))
                }
                None => {}
            }
        }
    }
    Ok(out)
}

/// The connections between the ports: equal our-names across roles, and EXTRA.
pub fn connections(ports: &[Port]) -> Vec<Connection> {
    let mut out = Vec::new();
    for to in ports.iter().filter(|p| p.dir == Dir::Input) {
        let from = ports
            .iter()
            .find(|p| p.dir == Dir::Output && p.role != to.role && p.ours == to.ours)
            .or_else(|| {
                EXTRA
                    .iter()
                    .find(|e| e.2 == to.role && e.3 == to.ours)
                    .and_then(|e| {
                        ports
                            .iter()
                            .find(|p| p.dir == Dir::Output && p.role == e.0 && p.ours == e.1)
                    })
            });
        if let Some(from) = from {
            out.push(Connection {
                from: from.clone(),
                to: to.clone(),
            });
        }
    }
    out
}
