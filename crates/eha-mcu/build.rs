//! The linker script's memory map, and the cases to run: the file
//! EHA_MCU_CASES names (written by tests/mcu.rs), embedded in the image.
use std::path::PathBuf;

fn main() {
    let out = PathBuf::from(std::env::var_os("OUT_DIR").unwrap());
    std::fs::copy("memory.x", out.join("memory.x")).unwrap();
    println!("cargo:rustc-link-search={}", out.display());
    println!("cargo:rerun-if-changed=memory.x");
    println!("cargo:rerun-if-env-changed=EHA_MCU_CASES");
    let cases = std::env::var_os("EHA_MCU_CASES")
        .map(PathBuf::from)
        .unwrap_or_else(|| out.join("no-cases.bin"));
    if !cases.exists() {
        // postcard's empty sequence: a build without cases runs nothing
        std::fs::write(&cases, [0u8]).unwrap();
    }
    println!("cargo:rerun-if-changed={}", cases.display());
    std::fs::copy(&cases, out.join("cases.bin")).unwrap();
}
