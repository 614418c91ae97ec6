//! A case built from an echo report: the few measurements echocardiography
//! gives (annulus antero-posterior diameter, leaflet lengths, their angles
//! or the tenting height, papillary tips, thickness, the chordae seen, which
//! are ruptured or elongated, tissue state, pressure), with published
//! defaults for what is not measured, become a commented case file of
//! format 1.
//!
//! This module sits before [`crate::case`] in the data flow: it only writes
//! case text, and checks that text with [`crate::case::parse`] before
//! handing it over. The geometry is in [`closure`], the rest here, the text
//! in [`write`](mod@write). Every default names its source in [`defaults`] and in the
//! comment the case file carries next to the number.

pub mod closure;
pub mod write;

use crate::Real;
use crate::case::{Case, Side};
use crate::tissue::TissueState;
use closure::{Closure, ClosureError, ClosureFrom, ClosureInput};

/// The defaults of an echo report, each with its source (as written into
/// the case file).
pub mod defaults {
    use crate::Real;

    /// A default value and where it comes from.
    #[derive(Clone, Copy, Debug, PartialEq)]
    pub struct Default {
        /// The value, in the field's unit.
        pub value: Real,
        /// Its source, for the case file's comment.
        pub source: &'static str,
    }

    /// Annulus antero-posterior diameter, mm.
    pub const ANNULUS_MM: Default = Default {
        value: 28.0,
        source: "default 28 mm: the end-systolic AP diameter of the reference valve, inside the end-systolic \
                 95 % range 22-36 mm of RT3DE and TEE studies (mean 30.8 +/- 4.4 mm)",
    };
    /// Anterior leaflet length, hinge to free edge, mm.
    pub const AL_MM: Default = Default {
        value: 23.5,
        source: "default 23.5 mm: anterior leaflet height 20-24 mm commonly quoted (Prescott et al., Vessel Plus 2019)",
    };
    /// Posterior leaflet length, hinge to free edge, mm.
    pub const PL_MM: Default = Default {
        value: 15.0,
        source: "default 15 mm: posterior leaflet height 10-14 mm commonly quoted (Prescott et al., Vessel Plus \
                 2019), taken at the long end so that the default slice closes with a 5 mm coaptation zone",
    };
    /// Depth of the papillary tips below the annular plane, mm.
    pub const PAPILLARY_DEPTH_MM: Default = Default {
        value: 26.0,
        source: "default 26 mm below the annular plane: papillary tips about 26-27 mm below the annulus \
                 in a CT-derived valve (Kaiser et al., IBAMR mitral model)",
    };
    /// Leaflet thickness, mm.
    pub const THICKNESS_MM: Default = Default {
        value: 1.0,
        source: "default 1.0 mm: the case format's default (no thickness measured); also sets the contact gap",
    };
    /// Leaflet modulus, MPa.
    pub const LEAFLET_MODULUS_MPA: Default = Default {
        value: 1.0,
        source: "default 1 MPa, a modelling choice, not a measurement: this slice model bends its leaflets with \
                 the same modulus as it stretches them (E t^3 / 12); with the format's 6 MPa a leaflet that has \
                 lost its marginal chordae keeps its closed shape by bending alone and never flails, with 1 MPa \
                 it does while the intact valve stays competent",
    };
    /// Peak transmitral pressure, mmHg.
    pub const PEAK_MMHG: Default = Default {
        value: 110.0,
        source: "default 110 mmHg: peak transmitral pressure 95-120 mmHg in models (100 in IBAMR models, \
                 Kaiser; 120 in ex vivo rigs, Woo lab)",
    };
    /// Marginal chorda cross-section, mm².
    pub const MARGINAL_MM2: Default = Default {
        value: 0.4,
        source: "0.4 mm^2: marginal chordae are 0.5-1 mm thick (the seed paper, section 1); Table 2's thinnest class",
    };
    /// Strut chorda cross-section, mm².
    pub const STRUT_MM2: Default = Default {
        value: 1.5,
        source: "1.5 mm^2: a thick secondary chorda, as in the reference valve (basal and strut chordae 2-3 mm \
                 thick, the seed paper, section 1)",
    };
    /// Basal chorda cross-section (AL, PL), mm².
    pub const BASAL_MM2: [Default; 2] = [
        Default {
            value: 1.5,
            source: "1.5 mm^2: basal chordae 2-3 mm thick (the seed paper, section 1); the reference valve's value",
        },
        Default {
            value: 1.2,
            source: "1.2 mm^2: basal chordae 2-3 mm thick (the seed paper, section 1); the reference valve's value",
        },
    ];
}

