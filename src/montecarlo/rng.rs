//! Keyed random numbers: every draw is a function of (seed, sample index,
//! the name of what is drawn) alone (model.md, "Uncertainty").
//!
//! So the Monte Carlo gives the same numbers at any thread count and in any
//! order, and sample i draws the same native tissue and papillary offsets
//! for every plan of a case (common random numbers). Each key seeds its own
//! ChaCha8 stream ([`KeyStream`]: rand_chacha's `ChaCha8Rng`, word for
//! word, computed one block at a time); normals come from rand_distr's
//! `StandardNormal`. The key's hash is FNV-1a 64 over the name, a stable
//! function (unlike std's `DefaultHasher`, which may change between Rust
//! releases), mixed with the seed and index by SplitMix64.

use crate::Real;
use rand::rand_core::{Infallible, TryRng};
use rand_distr::{Distribution, StandardNormal};

/// The ChaCha8 keystream of a 32-byte key (D. J. Bernstein's layout: a
/// 64-bit block counter from 0 in words 12-13, stream 0 in words 14-15),
/// the words of rand_chacha's `ChaCha8Rng::from_seed(key)` in the same
/// order (tested). rand_chacha computes four blocks at a time, 256 bytes,
/// where a key's draw uses 8-16: one block at a time halves the cost of
/// a keyed normal (85 -> 43 ns measured), which was a tenth of a Monte
/// Carlo sample of the reference valve.
#[derive(Clone, Debug)]
pub struct KeyStream {
    key: [u32; 8],
    counter: u64,
    block: [u32; 16],
    /// The next word of `block` (16: none left).
    next: usize,
}

/// The ChaCha quarter round on words a, b, c, d of `s`.
#[inline(always)]
fn quarter_round(s: &mut [u32; 16], a: usize, b: usize, c: usize, d: usize) {
    s[a] = s[a].wrapping_add(s[b]);
    s[d] = (s[d] ^ s[a]).rotate_left(16);
    s[c] = s[c].wrapping_add(s[d]);
    s[b] = (s[b] ^ s[c]).rotate_left(12);
    s[a] = s[a].wrapping_add(s[b]);
    s[d] = (s[d] ^ s[a]).rotate_left(8);
    s[c] = s[c].wrapping_add(s[d]);
    s[b] = (s[b] ^ s[c]).rotate_left(7);
}

impl KeyStream {
    /// The stream of `key` (little-endian words), at its first word.
    pub fn from_key(key: [u8; 32]) -> Self {
        let mut k = [0u32; 8];
        for (w, b) in k.iter_mut().zip(key.chunks_exact(4)) {
            *w = u32::from_le_bytes([b[0], b[1], b[2], b[3]]);
        }
        KeyStream { key: k, counter: 0, block: [0; 16], next: 16 }
    }

    /// Computes the next block: 8 rounds, then the input added.
    fn refill(&mut self) {
        let k = &self.key;
        let input = [
            0x6170_7865,
            0x3320_646e,
            0x7962_2d32,
            0x6b20_6574,
            k[0],
            k[1],
            k[2],
            k[3],
            k[4],
            k[5],
            k[6],
            k[7],
            self.counter as u32,
            (self.counter >> 32) as u32,
            0,
            0,
        ];
        let mut s = input;
        for _ in 0..4 {
            quarter_round(&mut s, 0, 4, 8, 12);
            quarter_round(&mut s, 1, 5, 9, 13);
            quarter_round(&mut s, 2, 6, 10, 14);
            quarter_round(&mut s, 3, 7, 11, 15);
            quarter_round(&mut s, 0, 5, 10, 15);
            quarter_round(&mut s, 1, 6, 11, 12);
            quarter_round(&mut s, 2, 7, 8, 13);
            quarter_round(&mut s, 3, 4, 9, 14);
        }
        for (b, (w, i)) in self.block.iter_mut().zip(s.iter().zip(&input)) {
            *b = w.wrapping_add(*i);
        }
        self.counter = self.counter.wrapping_add(1);
        self.next = 0;
    }
}

impl TryRng for KeyStream {
    type Error = Infallible;

    #[inline]
    fn try_next_u32(&mut self) -> Result<u32, Infallible> {
        if self.next >= 16 {
            self.refill();
        }
        let w = self.block[self.next];
        self.next += 1;
        Ok(w)
    }

    /// Two consecutive words, the first the low half (as rand_core's
    /// block generators do, across a block boundary too).
    #[inline]
    fn try_next_u64(&mut self) -> Result<u64, Infallible> {
        let lo = self.try_next_u32()? as u64;
        let hi = self.try_next_u32()? as u64;
        Ok(lo | (hi << 32))
    }

    /// Consecutive words, little-endian (a last partial word is cut).
    fn try_fill_bytes(&mut self, dst: &mut [u8]) -> Result<(), Infallible> {
        for c in dst.chunks_mut(4) {
            let w = self.try_next_u32()?.to_le_bytes();
            c.copy_from_slice(&w[..c.len()]);
        }
        Ok(())
    }
}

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
    pub fn stream(&self, index: u64) -> KeyStream {
        KeyStream::from_key(self.stream_key(index))
    }

    /// The 32-byte ChaCha8 key of this key's stream at sample `index`.
    fn stream_key(&self, index: u64) -> [u8; 32] {
        let words = [self.seed_word, mix(index ^ 0x5151_5151_5151_5151), self.name_word, self.name_seed_word];
        let mut key = [0u8; 32];
        for (k, w) in words.iter().enumerate() {
            key[8 * k..8 * k + 8].copy_from_slice(&w.to_le_bytes());
        }
        key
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
pub fn stream(seed: u64, index: u64, name: &str) -> KeyStream {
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

    /// The stream is rand_chacha's `ChaCha8Rng` word for word, through
    /// several blocks, in 32- and 64-bit draws at even and odd word
    /// offsets, and its normals are the same numbers.
    #[test]
    fn the_stream_is_rand_chachas_chacha8() {
        use rand_chacha::ChaCha8Rng;
        use rand_chacha::rand_core::{Rng, SeedableRng};
        for index in 0..500 {
            let key = Key::new(index % 7, &format!("chorda {index}/E*"));
            let seed = key.stream_key(index);
            let (mut want, mut got) = (ChaCha8Rng::from_seed(seed), key.stream(index));
            for draw in 0..100 {
                if draw % 3 == 0 {
                    assert_eq!(got.try_next_u32().unwrap(), want.next_u32(), "key {index}, draw {draw}");
                } else {
                    assert_eq!(got.try_next_u64().unwrap(), want.next_u64(), "key {index}, draw {draw}");
                }
            }
            let (mut a, mut b) = ([0u8; 70], [0u8; 70]);
            got.try_fill_bytes(&mut a).unwrap();
            want.fill_bytes(&mut b);
            assert_eq!(a, b);
            let z: Real = StandardNormal.sample(&mut ChaCha8Rng::from_seed(seed));
            assert_eq!(key.normal(index), z);
        }
    }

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
