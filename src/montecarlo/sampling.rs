//! The sampling model of a valve's uncertain inputs (model.md,
//! "Uncertainty"): what one Monte Carlo sample draws, and how it is applied
//! to a network.
//!
//! Per native chorda: with a `table1` law one standard-normal z puts every
//! row and all five parameters of Table 1 at the quantile z of their own
//! lognormal (mean and SD of the row); a `linear` or constant
//! `five_element` chorda gets one lognormal stiffness factor of mean 1 and
//! CV `linear_cv`; E* and dL* are drawn from their own lognormals (Table 2
//! by cross-section class, row by `plan.tissue_limits`, dL*'s SD from the
//! one row the table gives), F* = E* (dL*/100) S. Per papillary tip an
//! offset ~ N(0, papillary_sd_mm) in x and in y, shared by its chordae;
//! native rest lengths the case derived from its geometry are derived from
//! the sampled geometry. Per neochord (by its index in the layout) a length
//! error ~ N(0, length_sd_mm) truncated at +/- 3 SD: its sewn length is its
//! rest length and its stiffness E S / (sewn length). Optionally a leaflet
//! modulus factor and a peak pressure factor (lognormal, mean 1).
//!
//! Every draw is keyed by (seed, sample index, name) ([`super::rng`]).

use super::rng::{Key, lognormal_at};
use crate::case::{Case, ChordaKind, TissueLimits, Uncertainty};
use crate::mechanics::Perturbation;
use crate::mechanics::network::Network;
use crate::tissue::table1::{E1, E1_SD, E2, E2_SD, EP, EP_SD};
use crate::tissue::{CrossSectionClass, SegmentLaw, TissueState, critical_force};
use crate::{Real, Vec2};
use rayon::prelude::*;

/// Neochord length errors are truncated at this many SDs.
pub const LENGTH_TRUNCATION_SD: Real = 3.0;

/// What one sample draws for the native valve (shared by every plan of a
/// case: common random numbers).
#[derive(Clone, Debug)]
pub struct NativeDraw {
    /// Per native chorda (case order): the sampled static law, `None` when
    /// the nominal law is kept.
    pub laws: Vec<Option<SegmentLaw>>,
    /// Per native chorda: the sampled critical force F*, N.
    pub critical_n: Vec<Real>,
    /// Per papillary tip (case order): its offset, mm.
    pub papillary_offset: Vec<Vec2>,
    /// Leaflet modulus factor (1 when off).
    pub leaflet_factor: Real,
    /// Peak pressure factor (1 when off).
    pub pressure_factor: Real,
}

/// The native draws of a case: every sample's tissue and papillary offsets,
/// plus what a neochord needs to draw its own length error.
#[derive(Clone, Debug)]
pub struct Draws {
    /// The settings drawn with.
    pub settings: Uncertainty,
    /// One per sample.
    pub samples: Vec<NativeDraw>,
    /// Per native chorda, the nominal F* of the row `tissue_limits`
    /// selects, N (what the sampled F* scatters around).
    pub nominal_critical_n: Vec<Real>,
    /// Per sample, the length errors of neochordae 1..=`cached`, mm (the
    /// rest of the array unused).
    length_errors: Vec<[Real; CACHED_NEOCHORDAE]>,
    /// How many neochordae's length errors are cached (at most
    /// [`CACHED_NEOCHORDAE`]).
    cached: usize,
}

/// Neochordae whose length errors [`Draws`] draws in advance (more are
/// drawn when asked).
pub const CACHED_NEOCHORDAE: usize = 12;

pub use crate::tissue::limit_state;

/// The sampled Table 1 tangent column of a chorda at standard-normal `z`:
/// E_p + E_1 + E_2 of each row, each parameter at the quantile z of its
/// row's lognormal.
pub fn table1_column(z: Real) -> [Real; 6] {
    let mut col = [0.0; 6];
    for r in 0..6 {
        col[r] = lognormal_at(EP[r], EP_SD[r], z) + lognormal_at(E1[r], E1_SD[r], z) + lognormal_at(E2[r], E2_SD[r], z);
    }
    col
}

