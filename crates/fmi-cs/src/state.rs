//! FMU states (FMI 2.0 section 2.1.8): fmi2Get/Set/FreeFMUstate and their
//! serialization.
//!
//! A state holds a deep copy of the model and the layer's own fields
//! (`LayerFields`), never callbacks, names or pointers, so it can be set into
//! any instance of the same model. It starts with a tag and carries the
//! owning model's GUID inline: a pointer from the other FMU (same code, other
//! library copy) or any other object is refused instead of misread.
//!
//! Serialized layout (all integers little-endian):
//! ```text
//! magic "EHAFMI2S"          8 bytes
//! format version            u32 (= 1)
//! GUID length, GUID bytes   u32, n bytes
//! payload length            u64
//! payload:
//!   FMI state               u8   (FmiState code; never StartAndEnd/Fatal)
//!   terminated              u8   (0/1)
//!   flags                   u8   (bit 0: stop time defined, bit 1: tolerance defined)
//!   time, start time, stop time, tolerance, last successful time   5 x f64
//!   model payload length    u64
//!   model payload           Model::serialize
//! checksum                  u64  FNV-1a 64 over every byte before it
//! ```
//! Bytes after the checksum are ignored (a buffer larger than needed).

use std::os::raw::c_void;

use super::guid::GUID_LEN;
use super::instance::{FmuStatePtr, Instance, LayerFields};
use super::model::Model;
use super::state_machine::FmiState;
use super::status::Status;

pub const STATE_TAG: u64 = u64::from_le_bytes(*b"ehaFMU2s");
pub const MAGIC: [u8; 8] = *b"EHAFMI2S";
pub const FORMAT_VERSION: u32 = 1;
/// state, terminated, flags, five f64, model length.
const FIXED_PAYLOAD: usize = 3 + 5 * 8 + 8;
/// A GUID longer than this is certainly not one of ours; refusing it early
/// keeps a corrupted length from being trusted.
const MAX_GUID_LEN: usize = 256;

#[repr(C)]
pub struct FmuState {
    tag: u64,
    guid: [u8; GUID_LEN],
    fields: LayerFields,
    model: Box<dyn Model>,
    /// Serialized bytes, computed by fmi2SerializedFMUstateSize and reused
    /// by fmi2SerializeFMUstate; dropped when the state is overwritten.
    serialized: Option<Vec<u8>>,
}

fn guid_bytes(guid: &str) -> [u8; GUID_LEN] {
    let mut out = [0u8; GUID_LEN];
    let n = guid.len().min(GUID_LEN);
    out[..n].copy_from_slice(&guid.as_bytes()[..n]);
    out
}

/// FNV-1a, 64 bit: detects accidental corruption; not a security measure.
pub fn fnv1a64(bytes: &[u8]) -> u64 {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for &b in bytes {
        h ^= b as u64;
        h = h.wrapping_mul(0x0000_0100_0000_01b3);
    }
    h
}

/// The serialized form of a state (see the module documentation).
pub fn encode(guid: &str, fields: &LayerFields, model: &dyn Model) -> Result<Vec<u8>, String> {
    let mut model_bytes = Vec::new();
    model.serialize(&mut model_bytes)?;
    let mut out = Vec::with_capacity(64 + guid.len() + FIXED_PAYLOAD + model_bytes.len());
    out.extend_from_slice(&MAGIC);
    out.extend_from_slice(&FORMAT_VERSION.to_le_bytes());
    out.extend_from_slice(&(guid.len() as u32).to_le_bytes());
    out.extend_from_slice(guid.as_bytes());
    out.extend_from_slice(&((FIXED_PAYLOAD + model_bytes.len()) as u64).to_le_bytes());
    out.push(fields.state as u8);
    out.push(fields.terminated as u8);
    out.push(fields.stop_time.is_some() as u8 | (fields.tolerance.is_some() as u8) << 1);
    for x in [
        fields.time,
        fields.start_time,
        fields.stop_time.unwrap_or(0.0),
        fields.tolerance.unwrap_or(0.0),
        fields.last_successful_time,
    ] {
        out.extend_from_slice(&x.to_le_bytes());
    }
    out.extend_from_slice(&(model_bytes.len() as u64).to_le_bytes());
    out.extend_from_slice(&model_bytes);
    let sum = fnv1a64(&out);
    out.extend_from_slice(&sum.to_le_bytes());
    Ok(out)
}

