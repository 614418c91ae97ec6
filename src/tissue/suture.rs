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

impl Suture {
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
    fn cv5_stiffness() {
        let s = Suture::default();
        let c = s.stiffness(20.0);
        assert!((c - 100.0 * std::f64::consts::PI * 0.09 / 4.0 / 20.0).abs() < 1e-12);
    }
}