/// F* sampled at standard normals (z_E, z_dL) for a chorda of section
/// `s_mm2` in tissue state `state`: E* (dL*/100) S with E* and dL* at those
/// quantiles of their Table 2 lognormals.
pub fn critical_at(s_mm2: Real, state: TissueState, z_e: Real, z_dl: Real) -> Real {
    let class = CrossSectionClass::of(s_mm2);
    let e = lognormal_at(class.modulus_mpa(state), class.modulus_sd_mpa(state), z_e);
    let dl = lognormal_at(class.elongation_pct(), class.elongation_sd_pct(), z_dl);
    e * dl / 100.0 * s_mm2
}

/// The key name of a neochord's length error (by its 1-based index in the
/// layout).
pub fn neochord_key(k: usize) -> String {
    format!("neochord {k}/length")
}

impl Draws {
    /// Draws `u.samples` samples of the native valve of `case`, with the
    /// Table 2 rows chosen by `limits`.
    pub fn new(case: &Case, u: &Uncertainty, limits: TissueLimits) -> Self {
        Self::caching(case, u, limits, CACHED_NEOCHORDAE)
    }

    /// [`Draws::new`] drawing in advance the length errors of the first
    /// `neochordae` neochordae only (at most [`CACHED_NEOCHORDAE`]; the
    /// others are drawn when asked, the same numbers): for a valve whose
    /// neochordae are known, e.g. none.
    pub fn caching(case: &Case, u: &Uncertainty, limits: TissueLimits, neochordae: usize) -> Self {
        let cached = neochordae.min(CACHED_NEOCHORDAE);
        let nominal_critical_n = case
            .chordae
            .iter()
            .map(|c| if c.kind == ChordaKind::Neochord { c.critical_n } else { native_critical(case, c, limits) })
            .collect();
        // Every name is hashed once, and the samples are drawn in parallel
        // (each is a function of its index alone: the same draws as one
        // thread gives).
        let keys = Keys::new(case, u.seed);
        let neo: Vec<Key> = (1..=cached).map(|k| Key::new(u.seed, &neochord_key(k))).collect();
        let samples = (0..u.samples)
            .into_par_iter()
            .with_min_len(64)
            .map(|i| draw_keyed(case, u, limits, &keys, i as u64))
            .collect();
        let length_errors = (0..u.samples)
            .into_par_iter()
            .with_min_len(64)
            .map(|i| {
                let mut e = [0.0; CACHED_NEOCHORDAE];
                for (v, key) in e.iter_mut().zip(&neo) {
                    *v = length_error_keyed(u, key, i);
                }
                e
            })
            .collect();
        Draws { settings: u.clone(), samples, nominal_critical_n, length_errors, cached }
    }

    /// The first `n` samples (the same draws: a screening run is a prefix
    /// of the full one).
    pub fn truncated(&self, n: usize) -> Draws {
        let n = n.min(self.samples.len());
        Draws {
            settings: Uncertainty { samples: n, ..self.settings.clone() },
            samples: self.samples[..n].to_vec(),
            nominal_critical_n: self.nominal_critical_n.clone(),
            length_errors: self.length_errors[..n].to_vec(),
            cached: self.cached,
        }
    }

    /// Number of samples.
    pub fn len(&self) -> usize {
        self.samples.len()
    }

    /// Whether there are none.
    pub fn is_empty(&self) -> bool {
        self.samples.is_empty()
    }

    /// The length error of neochord `k` (1-based, layout order) in sample
    /// `i`, mm.
    pub fn length_error(&self, i: usize, k: usize) -> Real {
        match self.length_errors.get(i).and_then(|e| e[..self.cached].get(k.wrapping_sub(1))) {
            Some(v) => *v,
            None => draw_length_error(&self.settings, i, k),
        }
    }
}

/// The length error of neochord `k` (1-based) in sample `i`, mm: N(0,
/// length_sd_mm) truncated at +/- [`LENGTH_TRUNCATION_SD`] SDs.
pub fn draw_length_error(u: &Uncertainty, i: usize, k: usize) -> Real {
    length_error_keyed(u, &Key::new(u.seed, &neochord_key(k)), i)
}

