//! The loop's copy of the data: the correspondences in a fixed scrambled row order, as
//! structure of arrays, each side normalised (centroid at the origin, RMS distance √2:
//! Hartley's normalisation without a square root per point) — built in two passes: one
//! front to back over the input for each side's moments (which also checks finiteness,
//! measures the scatter's flatness and the destination's bounding box, and brings the input
//! into the cache), then one writing the rows already normalised (`normalise_rows`).

use super::isa::Isa;
use super::kernel::SoaData;
use crate::normalize::Similarity;
use crate::types::Point2;

/// One side's Hartley similarity and scatter flatness (`λmin / λmax`), or `None` when all its
/// points coincide.
pub(crate) type Side = Option<(Similarity, f64)>;

/// The loop's row order: a permutation of `0..n` that scatters every run of consecutive
/// inputs evenly over the rows — row k holds input `k·a mod n` for a stride `a ≈ 0.618·n`
/// coprime to `n` (a Weyl sequence: no input block stays together, and no random numbers
/// are spent). Nothing is stored: [`Scramble::inputs`] walks it.
///
/// SPRT and the early bail read the rows front to back and assume they come in no particular
/// order, but matches often arrive grouped (outliers first, sorted by image position, by
/// track…), and a block of outliers at the front would reject every model.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Scramble {
    n: usize,
    stride: usize,
}

impl Scramble {
    /// The order of `n` rows.
    pub(crate) fn new(n: usize) -> Self {
        fn gcd(mut a: usize, mut b: usize) -> usize {
            while b != 0 {
                (a, b) = (b, a % b);
            }
            a
        }
        let mut stride = ((n as f64 * 0.618_033_988_749_895) as usize).max(1);
        while gcd(stride, n) > 1 {
            stride += 1;
        }
        Scramble { n, stride }
    }

    /// The input index of each row, rows in order.
    pub(crate) fn inputs(self) -> impl Iterator<Item = usize> {
        let mut walk = self.walk();
        (0..self.n).map(move |_| walk.step())
    }

    /// The Weyl walk itself: each step gives the next row's input index (every one below
    /// `n`, as long as `n > 0`), with no end of its own.
    pub(crate) fn walk(self) -> Walk {
        Walk {
            j: 0,
            stride: self.stride,
            n: self.n,
        }
    }
}

/// The walk `j ← (j + stride) mod n` of a [`Scramble`] (`stride ≤ n`, so one subtraction
/// keeps `j` below `n`).
pub(crate) struct Walk {
    j: usize,
    stride: usize,
    n: usize,
}

impl Walk {
    /// The current index, then one step.
    #[inline(always)]
    pub(crate) fn step(&mut self) -> usize {
        let i = self.j;
        self.j += self.stride;
        if self.j >= self.n {
            self.j -= self.n;
        }
        i
    }
}

/// What [`load`] measured of the input.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Loaded {
    /// The source's and the destination's [`Side`].
    pub sides: [Side; 2],
    /// Width and height of the destination points' bounding box in the normalised frame
    /// (zero when that side's points coincide).
    pub extent: [f64; 2],
}

/// Fill `d` with row k = input `order`'s k-th, each side moved to its centroid and scaled to
/// an RMS distance of √2 (exactly `scale·(p − centre)`, as [`Similarity::apply`]), and `rows`
/// with the same rows side by side, `[x, y, u, v]` (what the minimal samples read: half a
/// cache line per point); neither is written when a side's points all coincide. `None` when
/// a coordinate — or a sum of them — is not finite (the caller then finds and reports it).
pub(crate) fn load(
    isa: Isa,
    src: &[Point2],
    dst: &[Point2],
    order: Scramble,
    d: &mut SoaData,
    rows: &mut Vec<[f64; 4]>,
) -> Option<Loaded> {
    let n = src.len();
    let (ms, md) = (moments(isa, src)?, moments(isa, dst)?);
    let sides = [ms.side(n), md.side(n)];
    let [Some((s, _)), Some((t, _))] = sides else {
        return Some(Loaded {
            sides,
            extent: [0.0; 2],
        });
    };
    for c in [&mut d.x, &mut d.y, &mut d.u, &mut d.v] {
        c.resize(n, 0.0);
    }
    // One pass for all four columns, writing the rows in order and reading the (now cached)
    // input: faster than reading it front to back and scattering the rows (1.3 against
    // 2.3 µs at N = 1000, measured with the normalisation in passes of its own).
    rows.resize(n, [0.0; 4]);
    let cols = [&mut d.x[..n], &mut d.y[..n], &mut d.u[..n], &mut d.v[..n]];
    normalise_rows(src, dst, order, [&s, &t], cols, &mut rows[..n]);
    let [w, h] = md.size();
    Some(Loaded {
        sides,
        extent: [t.scale * w, t.scale * h],
    })
}