struct Cursor<'a> {
    bytes: &'a [u8],
    pos: usize,
}

impl<'a> Cursor<'a> {
    fn take(&mut self, n: usize, what: &str) -> Result<&'a [u8], String> {
        let end = self
            .pos
            .checked_add(n)
            .filter(|&e| e <= self.bytes.len())
            .ok_or_else(|| {
                format!(
                    "truncated serialized FMU state: {} bytes end inside the {what}",
                    self.bytes.len()
                )
            })?;
        let s = &self.bytes[self.pos..end];
        self.pos = end;
        Ok(s)
    }
    fn array<const N: usize>(&mut self, what: &str) -> Result<[u8; N], String> {
        let mut a = [0u8; N];
        a.copy_from_slice(self.take(N, what)?);
        Ok(a)
    }
    fn u8(&mut self, what: &str) -> Result<u8, String> {
        Ok(self.array::<1>(what)?[0])
    }
    fn u32(&mut self, what: &str) -> Result<u32, String> {
        Ok(u32::from_le_bytes(self.array(what)?))
    }
    fn u64(&mut self, what: &str) -> Result<u64, String> {
        Ok(u64::from_le_bytes(self.array(what)?))
    }
    fn f64(&mut self, what: &str) -> Result<f64, String> {
        Ok(f64::from_le_bytes(self.array(what)?))
    }
}

/// Check and parse serialized bytes made for the model with `expected_guid`.
/// Returns the layer fields and the model payload; never panics.
/// `id_name`: what the face calls `expected_guid` in messages.
pub fn decode<'a>(
    bytes: &'a [u8],
    expected_guid: &str,
    id_name: &str,
) -> Result<(LayerFields, &'a [u8]), String> {
    let mut c = Cursor { bytes, pos: 0 };
    if bytes.len() < MAGIC.len() || bytes[..MAGIC.len()] != MAGIC {
        return Err("not a serialized FMU state of this FMU (wrong magic bytes)".into());
    }
    c.pos = MAGIC.len();
    let version = c.u32("format version")?;
    if version != FORMAT_VERSION {
        return Err(format!(
            "unsupported serialized FMU state format version {version} (this FMU reads version {FORMAT_VERSION})"
        ));
    }
    let guid_len = c.u32("GUID length")? as usize;
    if guid_len > MAX_GUID_LEN {
        return Err(format!(
            "corrupted serialized FMU state: GUID length {guid_len}"
        ));
    }
    let guid = c.take(guid_len, "GUID")?;
    let payload_len = c.u64("payload length")?;
    let payload_len = usize::try_from(payload_len)
        .ok()
        .filter(|&n| n >= FIXED_PAYLOAD)
        .ok_or_else(|| format!("corrupted serialized FMU state: payload length {payload_len}"))?;
    let payload = c.take(payload_len, "payload")?;
    let checked_end = c.pos;
    let stored_sum = c.u64("checksum")?;
    if fnv1a64(&bytes[..checked_end]) != stored_sum {
        return Err("corrupted serialized FMU state (checksum mismatch)".into());
    }
    if guid != expected_guid.as_bytes() {
        return Err(format!(
            "the serialized FMU state belongs to the FMU with {id_name} {}, not to this one ({expected_guid})",
            String::from_utf8_lossy(guid)
        ));
    }

    let mut p = Cursor {
        bytes: payload,
        pos: 0,
    };
    let code = p.u8("FMI state")?;
    let state = FmiState::from_stored(code)
        .ok_or_else(|| format!("corrupted serialized FMU state: FMI state code {code}"))?;
    let terminated = match p.u8("terminated flag")? {
        0 => false,
        1 => true,
        b => {
            return Err(format!(
                "corrupted serialized FMU state: terminated flag {b}"
            ))
        }
    };
    let flags = p.u8("flags")?;
    if flags & !3 != 0 {
        return Err(format!("corrupted serialized FMU state: flags {flags:#x}"));
    }
    let time = p.f64("time")?;
    let start_time = p.f64("start time")?;
    let stop_time = p.f64("stop time")?;
    let tolerance = p.f64("tolerance")?;
    let last_successful_time = p.f64("last successful time")?;
    if ![time, start_time, stop_time, tolerance, last_successful_time]
        .iter()
        .all(|x| x.is_finite())
    {
        return Err("corrupted serialized FMU state: a time is not finite".into());
    }
    let model_len = p.u64("model payload length")?;
    if model_len != (payload_len - FIXED_PAYLOAD) as u64 {
        return Err(format!(
            "corrupted serialized FMU state: model payload length {model_len} in a payload of {payload_len} bytes"
        ));
    }
    let fields = LayerFields {
        state,
        time,
        start_time,
        stop_time: (flags & 1 != 0).then_some(stop_time),
        tolerance: (flags & 2 != 0).then_some(tolerance),
        last_successful_time,
        terminated,
    };
    Ok((fields, &payload[FIXED_PAYLOAD..]))
}

