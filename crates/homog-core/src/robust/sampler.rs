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

    /// For a progressive sampler (PROSAC), the index of each datum by rank, best first: the
    /// loop's termination then also tries PROSAC's own stop, which judges the best model on
    /// the best-ranked data alone. `None` for samplers that draw uniformly from the start.
    fn ranked(&self) -> Option<&[usize]> {
        None
    }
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

/// Draws after which PROSAC samples uniformly from all N (its `T_N`).
pub const PROSAC_T_N: f64 = 200_000.0;

/// PROSAC's growth schedule: how many draws each prefix of the quality-sorted data gets.
/// While the prefix holds the `n < N` best data, every sample is the `n`-th datum with three
/// of the `n − 1` before it; the prefix grows when the draw count reaches `T'_n`, which follows
/// `T_{n+1} = T_n (n + 1) / (n + 1 − m)` from `T_m = T_N · Π_{i<m} (m − i) / (N − i)`. Once
/// it holds all N data, samples are uniform. The sampler follows it draw by draw; PROSAC's
/// stop uses [`prosac_draws_within`], a closed-form lower bound of it.
#[derive(Debug, Clone)]
pub(crate) struct ProsacSchedule {
    n_total: usize,
    /// Current prefix size.
    n: usize,
    t_n: f64,
    t_n_prime: usize,
}

impl ProsacSchedule {
    /// The schedule over `n ≥ 4` data, before the first draw (prefix of 4).
    pub(crate) fn new(n: usize) -> Self {
        ProsacSchedule {
            n_total: n,
            n: 4,
            t_n: Self::t(4, n),
            t_n_prime: 1,
        }
    }

    /// `T_n` for the `n_total` data: `T_N · Π_{i<m} (n − i) / (N − i)`.
    fn t(n: usize, n_total: usize) -> f64 {
        let mut t = PROSAC_T_N;
        for i in 0..4 {
            t *= (n - i) as f64 / (n_total - i) as f64;
        }
        t
    }

    /// The prefix size.
    pub(crate) fn prefix(&self) -> usize {
        self.n
    }

    /// Draws made with a prefix of at most the current size, counted once the prefix has
    /// outgrown it (`usize::MAX` when the prefix is all the data: it never does).
    #[cfg(test)]
    pub(crate) fn draws_through_prefix(&self) -> usize {
        if self.n >= self.n_total {
            usize::MAX
        } else {
            self.t_n_prime - 1
        }
    }

    /// Whether draw number `t` (from 1) grows the prefix.
    #[inline(always)]
    fn grows_at(&self, t: usize) -> bool {
        t >= self.t_n_prime && self.n < self.n_total
    }

    /// Grow the prefix by one datum (`prefix() < N`).
    #[inline(always)]
    pub(crate) fn grow(&mut self) {
        let m = 4usize;
        let next = self.t_n * (self.n + 1) as f64 / (self.n + 1 - m) as f64;
        self.t_n_prime += (next - self.t_n).ceil().max(1.0) as usize;
        self.t_n = next;
        self.n += 1;
    }
}

/// A lower bound of the draws PROSAC makes within the `n` best of `n_total` data (`4 ≤ n ≤
/// N`) — the draws made before its prefix outgrows `n` — in closed form: the prefix grows by one
/// datum per draw at the least and by `⌈T_{k+1} − T_k⌉` draws per datum otherwise, so at least
/// `max(n − 4, T_n − T_4)` draws stay within it (`usize::MAX` for all the data).
pub(crate) fn prosac_draws_within(n: usize, n_total: usize) -> usize {
    if n >= n_total {
        return usize::MAX;
    }
    let t = ProsacSchedule::t(n, n_total) - ProsacSchedule::t(4, n_total);
    (n - 4).max(t.floor() as usize)
}

/// PROSAC over data sorted by quality (index 0 = best).
#[derive(Debug, Clone)]
pub(crate) struct ProsacSampler {
    rng: Rng,
    schedule: ProsacSchedule,
    /// Draws so far.
    t: usize,
}

impl ProsacSampler {
    /// A PROSAC sampler over `n ≥ 4` data sorted best first.
    pub(crate) fn new(n: usize, seed: u64) -> Self {
        assert!(n >= 4, "a minimal sample needs 4 data");
        ProsacSampler {
            rng: Rng::new(seed),
            schedule: ProsacSchedule::new(n),
            t: 0,
        }
    }
}

impl Sampler for ProsacSampler {
    fn sample(&mut self, out: &mut [usize; 4]) {
        self.t += 1;
        if self.schedule.grows_at(self.t) {
            self.schedule.grow();
        }
        let n = self.schedule.prefix();
        if n >= self.schedule.n_total {
            draw_distinct(&mut self.rng, n, out, 4);
        } else {
            // m − 1 from the first n − 1, plus the n-th
            draw_distinct(&mut self.rng, n - 1, out, 3);
            out[3] = n - 1;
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
    fn the_schedule_counts_the_draws_within_each_prefix() {
        // replay the sampler: a draw at prefix n < N holds index n − 1 and none above it
        let n_total = 300;
        let mut s = ProsacSampler::new(n_total, 2);
        let mut within = vec![0usize; n_total + 1];
        let mut idx = [0; 4];
        for _ in 0..50_000 {
            s.sample(&mut idx);
            let top = idx.iter().max().unwrap() + 1;
            if s.schedule.prefix() < n_total {
                assert_eq!(top, s.schedule.prefix());
                within[top] += 1;
            }
        }
        let mut schedule = ProsacSchedule::new(n_total);
        let mut cumulative = 0;
        for n in 4..n_total {
            while schedule.prefix() < n {
                schedule.grow();
            }
            cumulative += within[n];
            let exact = schedule.draws_through_prefix();
            if exact <= 50_000 {
                assert_eq!(exact, cumulative, "prefix {n}");
            }
            // the closed form is a lower bound, and a close one
            let low = prosac_draws_within(n, n_total);
            assert!(
                low <= exact && exact <= low + n,
                "prefix {n}: {low} vs {exact}"
            );
        }
        while schedule.prefix() < n_total {
            schedule.grow();
        }
        assert_eq!(schedule.draws_through_prefix(), usize::MAX);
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
