//! Clamped (open) knot vectors: the partition of one parametric direction
//! into knot spans (thesis section 5: "a knot vector is called open when its
//! initial and final elements have multiplicity equal to one greater than the
//! order of the basis function"), span search (The NURBS Book A2.1), the
//! elements (non-empty spans) and Greville abscissae.

use super::{IgaError, MAX_DEGREE};
use crate::Real;

/// A clamped, non-decreasing knot vector ξ_1 ≤ … ≤ ξ_{n+p+1} of degree p
/// (eq. 1-2's ξ_i), with the first and last knot repeated p + 1 times and
/// no interior knot repeated more than p times (so the basis is at least C⁰).
#[derive(Clone, Debug, PartialEq)]
pub struct KnotVector {
    degree: usize,
    knots: Vec<Real>,
}

impl KnotVector {
    /// Checks and wraps `knots` of degree `degree`.
    pub fn new(degree: usize, knots: Vec<Real>) -> Result<Self, IgaError> {
        if degree == 0 || degree > MAX_DEGREE {
            return Err(IgaError::Degree { degree, max: MAX_DEGREE });
        }
        let p = degree;
        if knots.len() < 2 * (p + 1) {
            return Err(IgaError::Knots(format!(
                "{} knots for degree {p}; a clamped vector needs at least {}",
                knots.len(),
                2 * (p + 1)
            )));
        }
        if let Some(k) = knots.iter().position(|k| !k.is_finite()) {
            return Err(IgaError::Knots(format!("knot {k} is not finite")));
        }
        if let Some(k) = knots.windows(2).position(|w| w[1] < w[0]) {
            return Err(IgaError::Knots(format!("knots {k} and {} decrease", k + 1)));
        }
        let m = knots.len();
        if knots[..=p].iter().any(|&k| k != knots[0]) || knots[m - p - 1..].iter().any(|&k| k != knots[m - 1]) {
            return Err(IgaError::Knots(format!("not clamped: the first and last knot must repeat {} times", p + 1)));
        }
        if knots[0] == knots[m - 1] {
            return Err(IgaError::Knots("the domain is empty".into()));
        }
        let kv = Self { degree, knots };
        for (u, mult) in kv.breaks_with_multiplicity().iter().skip(1) {
            if *u < kv.knots[m - 1] && *mult > p {
                return Err(IgaError::Knots(format!(
                    "interior knot {u} repeats {mult} times, more than the degree {p}"
                )));
            }
        }
        Ok(kv)
    }

    /// `elements` equal spans on [0, 1], maximal continuity C^{p-1}.
    pub fn uniform(degree: usize, elements: usize) -> Result<Self, IgaError> {
        let e = elements.max(1);
        let mut k = vec![0.0; degree + 1];
        k.extend((1..e).map(|i| i as Real / e as Real));
        k.extend(std::iter::repeat_n(1.0, degree + 1));
        Self::new(degree, k)
    }

    /// The degree p.
    #[inline]
    pub fn degree(&self) -> usize {
        self.degree
    }

    /// The knots.
    #[inline]
    pub fn knots(&self) -> &[Real] {
        &self.knots
    }

    /// Number of basis functions n = (number of knots) - p - 1.
    #[inline]
    pub fn n_basis(&self) -> usize {
        self.knots.len() - self.degree - 1
    }

    /// The parameter domain [ξ_{p+1}, ξ_{n+1}].
    #[inline]
    pub fn domain(&self) -> (Real, Real) {
        (self.knots[self.degree], self.knots[self.n_basis()])
    }

    /// The knot span index i (0-based) with ξ_i ≤ u < ξ_{i+1}, the last
    /// non-empty span at the right end (The NURBS Book A2.1). `u` outside the
    /// domain is clamped to it.
    pub fn span(&self, u: Real) -> usize {
        find_span(&self.knots, self.degree, u)
    }

    /// The distinct knots (break points) with their multiplicities.
    pub fn breaks_with_multiplicity(&self) -> Vec<(Real, usize)> {
        let mut out: Vec<(Real, usize)> = Vec::new();
        for &k in &self.knots {
            match out.last_mut() {
                Some((v, m)) if *v == k => *m += 1,
                _ => out.push((k, 1)),
            }
        }
        out
    }

