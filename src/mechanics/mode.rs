//! Which points of the network are unknown: the two simulation modes.

/// Which points are unknown.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Mode {
    /// Paper section 4: leaflets and tips prescribed, chordae inner nodes free.
    Kinematic,
    /// Forward: hinges and tips prescribed, leaflet nodes and inner nodes free.
    Mechanical,
}

impl Mode {
    /// "kinematic" or "mechanical".
    pub fn as_str(&self) -> &'static str {
        match self {
            Mode::Kinematic => "kinematic",
            Mode::Mechanical => "mechanical",
        }
    }
}
