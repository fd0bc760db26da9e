//! The Rust FMU engine (src/cosim/) on FMUs packaged from this build: our
//! two FMUs in the loop equal the native closed loop bit for bit (FMI 2.0
//! and FMI 3.0, both master orders); the foreign plant of tests/foreign/
//! (plain C, its own names and units) runs with our controller, in the loop
//! and in a campaign; and every mismatch the checks look for is refused
//! before anything runs, naming what is wrong.

use eha::cosim::campaign::{execute, parse_batch};
use eha::cosim::{Engine, FmuScenario, RunError};
use eha::simulation::campaign::Status;
use eha::simulation::closed_loop::{run, Trace};
use eha::simulation::metrics::Metrics;
use eha::simulation::scenario::{MasterOrder, Scenario};
use std::path::{Path, PathBuf};
use std::sync::OnceLock;

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

/// Our FMUs packaged from the cdylib of this build (as tests/fmi_crate.rs
/// does): DIR/*.fmu (FMI 2.0) and DIR/fmi3/*.fmu (FMI 3.0).
fn fmu_dir() -> &'static Path {
    static DIR: OnceLock<PathBuf> = OnceLock::new();
    DIR.get_or_init(|| {
        let packager = PathBuf::from(env!("CARGO_BIN_EXE_fmu_package"));
        let profile = packager.parent().expect("target/<profile>");
        let lib = profile.join("deps").join(format!(
            "{}eha_fmu{}",
            std::env::consts::DLL_PREFIX,
            std::env::consts::DLL_SUFFIX
        ));
        let dir = profile.join("engine-test-fmus");
        let folder3 = format!("x86_64-linux={}", lib.display());
        for args in [
            vec![
                "package".to_string(),
                lib.display().to_string(),
                dir.display().to_string(),
            ],
            vec![
                "package-fmi".to_string(),
                "3".to_string(),
                dir.join("fmi3").display().to_string(),
                folder3,
            ],
        ] {
            let out = std::process::Command::new(&packager)
                .args(&args)
                .output()
                .expect("fmu_package");
            assert!(
                out.status.success(),
                "fmu_package {args:?}: {}",
                String::from_utf8_lossy(&out.stderr)
            );
        }
        dir
    })
}

/// The foreign test FMUs, built as tests/foreign/build.py builds them:
/// foreign_plant.c compiled with gcc and zipped with ForeignPlant.xml
/// (Co-Simulation) and ForeignPlantME.xml (Model Exchange only), and
/// foreign_plant3.c with ForeignPlant3.xml (FMI 3.0), into target/foreign/.
fn foreign() -> &'static (PathBuf, PathBuf, PathBuf) {
    static F: OnceLock<(PathBuf, PathBuf, PathBuf)> = OnceLock::new();
    F.get_or_init(|| {
        let src = root().join("tests/foreign");
        let out = root().join("target/foreign");
        std::fs::create_dir_all(&out).unwrap();
        let compile = |c: &str| {
            let lib = out.join(format!("{c}-rust-{}.so", std::process::id()));
            let st = std::process::Command::new("gcc")
                .args(["-O2", "-shared", "-fPIC", "-fvisibility=hidden", "-o"])
                .arg(&lib)
                .arg(src.join(c))
                .arg("-lm")
                .status()
                .expect("gcc");
            assert!(st.success(), "gcc {c} failed");
            let so = std::fs::read(&lib).unwrap();
            let _ = std::fs::remove_file(&lib);
            so
        };
        let (so2, so3) = (compile("foreign_plant.c"), compile("foreign_plant3.c"));
        let zip = |xml: &str, name: &str, inside: &str, so: &[u8]| {
            let part = out.join(format!("{name}.{}.part", std::process::id()));
            let mut z = zip::ZipWriter::new(std::fs::File::create(&part).unwrap());
            let opt = zip::write::SimpleFileOptions::default();
            use std::io::Write;
            z.start_file("modelDescription.xml", opt).unwrap();
            z.write_all(&std::fs::read(src.join(xml)).unwrap()).unwrap();
            z.start_file(inside, opt).unwrap();
            z.write_all(so).unwrap();
            z.finish().unwrap();
            let p = out.join(name);
            std::fs::rename(&part, &p).unwrap();
            p
        };
        let v2 = "binaries/linux64/ForeignPlant.so";
        (
            zip("ForeignPlant.xml", "ForeignPlant.fmu", v2, &so2),
            zip("ForeignPlantME.xml", "ForeignPlantME.fmu", v2, &so2),
            zip(
                "ForeignPlant3.xml",
                "ForeignPlant3.fmu",
                "binaries/x86_64-linux/ForeignPlant3.so",
                &so3,
            ),
        )
    })
}

