//! The cases of the rod study (docs/iga.md, "The leaflets against a
//! continuum reference"): contact-free valves with chordae at the free
//! edges and at interior stations, as case files, for the continuum
//! reference ([`super::leaflet`]) and chordplan's leaflets to solve.

use super::leaflet::{RestCurve, stations_equal_arc};
use crate::Real;
use crate::Vec2;
use crate::case::{Case, Leaflet, Side};

/// A papillary tip of a study case.
#[derive(Clone, Copy, Debug, PartialEq)]
struct Tip {
    name: &'static str,
    pos: Vec2,
}

/// A chorda of a study case: from a tip to a station, taut at rest (its
/// rest length is the distance in the reference geometry).
#[derive(Clone, Copy, Debug, PartialEq)]
struct StudyChorda {
    name: &'static str,
    kind: &'static str,
    tip: &'static str,
    side: Side,
    station: usize,
    cross_section_mm2: Real,
}

/// The cases of the rod study (docs/iga.md, "The leaflets against a continuum reference"): two leaflets far apart
/// (no contact), four points each (the fitted curve is one cubic piece, so
/// the rest curvature is smooth), 5 links each, single-segment chordae
/// taut at rest with explicit `rest_mm`, 110 mmHg.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum StudyCase {
    /// Chordae only at the free edges.
    FreeEdge,
    /// The free-edge chordae and one chorda at the interior station `AL:3`
    /// pulling obliquely (about 45° to the leaflet).
    InteriorOblique,
    /// The free-edge chordae and two oblique chordae at interior stations
    /// of each leaflet.
    SeveralInterior,
    /// A strongly curved anterior leaflet (its tangent turns by about 60°)
    /// whose interior station `AL:2` is pulled along the leaflet's normal
    /// at equilibrium (to 1e-7 rad), with the free-edge chordae.
    NormalOnCurved,
}

impl StudyCase {
    /// The four cases.
    pub const ALL: [StudyCase; 4] =
        [StudyCase::FreeEdge, StudyCase::InteriorOblique, StudyCase::SeveralInterior, StudyCase::NormalOnCurved];