    /// How many times `u` appears in the vector.
    pub fn multiplicity(&self, u: Real) -> usize {
        self.knots.iter().filter(|&&k| k == u).count()
    }

    /// The elements: non-empty knot spans, as (span index, start, end), in
    /// order. Element e's non-zero basis functions are span - p ..= span.
    pub fn elements(&self) -> Vec<Element> {
        let p = self.degree;
        (p..self.n_basis())
            .filter(|&i| self.knots[i + 1] > self.knots[i])
            .map(|i| Element { span: i, lo: self.knots[i], hi: self.knots[i + 1] })
            .collect()
    }

    /// Number of elements (non-empty spans).
    pub fn n_elements(&self) -> usize {
        self.knots.windows(2).filter(|w| w[1] > w[0]).count()
    }

    /// Greville abscissae ξ*_i = (ξ_{i+1} + … + ξ_{i+p}) / p: the control
    /// points at X(ξ*_i) of a straight segment parameterise it linearly.
    pub fn greville(&self) -> Vec<Real> {
        let p = self.degree;
        (0..self.n_basis()).map(|i| self.knots[i + 1..=i + p].iter().sum::<Real>() / p as Real).collect()
    }
}

/// The knot span of `u` in a clamped knot vector `knots` of degree `p`
/// (A2.1, binary search): the i with `knots[i] ≤ u < knots[i+1]`, the last
/// non-empty span at the right end, `u` clamped to the domain. Shared with
/// `geometry::bspline`, which keeps its knots as a plain vector.
pub fn find_span(knots: &[Real], p: usize, u: Real) -> usize {
    let n = knots.len() - p - 2;
    if u >= knots[n + 1] {
        return n;
    }
    if u <= knots[p] {
        return p;
    }
    let (mut lo, mut hi) = (p, n + 1);
    let mut mid = (lo + hi) / 2;
    while u < knots[mid] || u >= knots[mid + 1] {
        if u < knots[mid] {
            hi = mid;
        } else {
            lo = mid;
        }
        mid = (lo + hi) / 2;
    }
    mid
}

/// One element of a knot vector: the non-empty span [lo, hi) whose index in
/// the knots is `span`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Element {
    /// Knot span index i with ξ_i = lo < ξ_{i+1} = hi.
    pub span: usize,
    /// Start of the span.
    pub lo: Real,
    /// End of the span.
    pub hi: Real,
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rejects_bad_vectors() {
        assert!(KnotVector::new(2, vec![0.0, 0.0, 0.0, 1.0, 1.0, 1.0]).is_ok());
        assert!(matches!(KnotVector::new(0, vec![0.0, 1.0]), Err(IgaError::Degree { .. })));
        assert!(KnotVector::new(2, vec![0.0, 0.0, 1.0, 1.0, 1.0, 1.0]).is_err());
        assert!(KnotVector::new(2, vec![0.0, 0.0, 0.0, 0.7, 0.5, 1.0, 1.0, 1.0]).is_err());
        assert!(KnotVector::new(2, vec![0.0, 0.0, 0.0, 0.5, 0.5, 0.5, 1.0, 1.0, 1.0]).is_err());
        assert!(KnotVector::new(1, vec![0.0, 0.0, Real::NAN, 1.0, 1.0]).is_err());
    }

    #[test]
    fn spans_and_elements() {
        // The thesis's xi direction: [0 0 0 .5 .5 1 1 1], two elements.
        let kv = KnotVector::new(2, vec![0.0, 0.0, 0.0, 0.5, 0.5, 1.0, 1.0, 1.0]).unwrap();
        assert_eq!(kv.n_basis(), 5);
        assert_eq!(kv.n_elements(), 2);
        assert_eq!(kv.span(0.0), 2);
        assert_eq!(kv.span(0.49), 2);
        assert_eq!(kv.span(0.5), 4);
        assert_eq!(kv.span(1.0), 4);
        let e = kv.elements();
        assert_eq!(e.len(), 2);
        assert_eq!((e[1].span, e[1].lo, e[1].hi), (4, 0.5, 1.0));
        assert_eq!(kv.multiplicity(0.5), 2);
        let g = KnotVector::uniform(3, 4).unwrap().greville();
        assert_eq!(g.len(), 7);
        assert!((g[0]).abs() < 1e-15 && (g[6] - 1.0).abs() < 1e-15 && (g[3] - 0.5).abs() < 1e-15);
    }
}
