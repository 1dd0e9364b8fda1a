//! PROSAC's ranking: the data ordered by quality, best first, ties by input index.
//!
//! A least-significant-digit radix sort: each datum becomes one `u64`, an order-preserving
//! 32-bit key of its quality rounded to `f32` above its index, sorted by counting passes over
//! the key's bytes (skipping the bytes every key shares). Rounding is monotone, so only data
//! whose qualities round to the same `f32` can be out of order; each such run is then ordered
//! exactly. A comparison sort of random qualities mispredicts about one branch per comparison,
//! and on a few thousand matches that cost more than the robust loop itself.

/// The key of quality `q` whose ascending order is the descending order of `q as f32`: the
/// IEEE bits made order-preserving as unsigned (negatives flipped, positives given the sign
/// bit), then complemented.
#[inline]
fn descending_key(q: f64) -> u32 {
    let b = (q as f32).to_bits();
    let ascending = if b >> 31 == 1 { !b } else { b | (1 << 31) };
    !ascending
}

/// Whether rank `i` comes before rank `j` by exact quality (higher first), then index.
#[inline]
fn exact_order(q: &[f64], i: usize, j: usize) -> std::cmp::Ordering {
    q[j].total_cmp(&q[i]).then(i.cmp(&j))
}

/// `out[r]` ← the index into `q` of rank `r`: the highest quality first, equal qualities in
/// index order (the order `sort_by(|i, j| q[j].total_cmp(&q[i]).then(i.cmp(j)))` gives).
/// `buf` is scratch, grown to `2 · q.len()` items.
pub(crate) fn rank_by_quality(q: &[f64], out: &mut Vec<usize>, buf: &mut Vec<u64>) {
    let n = q.len();
    out.clear();
    if u32::try_from(n).is_err() {
        // more data than a 32-bit index holds: the comparison sort
        out.extend(0..n);
        out.sort_unstable_by(|&i, &j| exact_order(q, i, j));
        return;
    }
    buf.clear();
    buf.resize(2 * n, 0);
    let (mut src, mut dst) = buf.split_at_mut(n);
    // key above the index: equal keys keep index order (LSD is stable)
    let mut counts = [[0usize; 256]; 4];
    for (i, (slot, &v)) in src.iter_mut().zip(q).enumerate() {
        let k = descending_key(v);
        *slot = (u64::from(k) << 32) | i as u64;
        for (d, c) in counts.iter_mut().enumerate() {
            c[((k >> (8 * d)) & 0xff) as usize] += 1;
        }
    }
    for (d, c) in counts.iter_mut().enumerate() {
        if c.contains(&n) {
            continue; // every key has the same byte here
        }
        let mut start = 0usize;
        for x in c.iter_mut() {
            let k = *x;
            *x = start;
            start += k;
        }
        let shift = 32 + 8 * d;
        for &item in src.iter() {
            let b = ((item >> shift) & 0xff) as usize;
            dst[c[b]] = item;
            c[b] += 1;
        }
        std::mem::swap(&mut src, &mut dst);
    }
    out.extend(src.iter().map(|&item| (item & 0xffff_ffff) as usize));
    // runs of equal rounded keys: order them exactly
    let mut a = 0;
    while a < n {
        let key = src[a] >> 32;
        let mut b = a + 1;
        while b < n && src[b] >> 32 == key {
            b += 1;
        }
        if b - a > 1 {
            out[a..b].sort_unstable_by(|&i, &j| exact_order(q, i, j));
        }
        a = b;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn reference(q: &[f64]) -> Vec<usize> {
        let mut r: Vec<usize> = (0..q.len()).collect();
        r.sort_by(|&i, &j| exact_order(q, i, j));
        r
    }

    #[test]
    fn ranks_as_the_comparison_sort_does() {
        let mut rng = super::super::Rng::new(4);
        let (mut out, mut buf) = (Vec::new(), Vec::new());
        let cases: Vec<Vec<f64>> = vec![
            (0..1000).map(|_| rng.below(1 << 20) as f64 / 7.0).collect(),
            (0..300).map(|_| -(rng.below(5) as f64)).collect(), // many ties, negatives
            // distinct in f64, equal in f32: the exact pass decides
            (0..300)
                .map(|_| 1.0 + rng.below(1000) as f64 * 1e-12)
                .collect(),
            (0..50).map(|i| (f64::from(i) - 25.0) * 1e-300).collect(), // below f32's range, ±0
            vec![
                0.0,
                -0.0,
                f64::INFINITY,
                f64::NEG_INFINITY,
                1.0,
                -1.0,
                0.0,
                1e300,
                -1e300,
            ],
            vec![3.0; 17],
            (0..200).map(|i| -f64::from(i)).collect(), // already ranked
            vec![],
        ];
        for q in cases {
            rank_by_quality(&q, &mut out, &mut buf);
            assert_eq!(out, reference(&q), "{q:?}");
        }
    }
}
