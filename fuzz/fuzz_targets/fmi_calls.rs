//! Coverage-guided: random sequences of FMI calls with random arguments
//! against both models (see ../driver.rs for what is checked).
//!
//!     cd fuzz && cargo +nightly fuzz run fmi_calls -- -max_total_time=600
#![no_main]

use libfuzzer_sys::fuzz_target;

#[path = "../driver.rs"]
mod driver;

fuzz_target!(|data: &[u8]| {
    driver::run(data);
});
