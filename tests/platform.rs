//! Every platform binary the packaged FMUs (fmu/*.fmu, from
//! scripts/build_fmus.sh) carry, checked from the unzipped archives:
//!
//! * statically: linux64 needs no GLIBC_ symbol version above 2.17; win64
//!   imports system DLLs only (no libgcc_s, libwinpthread, libstdc++) and
//!   exports exactly the 34 fmi2 functions, as every ELF binary does;
//!   aarch64-linux is an AArch64 ELF;
//! * dynamically: one C master (tests/platform/master.c), compiled natively,
//!   by MinGW and by the aarch64 cross compiler, runs the closed loop of
//!   both FMUs on each scenario of the golden file natively, under Wine and
//!   under qemu-user; each trace must equal the golden trace bit for bit.
//!   Under Wine the DLL is also loaded and unloaded 300 times: the variable
//!   tables must be freed at each unload.
//!
//! A platform whose binary or tool is missing is skipped with a message;
//! with CI=true every platform scripts/build_fmus.sh claims must be there.
//! Each outcome is appended to target/compat/platform_*.jsonl.
mod golden;

use golden::*;
use std::collections::BTreeSet;
use std::io::Write;
use std::path::{Path, PathBuf};
use std::process::Command;
use std::sync::OnceLock;

const MODELS: [&str; 2] = ["EhaController", "EhaPlant"];

/// The FMI 2.0 Co-Simulation functions (fmi2Functions.h): 25 common + 9.
const FMI2_FUNCTIONS: [&str; 34] = [
    "fmi2GetTypesPlatform",
    "fmi2GetVersion",
    "fmi2SetDebugLogging",
    "fmi2Instantiate",
    "fmi2FreeInstance",
    "fmi2SetupExperiment",
    "fmi2EnterInitializationMode",
    "fmi2ExitInitializationMode",
    "fmi2Terminate",
    "fmi2Reset",
    "fmi2GetReal",
    "fmi2GetInteger",
    "fmi2GetBoolean",
    "fmi2GetString",
    "fmi2SetReal",
    "fmi2SetInteger",
    "fmi2SetBoolean",
    "fmi2SetString",
    "fmi2GetFMUstate",
    "fmi2SetFMUstate",
    "fmi2FreeFMUstate",
    "fmi2SerializedFMUstateSize",
    "fmi2SerializeFMUstate",
    "fmi2DeSerializeFMUstate",
    "fmi2GetDirectionalDerivative",
    "fmi2SetRealInputDerivatives",
    "fmi2GetRealOutputDerivatives",
    "fmi2DoStep",
    "fmi2CancelStep",
    "fmi2GetStatus",
    "fmi2GetRealStatus",
    "fmi2GetIntegerStatus",
    "fmi2GetBooleanStatus",
    "fmi2GetStringStatus",
];

/// The platforms scripts/build_fmus.sh must build in CI (fmu/platforms.txt
/// lists what a build made and how).
const CLAIMED: [&str; 3] = ["linux64", "win64", "aarch64-linux"];

fn ci() -> bool {
    std::env::var("CI").is_ok_and(|v| v == "true")
}

fn fmu_dir() -> PathBuf {
    std::env::var_os("EHA_FMU_DIR")
        .map(PathBuf::from)
        .unwrap_or_else(|| root().join("fmu"))
}

