//! `[[chorda]]`: names, inner nodes, segments resolved to points, the tree
//! check, and each segment's law, rest length and cross-section; the suture
//! of a neochord (and of a plan).

use super::ctx::{Ctx, valid_name};
use super::hints::closest;
use crate::case::limits;
use crate::case::limits::COORD_LIMIT_MM;
use crate::case::model::*;
use crate::case::node_name::{self, resolve_global_point};
use crate::case::schema::*;
use crate::case::spans::FieldPath;
use crate::disjoint::DisjointSets;
use crate::tissue::{SegmentLaw, Suture, TissueState, critical_force, table1::FiveParams};
use crate::{Real, Vec2};
use std::collections::{BTreeMap, HashSet};

/// Every `[[chorda]]` in file order, pushed to `case.chordae`; `false`
/// when a count is over its limit (the case is not built further).
pub(super) fn build_chordae(raw: &RawCase, case: &mut Case, ctx: &mut Ctx) -> bool {
    let root = FieldPath::root();
    if !ctx.count(&root.key("chorda"), "chordae", raw.chorda.len(), limits::MAX_CHORDAE) {
        return false;
    }
    let inner_total: usize = raw.chorda.iter().map(|c| c.inner_mm.as_ref().map_or(0, |m| m.len())).sum();
    if !ctx.count(&root.key("chorda"), "inner nodes over all chordae", inner_total, limits::MAX_INNER_NODES) {
        return false;
    }
    let mut names = HashSet::new();
    for (i, c) in raw.chorda.iter().enumerate() {
        let p = root.key("chorda").idx(i);
        if !names.insert(c.name.clone()) {
            ctx.err(&p.key("name"), format!("chorda name `{}` is used twice", c.name));
        }
        if let Some(ch) = build_chorda(case, c, &p, ctx) {
            case.chordae.push(ch);
        }
    }
    true
}

