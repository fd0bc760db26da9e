//! The FMI 3.0 FMUs through a third-party importer, the `fmi` crate's FMI
//! 3.0 support (dev-dependency feature `fmi3`): both FMUs packaged by this
//! test binary as FMI 3.0 (`fmu_package package-fmi 3`, binaries under
//! x86_64-linux) from the cdylib Cargo built for these tests, so `cargo
//! test` alone needs nothing built before; set every parameter of a scenario by name from
//! the imported modelDescription.xml, run the closed loop as a Gauss-Seidel
//! master, controller first, with h = Ts, and compare every output with the
//! library's native loop (and hence the FMI 2.0 loop of tests/fmi_crate.rs)
//! bit for bit.

use std::path::{Path, PathBuf};
use std::sync::OnceLock;

use eha::simulation::closed_loop::{run, COLUMNS};
use eha::simulation::scenario::Scenario;
use eha_fmu::params::{ParamTable, ParamValue};
use fmi::fmi3::import::Fmi3Import;
use fmi::fmi3::instance::InstanceCS;
use fmi::fmi3::{CoSimulation, Common, Fmi3Model, GetSet};
use fmi::traits::FmiImport;

const PLANT_OUT: [&str; 5] = ["x_pos", "x_vel", "x_acc", "z_pos", "z_vel"];
const CTRL_OUT: [&str; 11] = [
    "u", "xhat_pos", "xhat_vel", "xhat_acc", "ref_pos", "ref_vel", "ref_acc", "s", "k_pos",
    "k_vel", "k_acc",
];

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

/// Package both FMUs as FMI 3.0 from the library of this build, once per
/// test binary (the cdylib in target/<profile>/deps/, as tests/fmi_crate.rs).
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
        let dir = profile_dir.join("test-fmus3");
        let out = std::process::Command::new(&packager)
            .arg("package-fmi")
            .arg("3")
            .arg(&dir)
            .arg(format!("x86_64-linux={}", lib.display()))
            .output()
            .unwrap_or_else(|e| panic!("{}: {e}", packager.display()));
        assert!(
            out.status.success(),
            "fmu_package package-fmi 3 failed: {}",
            String::from_utf8_lossy(&out.stderr)
        );
        dir
    })
}

fn import(name: &str) -> Fmi3Import {
    let path = fmu_dir().join(format!("{name}.fmu"));
    assert!(path.exists(), "{} was not packaged", path.display());
    fmi::import::from_path::<Fmi3Import>(&path)
        .unwrap_or_else(|e| panic!("fmi crate cannot import {}: {e}", path.display()))
}

fn vrs(imp: &Fmi3Import, names: &[&str]) -> Vec<u32> {
    let md = imp.model_description();
    names
        .iter()
        .map(|n| {
            md.model_variables
                .iter_abstract()
                .find(|v| v.name() == *n)
                .unwrap_or_else(|| panic!("{}: no variable {n}", md.model_name))
                .value_reference()
        })
        .collect()
}

fn instantiate<T: ParamTable>(imp: &Fmi3Import, name: &str, cfg: &T) -> InstanceCS {
    let mut inst = imp
        .instantiate_cs(name, false, false, false, false, &[])
        .unwrap_or_else(|e| panic!("fmi3InstantiateCoSimulation({name}): {e}"));
    inst.enter_initialization_mode(None, 0.0, None)
        .unwrap_or_else(|e| panic!("{name}: enterInitializationMode: {e:?}"));
    for (i, spec) in T::specs().iter().enumerate() {
        let vr = vrs(imp, &[spec.name]);
        let r = match cfg.get(i) {
            Some(ParamValue::Real(x)) => inst.set_float64(&vr, &[x]),
            Some(ParamValue::Integer(x)) => inst.set_int32(&vr, &[x]),
            Some(ParamValue::Boolean(x)) => inst.set_boolean(&vr, &[x]),
            None => panic!("{name}: parameter {} has no value", spec.name),
        };
        r.unwrap_or_else(|e| panic!("{name}: set {}: {e:?}", spec.name));
    }
    inst.exit_initialization_mode()
        .unwrap_or_else(|e| panic!("{name}: exitInitializationMode: {e:?}"));
    inst
}

