//! The FMI 3.0 FMUs through a third-party importer, the `fmi` crate's FMI
//! 3.0 support (dev-dependency feature `fmi3`): load fmu/fmi3/*.fmu (built
//! by scripts/build_fmus.sh), set every parameter of a scenario by name from
//! the imported modelDescription.xml, run the closed loop as a Gauss-Seidel
//! master, controller first, with h = Ts, and compare every output with the
//! library's native loop (and hence the FMI 2.0 loop of tests/fmi_crate.rs)
//! bit for bit.

use std::path::{Path, PathBuf};

use eha_fmu::params::{ParamTable, ParamValue};
use eha_fmu::simulation::closed_loop::{run, COLUMNS};
use eha_fmu::simulation::scenario::Scenario;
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

fn import(name: &str) -> Fmi3Import {
    let path = root().join("fmu/fmi3").join(format!("{name}.fmu"));
    assert!(
        path.exists(),
        "{} missing: run scripts/build_fmus.sh before cargo test",
        path.display()
    );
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
    let dir = root().join("target/compat");
    let _ = std::fs::create_dir_all(&dir);
    let line = format!(
        "{{\"importer\": \"fmi crate\", \"importer_version\": \"0.8\", \"fmu\": \"both\", \"fmi_version\": \"3.0\", \"platform\": \"x86_64-linux\", \"check\": \"closed loop equals native loop bit for bit ({})\", \"outcome\": \"pass\", \"detail\": \"{n} steps\"}}\n",
        s.name
    );
    use std::io::Write;
    if let Ok(mut f) = std::fs::OpenOptions::new()
        .create(true)
        .append(true)
        .open(dir.join("fmi3_crate.jsonl"))
    {
        let _ = f.write_all(line.as_bytes());
    }
}

#[test]
fn default_scenario_through_the_fmi_crates_fmi3_importer_equals_the_native_loop() {
    check_scenario(&root().join("scenarios/default.toml"));
}

#[test]
fn smcf_linear_through_the_fmi_crates_fmi3_importer_equals_the_native_loop() {
    check_scenario(&root().join("scenarios/smcf_linear.toml"));
}
