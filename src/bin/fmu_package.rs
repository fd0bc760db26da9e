//! Generates each model's modelDescription.xml (FMI 2.0 and FMI 3.0) from
//! its variable table and packages the FMUs.
//!
//!   fmu_package write DIR             write DIR/<id>.xml (2.0) and DIR/fmi3/<id>.xml (3.0)
//!   fmu_package check DIR             exit 1 if DIR differs from what the tables generate
//!   fmu_package package-fmi VERSION OUTDIR FOLDER=LIB...
//!                                     build OUTDIR/<id>.fmu for FMI VERSION (2 or 3) carrying
//!                                     each LIB as binaries/FOLDER/<id>.<so|dll|dylib>
//!   fmu_package package OUTDIR FOLDER=LIB...   the same for FMI 2.0
//!   fmu_package package LIB.so OUTDIR the same with linux64=LIB.so
//!   fmu_package ssp FMUDIR SCENARIODIR OUT.ssp  the closed loop as an SSP package (src/ssp.rs)
//!   fmu_package ssp-scenario SCENARIO.toml OUT.ssp [--fmu-dir DIR]
//!                                     one scenario's loop, foreign FMUs of its [fmus] included,
//!                                     as an SSP package (src/ssp/scenario.rs); DIR holds our
//!                                     FMUs for the roles [fmus] does not name (default: as
//!                                     eha cosim's, EHA_FMU_DIR, else fmu/ of the checkout)
//!
//! One shared library per platform serves both models (instantiation selects
//! by GUID / instantiation token); each archive carries it once per platform
//! folder. FMI 2.0 names folders linux64, win64, darwin64; for a platform
//! FMI 2.0 has no name for, the FMI 3.0 tuple is used (aarch64-linux,
//! aarch64-darwin). FMI 3.0 names every folder by tuple (x86_64-linux,
//! x86_64-windows, aarch64-linux, ...). The file extension follows from it.

use eha::fmi::fmi2::model_description_xml;
use eha::fmi::fmi3::model_description::model_description_xml as model_description_xml_3;
use eha::fmi::ModelInfo;
use eha_fmu::exported_models;
use std::io::Write;
use std::path::{Path, PathBuf};
use std::process::ExitCode;

fn fail(msg: String) -> ExitCode {
    eprintln!("error: {msg}");
    ExitCode::from(1)
}

/// The modelDescription.xml of `info` for FMI `version` ("2" or "3").
fn description(version: &str, info: &ModelInfo) -> Result<String, String> {
    match version {
        "2" | "2.0" => model_description_xml(info),
        "3" | "3.0" => model_description_xml_3(info),
        v => Err(format!("unknown FMI version \"{v}\" (expected 2 or 3)")),
    }
}

/// One platform's binary: its folder under binaries/ and the library's bytes.
struct Binary {
    folder: String,
    bytes: Vec<u8>,
}

/// Platform folders of FMI 2.0 (section 2.3), with FMI 3.0's names for the
/// platforms FMI 2.0 has none for.
const FOLDERS_2: [&str; 7] = [
    "linux64",
    "linux32",
    "win64",
    "win32",
    "darwin64",
    "aarch64-linux",
    "aarch64-darwin",
];

/// Platform folders of FMI 3.0 (section 2.5.1.1).
const FOLDERS_3: [&str; 7] = [
    "x86_64-linux",
    "aarch64-linux",
    "x86-linux",
    "x86_64-windows",
    "x86-windows",
    "x86_64-darwin",
    "aarch64-darwin",
];

/// The shared-library extension of a platform folder.
fn extension(folder: &str) -> &'static str {
    if folder.starts_with("win") || folder.ends_with("-windows") {
        "dll"
    } else if folder.starts_with("darwin") || folder.ends_with("-darwin") {
        "dylib"
    } else {
        "so"
    }
}

/// FOLDER=LIB arguments, read; a folder named twice or unknown is refused.
fn read_binaries(version: &str, specs: &[&str]) -> Result<Vec<Binary>, String> {
    let folders: &[&str] = if version.starts_with('3') {
        &FOLDERS_3
    } else {
        &FOLDERS_2
    };
    let mut out: Vec<Binary> = Vec::new();
    for spec in specs {
        let Some((folder, lib)) = spec.split_once('=') else {
            return Err(format!(
                "{spec}: expected FOLDER=LIB, e.g. linux64=target/release/libeha_fmu.so"
            ));
        };
        if !folders.contains(&folder) {
            return Err(format!(
                "{spec}: {folder:?} is not an FMI {version} platform folder (one of {})",
                folders.join(", ")
            ));
        }
        if out.iter().any(|b| b.folder == folder) {
            return Err(format!("{spec}: platform folder {folder} given twice"));
        }
        let bytes = std::fs::read(lib).map_err(|e| format!("{lib}: {e}"))?;
        out.push(Binary {
            folder: folder.to_string(),
            bytes,
        });
    }
    if out.is_empty() {
        return Err("no binary given (FOLDER=LIB)".into());
    }
    Ok(out)
}