impl Instance {
    /// Interpret an importer's FMUstate pointer as one of this model's states.
    ///
    /// # Safety
    /// `p` must be NULL or point to readable memory (an FMU state from any
    /// FMU); a dangling pointer cannot be detected.
    unsafe fn own_state<'a>(&self, p: FmuStatePtr) -> Result<&'a mut FmuState, String> {
        if p.is_null() {
            return Err(format!("{} is NULL", self.face.fmu_state_arg));
        }
        let s = p as *mut FmuState;
        if !s.is_aligned() || (*s).tag != STATE_TAG {
            return Err(format!(
                "{} was not created by this FMU",
                self.face.fmu_state_arg
            ));
        }
        if (*s).guid != guid_bytes(self.guid) {
            return Err(format!(
                "{} belongs to the FMU with {} {}, not to this one ({})",
                self.face.fmu_state_arg,
                self.face.id_name,
                String::from_utf8_lossy(&(*s).guid),
                self.guid
            ));
        }
        Ok(&mut *s)
    }

    fn new_state_box(&self, fields: LayerFields, model: Box<dyn Model>) -> FmuStatePtr {
        Box::into_raw(Box::new(FmuState {
            tag: STATE_TAG,
            guid: guid_bytes(self.guid),
            fields,
            model,
            serialized: None,
        })) as *mut c_void
    }

    /// fmi2GetFMUstate. A non-NULL `*slot` must be a state of this model and
    /// is overwritten in place (FMI 2.0 section 2.1.8).
    ///
    /// # Safety
    /// `*slot` must be NULL or a pointer returned by this FMU.
    pub unsafe fn get_fmu_state(&mut self, func: &str, slot: Option<&mut FmuStatePtr>) -> Status {
        if let Err(s) = self.check(func, self.face.table.fmu_state) {
            return s;
        }
        let Some(slot) = slot else {
            return self.error(
                func,
                &format!("{} must not be NULL", self.face.fmu_state_arg),
            );
        };
        if slot.is_null() {
            *slot = self.new_state_box(self.fields, self.model.clone_box());
        } else {
            match self.own_state(*slot) {
                Ok(st) => {
                    st.fields = self.fields;
                    st.model = self.model.clone_box();
                    st.serialized = None;
                }
                Err(msg) => {
                    return self.error(func, &format!("{msg}; pass NULL to get a new state"))
                }
            }
        }
        self.log
            .event(|| format!("{func}: state saved at t = {:?}", self.fields.time));
        Status::OK
    }

