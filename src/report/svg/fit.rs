//! The valve picture's page: its size, the drawing box and the margin kept
//! free in it, and the uniform mm-to-px map that fits the model points into
//! the box (y flipped, one scale for both axes).

use crate::{Real, Vec2};

/// Valve picture size, px.
pub(super) const VALVE_W: Real = 800.0;
pub(super) const VALVE_H: Real = 700.0;
/// Valve drawing box, px: room above for the title, right for the legend,
/// below for the caption.
pub(super) const VALVE_BOX: [Real; 4] = [30.0, 50.0, 640.0, 630.0];
/// Space kept free inside the drawing box around the fitted points, px, so
/// labels and circles at the extremes stay inside the picture.
const VALVE_MARGIN: Real = 36.0;

/// Both coordinates finite.
pub(super) fn finite(p: Vec2) -> bool {
    p.x.is_finite() && p.y.is_finite()
}

/// The uniform mm-to-px map of the valve picture.
pub(super) struct Fit {
    /// px per mm.
    pub(super) scale: Real,
    /// Model point at the box centre, mm.
    centre_mm: Vec2,
    /// Box centre, px.
    centre_px: (Real, Real),
}

impl Fit {
    /// Fits `pts` (finite, mm) into the drawing box with the margin.
    pub(super) fn new(pts: &[Vec2]) -> Self {
        let (mut x0, mut x1, mut y0, mut y1) = (Real::INFINITY, Real::NEG_INFINITY, Real::INFINITY, Real::NEG_INFINITY);
        for p in pts {
            x0 = x0.min(p.x);
            x1 = x1.max(p.x);
            y0 = y0.min(p.y);
            y1 = y1.max(p.y);
        }
        if !(x0 <= x1 && y0 <= y1) {
            (x0, x1, y0, y1) = (-10.0, 10.0, -10.0, 10.0);
        }
        // A single point or a straight line still needs an area: 1 mm.
        let sx = (x1 - x0).max(1.0);
        let sy = (y1 - y0).max(1.0);
        let [bl, bt, br, bb] = VALVE_BOX;
        let w = br - bl - 2.0 * VALVE_MARGIN;
        let h = bb - bt - 2.0 * VALVE_MARGIN;
        let mut scale = (w / sx).min(h / sy);
        if !(scale.is_finite() && scale > 0.0) {
            scale = 1.0;
        }
        Fit {
            scale,
            centre_mm: Vec2::new(0.5 * (x0 + x1), 0.5 * (y0 + y1)),
            centre_px: (0.5 * (bl + br), 0.5 * (bt + bb)),
        }
    }

    /// Pixel position of a model point (y flipped).
    pub(super) fn px(&self, p: Vec2) -> (Real, Real) {
        (
            self.centre_px.0 + (p.x - self.centre_mm.x) * self.scale,
            self.centre_px.1 - (p.y - self.centre_mm.y) * self.scale,
        )
    }
}