fn work() -> PathBuf {
    let d = root().join("target/platform");
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// Append one compatibility record (importer x FMU x FMI version x platform).
fn record(
    test: &str,
    importer: &str,
    version: &str,
    platform: &str,
    check: &str,
    outcome: &str,
    detail: &str,
) {
    let dir = root().join("target/compat");
    std::fs::create_dir_all(&dir).unwrap();
    let esc = |s: &str| {
        s.replace('\\', "\\\\")
            .replace('"', "\\\"")
            .replace('\n', "\\n")
    };
    let line = format!(
        "{{\"importer\": \"{}\", \"importer_version\": \"{}\", \"fmu\": \"both\", \"fmi_version\": \"2.0\", \
         \"platform\": \"{}\", \"check\": \"{}\", \"outcome\": \"{}\", \"detail\": \"{}\"}}\n",
        esc(importer),
        esc(version),
        esc(platform),
        esc(check),
        outcome,
        esc(detail)
    );
    let mut f = std::fs::OpenOptions::new()
        .create(true)
        .append(true)
        .open(dir.join(format!("platform_{test}.jsonl")))
        .unwrap();
    f.write_all(line.as_bytes()).unwrap();
}

/// A skip: a message (and a record); a failure in CI for a claimed platform.
fn skip(test: &str, platform: &str, check: &str, why: &str) {
    if ci() && CLAIMED.contains(&platform) {
        record(test, "-", "-", platform, check, "fail", why);
        panic!("{platform}: {why} (CI=true: every claimed platform must be built and tested)");
    }
    eprintln!("SKIP {platform} {check}: {why}");
    record(test, "-", "-", platform, check, "skip", why);
}

fn run(cmd: &mut Command) -> Result<String, String> {
    let out = cmd.output().map_err(|e| format!("{cmd:?}: {e}"))?;
    if !out.status.success() {
        return Err(format!(
            "{cmd:?}: {}\n{}{}",
            out.status,
            String::from_utf8_lossy(&out.stdout),
            String::from_utf8_lossy(&out.stderr)
        ));
    }
    Ok(String::from_utf8_lossy(&out.stdout).into_owned())
}

fn have(tool: &str) -> bool {
    Command::new(tool).arg("--version").output().is_ok()
}

/// Both FMUs unzipped once into target/platform/unzipped/<model>/.
fn unzipped() -> Option<&'static Path> {
    static DIR: OnceLock<Option<PathBuf>> = OnceLock::new();
    DIR.get_or_init(|| {
        let dest = work().join("unzipped");
        let _ = std::fs::remove_dir_all(&dest);
        for m in MODELS {
            let fmu = fmu_dir().join(format!("{m}.fmu"));
            let file = std::fs::File::open(&fmu).ok()?;
            let mut zip =
                zip::ZipArchive::new(file).unwrap_or_else(|e| panic!("{}: {e}", fmu.display()));
            zip.extract(dest.join(m))
                .unwrap_or_else(|e| panic!("{}: {e}", fmu.display()));
        }
        Some(dest)
    })
    .as_deref()
}

fn extension(folder: &str) -> &'static str {
    match folder {
        "win64" => "dll",
        f if f.starts_with("darwin") || f.ends_with("-darwin") => "dylib",
        _ => "so",
    }
}

/// The binary of `model` for a platform folder, if the FMU carries one.
fn binary(model: &str, folder: &str) -> Option<PathBuf> {
    let p = unzipped()?
        .join(model)
        .join("binaries")
        .join(folder)
        .join(format!("{model}.{}", extension(folder)));
    p.exists().then_some(p)
}

/// The binaries of a platform for both models, or a skip.
fn binaries(test: &str, folder: &str, check: &str) -> Option<[PathBuf; 2]> {
    if unzipped().is_none() {
        skip(
            test,
            folder,
            check,
            "no fmu/*.fmu: run scripts/build_fmus.sh first",
        );
        return None;
    }
    match (binary(MODELS[0], folder), binary(MODELS[1], folder)) {
        (Some(c), Some(p)) => Some([c, p]),
        _ => {
            skip(
                test,
                folder,
                check,
                &format!("the FMUs carry no binaries/{folder}/ (see fmu/platforms.txt)"),
            );
            None
        }
    }
}

/// fmu/platforms.txt: one line per platform folder, how it was built.
fn build_note(folder: &str) -> String {
    std::fs::read_to_string(fmu_dir().join("platforms.txt"))
        .unwrap_or_default()
        .lines()
        .find(|l| l.split_whitespace().next() == Some(folder))
        .unwrap_or("")
        .to_string()
}

