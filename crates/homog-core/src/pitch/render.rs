//! A synthetic broadcast frame (features `synth` and `image`): the pitch seen through a camera
//! homography `H` (pitch metres → image pixels), with ground truth known exactly — for the
//! demo, the tests and the line-snap measurements.
//!
//! What is drawn, per output pixel `p` (image pixels, origin at the centre of the top-left
//! pixel): its ground point `H⁻¹·p` (pitch metres) decides
//! * the grass: mowing stripes across the pitch (bands of constant x, about 5.25 m wide,
//!   alternating two greens), a plain green surround up to 6 m outside the lines, dark stands
//!   beyond it and behind the vanishing line;
//! * the white markings of [`Pitch::markings`], each a band 12 cm wide on the ground (the
//!   spots 22 cm discs), with analytic anti-aliasing: the pixel's coverage of the band is its
//!   box-filter overlap, computed from the pixel's distance to the marking in metres divided
//!   by the local metres-per-pixel along the marking's normal (the Jacobian of `H⁻¹` at `p`),
//!   so a line has its true perspective width, sub-pixel where it is far;
//! * a little noise (a seeded hash per pixel, ±`noise` grey levels, triangular).
//!
//! Then the players (feet exactly at `H·feet`, height 1.8 m at the local image scale) and the
//! ball (22 cm, resting on the ground) are drawn far to near. The same inputs always give the
//! same image.

use image::{Rgb, RgbImage};
use nalgebra::{Matrix2, Matrix3, Vector3};
#[cfg(feature = "rayon")]
use rayon::prelude::*;

use crate::error::{Error, Result};
use crate::homography::Homography;
use crate::pitch::draw::{draw_disc, draw_ellipse};
use crate::pitch::ground::{image_scale_at, Band};
use crate::pitch::Pitch;
use crate::types::Point2;

/// Width of a painted line on the ground (m); Law 1 allows at most 12 cm.
pub const LINE_WIDTH_M: f64 = 0.12;
/// Radius of a painted spot (the centre and penalty marks), m.
pub const SPOT_RADIUS_M: f64 = 0.11;
/// A player's height (m), for the figure's size in the image.
pub const PLAYER_HEIGHT_M: f64 = 1.8;
/// The ball's radius (m).
pub const BALL_RADIUS_M: f64 = 0.11;
/// Largest frame side rendered (px).
pub const MAX_SIDE_PX: u32 = 8192;
/// How far the grass extends beyond the touch- and goal lines (m).
const SURROUND_M: f64 = 6.0;

/// A player to draw: where the feet are on the pitch and the kit's colours.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Figure {
    /// The ground point between the feet (pitch metres).
    pub feet: Point2,
    /// Shirt colour.
    pub shirt: Rgb<u8>,
    /// Shorts colour.
    pub shorts: Rgb<u8>,
}

/// Options of [`render_broadcast_frame`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RenderOptions {
    /// Noise amplitude (grey levels, 0 … 64): each pixel gets a triangular-distributed offset
    /// in `±noise`. Default 4.
    pub noise: f64,
    /// Seed of the noise. Default 0.
    pub seed: u64,
}

impl Default for RenderOptions {
    fn default() -> Self {
        RenderOptions {
            noise: 4.0,
            seed: 0,
        }
    }
}

const GRASS_A: [f32; 3] = [58.0, 128.0, 52.0];
const GRASS_B: [f32; 3] = [72.0, 146.0, 62.0];
const SURROUND: [f32; 3] = [54.0, 118.0, 50.0];
const STANDS: [f32; 3] = [46.0, 48.0, 58.0];
const PAINT: [f32; 3] = [236.0, 238.0, 232.0];
const SKIN: Rgb<u8> = Rgb([214, 165, 120]);
const BALL: Rgb<u8> = Rgb([248, 248, 244]);