fn step(inst: &mut InstanceCS, t: f64, h: f64) {
    let (mut event, mut terminate, mut early, mut last) = (true, true, true, f64::NAN);
    inst.do_step(
        t,
        h,
        true,
        &mut event,
        &mut terminate,
        &mut early,
        &mut last,
    )
    .unwrap_or_else(|e| panic!("doStep at t = {t}: {e:?}"));
    assert!(!event && !terminate && !early);
    assert_eq!(last, t + h);
}

/// Append this check's outcome to target/compat/fmi3_crate.jsonl (the
/// compatibility records docs/compatibility.md is generated from).
fn record(check: &str, f: impl FnOnce()) {
    let r = std::panic::catch_unwind(std::panic::AssertUnwindSafe(f));
    let dir = root().join("target/compat");
    let _ = std::fs::create_dir_all(&dir);
    if let Ok(mut file) = std::fs::OpenOptions::new()
        .create(true)
        .append(true)
        .open(dir.join("fmi3_crate.jsonl"))
    {
        use std::io::Write;
        let _ = writeln!(
            file,
            "{{\"importer\": \"fmi crate\", \"importer_version\": \"0.8\", \"fmu\": \"both\", \"fmi_version\": \"3.0\", \"platform\": \"x86_64-linux\", \"check\": \"{check}\", \"outcome\": \"{}\", \"detail\": \"\"}}",
            if r.is_ok() { "pass" } else { "fail" }
        );
    }
    if let Err(e) = r {
        std::panic::resume_unwind(e)
    }
}

fn check_scenario(path: &Path) {
    let s = Scenario::load(path).expect("scenario");
    let native = run(&s, |_| {}).expect("native run");
    let ctrl_imp = import("EhaController");
    let plant_imp = import("EhaPlant");
    assert_eq!(ctrl_imp.model_description().fmi_version, "3.0");
    assert_eq!(
        ctrl_imp.model_description().instantiation_token,
        eha_fmu::fmi::guid(&eha_fmu::fmus::controller::INFO)
    );
    let mut ctrl = instantiate(&ctrl_imp, "controller", &s.controller);
    let mut plant = instantiate(&plant_imp, "plant", &s.plant);
    let z_in = vrs(&ctrl_imp, &["z_pos", "z_vel"]);
    let c_out = vrs(&ctrl_imp, &CTRL_OUT);
    let u_in = vrs(&plant_imp, &["u"]);
    let p_out = vrs(&plant_imp, &PLANT_OUT);
    let h = s.controller.ts;
    let n = s.samples();
    assert_eq!(n, native.rows());
    let (mut x, mut c) = ([0.0; 5], [0.0; 11]);
    for k in 0..n {
        let t = k as f64 * h;
        plant.get_float64(&p_out, &mut x).expect("plant getFloat64");
        ctrl.set_float64(&z_in, &x[3..5])
            .expect("controller setFloat64");
        step(&mut ctrl, t, h);
        ctrl.get_float64(&c_out, &mut c)
            .expect("controller getFloat64");
        plant.set_float64(&u_in, &c[..1]).expect("plant setFloat64");
        step(&mut plant, t, h);
        let mut row = [0.0; 17];
        row[0] = t;
        row[1] = c[0];
        row[2..7].copy_from_slice(&x);
        row[7..17].copy_from_slice(&c[1..]);
        for (j, (a, b)) in row.iter().zip(&native.row(k)[..17]).enumerate() {
            assert!(
                a.to_bits() == b.to_bits(),
                "{}: row {k}, column {}: fmi crate (FMI 3.0) {a:e} vs native {b:e}",
                s.name,
                COLUMNS[j]
            );
        }
    }
    ctrl.terminate().expect("controller terminate");
    plant.terminate().expect("plant terminate");
}

#[test]
fn default_scenario_through_the_fmi_crates_fmi3_importer_equals_the_native_loop() {
    record(
        "closed loop equals native loop bit for bit (default)",
        || check_scenario(&root().join("scenarios/default.toml")),
    );
}

#[test]
fn smcf_linear_through_the_fmi_crates_fmi3_importer_equals_the_native_loop() {
    record(
        "closed loop equals native loop bit for bit (smcf_linear)",
        || check_scenario(&root().join("scenarios/smcf_linear.toml")),
    );
}