fn glibc_versions(so: &Path) -> Vec<(u32, u32)> {
    let text = run(Command::new("objdump").arg("-T").arg(so)).unwrap();
    let mut v: Vec<(u32, u32)> = text
        .split(|c: char| c.is_whitespace() || c == '(' || c == ')')
        .filter_map(|w| w.strip_prefix("GLIBC_"))
        .filter_map(|ver| {
            let mut it = ver.split('.').map(|x| x.parse::<u32>().ok());
            Some((it.next()??, it.next().flatten().unwrap_or(0)))
        })
        .collect();
    v.sort();
    v.dedup();
    v
}

#[test]
fn linux64_needs_glibc_2_17_at_most() {
    let check = "max GLIBC_ symbol version <= 2.17";
    let Some(libs) = binaries("glibc", "linux64", check) else {
        return;
    };
    if !build_note("linux64").contains("glibc2.17") {
        skip(
            "glibc",
            "linux64",
            check,
            &format!(
                "linux64 was not built against glibc 2.17 ({:?})",
                build_note("linux64")
            ),
        );
        return;
    }
    for so in &libs {
        let v = glibc_versions(so);
        let max = *v.last().expect("a Linux .so needs some GLIBC_ symbol");
        record(
            "glibc",
            "objdump",
            "-",
            "linux64",
            check,
            if max <= (2, 17) { "pass" } else { "fail" },
            &format!("{}: GLIBC_{}.{}", so.display(), max.0, max.1),
        );
        assert!(
            max <= (2, 17),
            "{}: needs GLIBC_{}.{}: {v:?}",
            so.display(),
            max.0,
            max.1
        );
    }
}

/// The ELF's defined dynamic function symbols.
fn elf_exports(so: &Path) -> BTreeSet<String> {
    let text = run(Command::new("nm").args(["-D", "--defined-only"]).arg(so)).unwrap();
    text.lines()
        .filter_map(|l| {
            let w: Vec<&str> = l.split_whitespace().collect();
            (w.len() == 3 && matches!(w[1], "T" | "t" | "W" | "i")).then(|| w[2].to_string())
        })
        .filter(|s| s != "_init" && s != "_fini")
        .collect()
}

fn fmi2_set() -> BTreeSet<String> {
    FMI2_FUNCTIONS.iter().map(|s| s.to_string()).collect()
}

#[test]
fn elf_binaries_export_exactly_the_fmi2_functions() {
    for folder in ["linux64", "aarch64-linux"] {
        let check = "exports exactly the 34 fmi2 functions";
        let Some(libs) = binaries("elf_exports", folder, check) else {
            continue;
        };
        for so in &libs {
            let got = elf_exports(so);
            record(
                "elf_exports",
                "nm",
                "-",
                folder,
                check,
                if got == fmi2_set() { "pass" } else { "fail" },
                &so.display().to_string(),
            );
            assert_eq!(got, fmi2_set(), "{}", so.display());
        }
        if folder == "aarch64-linux" {
            for so in &libs {
                let h = run(Command::new("readelf").arg("-h").arg(so)).unwrap();
                assert!(
                    h.contains("AArch64"),
                    "{}: not an AArch64 ELF:\n{h}",
                    so.display()
                );
            }
        }
    }
}

/// (imported DLL names, exported names) of a PE file, from `objdump -p`.
fn pe_tables(dll: &Path) -> (BTreeSet<String>, BTreeSet<String>) {
    let text = run(Command::new("objdump").arg("-p").arg(dll)).unwrap();
    let imports = text
        .lines()
        .filter_map(|l| l.trim().strip_prefix("DLL Name: "))
        .map(|s| s.trim().to_ascii_lowercase())
        .collect();
    // "[Ordinal/Name Pointer] Table" lists the exports as "[   n] +base[   m] name"
    let mut exports = BTreeSet::new();
    let mut inside = false;
    for l in text.lines() {
        if l.contains("[Ordinal/Name Pointer] Table") {
            inside = true;
            continue;
        }
        if inside {
            let t = l.trim();
            if !t.starts_with('[') {
                if !t.is_empty() {
                    inside = false;
                }
                continue;
            }
            if let Some(name) = t.rsplit(' ').next() {
                exports.insert(name.to_string());
            }
        }
    }
    (imports, exports)
}

