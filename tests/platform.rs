//! Every platform binary the packaged FMUs carry (fmu/*.fmu for FMI 2.0,
//! fmu/fmi3/*.fmu for FMI 3.0, from scripts/build_fmus.sh), checked from
//! the unzipped archives, for each FMI version:
//!
//! * statically: linux64 / x86_64-linux needs no GLIBC_ symbol version above
//!   2.17; win64 / x86_64-windows imports system DLLs only (no libgcc_s,
//!   libwinpthread, libstdc++); every binary exports exactly its version's
//!   functions (the 34 of fmi2Functions.h, the 75 of fmi3Functions.h);
//!   aarch64-linux is an AArch64 ELF;
//! * dynamically: one C master (tests/platform/master.c, which drives both
//!   FMI versions), compiled natively, by MinGW and by the aarch64 cross
//!   compiler, runs the closed loop of both FMUs on each scenario of the
//!   golden file natively, under Wine and under qemu-user; each trace of
//!   each version must equal the golden trace bit for bit (so the FMI 3.0
//!   loop equals the FMI 2.0 loop and the native loop). Under Wine the DLL
//!   is also loaded and unloaded 300 times: the variable tables must be freed
//!   at each unload.
//!
//! A platform whose binary or tool is missing is skipped with a message;
//! with CI=true every platform scripts/build_fmus.sh claims must be there.
//! Each outcome is appended to target/compat/platform_*.jsonl.
mod compat;
mod golden;

use golden::*;
use std::collections::BTreeSet;
use std::path::{Path, PathBuf};
use std::process::Command;
use std::sync::{Mutex, OnceLock};

/// Every exported model; the static checks (glibc, export and import tables,
/// Mach-O headers) cover each, the closed loop runs the first two.
const MODELS: [&str; 3] = ["EhaController", "EhaPlant", "EhaLoad"];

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

/// The FMI 3.0 functions (fmi3Functions.h): every interface type's, since
/// the standard requires each to be exported (crates/fmi-cs/src/fmi3/exports.rs).
const FMI3_FUNCTIONS: [&str; 75] = [
    // inquire, logging, instantiation, life cycle
    "fmi3GetVersion",
    "fmi3SetDebugLogging",
    "fmi3InstantiateModelExchange",
    "fmi3InstantiateCoSimulation",
    "fmi3InstantiateScheduledExecution",
    "fmi3FreeInstance",
    "fmi3EnterInitializationMode",
    "fmi3ExitInitializationMode",
    "fmi3EnterEventMode",
    "fmi3Terminate",
    "fmi3Reset",
    // getting and setting variable values
    "fmi3GetFloat32",
    "fmi3GetFloat64",
    "fmi3GetInt8",
    "fmi3GetUInt8",
    "fmi3GetInt16",
    "fmi3GetUInt16",
    "fmi3GetInt32",
    "fmi3GetUInt32",
    "fmi3GetInt64",
    "fmi3GetUInt64",
    "fmi3GetBoolean",
    "fmi3GetString",
    "fmi3GetBinary",
    "fmi3GetClock",
    "fmi3SetFloat32",
    "fmi3SetFloat64",
    "fmi3SetInt8",
    "fmi3SetUInt8",
    "fmi3SetInt16",
    "fmi3SetUInt16",
    "fmi3SetInt32",
    "fmi3SetUInt32",
    "fmi3SetInt64",
    "fmi3SetUInt64",
    "fmi3SetBoolean",
    "fmi3SetString",
    "fmi3SetBinary",
    "fmi3SetClock",
    // dependencies, FMU state, derivatives
    "fmi3GetNumberOfVariableDependencies",
    "fmi3GetVariableDependencies",
    "fmi3GetFMUState",
    "fmi3SetFMUState",
    "fmi3FreeFMUState",
    "fmi3SerializedFMUStateSize",
    "fmi3SerializeFMUState",
    "fmi3DeserializeFMUState",
    "fmi3GetDirectionalDerivative",
    "fmi3GetAdjointDerivative",
    // configuration mode, clocks, discrete states
    "fmi3EnterConfigurationMode",
    "fmi3ExitConfigurationMode",
    "fmi3GetIntervalDecimal",
    "fmi3GetIntervalFraction",
    "fmi3GetShiftDecimal",
    "fmi3GetShiftFraction",
    "fmi3SetIntervalDecimal",
    "fmi3SetIntervalFraction",
    "fmi3SetShiftDecimal",
    "fmi3SetShiftFraction",
    "fmi3EvaluateDiscreteStates",
    "fmi3UpdateDiscreteStates",
    // Model Exchange
    "fmi3EnterContinuousTimeMode",
    "fmi3CompletedIntegratorStep",
    "fmi3SetTime",
    "fmi3SetContinuousStates",
    "fmi3GetContinuousStateDerivatives",
    "fmi3GetEventIndicators",
    "fmi3GetContinuousStates",
    "fmi3GetNominalsOfContinuousStates",
    "fmi3GetNumberOfEventIndicators",
    "fmi3GetNumberOfContinuousStates",
    // Co-Simulation, Scheduled Execution
    "fmi3EnterStepMode",
    "fmi3GetOutputDerivatives",
    "fmi3DoStep",
    "fmi3ActivateModelPartition",
];

