//! Generates each model's modelDescription.xml from its variable table and
//! packages the FMUs.
//!
//!   fmu_package write DIR             write DIR/<modelIdentifier>.xml
//!   fmu_package check DIR             exit 1 if DIR differs from what the tables generate
//!   fmu_package package LIB.so OUTDIR build OUTDIR/<modelIdentifier>.fmu
//!   fmu_package ssp FMUDIR SCENARIODIR OUT.ssp  the closed loop as an SSP package (src/ssp.rs)
//!
//! One shared library serves both models (fmi2Instantiate selects by GUID);
//! each archive carries it as binaries/linux64/<modelIdentifier>.so.

use eha_fmu::exported_models;
use eha_fmu::fmi::fmi2::model_description_xml;
use std::io::Write;
use std::path::{Path, PathBuf};
use std::process::ExitCode;

fn fail(msg: String) -> ExitCode {
    eprintln!("error: {msg}");
    ExitCode::from(1)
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
            eprintln!("usage: fmu_package write DIR | check DIR | package LIB.so OUTDIR | ssp FMUDIR SCENARIODIR OUT.ssp");
            ExitCode::from(2)
        }
    }
}