fn length_error_keyed(u: &Uncertainty, key: &Key, i: usize) -> Real {
    if u.length_sd_mm <= 0.0 {
        return 0.0;
    }
    u.length_sd_mm * key.truncated_normal(i as u64, LENGTH_TRUNCATION_SD)
}

/// The keys of everything a native sample draws, hashed once per case.
struct Keys {
    /// Per case chorda: its table1, stiffness, E* and dL* keys.
    chordae: Vec<[Key; 4]>,
    /// Per papillary tip: its x and y keys.
    papillary: Vec<[Key; 2]>,
    leaflet: Key,
    pressure: Key,
}

impl Keys {
    fn new(case: &Case, seed: u64) -> Self {
        let k = |name: String| Key::new(seed, &name);
        Keys {
            chordae: case
                .chordae
                .iter()
                .map(|c| {
                    [
                        k(format!("{}/table1", c.name)),
                        k(format!("{}/stiffness", c.name)),
                        k(format!("{}/E*", c.name)),
                        k(format!("{}/dL*", c.name)),
                    ]
                })
                .collect(),
            papillary: case
                .papillary
                .iter()
                .map(|p| [k(format!("{}/x", p.name)), k(format!("{}/y", p.name))])
                .collect(),
            leaflet: Key::new(seed, "leaflet/modulus"),
            pressure: Key::new(seed, "pressure/peak"),
        }
    }
}

fn native_critical(case: &Case, c: &crate::case::Chorda, limits: TissueLimits) -> Real {
    let _ = case;
    crate::tissue::critical_force_under(c.cross_section_mm2, c.tissue, limits)
}

/// What sample `i` draws for the native valve of `case`.
pub fn draw_native(case: &Case, u: &Uncertainty, limits: TissueLimits, i: u64) -> NativeDraw {
    draw_keyed(case, u, limits, &Keys::new(case, u.seed), i)
}

fn draw_keyed(case: &Case, u: &Uncertainty, limits: TissueLimits, keys: &Keys, i: u64) -> NativeDraw {
    let mut laws = Vec::with_capacity(case.chordae.len());
    let mut critical_n = Vec::with_capacity(case.chordae.len());
    for (c, [table1, stiffness, e_star, dl_star]) in case.chordae.iter().zip(&keys.chordae) {
        if c.kind == ChordaKind::Neochord {
            // A neochord given in the case: the suture is not sampled.
            laws.push(None);
            critical_n.push(c.critical_n);
            continue;
        }
        let law = c.segments.first().map(|s| s.law);
        let sampled = match law {
            Some(SegmentLaw::Table1) if u.table1 => {
                Some(SegmentLaw::Tabulated { tangent: table1_column(table1.normal(i)) })
            }
            Some(SegmentLaw::Linear { c: k }) if u.linear_cv > 0.0 => {
                let f = lognormal_at(1.0, u.linear_cv, stiffness.normal(i));
                Some(SegmentLaw::Linear { c: k * f })
            }
            Some(SegmentLaw::FiveElement(p)) if u.linear_cv > 0.0 => {
                let f = lognormal_at(1.0, u.linear_cv, stiffness.normal(i));
                Some(SegmentLaw::Linear { c: p.instantaneous() * f })
            }
            _ => None,
        };
        laws.push(sampled);
        let state = limit_state(c.tissue, limits);
        critical_n.push(if u.table2 {
            critical_at(c.cross_section_mm2, state, e_star.normal(i), dl_star.normal(i))
        } else {
            critical_force(c.cross_section_mm2, state)
        });
    }
    let papillary_offset = keys
        .papillary
        .iter()
        .map(|[kx, ky]| {
            if u.papillary_sd_mm > 0.0 {
                Vec2::new(u.papillary_sd_mm * kx.normal(i), u.papillary_sd_mm * ky.normal(i))
            } else {
                Vec2::zeros()
            }
        })
        .collect();
    let leaflet_factor = if u.leaflet_cv > 0.0 { lognormal_at(1.0, u.leaflet_cv, keys.leaflet.normal(i)) } else { 1.0 };
    let pressure_factor =
        if u.pressure_cv > 0.0 { lognormal_at(1.0, u.pressure_cv, keys.pressure.normal(i)) } else { 1.0 };
    NativeDraw { laws, critical_n, papillary_offset, leaflet_factor, pressure_factor }
}