fn write_zip(path: &Path, xml: &str, binaries: &[Binary], id: &str) -> Result<(), String> {
    let file = std::fs::File::create(path).map_err(|e| format!("{}: {e}", path.display()))?;
    let mut zip = zip::ZipWriter::new(file);
    let opts = zip::write::SimpleFileOptions::default()
        .compression_method(zip::CompressionMethod::Deflated);
    let err = |e: &dyn std::fmt::Display| format!("{}: {e}", path.display());
    zip.start_file("modelDescription.xml", opts)
        .map_err(|e| err(&e))?;
    zip.write_all(xml.as_bytes()).map_err(|e| err(&e))?;
    for b in binaries {
        zip.start_file(
            format!("binaries/{}/{id}.{}", b.folder, extension(&b.folder)),
            opts.unix_permissions(0o755),
        )
        .map_err(|e| err(&e))?;
        zip.write_all(&b.bytes).map_err(|e| err(&e))?;
    }
    zip.finish().map_err(|e| err(&e))?;
    Ok(())
}

/// Package both models for FMI `version` into OUTDIR.
fn package(version: &str, out: &str, specs: &[&str]) -> ExitCode {
    let binaries = match read_binaries(version, specs) {
        Ok(b) => b,
        Err(e) => return fail(e),
    };
    if let Err(e) = std::fs::create_dir_all(out) {
        return fail(format!("{out}: {e}"));
    }
    for info in exported_models() {
        let xml = match description(version, info) {
            Ok(x) => x,
            Err(e) => return fail(e),
        };
        let path = PathBuf::from(out).join(format!("{}.fmu", info.model_identifier));
        if let Err(e) = write_zip(&path, &xml, &binaries, info.model_identifier) {
            return fail(e);
        }
        println!("{}", path.display());
    }
    ExitCode::SUCCESS
}

fn main() -> ExitCode {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let models = exported_models();
    match args
        .iter()
        .map(String::as_str)
        .collect::<Vec<_>>()
        .as_slice()
    {
        ["write", dir] | ["check", dir] => {
            let check = args[0] == "check";
            let mut stale = Vec::new();
            for (version, info) in models.iter().flat_map(|m| [("2", *m), ("3", *m)]) {
                let xml = match description(version, info) {
                    Ok(x) => x,
                    Err(e) => return fail(e),
                };
                let dir = if version == "3" {
                    PathBuf::from(dir).join("fmi3")
                } else {
                    PathBuf::from(dir)
                };
                let path = dir.join(format!("{}.xml", info.model_identifier));
                if check {
                    if std::fs::read_to_string(&path).ok().as_deref() != Some(xml.as_str()) {
                        stale.push(path.display().to_string());
                    }
                } else if let Err(e) =
                    std::fs::create_dir_all(&dir).and_then(|_| std::fs::write(&path, xml))
                {
                    return fail(format!("{}: {e}", path.display()));
                }
            }
            if !stale.is_empty() {
                return fail(format!(
                    "stale (run `fmu_package write modelDescription`): {}",
                    stale.join(", ")
                ));
            }
            ExitCode::SUCCESS
        }
        ["package", lib, out] if !out.contains('=') => {
            package("2", out, &[format!("linux64={lib}").as_str()])
        }
        ["package", out, specs @ ..] if !specs.is_empty() => package("2", out, specs),
        ["package-fmi", version, out, specs @ ..] if !specs.is_empty() => {
            package(version, out, specs)
        }
        ["ssp", fmus, scenarios, out] => {
            match eha::ssp::write_package(Path::new(fmus), Path::new(scenarios), Path::new(out)) {
                Ok(()) => {
                    println!("{out}");
                    ExitCode::SUCCESS
                }
                Err(e) => fail(e),
            }
        }
        ["ssp-scenario", scenario, out, rest @ ..] => {
            let fmu_dir = match rest {
                [] => eha::cosim::default_fmu_dir(),
                ["--fmu-dir", d] => PathBuf::from(d),
                _ => {
                    return fail(format!(
                        "ssp-scenario: unexpected arguments {rest:?} (only --fmu-dir DIR)"
                    ))
                }
            };
            match eha::ssp::scenario::write_package(Path::new(scenario), &fmu_dir, Path::new(out)) {
                Ok(p) => {
                    // as eha cosim prints them: our names, theirs in parentheses
                    eprintln!("connections:");
                    for c in &p.connections {
                        eprintln!("{c}");
                    }
                    println!("{out}");
                    ExitCode::SUCCESS
                }
                Err(e) => fail(format!("ssp-scenario: {e}")),
            }
        }
        _ => {
            eprintln!("usage: fmu_package write DIR | check DIR | package-fmi VERSION OUTDIR FOLDER=LIB... | package OUTDIR FOLDER=LIB... | package LIB.so OUTDIR | ssp FMUDIR SCENARIODIR OUT.ssp | ssp-scenario SCENARIO.toml OUT.ssp [--fmu-dir DIR]");
            ExitCode::from(2)
        }
    }
}
