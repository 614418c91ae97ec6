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
//! [`build`], [`discretisation`] and [`refined`] are the one place that
//! reads which model a case asks for.

pub mod iga;
pub mod link_chain;
pub mod model;

pub use iga::{IgaLeaflets, IgaScratch};
pub use link_chain::LinkChain;
pub use model::{
    AxialMember, COAPTATION_FACTOR, Discretisation, LeafletScratch, Leaflets, Scaffold, SolveHints, atrial_normal_sign,
    directional, follower_force,
};

use super::mode::Mode;
use crate::case::{AccuracyTarget, CONVERGED_FALLBACK_ELEMENTS_PER_LINK, Case, IgaMesh, LeafletModel, Side};

/// The mesh an unresolved converged case is solved on (a library caller
/// that skips `mechanics::accuracy::resolve`): the target's degree,
/// [`CONVERGED_FALLBACK_ELEMENTS_PER_LINK`] elements per link.
pub fn fallback_mesh(case: &Case, t: AccuracyTarget) -> IgaMesh {
    let per = CONVERGED_FALLBACK_ELEMENTS_PER_LINK;
    IgaMesh { degree: t.degree, elements: [per * case.leaflet(Side::AL).links, per * case.leaflet(Side::PL).links] }
}

/// The leaflets of `s.case` for `mode`: the case's model in the mechanical
/// mode, the prescribed link chain in the kinematic mode.
pub fn build(mode: Mode, s: Scaffold) -> Box<dyn Leaflets> {
    match (mode, s.case.leaflet_model) {
        (Mode::Kinematic, _) => Box::new(LinkChain::prescribed(s.case, s.leaflet_nodes)),
        (Mode::Mechanical, LeafletModel::Links) => Box::new(LinkChain::mechanical(s.case, s.leaflet_nodes, s.free)),
        (Mode::Mechanical, LeafletModel::Iga(mesh)) => Box::new(IgaLeaflets::on_network(s, mesh)),
        (Mode::Mechanical, LeafletModel::Converged(t)) => {
            let mesh = fallback_mesh(s.case, t);
            Box::new(IgaLeaflets::on_network(s, mesh))
        }
    }
}

/// What the leaflet model of `case` says of its discretisation: its name,
/// mesh, label, convergence order.
pub fn discretisation(case: &Case) -> Discretisation {
    match case.leaflet_model {
        LeafletModel::Links => link_chain::discretisation(case),
        LeafletModel::Iga(mesh) => iga::discretisation(mesh),
        LeafletModel::Converged(t) => iga::discretisation(fallback_mesh(case, t)),
    }
}

/// `case`'s own discretisation refined once: twice the links, or twice the
/// elements at the same degree, every leaflet point keeping its meaning.
pub fn refined(case: &Case) -> Case {
    match case.leaflet_model {
        LeafletModel::Links => link_chain::with_links(case, 2),
        LeafletModel::Iga(m) => {
            iga::with_iga(case, IgaMesh { degree: m.degree, elements: [2 * m.elements[0], 2 * m.elements[1]] })
        }
        LeafletModel::Converged(t) => {
            let m = fallback_mesh(case, t);
            iga::with_iga(case, IgaMesh { degree: m.degree, elements: [2 * m.elements[0], 2 * m.elements[1]] })
        }
    }
}
