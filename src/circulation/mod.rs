//! Lumped-parameter pressure models: the transmitral pressure dp(t) that
//! drives the mechanical mode (model.md "Circulation").
//!
//! - [`waveform`]: dp(t) from the case's samples, the built-in pulse, or
//!   the orbit of the circulation;
//! - [`drive`]: dp(t) of the loop's orbit that drives the valve
//!   (`pressure.model`), and the periods the model accepts;
//! - [`error`]: why a circulation cannot give its orbit;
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
pub mod error;
pub mod integrator;
pub mod korakianitis_shi;
pub mod load_case;
pub mod orbit;
pub mod shooting;
pub mod virag_lulic;
pub mod waveform;

pub use drive::{DRIVE_PERIOD_S, TransmitralDp, transmitral_dp};
pub use error::CirculationError;
pub use korakianitis_shi::KsParams;
pub use load_case::{LoadCase, LoadCasePeak, LoadInputs, LoadKind, load_case_peak_mmhg, load_case_peaks};
pub use orbit::{KsOrbit, OrbitSettings, periodic_orbit};
pub use shooting::{OrbitReport, OrbitStatus};
pub use waveform::{PULSE_END, PULSE_SHAPE, PULSE_START, PressureInputs, Waveform, WaveformError};
