//! Samplers: which four correspondences make the next minimal sample.
//!
//! * `UniformSampler` — four distinct indices uniformly at random.
//! * `ProsacSampler` — PROSAC (Chum & Matas, "Matching with PROSAC — progressive sample
//!   consensus", CVPR 2005): data sorted by quality, samples drawn from a growing prefix of the
//!   best matches, reaching uniform sampling over all N after `T_N` draws.
//!
//! Randomness is a seeded xoshiro256++ (Blackman & Vigna), never the thread RNG: the same seed
//! gives the same samples on every platform.

/// xoshiro256++ seeded through splitmix64.
#[derive(Debug, Clone)]
pub struct Rng {
    s: [u64; 4],
}

impl Rng {
    /// A generator for `seed` (every seed, 0 included, gives a valid state).
    ///
    /// ```
    /// let mut a = homog_core::robust::Rng::new(7);
    /// let mut b = homog_core::robust::Rng::new(7);
    /// assert_eq!(a.next_u64(), b.next_u64());
    /// ```
    pub fn new(seed: u64) -> Self {
        let mut z = seed;
        let mut next = || {
            z = z.wrapping_add(0x9E37_79B9_7F4A_7C15);
            let mut x = z;
            x = (x ^ (x >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
            x = (x ^ (x >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
            x ^ (x >> 31)
        };
        Rng {
            s: [next(), next(), next(), next()],
        }
    }

    /// The next 64 random bits.
    ///
    /// ```
    /// let mut r = homog_core::robust::Rng::new(1);
    /// assert_ne!(r.next_u64(), r.next_u64());
    /// ```
    #[inline(always)]
    pub fn next_u64(&mut self) -> u64 {
        let s = &mut self.s;
        let result = s[0].wrapping_add(s[3]).rotate_left(23).wrapping_add(s[0]);
        let t = s[1] << 17;
        s[2] ^= s[0];
        s[3] ^= s[1];
        s[1] ^= s[2];
        s[0] ^= s[3];
        s[2] ^= t;
        s[3] = s[3].rotate_left(45);
        result
    }

    /// Uniform integer in `0..n` (Lemire's multiply-shift; the bias is below 2⁻³² for the
    /// sizes used here).
    ///
    /// ```
    /// let mut r = homog_core::robust::Rng::new(3);
    /// assert!((0..100).all(|_| r.below(10) < 10));
    /// ```
    #[inline(always)]
    pub fn below(&mut self, n: usize) -> usize {
        ((u128::from(self.next_u64()) * n as u128) >> 64) as usize
    }
}

/// Draws minimal samples of 4 distinct indices.
pub(crate) trait Sampler {
    /// Fill `out` with 4 distinct indices into the data.
    fn sample(&mut self, out: &mut [usize; 4]);
}

/// Four distinct indices uniformly from `0..n`.
#[derive(Debug, Clone)]
pub(crate) struct UniformSampler {
    rng: Rng,
    n: usize,
}

impl UniformSampler {
    /// A sampler over `n ≥ 4` data, seeded.
    pub(crate) fn new(n: usize, seed: u64) -> Self {
        assert!(n >= 4, "a minimal sample needs 4 data");
        UniformSampler {
            rng: Rng::new(seed),
            n,
        }
    }
}

#[inline(always)]
fn draw_distinct(rng: &mut Rng, n: usize, out: &mut [usize], k: usize) {
    let mut i = 0;
    while i < k {
        let c = rng.below(n);
        if out[..i].contains(&c) {
            continue;
        }
        out[i] = c;
        i += 1;
    }
}

/// Four distinct indices uniformly from `0..n` (`n ≥ 4`): four draws, redrawn together in the
/// rare case two coincide (probability ≈ 6/n) — the six comparisons are one branch, where
/// drawing index by index against the earlier ones branched on every comparison.
#[inline(always)]
#[allow(clippy::needless_bitwise_bool)] // deliberate: branch-free
pub(crate) fn draw4(rng: &mut Rng, n: usize) -> [usize; 4] {
    loop {
        let c: [usize; 4] = std::array::from_fn(|_| rng.below(n));
        let clash = (c[0] == c[1])
            | (c[0] == c[2])
            | (c[0] == c[3])
            | (c[1] == c[2])
            | (c[1] == c[3])
            | (c[2] == c[3]);
        if !clash {
            return c;
        }
    }
}

impl Sampler for UniformSampler {
    /// See `draw4`.
    #[inline(always)]
    fn sample(&mut self, out: &mut [usize; 4]) {
        *out = draw4(&mut self.rng, self.n);
    }
}

/// PROSAC over data sorted by quality (index 0 = best).
#[derive(Debug, Clone)]
pub(crate) struct ProsacSampler {
    rng: Rng,
    n_total: usize,
    /// Current prefix size.
    n: usize,
    t: usize,
    t_n: f64,
    t_n_prime: usize,
}

/// Draws after which PROSAC samples uniformly from all N (its `T_N`).
pub const PROSAC_T_N: f64 = 200_000.0;

impl ProsacSampler {
    /// A PROSAC sampler over `n ≥ 4` data sorted best first.
    pub(crate) fn new(n: usize, seed: u64) -> Self {
        assert!(n >= 4, "a minimal sample needs 4 data");
        let m = 4usize;
        // T_m = T_N · Π_{i<m} (m − i) / (N − i)
        let mut t_n = PROSAC_T_N;
        for i in 0..m {
            t_n *= (m - i) as f64 / (n - i) as f64;
        }
        ProsacSampler {
            rng: Rng::new(seed),
            n_total: n,
            n: m,
            t: 0,
            t_n,
            t_n_prime: 1,
        }
    }
}

impl Sampler for ProsacSampler {
    fn sample(&mut self, out: &mut [usize; 4]) {
        let m = 4usize;
        self.t += 1;
        if self.t >= self.t_n_prime && self.n < self.n_total {
            // grow the prefix: T_{n+1} = T_n (n + 1) / (n + 1 − m)
            let next = self.t_n * (self.n + 1) as f64 / (self.n + 1 - m) as f64;
            self.t_n_prime += (next - self.t_n).ceil().max(1.0) as usize;
            self.t_n = next;
            self.n += 1;
        }
        if self.t_n_prime < self.t || self.n >= self.n_total {
            draw_distinct(&mut self.rng, self.n, out, 4);
        } else {
            // m − 1 from the first n − 1, plus the n-th
            draw_distinct(&mut self.rng, self.n - 1, out, 3);
            out[3] = self.n - 1;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn prosac_starts_with_the_best_matches() {
        let mut s = ProsacSampler::new(100, 0);
        let mut idx = [0; 4];
        s.sample(&mut idx);
        assert!(idx.iter().all(|&i| i < 5), "{idx:?}");
    }

    #[test]
    fn prosac_reaches_all_data() {
        let mut s = ProsacSampler::new(50, 1);
        let mut seen = [false; 50];
        let mut idx = [0; 4];
        for _ in 0..300_000 {
            s.sample(&mut idx);
            let mut sorted = idx;
            sorted.sort_unstable();
            assert!(sorted.windows(2).all(|w| w[0] != w[1]));
            for i in idx {
                seen[i] = true;
            }
        }
        assert!(seen.iter().all(|s| *s));
    }

    #[test]
    fn uniform_is_roughly_uniform() {
        let mut s = UniformSampler::new(8, 5);
        let mut counts = [0usize; 8];
        let mut idx = [0; 4];
        for _ in 0..20_000 {
            s.sample(&mut idx);
            for i in idx {
                counts[i] += 1;
            }
        }
        for c in counts {
            assert!((9_000..11_000).contains(&c), "{counts:?}");
        }
    }
}