/// One side's moments about its first point `p0` (shifting by a point of the set keeps the
/// centred moments derived from them accurate for data far from the origin), and its
/// bounding box.
#[derive(Debug, Clone, Copy)]
struct Moments {
    pub p0: [f64; 2],
    /// `Σ (p − p0)`.
    pub s: [f64; 2],
    /// `Σ dx², Σ dx·dy, Σ dy²` of `d = p − p0`.
    pub q: [f64; 3],
    pub lo: [f64; 2],
    pub hi: [f64; 2],
}

impl Moments {
    /// No points yet, about `p0`.
    #[cfg(any(test, not(target_arch = "x86_64")))]
    fn about(p0: [f64; 2]) -> Self {
        Moments {
            p0,
            s: [0.0; 2],
            q: [0.0; 3],
            lo: p0,
            hi: p0,
        }
    }

    /// Add one point.
    #[inline(always)]
    fn add(&mut self, a: &Point2) {
        let (dx, dy) = (a.x - self.p0[0], a.y - self.p0[1]);
        self.s[0] += dx;
        self.s[1] += dy;
        self.q[0] += dx * dx;
        self.q[1] += dx * dy;
        self.q[2] += dy * dy;
        self.lo = [self.lo[0].min(a.x), self.lo[1].min(a.y)];
        self.hi = [self.hi[0].max(a.x), self.hi[1].max(a.y)];
    }

    /// Hartley similarity and flatness of the side (`n` points).
    fn side(&self, n: usize) -> Side {
        let nf = n as f64;
        let [sx, sy] = self.s;
        let [qxx, qxy, qyy] = self.q;
        let (ex, ey) = (sx / nf, sy / nf);
        // (rounding may leave a tiny negative square sum when the points nearly coincide)
        let centred = [
            (qxx - sx * ex).max(0.0),
            qxy - sx * ey,
            (qyy - sy * ey).max(0.0),
        ];
        Similarity::rms_with_flatness(n, [self.p0[0] + ex, self.p0[1] + ey], centred)
    }

    /// Width and height of the bounding box.
    fn size(&self) -> [f64; 2] {
        [
            (self.hi[0] - self.lo[0]).max(0.0),
            (self.hi[1] - self.lo[1]).max(0.0),
        ]
    }
}

/// [`Moments`] of a non-empty point set, read front to back; `None` when a sum is not finite.
#[allow(unsafe_code)]
fn moments(isa: Isa, p: &[Point2]) -> Option<Moments> {
    #[cfg(target_arch = "x86_64")]
    let m = match isa {
        // SAFETY: an `Isa::Avx2Fma` holds a token that only `Isa::detect` makes, after
        // detecting AVX2 and FMA.
        Isa::Avx2Fma(_) => unsafe { avx2::moments(p) },
        Isa::Baseline => sse2::moments(p),
    };
    #[cfg(not(target_arch = "x86_64"))]
    let m = moments_portable(p);
    let finite = m.s.iter().chain(&m.q).all(|v| v.is_finite());
    finite.then_some(m)
}

/// [`moments`] in plain Rust (the reference for the SSE2 version, and other architectures').
#[cfg(any(test, not(target_arch = "x86_64")))]
fn moments_portable(p: &[Point2]) -> Moments {
    let mut m = Moments::about([p[0].x, p[0].y]);
    for a in p {
        m.add(a);
    }
    m
}

/// The second pass of [`load`]: row k of the columns and of `rows` ← input `order`'s k-th,
/// normalised (a gather from the input, writing the rows in order).
fn normalise_rows(
    src: &[Point2],
    dst: &[Point2],
    order: Scramble,
    sim: [&Similarity; 2],
    cols: [&mut [f64]; 4],
    rows: &mut [[f64; 4]],
) {
    #[cfg(target_arch = "x86_64")]
    sse2::normalise_rows(src, dst, order, sim, cols, rows);
    #[cfg(not(target_arch = "x86_64"))]
    normalise_rows_portable(src, dst, order, sim, cols, rows);
}

