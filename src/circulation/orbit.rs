//! The periodic orbit of the Korakianitis-Shi loop: the period map of the
//! TR-BDF2 integration, its Newton shooting with the total volume fixed,
//! and the orbit's Wiggers series and summary (model.md "Circulation",
//! case-format.md `chordplan circulation`).

use super::error::CirculationError;
use super::integrator::{StepFailure, TrBdf2};
use super::korakianitis_shi::{self as ks, Jacobian, KsParams, KsSystem, State};
use super::shooting::{self, OrbitReport, OrbitStatus, PeriodMap, ShootingSettings};
use crate::Real;
use nalgebra::{DMatrix, DVector};
use serde::Serialize;

/// Default time steps per period: the dt study (tests/circulation.rs)
/// shows the reported figures change by less than 0.05 % from 1000 to
/// 4000 steps; 1000 keeps one period near a millisecond.
pub const DEFAULT_STEPS: usize = 1000;

/// Fewest steps of the coarse grid of the shooting.
const COARSE_MIN: usize = 200;

/// Settings of an orbit computation.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct OrbitSettings {
    /// Fixed time steps per period. Default [`DEFAULT_STEPS`].
    pub steps_per_period: usize,
    /// The Newton shooting.
    pub shooting: ShootingSettings,
}

impl Default for OrbitSettings {
    fn default() -> Self {
        Self { steps_per_period: DEFAULT_STEPS, shooting: ShootingSettings::default() }
    }
}

/// The period map of the loop: `steps` TR-BDF2 steps of T/steps.
pub struct KsPeriodMap {
    sys: KsSystem,
    steps: usize,
    integ: TrBdf2<{ ks::N }>,
}

impl KsPeriodMap {
    /// The map of `sys` with `steps` steps per period.
    pub fn new(sys: KsSystem, steps: usize) -> Self {
        Self { sys, steps: steps.max(1), integ: TrBdf2::new() }
    }

    /// Integrates one period from `y0`; calls `visit(k, t, y)` at every
    /// step point (k = 0..=steps).
    pub fn integrate(&mut self, y0: &State, mut visit: impl FnMut(usize, Real, &State)) -> Result<State, StepFailure> {
        let h = self.sys.period_s / self.steps as Real;
        let mut y = *y0;
        self.integ.reset();
        visit(0, 0.0, &y);
        for k in 0..self.steps {
            let t = k as Real * h;
            y = self.integ.step(&self.sys, t, &y, h)?;
            visit(k + 1, t + h, &y);
        }
        Ok(y)
    }

    /// One period from `y0` with the derivative dy(T)/dy(0).
    pub fn integrate_sensitivity(&mut self, y0: &State, s: &mut Jacobian) -> Result<State, StepFailure> {
        let h = self.sys.period_s / self.steps as Real;
        let mut y = *y0;
        self.integ.reset();
        *s = Jacobian::identity();
        for k in 0..self.steps {
            let t = k as Real * h;
            y = self.integ.step_sensitivity(&self.sys, t, &y, h, s)?;
        }
        Ok(y)
    }

    /// Counters of the integrator so far.
    pub fn stats(&self) -> super::integrator::StepStats {
        self.integ.stats
    }
}

impl PeriodMap for KsPeriodMap {
    fn dim(&self) -> usize {
        ks::N
    }

    fn map(&mut self, x: &DVector<Real>, jac: Option<&mut DMatrix<Real>>) -> Result<DVector<Real>, StepFailure> {
        let y0 = State::from_column_slice(x.as_slice());
        let y1 = match jac {
            Some(j) => {
                let mut s = Jacobian::zeros();
                let y1 = self.integrate_sensitivity(&y0, &mut s)?;
                j.copy_from_slice(s.as_slice());
                y1
            }
            None => self.integrate(&y0, |_, _, _| {})?,
        };
        Ok(DVector::from_column_slice(y1.as_slice()))
    }

    fn invariant(&self) -> Option<(DVector<Real>, Real, usize)> {
        let w = self.sys.p.volume_weights();
        Some((DVector::from_column_slice(w.as_slice()), self.sys.p.total_volume_ml, ks::V_LV))
    }
}

/// The series of one period of the orbit, at every step point (case-format
/// `series`). Pressures mmHg, volumes ml, flows ml/s.
#[derive(Clone, Debug, Default, PartialEq, Serialize)]
pub struct Series {
    /// LV pressure.
    pub p_lv: Vec<Real>,
    /// LA pressure.
    pub p_la: Vec<Real>,
    /// Aortic pressure (the systemic aortic sinus).
    pub p_ao: Vec<Real>,
    /// LV volume.
    pub v_lv: Vec<Real>,
    /// LA volume.
    pub v_la: Vec<Real>,
    /// Mitral flow, LA -> LV positive.
    pub q_mitral: Vec<Real>,
    /// Aortic valve flow, LV -> aorta positive.
    pub q_aortic: Vec<Real>,
    /// Transmitral pressure p_LV - p_LA.
    pub dp: Vec<Real>,
}