/// The chordae of one leaflet seen on echo, by kind.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct ChordaeCounts {
    /// Marginal (primary) chordae, on the coaptation zone and free edge.
    pub marginal: usize,
    /// Strut (secondary) chordae, on the body.
    pub strut: usize,
    /// Basal chordae, near the annulus (each branched when it reaches
    /// more than one node).
    pub basal: usize,
}

impl ChordaeCounts {
    /// The defaults of a side: AL 3 marginal, 1 strut, 1 basal; PL 3
    /// marginal, 0 strut, 1 basal (the reference valve; a slice of 5 mm
    /// sees a few of the about 10 chordae per papillary muscle).
    pub fn default_for(side: Side) -> Self {
        match side {
            Side::AL => Self { marginal: 3, strut: 1, basal: 1 },
            Side::PL => Self { marginal: 3, strut: 0, basal: 1 },
        }
    }
}

/// What an echo report gives. `None` fields take the defaults of
/// [`defaults`]; lengths in mm, angles in degrees to the annular plane.
#[derive(Clone, Debug, Default)]
pub struct EchoReport {
    /// Case name.
    pub name: String,
    /// Annulus antero-posterior diameter (end-systole).
    pub annulus_mm: Option<Real>,
    /// Anterior leaflet length, hinge to free edge.
    pub al_mm: Option<Real>,
    /// Posterior leaflet length, hinge to free edge.
    pub pl_mm: Option<Real>,
    /// Anterior leaflet angle to the annular plane.
    pub al_angle_deg: Option<Real>,
    /// Posterior leaflet angle to the annular plane.
    pub pl_angle_deg: Option<Real>,
    /// Tenting height: coaptation point below the annular plane.
    pub tenting_mm: Option<Real>,
    /// Papillary tips [x, y] from the annulus centre (x toward the
    /// posterior hinge, y toward the atrium, so negative below the annulus).
    pub pma_mm: Option<[Real; 2]>,
    /// See `pma_mm`.
    pub pmp_mm: Option<[Real; 2]>,
    /// Leaflet thicknesses.
    pub al_thickness_mm: Option<Real>,
    /// See `al_thickness_mm`.
    pub pl_thickness_mm: Option<Real>,
    /// Leaflet modulus, MPa.
    pub leaflet_modulus_mpa: Option<Real>,
    /// Chordae per leaflet; `None` takes [`ChordaeCounts::default_for`].
    pub chordae: [Option<ChordaeCounts>; 2],
    /// Ruptured chordae: names (`P-marg-2`) or groups (`PL:marginal`).
    pub ruptured: Vec<String>,
    /// Elongated chordae, names or groups, with the elongation in mm.
    pub elongated: Vec<(String, Real)>,
    /// Tissue state of the native chordae (Table 2 row).
    pub tissue: Option<TissueState>,
    /// Peak transmitral pressure, mmHg.
    pub peak_mmhg: Option<Real>,
    /// The command that made the report, for the file's header.
    pub command: Option<String>,
}