/// [`normalise_rows`] in plain Rust.
#[cfg(any(test, not(target_arch = "x86_64")))]
fn normalise_rows_portable(
    src: &[Point2],
    dst: &[Point2],
    order: Scramble,
    [s, t]: [&Similarity; 2],
    [x, y, u, v]: [&mut [f64]; 4],
    rows: &mut [[f64; 4]],
) {
    for (k, i) in order.inputs().enumerate() {
        let (p, q) = (src[i], dst[i]);
        x[k] = s.scale * (p.x - s.centre.x);
        y[k] = s.scale * (p.y - s.centre.y);
        u[k] = t.scale * (q.x - t.centre.x);
        v[k] = t.scale * (q.y - t.centre.y);
        rows[k] = [x[k], y[k], u[k], v[k]];
    }
}

/// The passes of [`load`] with SSE2 (part of x86-64, so the baseline path): a point is one
/// register `[x, y]`, so the moments take 7 instructions a point (LLVM left the portable loop
/// scalar) and `normalise_rows` normalises two rows with two subtractions, two
/// multiplications and two unpacks per side.
#[cfg(target_arch = "x86_64")]
#[allow(unsafe_code)]
mod sse2 {
    use super::{Moments, Scramble};
    use crate::normalize::Similarity;
    use crate::types::Point2;
    use std::arch::x86_64::{
        __m128d, _mm_add_pd, _mm_loadu_pd, _mm_max_pd, _mm_min_pd, _mm_mul_pd, _mm_set1_pd,
        _mm_set_pd, _mm_setzero_pd, _mm_shuffle_pd, _mm_storeu_pd, _mm_sub_pd, _mm_unpackhi_pd,
        _mm_unpacklo_pd,
    };

    /// `[p.x, p.y]`.
    #[inline(always)]
    fn load(p: &Point2) -> __m128d {
        let c: &[f64] = p.coords.as_slice();
        // SAFETY: `c` holds the point's 2 f64; SSE2 is part of x86-64.
        unsafe { _mm_loadu_pd(c.as_ptr()) }
    }

    /// Both lanes of `a`.
    #[inline(always)]
    fn lanes(a: __m128d) -> [f64; 2] {
        let mut o = [0.0f64; 2];
        // SAFETY: `o` holds 2 f64.
        unsafe { _mm_storeu_pd(o.as_mut_ptr(), a) };
        o
    }

    pub(super) fn moments(p: &[Point2]) -> Moments {
        let o = load(&p[0]);
        // SAFETY (every intrinsic below): SSE2 is part of x86-64; no memory is accessed.
        let zero = unsafe { _mm_setzero_pd() };
        // two chains of each sum (even and odd points): the adds are latency-bound
        let (mut s, mut q, mut c) = ([zero; 2], [zero; 2], [zero; 2]);
        let (mut lo, mut hi) = ([o; 2], [o; 2]);
        let mut add = |l: usize, a: &Point2| unsafe {
            let v = load(a);
            let d = _mm_sub_pd(v, o);
            s[l] = _mm_add_pd(s[l], d);
            q[l] = _mm_add_pd(q[l], _mm_mul_pd(d, d));
            c[l] = _mm_add_pd(c[l], _mm_mul_pd(d, _mm_shuffle_pd::<1>(d, d)));
            lo[l] = _mm_min_pd(lo[l], v);
            hi[l] = _mm_max_pd(hi[l], v);
        };
        let pairs = p.chunks_exact(2);
        let tail = pairs.remainder();
        for pair in pairs {
            add(0, &pair[0]);
            add(1, &pair[1]);
        }
        if let [a] = tail {
            add(0, a);
        }
        // SAFETY: as above.
        let (s, q, c, lo, hi) = unsafe {
            (
                lanes(_mm_add_pd(s[0], s[1])),
                lanes(_mm_add_pd(q[0], q[1])),
                lanes(_mm_add_pd(c[0], c[1])),
                lanes(_mm_min_pd(lo[0], lo[1])),
                lanes(_mm_max_pd(hi[0], hi[1])),
            )
        };
        Moments {
            p0: lanes(o),
            s,
            q: [q[0], c[0], q[1]],
            lo,
            hi,
        }
    }