fn scenario_text(name: &str) -> String {
    std::fs::read_to_string(root().join(format!("scenarios/{name}.toml"))).unwrap()
}

fn fmu_scenario(text: &str, dir: &Path, master: MasterOrder) -> FmuScenario {
    let mut s = FmuScenario::parse(text, Some(&root().join("scenarios/x.toml")), dir).unwrap();
    s.master = master;
    s
}

/// The 17 columns eha_fmu.cosim reads of a trace.
fn cosim_columns(t: &Trace) -> Vec<[u64; 17]> {
    (0..t.rows())
        .map(|k| {
            let mut r = [0u64; 17];
            for (i, x) in t.row(k)[..17].iter().enumerate() {
                r[i] = x.to_bits();
            }
            r
        })
        .collect()
}

/// Every value of a trace as its bits (the fault column is NaN).
fn bits(t: &Trace) -> Vec<u64> {
    t.data.iter().map(|x| x.to_bits()).collect()
}

#[test]
fn our_fmus_equal_the_native_loop_bit_for_bit() {
    for (dir, version) in [
        (fmu_dir().to_path_buf(), "2.0"),
        (fmu_dir().join("fmi3"), "3.0"),
    ] {
        for name in ["default", "smcf_linear"] {
            let text = scenario_text(name);
            for master in [MasterOrder::GaussSeidel, MasterOrder::Jacobi] {
                let sc = fmu_scenario(&text, &dir, master);
                let engine = Engine::load(&sc.fmus).unwrap();
                let fmu = engine.run(&sc, |_, _| {}).unwrap();
                let mut native = Scenario::parse(&text).unwrap();
                native.master = master;
                let native = run(&native, |_| {}).unwrap();
                assert_eq!(fmu.rows(), native.rows());
                let (a, b) = (cosim_columns(&fmu), cosim_columns(&native));
                let first = a.iter().zip(&b).position(|(x, y)| x != y);
                assert_eq!(
                    first,
                    None,
                    "FMI {version} {name} {}: first different row",
                    master.name()
                );
                // u_applied: u_k (Gauss-Seidel) or u_{k-1} (Jacobi)
                let (ua, ub) = (fmu.column("u_applied"), native.column("u_applied"));
                assert_eq!(ua, ub, "FMI {version} {name} {} u_applied", master.name());
                assert_eq!(Metrics::of(&fmu), Metrics::of(&native));
            }
        }
    }
}

#[test]
fn a_campaign_batch_equals_the_native_batch() {
    let batch = |extra: &str| {
        format!(
            "base = \"{}\"\n[[run]]\nid = 0\nstop_time = 0.5\nplant = {{ model = 2, param_set = 0, b = 12.0 }}\n\
             [[run]]\nid = 1\nstop_time = 0.5\nmaster = \"jacobi\"\nplant = {{ model = 2, param_set = 0, a2 = 40000.0 }}\n\
             [[run]]\nid = 2\nstop_time = 0.5\nplant = {{ mass = -1.0 }}\n{extra}",
            root().join("scenarios/default.toml").display()
        )
    };
    let runs = parse_batch(&batch(""), fmu_dir(), None).unwrap();
    let engine = Engine::load(&runs[0].scenario.fmus).unwrap();
    let native =
        eha::simulation::campaign::parse_batch(&batch(""), |p| Scenario::load(Path::new(p)))
            .unwrap();
    for (r, n) in runs.iter().zip(&native) {
        let a = execute(&engine, r, false);
        let b = eha::simulation::campaign::execute(n, false);
        assert_eq!(a.status, b.status, "run {}: {}", r.id, a.message);
        assert_eq!(a.metrics, b.metrics, "run {}", r.id);
        assert_eq!(a.samples, b.samples);
    }
    let refused = execute(&engine, &runs[2], false);
    assert_eq!(refused.status, Status::Refused);
    assert!(refused.message.contains("mass"), "{}", refused.message);
    assert_eq!(execute(&engine, &runs[2], true).status, Status::Refused);
    // an unknown name is an error of the batch's check, before any run
    let bad = parse_batch(
        &batch("[[run]]\nid = 3\nplant = { nope = 1.0 }\n"),
        fmu_dir(),
        None,
    )
    .unwrap();
    let e = engine.check_names(&bad[3].scenario).unwrap_err();
    assert!(e.contains("nope") && e.contains("plant"), "{e}");
    let e = parse_batch(&batch("[[run]]\nid = 4\nspeed = 1\n"), fmu_dir(), None).unwrap_err();
    assert!(e.contains("run 4") && e.contains("speed"), "{e}");
}

