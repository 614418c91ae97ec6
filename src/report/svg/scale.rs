//! Colours: the fixed colours of the leaflets and of chorda states, the
//! utilisation scale F/F* (log-spaced stops, the gradient's positions and
//! the colour of a value), and the series palette of the line charts.

use crate::Real;

/// Anterior leaflet colour (blue: kept off the utilisation scale).
pub(super) const AL_COLOUR: &str = "#1f4e9c";
/// Posterior leaflet colour (purple).
pub(super) const PL_COLOUR: &str = "#7b3294";
/// Ruptured chordae and cut segments.
pub(super) const GREY: &str = "#9a9a9a";
/// A chorda at or above its critical force.
pub(super) const OVER: &str = "#7f0000";

/// Utilisation scale: colour stops at u = 0.01, 0.03, 0.1, 0.3 and 1 on a
/// log axis (green, light green, yellow, orange, red), so the realistic
/// range 0.02-0.15 spans half the scale instead of its bottom sixth.
pub(super) const U_STOPS: [(Real, [u8; 3]); 5] = [
    (0.01, [0x1a, 0x98, 0x50]),
    (0.03, [0x91, 0xcf, 0x60]),
    (0.1, [0xfe, 0xe0, 0x8b]),
    (0.3, [0xfc, 0x8d, 0x59]),
    (1.0, [0xd7, 0x30, 0x27]),
];
/// Lowest utilisation the scale tells apart (everything below is its
/// bottom colour).
pub(super) const U_MIN: Real = 0.01;

/// Neochordae: black, off the utilisation scale and the leaflets' colours.
pub(super) const NEO: &str = "#000000";

/// Series colours of the force chart: Kelly's 20 colours of maximum
/// contrast (Kelly 1965, without white and black), cycled with a dash
/// pattern beyond 20.
const PALETTE: [&str; 20] = [
    "#f3c300", "#875692", "#f38400", "#a1caf1", "#be0032", "#c2b280", "#848482", "#008856", "#e68fac", "#0067a5",
    "#f99379", "#604e97", "#f6a600", "#b3446c", "#dcd300", "#882d17", "#8db600", "#654522", "#e25822", "#2b3d26",
];

/// Colour and dash of series `i`: the palette, then again dashed.
pub(super) fn series_style(i: usize) -> (&'static str, &'static str) {
    let dash = if (i / PALETTE.len()) % 2 == 1 { r#" stroke-dasharray="6 3""# } else { "" };
    (PALETTE[i % PALETTE.len()], dash)
}

/// Position of utilisation `u` on the scale, 0 (u <= 0.01) to 1 (u >= 1):
/// log10(u / 0.01) / 2.
pub(super) fn u_pos(u: Real) -> Real {
    if u.is_nan() {
        return 0.0;
    }
    ((u.max(U_MIN).log10() - U_MIN.log10()) / (-U_MIN.log10())).clamp(0.0, 1.0)
}

/// Colour of utilisation `u` = F/F*: the stops of [`U_STOPS`] at their log
/// positions, linear in sRGB between them (as the legend's SVG gradient,
/// whose stops sit at the same positions).
pub(super) fn utilisation_colour(u: Real) -> String {
    let p = u_pos(u);
    let mut k = 0;
    while k + 2 < U_STOPS.len() && p > u_pos(U_STOPS[k + 1].0) {
        k += 1;
    }
    let (p0, p1) = (u_pos(U_STOPS[k].0), u_pos(U_STOPS[k + 1].0));
    let f = ((p - p0) / (p1 - p0)).clamp(0.0, 1.0);
    let (a, b) = (U_STOPS[k].1, U_STOPS[k + 1].1);
    let mix = |i: usize| (a[i] as Real + (b[i] as Real - a[i] as Real) * f).round() as u8;
    format!("#{:02x}{:02x}{:02x}", mix(0), mix(1), mix(2))
}

/// `#rrggbb` of a colour.
pub(super) fn hex(rgb: [u8; 3]) -> String {
    format!("#{:02x}{:02x}{:02x}", rgb[0], rgb[1], rgb[2])
}
