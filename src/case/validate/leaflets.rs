//! `[leaflet.*]`: each leaflet's points, links and material, its nodes
//! (resampled by [`crate::geometry::leaflet`]), the leaflets apart in the
//! starting geometry, and the isogeometric mesh settings.

use super::ctx::Ctx;
use super::hints::closest;
use crate::Vec2;
use crate::case::limits;
use crate::case::model::*;
use crate::case::schema::*;
use crate::case::spans::FieldPath;
use crate::geometry::leaflet::{RestShape, iga_reference, leaflet_nodes, station_fractions};
use crate::iga::rod::Rod;

/// `[leaflet.AL]` and `[leaflet.PL]`: unknown keys refused, both required;
/// the leaflets that built, in side order.
pub(super) fn build_leaflets(raw: &RawLeaflets, lp: &FieldPath, ctx: &mut Ctx) -> Vec<Leaflet> {
    let iga = raw.model.is_some_and(|m| m != LeafletModelName::Links);
    for k in raw.sides.keys() {
        if k != "AL" && k != "PL" {
            let hint =
                closest(k, ["AL", "PL"].into_iter()).map(|c| format!("; did you mean `{c}`?")).unwrap_or_default();
            ctx.err(&lp.key(k), format!("unknown leaflet `{k}`: expected AL and PL{hint}"));
        }
    }
    let mut leaflets = Vec::new();
    for side in Side::BOTH {
        let p = lp.key(side.as_str());
        match raw.sides.get(side.as_str()) {
            None => {
                ctx.err(&p, format!("missing leaflet `{}`: both AL and PL are required", side.as_str()));
            }
            Some(l) => {
                if let Some(leaf) = build_leaflet(side, l, iga, &p, ctx) {
                    leaflets.push(leaf);
                }
            }
        }
    }
    leaflets
}

/// `leaflet.model`, `leaflet.degree`, `leaflet.elements` and the
/// per-leaflet `elements` (docs/iga.md): the mesh settings belong to the
/// isogeometric model and are refused with the link chain.
pub(super) fn build_leaflet_model(
    raw: &RawLeaflets,
    leaflets: &[Leaflet; 2],
    lp: &FieldPath,
    ctx: &mut Ctx,
) -> LeafletModel {
    let model = raw.model.unwrap_or(LeafletModelName::Converged);
    if raw.accuracy.is_some() && model != LeafletModelName::Converged {
        ctx.err(
            &lp.key("accuracy"),
            "`accuracy` sets the target of the converged rods: it needs leaflet.model = \"converged\"",
        );
    }
    match model {
        LeafletModelName::Links => {
            if raw.degree.is_some() {
                ctx.err(
                    &lp.key("degree"),
                    "`degree` sets the rods' degree: it needs leaflet.model = \"converged\" or \"iga\"",
                );
            }
            refuse_elements(raw, lp, ctx);
            LeafletModel::Links
        }
        LeafletModelName::Converged => {
            refuse_elements(raw, lp, ctx);
            let degree = rod_degree(raw, CONVERGED_DEFAULT_DEGREE, lp, ctx);
            let acc = raw.accuracy.unwrap_or_default();
            let ap = lp.key("accuracy");
            let force_rel = acc.force_rel.unwrap_or(DEFAULT_FORCE_REL);
            ctx.range(&ap.key("force_rel"), force_rel, 1e-6, 0.5, false, "");
            let length_mm = acc.length_mm.unwrap_or(DEFAULT_LENGTH_MM);
            ctx.range(&ap.key("length_mm"), length_mm, 1e-4, 5.0, false, "mm");
            check_rods_build(leaflets, degree, [leaflets[0].links, leaflets[1].links], lp, ctx);
            LeafletModel::Converged(AccuracyTarget { degree, force_rel, length_mm })
        }
        LeafletModelName::Iga => {
            let degree = rod_degree(raw, IGA_DEFAULT_DEGREE, lp, ctx);
            let mut elements = [0usize; 2];
            for side in Side::BOTH {
                let own = raw.sides.get(side.as_str()).and_then(|l| l.elements);
                let (n, path) = match (own, raw.elements) {
                    (Some(n), _) => (n, lp.key(side.as_str()).key("elements")),
                    (None, Some(n)) => (n, lp.key("elements")),
                    (None, None) => {
                        ((IGA_DEFAULT_ELEMENTS_PER_LINK * leaflets[side as usize].links) as i64, lp.key("elements"))
                    }
                };
                // The shared `leaflet.elements` is reported once, not per leaflet.
                let shared_reported =
                    own.is_none() && side == Side::PL && raw.sides.get("AL").is_none_or(|l| l.elements.is_none());
                if !(1..=IGA_MAX_ELEMENTS as i64).contains(&n) && !shared_reported {
                    ctx.err(
                        &path,
                        format!("{n} is out of range: expected 1 to {IGA_MAX_ELEMENTS} elements per leaflet"),
                    );
                }
                elements[side as usize] = n.clamp(1, IGA_MAX_ELEMENTS as i64) as usize;
            }
            check_rods_build(leaflets, degree, elements, lp, ctx);
            LeafletModel::Iga(IgaMesh { degree, elements })
        }
    }
}

