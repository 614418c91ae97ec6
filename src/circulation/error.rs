//! Why a circulation cannot give its orbit.

use super::shooting::{OrbitReport, OrbitStatus};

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