const FOREIGN_MAP: &str = "[fmus.plant_map]\nu = \"pump_speed\"\nx_pos = \"rod.position\"\n\
    x_vel = \"rod.velocity\"\nx_acc = \"rod.acceleration\"\nz_pos = \"rod.position\"\n\
    z_vel = \"rod.velocity\"\nz_pos_valid = \"sensor.ok\"\n";

/// smcf_linear's controller on the foreign plant (the same linear EHA).
fn foreign_scenario(plant: &Path, map: &str, plant_params: &str) -> String {
    let ctrl = scenario_text("smcf_linear")
        .split("[plant]")
        .next()
        .unwrap()
        .replace("stop_time = 8.0", "stop_time = 1.0");
    format!(
        "{ctrl}\n[plant]\n{plant_params}\n[fmus]\nplant = \"{}\"\ncontroller = \"{}\"\n{map}",
        plant.display(),
        fmu_dir().join("EhaController.fmu").display()
    )
}

fn load_err(text: &str) -> String {
    let sc = match FmuScenario::parse(text, None, fmu_dir()) {
        Ok(s) => s,
        Err(e) => return e,
    };
    match Engine::load(&sc.fmus) {
        Ok(e) => e.check_names(&sc).expect_err("must be refused"),
        Err(e) => e,
    }
}

#[test]
fn the_foreign_plant_runs_with_our_controller() {
    let (cs, _, _) = foreign();
    let sc = FmuScenario::parse(
        &foreign_scenario(cs, FOREIGN_MAP, "substeps = 4"),
        None,
        fmu_dir(),
    )
    .unwrap();
    let engine = Engine::load(&sc.fmus).unwrap();
    let made: Vec<String> = engine.connections.iter().map(|c| c.to_string()).collect();
    assert!(
        made.contains(&"controller.u (u) -> plant.u (pump_speed)".to_string()),
        "{made:?}"
    );
    assert!(
        made.contains(&"plant.x_acc (rod.acceleration) -> controller.z_acc (z_acc)".to_string())
    );
    assert!(made.contains(
        &"plant.z_pos_valid (sensor.ok) -> controller.z_pos_valid (z_pos_valid)".to_string()
    ));
    // the foreign plant has no z_vel_valid: that input keeps its start value
    assert!(!made.iter().any(|c| c.contains("z_vel_valid")), "{made:?}");
    for master in [MasterOrder::GaussSeidel, MasterOrder::Jacobi] {
        let mut s = sc.clone();
        s.master = master;
        let t = engine.run(&s, |_, _| {}).unwrap();
        assert_eq!(t.rows(), 1000);
        // no noise on the foreign sensor: z is x exactly
        assert_eq!(t.column("z_pos"), t.column("x_pos"));
        let m = Metrics::of(&t);
        assert!(m.tracking_max[0] < 1e-3, "{} {m:?}", master.name());
        // the same run again gives the same bits (fresh instances per run)
        assert_eq!(bits(&engine.run(&s, |_, _| {}).unwrap()), bits(&t));
    }
    // Jacobi's one-step delay changes the trajectory
    let mut j = sc.clone();
    j.master = MasterOrder::Jacobi;
    assert_ne!(
        engine.run(&j, |_, _| {}).unwrap(),
        engine.run(&sc, |_, _| {}).unwrap()
    );
    // a parameter the FMU refuses at initialisation: refused, naming why
    let mut bad = sc.clone();
    bad.params
        .get_mut(&eha::cosim::connect::Role::Plant)
        .unwrap()
        .insert("substeps".into(), toml::Value::Integer(0));
    match engine.run(&bad, |_, _| {}) {
        Err(RunError::Refused(e)) => assert!(e.contains("substeps"), "{e}"),
        other => panic!("{other:?}"),
    }
}