/// The neochordae a case file itself gives (segments of the network's
/// first `n_native` chordae of kind neochord, with their sewn lengths):
/// they draw their length errors first, then a layout's neochordae.
pub fn case_neochordae(net: &Network, n_native: usize) -> Vec<(usize, Real)> {
    net.segments
        .iter()
        .enumerate()
        .filter(|(_, s)| s.chorda < n_native && net.chordae[s.chorda].kind == ChordaKind::Neochord)
        .map(|(k, s)| (k, s.rest))
        .collect()
}

/// The nominal values of what a sample changes in a network, so that each
/// sample starts from them (no state carries over from one sample to the
/// next, whatever the order the samples are run in).
#[derive(Clone, Debug)]
pub struct Nominal {
    laws: Vec<SegmentLaw>,
    rests: Vec<Real>,
    papillary: Vec<Vec2>,
    /// Per network chorda: its index among the case's chordae (natives), or
    /// `None` for a neochord added by a layout.
    native_of: Vec<Option<usize>>,
    /// Per segment whose rest length the case derived from its geometry and
    /// that ends on a papillary tip: (tip index, the other end's reference
    /// position). Its rest length follows the sampled tip.
    derived: Vec<Option<(usize, Vec2)>>,
    /// Neochord segments of the layout, layout order, with nominal lengths.
    neo: Vec<(usize, Real)>,
}

impl Nominal {
    /// Records the nominal state of `net`, whose first `n_native` chordae
    /// are the case's and whose layout neochordae are the segments `neo`
    /// (layout order, with their nominal lengths). A neochord's stiffness
    /// E S / l0 follows its sewn length: c = c_nominal l_nominal / l_sewn.
    pub fn new(net: &Network, n_native: usize, neo: &[(usize, Real)]) -> Self {
        Nominal {
            laws: net.segments.iter().map(|s| s.law).collect(),
            rests: net.segments.iter().map(|s| s.rest).collect(),
            papillary: net.papillary_nodes.iter().map(|&g| net.ref_pos[g as usize]).collect(),
            native_of: (0..net.chordae.len()).map(|c| (c < n_native).then_some(c)).collect(),
            derived: net
                .segments
                .iter()
                .map(|s| {
                    if s.rest_given || s.chorda >= n_native {
                        return None;
                    }
                    let pm = |g: u32| net.papillary_nodes.iter().position(|&p| p == g);
                    match (pm(s.a), pm(s.b)) {
                        (Some(k), None) => Some((k, net.ref_pos[s.b as usize])),
                        (None, Some(k)) => Some((k, net.ref_pos[s.a as usize])),
                        _ => None,
                    }
                })
                .collect(),
            neo: neo.to_vec(),
        }
    }

