//! The two FMUs through a third-party importer, the `fmi` crate
//! (crates.io, feature `fmi2`): load EhaController.fmu and EhaPlant.fmu,
//! packaged by this test binary from the library Cargo just built (the
//! `fmu_package` packager, once per run, into target/<profile>/test-fmus/),
//! so a plain `cargo test` on a fresh clone tests the current code; set
//! every parameter of a scenario by name from the imported
//! modelDescription.xml, run the closed loop as a Gauss-Seidel master,
//! controller first (SPEC 5), with h = Ts, and compare every output with the
//! library's native loop bit for bit.

use std::path::{Path, PathBuf};
use std::sync::OnceLock;

use eha::simulation::closed_loop::{run, COLUMNS};
use eha::simulation::scenario::Scenario;
use eha_fmu::params::{ParamTable, ParamValue};
use fmi::fmi2::import::Fmi2Import;
use fmi::fmi2::instance::{CoSimulation, Common, InstanceCS};
use fmi::traits::FmiImport;

mod compat;

/// A cell of docs/compatibility.md: the `fmi` crate importing `fmu`.
fn cell<'a>(fmu: &'a str, check: &'a str, version: &'a str) -> compat::Cell<'a> {
    compat::Cell {
        importer: "fmi crate",
        importer_version: version,
        fmu,
        fmi_version: "2.0",
        platform: compat::fmi2_platform(),
        check,
    }
}

const PLANT_OUT: [&str; 5] = ["x_pos", "x_vel", "x_acc", "z_pos", "z_vel"];
const CTRL_OUT: [&str; 11] = [
    "u", "xhat_pos", "xhat_vel", "xhat_acc", "ref_pos", "ref_vel", "ref_acc", "s", "k_pos",
    "k_vel", "k_acc",
];

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

/// Package both FMUs from the library of this build, once per test binary:
/// `fmu_package package <lib> <dir>` with the cdylib Cargo built for these
/// tests (target/<profile>/deps/: the library target is compiled with all
/// its crate types, cdylib included; the copy in target/<profile>/ is only
/// refreshed by `cargo build`, so it may be stale).
fn fmu_dir() -> &'static Path {
    static DIR: OnceLock<PathBuf> = OnceLock::new();
    DIR.get_or_init(|| {
        let packager = PathBuf::from(env!("CARGO_BIN_EXE_fmu_package"));
        let profile_dir = packager.parent().expect("target/<profile>");
        let lib = profile_dir.join("deps").join(format!(
            "{}eha_fmu{}",
            std::env::consts::DLL_PREFIX,
            std::env::consts::DLL_SUFFIX
        ));
        assert!(
            lib.exists(),
            "{} missing: Cargo builds the cdylib with the tests",
            lib.display()
        );
        let dir = profile_dir.join("test-fmus");
        let out = std::process::Command::new(&packager)
            .arg("package")
            .arg(&lib)
            .arg(&dir)
            .output()
            .unwrap_or_else(|e| panic!("{}: {e}", packager.display()));
        assert!(
            out.status.success(),
            "fmu_package package failed: {}",
            String::from_utf8_lossy(&out.stderr)
        );
        dir
    })
}

fn import(name: &str) -> Fmi2Import {
    let path = fmu_dir().join(format!("{name}.fmu"));
    assert!(path.exists(), "{} was not packaged", path.display());
    fmi::import::from_path::<Fmi2Import>(&path)
        .unwrap_or_else(|e| panic!("fmi crate cannot import {}: {e}", path.display()))
}

/// Value references by name, from the modelDescription.xml the importer parsed.
fn vrs(imp: &Fmi2Import, names: &[&str]) -> Vec<u32> {
    let md = imp.model_description();
    names
        .iter()
        .map(|n| {
            md.model_variable_by_name(n)
                .unwrap_or_else(|e| panic!("{}: {e}", md.model_name))
                .value_reference
        })
        .collect()
}

/// Instantiate, set up at t = 0, and set every parameter of `cfg` in
/// initialization mode; returns the instance still in initialization mode.
fn instantiate<T: ParamTable>(imp: &Fmi2Import, name: &str, cfg: &T) -> InstanceCS {
    let mut inst = imp
        .instantiate_cs(name, false, false)
        .unwrap_or_else(|e| panic!("fmi2Instantiate({name}): {e}"));
    inst.setup_experiment(None, 0.0, None)
        .unwrap_or_else(|e| panic!("{name}: setupExperiment: {e}"));
    inst.enter_initialization_mode()
        .unwrap_or_else(|e| panic!("{name}: enterInitializationMode: {e}"));
    for (i, spec) in T::specs().iter().enumerate() {
        let vr = vrs(imp, &[spec.name]);
        let r = match cfg.get(i) {
            Some(ParamValue::Real(x)) => inst.set_real(&vr, &[x]),
            Some(ParamValue::Integer(x)) => inst.set_integer(&vr, &[x]),
            Some(ParamValue::Boolean(x)) => inst.set_boolean(&vr, &[x as i32]),
            None => panic!("{name}: parameter {} has no value", spec.name),
        };
        r.unwrap_or_else(|e| panic!("{name}: set {}: {e}", spec.name));
    }
    inst
}