#[test]
fn win64_dll_imports_system_dlls_only_and_exports_exactly_fmi2() {
    let check = "imports system DLLs only, exports exactly the 34 fmi2 functions";
    let Some(libs) = binaries("pe_tables", "win64", check) else {
        return;
    };
    // DLLs of every Windows installation (and the API sets that map to them).
    let system = |d: &str| {
        d.starts_with("api-ms-win-")
            || [
                "kernel32.dll",
                "ntdll.dll",
                "advapi32.dll",
                "bcrypt.dll",
                "bcryptprimitives.dll",
                "userenv.dll",
                "ws2_32.dll",
                "msvcrt.dll",
                "ucrtbase.dll",
                "shell32.dll",
                "ole32.dll",
                "secur32.dll",
            ]
            .contains(&d)
    };
    for dll in &libs {
        let (imports, exports) = pe_tables(dll);
        let foreign: Vec<&String> = imports.iter().filter(|d| !system(d)).collect();
        let ok = foreign.is_empty() && exports == fmi2_set();
        record(
            "pe_tables",
            "objdump",
            "-",
            "win64",
            check,
            if ok { "pass" } else { "fail" },
            &format!("imports {imports:?}"),
        );
        assert!(
            foreign.is_empty(),
            "{}: imports non-system DLLs {foreign:?} (all: {imports:?})",
            dll.display()
        );
        assert_eq!(exports, fmi2_set(), "{}: exports", dll.display());
        // The unload hook is a TLS callback (no DllMain export needed).
        let text = run(Command::new("objdump").arg("-p").arg(dll)).unwrap();
        assert!(
            text.contains("TLS Directory") || text.contains("Thread Storage Directory"),
            "{}: no TLS directory, so no DLL_PROCESS_DETACH callback",
            dll.display()
        );
    }
}

/// name -> (vr, type letter r/i/b) of a modelDescription.xml.
fn variables(md: &Path) -> std::collections::HashMap<String, (u32, char)> {
    use quick_xml::events::Event;
    let text = std::fs::read_to_string(md).unwrap();
    let mut reader = quick_xml::Reader::from_str(&text);
    let mut out = std::collections::HashMap::new();
    let mut current: Option<(String, u32)> = None;
    loop {
        match reader.read_event().unwrap() {
            Event::Start(e) | Event::Empty(e) => {
                let tag = e.name().as_ref().to_string();
                let attr = |n: &str| {
                    e.attributes()
                        .flatten()
                        .find(|a| a.key.as_ref() == n)
                        .map(|a| a.value.to_string())
                };
                match tag.as_str() {
                    "ScalarVariable" => {
                        current = Some((
                            attr("name").unwrap(),
                            attr("valueReference").unwrap().parse().unwrap(),
                        ))
                    }
                    "Real" | "Integer" | "Boolean" | "String" | "Enumeration" => {
                        if let Some((name, vr)) = current.take() {
                            let ty = match tag.as_str() {
                                "Real" => 'r',
                                "Boolean" => 'b',
                                _ => 'i',
                            };
                            out.insert(name, (vr, ty));
                        }
                    }
                    _ => {}
                }
            }
            Event::Eof => break,
            _ => {}
        }
    }
    out
}

fn guid(md: &Path) -> String {
    let text = std::fs::read_to_string(md).unwrap();
    let i = text
        .find("guid=\"")
        .expect("modelDescription.xml without guid")
        + 6;
    text[i..i + text[i..].find('"').unwrap()].to_string()
}