/// Fraction of a pixel (a unit box across the band) covered by a band of half-width `half`
/// whose centre is `dist` away, both in pixels.
fn box_coverage(dist: f64, half: f64) -> f64 {
    ((dist + 0.5).min(half) - (dist - 0.5).max(-half)).clamp(0.0, 1.0)
}

/// A uniform value in `[0, 1)` from a pixel and a seed (splitmix64 finaliser).
fn hash01(x: u32, y: u32, seed: u64) -> f64 {
    let mut z = (u64::from(x) << 32 | u64::from(y))
        .wrapping_add(seed.wrapping_mul(0x9E37_79B9_7F4A_7C15))
        .wrapping_add(0x9E37_79B9_7F4A_7C15);
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^= z >> 31;
    (z >> 11) as f64 / (1u64 << 53) as f64
}

/// `H⁻¹`, signed so that pixels showing the ground in front of the camera have a positive
/// homogeneous coordinate (the pitch centre's sign).
fn signed_inverse(h: &Homography, pitch: &Pitch) -> Result<Matrix3<f64>> {
    let m = h.matrix();
    let inv = m.try_inverse().ok_or(Error::Numerical {
        stage: "render: inverse of H",
    })?;
    let w = (m * Vector3::new(0.5 * pitch.length(), 0.5 * pitch.width(), 1.0)).z;
    Ok(if w < 0.0 { -inv } else { inv })
}

/// Render a synthetic broadcast frame of `width × height` pixels: the pitch through
/// `pitch_to_image` (`x_img ~ H · x_pitch`), the players and the ball (see the module docs).
/// Deterministic: the same inputs give the same image.
///
/// Errors: [`Error::InvalidInput`] for a zero or larger than [`MAX_SIDE_PX`] side, a
/// non-finite figure or ball position, or a noise outside `0 … 64`; [`Error::Numerical`] when
/// `H` cannot be inverted numerically.
///
/// ```
/// use homog_core::pitch::render::{render_broadcast_frame, RenderOptions};
/// use homog_core::pitch::Pitch;
/// use homog_core::Homography;
/// // A top-down view at 10 px/m: pitch (x, y) → image (10·x + 20, 700 − 10·y).
/// let h = Homography::from_rows([[10.0, 0.0, 20.0], [0.0, -10.0, 700.0], [0.0, 0.0, 1.0]]).unwrap();
/// let img = render_broadcast_frame(&Pitch::default(), &h, 1100, 720, &[], None, &RenderOptions::default()).unwrap();
/// let on_halfway_line = img.get_pixel(545, 360).0;   // x = 52.5 m
/// let on_grass = img.get_pixel(540, 360).0;          // x = 52 m
/// assert!(on_halfway_line[0] > 200 && on_grass[0] < 100);
/// ```
pub fn render_broadcast_frame(
    pitch: &Pitch,
    pitch_to_image: &Homography,
    width: u32,
    height: u32,
    players: &[Figure],
    ball: Option<Point2>,
    options: &RenderOptions,
) -> Result<RgbImage> {
    if width == 0 || height == 0 || width > MAX_SIDE_PX || height > MAX_SIDE_PX {
        return Err(Error::InvalidInput {
            what: "frame size",
            reason: format!("each side must be 1 … {MAX_SIDE_PX} px, got {width}×{height}"),
        });
    }
    if !(0.0..=64.0).contains(&options.noise) {
        return Err(Error::InvalidInput {
            what: "noise",
            reason: format!("must be 0 … 64 grey levels, got {}", options.noise),
        });
    }
    for (i, f) in players.iter().enumerate() {
        if !(f.feet.x.is_finite() && f.feet.y.is_finite()) {
            return Err(Error::InvalidInput {
                what: "player position",
                reason: format!("player {i} has a non-finite position"),
            });
        }
    }
    if let Some(b) = ball {
        if !(b.x.is_finite() && b.y.is_finite()) {
            return Err(Error::InvalidInput {
                what: "ball position",
                reason: "non-finite".into(),
            });
        }
    }
    let inv = signed_inverse(pitch_to_image, pitch)?;
    let bands: Vec<Band> = pitch
        .markings()
        .iter()
        .map(|m| Band::new(&m.marking, 0.5 * LINE_WIDTH_M, SPOT_RADIUS_M))
        .collect();
    let ground = Ground {
        inv,
        bands,
        length: pitch.length(),
        width: pitch.width(),
        stripe: pitch.length() / (pitch.length() / 5.25).round().max(1.0),
        noise: options.noise,
        seed: options.seed,
    };
    let mut img = RgbImage::new(width, height);
    let row_len = width as usize * 3;
    let rows = img.as_mut();
    #[cfg(feature = "rayon")]
    let iter = rows.par_chunks_mut(row_len);
    #[cfg(not(feature = "rayon"))]
    let iter = rows.chunks_mut(row_len);
    iter.enumerate()
        .for_each(|(y, row)| ground.render_row(y as u32, row));

    // Figures far to near (the nearer one hides the farther one).
    let mut order: Vec<(f64, Figure)> = players
        .iter()
        .filter_map(|f| pitch_to_image.try_map(f.feet).map(|p| (p.y, *f)))
        .collect();
    order.sort_by(|a, b| a.0.total_cmp(&b.0));
    for (_, f) in order {
        draw_figure(&mut img, pitch_to_image, &f);
    }
    if let Some(b) = ball {
        if let (Some(p), Some(s)) = (pitch_to_image.try_map(b), image_scale_at(pitch_to_image, b)) {
            let r = BALL_RADIUS_M * s;
            draw_disc(&mut img, Point2::new(p.x, p.y - r), r.max(1.0), BALL);
        }
    }
    Ok(img)
}

