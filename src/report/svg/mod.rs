//! Hand-written SVG pictures: the valve slice at a solved state, and chorda
//! forces against time. Plain strings and no dependency: the files open in
//! any browser and paste into a report as they are.
//!
//! Model coordinates are mm with y pointing up toward the atrium; SVG y
//! points down, so every point is flipped on the way out. The valve keeps
//! its aspect ratio (one scale, px/mm, for both axes) so angles and lengths
//! read true. Nothing non-finite ever reaches an attribute: such points are
//! skipped, so a diverged solve still gives a picture rather than a panic.
//!
//! Files, the pictures first, then what they are drawn with:
//! - `valve.rs`: the valve picture ([`valve_svg`], [`valve_svg_with`],
//!   [`ValveOptions`]) and its legend.
//! - `fit.rs`: the valve picture's page size and drawing box, and the
//!   uniform mm-to-px map that fits the model into it.
//! - `chart.rs`: the line chart engine (axes, grid, series, critical-force
//!   lines, rupture markers, legend): [`force_time_svg`], [`line_chart_svg`].
//! - `bars.rs`: grouped bars of the force per leaflet node
//!   ([`margin_force_svg`]).
//! - `scale.rs`: colours: the utilisation scale, the fixed colours of
//!   leaflets and chorda states, the series palette.
//! - `labels.rs`: label placement: haloed text, label boxes, overlap.
//! - `axis.rs`: round steps, axis limits with ticks, tick labels.
//! - `markup.rs`: XML escaping, coordinates and quantities as text, titles
//!   cut to fit.
//! - `tests.rs`: the tests of all of them.

mod axis;
mod bars;
mod chart;
mod fit;
mod labels;
mod markup;
mod scale;
#[cfg(test)]
mod tests;
mod valve;

pub(crate) use axis::{nice_axis, tick_label};
pub use bars::margin_force_svg;
pub use chart::{force_time_svg, line_chart_svg};
pub(crate) use markup::{c, esc};
pub use valve::{ValveOptions, valve_svg, valve_svg_with};
