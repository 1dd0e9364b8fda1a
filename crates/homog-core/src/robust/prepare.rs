//! The loop's copy of the data: the correspondences in a fixed scrambled row order, as
//! structure of arrays, each side normalised (centroid at the origin, RMS distance √2:
//! Hartley's normalisation without a square root per point) — built in one gathering pass and
//! three unit-stride (vectorised) passes per side, which also check finiteness and measure
//! the scatter's flatness, so the input is read once instead of once per check.

use super::kernel::{isa_dispatch, Isa, SoaData};
use crate::normalize::Similarity;
use crate::types::Point2;

/// One side's Hartley similarity and scatter flatness (`λmin / λmax`), or `None` when all its
/// points coincide.
pub(crate) type Side = Option<(Similarity, f64)>;

/// `order` ← a permutation of `0..n` that scatters every run of consecutive inputs evenly
/// over the rows: row k holds input `k·a mod n` for a stride `a ≈ 0.618·n` coprime to `n`
/// (a Weyl sequence: no input block stays together, and no random numbers are spent).
///
/// SPRT and the early bail read the rows front to back and assume they come in no particular
/// order, but matches often arrive grouped (outliers first, sorted by image position, by
/// track…), and a block of outliers at the front would reject every model.
pub(crate) fn scramble(n: usize, order: &mut Vec<usize>) {
    fn gcd(mut a: usize, mut b: usize) -> usize {
        while b != 0 {
            (a, b) = (b, a % b);
        }
        a
    }
    let mut a = ((n as f64 * 0.618_033_988_749_895) as usize).max(1);
    while gcd(a, n) != 1 {
        a += 1;
    }
    order.resize(n, 0);
    let mut j = 0usize;
    for o in order.iter_mut() {
        *o = j;
        j += a;
        if j >= n {
            j -= n;
        }
    }
}

/// Fill `d` with row k = input `order[k]`, each side moved to its centroid and scaled to an
/// RMS distance of √2 (exactly `scale·(p − centre)`, as [`Similarity::apply`]). `None` when a
/// coordinate — or a sum of them — is not finite (the caller then finds and reports it);
/// otherwise the source's and the destination's [`Side`].
pub(crate) fn load(
    isa: Isa,
    src: &[Point2],
    dst: &[Point2],
    order: &[usize],
    d: &mut SoaData,
) -> Option<[Side; 2]> {
    let n = order.len();
    // The centroids first, reading the input front to back: it checks finiteness and brings
    // the input into this core's cache (hardware-prefetched) for the gather below, whose reads
    // are scattered — a batch worker reads items another thread converted, and a scattered
    // read of those misses to the other core every time.
    let (cs, cd) = (centroid(src)?, centroid(dst)?);
    for c in [&mut d.x, &mut d.y, &mut d.u, &mut d.v] {
        c.resize(n, 0.0);
    }
    let (x, y, u, v) = (&mut d.x[..n], &mut d.y[..n], &mut d.u[..n], &mut d.v[..n]);
    // One pass for all four columns, writing the rows in order and gathering the (now cached)
    // input: faster than reading it front to back and scattering the rows, 1.3 against 2.3 µs
    // at N = 1000.
    let cols = x
        .iter_mut()
        .zip(y.iter_mut())
        .zip(u.iter_mut().zip(v.iter_mut()));
    for (((xk, yk), (uk, vk)), &i) in cols.zip(order) {
        let (p, q) = (src[i], dst[i]);
        (*xk, *yk, *uk, *vk) = (p.x, p.y, q.x, q.y);
    }
    Some([
        normalise_side(isa, &mut d.x, &mut d.y, cs)?,
        normalise_side(isa, &mut d.u, &mut d.v, cd)?,
    ])
}

/// Points per step of [`centroid`], each summed in its own (x, y) lane pair: four
/// independent chains of vector adds (two were latency-bound).
const CENTROID_LANES: usize = 8;

/// The centroid of `p`; `None` when a sum is not finite.
fn centroid(p: &[Point2]) -> Option<[f64; 2]> {
    let mut acc = [[0.0f64; 2]; CENTROID_LANES];
    let chunks = p.chunks_exact(CENTROID_LANES);
    let tail = chunks.remainder();
    for ch in chunks {
        for l in 0..CENTROID_LANES {
            acc[l][0] += ch[l].x;
            acc[l][1] += ch[l].y;
        }
    }
    for (l, q) in tail.iter().enumerate() {
        acc[l][0] += q.x;
        acc[l][1] += q.y;
    }
    let sx = acc.iter().map(|a| a[0]).sum::<f64>();
    let sy = acc.iter().map(|a| a[1]).sum::<f64>();
    let n = p.len() as f64;
    (sx.is_finite() && sy.is_finite()).then(|| [sx / n, sy / n])
}

isa_dispatch! {
    /// Hartley-normalise one side in place about its centroid `c`; `None` when a moment is not
    /// finite.
    fn normalise_side(x: &mut [f64], y: &mut [f64], c: [f64; 2]) -> Option<Side> => normalise_side_impl;
}