/// A bad or impossible echo report.
#[derive(Debug, thiserror::Error)]
pub enum EchoError {
    /// A measurement out of its plausible range.
    #[error("{field} = {value}: expected {range} ({hint})")]
    Range {
        /// The option.
        field: &'static str,
        /// Its value.
        value: Real,
        /// The accepted range, with unit.
        range: &'static str,
        /// What a value outside it usually means.
        hint: &'static str,
    },
    /// Options that contradict each other or name nothing.
    #[error("{0}")]
    Invalid(String),
    /// The leaflets cannot close the annulus.
    #[error("the valve cannot close in this slice: {0}")]
    Closure(String),
    /// The generated text did not validate (a bug of the builder).
    #[error("internal error: the generated case is invalid: {0}")]
    Generated(String),
}

/// A chorda the builder places.
#[derive(Clone, Debug, PartialEq)]
pub struct PlannedChorda {
    /// Name (`A-marg-1` at the AL free edge, …).
    pub name: String,
    /// marginal, strut or basal.
    pub kind: &'static str,
    /// Its leaflet.
    pub side: Side,
    /// Leaflet nodes it reaches (one, or several through a branch point).
    pub nodes: Vec<usize>,
    /// Cross-section and its source.
    pub cross_section: defaults::Default,
    /// Ruptured.
    pub ruptured: bool,
    /// Elongation beyond its length in the closed geometry, mm.
    pub elongated_mm: Option<Real>,
}

/// The built case.
#[derive(Clone, Debug)]
pub struct Built {
    /// The case file's text.
    pub text: String,
    /// The case as the simulator sees it (the text, parsed).
    pub case: Case,
    /// The closed slice.
    pub closure: Closure,
    /// Lines for the user (stderr): measurements that make the valve
    /// incompetent by construction, and similar.
    pub warnings: Vec<String>,
}

/// A value with where it came from, as the writer comments it.
#[derive(Clone, Debug)]
pub(crate) struct Sourced {
    pub(crate) value: Real,
    pub(crate) source: String,
}

fn pick(given: Option<Real>, flag: &str, d: defaults::Default) -> Sourced {
    match given {
        Some(v) => Sourced { value: v, source: format!("measured ({flag})") },
        None => Sourced { value: d.value, source: d.source.to_string() },
    }
}

fn range(
    field: &'static str,
    v: Option<Real>,
    lo: Real,
    hi: Real,
    range: &'static str,
    hint: &'static str,
) -> Result<(), EchoError> {
    match v {
        Some(x) if !(x.is_finite() && x >= lo && x <= hi) => Err(EchoError::Range { field, value: x, range, hint }),
        _ => Ok(()),
    }
}

/// Everything the writer needs, resolved.
pub(crate) struct Resolved {
    pub(crate) report: EchoReport,
    pub(crate) annulus: Sourced,
    pub(crate) lengths: [Sourced; 2],
    pub(crate) thickness: [Sourced; 2],
    pub(crate) modulus: Sourced,
    pub(crate) peak: Sourced,
    pub(crate) closure: Closure,
    /// Leaflet nodes, hinge first, and the number of body links.
    pub(crate) nodes: [Vec<[Real; 2]>; 2],
    pub(crate) body_links: [usize; 2],
    pub(crate) papillary: [([Real; 2], String); 2],
    pub(crate) chordae: Vec<PlannedChorda>,
    pub(crate) tissue: TissueState,
}

/// Links per leaflet (the case format's defaults).
pub const LINKS: [usize; 2] = [10, 8];

/// Coaptation zone below which the intact valve cannot reach the planner's
/// 4 mm coaptation, mm (the simulated coaptation is about the zone length).
pub const ZONE_MIN_MM: Real = 4.5;

/// Builds the case of an echo report: the closed geometry, the chordae,
/// the comments, a `[plan]`; parsed back before it is returned.
pub fn build(report: &EchoReport) -> Result<Built, EchoError> {
    let r = resolve(report)?;
    let text = write::case_text(&r);
    let case = crate::case::parse(&text, std::path::Path::new(&format!("{}.toml", report.name)))
        .map_err(|e| EchoError::Generated(e.to_string()))?;
    let mut warnings = Vec::new();
    let zone = r.closure.zone_mm[0].min(r.closure.zone_mm[1]);
    if zone < ZONE_MIN_MM {
        warnings.push(format!(
            "the measured geometry closes with a coaptation zone of only {zone:.1} mm: expect coaptation \
             below the 4 mm target even with every chorda intact (restricted leaflets)"
        ));
    }
    Ok(Built { text, case, closure: r.closure, warnings })
}

