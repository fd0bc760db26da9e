//! The GUID of a model: SHA-256 over the model identifier, every row of the
//! variable table (in table order) and the start values, formatted as a
//! braced RFC 9562 version-8 UUID. It changes exactly when the interface an
//! importer sees in modelDescription.xml changes, and is identical across
//! builds and platforms (only fixed-width little-endian encodings and the
//! bit patterns of the f64 start values enter the hash).
//!
//! The same function feeds modelDescription.xml and the check in
//! fmi2Instantiate, so they cannot disagree.

use std::sync::OnceLock;

use sha2::{Digest, Sha256};

use super::model::{Causality, ModelInfo, VarType, Variability};
use super::variables::{start_value, StartValue};

/// "{" + 8-4-4-4-12 hex digits + "}".
pub const GUID_LEN: usize = 38;

struct Slot {
    model_identifier: &'static str,
    text: [u8; GUID_LEN],
}

/// Per-model cache, keyed by model identifier (unique per FMU). Stored
/// inline in statics, so nothing is allocated for it and nothing is left
/// behind when an importer unloads the library (fmpy unloads it at every
/// fmi2FreeInstance). With more models than slots every call still works but
/// recomputes and leaks 38 bytes; the crate has two models.
const SLOTS: usize = 32;
static CACHE: [OnceLock<Slot>; SLOTS] = [const { OnceLock::new() }; SLOTS];

/// The GUID of `info`, computed on first use (it instantiates the model once
/// to read the start values).
pub fn guid(info: &ModelInfo) -> &'static str {
    for slot in CACHE.iter() {
        let entry = slot.get_or_init(|| Slot {
            model_identifier: info.model_identifier,
            text: compute(info),
        });
        if entry.model_identifier == info.model_identifier {
            // The text is ASCII by construction.
            return std::str::from_utf8(&entry.text).unwrap_or("");
        }
    }
    let text = compute(info);
    Box::leak(String::from_utf8_lossy(&text).into_owned().into_boxed_str())
}

fn compute(info: &ModelInfo) -> [u8; GUID_LEN] {
    let mut h = Sha256::new();
    // Domain separation: a different scheme must never collide with this one.
    h.update(b"eha_fmu fmi2 guid v1\0");
    put_str(&mut h, info.model_identifier);
    let vars = (info.variables)();
    h.update((vars.len() as u64).to_le_bytes());
    let model = (info.instantiate)();
    for v in vars {
        put_str(&mut h, &v.name);
        h.update(v.vr.to_le_bytes());
        h.update([
            match v.ty {
                VarType::Real => 1u8,
                VarType::Integer => 2,
                VarType::Boolean => 3,
            },
            match v.causality {
                Causality::Parameter => 1u8,
                Causality::Input => 2,
                Causality::Output => 3,
            },
            match v.variability {
                Variability::Fixed => 1u8,
                Variability::Tunable => 2,
                Variability::Discrete => 3,
                Variability::Continuous => 4,
            },
        ]);
        put_str(&mut h, v.unit);
        put_str(&mut h, &v.description);
        match start_value(model.as_ref(), v) {
            None => h.update([0u8]),
            Some(StartValue::Real(x)) => {
                h.update([1u8]);
                h.update(x.to_bits().to_le_bytes());
            }
            Some(StartValue::Integer(n)) => {
                h.update([2u8]);
                h.update(n.to_le_bytes());
            }
            Some(StartValue::Boolean(b)) => h.update([3u8, b as u8]),
        }
    }
    let digest = h.finalize();
    let mut b = [0u8; 16];
    b.copy_from_slice(&digest[..16]);
    // RFC 9562: version 8 (custom, here SHA-256 based), variant 0b10.
    b[6] = (b[6] & 0x0f) | 0x80;
    b[8] = (b[8] & 0x3f) | 0x80;
    format_braced(&b)
}

fn put_str(h: &mut Sha256, s: &str) {
    h.update((s.len() as u64).to_le_bytes());
    h.update(s.as_bytes());
}

fn format_braced(b: &[u8; 16]) -> [u8; GUID_LEN] {
    const HEX: &[u8; 16] = b"0123456789abcdef";
    let mut out = [0u8; GUID_LEN];
    out[0] = b'{';
    let mut pos = 1;
    for (i, byte) in b.iter().enumerate() {
        if matches!(i, 4 | 6 | 8 | 10) {
            out[pos] = b'-';
            pos += 1;
        }
        out[pos] = HEX[(byte >> 4) as usize];
        out[pos + 1] = HEX[(byte & 0x0f) as usize];
        pos += 2;
    }
    out[pos] = b'}';
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::test_support::{COUNTER_INFO, OTHER_INFO};

    #[test]
    fn guid_is_well_formed_stable_and_distinct() {
        let g = guid(&COUNTER_INFO);
        assert_eq!(g.len(), GUID_LEN);
        assert!(g.starts_with('{') && g.ends_with('}'));
        let parts: Vec<&str> = g[1..g.len() - 1].split('-').collect();
        assert_eq!(
            parts.iter().map(|p| p.len()).collect::<Vec<_>>(),
            [8, 4, 4, 4, 12]
        );
        assert!(parts[2].starts_with('8'), "version 8: {g}");
        assert!(
            matches!(parts[3].as_bytes()[0], b'8' | b'9' | b'a' | b'b'),
            "variant: {g}"
        );
        // Cached and recomputed values agree, i.e. the hash is deterministic.
        assert_eq!(g.as_bytes(), &compute(&COUNTER_INFO));
        assert_eq!(guid(&COUNTER_INFO), g);
        assert_ne!(guid(&OTHER_INFO), g);
    }

    /// Pins the value: a change here means every exported FMU's GUID would
    /// change for the same table, i.e. the hash scheme changed.
    #[test]
    fn guid_is_pinned() {
        assert_eq!(guid(&COUNTER_INFO), crate::test_support::COUNTER_GUID);
    }
}
