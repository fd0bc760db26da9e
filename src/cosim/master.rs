//! The FMU loop: the scenario's FMUs loaded once, connected by our names
//! (connect.rs), instantiated per run, their parameters set in
//! initialization mode, and stepped with h = Ts under either master order
//! of SPEC 5, with the row semantics of eha_fmu.cosim:
//!
//! * Gauss-Seidel, controller first: per communication point t_k = k h each
//!   component in the order controller, load, plant takes its inputs from
//!   the latest outputs of the others, steps [t_k, t_k+1) and publishes its
//!   outputs; so the plant integrates with u_k.
//! * Jacobi: every component takes its inputs from the outputs at t_k, then
//!   all step; the plant integrates with the controller's previous output
//!   (before the first step: its output after initialisation).
//! * A load and the plant always exchange their values at t_k, whatever the
//!   order (the load port, as eha_fmu.cosim): the load steps from the
//!   plant's x_pos, x_vel at t_k and the plant from the load's f_ext at t_k.
//!
//! Row k holds t_k, the plant outputs at t_k and the controller outputs of
//! its step at t_k (closed_loop::COLUMNS; `u_applied` is what the plant
//! was given, `sample` is k, `fault` is not read: NaN). An output a foreign
//! FMU does not have is NaN in its column.

use super::connect::{connections, ports, ConnKind, Connection, Dir, FmuSet, Port, Role};
use super::library::{Fmu, Instance, Vr};
use super::parameters::{self, number, Value};
use crate::simulation::closed_loop::{Trace, COLUMNS};
use crate::simulation::scenario::MasterOrder;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

/// A scenario as the FMU engine reads it: the parameter sections stay
/// tables of the FMUs' variable names (ours, mapped, or theirs).
#[derive(Clone, Debug, PartialEq)]
pub struct FmuScenario {
    pub name: String,
    pub stop_time: f64,
    pub master: MasterOrder,
    pub fmus: FmuSet,
    /// [controller], [load], [plant]: name -> value, as written.
    pub params: BTreeMap<Role, toml::Table>,
    /// The communication step given by the caller (eha cosim --step): it
    /// overrides the rest (Engine::h).
    pub step: Option<f64>,
    /// The scenario's `step` key: a foreign controller's communication step.
    pub step_key: Option<f64>,
}

/// The FMU folder: EHA_FMU_DIR, else EHA_ROOT/fmu, else fmu/ of the
/// checkout this program was built in (the folder above it holding
/// Cargo.toml and modelDescription/), else of the current directory's.
pub fn default_fmu_dir() -> PathBuf {
    if let Some(d) = std::env::var_os("EHA_FMU_DIR") {
        return PathBuf::from(d);
    }
    if let Some(r) = std::env::var_os("EHA_ROOT") {
        return PathBuf::from(r).join("fmu");
    }
    let is_checkout =
        |p: &Path| p.join("Cargo.toml").is_file() && p.join("modelDescription").is_dir();
    let starts = [std::env::current_exe().ok(), std::env::current_dir().ok()];
    for s in starts.into_iter().flatten() {
        if let Some(root) = s.ancestors().find(|p| is_checkout(p)) {
            return root.join("fmu");
        }
    }
    PathBuf::from("fmu")
}

impl FmuScenario {
    /// Parse a scenario; `path` (its file) names it by default and is the
    /// folder [fmus] paths are relative to.
    pub fn parse(text: &str, path: Option<&Path>, fmu_dir: &Path) -> Result<FmuScenario, String> {
        FmuScenario::parse_with(text, path, None, fmu_dir)
    }