/// The platforms by FMI 2.0 folder (the names fmu/platforms.txt uses), with
/// their FMI 3.0 platform tuple (None: built for FMI 2.0 only).
const PLATFORMS: [(&str, Option<&str>); 5] = [
    ("linux64", Some("x86_64-linux")),
    ("win64", Some("x86_64-windows")),
    ("aarch64-linux", Some("aarch64-linux")),
    ("darwin64", None),
    ("aarch64-darwin", None),
];

/// The platforms scripts/build_fmus.sh must build in CI, for both versions
/// (fmu/platforms.txt lists what a build made and how).
const CLAIMED: [&str; 3] = ["linux64", "win64", "aarch64-linux"];

/// One FMI version of the packaged FMUs.
#[derive(Clone, Copy, PartialEq, Eq)]
struct Fmi {
    /// "2.0" or "3.0"
    version: &'static str,
    /// "fmi2" or "fmi3": the functions' prefix
    tag: &'static str,
    /// where scripts/build_fmus.sh puts the FMUs, under fmu/
    sub: &'static str,
    functions: &'static [&'static str],
}

const FMI2: Fmi = Fmi {
    version: "2.0",
    tag: "fmi2",
    sub: "",
    functions: &FMI2_FUNCTIONS,
};
const FMI3: Fmi = Fmi {
    version: "3.0",
    tag: "fmi3",
    sub: "fmi3",
    functions: &FMI3_FUNCTIONS,
};
const VERSIONS: [Fmi; 2] = [FMI2, FMI3];

impl Fmi {
    /// The binaries/ folder of `platform` (its FMI 2.0 folder) in this
    /// version's FMUs, if this version is built for it.
    fn folder(self, platform: &str) -> Option<&'static str> {
        let &(f2, f3) = PLATFORMS
            .iter()
            .find(|(f2, _)| *f2 == platform)
            .unwrap_or_else(|| panic!("unknown platform {platform}"));
        if self == FMI2 {
            Some(f2)
        } else {
            f3
        }
    }

    fn fmu_dir(self) -> PathBuf {
        std::env::var_os("EHA_FMU_DIR")
            .map(PathBuf::from)
            .unwrap_or_else(|| root().join("fmu"))
            .join(self.sub)
    }

    fn function_set(self) -> BTreeSet<String> {
        self.functions.iter().map(|s| s.to_string()).collect()
    }

    /// "exports exactly the N fmiX functions"
    fn exports_check(self) -> String {
        format!(
            "exports exactly the {} {} functions",
            self.functions.len(),
            self.tag
        )
    }

    /// Both FMUs of this version unzipped once into
    /// target/platform/unzipped/<tag>/<model>/.
    fn unzipped(self) -> Option<&'static Path> {
        static DIRS: [OnceLock<Option<PathBuf>>; 2] = [OnceLock::new(), OnceLock::new()];
        DIRS[(self == FMI3) as usize]
            .get_or_init(|| {
                let dest = work().join("unzipped").join(self.tag);
                let _ = std::fs::remove_dir_all(&dest);
                for m in MODELS {
                    let fmu = self.fmu_dir().join(format!("{m}.fmu"));
                    let file = std::fs::File::open(&fmu).ok()?;
                    let mut zip = zip::ZipArchive::new(file)
                        .unwrap_or_else(|e| panic!("{}: {e}", fmu.display()));
                    zip.extract(dest.join(m))
                        .unwrap_or_else(|e| panic!("{}: {e}", fmu.display()));
                }
                Some(dest)
            })
            .as_deref()
    }
}

