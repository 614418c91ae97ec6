//! Names of leaflet nodes, in one place: the node index a solver uses
//! (`AL:10`) and the attachment points a surgeon names (`AL:edge`, the free
//! edge; `PL:edge-4mm`, 4 mm from the free edge along the leaflet).
//!
//! Nodes are discrete, so a distance maps to the node nearest to it along
//! the leaflet chain in the reference geometry (arc length from the free
//! edge node, link by link; a tie goes to the node nearer the edge). The
//! mapping is kept ([`NodeAlias`]) so that `check` can report it.

pub use super::model::NodeAlias;
use super::model::{Case, Leaflet, PointRef, Side};
use super::schema::RawCase;
use crate::Real;

/// A leaflet node as written: by index, or by its distance from the free
/// edge.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum NodeName {
    /// `AL:k`: node k (0 = hinge).
    Index(usize),
    /// `AL:edge` (0 mm) or `AL:edge-Xmm`: the node nearest X mm from the
    /// free edge, measured along the leaflet.
    FromEdge(Real),
}

/// Parses `AL:k`, `AL:edge` or `AL:edge-Xmm` (X a non-negative decimal
/// number of mm, e.g. `PL:edge-4mm`, `PL:edge-2.5mm`). Syntax only: no
/// range check, no geometry.
pub fn parse(s: &str) -> Option<(Side, NodeName)> {
    let (side, rest) = s.split_once(':')?;
    let side = match side {
        "AL" => Side::AL,
        "PL" => Side::PL,
        _ => return None,
    };
    if !rest.is_empty() && rest.len() <= 6 && rest.bytes().all(|b| b.is_ascii_digit()) {
        return Some((side, NodeName::Index(rest.parse().ok()?)));
    }
    let tail = rest.strip_prefix("edge")?;
    if tail.is_empty() {
        return Some((side, NodeName::FromEdge(0.0)));
    }
    let num = tail.strip_prefix('-')?.strip_suffix("mm")?;
    // Digits with at most one decimal point: no signs, exponents or `inf`.
    let ok = !num.is_empty()
        && num.len() <= 12
        && num.bytes().all(|b| b.is_ascii_digit() || b == b'.')
        && num.bytes().filter(|&b| b == b'.').count() <= 1
        && num.bytes().any(|b| b.is_ascii_digit());
    if !ok {
        return None;
    }
    let d: Real = num.parse().ok()?;
    d.is_finite().then_some((side, NodeName::FromEdge(d)))
}

impl Leaflet {
    /// Arc length from the free edge to each node along the chain, mm
    /// (the free edge 0, the hinge the leaflet's length).
    pub fn distance_from_edge_mm(&self) -> Vec<Real> {
        let n = self.nodes.len();
        let mut d = vec![0.0; n];
        for k in (0..n.saturating_sub(1)).rev() {
            d[k] = d[k + 1] + (self.nodes[k + 1] - self.nodes[k]).norm();
        }
        d
    }

    /// The node nearest `mm` from the free edge along the leaflet, with its
    /// own distance; `None` when `mm` is negative or longer than the leaflet
    /// (beyond the hinge). A tie goes to the node nearer the edge.
    pub fn node_from_edge(&self, mm: Real) -> Option<(usize, Real)> {
        let d = self.distance_from_edge_mm();
        let total = d.first().copied().unwrap_or(0.0);
        if !(mm.is_finite() && mm >= 0.0 && mm <= total + 1e-9) {
            return None;
        }
        let mut best = (d.len().saturating_sub(1), Real::INFINITY);
        for (k, &dk) in d.iter().enumerate().rev() {
            if (dk - mm).abs() < best.1 - 1e-12 {
                best = (k, (dk - mm).abs());
            }
        }
        Some((best.0, d[best.0]))
    }
}

impl Case {
    /// Resolves a leaflet node name: `AL:k` to (AL, k) without a range
    /// check (callers say which range they accept), `AL:edge` and
    /// `AL:edge-Xmm` to the nearest node ([`Leaflet::node_from_edge`]).
    /// `None` for anything else, or a distance beyond the hinge
    /// ([`node_name_problem`] explains why).
    pub fn leaflet_node(&self, s: &str) -> Option<(Side, usize)> {
        resolve(&self.leaflets, s).map(|(side, node, _)| (side, node))
    }
}

/// Resolves against the two leaflets; the third field is the alias when the
/// name was a distance from the edge.
pub(crate) fn resolve(leaflets: &[Leaflet; 2], s: &str) -> Option<(Side, usize, Option<NodeAlias>)> {
    match parse(s)? {
        (side, NodeName::Index(k)) => Some((side, k, None)),
        (side, NodeName::FromEdge(mm)) => {
            let (node, actual_mm) = leaflets[side as usize].node_from_edge(mm)?;
            Some((side, node, Some(NodeAlias { name: s.to_string(), side, node, requested_mm: mm, actual_mm })))
        }
    }
}

/// Resolves a global point name: `AL:k`, `PL:k` or a papillary tip.
pub(crate) fn resolve_global_point(case: &Case, name: &str) -> Option<PointRef> {
    if let Some((side, node)) = case.leaflet_node(name) {
        return (node <= case.leaflet(side).links).then_some(PointRef::Leaflet { side, node });
    }
    case.papillary_index(name).map(PointRef::Papillary)
}