#[test]
fn the_fmi3_foreign_plant_equals_the_fmi2_one() {
    let (cs, _, cs3) = foreign();
    let run_on = |plant: &Path, master: MasterOrder| {
        let mut sc = FmuScenario::parse(
            &foreign_scenario(plant, FOREIGN_MAP, "substeps = 3"),
            None,
            fmu_dir(),
        )
        .unwrap();
        sc.master = master;
        let engine = Engine::load(&sc.fmus).unwrap();
        // rod.acceleration's unit comes from its declared type (m/s2) in 3.0
        let acc = engine.ports.iter().find(|p| p.ours == "x_acc").unwrap();
        assert_eq!(acc.theirs, "rod.acceleration");
        bits(&engine.run(&sc, |_, _| {}).unwrap())
    };
    for master in [MasterOrder::GaussSeidel, MasterOrder::Jacobi] {
        assert_eq!(run_on(cs, master), run_on(cs3, master), "{}", master.name());
    }
    // its mm variable is refused for our m as in 2.0
    let e = load_err(&foreign_scenario(
        cs3,
        &FOREIGN_MAP.replace("x_pos = \"rod.position\"", "x_pos = \"rod.position_mm\""),
        "",
    ));
    assert!(
        e.contains("unit mm") && e.contains("ForeignPlant3.fmu"),
        "{e}"
    );
}

#[test]
fn a_campaign_runs_on_the_foreign_plant() {
    let (cs, _, _) = foreign();
    let dir = root().join("target/foreign");
    let base = dir.join(format!("campaign_base_{}.toml", std::process::id()));
    std::fs::write(&base, foreign_scenario(cs, FOREIGN_MAP, "")).unwrap();
    let batch = format!(
        "base = \"{}\"\n[[run]]\nid = 0\nplant = {{ gain = 12.0 }}\n[[run]]\nid = 1\nmaster = \"jacobi\"\n\
         plant = {{ omega_n2 = 40000.0, substeps = 2 }}\n[[run]]\nid = 2\nplant = {{ substeps = 0 }}\n\
         [[run]]\nid = 3\nstop_time = 0.2\ncontroller = {{ smc_kc = 20.0 }}\n",
        base.display()
    );
    let runs = parse_batch(&batch, fmu_dir(), None).unwrap();
    let _ = std::fs::remove_file(&base);
    let engine = Engine::load(&runs[0].scenario.fmus).unwrap();
    for r in &runs {
        engine.check_names(&r.scenario).unwrap();
    }
    let o: Vec<_> = runs.iter().map(|r| execute(&engine, r, false)).collect();
    assert_eq!(o[0].status, Status::Ok, "{}", o[0].message);
    assert_eq!(o[1].status, Status::Ok, "{}", o[1].message);
    assert_eq!(o[2].status, Status::Refused);
    assert!(o[2].message.contains("substeps"), "{}", o[2].message);
    assert_eq!((o[3].status.clone(), o[3].samples), (Status::Ok, 200));
    assert_ne!(o[0].metrics, o[1].metrics);
    assert!(o[0].to_json().starts_with("{\"id\": 0, \"status\": \"ok\""));
}

