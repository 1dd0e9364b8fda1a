//! The loop's copy of the data: the correspondences in a fixed scrambled row order, as
//! structure of arrays, each side normalised (centroid at the origin, RMS distance √2:
//! Hartley's normalisation without a square root per point) — built in two passes: one
//! front to back over the input for each side's moments (which also checks finiteness,
//! measures the scatter's flatness and the destination's bounding box, and brings the input
//! into the cache), then one writing the rows already normalised (`normalise_rows`).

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

    /// The input index of each row, rows in order: the walk `j ← (j + stride) mod n`
    /// (`stride ≤ n`, so one subtraction keeps `j` below `n`).
    pub(crate) fn inputs(self) -> impl Iterator<Item = usize> {
        let Scramble { n, stride } = self;
        let mut j = 0usize;
        (0..n).map(move |_| {
            let i = j;
            j += stride;
            if j >= n {
                j -= n;
            }
            i
        })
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
    src: &[Point2],
    dst: &[Point2],
    order: Scramble,
    d: &mut SoaData,
    rows: &mut Vec<[f64; 4]>,
) -> Option<Loaded> {
    let n = src.len();
    let (ms, md) = (moments(src)?, moments(dst)?);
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
/// Two chains of each sum, even and odd points, added at the end: the adds are
/// latency-bound, and two independent chains halve the pass.
fn moments(p: &[Point2]) -> Option<Moments> {
    let about = [p[0].x, p[0].y];
    let mut m = [Moments::about(about), Moments::about(about)];
    let pairs = p.chunks_exact(2);
    let tail = pairs.remainder();
    for pair in pairs {
        m[0].add(&pair[0]);
        m[1].add(&pair[1]);
    }
    if let [a] = tail {
        m[0].add(a);
    }
    let [a, b] = m;
    let m = Moments {
        p0: about,
        s: [a.s[0] + b.s[0], a.s[1] + b.s[1]],
        q: [a.q[0] + b.q[0], a.q[1] + b.q[1], a.q[2] + b.q[2]],
        lo: [a.lo[0].min(b.lo[0]), a.lo[1].min(b.lo[1])],
        hi: [a.hi[0].max(b.hi[0]), a.hi[1].max(b.hi[1])],
    };
    let finite = m.s.iter().chain(&m.q).all(|v| v.is_finite());
    finite.then_some(m)
}

/// The second pass of [`load`]: row k of the columns and of `rows` ← input `order`'s k-th,
/// normalised (a gather from the input, writing the rows in order).
fn normalise_rows(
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
                let loaded = load(&src, &dst, order, &mut d, &mut rows).unwrap();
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
        assert!(load(&good, &bad, order, &mut d, &mut Vec::new()).is_none());
        // differences (and sums) overflow; the same huge point six times merely coincides
        let huge = pts(6, |i| (if i % 2 == 0 { 1e308 } else { -1e308 }, 1.0));
        assert!(load(&huge, &good, order, &mut d, &mut Vec::new()).is_none());
        let same = pts(6, |_| (5.0, 5.0));
        let [s, t] = load(&same, &good, order, &mut d, &mut Vec::new())
            .unwrap()
            .sides;
        assert!(s.is_none() && t.is_some());
        {
            for k in 0..6 {
                let mut bad = good.clone();
                bad[k].x = f64::INFINITY;
                assert!(
                    load(&good, &bad, order, &mut d, &mut Vec::new()).is_none(),
                    "inf at {k}"
                );
            }
        }
    }
}
