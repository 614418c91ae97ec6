//! What the loop gives the valve when `pressure.model = "korakianitis-shi"`:
//! p_LV - p_LA over one period of the periodic orbit, and the periods at
//! which the model drives a valve.

use super::error::CirculationError;
use super::korakianitis_shi::KsParams;
use super::orbit::{OrbitSettings, periodic_orbit};
use crate::Real;

/// Periods at which the loop drives a valve, s (30-240 beats/min).
pub const DRIVE_PERIOD_S: (Real, Real) = (0.25, 2.0);

/// The transmitral pressure of the loop's periodic orbit.
#[derive(Clone, Debug, PartialEq)]
pub struct TransmitralDp {
    /// Peak of dp over the orbit, mmHg (the orbit summary's).
    pub peak_mmhg: Real,
    /// dp = p_LV - p_LA at `n + 1` equally spaced times from 0 to the
    /// period, mmHg (the orbit's series).
    pub dp: Vec<Real>,
}

/// dp(t) of the periodic orbit of the loop with `params` at `period_s`
/// (default orbit settings: deterministic, so every command that loads
/// the same case sees the same pressure).
pub fn transmitral_dp(params: &KsParams, period_s: Real) -> Result<TransmitralDp, CirculationError> {
    let o = periodic_orbit(params, period_s, &OrbitSettings::default())?;
    Ok(TransmitralDp { peak_mmhg: o.summary.dp_peak_mmhg, dp: o.series.dp })
}