    pub(super) fn normalise_rows(
        src: &[Point2],
        dst: &[Point2],
        order: Scramble,
        [s, t]: [&Similarity; 2],
        [x, y, u, v]: [&mut [f64]; 4],
        rows: &mut [[f64; 4]],
    ) {
        let Scramble { n, stride } = order;
        assert!(src.len() == n && dst.len() == n && stride <= n.max(1));
        assert!([x.len(), y.len(), u.len(), v.len(), rows.len()] == [n; 5]);
        let (ps, pd) = (src.as_ptr(), dst.as_ptr());
        // SAFETY (every intrinsic below): SSE2 is part of x86-64; memory is accessed only
        // through the pointers below.
        let (cs, ss, ct, st) = unsafe {
            (
                _mm_set_pd(s.centre.y, s.centre.x),
                _mm_set1_pd(s.scale),
                _mm_set_pd(t.centre.y, t.centre.x),
                _mm_set1_pd(t.scale),
            )
        };
        // SAFETY: `i < n` (below), and a `Point2` is 2 contiguous f64.
        let norm = |p: *const Point2, i: usize, c: __m128d, sc: __m128d| unsafe {
            _mm_mul_pd(sc, _mm_sub_pd(_mm_loadu_pd(p.add(i).cast::<f64>()), c))
        };
        // the Weyl walk stays below n (stride ≤ n): no bounds checks
        let mut walk = order.walk();
        let mut next = || walk.step();
        let (px, py, pu, pv) = (
            x.as_mut_ptr(),
            y.as_mut_ptr(),
            u.as_mut_ptr(),
            v.as_mut_ptr(),
        );
        let pr = rows.as_mut_ptr().cast::<f64>();
        let mut k = 0;
        while k + 2 <= n {
            let (i1, i2) = (next(), next());
            let (a, b) = (norm(ps, i1, cs, ss), norm(ps, i2, cs, ss));
            let (e, f) = (norm(pd, i1, ct, st), norm(pd, i2, ct, st));
            // SAFETY: `k + 2 ≤ n`, the columns' length.
            unsafe {
                _mm_storeu_pd(px.add(k), _mm_unpacklo_pd(a, b));
                _mm_storeu_pd(py.add(k), _mm_unpackhi_pd(a, b));
                _mm_storeu_pd(pu.add(k), _mm_unpacklo_pd(e, f));
                _mm_storeu_pd(pv.add(k), _mm_unpackhi_pd(e, f));
                // `rows[k]` = [a, e], `rows[k + 1]` = [b, f]
                _mm_storeu_pd(pr.add(4 * k), a);
                _mm_storeu_pd(pr.add(4 * k + 2), e);
                _mm_storeu_pd(pr.add(4 * k + 4), b);
                _mm_storeu_pd(pr.add(4 * k + 6), f);
            }
            k += 2;
        }
        if k < n {
            let i = next();
            let ([a0, a1], [e0, e1]) = (lanes(norm(ps, i, cs, ss)), lanes(norm(pd, i, ct, st)));
            (x[k], y[k], u[k], v[k]) = (a0, a1, e0, e1);
            rows[k] = [a0, a1, e0, e1];
        }
    }
}

/// The moments pass of [`load`] with AVX2 + FMA (chosen at run time): two points per register
/// (`[x0, y0, x1, y1]`), two chains per sum.
#[cfg(target_arch = "x86_64")]
#[allow(unsafe_code)]
mod avx2 {
    use super::Moments;
    use crate::robust::isa::avx2::load;
    use crate::types::Point2;
    use std::arch::x86_64::{
        __m256d, _mm256_add_pd, _mm256_fmadd_pd, _mm256_max_pd, _mm256_min_pd, _mm256_permute_pd,
        _mm256_set_pd, _mm256_setzero_pd, _mm256_storeu_pd, _mm256_sub_pd,
    };

