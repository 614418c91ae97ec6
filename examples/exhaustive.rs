//! The long exhaustive run behind the `[expected]` tables of problems/:
//! every layout of the case's `[plan]`, every neochord length on a grid
//! (default 0.5 mm over `plan.length_mm`), then a 0.05 mm grid of +/-0.5 mm
//! around the best point; the same evaluator as `compare`, canonical (every
//! length solved on the path from rest, as reported). Prints the best
//! feasible peak force and its layout.
//!
//!     cargo run --release --example exhaustive -- problems/regurgitation-pl.toml [STEP_MM]

use chordplan::case;
use chordplan::planner::evaluate::{self, Evaluator};
use chordplan::planner::layout;
use rayon::prelude::*;
use std::path::Path;

fn grid(lo: f64, hi: f64, h: f64) -> Vec<f64> {
    let n = ((hi - lo) / h).round() as usize;
    (0..=n).map(|i| (lo + h * i as f64).min(hi)).collect()
}

/// The best feasible peak over the product grid `axes` (lengths per
/// neochord), walked as an odometer so that warm starts stay close.
fn search(ev: &mut Evaluator, axes: &[Vec<f64>], tol: f64, evals: &mut usize) -> Option<(f64, Vec<f64>)> {
    let k = axes.len();
    let mut idx = vec![0usize; k];
    let mut best: Option<(f64, Vec<f64>)> = None;
    loop {
        let l: Vec<f64> = idx.iter().enumerate().map(|(j, &i)| axes[j][i]).collect();
        let m = ev.eval_robust(&l, tol);
        *evals += 1;
        if m.feasible && best.as_ref().is_none_or(|b| m.summary.peak_force_n < b.0) {
            best = Some((m.summary.peak_force_n, l));
        }
        let mut j = 0;
        loop {
            if j == k {
                return best;
            }
            idx[j] += 1;
            if idx[j] < axes[j].len() {
                break;
            }
            idx[j] = 0;
            j += 1;
        }
    }
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let path = args.get(1).expect("usage: exhaustive CASE [STEP_MM]");
    let step: f64 = args.get(2).map(|s| s.parse().expect("step in mm")).unwrap_or(0.5);
    let c = case::load(Path::new(path)).unwrap_or_else(|e| panic!("{e}"));
    let plan = evaluate::plan_of(&c);
    let base = evaluate::base(&c);
    // Every evaluation is the reported one (canonical: the path from rest,
    // resumed from the base valve's), as `compare` computes it.
    let path = evaluate::base_path(&base);
    let (lo, hi) = plan.length_mm;
    let tol = plan.length_tolerance_mm;
    let layouts: Vec<layout::Layout> = layout::enumerate(&c).into_iter().flatten().collect();
    let t0 = std::time::Instant::now();
    // 1. Every layout on the coarse grid.
    type Best = Option<(f64, Vec<f64>)>;
    let coarse: Vec<(usize, Best, usize)> = layouts
        .par_iter()
        .enumerate()
        .map(|(i, lay)| {
            let mut ev = Evaluator::new(&c, &base, lay);
            ev.set_base_path(path.clone());
            ev.canonical = true;
            let axes = vec![grid(lo, hi, step); lay.neos.len()];
            let mut n = 0;
            let b = search(&mut ev, &axes, tol, &mut n);
            (i, b, n)
        })
        .collect();
    let mut evals: usize = coarse.iter().map(|c| c.2).sum();
    let best0 = coarse.iter().filter_map(|c| c.1.as_ref().map(|b| b.0)).fold(f64::INFINITY, f64::min);
    assert!(best0.is_finite(), "no feasible layout on the grid");
    // 2. Every layout within 10 % of the best: 0.02 mm grid over +/- one
    //    coarse step, then 0.002 mm over +/- 0.02 mm.
    let refined: Vec<(f64, usize, Vec<f64>, usize)> = coarse
        .par_iter()
        .filter_map(|(i, b, _)| b.as_ref().filter(|b| b.0 <= 1.1 * best0).map(|b| (*i, b.clone())))
        .map(|(i, (f0, l0))| {
            let mut ev = Evaluator::new(&c, &base, &layouts[i]);
            ev.set_base_path(path.clone());
            ev.canonical = true;
            let mut n = 0;
            let mut best = (f0, l0);
            for (w, h) in [(step, 0.02), (0.02, 0.002)] {
                let axes: Vec<Vec<f64>> = best.1.iter().map(|&v| grid((v - w).max(lo), (v + w).min(hi), h)).collect();
                if let Some(b) = search(&mut ev, &axes, tol, &mut n)
                    && b.0 < best.0
                {
                    best = b;
                }
            }
            (best.0, i, best.1, n)
        })
        .collect();
    evals += refined.iter().map(|r| r.3).sum::<usize>();
    let (f, i, l, _) = refined.into_iter().min_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1))).unwrap();
    let mut lay = layouts[i].clone();
    for (n, v) in lay.neos.iter_mut().zip(&l) {
        n.length_mm = *v;
    }
    println!(
        "{}: best feasible peak {:.6} N with {} ({} layouts, {} evaluations, {:.1} s)",
        c.name,
        f,
        lay.describe(&c),
        layouts.len(),
        evals,
        t0.elapsed().as_secs_f64()
    );
}
