//! include/eha_controller.h is cbindgen's output for src/lib.rs, as
//! committed: a change of the API without its header fails here.
//! `EHA_HEADER_WRITE=1 cargo test -p eha-capi --test header` rewrites it.

use std::path::PathBuf;

#[test]
fn the_committed_header_is_cbindgens_output() {
    let dir = PathBuf::from(env!("CARGO_MANIFEST_DIR"));
    let config = cbindgen::Config::from_file(dir.join("cbindgen.toml")).unwrap();
    let mut out = Vec::new();
    cbindgen::Builder::new()
        .with_crate(&dir)
        .with_config(config)
        .generate()
        .expect("cbindgen")
        .write(&mut out);
    let path = dir.join("include/eha_controller.h");
    if std::env::var_os("EHA_HEADER_WRITE").is_some() {
        std::fs::write(&path, &out).unwrap();
    }
    let committed = std::fs::read(&path).unwrap_or_default();
    assert!(
        committed == out,
        "{} is not cbindgen's output for src/lib.rs: EHA_HEADER_WRITE=1 cargo test -p eha-capi --test header",
        path.display()
    );
}
