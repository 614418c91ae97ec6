//! The transmitral pressure dp(t) = p_LV - p_LA that drives the mechanical
//! mode over a cycle (model.md "Circulation").
//!
//! Three sources: the case's periodic samples (catheter data), joined
//! piecewise linearly; a built-in physiological waveform scaled to
//! `pressure.peak_mmhg`; or, with `pressure.model = "korakianitis-shi"`,
//! p_LV - p_LA of the periodic orbit of the case's circulation at the
//! slice's period (computed when the case is loaded), scaled so that its
//! peak is `pressure.peak_mmhg` when the file sets one.

use crate::Real;

/// Start of the built-in systolic pulse, fraction of the period.
pub const PULSE_START: Real = 0.04;
/// End of the built-in systolic pulse, fraction of the period.
pub const PULSE_END: Real = 0.42;
/// Exponent that flattens the top of the half-sine into a plateau.
pub const PULSE_SHAPE: Real = 0.6;

/// A periodic transmitral pressure waveform, in mmHg.
#[derive(Clone, Debug)]
pub enum Waveform {
    /// Samples (t_s, mmHg), periodic with `period_s`, linear between samples
    /// (the last sample joins the first one period later).
    Samples {
        /// Samples, strictly increasing in t within [0, period].
        samples: Vec<(Real, Real)>,
        /// Period, s.
        period_s: Real,
    },
    /// The built-in pulse: dp = peak * sin(pi (tau - a)/(b - a))^0.6 for
    /// a <= tau = t/T <= b, zero otherwise, with a = 0.04 and b = 0.42:
    /// a steep isovolumic rise, a systolic plateau and a steep fall, with
    /// systole about 38 % of the period, as in Wiggers diagrams of the left
    /// ventricle and atrium (p_LA ~ 10 mmHg, p_LV peak ~ 120 mmHg) and the
    /// 0.91 s cycle of the paper's Fig. 3. Diastole is taken as zero
    /// transmitral pressure (its few mmHg do not load closed leaflets).
    Builtin {
        /// Peak, mmHg.
        peak_mmhg: Real,
        /// Period, s.
        period_s: Real,
    },
    /// The circulation's dp(t) at `n + 1` equally spaced times over the
    /// period (the integration's step points), linear between them; its
    /// negative part (early filling, LV below LA) is taken as 0.
    Circulation {
        /// dp at t_k = k T / n, mmHg (the last equals the first: periodic).
        dp: Vec<Real>,
        /// Period, s.
        period_s: Real,
    },
}

/// Why a waveform cannot be built.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum WaveformError {
    /// The case names the circulation model but carries no orbit (a case
    /// built by hand rather than loaded).
    #[error(
        "pressure.model = \"korakianitis-shi\": the case carries no orbit of its circulation (load it with case::load)"
    )]
    NoOrbit,
}

/// What a waveform is built from: the circulation's own inputs (a
/// validated case converts into them, `From<&Case>` in `case/inputs.rs`).
#[derive(Clone, Copy, Debug)]
pub struct PressureInputs<'a> {
    /// `Some` when the circulation model drives the valve
    /// (`pressure.model = "korakianitis-shi"`): dp(t) of its orbit at
    /// `n + 1` equally spaced times over the period, mmHg (empty when the
    /// case carries no orbit).
    pub orbit_dp: Option<&'a [Real]>,
    /// Periodic samples (t_s, dp_mmHg) (`pressure.samples`).
    pub samples: &'a [(Real, Real)],
    /// Peak transmitral pressure, mmHg (`pressure.peak_mmhg`).
    pub peak_mmhg: Real,
    /// Whether the peak was given in the file (it then scales the orbit).
    pub peak_given: bool,
    /// Period, s (`slice.period_s`).
    pub period_s: Real,
}