    /// `parse` with the folder relative [fmus] paths start from (default:
    /// the scenario file's, else the current directory).
    pub fn parse_with(
        text: &str,
        path: Option<&Path>,
        base_dir: Option<&Path>,
        fmu_dir: &Path,
    ) -> Result<FmuScenario, String> {
        let doc: toml::Table = text
            .parse()
            .map_err(|e| format!("scenario is not valid TOML: {e}"))?;
        for key in doc.keys() {
            if ![
                "name",
                "description",
                "stop_time",
                "controller",
                "plant",
                "load",
                "master",
                "report",
                "fmus",
                "step",
                "external_reference",
            ]
            .contains(&key.as_str())
            {
                return Err(format!("unknown scenario key '{key}'"));
            }
        }
        if doc.contains_key("external_reference") {
            return Err(
                "external_reference is not supported by the FMU loop (the native loop runs it)"
                    .into(),
            );
        }
        let name = match doc.get("name").and_then(|v| v.as_str()) {
            Some(n) => n.to_string(),
            None => path
                .and_then(|p| p.file_stem())
                .map_or("default".into(), |s| s.to_string_lossy().into_owned()),
        };
        let stop_time = match doc.get("stop_time") {
            None => 8.0,
            Some(v) => number(v).ok_or("stop_time must be a number")?,
        };
        if !(stop_time > 0.0 && stop_time.is_finite()) {
            return Err(format!("stop_time {stop_time} must be > 0"));
        }
        let master = match doc.get("master") {
            None => MasterOrder::GaussSeidel,
            Some(m) => MasterOrder::parse(m.as_str().ok_or("master must be a string")?)?,
        };
        let step_key = match doc.get("step") {
            None => None,
            Some(v) => Some(number(v).ok_or("step must be a number")?),
        };
        let base = match base_dir {
            Some(d) => d.to_path_buf(),
            None => path
                .and_then(|p| p.parent())
                .map_or_else(|| PathBuf::from("."), Path::to_path_buf),
        };
        let fmus = FmuSet::parse(doc.get("fmus"), &base, fmu_dir)?;
        let mut params = BTreeMap::new();
        for role in [Role::Controller, Role::Load, Role::Plant] {
            let t = match doc.get(role.name()) {
                None => toml::Table::new(),
                Some(v) => v
                    .as_table()
                    .ok_or_else(|| format!("[{}] must be a table", role.name()))?
                    .clone(),
            };
            if role == Role::Load && fmus.load.is_none() && !t.is_empty() {
                return Err("[load] sets parameters but [fmus] names no load FMU".into());
            }
            params.insert(role, t);
        }
        Ok(FmuScenario {
            name,
            stop_time,
            master,
            fmus,
            params,
            step: None,
            step_key,
        })
    }

    /// The communication step, as eha_fmu.cosim chooses it: the caller's
    /// (`step`), else our controller's Ts (its [controller] value, default
    /// 1 ms); a foreign controller's: the scenario's `step`, else
    /// `controller_default` (its DefaultExperiment stepSize), else 1 ms.
    pub fn communication_step(&self, controller_default: Option<f64>) -> Result<f64, String> {
        let h = if let Some(h) = self.step {
            h
        } else if self.fmus.controller.ours {
            match self.params[&Role::Controller].get("Ts") {
                Some(v) => number(v).ok_or("[controller] Ts must be a number")?,
                None => 1e-3,
            }
        } else if let Some(h) = self.step_key {
            h
        } else {
            controller_default.unwrap_or(1e-3)
        };
        if !(h > 0.0 && h.is_finite()) {
            return Err(format!("communication step {h} must be > 0"));
        }
        Ok(h)
    }

    pub fn load(path: &Path, fmu_dir: &Path) -> Result<FmuScenario, String> {
        let text = std::fs::read_to_string(path).map_err(|e| format!("{}: {e}", path.display()))?;
        FmuScenario::parse(&text, Some(path), fmu_dir)
            .map_err(|e| format!("{}: {e}", path.display()))
    }

