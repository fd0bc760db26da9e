//! The FMU engine: a Co-Simulation master in Rust over any FMI 2.0 or 3.0
//! FMUs, ours or foreign, loaded through their C API (library.rs, the
//! project's own loader), connected by our variable names through the
//! scenario's `[fmus]` map (connect.rs), stepped under either master order
//! with the rows of eha_fmu.cosim (master.rs), and run over campaign
//! batches (campaign.rs). It knows the loop's roles and connector names,
//! not the models inside the FMUs.

pub mod campaign;
pub mod connect;
pub mod description;
pub mod library;
pub mod master;
pub mod parameters;

pub use master::{default_fmu_dir, Engine, FmuScenario, RunError};

/// The 17 columns of eha_fmu.cosim's trace (its COLUMNS): the first 17 of
/// closed_loop::COLUMNS.
pub const COSIM_COLUMNS: usize = 17;

/// A number as numpy.savetxt writes it by default ('%.18e'): 18 digits
/// after the point and a signed exponent of at least two digits.
pub fn format_e18(x: f64) -> String {
    if !x.is_finite() {
        return if x.is_nan() {
            "nan".into()
        } else if x > 0.0 {
            "inf".into()
        } else {
            "-inf".into()
        };
    }
    let s = format!("{x:.18e}");
    match s.split_once('e') {
        Some((m, e)) => {
            let (sign, digits) = match e.strip_prefix('-') {
                Some(d) => ('-', d),
                None => ('+', e),
            };
            format!("{m}e{sign}{digits:0>2}")
        }
        None => s,
    }
}

/// Write the trace as eha-cosim writes NAME_fmu.csv: the header of the 17
/// columns, then one row per step.
pub fn write_cosim_csv(
    trace: &crate::simulation::closed_loop::Trace,
    path: &std::path::Path,
) -> std::io::Result<()> {
    use crate::simulation::closed_loop::COLUMNS;
    use std::io::Write;
    let mut w = std::io::BufWriter::new(std::fs::File::create(path)?);
    writeln!(w, "{}", COLUMNS[..COSIM_COLUMNS].join(","))?;
    for k in 0..trace.rows() {
        let line: Vec<String> = trace.row(k)[..COSIM_COLUMNS]
            .iter()
            .map(|v| format_e18(*v))
            .collect();
        writeln!(w, "{}", line.join(","))?;
    }
    w.flush()
}

#[cfg(test)]
mod tests {
    #[test]
    fn numbers_as_numpy_writes_them() {
        assert_eq!(super::format_e18(1.0), "1.000000000000000000e+00");
        assert_eq!(super::format_e18(-2.5e-7), "-2.499999999999999887e-07");
        assert_eq!(super::format_e18(0.1), "1.000000000000000056e-01");
        assert_eq!(super::format_e18(1e100), "1.000000000000000016e+100"); // as Python's "%.18e"
        assert_eq!(super::format_e18(0.0), "0.000000000000000000e+00");
    }
}