impl Waveform {
    /// The waveform of a case (or of any [`PressureInputs`]).
    pub fn of<'a>(inputs: impl Into<PressureInputs<'a>>) -> Result<Self, WaveformError> {
        let p = inputs.into();
        if let Some(dp) = p.orbit_dp {
            if dp.len() < 2 {
                return Err(WaveformError::NoOrbit);
            }
            // A peak given in the file scales the orbit's shape to it.
            let peak = dp.iter().cloned().fold(Real::NEG_INFINITY, Real::max);
            let scale = if p.peak_given && peak > 0.0 { p.peak_mmhg / peak } else { 1.0 };
            // Diastole: LV below LA by a few mmHg while the valve fills the
            // ventricle; the slice models closed leaflets, so, as the
            // built-in pulse does, a negative dp loads them with nothing.
            return Ok(Waveform::Circulation {
                dp: dp.iter().map(|v| (v * scale).max(0.0)).collect(),
                period_s: p.period_s,
            });
        }
        if p.samples.len() >= 2 {
            return Ok(Waveform::Samples { samples: p.samples.to_vec(), period_s: p.period_s });
        }
        Ok(Waveform::Builtin { peak_mmhg: p.peak_mmhg, period_s: p.period_s })
    }

    /// dp at time t (s), mmHg.
    pub fn at(&self, t: Real) -> Real {
        match self {
            Waveform::Samples { samples, period_s } => {
                let t = t.rem_euclid(*period_s);
                let n = samples.len();
                // Find the interval, wrapping the last sample to the first.
                let i = samples.partition_point(|s| s.0 <= t);
                let (a, b) = if i == 0 {
                    let last = samples[n - 1];
                    ((last.0 - period_s, last.1), samples[0])
                } else if i == n {
                    (samples[n - 1], (samples[0].0 + period_s, samples[0].1))
                } else {
                    (samples[i - 1], samples[i])
                };
                if b.0 <= a.0 {
                    return a.1;
                }
                a.1 + (b.1 - a.1) * (t - a.0) / (b.0 - a.0)
            }
            Waveform::Builtin { peak_mmhg, period_s } => {
                let tau = t.rem_euclid(*period_s) / period_s;
                if tau <= PULSE_START || tau >= PULSE_END {
                    return 0.0;
                }
                let s = (std::f64::consts::PI * (tau - PULSE_START) / (PULSE_END - PULSE_START)).sin();
                peak_mmhg * s.max(0.0).powf(PULSE_SHAPE)
            }
            Waveform::Circulation { dp, period_s } => {
                let n = dp.len() - 1;
                let x = t.rem_euclid(*period_s) / period_s * n as Real;
                let k = (x.floor() as usize).min(n - 1);
                let f = x - k as Real;
                dp[k] + (dp[k + 1] - dp[k]) * f
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn builtin_peaks_at_peak_and_is_periodic() {
        let w = Waveform::Builtin { peak_mmhg: 110.0, period_s: 0.91 };
        let tm = 0.5 * (PULSE_START + PULSE_END) * 0.91;
        assert!((w.at(tm) - 110.0).abs() < 1e-9);
        assert_eq!(w.at(0.0), 0.0);
        assert_eq!(w.at(0.8), 0.0);
        assert!((w.at(0.2) - w.at(0.2 + 0.91)).abs() < 1e-12);
    }

    #[test]
    fn circulation_samples_are_interpolated_and_periodic() {
        let w = Waveform::Circulation { dp: vec![0.0, 10.0, 30.0, 0.0], period_s: 0.9 };
        assert!((w.at(0.15) - 5.0).abs() < 1e-12);
        assert!((w.at(0.45) - 20.0).abs() < 1e-12);
        assert!((w.at(0.45 + 0.9) - 20.0).abs() < 1e-9);
        assert!(w.at(0.9 - 1e-12).abs() < 1e-9);
    }

    #[test]
    fn samples_are_linear_and_wrap() {
        let w = Waveform::Samples { samples: vec![(0.1, 0.0), (0.3, 100.0), (0.5, 0.0)], period_s: 1.0 };
        assert!((w.at(0.2) - 50.0).abs() < 1e-12);
        assert!((w.at(0.3) - 100.0).abs() < 1e-12);
        assert_eq!(w.at(0.05), 0.0);
        assert_eq!(w.at(0.9), 0.0);
        assert!((w.at(1.2) - 50.0).abs() < 1e-12);
    }
}