    /// Load a scenario whose relative [fmus] paths are relative to
    /// `base_dir` instead of its file's folder (a campaign's base scenario
    /// copied to a temporary file: `eha campaign --base-dir`).
    pub fn load_in(path: &Path, base_dir: &Path, fmu_dir: &Path) -> Result<FmuScenario, String> {
        let text = std::fs::read_to_string(path).map_err(|e| format!("{}: {e}", path.display()))?;
        FmuScenario::parse_with(&text, Some(path), Some(base_dir), fmu_dir)
            .map_err(|e| format!("{}: {e}", path.display()))
    }
}

/// One component's parameter values, in the order the scenario gives them.
type Settings = Vec<(Vr, Value)>;

/// How a run ended other than normally.
#[derive(Clone, Debug, PartialEq)]
pub enum RunError {
    /// An FMU refused the parameters (setting them or exitInitializationMode).
    Refused(String),
    /// A step failed; the rows before it are kept.
    Diverged {
        step: usize,
        message: String,
        trace: Trace,
    },
    /// Anything else (an FMU that cannot be instantiated, ...).
    Error(String),
}

impl std::fmt::Display for RunError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            RunError::Refused(e) | RunError::Error(e) => write!(f, "{e}"),
            RunError::Diverged { message, .. } => write!(f, "{message}"),
        }
    }
}

/// The loop's FMUs, loaded and connected: run any number of scenarios that
/// name the same [fmus].
pub struct Engine {
    pub fmus: FmuSet,
    loaded: Vec<(Role, Fmu)>,
    pub ports: Vec<Port>,
    pub connections: Vec<Connection>,
}

/// One component during a run: its instance and where its values go.
struct Comp<'a> {
    role: Role,
    inst: Instance<'a>,
    out_real: Vec<Vr>,
    out_real_slot: Vec<usize>,
    out_bool: Vec<Vr>,
    out_bool_slot: Vec<usize>,
    in_real: Vec<Vr>,
    in_real_src: Vec<usize>,
    /// Per real input: taken from the values at t_k (the load port), not
    /// the latest.
    in_real_tk: Vec<bool>,
    in_bool: Vec<Vr>,
    in_bool_src: Vec<usize>,
    buf_real: Vec<f64>,
    buf_bool: Vec<bool>,
    /// The Boolean inputs as last set, and whether they have been set.
    last_bool: Vec<bool>,
    bool_set: bool,
}

impl Comp<'_> {
    #[inline]
    fn publish(&mut self, real: &mut [f64], boolean: &mut [bool]) -> Result<(), String> {
        if !self.out_real.is_empty() {
            let n = self.out_real.len();
            self.inst
                .get_real(&self.out_real, &mut self.buf_real[..n])?;
            for (&v, &s) in self.buf_real.iter().zip(&self.out_real_slot) {
                real[s] = v;
            }
        }
        if !self.out_bool.is_empty() {
            let n = self.out_bool.len();
            self.inst
                .get_boolean(&self.out_bool, &mut self.buf_bool[..n])?;
            for (&v, &s) in self.buf_bool.iter().zip(&self.out_bool_slot) {
                boolean[s] = v;
            }
        }
        Ok(())
    }

    /// Set the inputs from the slots. An input keeps the value last set
    /// (FMI 2.0 section 2.1.7, FMI 3.0 section 2.2.6), so a Boolean input
    /// whose value has not changed since is not set again (the valid
    /// flags: true for the whole of a fault-free run).
    #[inline]
    fn take(&mut self, real: &[f64], at_tk: &[f64], boolean: &[bool]) -> Result<(), String> {
        if !self.in_real.is_empty() {
            let n = self.in_real.len();
            for ((b, &s), &tk) in self
                .buf_real
                .iter_mut()
                .zip(&self.in_real_src)
                .zip(&self.in_real_tk)
            {
                *b = if tk { at_tk[s] } else { real[s] };
            }
            self.inst.set_real(&self.in_real, &self.buf_real[..n])?;
        }
        if !self.in_bool.is_empty() {
            let mut changed = !self.bool_set;
            for (b, &s) in self.last_bool.iter_mut().zip(&self.in_bool_src) {
                changed |= *b != boolean[s];
                *b = boolean[s];
            }
            if changed {
                let n = self.in_bool.len();
                self.inst.set_boolean(&self.in_bool, &self.last_bool[..n])?;
                self.bool_set = true;
            }
        }
        Ok(())
    }
}

