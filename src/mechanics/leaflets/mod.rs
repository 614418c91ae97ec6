//! The leaflet models behind one seam ([`Leaflets`]): the network holds
//! the chordae and the topology, a leaflet model everything that depends
//! on how the two leaflets are discretised.
//!
//! - `model.rs`: the [`Leaflets`] trait, the model's scratch
//!   ([`LeafletScratch`]), the numbers all models share (the coaptation
//!   factor, the atrial normal's sign, the follower force).
//! - `link_chain.rs`: the paper's chain of links with bending springs and
//!   node-to-link contact ([`LinkChain`]); prescribed in the kinematic mode.
//! - `iga/`: the isogeometric Kirchhoff rods on NURBS curves with
//!   curve-to-curve contact ([`IgaLeaflets`]): `mod.rs` the model and its
//!   build, `assemble.rs` its share of the assembly and the clearance,
//!   `closure.rs` coaptation, prolapse and the folded-station test.
//!
//! [`build`] is the one place that chooses a model.

pub mod iga;
pub mod link_chain;
pub mod model;

pub use iga::{IgaLeaflets, IgaScratch};
pub use link_chain::LinkChain;
pub use model::{
    AxialMember, COAPTATION_FACTOR, LeafletScratch, Leaflets, Scaffold, SolveHints, atrial_normal_sign, directional,
    follower_force,
};

use super::mode::Mode;
use crate::case::LeafletModel;

/// The leaflets of `s.case` for `mode`: the case's model in the mechanical
/// mode, the prescribed link chain in the kinematic mode.
pub fn build(mode: Mode, s: Scaffold) -> Box<dyn Leaflets> {
    match (mode, s.case.leaflet_model) {
        (Mode::Kinematic, _) => Box::new(LinkChain::prescribed(s.case, s.leaflet_nodes)),
        (Mode::Mechanical, LeafletModel::Links) => Box::new(LinkChain::mechanical(s.case, s.leaflet_nodes, s.free)),
        (Mode::Mechanical, LeafletModel::Iga(mesh)) => Box::new(IgaLeaflets::on_network(s, mesh)),
    }
}