fn ci() -> bool {
    std::env::var("CI").is_ok_and(|v| v == "true")
}

fn work() -> PathBuf {
    let d = root().join("target/platform");
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// One test of one platform in one FMI version: where its records go and
/// which cell of the compatibility table they belong to.
struct Case {
    /// names target/compat/platform_<test>_<tag>.jsonl
    test: &'static str,
    fmi: Fmi,
    /// the FMI 2.0 folder
    platform: &'static str,
}

impl Case {
    fn new(test: &'static str, fmi: Fmi, platform: &'static str) -> Self {
        Case {
            test,
            fmi,
            platform,
        }
    }

    /// The version's folder name: what the records call the platform.
    fn folder(&self) -> &'static str {
        self.fmi.folder(self.platform).unwrap_or(self.platform)
    }

    /// A scratch directory of this case: target/platform/<tag>/<folder>.
    fn dir(&self) -> PathBuf {
        let d = work().join(self.fmi.tag).join(self.folder());
        std::fs::create_dir_all(&d).unwrap();
        d
    }

    /// Append one compatibility record (importer x FMU x FMI version x platform).
    fn record(&self, importer: &str, version: &str, check: &str, outcome: &str, detail: &str) {
        let cell = compat::Cell {
            importer,
            importer_version: version,
            fmu: "both",
            fmi_version: self.fmi.version,
            platform: self.folder(),
            check,
        };
        let file = format!("platform_{}_{}", self.test, self.fmi.tag);
        compat::write(&file, &cell, outcome, detail);
    }

    /// A skip: a message (and a record); a failure in CI for a claimed platform.
    fn skip(&self, check: &str, why: &str) {
        let (folder, v) = (self.folder(), self.fmi.version);
        if ci() && CLAIMED.contains(&self.platform) {
            self.record("-", "-", check, "fail", why);
            panic!("FMI {v} {folder}: {why} (CI=true: every claimed platform must be built and tested)");
        }
        eprintln!("SKIP FMI {v} {folder} {check}: {why}");
        self.record("-", "-", check, "skip", why);
    }

    /// The binary of `model` for this platform, if the FMU carries one.
    fn binary(&self, model: &str) -> Option<PathBuf> {
        let folder = self.folder();
        let p = self
            .fmi
            .unzipped()?
            .join(model)
            .join("binaries")
            .join(folder)
            .join(format!("{model}.{}", extension(folder)));
        p.exists().then_some(p)
    }

    /// The closed loop's binaries (controller, plant), or a skip.
    fn loop_binaries(&self, check: &str) -> Option<[PathBuf; 2]> {
        let [controller, plant, _] = self.binaries(check)?;
        Some([controller, plant])
    }

    /// The binaries of this platform for every model, or a skip.
    fn binaries(&self, check: &str) -> Option<[PathBuf; 3]> {
        if self.fmi.unzipped().is_none() {
            let dir = Path::new("fmu").join(self.fmi.sub);
            self.skip(
                check,
                &format!(
                    "no {}: run scripts/build_fmus.sh first",
                    dir.join("*.fmu").display()
                ),
            );
            return None;
        }
        match (
            self.binary(MODELS[0]),
            self.binary(MODELS[1]),
            self.binary(MODELS[2]),
        ) {
            (Some(c), Some(p), Some(l)) => Some([c, p, l]),
            _ => {
                self.skip(
                    check,
                    &format!(
                        "the FMI {} FMUs carry no binaries/{}/ (see fmu/platforms.txt)",
                        self.fmi.version,
                        self.folder()
                    ),
                );
                None
            }
        }
    }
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

fn extension(folder: &str) -> &'static str {
    match folder {
        "win64" | "x86_64-windows" => "dll",
        f if f.starts_with("darwin") || f.ends_with("-darwin") => "dylib",
        _ => "so",
    }
}