fn not_iga(what: &str) -> String {
    format!("`{what}` sets the isogeometric mesh: it needs leaflet.model = \"iga\"")
}

/// `leaflet.elements` and the per-leaflet `elements`, refused (they belong
/// to `model = "iga"`).
fn refuse_elements(raw: &RawLeaflets, lp: &FieldPath, ctx: &mut Ctx) {
    if raw.elements.is_some() {
        ctx.err(&lp.key("elements"), not_iga("elements"));
    }
    for side in Side::BOTH {
        if raw.sides.get(side.as_str()).is_some_and(|l| l.elements.is_some()) {
            ctx.err(&lp.key(side.as_str()).key("elements"), not_iga("elements"));
        }
    }
}

/// `leaflet.degree` of the rods (`default` when absent), checked and
/// clamped to 2 ..= [`IGA_MAX_DEGREE`].
fn rod_degree(raw: &RawLeaflets, default: usize, lp: &FieldPath, ctx: &mut Ctx) -> usize {
    let degree = raw.degree.unwrap_or(default as i64);
    if !(2..=IGA_MAX_DEGREE as i64).contains(&degree) {
        ctx.err(
            &lp.key("degree"),
            format!(
                "{degree} is out of range: expected a degree from 2 to {IGA_MAX_DEGREE} (a Kirchhoff rod needs C1 curves)"
            ),
        );
    }
    degree.clamp(2, IGA_MAX_DEGREE as i64) as usize
}

/// The rods must be buildable from the points (they are, for distinct
/// points; a failure here is reported rather than met in the solver).
fn check_rods_build(leaflets: &[Leaflet; 2], degree: usize, elements: [usize; 2], lp: &FieldPath, ctx: &mut Ctx) {
    for (side, l) in Side::BOTH.iter().zip(leaflets) {
        let built = RestShape::new(&l.points_mm)
            .and_then(|shape| iga_reference(&shape, &l.points_mm, &l.stations, degree, elements[*side as usize]))
            .and_then(|(c, _)| Rod::leaflet(c, l.modulus_mpa, l.thickness_mm, 1.0));
        if let Err(e) = built {
            ctx.err(&lp.key(side.as_str()).key("points_mm"), format!("no isogeometric leaflet from these points: {e}"));
        }
    }
}