    #[target_feature(enable = "avx2,fma")]
    pub(super) fn moments(p: &[Point2]) -> Moments {
        let n = p.len();
        // SAFETY: a `Point2` is 2 contiguous f64, so `p` is 2n of them.
        let flat: &[f64] = unsafe { std::slice::from_raw_parts(p.as_ptr().cast::<f64>(), 2 * n) };
        let p0 = [flat[0], flat[1]];
        let o = _mm256_set_pd(p0[1], p0[0], p0[1], p0[0]);
        let zero = _mm256_setzero_pd();
        let (mut s, mut q, mut c) = ([zero; 2], [zero; 2], [zero; 2]);
        let (mut lo, mut hi) = ([o; 2], [o; 2]);
        let body = 2 * (n - n % 4);
        let mut j = 0;
        while j < body {
            for l in 0..2 {
                let v = load(flat, j + 4 * l);
                let d = _mm256_sub_pd(v, o);
                s[l] = _mm256_add_pd(s[l], d);
                q[l] = _mm256_fmadd_pd(d, d, q[l]);
                c[l] = _mm256_fmadd_pd(d, _mm256_permute_pd::<0b0101>(d), c[l]);
                lo[l] = _mm256_min_pd(lo[l], v);
                hi[l] = _mm256_max_pd(hi[l], v);
            }
            j += 8;
        }
        let lanes = |a: __m256d| {
            let mut o = [0.0f64; 4];
            // SAFETY: `o` holds 4 f64.
            unsafe { _mm256_storeu_pd(o.as_mut_ptr(), a) };
            o
        };
        let pair = |a: [f64; 4]| [a[0] + a[2], a[1] + a[3]];
        let (sv, qv, cv) = (
            pair(lanes(_mm256_add_pd(s[0], s[1]))),
            pair(lanes(_mm256_add_pd(q[0], q[1]))),
            pair(lanes(_mm256_add_pd(c[0], c[1]))),
        );
        let (l4, h4) = (
            lanes(_mm256_min_pd(lo[0], lo[1])),
            lanes(_mm256_max_pd(hi[0], hi[1])),
        );
        let mut m = Moments {
            p0,
            s: sv,
            q: [qv[0], cv[0], qv[1]],
            lo: [l4[0].min(l4[2]), l4[1].min(l4[3])],
            hi: [h4[0].max(h4[2]), h4[1].max(h4[3])],
        };
        for a in &p[body / 2..] {
            m.add(a);
        }
        m
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn pts(n: usize, f: impl Fn(usize) -> (f64, f64)) -> Vec<Point2> {
        (0..n)
            .map(|i| {
                let (a, b) = f(i);
                Point2::new(a, b)
            })
            .collect()
    }

    /// λmin / λmax of the scatter, by the eigen-decomposition.
    fn flatness(p: &[Point2]) -> f64 {
        let c = p
            .iter()
            .fold(nalgebra::Vector2::zeros(), |a, q| a + q.coords)
            / p.len() as f64;
        let m = p.iter().fold(nalgebra::Matrix2::zeros(), |a, q| {
            a + (q.coords - c) * (q.coords - c).transpose()
        });
        let e = nalgebra::SymmetricEigen::new(m).eigenvalues;
        e.min().max(0.0) / e.max()
    }

    #[test]
    fn load_centres_and_scales_both_sides() {
        for n in [4usize, 5, 7, 200, 1001] {
            let src = pts(n, |i| ((i * 37 % 641) as f64, (i * 91 % 479) as f64 + 0.25));
            let dst = pts(n, |i| (3.0 * i as f64 - 7.0, (i * i % 97) as f64));
            let order = Scramble::new(n);
            let inputs: Vec<usize> = order.inputs().collect();
            let mut seen = vec![false; n];
            for &i in &inputs {
                seen[i] = true;
            }
            assert!(seen.iter().all(|&b| b), "a permutation");
            {
                let mut d = SoaData::default();
                let mut rows = Vec::new();
                let loaded = load(Isa::detect(), &src, &dst, order, &mut d, &mut rows).unwrap();
                let [s, t] = loaded.sides;
                let (s, t) = (s.unwrap(), t.unwrap());
                // the destination's bounding box, normalised
                let side = |f: fn(&Point2) -> f64| {
                    let v = dst.iter().map(|q| f(&t.0.apply(*q)));
                    v.clone().fold(f64::MIN, f64::max) - v.fold(f64::MAX, f64::min)
                };
                let want = [side(|q| q.x), side(|q| q.y)];
                for (e, w) in loaded.extent.iter().zip(want) {
                    assert!((e - w).abs() < 1e-12 * w.max(1.0), "{e} {w}");
                }
                assert!((s.1 - flatness(&src)).abs() < 1e-12);
                assert!((t.1 - flatness(&dst)).abs() < 1e-12);
                for (sim, p) in [(s.0, &src), (t.0, &dst)] {
                    // centroid at the origin, RMS distance √2
                    let q: Vec<Point2> = p.iter().map(|&a| sim.apply(a)).collect();
                    let c = q
                        .iter()
                        .fold(nalgebra::Vector2::zeros(), |a, b| a + b.coords);
                    let ms = q.iter().map(|b| b.coords.norm_squared()).sum::<f64>() / n as f64;
                    assert!(c.norm() < 1e-9 && (ms - 2.0).abs() < 1e-12);
                }
                for (k, &i) in inputs.iter().enumerate() {
                    let (p, q) = (s.0.apply(src[i]), t.0.apply(dst[i]));
                    assert_eq!((d.x[k], d.y[k], d.u[k], d.v[k]), (p.x, p.y, q.x, q.y));
                    assert_eq!(rows[k], [p.x, p.y, q.x, q.y]);
                }
            }
        }
    }

    #[test]
    fn load_reports_non_finite_and_coincident_sides() {
        let order = Scramble::new(6);
        let good = pts(6, |i| (i as f64, (i * i) as f64));
        let mut bad = good.clone();
        bad[3].y = f64::NAN;
        let mut d = SoaData::default();
        assert!(load(Isa::detect(), &good, &bad, order, &mut d, &mut Vec::new()).is_none());
        // differences (and sums) overflow; the same huge point six times merely coincides
        let huge = pts(6, |i| (if i % 2 == 0 { 1e308 } else { -1e308 }, 1.0));
        assert!(load(Isa::detect(), &huge, &good, order, &mut d, &mut Vec::new()).is_none());
        let same = pts(6, |_| (5.0, 5.0));
        let [s, t] = load(Isa::detect(), &same, &good, order, &mut d, &mut Vec::new())
            .unwrap()
            .sides;
        assert!(s.is_none() && t.is_some());
        {
            for k in 0..6 {
                let mut bad = good.clone();
                bad[k].x = f64::INFINITY;
                assert!(
                    load(Isa::detect(), &good, &bad, order, &mut d, &mut Vec::new()).is_none(),
                    "inf at {k}"
                );
            }
        }
    }

    #[cfg(target_arch = "x86_64")]
    #[test]
    fn simd_passes_match_the_portable_ones() {
        #[allow(clippy::unreachable)] // test helper: always called with four columns
        fn cols(c: &mut [Vec<f64>]) -> [&mut [f64]; 4] {
            let [x, y, u, v] = c else { unreachable!() };
            [x, y, u, v]
        }
        for n in [1usize, 2, 3, 4, 5, 200, 1001] {
            let src = pts(n, |i| {
                ((i * 37 % 641) as f64 - 300.0, (i * 91 % 479) as f64 + 0.25)
            });
            let dst = pts(n, |i| (3.0 * i as f64 - 7.0, (i * i % 97) as f64));
            for p in [&src, &dst] {
                let b = moments_portable(p);
                let mut got = vec![sse2::moments(p)];
                if let isa @ Isa::Avx2Fma(_) = Isa::detect() {
                    got.push(moments(isa, p).unwrap());
                }
                for a in got {
                    assert_eq!((a.p0, a.lo, a.hi), (b.p0, b.lo, b.hi));
                    for (u, v) in a.s.iter().chain(&a.q).zip(b.s.iter().chain(&b.q)) {
                        assert!((u - v).abs() <= 1e-12 * v.abs().max(1.0), "{u} {v}");
                    }
                }
            }
            let (s, t) = (
                Similarity {
                    scale: 0.01,
                    centre: Point2::new(3.0, -2.0),
                },
                Similarity {
                    scale: 0.02,
                    centre: Point2::new(-1.0, 5.0),
                },
            );
            let order = Scramble::new(n);
            let mut a = vec![vec![0.0; n]; 4];
            let mut b = a.clone();
            let (mut ra, mut rb) = (vec![[0.0; 4]; n], vec![[1.0; 4]; n]);
            sse2::normalise_rows(&src, &dst, order, [&s, &t], cols(&mut a), &mut ra);
            normalise_rows_portable(&src, &dst, order, [&s, &t], cols(&mut b), &mut rb);
            assert_eq!((a, ra), (b, rb), "n = {n}");
        }
    }
}