#[test]
fn every_mismatch_is_refused_naming_it() {
    let (cs, me, _) = foreign();
    let path = cs.display().to_string();
    let with = |from: &str, to: &str| foreign_scenario(cs, &FOREIGN_MAP.replace(from, to), "");
    // a mapped name the FMU does not have
    let e = load_err(&with("u = \"pump_speed\"", "u = \"pump_sped\""));
    assert!(
        e.contains("plant") && e.contains(&path) && e.contains("'u'") && e.contains("pump_sped"),
        "{e}"
    );
    // causality: our input u mapped to their output
    let e = load_err(&with("u = \"pump_speed\"", "u = \"rod.velocity\""));
    assert!(
        e.contains("'u'") && e.contains("rod.velocity") && e.contains("causality is output"),
        "{e}"
    );
    // type: our Real x_vel mapped to their Boolean
    let e = load_err(&with("x_vel = \"rod.velocity\"", "x_vel = \"sensor.ok\""));
    assert!(
        e.contains("x_vel")
            && e.contains("sensor.ok")
            && e.contains("Real/Float64")
            && e.contains("Boolean"),
        "{e}"
    );
    // type: our Boolean z_pos_valid mapped to their Integer
    let e = load_err(&with(
        "z_pos_valid = \"sensor.ok\"",
        "z_pos_valid = \"steps\"",
    ));
    assert!(
        e.contains("z_pos_valid") && e.contains("steps") && e.contains("Integer/Int32"),
        "{e}"
    );
    // unit: their mm for our m, no silent conversion
    let e = load_err(&with(
        "x_pos = \"rod.position\"",
        "x_pos = \"rod.position_mm\"",
    ));
    assert!(
        e.contains("x_pos")
            && e.contains("rod.position_mm")
            && e.contains("unit m")
            && e.contains("unit mm"),
        "{e}"
    );
    // a required connector missing: no map for u, and no variable "u"
    let e = load_err(&with("u = \"pump_speed\"\n", ""));
    assert!(
        e.contains("'u'") && e.contains("required") && e.contains(&path),
        "{e}"
    );
    // not Co-Simulation
    let e = load_err(&foreign_scenario(me, FOREIGN_MAP, ""));
    assert!(
        e.contains("Co-Simulation") && e.contains("ForeignPlantME.fmu") && e.contains("plant"),
        "{e}"
    );
    // a parameter the FMU does not have
    let e = load_err(&foreign_scenario(cs, FOREIGN_MAP, "model = 1"));
    assert!(
        e.contains("[plant] model") && e.contains("'model'") && e.contains(&path),
        "{e}"
    );
    // a parameter of the wrong type
    let e = load_err(&foreign_scenario(cs, FOREIGN_MAP, "substeps = 2.5"));
    assert!(e.contains("substeps") && e.contains("Integer"), "{e}");
    // an output is not a parameter
    let e = load_err(&foreign_scenario(cs, FOREIGN_MAP, "steps = 3"));
    assert!(
        e.contains("'steps'") && e.contains("causality output"),
        "{e}"
    );
    // a parameter through the map: our name for their variable
    let ok = foreign_scenario(
        cs,
        &format!("{FOREIGN_MAP}rk_steps = \"substeps\"\n"),
        "rk_steps = 3",
    );
    let sc = FmuScenario::parse(&ok, None, fmu_dir()).unwrap();
    Engine::load(&sc.fmus).unwrap().check_names(&sc).unwrap();
    // a file that is not there, and unknown [fmus] keys
    let e = load_err(&foreign_scenario(
        Path::new("/nonexistent/Plant.fmu"),
        FOREIGN_MAP,
        "",
    ));
    assert!(e.contains("/nonexistent/Plant.fmu"), "{e}");
    let e = load_err(
        &format!("{}\nplants = \"x\"\n", foreign_scenario(cs, "", ""))
            .replace("[fmus]\n", "[fmus]\nplants = \"y\"\n"),
    );
    assert!(e.contains("plants"), "{e}");
}

