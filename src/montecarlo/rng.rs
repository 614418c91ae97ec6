//! Keyed random numbers: every draw is a function of (seed, sample index,
//! the name of what is drawn) alone (model.md, "Uncertainty").
//!
//! So the Monte Carlo gives the same numbers at any thread count and in any
//! order, and sample i draws the same native tissue and papillary offsets
//! for every plan of a case (common random numbers). Each key seeds its own
//! ChaCha8 stream (rand_chacha); normals come from rand_distr's
//! `StandardNormal`. The key's hash is FNV-1a 64 over the name, a stable
//! function (unlike std's `DefaultHasher`, which may change between Rust
//! releases), mixed with the seed and index by SplitMix64.

use crate::Real;
use rand_chacha::ChaCha8Rng;
use rand_chacha::rand_core::SeedableRng;
use rand_distr::{Distribution, StandardNormal};

/// FNV-1a 64-bit hash of `s`.
fn fnv1a(s: &str) -> u64 {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for b in s.bytes() {
        h ^= b as u64;
        h = h.wrapping_mul(0x0000_0100_0000_01b3);
    }
    h
}

/// SplitMix64 finaliser: a bijective mixing of 64 bits.
fn mix(mut z: u64) -> u64 {
    z = z.wrapping_add(0x9e37_79b9_7f4a_7c15);
    z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
    z ^ (z >> 31)
}

/// A name and a seed, hashed once: the part of a key that does not change
/// from one sample to the next (the Monte Carlo draws the same names for
/// every sample, so it hashes each of them once).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Key {
    seed_word: u64,
    name_word: u64,
    name_seed_word: u64,
}

impl Key {
    /// The key of `name` under `seed`.
    pub fn new(seed: u64, name: &str) -> Self {
        let h = fnv1a(name);
        Key { seed_word: mix(seed), name_word: h, name_seed_word: mix(h ^ seed.rotate_left(17)) }
    }

    /// The random stream of this key at sample `index`.
    pub fn stream(&self, index: u64) -> ChaCha8Rng {
        let words = [self.seed_word, mix(index ^ 0x5151_5151_5151_5151), self.name_word, self.name_seed_word];
        let mut key = [0u8; 32];
        for (k, w) in words.iter().enumerate() {
            key[8 * k..8 * k + 8].copy_from_slice(&w.to_le_bytes());
        }
        ChaCha8Rng::from_seed(key)
    }

    /// A standard normal draw at sample `index`.
    pub fn normal(&self, index: u64) -> Real {
        StandardNormal.sample(&mut self.stream(index))
    }

    /// A standard normal draw at sample `index` truncated to [-limit,
    /// limit] (by rejection, so the kept draws keep the normal's shape).
    pub fn truncated_normal(&self, index: u64, limit: Real) -> Real {
        let mut rng = self.stream(index);
        for _ in 0..1000 {
            let z: Real = StandardNormal.sample(&mut rng);
            if z.abs() <= limit {
                return z;
            }
        }
        0.0
    }
}

/// The random stream of one key.
pub fn stream(seed: u64, index: u64, name: &str) -> ChaCha8Rng {
    Key::new(seed, name).stream(index)
}

/// A standard normal draw for the key (seed, index, name).
pub fn normal(seed: u64, index: u64, name: &str) -> Real {
    Key::new(seed, name).normal(index)
}

/// A standard normal draw truncated to [-limit, limit] (by rejection, so
/// the kept draws keep the normal's shape).
pub fn truncated_normal(seed: u64, index: u64, name: &str, limit: Real) -> Real {
    Key::new(seed, name).truncated_normal(index, limit)
}

/// The parameters (mu, sigma) of the lognormal with mean `m` and standard
/// deviation `s`: sigma² = ln(1 + s²/m²), mu = ln m - sigma²/2.
pub fn lognormal_params(m: Real, s: Real) -> (Real, Real) {
    let var = (1.0 + (s * s) / (m * m)).ln();
    (m.ln() - 0.5 * var, var.sqrt())
}

/// The quantile at standard-normal `z` of the lognormal with mean `m` and
/// SD `s`: exp(mu + sigma z).
pub fn lognormal_at(m: Real, s: Real, z: Real) -> Real {
    if s <= 0.0 {
        return m;
    }
    let (mu, sigma) = lognormal_params(m, s);
    (mu + sigma * z).exp()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn keys_are_reproducible_and_distinct() {
        assert_eq!(normal(1, 7, "A-basal/E*"), normal(1, 7, "A-basal/E*"));
        assert_ne!(normal(1, 7, "A-basal/E*"), normal(1, 8, "A-basal/E*"));
        assert_ne!(normal(1, 7, "A-basal/E*"), normal(2, 7, "A-basal/E*"));
        assert_ne!(normal(1, 7, "A-basal/E*"), normal(1, 7, "A-basal/dL*"));
    }

    #[test]
    fn normals_have_mean_zero_and_unit_variance() {
        let n = 20000;
        let z: Vec<Real> = (0..n).map(|i| normal(3, i, "z")).collect();
        let mean = z.iter().sum::<Real>() / n as Real;
        let var = z.iter().map(|v| (v - mean).powi(2)).sum::<Real>() / n as Real;
        // 5 standard errors.
        assert!(mean.abs() < 5.0 / (n as Real).sqrt(), "{mean}");
        assert!((var - 1.0).abs() < 5.0 * (2.0 / n as Real).sqrt(), "{var}");
        let t: Vec<Real> = (0..n).map(|i| truncated_normal(3, i, "t", 3.0)).collect();
        assert!(t.iter().all(|v| v.abs() <= 3.0));
    }

    #[test]
    fn lognormal_has_the_asked_mean_and_sd() {
        let (m, s) = (0.92, 0.80);
        let n = 40000;
        let v: Vec<Real> = (0..n).map(|i| lognormal_at(m, s, normal(5, i, "ln"))).collect();
        let mean = v.iter().sum::<Real>() / n as Real;
        let sd = (v.iter().map(|x| (x - mean).powi(2)).sum::<Real>() / n as Real).sqrt();
        assert!((mean - m).abs() < 0.02 * m, "{mean}");
        assert!((sd - s).abs() < 0.06 * s, "{sd}");
        // The median is exp(mu).
        let (mu, _) = lognormal_params(m, s);
        assert!((lognormal_at(m, s, 0.0) - mu.exp()).abs() < 1e-15);
    }
}
