//! The five-element viscoelastic law (paper Fig. 11a, model.md "Rheology"):
//! a spring E_p in parallel with two Maxwell arms (E_i in series with
//! eta_i), F = F_p(e) + F_1 + F_2, dF_i/dt + F_i/tau_i = E_i de/dt,
//! tau_i = eta_i / E_i, e = max(0, l - l0).
//!
//! Each arm is integrated exactly over a step in which the elongation
//! changes linearly from e0 to e1 (rate r = (e1 - e0)/h):
//!
//!   F_i(t + h) = F_i(t) exp(-h/tau_i) + eta_i r (1 - exp(-h/tau_i)),
//!
//! stable for any h. With Table 1's strain-dependent parameters, E_i and
//! eta_i are taken at the mid-step elongation (e0 + e1)/2, which keeps the
//! update second order in h.

use super::table1::{self, FiveParams};
use crate::Real;

/// Arm state of one segment, carried from step to step.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct ArmState {
    /// Elongation at the start of the step, mm.
    pub e0: Real,
    /// Force of the first Maxwell arm, N.
    pub f1: Real,
    /// Force of the second Maxwell arm, N.
    pub f2: Real,
}

/// The result of one step of the law at end elongation e1.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct StepForce {
    /// Total force at the end of the step (never negative), N.
    pub force: Real,
    /// d force / d e1, N/mm.
    pub tangent: Real,
    /// Arm forces at the end of the step, N.
    pub f1: Real,
    /// Arm forces at the end of the step, N.
    pub f2: Real,
    /// Energy dissipated in the two dashpots over the step (trapezoid of
    /// F_i² / eta_i), N·mm = mJ.
    pub dissipated: Real,
}

/// Parameters as functions of elongation: constant or Table 1.
#[derive(Clone, Copy, Debug)]
pub enum Params {
    /// Constant parameters.
    Constant(FiveParams),
    /// Table 1 means, linear between rows, clamped.
    Table1,
}

impl Params {
    /// (E_1, eta_1, E_2, eta_2) at elongation e and their slopes d/de.
    fn arms(&self, e: Real) -> ([Real; 4], [Real; 4]) {
        match self {
            Params::Constant(p) => ([p.e1, p.eta1, p.e2, p.eta2], [0.0; 4]),
            Params::Table1 => {
                let p = table1::params_at(e);
                let s = |col: &[Real; 6]| slope(col, e);
                ([p.e1, p.eta1, p.e2, p.eta2], [s(&table1::E1), s(&table1::ETA1), s(&table1::E2), s(&table1::ETA2)])
            }
        }
    }

    /// The parallel spring force F_p(e) and its tangent.
    fn parallel(&self, e: Real) -> (Real, Real) {
        match self {
            Params::Constant(p) => (p.ep * e, p.ep),
            Params::Table1 => table1::integrate(&table1::EP, e),
        }
    }
}

/// Slope of a Table 1 column at e (zero outside the table).
fn slope(col: &[Real; 6], e: Real) -> Real {
    if e <= table1::DL_MM[0] || e >= table1::DL_MM[5] {
        return 0.0;
    }
    let i = ((e - 1.0).floor() as usize).min(4);
    col[i + 1] - col[i]
}

/// One arm over a step: returns (F_end, dF/de1).
fn arm(f0: Real, e_mod: Real, eta: Real, de_mod: Real, deta: Real, r: Real, h: Real) -> (Real, Real) {
    if e_mod <= 0.0 || eta <= 0.0 {
        return (0.0, 0.0);
    }
    let lam = h * e_mod / eta;
    let g = (-lam).exp();
    let one_g = -(-lam).exp_m1();
    let f = f0 * g + eta * r * one_g;
    // d/de1 with r' = 1/h and E, eta taken at the mid-step elongation.
    let dlam = h * (0.5 * de_mod * eta - e_mod * 0.5 * deta) / (eta * eta);
    let df = -f0 * g * dlam + 0.5 * deta * r * one_g + eta * one_g / h + eta * r * g * dlam;
    (f, df)
}