/// The job file of the C master: every golden scenario, its parameters set
/// by name through each modelDescription.xml, outputs to `out_dir`.
fn job(libs: &[String; 2], out_dir: &str, cycles: bool) -> (String, Vec<(Golden, String)>) {
    let un = unzipped().unwrap();
    let md: Vec<PathBuf> = MODELS
        .iter()
        .map(|m| un.join(m).join("modelDescription.xml"))
        .collect();
    let vars: Vec<_> = md.iter().map(|p| variables(p)).collect();
    let vrs = |which: usize, names: &[&str]| {
        let v: Vec<String> = names
            .iter()
            .map(|n| {
                vars[which]
                    .get(*n)
                    .unwrap_or_else(|| panic!("{}: no variable {n}", md[which].display()))
                    .0
                    .to_string()
            })
            .collect();
        format!("{} {}", v.len(), v.join(" "))
    };
    let mut s = format!(
        "lib c {}\nlib p {}\nguid c {}\nguid p {}\n",
        libs[0],
        libs[1],
        guid(&md[0]),
        guid(&md[1])
    );
    s += &format!("vrs c_in {}\n", vrs(0, &["z_pos", "z_vel", "z_acc"]));
    s += &format!(
        "vrs c_out {}\n",
        vrs(
            0,
            &[
                "u", "xhat_pos", "xhat_vel", "xhat_acc", "ref_pos", "ref_vel", "ref_acc", "s",
                "k_pos", "k_vel", "k_acc"
            ]
        )
    );
    s += &format!("vrs p_in {}\n", vrs(1, &["u"]));
    s += &format!(
        "vrs p_out {}\n",
        vrs(1, &["x_pos", "x_vel", "x_acc", "z_pos", "z_vel"])
    );
    let goldens = read();
    let mut outputs = Vec::new();
    for (i, g) in goldens.iter().enumerate() {
        let path = root().join(&g.scenario);
        let sc = eha_fmu::simulation::scenario::Scenario::load(&path).unwrap();
        let table: toml::Table = std::fs::read_to_string(&path).unwrap().parse().unwrap();
        let out = format!("{out_dir}/trace{i}.bin");
        s += &format!(
            "run {} {out} {} {:016x}\n",
            sc.name,
            sc.samples(),
            sc.controller.ts.to_bits()
        );
        for (which, section) in [(0, "controller"), (1, "plant")] {
            let Some(toml::Value::Table(t)) = table.get(section) else {
                continue;
            };
            for (name, v) in t {
                let (vr, ty) = *vars[which].get(name).unwrap_or_else(|| {
                    panic!(
                        "{}: [{section}] {name} is no variable of {}",
                        g.scenario, MODELS[which]
                    )
                });
                let value = match (ty, v) {
                    ('r', toml::Value::Float(x)) => format!("{:016x}", x.to_bits()),
                    ('r', toml::Value::Integer(x)) => format!("{:016x}", (*x as f64).to_bits()),
                    ('i', toml::Value::Integer(x)) => x.to_string(),
                    ('b', toml::Value::Boolean(x)) => (*x as i32).to_string(),
                    _ => panic!(
                        "{}: [{section}] {name} = {v}: not a value of type {ty}",
                        g.scenario
                    ),
                };
                s += &format!("set {} {ty} {vr} {value}\n", ["c", "p"][which]);
            }
        }
        s += "go\n";
        outputs.push((g.clone(), out));
    }
    if cycles {
        s += "cycles 300\n";
    }
    (s, outputs)
}

/// Run the master on every golden scenario; compare each trace with its golden.
fn closed_loop(
    test: &str,
    folder: &str,
    importer: &str,
    version: &str,
    mut master: Command,
    libs: [String; 2],
    out_dir: &Path,
    host_out: &str,
    cycles: bool,
) -> String {
    std::fs::create_dir_all(out_dir).unwrap();
    let (text, outputs) = job(&libs, host_out, cycles);
    let job_path = out_dir.join("job.txt");
    std::fs::write(&job_path, text).unwrap();
    let check = "closed loop of both FMUs reproduces the golden traces bit for bit";
    let stdout = match run(master.arg(job_path_arg(&job_path, importer))) {
        Ok(s) => s,
        Err(e) => {
            record(test, importer, version, folder, check, "fail", &e);
            panic!("{folder}: {e}");
        }
    };
    let mut failures = Vec::new();
    for (i, (g, _)) in outputs.iter().enumerate() {
        let bytes = std::fs::read(out_dir.join(format!("trace{i}.bin"))).unwrap();
        if let Some(m) = g.mismatch(&bytes) {
            failures.push(m);
        }
    }
    let detail = format!(
        "{} scenarios, {}",
        outputs.len(),
        if failures.is_empty() {
            "all equal".into()
        } else {
            failures.join("; ")
        }
    );
    record(
        test,
        importer,
        version,
        folder,
        check,
        if failures.is_empty() { "pass" } else { "fail" },
        &detail,
    );
    assert!(failures.is_empty(), "{folder}: {}", failures.join("\n"));
    stdout
}

