//! The one-line summary of a circulation orbit (SV, EF, CO, pressures,
//! heart rate), the caption of `chordplan circulation --svg`'s Wiggers
//! diagram.

use crate::circulation::orbit::Summary;

/// The orbit's figures in one line: stroke volume, ejection fraction,
/// cardiac output, aortic pressures, mean LA pressure, peak transmitral
/// pressure and heart rate.
pub fn orbit_caption(m: &Summary) -> String {
    format!(
        "SV {:.1} ml, EF {:.2}, CO {:.2} l/min, aortic {:.0}/{:.0} mmHg, LA mean {:.1} mmHg, peak p_LV - p_LA {:.1} mmHg, {:.0} beats/min",
        m.stroke_volume_ml,
        m.ejection_fraction,
        m.cardiac_output_l_min,
        m.p_ao_max_mmhg,
        m.p_ao_min_mmhg,
        m.p_la_mean_mmhg,
        m.dp_peak_mmhg,
        m.heart_rate_bpm
    )
}