    /// fmi2SetFMUstate: restores the model and the layer's fields, including
    /// the FMI state the copy was taken in (e.g. StepComplete after an
    /// error: the recovery FMI 2.0 section 2.1.3 describes).
    ///
    /// # Safety
    /// `p` must be NULL or a pointer returned by an FMU.
    pub unsafe fn set_fmu_state(&mut self, func: &str, p: FmuStatePtr) -> Status {
        if let Err(s) = self.check(func, self.face.table.set_fmu_state) {
            return s;
        }
        match self.own_state(p) {
            Ok(st) => {
                self.model = st.model.clone_box();
                self.fields = st.fields;
                self.log.event(|| {
                    format!(
                        "{func}: state restored: t = {:?}, state {}",
                        self.fields.time,
                        (self.face.state_name)(self.fields.state)
                    )
                });
                Status::OK
            }
            Err(msg) => self.error(func, &msg),
        }
    }

    /// fmi2FreeFMUstate: NULL (either pointer) is ignored.
    ///
    /// # Safety
    /// `*slot` must be NULL or a pointer returned by an FMU, not yet freed.
    pub unsafe fn free_fmu_state(&mut self, func: &str, slot: Option<&mut FmuStatePtr>) -> Status {
        if let Err(s) = self.check(func, self.face.table.fmu_state) {
            return s;
        }
        let Some(slot) = slot else { return Status::OK };
        if slot.is_null() {
            return Status::OK;
        }
        match self.own_state(*slot) {
            Ok(st) => {
                st.tag = 0; // a second free of the same pointer is then refused
                drop(Box::from_raw(st as *mut FmuState));
                *slot = std::ptr::null_mut();
                Status::OK
            }
            Err(msg) => self.error(func, &msg),
        }
    }

    unsafe fn serialized_bytes<'a>(&self, func: &str, p: FmuStatePtr) -> Result<&'a [u8], Status> {
        let st = self.own_state(p).map_err(|msg| self.error(func, &msg))?;
        if st.serialized.is_none() {
            let bytes = encode(self.guid, &st.fields, st.model.as_ref()).map_err(|msg| {
                self.error(
                    func,
                    &format!("the model state cannot be serialized: {msg}"),
                )
            })?;
            st.serialized = Some(bytes);
        }
        Ok(st.serialized.as_deref().unwrap_or(&[]))
    }

    /// # Safety
    /// `p` must be NULL or a pointer returned by an FMU.
    pub unsafe fn serialized_fmu_state_size(
        &mut self,
        func: &str,
        p: FmuStatePtr,
        out: Option<&mut usize>,
    ) -> Status {
        if let Err(s) = self.check(func, self.face.table.fmu_state) {
            return s;
        }
        let Some(out) = out else {
            return self.error(func, "size must not be NULL");
        };
        match self.serialized_bytes(func, p) {
            Ok(b) => {
                *out = b.len();
                Status::OK
            }
            Err(s) => s,
        }
    }

    /// # Safety
    /// `p` must be NULL or a pointer returned by an FMU.
    pub unsafe fn serialize_fmu_state(
        &mut self,
        func: &str,
        p: FmuStatePtr,
        buf: Option<&mut [u8]>,
    ) -> Status {
        if let Err(s) = self.check(func, self.face.table.fmu_state) {
            return s;
        }
        let bytes = match self.serialized_bytes(func, p) {
            Ok(b) => b,
            Err(s) => return s,
        };
        let Some(buf) = buf else {
            return self.error(func, "serializedState must not be NULL");
        };
        if buf.len() < bytes.len() {
            return self.error(
                func,
                &format!(
                    "a buffer of {} bytes is too small: this state needs {} (ask for the serialized size first)",
                    buf.len(),
                    bytes.len()
                ),
            );
        }
        buf[..bytes.len()].copy_from_slice(bytes);
        Status::OK
    }