/// Width and height of the bounding box of `(u, v)`, by lane-wise compare-selects (the data
/// are finite here; `f64::min` would add NaN handling that keeps the loop scalar).
pub(crate) fn extent(u: &[f64], v: &[f64]) -> [f64; 2] {
    let side = |a: &[f64]| {
        let (mut lo, mut hi) = ([f64::INFINITY; L], [f64::NEG_INFINITY; L]);
        let chunks = a.chunks_exact(L);
        for &t in chunks.remainder() {
            lo[0] = if t < lo[0] { t } else { lo[0] };
            hi[0] = if t > hi[0] { t } else { hi[0] };
        }
        for ch in chunks {
            for l in 0..L {
                lo[l] = if ch[l] < lo[l] { ch[l] } else { lo[l] };
                hi[l] = if ch[l] > hi[l] { ch[l] } else { hi[l] };
            }
        }
        let lo = lo
            .iter()
            .fold(f64::INFINITY, |m, &t| if t < m { t } else { m });
        let hi = hi
            .iter()
            .fold(f64::NEG_INFINITY, |m, &t| if t > m { t } else { m });
        (hi - lo).max(0.0)
    };
    [side(u), side(v)]
}

/// Lanes of the vectorised passes.
const L: usize = 4;

#[inline(always)]
fn normalise_side_impl<const FMA: bool>(x: &mut [f64], y: &mut [f64], c: [f64; 2]) -> Option<Side> {
    let n = x.len();
    let y = &mut y[..n];
    // centre in place, with the scatter
    let split = n - n % L;
    let mut m = centre_lanes::<FMA>(&mut x[..split], &mut y[..split], c);
    for (a, b) in x[split..].iter_mut().zip(y[split..].iter_mut()) {
        let (dx, dy) = (*a - c[0], *b - c[1]);
        *a = dx;
        *b = dy;
        m[0] += dx * dx;
        m[1] += dx * dy;
        m[2] += dy * dy;
    }
    if !m.iter().all(|v| v.is_finite()) {
        return None;
    }
    let side = Similarity::rms_with_flatness(n, c, m);
    if let Some((t, _)) = side {
        // two loops: a chained iterator does not vectorise
        for a in x.iter_mut() {
            *a *= t.scale;
        }
        for a in y.iter_mut() {
            *a *= t.scale;
        }
    }
    Some(side)
}

/// The centring pass over a multiple of `L` entries: `x −= c[0]`, `y −= c[1]` in place and
/// `[Σdx², Σdx·dy, Σdy²]` — hand-written AVX2 on that path (LLVM pairs x with y instead of
/// vectorising across points here: 13 instructions per point against 2.5).
#[inline(always)]
#[allow(unsafe_code)]
fn centre_lanes<const FMA: bool>(x: &mut [f64], y: &mut [f64], c: [f64; 2]) -> [f64; 3] {
    #[cfg(target_arch = "x86_64")]
    if FMA {
        // SAFETY: the FMA instantiation only runs after AVX2 + FMA were detected.
        return unsafe { super::simd::centre(x, y, c) };
    }
    let (mut xx, mut xy, mut yy) = ([0.0f64; L], [0.0f64; L], [0.0f64; L]);
    for (xc, yc) in x.chunks_exact_mut(L).zip(y.chunks_exact_mut(L)) {
        for l in 0..L {
            let (dx, dy) = (xc[l] - c[0], yc[l] - c[1]);
            xc[l] = dx;
            yc[l] = dy;
            xx[l] += dx * dx;
            xy[l] += dx * dy;
            yy[l] += dy * dy;
        }
    }
    [xx, xy, yy].map(|a| a.iter().sum::<f64>())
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
    fn load_centres_and_scales_both_sides_on_both_paths() {
        for n in [4usize, 5, 7, 200, 1001] {
            let src = pts(n, |i| ((i * 37 % 641) as f64, (i * 91 % 479) as f64 + 0.25));
            let dst = pts(n, |i| (3.0 * i as f64 - 7.0, (i * i % 97) as f64));
            let mut order = Vec::new();
            scramble(n, &mut order);
            let mut seen = vec![false; n];
            for &i in &order {
                seen[i] = true;
            }
            assert!(seen.iter().all(|&b| b), "a permutation");
            for isa in [Isa::Baseline, Isa::detect()] {
                let mut d = SoaData::default();
                let [s, t] = load(isa, &src, &dst, &order, &mut d).unwrap();
                let (s, t) = (s.unwrap(), t.unwrap());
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
                for (k, &i) in order.iter().enumerate() {
                    let (p, q) = (s.0.apply(src[i]), t.0.apply(dst[i]));
                    assert_eq!((d.x[k], d.y[k], d.u[k], d.v[k]), (p.x, p.y, q.x, q.y));
                }
            }
        }
    }

    #[test]
    fn load_reports_non_finite_and_coincident_sides() {
        let mut order = Vec::new();
        scramble(6, &mut order);
        let good = pts(6, |i| (i as f64, (i * i) as f64));
        let mut bad = good.clone();
        bad[3].y = f64::NAN;
        let mut d = SoaData::default();
        assert!(load(Isa::detect(), &good, &bad, &order, &mut d).is_none());
        let huge = pts(6, |_| (1e308, 1e308));
        assert!(load(Isa::detect(), &huge, &good, &order, &mut d).is_none());
        let same = pts(6, |_| (5.0, 5.0));
        let [s, t] = load(Isa::detect(), &same, &good, &order, &mut d).unwrap();
        assert!(s.is_none() && t.is_some());
    }
}