/// One step of the law: the segment is at elongation `e_raw = l - l0` at
/// the end of a step of `h` seconds that started in `state`; it carries
/// max(0, F_p(e) + F_1 + F_2) with e = max(0, e_raw).
pub fn step(params: &Params, state: &ArmState, e_raw: Real, h: Real) -> StepForce {
    let e1 = e_raw.max(0.0);
    let r = (e1 - state.e0) / h;
    let em = 0.5 * (state.e0 + e1);
    let (v, d) = params.arms(em);
    let (f1, df1) = arm(state.f1, v[0], v[1], d[0], d[1], r, h);
    let (f2, df2) = arm(state.f2, v[2], v[3], d[2], d[3], r, h);
    let (fp, kp) = params.parallel(e1);
    let dissipated = 0.5
        * h
        * ((state.f1 * state.f1 + f1 * f1) / v[1].max(1e-300) + (state.f2 * state.f2 + f2 * f2) / v[3].max(1e-300));
    // F = max(0, F_p(e) + F_1 + F_2) with e = max(0, l - l0), as model.md
    // writes the law: while slack (e = 0) the arms relax, and the force is
    // what is left of them, never negative. At exactly zero force the taut
    // tangent is kept (as the static law does at e = 0), so that Newton can
    // leave the kink; while slack the force does not depend on l.
    let total = fp + f1 + f2;
    let (force, tangent) = if total < 0.0 {
        (0.0, 0.0)
    } else if e_raw < 0.0 {
        (total, 0.0)
    } else {
        (total, kp + df1 + df2)
    };
    StepForce { force, tangent, f1, f2, dissipated }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn constant() -> Params {
        Params::Constant(FiveParams { ep: 0.92, e1: 0.31, e2: 0.28, eta1: 32.2, eta2: 1.84 })
    }

    /// Relaxation: a step elongation e held constant gives
    /// F(t) = E_p e + sum E_i e exp(-t / tau_i) (closed form).
    #[test]
    fn relaxation_matches_closed_form() {
        let p = constant();
        let e = 1.0;
        let h0 = 1e-6;
        // Ramp to e in one tiny step: arms start at ~E_i e.
        let mut s = ArmState::default();
        let f = step(&p, &s, e, h0);
        s = ArmState { e0: e, f1: f.f1, f2: f.f2 };
        let mut t = 0.0;
        let h = 0.01;
        for _ in 0..500 {
            let f = step(&p, &s, e, h);
            s = ArmState { e0: e, f1: f.f1, f2: f.f2 };
            t += h;
            let exact = 0.92 * e + 0.31 * e * (-t / (32.2 / 0.31)).exp() + 0.28 * e * (-t / (1.84 / 0.28)).exp();
            // The ramp of 1e-6 s shifts the start by h0/2.
            assert!((f.force - exact).abs() < 1e-6, "t {t}: {} vs {exact}", f.force);
        }
    }

    /// Creep under a constant force F0 against the closed form: the creep
    /// compliance J(t) = 1/E_p + A1 exp(-p1 t) + A2 exp(-p2 t), from
    /// J(s) = (s + a1)(s + a2) / (s N(s)), N(s) = E (s + a1)(s + a2) ...
    /// with a_i = 1/tau_i (Laplace inversion of the relaxation modulus
    /// G(t) = E_p + E_1 exp(-a1 t) + E_2 exp(-a2 t)).
    #[test]
    fn creep_matches_closed_form() {
        let (ep, e1, e2, eta1, eta2) = (0.92, 0.31, 0.28, 32.2, 1.84);
        let p = Params::Constant(FiveParams { ep, e1, e2, eta1, eta2 });
        let (a1, a2) = (e1 / eta1, e2 / eta2);
        // N(s) = (ep + e1 + e2) s² + (ep (a1 + a2) + e1 a2 + e2 a1) s + ep a1 a2.
        let (qa, qb, qc) = (ep + e1 + e2, ep * (a1 + a2) + e1 * a2 + e2 * a1, ep * a1 * a2);
        let disc = (qb * qb - 4.0 * qa * qc).sqrt();
        let roots = [(-qb + disc) / (2.0 * qa), (-qb - disc) / (2.0 * qa)];
        let residue = |s: f64| (s + a1) * (s + a2) / (s * (2.0 * qa * s + qb));
        let j = |t: f64| 1.0 / ep + roots.iter().map(|&r| residue(r) * (r * t).exp()).sum::<f64>();
        assert!((j(0.0) - 1.0 / (ep + e1 + e2)).abs() < 1e-12, "J(0) is the instantaneous compliance");
        let f0 = 0.8;
        let mut s = ArmState::default();
        let h = 0.01;
        let mut e: f64 = 0.0;
        let mut t = 0.0;
        for n in 0..6000 {
            // The force is applied at t = 0: the first step is the jump.
            let hh = if n == 0 { 1e-9 } else { h };
            for _ in 0..50 {
                let f = step(&p, &s, e, hh);
                let de = (f0 - f.force) / f.tangent;
                e += de;
                if de.abs() < 1e-15 {
                    break;
                }
            }
            let f = step(&p, &s, e, hh);
            s = ArmState { e0: e, f1: f.f1, f2: f.f2 };
            t += hh;
            let exact = f0 * j(t);
            assert!((e - exact).abs() < 2e-5 * exact, "t {t}: {e} vs {exact}");
        }
    }

    #[test]
    fn tangent_matches_finite_difference() {
        for params in [constant(), Params::Table1] {
            let s = ArmState { e0: 1.65, f1: 0.4, f2: 0.2 };
            for &e in &[0.3, 1.2, 1.9, 2.6, 4.5, 7.0] {
                let h = 1e-7;
                let fd = (step(&params, &s, e + h, 0.001).force - step(&params, &s, e - h, 0.001).force) / (2.0 * h);
                let an = step(&params, &s, e, 0.001).tangent;
                assert!((fd - an).abs() < 1e-5 * an.abs().max(1.0), "e {e}: fd {fd} an {an}");
            }
        }
    }

    #[test]
    fn never_negative_and_slack_relaxes() {
        let p = Params::Table1;
        let s = ArmState { e0: 2.0, f1: 0.8, f2: 0.5 };
        // Fast shortening: arms go negative, the total is clamped at zero.
        let f = step(&p, &s, 0.1, 0.001);
        assert!(f.force >= 0.0);
        // Slack: the arms relax toward zero and the force is what is left
        // of them; the length no longer matters.
        let f = step(&p, &ArmState { e0: 0.0, f1: 0.8, f2: 0.5 }, -0.5, 0.1);
        assert!((f.force - (f.f1 + f.f2)).abs() < 1e-15 && f.tangent == 0.0);
        assert!(f.f1 < 0.8 && f.f2 < 0.5 && f.f1 > 0.0);
        assert!(f.dissipated > 0.0);
    }
}
