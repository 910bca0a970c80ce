//! The GUID of a model: a stable 128-bit hash of its modelDescription (rendered with an empty
//! guid), formatted like a UUID (version nibble 8, "custom"). Any change of the model info or
//! of the variable table changes the GUID, so a host holding an old modelDescription.xml is
//! refused by `fmi2Instantiate`.

use crate::model::Model;
use std::any::TypeId;
use std::collections::HashMap;
use std::sync::{Mutex, OnceLock};

/// The GUID of model type `M`, e.g. `{1c3e0a6f-5f1d-8b2a-9c4e-0d7f3a9b1e22}`. Computed once per
/// type and process (the XML is rendered and hashed on first use), then served from a cache.
pub fn guid<M: Model>() -> &'static str {
    static CACHE: OnceLock<Mutex<HashMap<TypeId, &'static str>>> = OnceLock::new();
    let cache = CACHE.get_or_init(Default::default);
    if let Some(s) = cache
        .lock()
        .unwrap_or_else(|e| e.into_inner())
        .get(&TypeId::of::<M>())
    {
        return s;
    }
    let text = crate::xml::render(&M::info(), M::variables(), "");
    let computed = format_guid(fnv1a_128(text.as_bytes()));
    let mut map = cache.lock().unwrap_or_else(|e| e.into_inner());
    map.entry(TypeId::of::<M>())
        .or_insert_with(|| Box::leak(computed.into_boxed_str()))
}

/// FNV-1a, 128-bit (Fowler, Noll, Vo; offset basis and prime from the FNV reference).
pub fn fnv1a_128(bytes: &[u8]) -> u128 {
    const OFFSET: u128 = 0x6c62272e07bb014262b821756295c58d;
    const PRIME: u128 = 0x0000000001000000000000000000013B;
    let mut h = OFFSET;
    for &b in bytes {
        h ^= b as u128;
        h = h.wrapping_mul(PRIME);
    }
    h
}

/// Format 128 bits as `{xxxxxxxx-xxxx-8xxx-yxxx-xxxxxxxxxxxx}` (RFC 9562 version 8, variant 10).
pub fn format_guid(h: u128) -> String {
    let mut v = h;
    v &= !(0xF_u128 << 76);
    v |= 0x8_u128 << 76; // version 8
    v &= !(0b11_u128 << 62);
    v |= 0b10_u128 << 62; // variant
    let hex = format!("{v:032x}");
    format!(
        "{{{}-{}-{}-{}-{}}}",
        &hex[0..8],
        &hex[8..12],
        &hex[12..16],
        &hex[16..20],
        &hex[20..32]
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fnv_reference_vectors() {
        // Published FNV-1a 128-bit test vectors (empty string and "a").
        assert_eq!(fnv1a_128(b""), 0x6c62272e07bb014262b821756295c58d);
        assert_eq!(fnv1a_128(b"a"), 0xd228cb696f1a8caf78912b704e4a8964);
    }

    #[test]
    fn format_is_uuid_like() {
        let g = format_guid(fnv1a_128(b"x"));
        assert_eq!(g.len(), 38);
        assert_eq!(&g[15..16], "8");
        assert!(matches!(&g[20..21], "8" | "9" | "a" | "b"));
    }
}
