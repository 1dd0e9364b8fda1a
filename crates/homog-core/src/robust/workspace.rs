//! The estimator's workspace: every buffer a call needs, sized for its data and reused by the
//! next call on the same thread (`estimate.rs` keeps one per thread: fresh N-sized
//! allocations on every call cost page faults once glibc has returned the heap top to the OS).
//!
//! Reuse must not pin memory: the buffers take about 180 bytes a row (200 with PROSAC), so one call on 10⁶
//! points would keep 180 MB alive on its thread for good. A workspace that has grown beyond
//! [`KEEP_ROWS`] rows is released after its call ([`Workspace::trim`]); calls up to that size —
//! every image-matching workload — keep their buffers.

use super::inliers::{Inliers, RowBits};
use super::isa::Isa;
use super::kernel::{residuals, SoaData};
use super::scorer::Scorer;

/// Rows a thread's workspace keeps between calls (about 12 MB of buffers); a call on more
/// releases them when it returns.
pub(crate) const KEEP_ROWS: usize = 1 << 16;

/// Every buffer of one estimate.
#[derive(Default)]
pub(crate) struct Workspace {
    /// The loop's data: normalised rows as structure of arrays.
    pub d: SoaData,
    /// PROSAC: the row of each input.
    pub row_of: Vec<usize>,
    /// PROSAC: the row of the match of each rank.
    pub ranked: Vec<usize>,
    /// PROSAC: the ranking's sort keys.
    pub keys: Vec<u64>,
    /// The loop's, the LO's and the polish's buffers.
    pub scratch: Scratch,
}

impl Workspace {
    /// The bytes the buffers hold (their capacity, not their length).
    pub fn capacity_bytes(&self) -> usize {
        let f64s = |v: &Vec<f64>| v.capacity() * 8;
        let inl = |i: &Inliers| {
            [&i.x, &i.y, &i.u, &i.v, &i.w]
                .map(f64s)
                .iter()
                .sum::<usize>()
                + i.mask.capacity_bytes()
        };
        let Workspace {
            d,
            row_of,
            ranked,
            keys,
            scratch: s,
        } = self;
        [&d.x, &d.y, &d.u, &d.v].map(f64s).iter().sum::<usize>()
            + (row_of.capacity() + ranked.capacity()) * 8
            + keys.capacity() * 8
            + s.rows.capacity() * 32
            + f64s(&s.r2)
            + f64s(&s.r2_alt)
            + inl(&s.inl)
            + inl(&s.inl_alt)
            + s.mask.capacity_bytes()
    }

    /// Release every buffer when they are sized for more than [`KEEP_ROWS`] rows (see the
    /// module docs).
    pub fn trim(&mut self) {
        if self.scratch.rows.capacity() > KEEP_ROWS || self.d.x.capacity() > KEEP_ROWS {
            *self = Workspace::default();
        }
    }
}

/// Buffers of the loop, the LO and the polish (besides the data).
#[derive(Default)]
pub(crate) struct Scratch {
    /// The data's rows `(x, y, u, v)` side by side, for the minimal samples' random reads
    /// (a sample touches 4 cache lines instead of 16).
    pub rows: Vec<[f64; 4]>,
    /// Squared residuals of the current model.
    pub r2: Vec<f64>,
    /// Squared residuals of a candidate.
    pub r2_alt: Vec<f64>,
    /// The current model's inliers.
    pub inl: Inliers,
    /// A second inlier set (the LM's band, the previous polish round's).
    pub inl_alt: Inliers,
    /// A row mask (the polish's convergence test).
    pub mask: RowBits,
}

impl Scratch {
    /// Size every buffer for the data `d` (whose [`rows`](Self::rows) `prepare::load` wrote),
    /// reusing the allocations of an earlier run.
    pub fn resize(&mut self, d: &SoaData) {
        let n = d.len();
        debug_assert_eq!(self.rows.len(), n);
        // every entry is written before it is read: no need to clear
        for r in [&mut self.r2, &mut self.r2_alt] {
            r.resize(n, 0.0);
        }
        self.inl.len = 0;
        self.inl_alt.len = 0;
    }

    /// Residuals of `h` into `self.r2`.
    pub fn eval(&mut self, isa: Isa, h: &[f64; 9], d: &SoaData) {
        residuals(isa, h, d, &mut self.r2);
    }

    /// Exchange the current residuals and inliers with the alternate ones.
    pub fn swap_alt(&mut self) {
        std::mem::swap(&mut self.r2, &mut self.r2_alt);
        std::mem::swap(&mut self.inl, &mut self.inl_alt);
    }

    /// Residuals of `h` into `self.r2` and its inliers into `self.inl`; the inlier count.
    pub fn eval_inliers<S: Scorer>(
        &mut self,
        isa: Isa,
        h: &[f64; 9],
        d: &SoaData,
        scorer: S,
    ) -> usize {
        residuals(isa, h, d, &mut self.r2);
        self.inl.compact(isa, d, &self.r2, scorer)
    }
}
