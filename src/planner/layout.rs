//! Layouts: the discrete part of a plan.

use crate::Real;
use crate::case::{Case, SegmentRef, Side};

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