impl Engine {
    /// Load every FMU of the set (unzip, read, dlopen) and check and
    /// connect their variables. Nothing is instantiated.
    pub fn load(fmus: &FmuSet) -> Result<Engine, String> {
        let mut loaded = Vec::new();
        for (role, spec) in fmus.roles() {
            let f = Fmu::load(&spec.path).map_err(|e| format!("{} FMU: {e}", role.name()))?;
            loaded.push((role, f));
        }
        let with_md: Vec<_> = fmus
            .roles()
            .into_iter()
            .zip(&loaded)
            .map(|((role, spec), (_, f))| (role, spec, &f.md))
            .collect();
        let ports = ports(&with_md)?;
        let connections = connections(&ports);
        Ok(Engine {
            fmus: fmus.clone(),
            loaded,
            ports,
            connections,
        })
    }

    fn fmu(&self, role: Role) -> Option<&Fmu> {
        self.loaded.iter().find(|(r, _)| *r == role).map(|(_, f)| f)
    }

    fn spec(&self, role: Role) -> &super::connect::FmuSpec {
        match role {
            Role::Controller => &self.fmus.controller,
            Role::Plant => &self.fmus.plant,
            Role::Load => self.fmus.load.as_ref().unwrap_or(&self.fmus.plant),
        }
    }

    /// The scenario's parameter values resolved to (value reference, value)
    /// per role: each name through the map, else the FMU's own; an unknown
    /// name or a value of the wrong type is an error naming it.
    fn parameters(&self, sc: &FmuScenario) -> Result<Vec<(Role, Settings)>, String> {
        let mut out = Vec::new();
        for (role, f) in &self.loaded {
            let values = parameters::resolve(*role, self.spec(*role), &f.md, sc.params.get(role))?;
            out.push((*role, values.into_iter().map(|(v, x)| (v.vr, x)).collect()));
        }
        Ok(out)
    }

    /// The communication step, as eha_fmu.cosim chooses it: the caller's
    /// (`step`), else our controller's Ts (its [controller] value, default
    /// 1 ms); a foreign controller's: the scenario's `step`, else its
    /// DefaultExperiment stepSize, else 1 ms.
    pub fn h(&self, sc: &FmuScenario) -> Result<f64, String> {
        sc.communication_step(self.fmu(Role::Controller).and_then(|f| f.md.default_step))
    }

    /// Check a scenario against the loaded FMUs without instantiating them.
    pub fn check_names(&self, sc: &FmuScenario) -> Result<(), String> {
        if sc.fmus != self.fmus {
            return Err("the scenario names other FMUs than the engine loaded".into());
        }
        self.h(sc)?;
        self.parameters(sc).map(|_| ())
    }