fn resolve(report: &EchoReport) -> Result<Resolved, EchoError> {
    let e = report;
    if e.name.trim().is_empty() || e.name.contains(['"', '\\', '\n']) {
        return Err(EchoError::Invalid(format!("--name {:?}: a non-empty name without quotes or backslashes", e.name)));
    }
    range("--annulus-mm", e.annulus_mm, 15.0, 60.0, "15-60 mm", "an AP diameter in cm would be about 3")?;
    range("--al-mm", e.al_mm, 8.0, 45.0, "8-45 mm", "a length in cm would be about 2")?;
    range("--pl-mm", e.pl_mm, 4.0, 35.0, "4-35 mm", "a length in cm would be about 1")?;
    range("--al-angle-deg", e.al_angle_deg, 1.0, 80.0, "1-80 degrees", "the angle to the annular plane")?;
    range("--pl-angle-deg", e.pl_angle_deg, 1.0, 80.0, "1-80 degrees", "the angle to the annular plane")?;
    range("--tenting-mm", e.tenting_mm, 0.5, 25.0, "0.5-25 mm", "the coaptation point below the annular plane")?;
    range("--al-thickness-mm", e.al_thickness_mm, 0.2, 6.0, "0.2-6 mm", "a thickness in cm would be about 0.1")?;
    range("--pl-thickness-mm", e.pl_thickness_mm, 0.2, 6.0, "0.2-6 mm", "a thickness in cm would be about 0.1")?;
    range("--leaflet-modulus-mpa", e.leaflet_modulus_mpa, 0.05, 100.0, "0.05-100 MPa", "1 MPa = 1000 kPa")?;
    range("--peak-mmhg", e.peak_mmhg, 20.0, 300.0, "20-300 mmHg", "1 kPa = 7.5 mmHg")?;
    for (flag, p) in [("--pma-mm", e.pma_mm), ("--pmp-mm", e.pmp_mm)] {
        if let Some([x, y]) = p {
            range(flag, Some(x), -40.0, 40.0, "x within +/-40 mm of the annulus centre", "x then y, in mm")?;
            range(flag, Some(y), -60.0, -5.0, "y from -60 to -5 mm (below the annulus)", "y is negative below")?;
        }
    }
    match (e.al_angle_deg, e.pl_angle_deg, e.tenting_mm) {
        (Some(_), None, _) | (None, Some(_), _) => {
            return Err(EchoError::Invalid(
                "give both leaflet angles (--al-angle-deg and --pl-angle-deg) or neither".into(),
            ));
        }
        (Some(_), Some(_), Some(_)) => {
            return Err(EchoError::Invalid(
                "give the leaflet angles or the tenting height, not both: either fixes the coaptation point".into(),
            ));
        }
        _ => {}
    }

    let annulus = pick(e.annulus_mm, "--annulus-mm", defaults::ANNULUS_MM);
    let lengths = [pick(e.al_mm, "--al-mm", defaults::AL_MM), pick(e.pl_mm, "--pl-mm", defaults::PL_MM)];
    let thickness = [
        pick(e.al_thickness_mm, "--al-thickness-mm", defaults::THICKNESS_MM),
        pick(e.pl_thickness_mm, "--pl-thickness-mm", defaults::THICKNESS_MM),
    ];
    let modulus = pick(e.leaflet_modulus_mpa, "--leaflet-modulus-mpa", defaults::LEAFLET_MODULUS_MPA);
    let peak = pick(e.peak_mmhg, "--peak-mmhg", defaults::PEAK_MMHG);
    let gap = 0.5 * (thickness[0].value + thickness[1].value);

    let closure = closure::solve(ClosureInput {
        annulus_mm: annulus.value,
        al_mm: lengths[0].value,
        pl_mm: lengths[1].value,
        gap_mm: gap,
        tenting_mm: e.tenting_mm,
        angles_deg: e.al_angle_deg.zip(e.pl_angle_deg),
    })
    .map_err(|ClosureError::TooShort { detail }| {
        EchoError::Closure(format!(
            "{detail} (check that the three come from the same long-axis view, the annulus at end-systole)"
        ))
    })?;
    let zone = closure.zone_mm[0].min(closure.zone_mm[1]);
    if closure.from == ClosureFrom::Default && zone < ZONE_MIN_MM {
        return Err(EchoError::Closure(format!(
            "AL {} mm and PL {} mm close a {} mm annulus with a coaptation zone of only {zone:.1} mm at the \
             shallowest tenting the builder chooses ({} mm), short of the {ZONE_MIN_MM} mm an intact valve needs \
             for 4 mm of coaptation; check the measurements (same view, annulus at end-systole), or give \
             --tenting-mm or the leaflet angles to build the measured valve anyway",
            lengths[0].value,
            lengths[1].value,
            annulus.value,
            closure::TENTING_MIN_MM
        )));
    }

    // Leaflet nodes: a straight body of equal links to the coaptation
    // point, then the zone of equal links straight toward the ventricle.
    let d = annulus.value;
    let knee = [closure.knee_x_al_mm, closure.knee_x_al_mm + gap];
    let hinge = [-0.5 * d, 0.5 * d];
    let mut nodes: [Vec<[Real; 2]>; 2] = [Vec::new(), Vec::new()];
    let mut body_links = [0; 2];
    for s in 0..2 {
        let n = LINKS[s];
        let (b, z) = (closure.body_mm[s], closure.zone_mm[s]);
        let nz = ((z / (b + z) * n as Real).round() as usize).clamp(2, n - 3);
        let nb = n - nz;
        body_links[s] = nb;
        for i in 0..=nb {
            let f = i as Real / nb as Real;
            // `+ 0.0` turns the hinge's -0 into 0 for the file.
            nodes[s].push([hinge[s] + (knee[s] - hinge[s]) * f, -closure.tenting_mm * f + 0.0]);
        }
        for i in 1..=nz {
            nodes[s].push([knee[s], -closure.tenting_mm - z * i as Real / nz as Real]);
        }
    }

    // Papillary tips: the reference valve's places (PMA under the anterior
    // side of the coaptation point, PMP just posterior of it), scaled by
    // the annulus, at the published depth.
    let depth = defaults::PAPILLARY_DEPTH_MM;
    let xc = closure.knee_x_al_mm + 0.5 * gap;
    let pm_default = [[xc - 0.3 * d, -depth.value], [xc + 0.12 * d, -depth.value]];
    let mut papillary: [([Real; 2], String); 2] = [([0.0; 2], String::new()), ([0.0; 2], String::new())];
    for (s, (given, flag)) in [(e.pma_mm, "--pma-mm"), (e.pmp_mm, "--pmp-mm")].into_iter().enumerate() {
        papillary[s] = match given {
            Some(p) => (p, format!("measured ({flag}, from the annulus centre)")),
            None => (
                pm_default[s],
                format!(
                    "{}; x {} the coaptation point by {:.2} x the annulus diameter, as in the reference valve",
                    depth.source,
                    if s == 0 { "anterior of" } else { "posterior of" },
                    if s == 0 { 0.3 } else { 0.12 }
                ),
            ),
        };
    }

    let chordae = place_chordae(e, &nodes, body_links)?;
    Ok(Resolved {
        report: e.clone(),
        annulus,
        lengths,
        thickness,
        modulus,
        peak,
        closure,
        nodes,
        body_links,
        papillary,
        chordae,
        tissue: e.tissue.unwrap_or_default(),
    })
}