/// The SSP packager (ssp::scenario) refuses every scenario the engine
/// refuses, with the engine's message (both read the scenario from a file,
/// as `fmu_package ssp-scenario` and `eha cosim` do), and writes nothing.
#[test]
fn the_ssp_packager_refuses_what_the_engine_refuses_in_its_words() {
    let (cs, me, cs3) = foreign();
    let with = |from: &str, to: &str| foreign_scenario(cs, &FOREIGN_MAP.replace(from, to), "");
    let cases = [
        with("u = \"pump_speed\"", "u = \"pump_sped\""),
        with("u = \"pump_speed\"", "u = \"rod.velocity\""),
        with("x_vel = \"rod.velocity\"", "x_vel = \"sensor.ok\""),
        with("z_pos_valid = \"sensor.ok\"", "z_pos_valid = \"steps\""),
        with("x_pos = \"rod.position\"", "x_pos = \"rod.position_mm\""),
        foreign_scenario(
            cs3,
            &FOREIGN_MAP.replace("x_pos = \"rod.position\"", "x_pos = \"rod.position_mm\""),
            "",
        ),
        with("u = \"pump_speed\"\n", ""),
        foreign_scenario(me, FOREIGN_MAP, ""),
        foreign_scenario(cs, FOREIGN_MAP, "model = 1"),
        foreign_scenario(cs, FOREIGN_MAP, "substeps = 2.5"),
        foreign_scenario(cs, FOREIGN_MAP, "steps = 3"),
        foreign_scenario(Path::new("/nonexistent/Plant.fmu"), FOREIGN_MAP, ""),
        foreign_scenario(cs, "", "").replace("[fmus]\n", "[fmus]\nplants = \"y\"\n"),
        // a foreign controller's step (the scenario's `step`) must be > 0
        format!("step = -1.0\n{}", foreign_scenario(cs, FOREIGN_MAP, "")),
    ];
    let dir = root().join("target/foreign");
    for (i, text) in cases.iter().enumerate() {
        let path = dir.join(format!("ssp_refused_{i}_{}.toml", std::process::id()));
        let out = path.with_extension("ssp");
        std::fs::write(&path, text).unwrap();
        let engine = FmuScenario::load(&path, fmu_dir())
            .and_then(|sc| Engine::load(&sc.fmus)?.check_names(&sc));
        let packed = eha::ssp::scenario::write_package(&path, fmu_dir(), &out);
        let _ = std::fs::remove_file(&path);
        let e = engine.expect_err(&format!("the engine must refuse case {i}"));
        assert_eq!(packed.err().as_deref(), Some(e.as_str()), "case {i}");
        assert!(!out.exists(), "case {i}: {} written", out.display());
    }
    // and what the engine accepts is packaged
    let path = dir.join(format!("ssp_accepted_{}.toml", std::process::id()));
    std::fs::write(&path, foreign_scenario(cs, FOREIGN_MAP, "gain = 12.0")).unwrap();
    let p = eha::ssp::scenario::package(&path, fmu_dir());
    let _ = std::fs::remove_file(&path);
    let p = p.unwrap();
    let sc = FmuScenario::parse(
        &foreign_scenario(cs, FOREIGN_MAP, "gain = 12.0"),
        None,
        fmu_dir(),
    )
    .unwrap();
    let engine = Engine::load(&sc.fmus).unwrap();
    assert_eq!(p.connections, engine.connections);
    assert_eq!(p.step, engine.h(&sc).unwrap());
    // smcf_linear's [controller] values, then the plant's gain by its name
    let names: Vec<&str> = p.parameters.iter().map(|q| q.0.as_str()).collect();
    assert_eq!(names.last(), Some(&"plant.gain"));
    assert_eq!(
        names
            .iter()
            .filter(|n| n.starts_with("controller."))
            .count(),
        names.len() - 1
    );
    assert!(names.contains(&"controller.smc_kc"), "{names:?}");
}

// ----- the per-step path allocates nothing -----------------------------------

struct Counting;

thread_local! {
    // Per thread: the test harness runs tests in parallel threads.
    static MINE: std::cell::Cell<usize> = const { std::cell::Cell::new(0) };
}

unsafe impl std::alloc::GlobalAlloc for Counting {
    unsafe fn alloc(&self, l: std::alloc::Layout) -> *mut u8 {
        let _ = MINE.try_with(|c| c.set(c.get() + 1));
        unsafe { std::alloc::System.alloc(l) }
    }
    unsafe fn dealloc(&self, p: *mut u8, l: std::alloc::Layout) {
        unsafe { std::alloc::System.dealloc(p, l) }
    }
    unsafe fn realloc(&self, p: *mut u8, l: std::alloc::Layout, n: usize) -> *mut u8 {
        let _ = MINE.try_with(|c| c.set(c.get() + 1));
        unsafe { std::alloc::System.realloc(p, l, n) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

/// The master's allocations per run do not grow with the number of steps
/// (the FMUs' own allocations are their libraries' business: they use
/// their own allocator, tests/allocation.rs counts ours).
#[test]
fn the_master_does_not_allocate_per_step() {
    let (cs, _, _) = foreign();
    let count = |engine: &Engine, sc: &FmuScenario| {
        let before = MINE.with(|c| c.get());
        let t = engine.run(sc, |_, _| {}).unwrap();
        let n = MINE.with(|c| c.get()) - before;
        drop(t);
        n
    };
    for text in [
        scenario_text("default"),
        foreign_scenario(cs, FOREIGN_MAP, ""),
    ] {
        for master in [MasterOrder::GaussSeidel, MasterOrder::Jacobi] {
            let mut sc = fmu_scenario(&text, fmu_dir(), master);
            let engine = Engine::load(&sc.fmus).unwrap();
            sc.stop_time = 0.1;
            let short = count(&engine, &sc);
            sc.stop_time = 1.0;
            let long = count(&engine, &sc);
            assert_eq!(short, long, "{}: 100 and 1000 steps", master.name());
        }
    }
}