/// fmu/platforms.txt: one line per platform (FMI 2.0 folder), how it was built.
fn build_note(platform: &str) -> String {
    std::fs::read_to_string(FMI2.fmu_dir().join("platforms.txt"))
        .unwrap_or_default()
        .lines()
        .find(|l| l.split_whitespace().next() == Some(platform))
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
    for fmi in VERSIONS {
        let case = Case::new("glibc", fmi, "linux64");
        let Some(libs) = case.binaries(check) else {
            continue;
        };
        if !build_note("linux64").contains("glibc2.17") {
            case.skip(
                check,
                &format!(
                    "linux64 was not built against glibc 2.17 ({:?})",
                    build_note("linux64")
                ),
            );
            continue;
        }
        for (so, model) in libs.iter().zip(MODELS) {
            let v = glibc_versions(so);
            let max = *v.last().expect("a Linux .so needs some GLIBC_ symbol");
            case.record(
                "objdump",
                "-",
                check,
                if max <= (2, 17) { "pass" } else { "fail" },
                &format!("[{model}] GLIBC_{}.{}", max.0, max.1),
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

#[test]
fn elf_binaries_export_exactly_their_versions_functions() {
    for fmi in VERSIONS {
        for platform in ["linux64", "aarch64-linux"] {
            let check = fmi.exports_check();
            let case = Case::new("elf_exports", fmi, platform);
            let Some(libs) = case.binaries(&check) else {
                continue;
            };
            for (so, model) in libs.iter().zip(MODELS) {
                let got = elf_exports(so);
                case.record(
                    "nm",
                    "-",
                    &check,
                    if got == fmi.function_set() {
                        "pass"
                    } else {
                        "fail"
                    },
                    &format!("[{model}] {} symbols", got.len()),
                );
                assert_eq!(got, fmi.function_set(), "{}", so.display());
            }
            if platform == "aarch64-linux" {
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
fn win64_dll_imports_system_dlls_only_and_exports_exactly_its_versions_functions() {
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
    for fmi in VERSIONS {
        let check = format!("imports system DLLs only, {}", fmi.exports_check());
        let case = Case::new("pe_tables", fmi, "win64");
        let Some(libs) = case.binaries(&check) else {
            continue;
        };
        for (dll, model) in libs.iter().zip(MODELS) {
            let (imports, exports) = pe_tables(dll);
            let foreign: Vec<&String> = imports.iter().filter(|d| !system(d)).collect();
            let ok = foreign.is_empty() && exports == fmi.function_set();
            case.record(
                "objdump",
                "-",
                &check,
                if ok { "pass" } else { "fail" },
                &format!("[{model}] imports {imports:?}"),
            );
            assert!(
                foreign.is_empty(),
                "{}: imports non-system DLLs {foreign:?} (all: {imports:?})",
                dll.display()
            );
            assert_eq!(exports, fmi.function_set(), "{}: exports", dll.display());
            // The unload hook is a TLS callback (no DllMain export needed).
            let text = run(Command::new("objdump").arg("-p").arg(dll)).unwrap();
            assert!(
                text.contains("TLS Directory") || text.contains("Thread Storage Directory"),
                "{}: no TLS directory, so no DLL_PROCESS_DETACH callback",
                dll.display()
            );
        }
    }
}

/// name -> (vr, type letter r/i/b) of a modelDescription.xml: FMI 2.0's
/// <ScalarVariable name= valueReference=><Real/>..., FMI 3.0's
/// <Float64 name= valueReference=/>, <Int32 .../>, <Boolean .../>.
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
                let name_vr = || {
                    (
                        attr("name").unwrap(),
                        attr("valueReference").unwrap().parse().unwrap(),
                    )
                };
                let ty = match tag.as_str() {
                    "Real" | "Float64" => 'r',
                    "Boolean" => 'b',
                    "Integer" | "Int32" | "Enumeration" | "String" => 'i',
                    "ScalarVariable" => {
                        current = Some(name_vr());
                        continue;
                    }
                    _ => continue,
                };
                if let Some((name, vr)) = current.take() {
                    // FMI 2.0: the type element of the ScalarVariable
                    out.insert(name, (vr, ty));
                } else if attr("valueReference").is_some() {
                    // FMI 3.0: the variable element itself
                    let (name, vr) = name_vr();
                    out.insert(name, (vr, ty));
                }
            }
            Event::Eof => break,
            _ => {}
        }
    }
    out
}

/// The guid (FMI 2.0) or instantiationToken (FMI 3.0) of a modelDescription.xml.
fn token(md: &Path) -> String {
    let text = std::fs::read_to_string(md).unwrap();
    let i = ["guid=\"", "instantiationToken=\""]
        .iter()
        .find_map(|a| text.find(a).map(|i| i + a.len()))
        .unwrap_or_else(|| panic!("{}: no guid or instantiationToken", md.display()));
    text[i..i + text[i..].find('"').unwrap()].to_string()
}

/// The job file of the C master: every golden scenario, its parameters set
/// by name through each modelDescription.xml of `fmi`, outputs to `out_dir`.
fn job(
    fmi: Fmi,
    libs: &[String; 2],
    out_dir: &str,
    cycles: bool,
) -> (String, Vec<(Golden, String)>) {
    let un = fmi.unzipped().unwrap();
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
        "fmi {}\nlib c {}\nlib p {}\ntoken c {}\ntoken p {}\n",
        &fmi.version[..1],
        libs[0],
        libs[1],
        token(&md[0]),
        token(&md[1])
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
        let sc = eha::simulation::scenario::Scenario::load(&path).unwrap();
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
    case: &Case,
    importer: &str,
    version: &str,
    mut master: Command,
    libs: [String; 2],
    host_out: &str,
    cycles: bool,
) -> String {
    let (out_dir, folder) = (case.dir(), case.folder());
    let (text, outputs) = job(case.fmi, &libs, host_out, cycles);
    let job_path = out_dir.join("job.txt");
    std::fs::write(&job_path, text).unwrap();
    let check = "closed loop of both FMUs reproduces the golden traces bit for bit";
    let stdout = match run(master.arg(job_path_arg(&job_path, importer))) {
        Ok(s) => s,
        Err(e) => {
            case.record(importer, version, check, "fail", &e);
            panic!("FMI {} {folder}: {e}", case.fmi.version);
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
    eprintln!("FMI {} {folder} ({importer}): {detail}", case.fmi.version);
    case.record(
        importer,
        version,
        check,
        if failures.is_empty() { "pass" } else { "fail" },
        &detail,
    );
    assert!(
        failures.is_empty(),
        "FMI {} {folder}: {}",
        case.fmi.version,
        failures.join("\n")
    );
    stdout
}

fn job_path_arg(p: &Path, importer: &str) -> String {
    if importer.starts_with("wine") {
        wine_path(p)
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

/// The first line of `tool --version`.
fn version_line(tool: &str) -> String {
    let v = run(Command::new(tool).arg("--version")).unwrap();
    v.lines().next().unwrap_or("").trim().to_string()
}

fn host_paths(libs: [PathBuf; 2]) -> [String; 2] {
    libs.map(|p| p.display().to_string())
}

/// The C master compiled by the host's gcc, dlopen-ing the linux binaries.
fn native_closed_loop(fmi: Fmi) {
    let check = "closed loop reproduces the golden traces";
    let case = Case::new("native", fmi, "linux64");
    let Some(libs) = case.loop_binaries(check) else {
        return;
    };
    if !have("gcc") {
        return case.skip(check, "no gcc (Debian: apt-get install gcc)");
    }
    let dir = case.dir();
    let exe = dir.join("master");
    compile("gcc", &exe, &["-ldl"]).unwrap();
    closed_loop(
        &case,
        "native C master",
        &version_line("gcc"),
        Command::new(&exe),
        host_paths(libs),
        &dir.display().to_string(),
        false,
    );
}

#[test]
fn linux64_closed_loop_under_the_native_c_master() {
    native_closed_loop(FMI2);
}

#[test]
fn x86_64_linux_fmi3_closed_loop_under_the_native_c_master() {
    native_closed_loop(FMI3);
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

fn wine_path(p: &Path) -> String {
    format!("Z:{}", p.display()).replace('/', "\\")
}

/// One Wine process at a time: the versions' tests share the Wine prefix.
static WINE: Mutex<()> = Mutex::new(());

fn wine_closed_loop(fmi: Fmi) {
    let check = "closed loop reproduces the golden traces; 300 unloads free the tables";
    let case = Case::new("win64", fmi, "win64");
    let Some(libs) = case.loop_binaries(check) else {
        return;
    };
    let cc = "x86_64-w64-mingw32-gcc";
    let Some(wine) = wine() else {
        return case.skip(check, "no wine64 (Debian: apt-get install wine64)");
    };
    if !have(cc) {
        return case.skip(
            check,
            "no x86_64-w64-mingw32-gcc (Debian: gcc-mingw-w64-x86-64)",
        );
    }
    let dir = case.dir();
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
    let version = version_line(&wine.display().to_string());
    let mut cmd = Command::new(&wine);
    cmd.arg(&exe)
        .env("WINEPREFIX", work().join("wine-prefix"))
        .env("WINEDEBUG", "-all")
        .env("WINEDLLOVERRIDES", "bcryptprimitives=n,b;mscoree,mshtml=");
    let importer = "wine-c-master";
    let stdout = {
        let _one = WINE.lock().unwrap_or_else(|e| e.into_inner());
        closed_loop(
            &case,
            importer,
            &version,
            cmd,
            libs.map(|p| wine_path(&p)),
            &wine_path(&dir),
            true,
        )
    };
    // "cycles: 300, memory growth after the first tenth: N kB"
    let growth: i64 = stdout
        .lines()
        .find_map(|l| l.strip_prefix("cycles: 300, memory growth after the first tenth: "))
        .and_then(|l| l.trim_end_matches(" kB").trim().parse().ok())
        .unwrap_or_else(|| panic!("no cycles line in {stdout}"));
    // Each load builds the controller's variable table (about 16 kB with its
    // strings): 270 unfreed tables would be more than 4 MB.
    let freed = growth < 1024;
    // The record gives the power of two above the growth: the measured kB
    // vary from run to run, and docs/compatibility.md changes only when
    // its content does (the exact figure is on stderr).
    let bound = (growth.max(1) as u64).next_power_of_two();
    case.record(
        importer,
        &version,
        "300 load/unload cycles free the variable tables (process-heap growth < 1 MB)",
        if freed { "pass" } else { "fail" },
        &format!(
            "at most {bound} kB growth over the last 270 cycles (270 unfreed tables: over 4 MB)"
        ),
    );
    eprintln!(
        "FMI {} {}: process-heap growth over 270 load/unload cycles: {growth} kB",
        fmi.version,
        case.folder()
    );
    assert!(freed, "FMI {} {}: {growth} kB more private memory after 270 load/unload cycles: the tables are not freed at unload", fmi.version, case.folder());
}

#[test]
fn win64_closed_loop_under_wine() {
    wine_closed_loop(FMI2);
}

#[test]
fn x86_64_windows_fmi3_closed_loop_under_wine() {
    wine_closed_loop(FMI3);
}

fn qemu_closed_loop(fmi: Fmi) {
    let check = "closed loop reproduces the golden traces";
    let case = Case::new("aarch64", fmi, "aarch64-linux");
    let Some(libs) = case.loop_binaries(check) else {
        return;
    };
    let cc = "aarch64-linux-gnu-gcc";
    if !have("qemu-aarch64") {
        return case.skip(check, "no qemu-aarch64 (Debian: apt-get install qemu-user)");
    }
    if !have(cc) {
        return case.skip(
            check,
            "no aarch64-linux-gnu-gcc (Debian: gcc-aarch64-linux-gnu)",
        );
    }
    let dir = case.dir();
    let exe = dir.join("master");
    compile(cc, &exe, &["-ldl"]).unwrap();
    let mut cmd = Command::new("qemu-aarch64");
    cmd.args(["-L", "/usr/aarch64-linux-gnu"]).arg(&exe);
    closed_loop(
        &case,
        "qemu-c-master",
        &version_line("qemu-aarch64"),
        cmd,
        host_paths(libs),
        &dir.display().to_string(),
        false,
    );
}

#[test]
fn aarch64_closed_loop_under_qemu() {
    qemu_closed_loop(FMI2);
}

#[test]
fn aarch64_linux_fmi3_closed_loop_under_qemu() {
    qemu_closed_loop(FMI3);
}

/// macOS binaries (FMI 2.0 only) are built but cannot run here: check that
/// each is a 64-bit Mach-O dylib of the folder's CPU that names every fmi2
/// function.
#[test]
fn darwin_dylibs_are_macho_of_the_right_cpu() {
    for (folder, cpu, arch) in [
        ("darwin64", 0x0100_0007u32, "x86_64"),
        ("aarch64-darwin", 0x0100_000c, "arm64"),
    ] {
        let check =
            "Mach-O dylib of the right CPU naming the 34 fmi2 functions (static only, never run)";
        let case = Case::new("darwin", FMI2, folder);
        let Some(libs) = case.binaries(check) else {
            continue;
        };
        for (lib, model) in libs.iter().zip(MODELS) {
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
            case.record(
                "static",
                "-",
                check,
                if ok { "pass" } else { "fail" },
                &format!("[{model}] {arch}"),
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