    /// fmi2DeSerializeFMUstate: checks everything before building a state,
    /// so bad bytes give Status::Error and a message, never a crash.
    ///
    /// # Safety
    /// `*slot` must be NULL or a pointer returned by an FMU.
    pub unsafe fn deserialize_fmu_state(
        &mut self,
        func: &str,
        bytes: Option<&[u8]>,
        slot: Option<&mut FmuStatePtr>,
    ) -> Status {
        if let Err(s) = self.check(func, self.face.table.fmu_state) {
            return s;
        }
        let Some(slot) = slot else {
            return self.error(
                func,
                &format!("{} must not be NULL", self.face.fmu_state_arg),
            );
        };
        let Some(bytes) = bytes else {
            return self.error(func, "serializedState must not be NULL");
        };
        let (fields, model_bytes) = match decode(bytes, self.guid, self.face.id_name) {
            Ok(x) => x,
            Err(msg) => return self.error(func, &msg),
        };
        let mut model = (self.info.instantiate)();
        if let Err(msg) = model.deserialize(model_bytes) {
            return self.error(func, &format!("the model state cannot be restored: {msg}"));
        }
        if slot.is_null() {
            *slot = self.new_state_box(fields, model);
        } else {
            match self.own_state(*slot) {
                Ok(st) => {
                    st.fields = fields;
                    st.model = model;
                    st.serialized = None;
                }
                Err(msg) => {
                    return self.error(func, &format!("{msg}; pass NULL to get a new state"))
                }
            }
        }
        Status::OK
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::test_support::Counter;

    fn fields() -> LayerFields {
        LayerFields {
            state: FmiState::StepComplete,
            time: 0.25,
            start_time: 0.0,
            stop_time: Some(10.0),
            tolerance: None,
            last_successful_time: 0.25,
            terminated: false,
        }
    }

    #[test]
    fn encode_decode_round_trip() {
        let m = Counter::default();
        let bytes = encode("{guid}", &fields(), &m).unwrap();
        let (f, payload) = decode(&bytes, "{guid}", "GUID").unwrap();
        assert_eq!(f, fields());
        let mut again = Vec::new();
        m.serialize(&mut again).unwrap();
        assert_eq!(payload, &again[..]);
        // Trailing bytes after the checksum are ignored.
        let mut longer = bytes.clone();
        longer.extend_from_slice(&[0xff; 5]);
        assert!(decode(&longer, "{guid}", "GUID").is_ok());
    }

    #[test]
    fn every_truncation_and_every_flipped_bit_is_refused() {
        let bytes = encode("{guid}", &fields(), &Counter::default()).unwrap();
        for n in 0..bytes.len() {
            assert!(
                decode(&bytes[..n], "{guid}", "GUID").is_err(),
                "truncated to {n}"
            );
        }
        for i in 0..bytes.len() {
            for bit in 0..8 {
                let mut b = bytes.clone();
                b[i] ^= 1 << bit;
                assert!(decode(&b, "{guid}", "GUID").is_err(), "byte {i} bit {bit}");
            }
        }
    }

    #[test]
    fn version_and_guid_are_checked_with_clear_messages() {
        let bytes = encode("{guid}", &fields(), &Counter::default()).unwrap();
        let err = decode(&bytes, "{other}", "GUID").unwrap_err();
        assert!(err.contains("belongs to the FMU with GUID {guid}"), "{err}");
        let mut v2 = bytes.clone();
        v2[8..12].copy_from_slice(&2u32.to_le_bytes());
        assert!(decode(&v2, "{guid}", "GUID")
            .unwrap_err()
            .contains("version 2"));
        assert!(decode(b"PNG\x89....", "{guid}", "GUID")
            .unwrap_err()
            .contains("magic"));
    }
}
