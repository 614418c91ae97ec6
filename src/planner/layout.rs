//! Layouts: the discrete part of a plan.

use crate::Real;
use crate::case::{Case, Chorda, ChordaKind, ChordaState, PointRef, Segment, SegmentRef, Side};
use crate::mechanics::{Repair, RepairNeochord};
use crate::tissue::{SegmentLaw, TissueState};

/// One neochord of a layout: anchored on a papillary tip, sewn to a leaflet
/// node, with its length (mm; the optimiser's variable).
#[derive(Clone, Debug, PartialEq)]
pub struct NeoSpec {
    /// Papillary tip (index into `case.papillary`).
    pub anchor: usize,
    /// Leaflet and node it is sewn to.
    pub attach: (Side, usize),
    /// Sewn length, mm.
    pub length_mm: Real,
}

/// A layout: neochordae and native segments cut.
#[derive(Clone, Debug, PartialEq, Default)]
pub struct Layout {
    /// Neochordae.
    pub neos: Vec<NeoSpec>,
    /// Native segments cut.
    pub cuts: Vec<SegmentRef>,
}

impl Layout {
    /// The layout with its neochordae at `lengths` (mm, layout order).
    pub fn with_lengths(&self, lengths: &[Real]) -> Layout {
        let mut l = self.clone();
        for (n, len) in l.neos.iter_mut().zip(lengths) {
            n.length_mm = *len;
        }
        l
    }

    /// The repair this layout makes on `case`: the one way a layout
    /// becomes a repair. Its cuts are the case's segments it names, and
    /// each neochord is a chorda of its own named N1, N2, … (plan-N1 …
    /// when the case uses those names), a suture of the case's `[plan]`
    /// from its papillary tip to its leaflet node, at its length (the
    /// plan's longest length when it has none yet). The simulator applies
    /// it to the valve ([`crate::mechanics::Simulator::repaired`]);
    /// [`Layout::apply`] writes it into a case for the cycle, the pictures
    /// and the report.
    pub fn repair(&self, case: &Case) -> Repair {
        let plan = case.plan.clone().unwrap_or_default();
        let prefix = if case.chordae.iter().any(|ch| ch.name.starts_with('N')) { "plan-N" } else { "N" };
        let s = plan.suture;
        Repair {
            cuts: self.cuts.iter().map(|c| (c.chorda, c.segment)).collect(),
            neochordae: self
                .neos
                .iter()
                .enumerate()
                .map(|(i, n)| {
                    let l = if n.length_mm > 0.0 { n.length_mm } else { plan.length_mm.1 };
                    RepairNeochord {
                        name: format!("{prefix}{}", i + 1),
                        tip: n.anchor,
                        attach: n.attach,
                        length_mm: l,
                        stiffness: s.stiffness(l),
                        suture: s,
                    }
                })
                .collect(),
        }
    }

    /// `case` with this layout's [`Layout::repair`] written into it: its
    /// cuts marked on the case's segments, its neochordae appended.
    pub fn apply(&self, case: &Case) -> Case {
        let mut c = case.clone();
        let r = self.repair(case);
        for &(chorda, segment) in &r.cuts {
            c.chordae[chorda].segments[segment].cut = true;
        }
        for n in r.neochordae {
            let s = n.suture;
            c.chordae.push(Chorda {
                name: n.name,
                kind: ChordaKind::Neochord,
                inner: Vec::new(),
                segments: vec![Segment {
                    from: PointRef::Papillary(n.tip),
                    to: PointRef::Leaflet { side: n.attach.0, node: n.attach.1 },
                    rest_mm: n.length_mm,
                    rest_given: true,
                    law: SegmentLaw::Linear { c: n.stiffness },
                    cut: false,
                }],
                cross_section_mm2: s.area_mm2(),
                tissue: TissueState::Healthy,
                state: ChordaState::Intact,
                suture: Some(s),
                critical_n: s.limit_n,
            });
        }
        c
    }

    /// The neochordae as "ANCHOR>AL:k" items, for tables.
    pub fn describe(&self, case: &Case) -> String {
        let mut parts: Vec<String> = self
            .neos
            .iter()
            .map(|n| {
                format!("{}>{}:{}@{:.2}", case.papillary[n.anchor].name, n.attach.0.as_str(), n.attach.1, n.length_mm)
            })
            .collect();
        for c in &self.cuts {
            parts.push(format!("cut {}", cut_name(case, c)));
        }
        if parts.is_empty() { "(no neochord)".to_string() } else { parts.join(" ") }
    }
}

/// `CHORDA/index` of a native segment.
pub fn cut_name(case: &Case, c: &SegmentRef) -> String {
    format!("{}/{}", case.chordae[c.chorda].name, c.segment)
}

/// Every layout of the plan's decision space, without duplicates and
/// without symmetric orderings: 0 to `max_neochordae` neochordae on
/// distinct (attachment, anchor) pairs, taken as increasing index
/// combinations, times every subset of `may_cut`. Grouped by neochord count
/// (the planner optimises them stage by stage). Lengths are left at 0.
pub fn enumerate(case: &Case) -> Vec<Vec<Layout>> {
    let Some(plan) = &case.plan else { return Vec::new() };
    let mut pairs = Vec::new();
    for &a in &plan.attach {
        for &p in &plan.anchor {
            pairs.push((p, a));
        }
    }
    let m = plan.may_cut.len().min(12);
    let cut_sets: Vec<Vec<SegmentRef>> = (0..(1usize << m))
        .map(|mask| (0..m).filter(|i| mask >> i & 1 == 1).map(|i| plan.may_cut[i].clone()).collect())
        .collect();
    let mut stages = Vec::new();
    for k in 0..=plan.max_neochordae.min(pairs.len()) {
        let mut stage = Vec::new();
        for combo in combinations(pairs.len(), k) {
            for cuts in &cut_sets {
                stage.push(Layout {
                    neos: combo
                        .iter()
                        .map(|&i| NeoSpec { anchor: pairs[i].0, attach: pairs[i].1, length_mm: 0.0 })
                        .collect(),
                    cuts: cuts.clone(),
                });
            }
        }
        stages.push(stage);
    }
    stages
}

/// All increasing k-combinations of 0..n.
pub fn combinations(n: usize, k: usize) -> Vec<Vec<usize>> {
    let mut out = Vec::new();
    let mut cur = Vec::with_capacity(k);
    fn rec(start: usize, n: usize, k: usize, cur: &mut Vec<usize>, out: &mut Vec<Vec<usize>>) {
        if cur.len() == k {
            out.push(cur.clone());
            return;
        }
        for i in start..n {
            if n - i < k - cur.len() {
                break;
            }
            cur.push(i);
            rec(i + 1, n, k, cur, out);
            cur.pop();
        }
    }
    rec(0, n, k, &mut cur, &mut out);
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn combinations_are_unique_and_counted() {
        assert_eq!(combinations(12, 2).len(), 66);
        assert_eq!(combinations(12, 4).len(), 495);
        assert_eq!(combinations(3, 0), vec![Vec::<usize>::new()]);
        let c = combinations(5, 3);
        let mut s = c.clone();
        s.sort();
        s.dedup();
        assert_eq!(s.len(), c.len());
        assert!(c.iter().all(|v| v.windows(2).all(|w| w[0] < w[1])));
    }
}
