//! The pieces every document is built from: named points as a JSON object
//! in their order, and the rule for undefined numbers (omitted, never NaN).

use crate::{Real, Vec2};
use serde::Serialize;
use serde::ser::{SerializeMap, Serializer};

/// Named points serialised as a JSON object in their given order.
#[derive(Clone, Debug)]
pub struct Points(pub Vec<(String, Vec2)>);

impl Serialize for Points {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        let mut m = s.serialize_map(Some(self.0.len()))?;
        for (k, v) in &self.0 {
            m.serialize_entry(k, &[v.x, v.y])?;
        }
        m.end()
    }
}

// Undefined quantities (issue 10; docs/outputs.md, "Undefined values"):
// omitted rather than written as NaN or as a made-up number.

/// `Some(v)` when `v` is finite.
pub fn defined(v: Real) -> Option<Real> {
    v.is_finite().then_some(v)
}

/// The cv of the loaded chordae's forces, defined only when at least one
/// chorda carries load (the largest force above
/// [`crate::mechanics::results::LOADED_N`]).
pub fn loaded_cv(peak_force_n: Real, cv: Real) -> Option<Real> {
    (peak_force_n > crate::mechanics::results::LOADED_N).then_some(cv).and_then(defined)
}