fn job_path_arg(p: &Path, importer: &str) -> String {
    if importer.starts_with("wine") {
        format!("Z:{}", p.display()).replace('/', "\\")
    } else {
        p.display().to_string()
    }
}

fn compile(cc: &str, out: &Path, extra: &[&str]) -> Result<(), String> {
    let src = root().join("tests/platform/master.c");
    run(Command::new(cc)
        .args(["-std=c99", "-O2", "-Wall", "-o"])
        .arg(out)
        .arg(src)
        .args(extra))
    .map(|_| ())
}

#[test]
fn linux64_closed_loop_under_the_c_master() {
    let check = "closed loop reproduces the golden traces";
    let Some(libs) = binaries("linux64", "linux64", check) else {
        return;
    };
    let dir = work().join("linux64");
    std::fs::create_dir_all(&dir).unwrap();
    let exe = dir.join("master");
    compile("cc", &exe, &["-ldl"]).unwrap();
    let libs = libs.map(|p| p.display().to_string());
    closed_loop(
        "linux64",
        "linux64",
        "c-master",
        "native",
        Command::new(&exe),
        libs,
        &dir,
        &dir.display().to_string(),
        false,
    );
}

fn wine() -> Option<PathBuf> {
    ["wine64", "/usr/lib/wine/wine64", "wine"]
        .iter()
        .map(PathBuf::from)
        .find(|w| {
            Command::new(w)
                .arg("--version")
                .output()
                .is_ok_and(|o| o.status.success())
        })
}

#[test]
fn win64_closed_loop_under_wine() {
    let check = "closed loop reproduces the golden traces; 300 unloads free the tables";
    let Some(libs) = binaries("win64", "win64", check) else {
        return;
    };
    let cc = "x86_64-w64-mingw32-gcc";
    let Some(wine) = wine() else {
        return skip(
            "win64",
            "win64",
            check,
            "no wine64 (Debian: apt-get install wine64)",
        );
    };
    if !have(cc) {
        return skip(
            "win64",
            "win64",
            check,
            "no x86_64-w64-mingw32-gcc (Debian: gcc-mingw-w64-x86-64)",
        );
    }
    let dir = work().join("win64");
    std::fs::create_dir_all(&dir).unwrap();
    let exe = dir.join("master.exe");
    compile(cc, &exe, &["-static"]).unwrap();
    // Test-only stand-in for ProcessPrng, which Wine 8's bcryptprimitives.dll
    // lacks and Rust's std imports; it sits next to the master (the
    // application directory comes first in the DLL search), never in an FMU.
    run(Command::new(cc)
        .args(["-shared", "-O2", "-o"])
        .arg(dir.join("bcryptprimitives.dll"))
        .arg(root().join("tests/platform/process_prng.c"))
        .arg(root().join("tests/platform/process_prng.def"))
        .arg("-ladvapi32"))
    .unwrap();
    let version = run(Command::new(&wine).arg("--version"))
        .unwrap()
        .trim()
        .to_string();
    let win = |p: &Path| format!("Z:{}", p.display()).replace('/', "\\");
    let mut cmd = Command::new(&wine);
    cmd.arg(&exe)
        .env("WINEPREFIX", work().join("wine-prefix"))
        .env("WINEDEBUG", "-all")
        .env("WINEDLLOVERRIDES", "bcryptprimitives=n,b;mscoree,mshtml=");
    let stdout = closed_loop(
        "win64",
        "win64",
        &format!("wine-c-master"),
        &version,
        cmd,
        libs.map(|p| win(&p)),
        &dir,
        &win(&dir),
        true,
    );
    // "cycles: 300, memory growth after the first tenth: N kB"
    let growth: i64 = stdout
        .lines()
        .find_map(|l| l.strip_prefix("cycles: 300, memory growth after the first tenth: "))
        .and_then(|l| l.trim_end_matches(" kB").trim().parse().ok())
        .unwrap_or_else(|| panic!("no cycles line in {stdout}"));
    // Each load builds the controller's variable table (about 16 kB with its
    // strings): 270 unfreed tables would be more than 4 MB.
    eprintln!("win64: process-heap growth over 270 load/unload cycles: {growth} kB");
    assert!(growth < 1024, "win64: {growth} kB more private memory after 270 load/unload cycles: the tables are not freed at unload");
}

