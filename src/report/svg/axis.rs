//! Round axis arithmetic: 1-2-5 steps, axis limits widened to round values
//! with their ticks, and tick labels with as many decimals as the step
//! needs. Shared by the charts, the valve's scale bar and the Wiggers
//! diagram.

use crate::Real;

/// A round 1-2-5 step near `raw` (> 0).
pub(super) fn nice_step(raw: Real) -> Real {
    if !(raw.is_finite() && raw > 0.0) {
        return 1.0;
    }
    let mag = (10.0 as Real).powf(raw.log10().floor());
    let norm = raw / mag;
    let m = if norm < 1.5 {
        1.0
    } else if norm < 3.0 {
        2.0
    } else if norm < 7.0 {
        5.0
    } else {
        10.0
    };
    m * mag
}

/// Axis limits widened to round values and about five ticks between them:
/// (low, high, step, ticks). Degenerate ranges are padded, never empty.
pub(crate) fn nice_axis(min: Real, max: Real) -> (Real, Real, Real, Vec<Real>) {
    let (mut a, mut b) = if min.is_finite() && max.is_finite() { (min.min(max), min.max(max)) } else { (0.0, 1.0) };
    if b - a <= 1e-12 * a.abs().max(b.abs()) {
        let pad = if a == 0.0 { 0.5 } else { 0.1 * a.abs() };
        a -= pad;
        b += pad;
    }
    // Divide first: b - a may overflow near the f64 limit.
    let step = nice_step(b / 5.0 - a / 5.0);
    // Rounding outward may overflow at the f64 limit: keep the data bound.
    let lo = Some((a / step).floor() * step).filter(|v| v.is_finite()).unwrap_or(a);
    let hi = Some((b / step).ceil() * step).filter(|v| v.is_finite()).unwrap_or(b);
    let mut ticks = Vec::new();
    for k in 0..=100 {
        let v = lo + k as Real * step;
        if v.is_nan() || v > hi + 1e-9 * step {
            break;
        }
        ticks.push(if v.abs() < 1e-9 * step { 0.0 } else { v });
    }
    (lo, hi, step, ticks)
}

/// A tick label with as many decimals as the step needs.
pub(crate) fn tick_label(v: Real, step: Real) -> String {
    if !(v.is_finite() && step.is_finite()) {
        return "n/a".into();
    }
    if step < 1e-4 || v.abs() >= 1e7 {
        return format!("{v:.2e}");
    }
    let d = (-step.log10().floor()).clamp(0.0, 6.0) as usize;
    format!("{v:.d$}")
}