/// Places the chordae: marginal ones on the free edge and the nodes above
/// it (edge first: `A-marg-1` at the AL free edge), struts about the middle
/// of the body, basal ones on the half of the body next to the hinge
/// (branched when they reach several nodes). Then marks the ruptured and
/// elongated ones.
fn place_chordae(
    e: &EchoReport,
    nodes: &[Vec<[Real; 2]>; 2],
    body_links: [usize; 2],
) -> Result<Vec<PlannedChorda>, EchoError> {
    let mut out = Vec::new();
    for side in Side::BOTH {
        let s = side as usize;
        let c = e.chordae[s].unwrap_or_else(|| ChordaeCounts::default_for(side));
        let n = nodes[s].len() - 1;
        let nb = body_links[s];
        let pre = if side == Side::AL { "A" } else { "P" };
        let flag = if side == Side::AL { "--al" } else { "--pl" };
        if c.marginal > n - nb + 1 {
            return Err(EchoError::Invalid(format!(
                "{flag}-marginal {}: the {} coaptation zone of this slice has {} nodes for marginal chordae",
                c.marginal,
                side.as_str(),
                n - nb + 1
            )));
        }
        if c.strut > 3 || c.basal > 2 {
            return Err(EchoError::Invalid(format!(
                "{flag}-strut {} / {flag}-basal {}: at most 3 strut and 2 basal chordae per leaflet in one slice",
                c.strut, c.basal
            )));
        }
        for k in 0..c.marginal {
            out.push(PlannedChorda {
                name: format!("{pre}-marg-{}", k + 1),
                kind: "marginal",
                side,
                nodes: vec![n - k],
                cross_section: defaults::MARGINAL_MM2,
                ruptured: false,
                elongated_mm: None,
            });
        }
        let mut used: Vec<usize> = Vec::new();
        for k in 0..c.strut {
            let f = 0.5 + 0.125 * (k as Real - 0.5 * (c.strut as Real - 1.0));
            let node = ((f * nb as Real).round() as usize).clamp(1, nb - 1);
            if used.contains(&node) {
                return Err(EchoError::Invalid(format!(
                    "{flag}-strut {}: the {} body has too few nodes for that many strut chordae",
                    c.strut,
                    side.as_str()
                )));
            }
            used.push(node);
            out.push(PlannedChorda {
                name: if c.strut == 1 { format!("{pre}-strut") } else { format!("{pre}-strut-{}", k + 1) },
                kind: "strut",
                side,
                nodes: vec![node],
                cross_section: defaults::STRUT_MM2,
                ruptured: false,
                elongated_mm: None,
            });
        }
        // Fractions of the body (from the hinge) each basal chorda reaches.
        let groups: Vec<Vec<Real>> = match (side, c.basal) {
            (_, 0) => vec![],
            (Side::AL, 1) => vec![vec![0.3, 0.4, 0.5]],
            (Side::AL, _) => vec![vec![0.2, 0.3], vec![0.4, 0.5]],
            (Side::PL, 1) => vec![vec![1.0 / 6.0, 2.0 / 6.0]],
            (Side::PL, _) => vec![vec![1.0 / 6.0], vec![2.0 / 6.0]],
        };
        for (k, g) in groups.iter().enumerate() {
            let mut ns: Vec<usize> = g.iter().map(|f| ((f * nb as Real).round() as usize).clamp(1, nb - 1)).collect();
            ns.dedup();
            out.push(PlannedChorda {
                name: if c.basal == 1 { format!("{pre}-basal") } else { format!("{pre}-basal-{}", k + 1) },
                kind: "basal",
                side,
                nodes: ns,
                cross_section: defaults::BASAL_MM2[s],
                ruptured: false,
                elongated_mm: None,
            });
        }
    }
    // Ruptured and elongated: names or SIDE:kind groups.
    let select = |sel: &str, flag: &str, out: &[PlannedChorda]| -> Result<Vec<usize>, EchoError> {
        let hit: Vec<usize> = match sel.split_once(':') {
            Some((side, kind)) => out
                .iter()
                .enumerate()
                .filter(|(_, c)| c.side.as_str() == side && (c.kind == kind || kind == "all"))
                .map(|(i, _)| i)
                .collect(),
            None => out.iter().position(|c| c.name == sel).into_iter().collect(),
        };
        if hit.is_empty() {
            let names: Vec<&str> = out.iter().map(|c| c.name.as_str()).collect();
            return Err(EchoError::Invalid(format!(
                "{flag} {sel}: no such chorda; this case has {} (or a group: AL:marginal, PL:strut, PL:basal, AL:all, ...)",
                names.join(", ")
            )));
        }
        Ok(hit)
    };
    for sel in &e.ruptured {
        for i in select(sel, "--ruptured", &out)? {
            out[i].ruptured = true;
        }
    }
    for (sel, mm) in &e.elongated {
        if !(mm.is_finite() && *mm > 0.0 && *mm <= 20.0) {
            return Err(EchoError::Invalid(format!("--elongated {sel}={mm}: expected an elongation in (0, 20] mm")));
        }
        for i in select(sel, "--elongated", &out)? {
            if out[i].ruptured {
                return Err(EchoError::Invalid(format!("--elongated {sel}: {} is also --ruptured", out[i].name)));
            }
            out[i].elongated_mm = Some(*mm);
        }
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn report() -> EchoReport {
        EchoReport { name: "t".into(), ..EchoReport::default() }
    }

    #[test]
    fn defaults_build_a_valid_case() {
        let b = build(&report()).unwrap();
        assert!(b.warnings.is_empty(), "{:?}", b.warnings);
        assert_eq!(b.case.leaflets[0].links, 10);
        assert_eq!(b.case.chordae.len(), 3 + 1 + 1 + 3 + 1);
        assert!(b.case.plan.is_some());
        // Every number line carries a comment.
        let mut in_text = false;
        for line in b.text.lines() {
            let t = line.trim_start();
            if t.starts_with("description") || (in_text && t.starts_with("\"\"\"")) {
                in_text = !in_text;
                continue;
            }
            if in_text || t.starts_with('#') || t.is_empty() || t.starts_with('[') || t.starts_with(']') {
                continue;
            }
            if t.bytes().any(|c| c.is_ascii_digit()) && !t.starts_with("name") && !t.starts_with("format") {
                assert!(t.contains('#'), "number without a comment: {line}");
            }
        }
    }

    #[test]
    fn groups_and_names_select_chordae() {
        let mut r = report();
        r.ruptured = vec!["PL:marginal".into()];
        r.elongated = vec![("A-marg-1".into(), 3.0)];
        let b = build(&r).unwrap();
        let ruptured: Vec<&str> = b.case.chordae.iter().filter(|c| !c.intact()).map(|c| c.name.as_str()).collect();
        assert_eq!(ruptured, ["P-marg-1", "P-marg-2", "P-marg-3"]);
        let a1 = b.case.chordae.iter().find(|c| c.name == "A-marg-1").unwrap();
        let geo = (b.case.point_pos(0, a1.segments[0].from) - b.case.point_pos(0, a1.segments[0].to)).norm();
        assert!((a1.segments[0].rest_mm - geo - 3.0).abs() < 2e-3, "{} vs {}", a1.segments[0].rest_mm, geo);
        r.ruptured = vec!["P-marg-9".into()];
        let err = build(&r).unwrap_err().to_string();
        assert!(err.contains("P-marg-9") && err.contains("A-marg-1"), "{err}");
    }

    #[test]
    fn unit_slips_and_contradictions_are_refused() {
        let mut r = report();
        r.annulus_mm = Some(2.8);
        assert!(build(&r).unwrap_err().to_string().contains("--annulus-mm = 2.8"));
        let mut r = report();
        r.al_angle_deg = Some(20.0);
        assert!(build(&r).unwrap_err().to_string().contains("both leaflet angles"));
        let mut r = report();
        r.annulus_mm = Some(36.0);
        r.al_mm = Some(18.0);
        r.pl_mm = Some(10.0);
        assert!(build(&r).unwrap_err().to_string().contains("cannot close"));
    }
}
