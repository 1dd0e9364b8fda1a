//! The estimator's workspace: every buffer a call needs, sized for its data and reused by the
//! next call on the same thread (`estimate.rs` keeps one per thread: fresh N-sized
//! allocations on every call cost page faults once glibc has returned the heap top to the OS).

use super::inliers::Inliers;
use super::isa::Isa;
use super::kernel::{residuals, SoaData};
use super::scorer::Scorer;

/// Every buffer of one estimate.
#[derive(Default)]
pub(crate) struct Workspace {
    /// The loop's data: normalised rows as structure of arrays.
    pub d: SoaData,
    /// PROSAC: the row of each input.
    pub row_of: Vec<usize>,
    /// PROSAC: the row of the match of each rank.
    pub ranked: Vec<usize>,
    /// The loop's, the LO's and the polish's buffers.
    pub scratch: Scratch,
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
    pub mask: Vec<u8>,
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
