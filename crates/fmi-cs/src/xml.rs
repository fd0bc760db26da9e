//! What both modelDescription.xml writers (FMI 2.0, FMI 3.0) share: number
//! formatting, the `initial` attribute of our causalities, and element
//! functions over quick-xml.

use std::io;

use quick_xml::Writer;

use super::model::Causality;

/// The generator named in modelDescription.xml.
pub const GENERATION_TOOL: &str = concat!("eha_fmu ", env!("CARGO_PKG_VERSION"));

/// Shortest text that parses back to exactly `x` (Rust's `{:?}` for f64),
/// spelled as xs:double wants the special values.
pub fn format_real(x: f64) -> String {
    if x.is_nan() {
        "NaN".into()
    } else if x == f64::INFINITY {
        "INF".into()
    } else if x == f64::NEG_INFINITY {
        "-INF".into()
    } else {
        format!("{x:?}")
    }
}

pub fn bool_text(b: bool) -> &'static str {
    if b {
        "true"
    } else {
        "false"
    }
}

/// The `initial` attribute our causalities get (FMI 2.0 section 2.2.7):
/// parameters are "exact" (their start value is used as is), outputs are
/// "calculated" (no start value allowed), inputs have none.
pub fn initial(c: Causality) -> Option<&'static str> {
    match c {
        Causality::Parameter => Some("exact"),
        Causality::Input => None,
        Causality::Output => Some("calculated"),
    }
}

pub type Attrs = Vec<(&'static str, String)>;

pub fn empty<W: io::Write>(w: &mut Writer<W>, name: &'static str, attrs: &Attrs) -> io::Result<()> {
    w.create_element(name)
        .with_attributes(attrs.iter().map(|(k, v)| (*k, v.as_str())))
        .write_empty()?;
    Ok(())
}

pub fn nested<W: io::Write>(
    w: &mut Writer<W>,
    name: &'static str,
    attrs: &Attrs,
    inner: impl FnOnce(&mut Writer<W>) -> io::Result<()>,
) -> io::Result<()> {
    w.create_element(name)
        .with_attributes(attrs.iter().map(|(k, v)| (*k, v.as_str())))
        .write_inner_content(inner)?;
    Ok(())
}