pub(super) fn build_leaflet(side: Side, l: &RawLeaflet, iga: bool, p: &FieldPath, ctx: &mut Ctx) -> Option<Leaflet> {
    let n0 = ctx.issues.len();
    let default_links = if side == Side::AL { 10 } else { 8 };
    let links = l.links.unwrap_or(default_links);
    if !(1..=limits::MAX_LINKS as i64).contains(&links) {
        ctx.err(
            &p.key("links"),
            format!("{links} is out of range: expected 1 to {} links (docs/limits.md)", limits::MAX_LINKS),
        );
    }
    let thickness_mm = l.thickness_mm.unwrap_or(1.0);
    ctx.range(&p.key("thickness_mm"), thickness_mm, 0.01, 10.0, false, "mm");
    let modulus_mpa = l.modulus_mpa.unwrap_or(6.0);
    ctx.range(&p.key("modulus_mpa"), modulus_mpa, 0.1, 1e5, false, "MPa");
    let pp = p.key("points_mm");
    if !ctx.count(&pp, "points", l.points_mm.len(), limits::MAX_LEAFLET_POINTS) {
        return None;
    }
    if l.points_mm.len() < 2 {
        ctx.err(&pp, format!("{} point(s): at least 2 are required (hinge to free edge)", l.points_mm.len()));
    }
    let mut pts: Vec<Vec2> = Vec::new();
    for (k, xy) in l.points_mm.iter().enumerate() {
        if let Some(v) = ctx.point(&pp.idx(k), xy) {
            if let Some(prev) = pts.last()
                && (v - prev).norm() < 1e-6
            {
                ctx.err(&pp.idx(k), "repeats the previous point");
            }
            pts.push(v);
        }
    }
    if ctx.issues.len() != n0 {
        return None;
    }
    let links = links as usize;
    // The same stations for every leaflet model (the given points when
    // they are exactly the nodes).
    let stations = station_fractions(&pts, links);
    let nodes = leaflet_nodes(&pts, links, iga);
    if nodes.iter().any(|n| !n.x.is_finite() || !n.y.is_finite())
        || nodes.windows(2).any(|w| (w[1] - w[0]).norm() < 1e-6)
    {
        ctx.err(&pp, "the points do not give a chain of non-zero links");
        return None;
    }
    Some(Leaflet { side, points_mm: pts, links, thickness_mm, modulus_mpa, nodes, stations })
}

/// Refuses leaflets that cross in the starting geometry: a link of one
/// (between its resampled nodes) properly intersecting a link of the
/// other. The solvers keep the leaflets apart by contact, which cannot
/// undo a crossing (each node would be pushed to the wrong side), and the
/// reference geometry is the zero-stress state, so a crossing is an input
/// error, not a state to simulate.
pub(super) fn check_leaflets_apart(leaflets: &[Leaflet; 2], lp: &FieldPath, ctx: &mut Ctx) {
    let cross = |u: Vec2, v: Vec2| u.x * v.y - u.y * v.x;
    let (al, pl) = (&leaflets[0].nodes, &leaflets[1].nodes);
    for i in 0..al.len().saturating_sub(1) {
        let (a0, a1) = (al[i], al[i + 1]);
        for j in 0..pl.len().saturating_sub(1) {
            let (b0, b1) = (pl[j], pl[j + 1]);
            let d1 = cross(a1 - a0, b0 - a0);
            let d2 = cross(a1 - a0, b1 - a0);
            let d3 = cross(b1 - b0, a0 - b0);
            let d4 = cross(b1 - b0, a1 - b0);
            if d1 * d2 < 0.0 && d3 * d4 < 0.0 {
                let t = d3 / (d3 - d4);
                let at = a0 + (a1 - a0) * t;
                ctx.err(
                    &lp.key("PL").key("points_mm"),
                    format!(
                        "the leaflets cross in the starting geometry: AL link {i}-{} and PL link {j}-{} \
                         intersect at ({:.2}, {:.2}) mm; the leaflets must start apart (they may touch)",
                        i + 1,
                        j + 1,
                        at.x,
                        at.y
                    ),
                );
                return;
            }
        }
    }
}
