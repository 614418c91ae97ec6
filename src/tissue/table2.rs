//! Table 2 of the paper: critical tensile modulus E* and critical elongation
//! dL* of human mitral chordae by cross-section class and tissue state, and
//! the critical force F* = E* (dL*/100) S.

use crate::Real;
use serde::{Deserialize, Serialize};

/// State of the chordal tissue, selecting the E* row of Table 2.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum TissueState {
    /// Healthy tissue (the default).
    #[default]
    Healthy,
    /// Degenerative or inflammatory disease: the "disease" row of E*; the
    /// healthy dL* is used since the table gives no other.
    Disease,
}

/// Cross-section classes of Table 2 (mm²): 0.1–0.5, 0.5–1.0, 1.0–2.0, 2.0–3.5.
///
/// A class boundary belongs to the lower class (S = 0.5 is in 0.1–0.5);
/// sections below 0.1 mm² use the first class and above 3.5 mm² the last:
/// Table 2 gives nothing else to extrapolate with.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum CrossSectionClass {
    /// 0.1–0.5 mm².
    Thin,
    /// 0.5–1.0 mm².
    Medium,
    /// 1.0–2.0 mm².
    Thick,
    /// 2.0–3.5 mm².
    VeryThick,
}

impl CrossSectionClass {
    /// The class of a cross-section `s` in mm².
    pub fn of(s: Real) -> Self {
        if s <= 0.5 {
            Self::Thin
        } else if s <= 1.0 {
            Self::Medium
        } else if s <= 2.0 {
            Self::Thick
        } else {
            Self::VeryThick
        }
    }

    /// Row index 0..4 of the class in Table 2.
    pub fn index(self) -> usize {
        self as usize
    }

    /// SD of E* in MPa for this class and tissue state (Table 2).
    pub fn modulus_sd_mpa(self, state: TissueState) -> Real {
        match state {
            TissueState::Healthy => E_HEALTHY_SD_MPA[self.index()],
            TissueState::Disease => E_DISEASE_SD_MPA[self.index()],
        }
    }

    /// SD of dL* in percent (Table 2).
    pub fn elongation_sd_pct(self) -> Real {
        DL_STAR_SD_PCT[self.index()]
    }

    /// E* in MPa (N/mm²) for this class and tissue state (Table 2 means).
    pub fn modulus_mpa(self, state: TissueState) -> Real {
        match state {
            TissueState::Healthy => E_HEALTHY_MPA[self.index()],
            TissueState::Disease => E_DISEASE_MPA[self.index()],
        }
    }

    /// dL* in percent (Table 2 means; the same for both tissue states).
    pub fn elongation_pct(self) -> Real {
        DL_STAR_PCT[self.index()]
    }
}

/// E* healthy, MPa.
pub const E_HEALTHY_MPA: [Real; 4] = [95.0, 80.0, 69.0, 64.8];
/// dL*, percent.
pub const DL_STAR_PCT: [Real; 4] = [3.9, 7.5, 14.9, 19.8];
/// E* disease, MPa.
pub const E_DISEASE_MPA: [Real; 4] = [18.0, 16.2, 14.1, 13.2];
/// SD of E* healthy over specimens, MPa (Table 2, the ± column).
pub const E_HEALTHY_SD_MPA: [Real; 4] = [20.2, 21.5, 14.3, 14.2];
/// SD of dL*, percent (Table 2; the table gives one row for both states).
pub const DL_STAR_SD_PCT: [Real; 4] = [1.9, 3.1, 4.4, 3.1];
/// SD of E* disease, MPa (Table 2).
pub const E_DISEASE_SD_MPA: [Real; 4] = [4.1, 4.4, 2.6, 2.2];

/// Critical force F* = E* (dL*/100) S in N, for a chorda of cross-section
/// `s_mm2` (Table 2; model.md "Rupture").
pub fn critical_force(s_mm2: Real, state: TissueState) -> Real {
    let class = CrossSectionClass::of(s_mm2);
    class.modulus_mpa(state) * class.elongation_pct() / 100.0 * s_mm2
}

/// Which Table 2 row bounds the native chordae in a plan (`plan.tissue_limits`).
#[derive(Debug, serde::Deserialize, Clone, Copy, PartialEq, Eq, Default, serde::Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum TissueLimits {
    /// Each chorda's own `tissue`.
    #[default]
    AsCase,
    /// The healthy row for every native chorda.
    Healthy,
    /// The disease row for every native chorda.
    Disease,
}

/// The Table 2 row a native chorda of tissue state `own` is bounded by
/// under `limits`.
pub fn limit_state(own: TissueState, limits: TissueLimits) -> TissueState {
    match limits {
        TissueLimits::AsCase => own,
        TissueLimits::Healthy => TissueState::Healthy,
        TissueLimits::Disease => TissueState::Disease,
    }
}

/// The critical force F* in N that applies under `limits` to a native
/// chorda of cross-section `s_mm2` and tissue state `own`: [`critical_force`]
/// of the row [`limit_state`] picks (under [`TissueLimits::AsCase`], the
/// chorda's own F*).
pub fn critical_force_under(s_mm2: Real, own: TissueState, limits: TissueLimits) -> Real {
    critical_force(s_mm2, limit_state(own, limits))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn critical_forces_from_table2() {
        assert!((critical_force(0.4, TissueState::Healthy) - 95.0 * 0.039 * 0.4).abs() < 1e-12);
        assert!((critical_force(0.4, TissueState::Disease) - 18.0 * 0.039 * 0.4).abs() < 1e-12);
        assert!((critical_force(0.8, TissueState::Healthy) - 80.0 * 0.075 * 0.8).abs() < 1e-12);
        assert!((critical_force(1.5, TissueState::Disease) - 14.1 * 0.149 * 1.5).abs() < 1e-12);
        assert!((critical_force(3.0, TissueState::Healthy) - 64.8 * 0.198 * 3.0).abs() < 1e-12);
        assert_eq!(CrossSectionClass::of(0.5), CrossSectionClass::Thin);
        assert_eq!(CrossSectionClass::of(0.05), CrossSectionClass::Thin);
        assert_eq!(CrossSectionClass::of(9.0), CrossSectionClass::VeryThick);
    }
}