fn draw_figure(img: &mut RgbImage, h: &Homography, f: &Figure) {
    let (Some(p), Some(s)) = (h.try_map(f.feet), image_scale_at(h, f.feet)) else {
        return;
    };
    let t = PLAYER_HEIGHT_M * s;
    let at = |up: f64| Point2::new(p.x, p.y - up * t);
    let socks = Rgb([f.shorts.0[0] / 2, f.shorts.0[1] / 2, f.shorts.0[2] / 2]);
    draw_ellipse(img, at(0.01), 0.12 * t, 0.025 * t, Rgb([36, 80, 34])); // shadow
    draw_ellipse(img, at(0.24), 0.07 * t, 0.24 * t, socks); // legs, touching the ground at p
    draw_ellipse(img, at(0.47), 0.1 * t, 0.09 * t, f.shorts);
    draw_ellipse(img, at(0.65), 0.12 * t, 0.16 * t, f.shirt);
    draw_disc(img, at(0.88), 0.065 * t, SKIN);
}

/// Everything the per-pixel ground pass needs.
struct Ground {
    inv: Matrix3<f64>,
    bands: Vec<Band>,
    length: f64,
    width: f64,
    stripe: f64,
    noise: f64,
    seed: u64,
}

impl Ground {
    fn render_row(&self, y: u32, row: &mut [u8]) {
        let m = &self.inv;
        let v = f64::from(y);
        let w_min = 1e-12 * m.row(2).abs().sum();
        for (x, px) in row.chunks_exact_mut(3).enumerate() {
            let u = x as f64;
            let qz = m[(2, 0)] * u + m[(2, 1)] * v + m[(2, 2)];
            let mut c = if qz > w_min {
                let gx = (m[(0, 0)] * u + m[(0, 1)] * v + m[(0, 2)]) / qz;
                let gy = (m[(1, 0)] * u + m[(1, 1)] * v + m[(1, 2)]) / qz;
                // Jacobian of the image → pitch map at this pixel (m per px).
                let j = Matrix2::new(
                    (m[(0, 0)] - gx * m[(2, 0)]) / qz,
                    (m[(0, 1)] - gx * m[(2, 1)]) / qz,
                    (m[(1, 0)] - gy * m[(2, 0)]) / qz,
                    (m[(1, 1)] - gy * m[(2, 1)]) / qz,
                );
                self.ground_colour(Point2::new(gx, gy), &j)
            } else {
                STANDS
            };
            let n = self.noise
                * (hash01(x as u32, y, self.seed) + hash01(y, x as u32, !self.seed) - 1.0);
            for (k, out) in px.iter_mut().enumerate() {
                c[k] += n as f32;
                *out = c[k].round().clamp(0.0, 255.0) as u8;
            }
        }
    }

