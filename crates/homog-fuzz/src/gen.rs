//! Turning fuzz bytes into numbers that reach the interesting paths: the raw bits of an `f64`
//! (NaN, ±∞, subnormals) only now and then, mostly values on a grid at one scale per problem
//! (10⁻⁷ … 10³⁰⁰), copies of earlier values (duplicates, collinear runs), and points mapped by
//! a homography with a few outliers, so that estimators also succeed and their results get
//! checked.

use arbitrary::Unstructured;
use homog_core::Point2;

/// Scales of a problem's coordinates: tiny, pixel-sized, large, and near overflow.
const SCALES: [f64; 8] = [1e-7, 1e-3, 1.0, 1.0, 100.0, 1e3, 1e7, 1e300];

/// A number source over the fuzz bytes; once they run out every draw is 0.
pub struct Gen<'a> {
    u: Unstructured<'a>,
    scale: f64,
    last: f64,
}

impl<'a> Gen<'a> {
    /// Numbers drawn from `data`, at a scale chosen by its first byte.
    pub fn new(data: &'a [u8]) -> Self {
        let mut u = Unstructured::new(data);
        let scale = SCALES[usize::from(u.arbitrary::<u8>().unwrap_or(0)) % SCALES.len()];
        Gen {
            u,
            scale,
            last: 0.0,
        }
    }

    /// A byte.
    pub fn byte(&mut self) -> u8 {
        self.u.arbitrary().unwrap_or(0)
    }

    /// A bool.
    pub fn flag(&mut self) -> bool {
        self.byte() & 1 == 1
    }

    /// An integer in `0..=max`.
    pub fn upto(&mut self, max: usize) -> usize {
        self.u.int_in_range(0..=max).unwrap_or(0)
    }

    /// A u64.
    pub fn u64(&mut self) -> u64 {
        self.u.arbitrary().unwrap_or(0)
    }

    /// Any f64, from its raw bits.
    pub fn raw(&mut self) -> f64 {
        f64::from_bits(self.u64())
    }

    /// A coordinate: 1 in 16 raw bits, 1 in 8 a repeat of the previous value, else a grid value
    /// `k/16 · scale` with `k` a 16-bit integer.
    pub fn coord(&mut self) -> f64 {
        let kind = self.byte();
        let v = match kind % 16 {
            0 => self.raw(),
            1 | 2 => self.last,
            _ => f64::from(self.u.arbitrary::<i16>().unwrap_or(0)) / 16.0 * self.scale,
        };
        self.last = v;
        v
    }

    /// A point of two coordinates.
    pub fn point(&mut self) -> Point2 {
        Point2::new(self.coord(), self.coord())
    }

    /// A small real (for an H entry, an angle, a radius): raw bits 1 in 16, else
    /// `k/256` with `k` a 16-bit integer.
    pub fn small(&mut self) -> f64 {
        if self.byte().is_multiple_of(16) {
            self.raw()
        } else {
            f64::from(self.u.arbitrary::<i16>().unwrap_or(0)) / 256.0
        }
    }

    /// An option value: one of the edge cases (0, negative, NaN, ±∞, tiny, 1) or a positive
    /// value around `typical`.
    pub fn option(&mut self, typical: f64) -> f64 {
        match self.byte() % 16 {
            0 => 0.0,
            1 => -typical,
            2 => f64::NAN,
            3 => f64::INFINITY,
            4 => f64::NEG_INFINITY,
            5 => f64::MIN_POSITIVE,
            6 => 1.0,
            7 => self.raw(),
            _ => typical * (0.05 + f64::from(self.byte()) / 32.0),
        }
    }

    /// `n` points.
    pub fn points(&mut self, n: usize) -> Vec<Point2> {
        (0..n).map(|_| self.point()).collect()
    }

    /// Row-major 3×3 entries near the identity (small perturbations), or arbitrary ones.
    pub fn matrix_rows(&mut self) -> [[f64; 3]; 3] {
        let near_identity = self.flag();
        std::array::from_fn(|r| {
            std::array::from_fn(|c| {
                let v = self.small();
                if near_identity {
                    let base = if r == c { 1.0 } else { 0.0 };
                    base + v / 64.0 * if r == 2 && c < 2 { 1e-3 } else { 1.0 }
                } else {
                    v
                }
            })
        })
    }
}