/// The figures of the orbit (case-format `summary`).
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize)]
pub struct Summary {
    /// LV end-diastolic minus end-systolic volume, ml.
    pub stroke_volume_ml: Real,
    /// Aortic flow over the period, ml (less than the stroke volume when
    /// the mitral valve leaks).
    pub forward_stroke_volume_ml: Real,
    /// Stroke volume over end-diastolic volume (0-1).
    pub ejection_fraction: Real,
    /// Forward stroke volume times heart rate, l/min.
    pub cardiac_output_l_min: Real,
    /// Largest LV pressure, mmHg.
    pub p_lv_max_mmhg: Real,
    /// Systolic aortic pressure, mmHg.
    pub p_ao_max_mmhg: Real,
    /// Diastolic aortic pressure, mmHg.
    pub p_ao_min_mmhg: Real,
    /// Mean LA pressure over the period, mmHg.
    pub p_la_mean_mmhg: Real,
    /// Peak transmitral pressure p_LV - p_LA, mmHg.
    pub dp_peak_mmhg: Real,
    /// Time of the peak transmitral pressure, s.
    pub dp_peak_t_s: Real,
    /// LV end-diastolic volume, ml.
    pub edv_ml: Real,
    /// LV end-systolic volume, ml.
    pub esv_ml: Real,
    /// Volume that flows back through the mitral valve over the period, ml.
    pub mitral_regurgitant_ml: Real,
    /// Heart rate, beats per minute.
    pub heart_rate_bpm: Real,
}

/// A periodic orbit of the loop with its series.
#[derive(Clone, Debug)]
pub struct KsOrbit {
    /// Parameters it was computed with.
    pub params: KsParams,
    /// Period, s.
    pub period_s: Real,
    /// State at t = 0 of the orbit.
    pub x0: State,
    /// How the orbit search went.
    pub report: OrbitReport,
    /// Step points, s (0 to T inclusive).
    pub t_s: Vec<Real>,
    /// Series at the step points.
    pub series: Series,
    /// Figures of the orbit.
    pub summary: Summary,
    /// Total volume at t = T minus at t = 0, ml (round-off).
    pub volume_drift_ml: Real,
    /// Wall time of the search, s.
    pub elapsed_s: Real,
}

impl KsOrbit {
    /// The transmitral pressure dp = p_LV - p_LA at the step points, mmHg.
    pub fn dp(&self) -> &[Real] {
        &self.series.dp
    }
}

/// Trapezoid integral of uniformly sampled `v` with step `h`.
fn trapezoid(v: &[Real], h: Real) -> Real {
    if v.len() < 2 {
        return 0.0;
    }
    h * (v.iter().sum::<Real>() - 0.5 * (v[0] + v[v.len() - 1]))
}

/// Integrates one period of `sys` from `x0` and records its series and
/// summary; returns the state at T too.
pub fn record(sys: &KsSystem, x0: &State, steps: usize) -> Result<(Vec<Real>, Series, Summary, State), StepFailure> {
    let mut m = KsPeriodMap::new(*sys, steps);
    let n = steps + 1;
    let mut t_s = Vec::with_capacity(n);
    let mut s = Series::default();
    for v in
        [&mut s.p_lv, &mut s.p_la, &mut s.p_ao, &mut s.v_lv, &mut s.v_la, &mut s.q_mitral, &mut s.q_aortic, &mut s.dp]
    {
        v.reserve(n);
    }
    let y1 = m.integrate(x0, |_, t, y| {
        let o = sys.observe(t, y);
        t_s.push(t);
        s.p_lv.push(o.p_lv);
        s.p_la.push(o.p_la);
        s.p_ao.push(y[ks::P_SAS]);
        s.v_lv.push(y[ks::V_LV]);
        s.v_la.push(y[ks::V_LA]);
        s.q_mitral.push(o.q_mitral);
        s.q_aortic.push(o.q_aortic);
        s.dp.push(o.p_lv - o.p_la);
    })?;
    let h = sys.period_s / steps as Real;
    let max = |v: &[Real]| v.iter().cloned().fold(Real::NEG_INFINITY, Real::max);
    let min = |v: &[Real]| v.iter().cloned().fold(Real::INFINITY, Real::min);
    let edv = max(&s.v_lv);
    let esv = min(&s.v_lv);
    let fwd = trapezoid(&s.q_aortic, h);
    let back: Vec<Real> = s.q_mitral.iter().map(|q| (-q).max(0.0)).collect();
    let (kpk, dpk) =
        s.dp.iter().enumerate().fold((0, Real::NEG_INFINITY), |a, (k, v)| if *v > a.1 { (k, *v) } else { a });
    let summary = Summary {
        stroke_volume_ml: edv - esv,
        forward_stroke_volume_ml: fwd,
        ejection_fraction: if edv > 0.0 { (edv - esv) / edv } else { 0.0 },
        cardiac_output_l_min: fwd * 60.0 / sys.period_s / 1000.0,
        p_lv_max_mmhg: max(&s.p_lv),
        p_ao_max_mmhg: max(&s.p_ao),
        p_ao_min_mmhg: min(&s.p_ao),
        p_la_mean_mmhg: trapezoid(&s.p_la, h) / sys.period_s,
        dp_peak_mmhg: dpk,
        dp_peak_t_s: t_s[kpk],
        edv_ml: edv,
        esv_ml: esv,
        mitral_regurgitant_ml: trapezoid(&back, h),
        heart_rate_bpm: 60.0 / sys.period_s,
    };
    Ok((t_s, s, summary, y1))
}