#[test]
fn aarch64_closed_loop_under_qemu() {
    let check = "closed loop reproduces the golden traces";
    let Some(libs) = binaries("aarch64", "aarch64-linux", check) else {
        return;
    };
    let cc = "aarch64-linux-gnu-gcc";
    if !have("qemu-aarch64") {
        return skip(
            "aarch64",
            "aarch64-linux",
            check,
            "no qemu-aarch64 (Debian: apt-get install qemu-user)",
        );
    }
    if !have(cc) {
        return skip(
            "aarch64",
            "aarch64-linux",
            check,
            "no aarch64-linux-gnu-gcc (Debian: gcc-aarch64-linux-gnu)",
        );
    }
    let dir = work().join("aarch64-linux");
    std::fs::create_dir_all(&dir).unwrap();
    let exe = dir.join("master");
    compile(cc, &exe, &["-ldl"]).unwrap();
    let version = run(Command::new("qemu-aarch64").arg("--version")).unwrap();
    let version = version.lines().next().unwrap_or("").to_string();
    let mut cmd = Command::new("qemu-aarch64");
    cmd.args(["-L", "/usr/aarch64-linux-gnu"]).arg(&exe);
    let libs = libs.map(|p| p.display().to_string());
    closed_loop(
        "aarch64",
        "aarch64-linux",
        "qemu-c-master",
        &version,
        cmd,
        libs,
        &dir,
        &dir.display().to_string(),
        false,
    );
}

/// macOS binaries are built but cannot run here: check that each is a
/// 64-bit Mach-O dylib of the folder's CPU that names every fmi2 function.
#[test]
fn darwin_dylibs_are_macho_of_the_right_cpu() {
    for (folder, cpu, arch) in [
        ("darwin64", 0x0100_0007u32, "x86_64"),
        ("aarch64-darwin", 0x0100_000c, "arm64"),
    ] {
        let check =
            "Mach-O dylib of the right CPU naming the 34 fmi2 functions (static only, never run)";
        let Some(libs) = binaries("darwin", folder, check) else {
            continue;
        };
        for lib in &libs {
            let b = std::fs::read(lib).unwrap();
            let word = |i: usize| u32::from_le_bytes(b[i..i + 4].try_into().unwrap());
            // mach_header_64: magic, cputype, cpusubtype, filetype (MH_DYLIB = 6)
            let ok_header =
                b.len() > 32 && word(0) == 0xfeed_facf && word(4) == cpu && word(12) == 6;
            let missing: Vec<&str> = FMI2_FUNCTIONS
                .iter()
                .filter(|f| {
                    let sym = format!("_{f}\0");
                    !b.windows(sym.len()).any(|w| w == sym.as_bytes())
                })
                .copied()
                .collect();
            let ok = ok_header && missing.is_empty();
            record(
                "darwin",
                "static",
                "-",
                folder,
                check,
                if ok { "pass" } else { "fail" },
                &format!("{arch}: {}", lib.display()),
            );
            assert!(
                ok_header,
                "{}: not a 64-bit {arch} Mach-O dylib",
                lib.display()
            );
            assert!(
                missing.is_empty(),
                "{}: no symbols {missing:?}",
                lib.display()
            );
        }
    }
}
