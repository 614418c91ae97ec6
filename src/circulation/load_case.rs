//! The peak transmitral pressure of a `[[load_case]]` (model.md "Load
//! cases"): a repair must hold at rest and at the pressures the patient will
//! meet. A load case either gives its peak directly or scales the case's
//! circulation (heart rate, LV contractility E_max, systemic resistance);
//! then the circulation gives the ratio of the scaled orbit's peak dp to
//! the unscaled one's, applied to the case's rest peak (`pressure.peak_mmhg`,
//! which is the orbit's own peak when `pressure.model` sets it), so a case
//! calibrated to its patient's rest pressure keeps that calibration.
//!
//! Deterministic (fixed steps, fixed start): the same case and load case
//! give the same number to the last bit, so callers may cache it by name.

use super::error::CirculationError;
use super::korakianitis_shi::KsParams;
use super::orbit::{OrbitSettings, Summary, periodic_orbit};
use crate::Real;
use serde::Serialize;

/// `[[load_case]]`: a condition the repair must hold at besides rest.
#[derive(Clone, Debug, PartialEq)]
pub struct LoadCase {
    /// Unique name.
    pub name: String,
    /// What it changes.
    pub kind: LoadKind,
}

/// How a load case sets its pressure.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum LoadKind {
    /// A peak transmitral pressure, mmHg.
    Peak {
        /// mmHg.
        peak_mmhg: Real,
    },
    /// The case's circulation (`[circulation]`, at the slice's period)
    /// scaled; its orbit's peak dp is the load.
    Scaled {
        /// Heart rate, beats per minute (default: the slice's, 60 / period).
        heart_rate_bpm: Option<Real>,
        /// Factor on the LV end-systolic elastance E_max (contractility).
        /// Default 1.
        e_max_scale: Real,
        /// Factor on the systemic artery resistance. Default 1.
        systemic_r_scale: Real,
    },
}

/// What the load cases of a valve are computed from: the circulation's own
/// inputs (a validated case converts into them, `From<&Case>` in
/// `case/inputs.rs`).
#[derive(Clone, Copy, Debug)]
pub struct LoadInputs<'a> {
    /// The unscaled circulation (`[circulation]`).
    pub params: &'a KsParams,
    /// The valve's period, s (`slice.period_s`).
    pub period_s: Real,
    /// The rest peak transmitral pressure, mmHg (`pressure.peak_mmhg`).
    pub rest_peak_mmhg: Real,
    /// dp(t) of the unscaled orbit when it is known (`pressure.model`'s,
    /// computed at load time), mmHg; empty otherwise.
    pub orbit_dp: &'a [Real],
    /// The load cases, in file order.
    pub load_cases: &'a [LoadCase],
}

/// The pressure a load case puts on the valve.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct LoadCasePeak {
    /// The load case's name.
    pub name: String,
    /// Peak transmitral pressure, mmHg.
    pub peak_mmhg: Real,
    /// "given" (the load case's peak_mmhg) or "circulation" (a scaled orbit).
    pub source: &'static str,
    /// The scaled orbit's figures (for a scaled load case).
    pub orbit: Option<Summary>,
}

/// The circulation of a scaled load case: (parameters, period in s);
/// `None` for a load case that gives its peak.
pub fn scaled_circulation<'a>(inputs: impl Into<LoadInputs<'a>>, lc: &LoadCase) -> Option<(KsParams, Real)> {
    scaled(&inputs.into(), lc)
}

fn scaled(case: &LoadInputs, lc: &LoadCase) -> Option<(KsParams, Real)> {
    let LoadKind::Scaled { heart_rate_bpm, e_max_scale, systemic_r_scale } = lc.kind else {
        return None;
    };
    let mut p = *case.params;
    p.lv.e_max = (p.lv.e_max * e_max_scale).max(p.lv.e_min);
    p.systemic_artery.r *= systemic_r_scale;
    let period = heart_rate_bpm.map(|hr| 60.0 / hr).unwrap_or(case.period_s);
    Some((p, period))
}

/// Peak dp of the case's unscaled circulation at the slice's period, mmHg
/// (from the orbit computed at load time when the case has one).
fn base_peak(case: &LoadInputs, settings: &OrbitSettings) -> Result<Real, CirculationError> {
    if case.orbit_dp.len() >= 2 {
        return Ok(case.orbit_dp.iter().cloned().fold(Real::NEG_INFINITY, Real::max));
    }
    Ok(periodic_orbit(case.params, case.period_s, settings)?.summary.dp_peak_mmhg)
}

fn evaluate(case: &LoadInputs, lc: &LoadCase, base: &mut Option<Real>) -> Result<LoadCasePeak, CirculationError> {
    let settings = OrbitSettings::default();
    match lc.kind {
        LoadKind::Peak { peak_mmhg } => {
            Ok(LoadCasePeak { name: lc.name.clone(), peak_mmhg, source: "given", orbit: None })
        }
        LoadKind::Scaled { .. } => {
            let (p, period) = scaled(case, lc).ok_or_else(|| CirculationError::Invalid("not scaled".into()))?;
            let o = periodic_orbit(&p, period, &settings).map_err(|e| match e {
                CirculationError::NoOrbit(r) => CirculationError::Invalid(format!(
                    "load case `{}`: the scaled circulation has no periodic orbit (residual {:.3e} after {} iterations)",
                    lc.name, r.residual, r.iterations
                )),
                other => other,
            })?;
            let b = match base {
                Some(b) => *b,
                None => {
                    let b = base_peak(case, &settings)?;
                    *base = Some(b);
                    b
                }
            };
            if b.is_nan() || b <= 0.0 {
                return Err(CirculationError::Invalid(format!(
                    "load case `{}`: the unscaled circulation has no positive transmitral pressure",
                    lc.name
                )));
            }
            let peak = case.rest_peak_mmhg * o.summary.dp_peak_mmhg / b;
            Ok(LoadCasePeak { name: lc.name.clone(), peak_mmhg: peak, source: "circulation", orbit: Some(o.summary) })
        }
    }
}

/// The peak transmitral pressure of one load case, mmHg.
pub fn load_case_peak_mmhg<'a>(inputs: impl Into<LoadInputs<'a>>, lc: &LoadCase) -> Result<Real, CirculationError> {
    Ok(evaluate(&inputs.into(), lc, &mut None)?.peak_mmhg)
}

/// Every load case of `case`, in file order (the unscaled orbit computed
/// at most once). About one orbit (tens of ms) per scaled load case.
pub fn load_case_peaks<'a>(inputs: impl Into<LoadInputs<'a>>) -> Result<Vec<LoadCasePeak>, CirculationError> {
    let case = inputs.into();
    let mut base = None;
    case.load_cases.iter().map(|lc| evaluate(&case, lc, &mut base)).collect()
}