pub(super) fn build_chorda(case: &Case, c: &RawChorda, p: &FieldPath, ctx: &mut Ctx) -> Option<Chorda> {
    let n0 = ctx.issues.len();
    if !valid_name(&c.name) {
        ctx.err(&p.key("name"), format!("`{}` is not a valid chorda name (non-empty, no `:`, `/` or spaces)", c.name));
    }
    let neo = c.kind == ChordaKind::Neochord;

    // Inner nodes.
    let mut inner: Vec<(String, Vec2)> = Vec::new();
    if let Some(map) = &c.inner_mm {
        for (name, xy) in map {
            let ip = p.key("inner_mm").key(name);
            if !valid_name(name) {
                ctx.err(&ip, format!("`{name}` is not a valid inner node name (no `:`, `/` or spaces)"));
            } else if case.papillary_index(name).is_some() {
                ctx.err(&ip, format!("inner node `{name}` has the name of a papillary tip"));
            }
            if let Some(v) = ctx.point(&ip, xy) {
                inner.push((name.clone(), v));
            }
        }
    }

    // Segments.
    let sp = p.key("segments");
    if !ctx.count(&sp, "segments", c.segments.len(), limits::MAX_SEGMENTS_PER_CHORDA) {
        return None;
    }
    if c.segments.is_empty() {
        ctx.err(&sp, "a chorda needs at least one segment");
    }
    let mut ends: Vec<(PointRef, PointRef)> = Vec::new();
    for (k, [a, b]) in c.segments.iter().enumerate() {
        let ep = sp.idx(k);
        let mut res = [None, None];
        for (j, name) in [a, b].iter().enumerate() {
            let r = resolve_global_point(case, name)
                .or_else(|| inner.iter().position(|(n, _)| n == *name).map(PointRef::Inner));
            if r.is_none() {
                let hint = match parse_leaflet_node(name) {
                    Some((side, _)) => format!(
                        "`{name}` does not exist: {} has nodes 0 to {}",
                        side.as_str(),
                        case.leaflet(side).links
                    ),
                    None => {
                        let near = closest(
                            name,
                            case.papillary.iter().map(|p| p.name.as_str()).chain(inner.iter().map(|(n, _)| n.as_str())),
                        );
                        node_name::node_name_problem(case, name).unwrap_or_else(|| {
                            format!(
                                "`{name}` is not a papillary tip, a leaflet node or an inner node of this chorda{}",
                                near.map(|c| format!("; did you mean `{c}`?")).unwrap_or_default()
                            )
                        })
                    }
                };
                ctx.err(&ep.idx(j), hint);
            }
            res[j] = r;
        }
        if let [Some(ra), Some(rb)] = res {
            if ra == rb {
                ctx.err(&ep, format!("segment joins `{a}` to itself"));
            }
            ends.push((ra, rb));
        }
    }
    if ctx.issues.len() != n0 {
        return None;
    }

    // Tree check: no cycle, every part reaches an end, inner nodes used and
    // branching (a dangling inner node has no equilibrium).
    let mut verts: Vec<PointRef> = Vec::new();
    let vid = |verts: &mut Vec<PointRef>, r: PointRef| match verts.iter().position(|v| *v == r) {
        Some(i) => i,
        None => {
            verts.push(r);
            verts.len() - 1
        }
    };
    let mut sets = DisjointSets::default();
    let mut degree: BTreeMap<usize, usize> = BTreeMap::new();
    for (k, (a, b)) in ends.iter().enumerate() {
        let ia = vid(&mut verts, *a);
        let ib = vid(&mut verts, *b);
        sets.grow(verts.len());
        if !sets.union(ia, ib) {
            ctx.err(&sp.idx(k), "this segment closes a cycle: a chorda must be a tree");
        }
        if let PointRef::Inner(i) = a {
            *degree.entry(*i).or_default() += 1;
        }
        if let PointRef::Inner(i) = b {
            *degree.entry(*i).or_default() += 1;
        }
    }
    for (i, (name, _)) in inner.iter().enumerate() {
        match degree.get(&i).copied().unwrap_or(0) {
            0 => ctx.err(&p.key("inner_mm").key(name), format!("inner node `{name}` is not used by any segment")),
            1 => ctx.err(
                &p.key("inner_mm").key(name),
                format!("inner node `{name}` has a single segment: a branch point needs at least two"),
            ),
            _ => {}
        }
    }
    // Each component must hold an end (leaflet node or papillary tip).
    let mut anchored: HashSet<usize> = HashSet::new();
    for (i, v) in verts.iter().enumerate() {
        if !matches!(v, PointRef::Inner(_)) {
            anchored.insert(sets.find(i));
        }
    }
    for (i, v) in verts.iter().enumerate() {
        if let PointRef::Inner(k) = v
            && !anchored.contains(&sets.find(i))
        {
            ctx.err(
                &p.key("inner_mm").key(&inner[*k].0),
                format!("inner node `{}` is in a part of the chorda not connected to any end", inner[*k].0),
            );
        }
    }

    // Laws, rest lengths, cross-section.
    let nseg = ends.len();
    let tissue = c.tissue.unwrap_or(TissueState::Healthy);
    let state = c.state.unwrap_or_default();
    let mut cut = vec![false; nseg];
    if let Some(cs) = &c.cut {
        for (k, &i) in cs.iter().enumerate() {
            if i < 0 || i as usize >= nseg {
                ctx.err(
                    &p.key("cut").idx(k),
                    format!("segment index {i} does not exist: expected 0 to {}", nseg.saturating_sub(1)),
                );
            } else if cut[i as usize] {
                ctx.err(&p.key("cut").idx(k), format!("segment {i} is listed twice"));
            } else {
                cut[i as usize] = true;
            }
        }
    }
    let ref_len = |k: usize| -> Real {
        let (a, b) = ends[k];
        (pos_of(case, &inner, a) - pos_of(case, &inner, b)).norm()
    };
    let mut rest = vec![0.0; nseg];
    for k in 0..nseg {
        rest[k] = ref_len(k);
    }
    let mut laws = vec![SegmentLaw::Table1; nseg];
    let (cross_section, suture, critical_n);
    if neo {
        for (field, set) in [
            ("cross_section_mm2", c.cross_section_mm2.is_some()),
            ("tissue", c.tissue.is_some()),
            ("law", c.law.is_some()),
            ("five_element", c.five_element.is_some()),
            ("stiffness_n_per_mm", c.stiffness_n_per_mm.is_some()),
            ("rest_mm", c.rest_mm.is_some()),
            ("inner_mm", c.inner_mm.is_some()),
        ] {
            if set {
                ctx.err(
                    &p.key(field),
                    format!("`{field}` does not apply to a neochord: its law comes from `suture` and `length_mm`"),
                );
            }
        }
        if nseg != 1 {
            ctx.err(&sp, format!("a neochord is one segment (anchor to leaflet node); got {nseg}"));
        }
        let s = build_suture(c.suture.as_ref());
        if let Err(problems) = s.validate() {
            ctx.suture(&p.key("suture"), &problems);
        }
        let lp = p.key("length_mm");
        match c.length_mm {
            None => ctx.err(&lp, "a neochord needs its sewn length `length_mm`"),
            Some(l) => {
                if ctx.range(&lp, l, 0.01, COORD_LIMIT_MM, false, "mm") {
                    rest[0] = l;
                    laws[0] = SegmentLaw::Linear { c: s.stiffness(l) };
                }
            }
        }
        cross_section = s.area_mm2();
        critical_n = s.limit_n;
        suture = Some(s);
    } else {
        for (field, set) in [("length_mm", c.length_mm.is_some()), ("suture", c.suture.is_some())] {
            if set {
                ctx.err(&p.key(field), format!("`{field}` is only for kind = \"neochord\""));
            }
        }
        let cp = p.key("cross_section_mm2");
        cross_section = match c.cross_section_mm2 {
            None => {
                ctx.err(&cp, "a native chorda needs `cross_section_mm2` (it selects the Table 2 row)");
                0.0
            }
            Some(s) => {
                ctx.range(&cp, s, 0.01, 20.0, false, "mm²");
                s
            }
        };
        critical_n = critical_force(cross_section, tissue);
        suture = None;
        let law = c.law.unwrap_or(LawName::Table1);
        if law != LawName::Linear && c.stiffness_n_per_mm.is_some() {
            ctx.err(&p.key("stiffness_n_per_mm"), "`stiffness_n_per_mm` is only for law = \"linear\"");
        }
        if law != LawName::FiveElement && c.five_element.is_some() {
            ctx.err(&p.key("five_element"), "`five_element` is only for law = \"five_element\"");
        }
        match law {
            LawName::Table1 => {}
            LawName::Linear => {
                let kp = p.key("stiffness_n_per_mm");
                match &c.stiffness_n_per_mm {
                    None => ctx.err(&kp, "law = \"linear\" needs `stiffness_n_per_mm` (one value, or one per segment)"),
                    Some(OneOrMany::One(v)) => {
                        if ctx.range(&kp, *v, 1e-6, 1e4, false, "N/mm") {
                            laws.iter_mut().for_each(|l| *l = SegmentLaw::Linear { c: *v });
                        }
                    }
                    Some(OneOrMany::Many(vs)) => {
                        if vs.len() != nseg {
                            ctx.err(&kp, format!("{} stiffnesses for {nseg} segments", vs.len()));
                        } else {
                            for (k, v) in vs.iter().enumerate() {
                                if ctx.range(&kp.idx(k), *v, 1e-6, 1e4, false, "N/mm") {
                                    laws[k] = SegmentLaw::Linear { c: *v };
                                }
                            }
                        }
                    }
                }
            }
            LawName::FiveElement => {
                let fp = p.key("five_element");
                match &c.five_element {
                    None => ctx.err(&fp, "law = \"five_element\" needs `five_element = { ep, e1, e2, eta1, eta2 }`"),
                    Some(f) => {
                        let mut ok = true;
                        for (n, v) in [("ep", f.ep), ("e1", f.e1), ("e2", f.e2)] {
                            ok &= ctx.range(&fp.key(n), v, 0.0, 1e4, false, "N/mm");
                        }
                        for (n, v) in [("eta1", f.eta1), ("eta2", f.eta2)] {
                            ok &= ctx.range(&fp.key(n), v, 1e-6, 1e6, false, "N·s/mm");
                        }
                        if ok && f.ep + f.e1 + f.e2 <= 0.0 {
                            ctx.err(&fp, "ep + e1 + e2 must be positive");
                            ok = false;
                        }
                        if ok {
                            let fpar = FiveParams { ep: f.ep, e1: f.e1, e2: f.e2, eta1: f.eta1, eta2: f.eta2 };
                            laws.iter_mut().for_each(|l| *l = SegmentLaw::FiveElement(fpar));
                        }
                    }
                }
            }
        }
        if let Some(rs) = &c.rest_mm {
            let rp = p.key("rest_mm");
            if rs.len() != nseg {
                ctx.err(&rp, format!("{} rest lengths for {nseg} segments", rs.len()));
            } else {
                for (k, v) in rs.iter().enumerate() {
                    if ctx.range(&rp.idx(k), *v, 0.01, COORD_LIMIT_MM, false, "mm") {
                        rest[k] = *v;
                    }
                }
            }
        }
    }
    for k in 0..nseg {
        if ref_len(k) < 1e-6 {
            ctx.err(&sp.idx(k), "segment has zero length in the reference geometry");
        }
    }
    if ctx.issues.len() != n0 {
        return None;
    }
    let segments = (0..nseg)
        .map(|k| Segment {
            from: ends[k].0,
            to: ends[k].1,
            rest_mm: rest[k],
            law: laws[k],
            cut: cut[k],
            rest_given: neo || c.rest_mm.is_some(),
        })
        .collect();
    Some(Chorda {
        name: c.name.clone(),
        kind: c.kind,
        inner,
        segments,
        cross_section_mm2: cross_section,
        tissue,
        state,
        suture,
        critical_n,
    })
}

fn pos_of(case: &Case, inner: &[(String, Vec2)], r: PointRef) -> Vec2 {
    match r {
        PointRef::Inner(i) => inner[i].1,
        PointRef::Leaflet { side, node } => case.leaflet(side).nodes[node],
        PointRef::Papillary(i) => case.papillary[i].pos,
    }
}

/// The suture as written (defaults where the file gives nothing); its
/// ranges are [`Suture::validate`]'s.
pub(super) fn build_suture(s: Option<&RawSuture>) -> Suture {
    let mut out = Suture::default();
    if let Some(s) = s {
        if let Some(d) = s.diameter_mm {
            out.diameter_mm = d;
        }
        if let Some(m) = s.modulus_mpa {
            out.modulus_mpa = m;
        }
        if let Some(l) = s.limit_n {
            out.limit_n = l;
        }
    }
    out
}