    /// What sample `i` of `draws` changes from the nominal state (no
    /// state carries over from one sample to the next), into `out`: the
    /// sampled laws and rest lengths (a rest length the case derived from
    /// its geometry follows its sampled papillary tip; a neochord's sewn
    /// length is nominal + error, its stiffness E S / sewn), the tips'
    /// positions and the leaflet factor. Writes the sampled F* of every
    /// network chorda of `net` (neochordae: the suture limit) into
    /// `out_critical`.
    pub fn perturbation(
        &self,
        net: &Network,
        draws: &Draws,
        i: usize,
        out: &mut Perturbation,
        out_critical: &mut Vec<Real>,
    ) {
        let d = &draws.samples[i];
        // Papillary tips.
        out.papillary.clear();
        out.papillary.extend(self.papillary.iter().zip(&d.papillary_offset).map(|(p, o)| p + o));
        // Native segments: law and (derived) rest length.
        out.laws.clear();
        out.rests.clear();
        for (k, s) in net.segments.iter().enumerate() {
            let mut law = self.laws[k];
            let mut rest = self.rests[k];
            if let Some(c) = self.native_of[s.chorda]
                && let Some(l) = d.laws[c]
            {
                law = l;
            }
            if let Some((pm, other)) = self.derived[k] {
                rest = (self.papillary[pm] + d.papillary_offset[pm] - other).norm();
            }
            out.laws.push(law);
            out.rests.push(rest);
        }
        // Neochordae: sewn length = nominal + error, c = E S / sewn.
        for (k, &(seg, l)) in self.neo.iter().enumerate() {
            let sewn = (l + draws.length_error(i, k + 1)).max(0.1);
            if let SegmentLaw::Linear { c } = self.laws[seg] {
                out.laws[seg] = SegmentLaw::Linear { c: c * l / sewn };
            }
            out.rests[seg] = sewn;
        }
        // Leaflet modulus.
        out.leaflet_factor = d.leaflet_factor;
        out_critical.clear();
        for (c, ch) in net.chordae.iter().enumerate() {
            out_critical.push(match self.native_of[c] {
                Some(n) => d.critical_n[n],
                None => ch.critical_n,
            });
        }
    }

    /// The nominal state as a [`Perturbation`] (every sample's change
    /// undone).
    pub fn nominal(&self) -> Perturbation {
        Perturbation {
            laws: self.laws.clone(),
            rests: self.rests.clone(),
            papillary: self.papillary.clone(),
            leaflet_factor: 1.0,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::montecarlo::rng::{normal, truncated_normal};

    /// The parallel, pre-hashed draws are the draws of the keys by name,
    /// sample by sample.
    #[test]
    fn draws_are_the_named_keys_of_each_sample() {
        let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("problems/intact.toml");
        let case = crate::case::load(&path).unwrap();
        let u = Uncertainty { samples: 300, seed: 11, leaflet_cv: 0.2, pressure_cv: 0.1, ..case.uncertainty.clone() };
        let d = Draws::new(&case, &u, TissueLimits::AsCase);
        let d2 = Draws::caching(&case, &u, TissueLimits::AsCase, 2);
        for i in [0usize, 1, 63, 64, 65, 299] {
            for k in 1..=CACHED_NEOCHORDAE + 2 {
                assert_eq!(d.length_error(i, k), d2.length_error(i, k));
            }
            let s = &d.samples[i];
            for (c, ch) in case.chordae.iter().enumerate() {
                if ch.kind == ChordaKind::Neochord {
                    continue;
                }
                let ze = normal(u.seed, i as u64, &format!("{}/E*", ch.name));
                let zl = normal(u.seed, i as u64, &format!("{}/dL*", ch.name));
                let state = limit_state(ch.tissue, TissueLimits::AsCase);
                assert_eq!(s.critical_n[c], critical_at(ch.cross_section_mm2, state, ze, zl));
            }
            for (k, p) in case.papillary.iter().enumerate() {
                let x = u.papillary_sd_mm * normal(u.seed, i as u64, &format!("{}/x", p.name));
                let y = u.papillary_sd_mm * normal(u.seed, i as u64, &format!("{}/y", p.name));
                assert_eq!(s.papillary_offset[k], Vec2::new(x, y));
            }
            let lf = lognormal_at(1.0, u.leaflet_cv, normal(u.seed, i as u64, "leaflet/modulus"));
            assert_eq!(s.leaflet_factor, lf);
            let pf = lognormal_at(1.0, u.pressure_cv, normal(u.seed, i as u64, "pressure/peak"));
            assert_eq!(s.pressure_factor, pf);
            // Cached and drawn on demand (k > CACHED_NEOCHORDAE) alike.
            for k in 1..=CACHED_NEOCHORDAE + 2 {
                let e = u.length_sd_mm * truncated_normal(u.seed, i as u64, &neochord_key(k), LENGTH_TRUNCATION_SD);
                assert_eq!(d.length_error(i, k), e);
            }
        }
    }
}