    fn ground_colour(&self, p: Point2, j: &Matrix2<f64>) -> [f32; 3] {
        let (l, w) = (self.length, self.width);
        let inside_surround =
            p.x > -SURROUND_M && p.x < l + SURROUND_M && p.y > -SURROUND_M && p.y < w + SURROUND_M;
        if !inside_surround {
            return STANDS;
        }
        let mut base = if p.x >= 0.0 && p.x <= l && p.y >= 0.0 && p.y <= w {
            // Mowing stripes: bands of constant x, anti-aliased across their boundaries.
            let k = (p.x / self.stripe).floor();
            let frac = p.x / self.stripe - k;
            let to_edge_m = frac.min(1.0 - frac) * self.stripe;
            let m_per_px = (j[(0, 0)].powi(2) + j[(0, 1)].powi(2)).sqrt().max(1e-12);
            let own = (0.5 + to_edge_m / m_per_px).min(1.0) as f32;
            let (a, b) = if (k as i64).rem_euclid(2) == 0 {
                (GRASS_A, GRASS_B)
            } else {
                (GRASS_B, GRASS_A)
            };
            [
                a[0] * own + b[0] * (1.0 - own),
                a[1] * own + b[1] * (1.0 - own),
                a[2] * own + b[2] * (1.0 - own),
            ]
        } else {
            SURROUND
        };
        // The markings: the largest coverage of any band.
        let reach = 0.5 * j.norm() + SPOT_RADIUS_M;
        let mut cover = 0.0f64;
        for b in &self.bands {
            if p.x < b.lo.x - reach
                || p.x > b.hi.x + reach
                || p.y < b.lo.y - reach
                || p.y > b.hi.y + reach
            {
                continue;
            }
            let (d, n) = b.distance(p);
            if d - b.half_width > reach {
                continue;
            }
            // Metres per pixel along the band's normal: |Jᵀ n|.
            let g = (j.transpose() * n).norm().max(1e-12);
            cover = cover.max(box_coverage(d / g, b.half_width / g));
            if cover >= 1.0 {
                break;
            }
        }
        let c = cover as f32;
        for k in 0..3 {
            base[k] = base[k] * (1.0 - c) + PAINT[k] * c;
        }
        base
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn box_coverage_is_the_overlap() {
        assert_eq!(box_coverage(0.0, 2.0), 1.0);
        assert_eq!(box_coverage(0.0, 0.25), 0.5);
        assert!((box_coverage(2.0, 2.0) - 0.5).abs() < 1e-12);
        assert_eq!(box_coverage(3.0, 2.0), 0.0);
    }

    #[test]
    fn bad_sizes_and_positions_are_errors() {
        let h = Homography::identity();
        let p = Pitch::default();
        let o = RenderOptions::default();
        assert!(matches!(
            render_broadcast_frame(&p, &h, 0, 10, &[], None, &o),
            Err(Error::InvalidInput { .. })
        ));
        let bad = Figure {
            feet: Point2::new(f64::NAN, 1.0),
            shirt: Rgb([1, 2, 3]),
            shorts: Rgb([1, 2, 3]),
        };
        assert!(render_broadcast_frame(&p, &h, 10, 10, &[bad], None, &o).is_err());
    }
}