/// Why `s` names no leaflet node of `case`, when it looks like one
/// (`AL:...`, `PL:...`): the node range, the length of the leaflet, or the
/// accepted forms. `None` for names that do not start with `AL:` or `PL:`,
/// and for names that resolve.
pub fn node_name_problem(case: &Case, s: &str) -> Option<String> {
    let (side, rest) = s.split_once(':')?;
    let side = match side {
        "AL" => Side::AL,
        "PL" => Side::PL,
        _ => return None,
    };
    let leaf = case.leaflet(side);
    let forms = format!(
        "a leaflet node is {0}:k (k = 0 at the hinge to {1} at the free edge), {0}:edge, or {0}:edge-Xmm (the node nearest X mm from the free edge)",
        side.as_str(),
        leaf.links
    );
    match parse(s) {
        Some((_, NodeName::Index(k))) if k > leaf.links => {
            Some(format!("`{s}` does not exist: {} has nodes 0 to {}", side.as_str(), leaf.links))
        }
        Some((_, NodeName::Index(_))) => None,
        Some((_, NodeName::FromEdge(mm))) => {
            let total = leaf.distance_from_edge_mm().first().copied().unwrap_or(0.0);
            (leaf.node_from_edge(mm).is_none()).then(|| {
                format!(
                    "`{s}` is beyond the hinge: {} is {total:.2} mm long from the hinge to the free edge",
                    side.as_str()
                )
            })
        }
        None => Some(format!("`{s}` ({rest:?} after the colon) is not a node name: {forms}")),
    }
}

/// Every distance-from-edge name used in the file (chorda segments, plan
/// attachment candidates, tracks) with the node it maps to, in file order,
/// each name once.
pub(crate) fn aliases(raw: &RawCase, case: &Case) -> Vec<NodeAlias> {
    let mut names: Vec<&str> = Vec::new();
    for c in &raw.chorda {
        for seg in &c.segments {
            names.extend(seg.iter().map(String::as_str));
        }
    }
    if let Some(p) = &raw.plan {
        names.extend(p.attach.iter().map(String::as_str));
    }
    if let Some(m) = &raw.motion {
        names.extend(m.track.keys().map(String::as_str));
    }
    let mut out: Vec<NodeAlias> = Vec::new();
    for n in names {
        if let Some((_, _, Some(a))) = resolve(&case.leaflets, n)
            && !out.iter().any(|o| o.name == a.name)
        {
            out.push(a);
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn parses_the_forms() {
        assert_eq!(parse("AL:10"), Some((Side::AL, NodeName::Index(10))));
        assert_eq!(parse("PL:edge"), Some((Side::PL, NodeName::FromEdge(0.0))));
        assert_eq!(parse("PL:edge-4mm"), Some((Side::PL, NodeName::FromEdge(4.0))));
        assert_eq!(parse("AL:edge-2.5mm"), Some((Side::AL, NodeName::FromEdge(2.5))));
        for bad in [
            "AL:",
            "AL:edge-",
            "AL:edge-mm",
            "AL:edge-4",
            "AL:edge4mm",
            "AL:edge--4mm",
            "AL:edge-1e3mm",
            "AL:edge-infmm",
            "AL:edge-.mm",
            "AL:edge-1.2.3mm",
            "XL:3",
            "AL:-3",
            "AL:edge+4mm",
            "AL",
            "",
        ] {
            assert_eq!(parse(bad), None, "{bad}");
        }
    }

    fn leaflet() -> Leaflet {
        // Links of 1, 2, 3 mm: distances from the edge 6, 5, 3, 0.
        let nodes = vec![
            crate::Vec2::new(0.0, 0.0),
            crate::Vec2::new(1.0, 0.0),
            crate::Vec2::new(3.0, 0.0),
            crate::Vec2::new(6.0, 0.0),
        ];
        Leaflet {
            side: Side::AL,
            points_mm: nodes.clone(),
            links: 3,
            thickness_mm: 1.0,
            modulus_mpa: 6.0,
            nodes,
            stations: vec![0.0, 1.0 / 3.0, 2.0 / 3.0, 1.0],
        }
    }

    #[test]
    fn distance_maps_to_the_nearest_node() {
        let l = leaflet();
        assert_eq!(l.distance_from_edge_mm(), vec![6.0, 5.0, 3.0, 0.0]);
        assert_eq!(l.node_from_edge(0.0), Some((3, 0.0)));
        assert_eq!(l.node_from_edge(1.4), Some((3, 0.0)));
        assert_eq!(l.node_from_edge(1.6), Some((2, 3.0)));
        // A tie (1.5 mm from both) goes to the node nearer the edge.
        assert_eq!(l.node_from_edge(1.5), Some((3, 0.0)));
        assert_eq!(l.node_from_edge(5.6), Some((0, 6.0)));
        assert_eq!(l.node_from_edge(6.0), Some((0, 6.0)));
        assert_eq!(l.node_from_edge(6.1), None);
        assert_eq!(l.node_from_edge(-1.0), None);
        assert_eq!(l.node_from_edge(Real::NAN), None);
    }
}
