//! What a validated case hands the circulation: the case converts into the
//! circulation's own input structs, so that [`crate::circulation`] needs no
//! case type (the case uses the circulation, never the other way round).

use super::model::Case;
use super::schema::PressureModelName;
use crate::circulation::{LoadInputs, PressureInputs};

impl<'a> From<&'a Case> for LoadInputs<'a> {
    /// The case's circulation, period, rest peak, orbit (if computed at
    /// load time) and load cases.
    fn from(case: &'a Case) -> Self {
        LoadInputs {
            params: &case.circulation,
            period_s: case.slice.period_s,
            rest_peak_mmhg: case.pressure.peak_mmhg,
            orbit_dp: &case.pressure.circulation_dp,
            load_cases: &case.load_cases,
        }
    }
}

impl<'a> From<&'a Case> for PressureInputs<'a> {
    /// The case's `[pressure]` and period; the orbit's dp(t) when
    /// `pressure.model` names the circulation.
    fn from(case: &'a Case) -> Self {
        let driven = case.pressure.model == Some(PressureModelName::KorakianitisShi);
        PressureInputs {
            orbit_dp: driven.then_some(case.pressure.circulation_dp.as_slice()),
            samples: &case.pressure.samples,
            peak_mmhg: case.pressure.peak_mmhg,
            peak_given: case.pressure.peak_given,
            period_s: case.slice.period_s,
        }
    }
}