/// The periodic orbit of the loop with `params` at `period_s`, by Newton
/// shooting from the published cold start.
pub fn periodic_orbit(
    params: &KsParams,
    period_s: Real,
    settings: &OrbitSettings,
) -> Result<KsOrbit, CirculationError> {
    let start = std::time::Instant::now();
    let sys = KsSystem::new(*params, period_s);
    let x0 = DVector::from_column_slice(params.cold_start().as_slice());
    // Two grids: the transient and the Newton iterations on a quarter of
    // the steps, then chord steps on the full grid with the coarse
    // derivative (the two orbits differ by the coarse grid's error only).
    let fine = settings.steps_per_period;
    let coarse = fine / 4;
    let (x, report) = if coarse >= COARSE_MIN {
        let mut cmap = KsPeriodMap::new(sys, coarse);
        let ctol = ShootingSettings { tol: settings.shooting.tol.max(1e-5), ..settings.shooting };
        let (xc, rc, jc) = shooting::newton_shooting(&mut cmap, x0.clone(), &ctol, None);
        if rc.status == OrbitStatus::Converged {
            let mut map = KsPeriodMap::new(sys, fine);
            let (x, mut r, _) = shooting::newton_shooting(&mut map, xc, &settings.shooting, Some(jc));
            r.iterations += rc.iterations;
            r.periods += rc.periods;
            (x, r)
        } else {
            let mut map = KsPeriodMap::new(sys, fine);
            let (x, r, _) = shooting::newton_shooting(&mut map, x0, &settings.shooting, None);
            (x, r)
        }
    } else {
        let mut map = KsPeriodMap::new(sys, fine);
        let (x, r, _) = shooting::newton_shooting(&mut map, x0, &settings.shooting, None);
        (x, r)
    };
    finish(sys, x, report, settings, start)
}

/// The same orbit found the slow way, period after period from the cold
/// start (for comparison with the shooting).
pub fn orbit_by_cycling(
    params: &KsParams,
    period_s: Real,
    settings: &OrbitSettings,
    max_periods: usize,
) -> Result<KsOrbit, CirculationError> {
    let start = std::time::Instant::now();
    let sys = KsSystem::new(*params, period_s);
    let mut map = KsPeriodMap::new(sys, settings.steps_per_period);
    let x0 = DVector::from_column_slice(params.cold_start().as_slice());
    let (x, report) = shooting::cycle_until_periodic(&mut map, x0, &settings.shooting, max_periods);
    finish(sys, x, report, settings, start)
}

fn finish(
    sys: KsSystem,
    x: DVector<Real>,
    mut report: OrbitReport,
    settings: &OrbitSettings,
    start: std::time::Instant,
) -> Result<KsOrbit, CirculationError> {
    if report.status != OrbitStatus::Converged {
        return Err(CirculationError::NoOrbit(report));
    }
    let x0 = State::from_column_slice(x.as_slice());
    let (t_s, series, summary, y1) =
        record(&sys, &x0, settings.steps_per_period).map_err(|e| CirculationError::Integration(e.to_string()))?;
    report.residual = (y1 - x0).amax();
    let volume_drift_ml = sys.p.total_volume(&y1) - sys.p.total_volume(&x0);
    Ok(KsOrbit {
        params: sys.p,
        period_s: sys.period_s,
        x0,
        report,
        t_s,
        series,
        summary,
        volume_drift_ml,
        elapsed_s: start.elapsed().as_secs_f64(),
    })
}
