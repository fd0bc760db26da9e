//! Generates each model's modelDescription.xml from its variable table and
//! packages the FMUs.
//!
//!   fmu_package write DIR             write DIR/<modelIdentifier>.xml
//!   fmu_package check DIR             exit 1 if DIR differs from what the tables generate
//!   fmu_package package OUTDIR FOLDER=LIB...
//!                                     build OUTDIR/<modelIdentifier>.fmu carrying each
//!                                     LIB as binaries/FOLDER/<modelIdentifier>.<so|dll|dylib>
//!   fmu_package package LIB.so OUTDIR the same with linux64=LIB.so
//!   fmu_package ssp FMUDIR SCENARIODIR OUT.ssp  the closed loop as an SSP package (src/ssp.rs)
//!
//! One shared library per platform serves both models (fmi2Instantiate
//! selects by GUID); each archive carries it once per platform folder.
//! FOLDER is a platform folder of FMI 2.0 (linux64, win64, darwin64) or,
//! for a platform FMI 2.0 has no name for, of FMI 3.0 (aarch64-linux,
//! aarch64-darwin, ...); the file extension follows from it.

use eha_fmu::exported_models;
use eha_fmu::fmi::fmi2::model_description_xml;
use std::io::Write;
use std::path::{Path, PathBuf};
use std::process::ExitCode;

fn fail(msg: String) -> ExitCode {
    eprintln!("error: {msg}");
    ExitCode::from(1)
}

/// One platform's binary: its folder under binaries/ and the library's bytes.
struct Binary {
    folder: String,
    bytes: Vec<u8>,
}

/// Platform folders this packager knows (FMI 2.0 section 2.3, FMI 3.0 section 2.5.1.1).
const FOLDERS: [&str; 12] = [
    "linux64",
    "linux32",
    "win64",
    "win32",
    "darwin64",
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
fn read_binaries(specs: &[&str]) -> Result<Vec<Binary>, String> {
    let mut out: Vec<Binary> = Vec::new();
    for spec in specs {
        let Some((folder, lib)) = spec.split_once('=') else {
            return Err(format!("{spec}: expected FOLDER=LIB, e.g. linux64=target/release/libeha_fmu.so"));
        };
        if !FOLDERS.contains(&folder) {
            return Err(format!(
                "{spec}: unknown platform folder {folder:?} (one of {})",
                FOLDERS.join(", ")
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
            for info in models {
                let xml = match model_description_xml(info) {
                    Ok(x) => x,
                    Err(e) => return fail(e),
                };
                let path = PathBuf::from(dir).join(format!("{}.xml", info.model_identifier));
                if check {
                    if std::fs::read_to_string(&path).ok().as_deref() != Some(xml.as_str()) {
                        stale.push(path.display().to_string());
                    }
                } else if let Err(e) =
                    std::fs::create_dir_all(dir).and_then(|_| std::fs::write(&path, xml))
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
        ["package", first, second, rest @ ..] => {
            // `package LIB.so OUTDIR` (linux64 only) or `package OUTDIR FOLDER=LIB...`
            let (out, specs): (&str, Vec<String>) = if rest.is_empty() && !second.contains('=') {
                (second, vec![format!("linux64={first}")])
            } else {
                (
                    first,
                    std::iter::once(*second)
                        .chain(rest.iter().copied())
                        .map(String::from)
                        .collect(),
                )
            };
            let specs: Vec<&str> = specs.iter().map(String::as_str).collect();
            let binaries = match read_binaries(&specs) {
                Ok(b) => b,
                Err(e) => return fail(e),
            };
            if let Err(e) = std::fs::create_dir_all(out) {
                return fail(format!("{out}: {e}"));
            }
            for info in models {
                let xml = match model_description_xml(info) {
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
        ["ssp", fmus, scenarios, out] => {
            match eha_fmu::ssp::write_package(Path::new(fmus), Path::new(scenarios), Path::new(out))
            {
                Ok(()) => {
                    println!("{out}");
                    ExitCode::SUCCESS
                }
                Err(e) => fail(e),
            }
        }
        _ => {
            eprintln!(
                "usage: fmu_package write DIR | check DIR | package OUTDIR FOLDER=LIB... \
                 | package LIB.so OUTDIR | ssp FMUDIR SCENARIODIR OUT.ssp"
            );
            ExitCode::from(2)
        }
    }
}
