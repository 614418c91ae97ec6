//! The settings a user fills in a case validate themselves, in the style of
//! a solver's settings (`validate()` gives `Ok` or every problem, in field
//! order): `[plan]` ([`Plan::validate`]) and `[uncertainty]`
//! ([`Uncertainty::validate`]). The suture's are
//! [`crate::tissue::Suture::validate`], the circulation's
//! [`crate::circulation::KsParams`]' own. Validation of a case file reports
//! these problems with the field and the line.

use super::limits;
use super::model::{Plan, Uncertainty};
use crate::Real;
use crate::tissue::SutureError;

/// A setting that cannot be used.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum SettingError {
    /// A number outside its closed range.
    #[error("{field} = {value} is out of range: expected [{lo}, {hi}] {unit}")]
    OutOfRange {
        /// The key, dotted below its section (`weights.peak`; a number is
        /// an index: `length_mm.0`).
        field: &'static str,
        /// Its value.
        value: Real,
        /// Lowest accepted value.
        lo: Real,
        /// Highest accepted value.
        hi: Real,
        /// Its unit (empty for a ratio).
        unit: &'static str,
    },
    /// `plan.length_mm` whose lower bound is not below its upper one.
    #[error("[{lo}, {hi}]: the lower bound must be below the upper")]
    LengthBounds {
        /// Lower bound, mm.
        lo: Real,
        /// Upper bound, mm.
        hi: Real,
    },
    /// A plan that enumerates more layouts than [`limits::MAX_LAYOUTS`].
    #[error(
        "this plan enumerates {layouts} layouts ({attach} attach x {anchor} anchor, up to {max_neochordae} neochordae, {may_cut} segments that may be cut): the limit is {} (docs/limits.md); narrow `attach`, `anchor` or `max_neochordae`",
        limits::MAX_LAYOUTS
    )]
    TooManyLayouts {
        /// Layouts the plan enumerates.
        layouts: u64,
        /// Candidate attachment nodes.
        attach: usize,
        /// Candidate anchors.
        anchor: usize,
        /// Most neochordae per layout.
        max_neochordae: usize,
        /// Segments that may be cut.
        may_cut: usize,
    },
    /// The plan's suture (`plan.suture`).
    #[error(transparent)]
    Suture(#[from] SutureError),
}

/// `field` = `value` checked against [lo, hi].
fn range(
    out: &mut Vec<SettingError>,
    field: &'static str,
    value: Real,
    lo: Real,
    hi: Real,
    unit: &'static str,
) -> bool {
    let ok = value >= lo && value <= hi;
    if !ok {
        out.push(SettingError::OutOfRange { field, value, lo, hi, unit });
    }
    ok
}

fn done(out: Vec<SettingError>) -> Result<(), Vec<SettingError>> {
    if out.is_empty() { Ok(()) } else { Err(out) }
}

impl Plan {
    /// Checks the plan's settings: the length bounds, the suture, the
    /// safety factor, coaptation, prolapse, the length tolerance, the
    /// weights, the size of the decision space, `min_success` and
    /// `tie_rel` (in that order). The candidates (`attach`, `anchor`,
    /// `may_cut`) are names of a case and are checked against it when the
    /// case is validated.
    pub fn validate(&self) -> Result<(), Vec<SettingError>> {
        let mut out = Vec::new();
        let (lo, hi) = self.length_mm;
        let ok0 = range(&mut out, "length_mm.0", lo, 0.01, limits::COORD_LIMIT_MM, "mm");
        let ok1 = range(&mut out, "length_mm.1", hi, 0.01, limits::COORD_LIMIT_MM, "mm");
        if ok0 && ok1 && lo >= hi {
            out.push(SettingError::LengthBounds { lo, hi });
        }
        if let Err(e) = self.suture.validate() {
            out.extend(e.into_iter().map(SettingError::Suture));
        }
        range(&mut out, "safety_factor", self.safety_factor, 1.0, 100.0, "");
        range(&mut out, "coaptation_min_mm", self.coaptation_min_mm, 0.0, 50.0, "mm");
        range(&mut out, "prolapse_max_mm", self.prolapse_max_mm, -50.0, 50.0, "mm");
        range(&mut out, "length_tolerance_mm", self.length_tolerance_mm, 0.0, 20.0, "mm");
        range(&mut out, "weights.peak", self.weights.0, 0.0, 1e6, "");
        range(&mut out, "weights.uniform", self.weights.1, 0.0, 1e6, "");
        let pairs = self.attach.len() * self.anchor.len();
        let layouts = limits::layout_count(pairs, self.max_neochordae, self.may_cut.len());
        if layouts > limits::MAX_LAYOUTS {
            out.push(SettingError::TooManyLayouts {
                layouts,
                attach: self.attach.len(),
                anchor: self.anchor.len(),
                max_neochordae: self.max_neochordae,
                may_cut: self.may_cut.len(),
            });
        }
        range(&mut out, "min_success", self.min_success, 0.0, 1.0, "");
        range(&mut out, "tie_rel", self.tie_rel, 0.0, 0.5, "");
        done(out)
    }
}

impl Uncertainty {
    /// Checks the spreads of the Monte Carlo (`linear_cv`, `length_sd_mm`,
    /// `papillary_sd_mm`, `leaflet_cv`, `pressure_cv`, in that order).
    /// `samples` and `seed` are counts, bounded when the file is read.
    pub fn validate(&self) -> Result<(), Vec<SettingError>> {
        let mut out = Vec::new();
        range(&mut out, "linear_cv", self.linear_cv, 0.0, 2.0, "");
        range(&mut out, "length_sd_mm", self.length_sd_mm, 0.0, 5.0, "mm");
        range(&mut out, "papillary_sd_mm", self.papillary_sd_mm, 0.0, 10.0, "mm");
        range(&mut out, "leaflet_cv", self.leaflet_cv, 0.0, 2.0, "");
        range(&mut out, "pressure_cv", self.pressure_cv, 0.0, 1.0, "");
        done(out)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn defaults_are_valid() {
        assert_eq!(Plan::default().validate(), Ok(()));
        assert_eq!(Uncertainty::default().validate(), Ok(()));
    }

    #[test]
    fn problems_come_in_field_order() {
        let p = Plan { length_mm: (30.0, 10.0), safety_factor: 0.5, tie_rel: 0.9, ..Plan::default() };
        let e = p.validate().unwrap_err();
        assert_eq!(e.len(), 3);
        assert!(matches!(e[0], SettingError::LengthBounds { .. }));
        assert!(matches!(e[1], SettingError::OutOfRange { field: "safety_factor", .. }));
        assert!(matches!(e[2], SettingError::OutOfRange { field: "tie_rel", .. }));
    }
}
