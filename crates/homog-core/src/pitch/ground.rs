//! Ground geometry shared by the frame renderer and the line snap: a marking as a band of
//! given half-width on the pitch (distance and normal of a ground point to its centre line),
//! and the local image scale of `H` (pitch metres → image pixels).

use nalgebra::{Matrix2, Vector2, Vector3};

use crate::homography::Homography;
use crate::pitch::Marking;
use crate::types::Point2;

/// One marking as a band on the ground: its centre line and half-width (m), with a bounding
/// box for a quick rejection.
#[derive(Debug, Clone, Copy)]
// The renderer (feature `synth`) reads the half-width and the box; the snap only the shape.
#[cfg_attr(not(feature = "synth"), allow(dead_code))]
pub(crate) struct Band {
    pub(crate) shape: Shape,
    pub(crate) half_width: f64,
    pub(crate) lo: Point2,
    pub(crate) hi: Point2,
}

#[derive(Debug, Clone, Copy)]
pub(crate) enum Shape {
    Segment {
        a: Point2,
        b: Point2,
    },
    Arc {
        c: Point2,
        r: f64,
        start: f64,
        end: f64,
    },
}

impl Band {
    pub(crate) fn new(m: &Marking, half_width: f64, spot_radius: f64) -> Band {
        let half = half_width;
        let (shape, half_width, lo, hi) = match *m {
            Marking::Segment { from, to } => (
                Shape::Segment { a: from, b: to },
                half,
                Point2::new(from.x.min(to.x), from.y.min(to.y)),
                Point2::new(from.x.max(to.x), from.y.max(to.y)),
            ),
            Marking::Spot { centre } => (
                Shape::Segment {
                    a: centre,
                    b: centre,
                },
                spot_radius,
                centre,
                centre,
            ),
            Marking::Arc {
                centre,
                radius,
                start,
                end,
            } => (
                Shape::Arc {
                    c: centre,
                    r: radius,
                    start,
                    end,
                },
                half,
                Point2::new(centre.x - radius, centre.y - radius),
                Point2::new(centre.x + radius, centre.y + radius),
            ),
        };
        Band {
            shape,
            half_width,
            lo,
            hi,
        }
    }

    /// Distance (m) from `p` to the band's centre line and the unit normal (the gradient of
    /// that distance) at `p`.
    pub(crate) fn distance(&self, p: Point2) -> (f64, Vector2<f64>) {
        match self.shape {
            Shape::Segment { a, b } => {
                let d = b - a;
                let l2 = d.norm_squared();
                let t = if l2 > 0.0 {
                    ((p - a).dot(&d) / l2).clamp(0.0, 1.0)
                } else {
                    0.0
                };
                let q = p - (a + d * t);
                let dist = q.norm();
                let n = if dist > 1e-12 {
                    q / dist
                } else if l2 > 0.0 {
                    Vector2::new(-d.y, d.x) / l2.sqrt()
                } else {
                    Vector2::new(1.0, 0.0)
                };
                (dist, n)
            }
            Shape::Arc { c, r, start, end } => {
                let q = p - c;
                let rho = q.norm();
                let theta = start + (q.y.atan2(q.x) - start).rem_euclid(std::f64::consts::TAU);
                if theta <= end && rho > 1e-12 {
                    ((rho - r).abs(), q / rho * (rho - r).signum())
                } else {
                    let e0 = c + Vector2::new(start.cos(), start.sin()) * r;
                    let e1 = c + Vector2::new(end.cos(), end.sin()) * r;
                    let (d0, d1) = ((p - e0).norm(), (p - e1).norm());
                    let (dist, e) = if d0 <= d1 { (d0, e0) } else { (d1, e1) };
                    let n = if dist > 1e-12 {
                        (p - e) / dist
                    } else {
                        Vector2::new(1.0, 0.0)
                    };
                    (dist, n)
                }
            }
        }
    }
}

/// The Jacobian of `H` (pitch → image) at the pitch point `p` (px per m), or `None` where
/// `p` is on the vanishing line.
pub(crate) fn jacobian_at(h: &Homography, p: Point2) -> Option<Matrix2<f64>> {
    let m = h.matrix();
    let q = m * Vector3::new(p.x, p.y, 1.0);
    if !(q.z.abs() > 1e-12) {
        return None;
    }
    let (u, v) = (q.x / q.z, q.y / q.z);
    let j = Matrix2::new(
        (m[(0, 0)] - u * m[(2, 0)]) / q.z,
        (m[(0, 1)] - u * m[(2, 1)]) / q.z,
        (m[(1, 0)] - v * m[(2, 0)]) / q.z,
        (m[(1, 1)] - v * m[(2, 1)]) / q.z,
    );
    j.iter().all(|x| x.is_finite()).then_some(j)
}

/// Pixels per metre on the ground at `p` in the least foreshortened direction: the largest
/// singular value of the Jacobian of `H` at `p` (what a vertical metre at that depth roughly
/// measures in the image of a camera without roll). `None` where `H` is singular there.
pub(crate) fn image_scale_at(h: &Homography, p: Point2) -> Option<f64> {
    let s = jacobian_at(h, p)?.singular_values().max();
    (s.is_finite() && s > 0.0).then_some(s)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn arc_distance_inside_and_beyond_the_ends() {
        let b = Band::new(
            &Marking::Arc {
                centre: Point2::new(0.0, 0.0),
                radius: 10.0,
                start: -0.5,
                end: 0.5,
            },
            0.06,
            0.11,
        );
        let (d, n) = b.distance(Point2::new(12.0, 0.0));
        assert!((d - 2.0).abs() < 1e-12 && (n.x - 1.0).abs() < 1e-12);
        let (d, _) = b.distance(Point2::new(-10.0, 0.0));
        assert!(
            (d - (Point2::new(-10.0, 0.0) - Point2::new(10.0 * 0.5f64.cos(), 10.0 * 0.5f64.sin()))
                .norm())
            .abs()
                < 1e-9
        );
    }

    #[test]
    fn scale_of_a_similarity_is_its_factor() {
        let h =
            Homography::from_rows([[0.0, -3.0, 7.0], [3.0, 0.0, 1.0], [0.0, 0.0, 1.0]]).unwrap();
        assert!((image_scale_at(&h, Point2::new(4.0, 5.0)).unwrap() - 3.0).abs() < 1e-12);
    }
}
