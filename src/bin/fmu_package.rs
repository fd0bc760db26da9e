//! Generates each model's modelDescription.xml (FMI 2.0 and FMI 3.0) from
//! its variable table and packages the FMUs.
//!
//!   fmu_package write DIR             write DIR/<id>.xml (2.0) and DIR/fmi3/<id>.xml (3.0)
//!   fmu_package check DIR             exit 1 if DIR differs from what the tables generate
//!   fmu_package package LIB.so OUTDIR build OUTDIR/<id>.fmu (FMI 2.0, binaries/linux64)
//!   fmu_package package-fmi VERSION OUTDIR FOLDER=LIB [FOLDER=LIB ...]
//!                                     build OUTDIR/<id>.fmu for FMI VERSION (2 or 3) with
//!                                     each LIB as binaries/FOLDER/<id>.<LIB's extension>
//!   fmu_package ssp FMUDIR SCENARIODIR OUT.ssp  the closed loop as an SSP package (src/ssp.rs)
//!
//! One shared library serves both models (instantiation selects by GUID /
//! instantiation token); each archive carries it under the model's name.
//! FMI 3.0 names platform folders by tuple (x86_64-linux, x86_64-windows,
//! aarch64-linux, ...), FMI 2.0 by linux64, win64, ...

use eha_fmu::exported_models;
use eha_fmu::fmi::fmi2::model_description_xml;
use eha_fmu::fmi::fmi3::model_description::model_description_xml as model_description_xml_3;
use eha_fmu::fmi::ModelInfo;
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

/// Write an FMU archive: modelDescription.xml and one binary per platform
/// folder, named `<id>.<extension of the library file>`.
fn write_fmu(path: &Path, xml: &str, libs: &[(String, PathBuf)], id: &str) -> Result<(), String> {
    let file = std::fs::File::create(path).map_err(|e| format!("{}: {e}", path.display()))?;
    let mut zip = zip::ZipWriter::new(file);
    let opts = zip::write::SimpleFileOptions::default()
        .compression_method(zip::CompressionMethod::Deflated);
    let err = |e: &dyn std::fmt::Display| format!("{}: {e}", path.display());
    zip.start_file("modelDescription.xml", opts)
        .map_err(|e| err(&e))?;
    zip.write_all(xml.as_bytes()).map_err(|e| err(&e))?;
    for (folder, lib) in libs {
        let bytes = std::fs::read(lib).map_err(|e| format!("{}: {e}", lib.display()))?;
        let ext = lib.extension().and_then(|e| e.to_str()).ok_or_else(|| {
            format!(
                "{}: the library needs an extension (.so, .dll, .dylib)",
                lib.display()
            )
        })?;
        zip.start_file(
            format!("binaries/{folder}/{id}.{ext}"),
            opts.unix_permissions(0o755),
        )
        .map_err(|e| err(&e))?;
        zip.write_all(&bytes).map_err(|e| err(&e))?;
    }
    zip.finish().map_err(|e| err(&e))?;
    Ok(())
}

fn write_zip(path: &Path, xml: &str, lib: &[u8], id: &str) -> Result<(), String> {
    let file = std::fs::File::create(path).map_err(|e| format!("{}: {e}", path.display()))?;
    let mut zip = zip::ZipWriter::new(file);
    let opts = zip::write::SimpleFileOptions::default()
        .compression_method(zip::CompressionMethod::Deflated);
    let err = |e: &dyn std::fmt::Display| format!("{}: {e}", path.display());
    zip.start_file("modelDescription.xml", opts)
        .map_err(|e| err(&e))?;
    zip.write_all(xml.as_bytes()).map_err(|e| err(&e))?;
    zip.start_file(
        format!("binaries/linux64/{id}.so"),
        opts.unix_permissions(0o755),
    )
    .map_err(|e| err(&e))?;
    zip.write_all(lib).map_err(|e| err(&e))?;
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
        ["package", lib, out] => {
            let bytes = match std::fs::read(lib) {
                Ok(b) => b,
                Err(e) => return fail(format!("{lib}: {e}")),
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
                if let Err(e) = write_zip(&path, &xml, &bytes, info.model_identifier) {
                    return fail(e);
                }
                println!("{}", path.display());
            }
            ExitCode::SUCCESS
        }
        ["package-fmi", version, out, libs @ ..] if !libs.is_empty() => {
            let mut pairs = Vec::new();
            for arg in libs {
                let Some((folder, lib)) = arg.split_once('=') else {
                    return fail(format!("\"{arg}\": expected FOLDER=LIBRARY, e.g. x86_64-linux=target/release/libeha_fmu.so"));
                };
                if folder.is_empty() || folder.contains('/') || folder.contains("..") {
                    return fail(format!("\"{folder}\" is not a platform folder name"));
                }
                pairs.push((folder.to_string(), PathBuf::from(lib)));
            }
            if let Err(e) = std::fs::create_dir_all(out) {
                return fail(format!("{out}: {e}"));
            }
            for info in models {
                let xml = match description(version, info) {
                    Ok(x) => x,
                    Err(e) => return fail(e),
                };
                let path = PathBuf::from(out).join(format!("{}.fmu", info.model_identifier));
                if let Err(e) = write_fmu(&path, &xml, &pairs, info.model_identifier) {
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
            eprintln!("usage: fmu_package write DIR | check DIR | package LIB.so OUTDIR | package-fmi VERSION OUTDIR FOLDER=LIB... | ssp FMUDIR SCENARIODIR OUT.ssp");
            ExitCode::from(2)
        }
    }
}
