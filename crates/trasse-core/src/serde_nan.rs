//! Serde adapter for `f64` fields that use `NaN` for "unknown": written as JSON `null`
//! and read back from `null` as `NaN`, so models with unknown values round-trip.

use serde::{Deserialize, Deserializer, Serializer};

/// Serialises `NaN`/infinite values as `null`.
pub fn serialize<S: Serializer>(v: &f64, s: S) -> Result<S::Ok, S::Error> {
    if v.is_finite() {
        s.serialize_f64(*v)
    } else {
        s.serialize_none()
    }
}

/// Reads `null` as `NaN`.
pub fn deserialize<'de, D: Deserializer<'de>>(d: D) -> Result<f64, D::Error> {
    Ok(Option::<f64>::deserialize(d)?.unwrap_or(f64::NAN))
}

/// `NaN`, the default of a missing field (`#[serde(default = "crate::serde_nan::nan")]`).
pub fn nan() -> f64 {
    f64::NAN
}
