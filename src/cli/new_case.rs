//! `chordplan new`: the options of an echo report, parsed into
//! [`chordplan::echo::EchoReport`], and [`run_new`], which has the library
//! build the case and writes it.

use super::output::{Fail, Out, check_outputs, note, quiet, write_file};
use anyhow::Result;
use chordplan::Real;
use chordplan::echo::{ChordaeCounts, EchoReport};
use chordplan::mechanics::Mode;
use chordplan::mechanics::simulate;
use chordplan::tissue::TissueState;
use clap::{Args, ValueEnum};
use std::path::{Path, PathBuf};
use std::process::ExitCode;

/// The measurements of an echo report (mm, degrees, mmHg). Anything not
/// given takes a published default, named in the case file's comments.
#[derive(Args, Debug)]
pub struct NewArgs {
    /// Write the case to FILE (default: stdout).
    #[arg(long, short = 'o', value_name = "FILE")]
    pub out: Option<PathBuf>,
    /// Case name.
    #[arg(long, default_value = "patient")]
    pub name: String,
    /// Annulus antero-posterior diameter at end-systole, mm.
    #[arg(long, value_name = "MM")]
    pub annulus_mm: Option<Real>,
    /// Anterior leaflet length, hinge to free edge, mm.
    #[arg(long, value_name = "MM")]
    pub al_mm: Option<Real>,
    /// Posterior leaflet length, hinge to free edge, mm.
    #[arg(long, value_name = "MM")]
    pub pl_mm: Option<Real>,
    /// Anterior leaflet angle to the annular plane, degrees (with --pl-angle-deg).
    #[arg(long, value_name = "DEG")]
    pub al_angle_deg: Option<Real>,
    /// Posterior leaflet angle to the annular plane, degrees (with --al-angle-deg).
    #[arg(long, value_name = "DEG")]
    pub pl_angle_deg: Option<Real>,
    /// Tenting height: depth of the coaptation point below the annular plane, mm.
    #[arg(long, value_name = "MM", conflicts_with_all = ["al_angle_deg", "pl_angle_deg"])]
    pub tenting_mm: Option<Real>,
    /// Anterior papillary tip X,Y from the annulus centre, mm (x toward the
    /// posterior hinge, y negative below the annulus), e.g. --pma-mm=-4,-26.
    #[arg(long, value_name = "X,Y", allow_hyphen_values = true, value_parser = parse_xy)]
    pub pma_mm: Option<[Real; 2]>,
    /// Posterior papillary tip X,Y from the annulus centre, mm.
    #[arg(long, value_name = "X,Y", allow_hyphen_values = true, value_parser = parse_xy)]
    pub pmp_mm: Option<[Real; 2]>,
    /// Anterior leaflet thickness, mm.
    #[arg(long, value_name = "MM")]
    pub al_thickness_mm: Option<Real>,
    /// Posterior leaflet thickness, mm.
    #[arg(long, value_name = "MM")]
    pub pl_thickness_mm: Option<Real>,
    /// Leaflet modulus, MPa (default 1: see the case file's comment).
    #[arg(long, value_name = "MPA")]
    pub leaflet_modulus_mpa: Option<Real>,
    /// Marginal chordae on the anterior leaflet in this slice.
    #[arg(long, value_name = "N", default_value_t = 3)]
    pub al_marginal: usize,
    /// Strut chordae on the anterior leaflet.
    #[arg(long, value_name = "N", default_value_t = 1)]
    pub al_strut: usize,
    /// Basal chordae on the anterior leaflet.
    #[arg(long, value_name = "N", default_value_t = 1)]
    pub al_basal: usize,
    /// Marginal chordae on the posterior leaflet.
    #[arg(long, value_name = "N", default_value_t = 3)]
    pub pl_marginal: usize,
    /// Strut chordae on the posterior leaflet.
    #[arg(long, value_name = "N", default_value_t = 0)]
    pub pl_strut: usize,
    /// Basal chordae on the posterior leaflet.
    #[arg(long, value_name = "N", default_value_t = 1)]
    pub pl_basal: usize,
    /// Ruptured chordae, by name (A-marg-1 is at the AL free edge) or group
    /// (PL:marginal, AL:strut, PL:all, ...); comma-separated or repeated.
    #[arg(long, value_name = "NAMES", value_delimiter = ',')]
    pub ruptured: Vec<String>,
    /// Elongated chordae, NAME=MM (name or group), e.g. PL:marginal=4;
    /// comma-separated or repeated.
    #[arg(long, value_name = "NAME=MM", value_delimiter = ',', value_parser = parse_elongation)]
    pub elongated: Vec<(String, Real)>,
    /// Tissue state of the native chordae (the row of Table 2).
    #[arg(long, value_enum, default_value_t = TissueArg::Healthy)]
    pub tissue: TissueArg,
    /// Peak transmitral pressure, mmHg.
    #[arg(long, value_name = "MMHG")]
    pub peak_mmhg: Option<Real>,
}