/// The co-simulation through the `fmi` crate; rows as in `closed_loop::run`
/// (its first 17 columns: time, u, plant outputs, controller outputs).
fn cosimulate(s: &Scenario) -> Vec<[f64; 17]> {
    let ctrl_imp = import("EhaController");
    let plant_imp = import("EhaPlant");
    assert_eq!(ctrl_imp.model_description().fmi_version, "2.0");
    let mut ctrl = instantiate(&ctrl_imp, "controller", &s.controller);
    let mut plant = instantiate(&plant_imp, "plant", &s.plant);
    ctrl.exit_initialization_mode()
        .unwrap_or_else(|e| panic!("controller: exit initialization: {e}"));
    plant
        .exit_initialization_mode()
        .unwrap_or_else(|e| panic!("plant: exit initialization: {e}"));

    let z_in = vrs(&ctrl_imp, &["z_pos", "z_vel"]);
    let c_out = vrs(&ctrl_imp, &CTRL_OUT);
    let u_in = vrs(&plant_imp, &["u"]);
    let p_out = vrs(&plant_imp, &PLANT_OUT);

    let h = s.controller.ts;
    let n = s.samples();
    let mut rows = Vec::with_capacity(n);
    let mut x = [0.0; 5];
    let mut c = [0.0; 11];
    for k in 0..n {
        let t = k as f64 * h; // drift-free communication points
        plant.get_real(&p_out, &mut x).expect("plant getReal");
        ctrl.set_real(&z_in, &x[3..5]).expect("controller setReal");
        ctrl.do_step(t, h, true)
            .unwrap_or_else(|e| panic!("controller doStep at t = {t}: {e}"));
        ctrl.get_real(&c_out, &mut c).expect("controller getReal");
        plant.set_real(&u_in, &c[..1]).expect("plant setReal");
        plant
            .do_step(t, h, true)
            .unwrap_or_else(|e| panic!("plant doStep at t = {t}: {e}"));
        let mut row = [0.0; 17];
        row[0] = t;
        row[1] = c[0];
        row[2..7].copy_from_slice(&x);
        row[7..17].copy_from_slice(&c[1..]);
        rows.push(row);
    }
    assert!(!ctrl.terminated().expect("fmi2Terminated"));
    ctrl.terminate().expect("controller terminate");
    plant.terminate().expect("plant terminate");
    rows
}

fn check_scenario(path: &Path) {
    let s = Scenario::load(path).expect("scenario");
    let native = run(&s, |_| {}).expect("native run");
    let rows = cosimulate(&s);
    assert_eq!(rows.len(), native.rows());
    assert_eq!(rows.len(), 8000, "h = Ts = 1e-3 for 8 s");
    assert_eq!(&COLUMNS[..3], &["time", "u", "x_pos"]);
    for (k, row) in rows.iter().enumerate() {
        let want = &native.row(k)[..17];
        for (j, (a, b)) in row.iter().zip(want).enumerate() {
            assert!(
                a.to_bits() == b.to_bits(),
                "{}: row {k}, column {}: fmi crate {a:e} vs native {b:e}",
                s.name,
                COLUMNS[j]
            );
        }
    }
    // The loop actually tracks: not a trivially equal pair of zeros.
    let u_max = rows.iter().map(|r| r[1].abs()).fold(0.0, f64::max);
    let err_max = rows
        .iter()
        .map(|r| (r[10] - r[2]).abs())
        .fold(0.0, f64::max);
    assert!(
        u_max > 1.0 && err_max < 5e-4,
        "u_max {u_max}, err_max {err_max}"
    );
}

#[test]
fn default_scenario_through_the_fmi_crate_equals_the_native_loop() {
    let v = compat::locked_version("fmi");
    compat::record(
        "fmi_crate-default_scenario",
        &cell(
            "both",
            "closed loop (scenarios/default.toml, h = Ts, 8000 steps) equals the native loop bit for bit",
            &v,
        ),
        || check_scenario(&root().join("scenarios/default.toml")),
    );
}

#[test]
fn smcf_linear_through_the_fmi_crate_equals_the_native_loop() {
    let v = compat::locked_version("fmi");
    compat::record(
        "fmi_crate-smcf_linear",
        &cell(
            "both",
            "closed loop (scenarios/smcf_linear.toml, h = Ts, 8000 steps) equals the native loop bit for bit",
            &v,
        ),
        || check_scenario(&root().join("scenarios/smcf_linear.toml")),
    );
}

#[test]
fn the_imported_descriptions_name_our_models() {
    let v = compat::locked_version("fmi");
    compat::record(
        "fmi_crate-descriptions",
        &cell(
            "both",
            "modelDescription.xml parsed: names, GUIDs, every value reference; fmi2GetVersion",
            &v,
        ),
        imported_descriptions_name_our_models,
    );
}

fn imported_descriptions_name_our_models() {
    let c = import("EhaController");
    let p = import("EhaPlant");
    let cm = c.model_description();
    let pm = p.model_description();
    assert_eq!(cm.model_name, "EhaController");
    assert_eq!(pm.model_name, "EhaPlant");
    assert_ne!(cm.guid, pm.guid);
    assert_eq!(
        cm.co_simulation
            .as_ref()
            .map(|cs| cs.model_identifier.as_str()),
        Some("EhaController")
    );
    // Every variable of the library's tables, as the importer parsed it.
    for (md, info) in [
        (cm, &eha_fmu::fmus::controller::INFO),
        (pm, &eha_fmu::fmus::plant::INFO),
    ] {
        let table = (info.variables)();
        assert_eq!(md.model_variables.variables.len(), table.len());
        for v in table {
            let sv = md
                .model_variable_by_name(&v.name)
                .unwrap_or_else(|e| panic!("{}: {e}", info.model_name));
            assert_eq!(sv.value_reference, v.vr, "{}", v.name);
        }
    }
    // One instance through the importer's own version query.
    let inst = c
        .instantiate_cs("probe", false, false)
        .expect("instantiate");
    assert_eq!(inst.get_version(), "2.0");
}
