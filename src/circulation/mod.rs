//! Lumped-parameter pressure models: the transmitral pressure dp(t) that
//! drives the mechanical mode (model.md "Circulation").
//!
//! - [`waveform`]: dp(t) from the case's samples, the built-in pulse, or
//!   the orbit of the circulation;
//! - [`drive`]: dp(t) of the loop's orbit that drives the valve
//!   (`pressure.model`), and the periods the model accepts;
//! - [`elastance`]: time-varying elastance chambers;
//! - [`korakianitis_shi`]: the closed loop (Korakianitis & Shi 2006);
//! - [`integrator`]: TR-BDF2 (and RK4) with a fixed step;
//! - [`shooting`]: the periodic orbit by Newton shooting on the period map;
//! - [`orbit`]: the loop's orbit, its Wiggers series and summary;
//! - [`virag_lulic`]: the thesis's open ventricle-aortic model and its
//!   81-point sweep;
//! - [`load_case`]: the peak transmitral pressure of a `[[load_case]]`.

pub mod drive;
pub mod elastance;
pub mod integrator;
pub mod korakianitis_shi;
pub mod load_case;
pub mod orbit;
pub mod shooting;
pub mod virag_lulic;
pub mod waveform;

pub use drive::{DRIVE_PERIOD_S, TransmitralDp, transmitral_dp};
pub use korakianitis_shi::KsParams;
pub use load_case::{LoadCase, LoadCasePeak, LoadInputs, LoadKind, load_case_peak_mmhg, load_case_peaks};
pub use orbit::{KsOrbit, OrbitSettings, periodic_orbit};
pub use shooting::{OrbitReport, OrbitStatus};
pub use waveform::{PULSE_END, PULSE_SHAPE, PULSE_START, PressureInputs, Waveform, WaveformError};

/// Why a circulation cannot give its orbit.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum CirculationError {
    /// The shooting did not reach a periodic orbit.
    #[error("no periodic orbit: {}", no_orbit_text(.0))]
    NoOrbit(OrbitReport),
    /// The time integration failed.
    #[error("the circulation's time integration failed: {0}")]
    Integration(String),
    /// Parameters that cannot be used (a scaled load case out of range).
    #[error("{0}")]
    Invalid(String),
}

fn no_orbit_text(r: &OrbitReport) -> String {
    match &r.status {
        OrbitStatus::Converged => "converged".into(),
        OrbitStatus::NotConverged => format!(
            "the Newton shooting did not converge in {} iterations (periodicity residual {:.3e})",
            r.iterations, r.residual
        ),
        OrbitStatus::IntegrationFailed(why) => {
            format!("the time integration failed ({why}) after {} Newton iterations", r.iterations)
        }
    }
}