/// Tissue state.
#[derive(Clone, Copy, Debug, ValueEnum)]
pub enum TissueArg {
    /// Healthy chordae.
    Healthy,
    /// Degenerative or inflammatory disease.
    Disease,
}

fn parse_xy(s: &str) -> Result<[Real; 2], String> {
    let (x, y) = s.split_once(',').ok_or_else(|| format!("`{s}`: expected X,Y in mm, e.g. -4,-26"))?;
    let p = |v: &str| v.trim().parse::<Real>().map_err(|_| format!("`{v}` is not a number (mm)"));
    Ok([p(x)?, p(y)?])
}

fn parse_elongation(s: &str) -> Result<(String, Real), String> {
    let (n, mm) = s.split_once('=').ok_or_else(|| format!("`{s}`: expected NAME=MM, e.g. PL:marginal=4"))?;
    let v = mm.trim().trim_end_matches("mm").parse::<Real>().map_err(|_| format!("`{mm}` is not a length in mm"))?;
    Ok((n.trim().to_string(), v))
}

impl NewArgs {
    /// The echo report these options describe.
    pub fn report(&self) -> EchoReport {
        let args: Vec<String> = std::env::args().collect();
        EchoReport {
            name: self.name.clone(),
            annulus_mm: self.annulus_mm,
            al_mm: self.al_mm,
            pl_mm: self.pl_mm,
            al_angle_deg: self.al_angle_deg,
            pl_angle_deg: self.pl_angle_deg,
            tenting_mm: self.tenting_mm,
            pma_mm: self.pma_mm,
            pmp_mm: self.pmp_mm,
            al_thickness_mm: self.al_thickness_mm,
            pl_thickness_mm: self.pl_thickness_mm,
            leaflet_modulus_mpa: self.leaflet_modulus_mpa,
            chordae: [
                Some(ChordaeCounts { marginal: self.al_marginal, strut: self.al_strut, basal: self.al_basal }),
                Some(ChordaeCounts { marginal: self.pl_marginal, strut: self.pl_strut, basal: self.pl_basal }),
            ],
            ruptured: self.ruptured.clone(),
            elongated: self.elongated.clone(),
            tissue: Some(match self.tissue {
                TissueArg::Healthy => TissueState::Healthy,
                TissueArg::Disease => TissueState::Disease,
            }),
            peak_mmhg: self.peak_mmhg,
            command: Some(
                std::iter::once("chordplan".to_string()).chain(args.into_iter().skip(1)).collect::<Vec<_>>().join(" "),
            ),
        }
    }
}

/// `chordplan new`: builds the case, warns when the intact valve would not
/// close, and writes the case file (or stdout).
pub fn run_new(args: &NewArgs) -> Result<ExitCode> {
    let report = args.report();
    let built = chordplan::echo::build(&report).map_err(|e| Fail::Usage(format!("chordplan new: {e}")))?;
    for w in &built.warnings {
        if !quiet() {
            note(&format!("warning: {w}"));
        }
    }
    // The same valve with every chorda intact must close: say so when the
    // measurements give a slice that does not.
    let intact = chordplan::echo::EchoReport { ruptured: Vec::new(), elongated: Vec::new(), ..report };
    if let Ok(b) = chordplan::echo::build(&intact) {
        let o = simulate::static_solve(&b.case, Mode::Mechanical);
        match o.summary {
            Some(m) if m.coaptation_mm >= 4.0 && m.prolapse_mm < 2.0 => {}
            Some(m) => note(&format!(
                "warning: with every chorda intact this slice simulates to coaptation {:.2} mm and prolapse {:.2} mm: \
                 not competent (coaptation >= 4 mm, prolapse < 2 mm); check the measurements",
                m.coaptation_mm, m.prolapse_mm
            )),
            None => note(&format!(
                "warning: with every chorda intact this slice does not solve ({}): check the measurements",
                o.report.status.detail()
            )),
        }
    }
    match args.out.as_deref().filter(|p| p.as_os_str() != "-") {
        Some(p) => {
            check_outputs(&[Some(Out::File("--out", p))], &[])?;
            write_file(p, built.text.as_bytes())?;
            let c = &built.closure;
            note(&format!(
                "wrote {}: tenting {:.2} mm, coaptation zones {:.2} mm (AL) and {:.2} mm (PL); next: chordplan check {0}",
                p.display(),
                c.tenting_mm,
                c.zone_mm[0],
                c.zone_mm[1]
            ));
        }
        None => write_file(Path::new("-"), built.text.as_bytes())?,
    }
    Ok(ExitCode::SUCCESS)
}
