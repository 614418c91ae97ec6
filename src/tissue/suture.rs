//! The PTFE neochord (model.md "Neochordae").

use crate::Real;
use serde::Serialize;

/// A suture strand used as a neochord.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Suture {
    /// Strand diameter, mm. Default 0.3 (CV-5 ePTFE).
    pub diameter_mm: Real,
    /// Young's modulus, MPa = N/mm². Default 100 (E = 1e8 Pa, paper section 5).
    pub modulus_mpa: Real,
    /// Force at which the neochord (or its knot, or its bite in the leaflet)
    /// is taken to fail, N. Default 30 (a pair of CV-5 neochordae failed at
    /// about 59 N ex vivo, the knots first).
    pub limit_n: Real,
}

impl Default for Suture {
    fn default() -> Self {
        Self { diameter_mm: 0.3, modulus_mpa: 100.0, limit_n: 30.0 }
    }
}

/// A suture setting outside its accepted range (see [`Suture::RANGES`]).
#[derive(Clone, Copy, Debug, PartialEq, thiserror::Error)]
#[error("suture {field} = {value} is out of range: expected [{lo}, {hi}] {unit}")]
pub struct SutureError {
    /// The setting's key (`diameter_mm`, `modulus_mpa`, `limit_n`).
    pub field: &'static str,
    /// Its value.
    pub value: Real,
    /// Lowest accepted value.
    pub lo: Real,
    /// Highest accepted value.
    pub hi: Real,
    /// Its unit.
    pub unit: &'static str,
}

impl Suture {
    /// The accepted range of each setting: (key, lo, hi, unit), closed.
    pub const RANGES: [(&'static str, Real, Real, &'static str); 3] =
        [("diameter_mm", 0.01, 5.0, "mm"), ("modulus_mpa", 0.1, 1e5, "MPa"), ("limit_n", 0.01, 1e4, "N")];

    /// Checks every setting against its range ([`Self::RANGES`]), in the
    /// style of a solver's settings: `Ok` or every setting that is out of
    /// range, in field order.
    pub fn validate(&self) -> Result<(), Vec<SutureError>> {
        let values = [self.diameter_mm, self.modulus_mpa, self.limit_n];
        let bad: Vec<SutureError> = Self::RANGES
            .iter()
            .zip(values)
            .filter(|((_, lo, hi, _), v)| !(v >= lo && v <= hi))
            .map(|(&(field, lo, hi, unit), value)| SutureError { field, value, lo, hi, unit })
            .collect();
        if bad.is_empty() { Ok(()) } else { Err(bad) }
    }

    /// Cross-section S = pi d² / 4, mm².
    pub fn area_mm2(&self) -> Real {
        std::f64::consts::PI * self.diameter_mm * self.diameter_mm / 4.0
    }

    /// Axial stiffness c = E S / l0 (N/mm) of a neochord of length `l0_mm`.
    pub fn stiffness(&self, l0_mm: Real) -> Real {
        self.modulus_mpa * self.area_mm2() / l0_mm
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn default_is_valid_and_ranges_are_checked() {
        assert_eq!(Suture::default().validate(), Ok(()));
        let s = Suture { diameter_mm: 9.0, limit_n: f64::NAN, ..Suture::default() };
        let e = s.validate().unwrap_err();
        assert_eq!(e.iter().map(|e| e.field).collect::<Vec<_>>(), ["diameter_mm", "limit_n"]);
    }

    #[test]
    fn cv5_stiffness() {
        let s = Suture::default();
        let c = s.stiffness(20.0);
        assert!((c - 100.0 * std::f64::consts::PI * 0.09 / 4.0 / 20.0).abs() < 1e-12);
    }
}