    /// A short name (the case's `name` is `rod-study-` and this).
    pub fn name(&self) -> &'static str {
        match self {
            StudyCase::FreeEdge => "free-edge",
            StudyCase::InteriorOblique => "interior-oblique",
            StudyCase::SeveralInterior => "several-interior",
            StudyCase::NormalOnCurved => "normal-on-curved",
        }
    }

    /// One line on what the case is.
    pub fn description(&self) -> &'static str {
        match self {
            StudyCase::FreeEdge => "chordae only at the free edges (AL:5, PL:5)",
            StudyCase::InteriorOblique => "free edges + one oblique chorda at AL:3",
            StudyCase::SeveralInterior => "free edges + oblique chordae at AL:2, AL:4, PL:2, PL:3",
            StudyCase::NormalOnCurved => "curved AL, free edges + a chorda at AL:2 normal to AL at equilibrium",
        }
    }

    fn points(&self, side: Side) -> [Vec2; 4] {
        let v = Vec2::new;
        match (self, side) {
            (StudyCase::NormalOnCurved, Side::AL) => [v(-18.0, 0.0), v(-16.5, -4.5), v(-13.0, -7.5), v(-8.5, -8.5)],
            (_, Side::AL) => [v(-18.0, 0.0), v(-15.0, -2.6), v(-11.5, -4.6), v(-7.5, -5.8)],
            (_, Side::PL) => [v(18.0, 0.0), v(15.5, -2.4), v(12.5, -3.9), v(9.5, -4.6)],
        }
    }

    fn tips(&self) -> Vec<Tip> {
        let v = Vec2::new;
        let mut t = vec![Tip { name: "PMA", pos: v(-15.0, -24.0) }, Tip { name: "PMP", pos: v(14.0, -24.0) }];
        match self {
            StudyCase::FreeEdge => {}
            StudyCase::InteriorOblique => t.push(Tip { name: "PXA", pos: v(0.0, -26.0) }),
            StudyCase::SeveralInterior => {
                t.push(Tip { name: "PXA", pos: v(0.0, -26.0) });
                t.push(Tip { name: "PXP", pos: v(2.0, -24.0) });
            }
            StudyCase::NormalOnCurved => {
                // 20 mm from AL:2 along the inward (ventricular) normal of
                // the leaflet *at equilibrium*: found by iterating the
                // tip onto the current normal of the reference's solution
                // (rest length the distance to the rest station), to
                // 1e-15 in the cosine, and rounded to 1e-6 mm.
                t.push(Tip { name: "PXA", pos: v(-27.785837, -20.786185) });
            }
        }
        t
    }

    fn chordae(&self) -> Vec<StudyChorda> {
        let c = |name, kind, tip, side, station| StudyChorda { name, kind, tip, side, station, cross_section_mm2: 0.4 };
        let mut v = vec![c("A-edge", "marginal", "PMA", Side::AL, 5), c("P-edge", "marginal", "PMP", Side::PL, 5)];
        match self {
            StudyCase::FreeEdge => {}
            StudyCase::InteriorOblique => v.push(c("A-3", "basal", "PXA", Side::AL, 3)),
            StudyCase::SeveralInterior => {
                v.push(c("A-2", "basal", "PXA", Side::AL, 2));
                v.push(c("A-4", "basal", "PXA", Side::AL, 4));
                v.push(c("P-2", "basal", "PXP", Side::PL, 2));
                v.push(c("P-3", "basal", "PXP", Side::PL, 3));
            }
            StudyCase::NormalOnCurved => v.push(c("A-2", "basal", "PXA", Side::AL, 2)),
        }
        v
    }

    /// The leaflet of `side` as a [`Leaflet`] (5 links, t = 1 mm, E = 6
    /// MPa; nodes equally spaced in arc length on the fitted curve).
    fn leaflet(&self, side: Side) -> Leaflet {
        let points_mm = self.points(side).to_vec();
        let stations = crate::geometry::leaflet::station_fractions(&points_mm, 5);
        let nodes = crate::geometry::leaflet::points_at_fractions(&points_mm, &stations);
        Leaflet { side, points_mm, links: 5, thickness_mm: 1.0, modulus_mpa: 6.0, nodes, stations }
    }

    /// The case as TOML: with `mesh = Some((degree, elements))`
    /// isogeometric leaflets of that degree and that many elements on each
    /// leaflet, with `None` the link chain. Every chorda's `rest_mm` is its
    /// length in the reference geometry with the stations of
    /// [`stations_equal_arc`] (so it is taut at rest), written to 1e-12 mm.
    pub fn toml(&self, mesh: Option<(usize, usize)>) -> String {
        let pt = |p: Vec2| format!("[{:.6}, {:.6}]", p.x, p.y);
        let mut s = format!(
            "format = 1\nname = \"rod-study-{}\"\ndescription = \"The rod study (docs/iga.md): {}.\"\n\n[slice]\nwidth_mm = 5.0\n\n",
            self.name(),
            self.description()
        );
        if let Some((p, e)) = mesh {
            s += &format!("[leaflet]\nmodel = \"iga\"\ndegree = {p}\nelements = {e}\n\n");
        }
        let tips = self.tips();
        let mut station_pos = [Vec::new(), Vec::new()];
        for side in Side::BOTH {
            let l = self.leaflet(side);
            let pts: Vec<String> = l.points_mm.iter().map(|p| pt(*p)).collect();
            s += &format!(
                "[leaflet.{}]\npoints_mm = [{}]\nlinks = {}\nthickness_mm = {}\nmodulus_mpa = {}\n\n",
                side.as_str(),
                pts.join(", "),
                l.links,
                l.thickness_mm,
                l.modulus_mpa
            );
            let curve = RestCurve::fitted(&l.points_mm);
            station_pos[side as usize] =
                stations_equal_arc(&l, &curve).iter().map(|&a| curve.point_at_arc(a)).collect::<Vec<_>>();
        }
        s += "[papillary]\n";
        for t in &tips {
            s += &format!("{} = {}\n", t.name, pt(t.pos));
        }
        for c in self.chordae() {
            let tip = tips.iter().find(|t| t.name == c.tip).expect("study tip").pos;
            let rest = (tip - station_pos[c.side as usize][c.station]).norm();
            s += &format!(
                "\n[[chorda]]\nname = \"{}\"\nkind = \"{}\"\nsegments = [[\"{}\", \"{}:{}\"]]\ncross_section_mm2 = {}\nrest_mm = [{:.12}]\n",
                c.name,
                c.kind,
                c.tip,
                c.side.as_str(),
                c.station,
                c.cross_section_mm2,
                rest
            );
        }
        s += "\n[pressure]\npeak_mmhg = 110.0\n";
        s
    }

    /// The case of [`StudyCase::toml`], parsed.
    pub fn case(&self, mesh: Option<(usize, usize)>) -> Result<Case, String> {
        crate::case::parse(&self.toml(mesh), std::path::Path::new(&format!("rod-study-{}.toml", self.name())))
            .map_err(|e| e.to_string())
    }
}