    /// Instantiate every component and initialise it with the scenario's
    /// parameters (components in the order controller, load, plant).
    fn instantiate(&self, sc: &FmuScenario) -> Result<Vec<Comp<'_>>, RunError> {
        let params = self.parameters(sc).map_err(RunError::Error)?;
        let (mut n_real, mut n_bool) = (0usize, 0usize);
        // slot of each output port
        let mut slot: Vec<Option<usize>> = Vec::with_capacity(self.ports.len());
        for p in &self.ports {
            slot.push(match (p.dir, p.kind) {
                (Dir::Output, ConnKind::Real) => {
                    n_real += 1;
                    Some(n_real - 1)
                }
                (Dir::Output, ConnKind::Boolean) => {
                    n_bool += 1;
                    Some(n_bool - 1)
                }
                _ => None,
            });
        }
        let _ = n_bool;
        let mut comps: Vec<Comp> = Vec::new();
        for (role, values) in params {
            let f = self
                .fmu(role)
                .ok_or_else(|| RunError::Error("no FMU".into()))?;
            let mut inst = f.instantiate(role.name()).map_err(RunError::Error)?;
            for (vr, v) in &values {
                let r = match *v {
                    Value::Real(x) => inst.set_real(&[*vr], &[x]),
                    Value::Integer(i) => inst.set_integer(&[*vr], &[i]),
                    Value::Boolean(b) => inst.set_boolean(&[*vr], &[b]),
                };
                r.map_err(RunError::Refused)?;
            }
            inst.exit_initialization_mode().map_err(RunError::Refused)?;
            let mut c = Comp {
                role,
                inst,
                out_real: Vec::new(),
                out_real_slot: Vec::new(),
                out_bool: Vec::new(),
                out_bool_slot: Vec::new(),
                in_real: Vec::new(),
                in_real_src: Vec::new(),
                in_real_tk: Vec::new(),
                in_bool: Vec::new(),
                in_bool_src: Vec::new(),
                buf_real: Vec::new(),
                buf_bool: Vec::new(),
                last_bool: Vec::new(),
                bool_set: false,
            };
            for (p, s) in self.ports.iter().zip(&slot) {
                if let (true, Some(s)) = (p.role == role, s) {
                    match p.kind {
                        ConnKind::Real => {
                            c.out_real.push(p.vr);
                            c.out_real_slot.push(*s);
                        }
                        ConnKind::Boolean => {
                            c.out_bool.push(p.vr);
                            c.out_bool_slot.push(*s);
                        }
                    }
                }
            }
            for conn in self.connections.iter().filter(|k| k.to.role == role) {
                let i = self.ports.iter().position(|p| *p == conn.from);
                let Some(s) = i.and_then(|i| slot[i]) else {
                    continue;
                };
                match conn.to.kind {
                    ConnKind::Real => {
                        c.in_real.push(conn.to.vr);
                        c.in_real_src.push(s);
                        c.in_real_tk
                            .push(conn.from.role == Role::Load || conn.to.role == Role::Load);
                    }
                    ConnKind::Boolean => {
                        c.in_bool.push(conn.to.vr);
                        c.in_bool_src.push(s);
                    }
                }
            }
            let nr = c.out_real.len().max(c.in_real.len());
            let nb = c.out_bool.len().max(c.in_bool.len());
            c.buf_real = vec![0.0; nr];
            c.buf_bool = vec![false; nb];
            c.last_bool = vec![false; c.in_bool.len()];
            comps.push(c);
        }
        Ok(comps)
    }

    /// The real slot of one of our outputs (None: the FMU does not have it).
    fn real_slot(&self, role: Role, ours: &str) -> Option<usize> {
        let mut n = 0;
        for p in &self.ports {
            if p.dir == Dir::Output && p.kind == ConnKind::Real {
                if p.role == role && p.ours == ours {
                    return Some(n);
                }
                n += 1;
            }
        }
        None
    }

    /// Validate the scenario's parameters as the FMUs do at initialisation,
    /// without running.
    pub fn check(&self, sc: &FmuScenario) -> Result<(), RunError> {
        self.instantiate(sc).map(|_| ())
    }

    /// Run the loop; `progress(k, n)` is called every n / 20 steps.
    pub fn run(
        &self,
        sc: &FmuScenario,
        mut progress: impl FnMut(usize, usize),
    ) -> Result<Trace, RunError> {
        if sc.fmus != self.fmus {
            return Err(RunError::Error(
                "the scenario names other FMUs than the engine loaded".into(),
            ));
        }
        let h = self.h(sc).map_err(RunError::Error)?;
        // samples in [0, stop_time): ceil(stop_time / h - 1e-9), as eha_fmu.cosim
        let n = (sc.stop_time / h - 1e-9).ceil() as usize;
        let mut comps = self.instantiate(sc)?;
        let n_real = self
            .ports
            .iter()
            .filter(|p| p.dir == Dir::Output && p.kind == ConnKind::Real)
            .count();
        let n_bool = self
            .ports
            .iter()
            .filter(|p| p.dir == Dir::Output && p.kind == ConnKind::Boolean)
            .count();
        // One slot more than the outputs: the NaN of a column no FMU fills.
        let (mut real, mut boolean) = (vec![f64::NAN; n_real + 1], vec![true; n_bool]);
        // The values at t_k, for the load port (copied at each step's start).
        let mut at_tk = vec![f64::NAN; n_real + 1];
        let none = n_real;
        // Row columns 1..17 (closed_loop::COLUMNS): the slot of the role's
        // output of that name.
        let mut cols = [none; 17];
        for (i, c) in COLUMNS[..17].iter().enumerate().skip(1) {
            let role = if matches!(*c, "x_pos" | "x_vel" | "x_acc" | "z_pos" | "z_vel") {
                Role::Plant
            } else {
                Role::Controller
            };
            cols[i] = self.real_slot(role, c).unwrap_or(none);
        }
        // What the plant's u is fed from.
        let u_src = self.real_slot(Role::Controller, "u").unwrap_or(none);
        for c in comps.iter_mut() {
            c.publish(&mut real, &mut boolean)
                .map_err(RunError::Error)?;
        }
        let jacobi = sc.master == MasterOrder::Jacobi;
        let mut trace = Trace {
            data: Vec::with_capacity(n * COLUMNS.len()),
        };
        let every = (n / 20).max(1);
        let mut row = [f64::NAN; 20];
        let mut countdown = 1; // progress at k = 0, every, 2 every, ...
        for k in 0..n {
            let t = k as f64 * h; // drift-free communication points
            row[0] = t;
            for i in 2..7 {
                row[i] = real[cols[i]]; // the plant's outputs at t_k
            }
            let mut u_applied = f64::NAN;
            at_tk.copy_from_slice(&real);
            let r: Result<(), String> = (|| {
                if jacobi {
                    for c in comps.iter_mut() {
                        c.take(&real, &at_tk, &boolean)?;
                    }
                    u_applied = real[u_src];
                    for c in comps.iter_mut() {
                        c.inst.do_step(t, h)?;
                    }
                    for c in comps.iter_mut() {
                        c.publish(&mut real, &mut boolean)?;
                    }
                } else {
                    for c in comps.iter_mut() {
                        c.take(&real, &at_tk, &boolean)?;
                        if c.role == Role::Plant {
                            u_applied = real[u_src];
                        }
                        c.inst.do_step(t, h)?;
                        c.publish(&mut real, &mut boolean)?;
                    }
                }
                Ok(())
            })();
            if let Err(e) = r {
                let why: Vec<String> = comps
                    .iter()
                    .map(|c| c.inst.errors())
                    .filter(|e| !e.is_empty())
                    .collect();
                return Err(RunError::Diverged {
                    step: k,
                    message: format!("step {k} at t = {t}: {e} {}", why.join("; "))
                        .trim_end()
                        .to_string(),
                    trace,
                });
            }
            row[1] = real[cols[1]];
            for i in 7..17 {
                row[i] = real[cols[i]]; // the controller's outputs of step k
            }
            row[17] = u_applied;
            row[18] = k as f64;
            row[19] = f64::NAN;
            trace.data.extend_from_slice(&row);
            countdown -= 1;
            if countdown == 0 {
                countdown = every;
                progress(k, n);
            }
        }
        Ok(trace)
    }

    /// The connections made, one per line.
    pub fn describe_connections(&self) -> String {
        self.connections
            .iter()
            .map(|c| c.to_string())
            .collect::<Vec<_>>()
            .join("\n")
    }
}
