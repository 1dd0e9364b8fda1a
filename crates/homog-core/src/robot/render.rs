//! A synthetic image of cylindrical robots on a textured floor, seen by a pinhole camera of
//! known pose, with the true rim conics as ground truth (features `synth` and `image`).
//!
//! The scene, in the world frame of the module conventions (mm, Z up, `Z = 0` the plane of the
//! robots' top rims, the floor at `Z = −robot_height_mm`):
//! * each robot is a cylinder of radius `radius_mm` standing on the floor with its top rim
//!   centred at a given `(X, Y)` on `Z = 0`; a bright top plate and a darker body side
//!   (Lambert-like shading around the cylinder, so the side is not uniform);
//! * the floor is a checkerboard of `checker_mm` squares (two dark albedos), so the floor is
//!   textured, not flat;
//! * the lighting varies across the image: the exposure times a linear gradient,
//!   `gain(u, v) = exposure·(1 + g_u·(u/W − ½) + g_v·(v/H − ½))`, so that no fixed threshold
//!   suits every image;
//! * a pixel is the mean of `supersampling × supersampling` rays wherever a surface or checker
//!   edge crosses it (one ray at its centre elsewhere), then Gaussian noise of `noise_sigma`
//!   grey levels (0–255) is added with a seeded generator: the same scene gives the same image.
//!
//! The image is RGB (the plate white, the body blue-grey, the floor beige-grey; their luma is
//! the grey level described above).

use image::{Rgb, RgbImage};
use nalgebra::{Matrix3, Vector3};

use super::{CameraPose, Intrinsics};
use crate::error::{Error, Result};
use crate::robust::Rng;
use crate::synth::gauss_pair;

/// A synthetic robot scene (see the module docs). [`RobotScene::new`] fills in the defaults.
#[derive(Debug, Clone, PartialEq)]
pub struct RobotScene {
    /// Camera intrinsics (pixels).
    pub intrinsics: Intrinsics,
    /// Camera pose relative to the rim plane `Z = 0` (mm, rad).
    pub pose: CameraPose,
    /// Image width in pixels (default 640).
    pub width: u32,
    /// Image height in pixels (default 480).
    pub height: u32,
    /// Robot radius in mm.
    pub radius_mm: f64,
    /// Robot height in mm (the floor is at `Z = −robot_height_mm`; ≥ 0).
    pub robot_height_mm: f64,
    /// Rim centres `(X, Y)` on `Z = 0`, in mm (usually one robot; several to test refusals).
    pub robots_mm: Vec<[f64; 2]>,
    /// Side of the floor's checker squares in mm (default 250).
    pub checker_mm: f64,
    /// Overall exposure (default 1.0; the plate's grey level is about `0.9·255·exposure`).
    pub exposure: f64,
    /// Relative gain change across the image width and height, `[g_u, g_v]` (default
    /// `[0.35, 0.2]`).
    pub light_gradient: [f64; 2],
    /// Standard deviation of the added Gaussian noise, in grey levels 0–255 (default 2).
    pub noise_sigma: f64,
    /// Rays per pixel side on edge pixels (default 4: 4×4 rays).
    pub supersampling: u32,
    /// Seed of the noise.
    pub seed: u64,
}

/// A rendered scene and its ground truth.
#[derive(Debug, Clone)]
pub struct RenderedScene {
    /// The image (RGB, 8 bits).
    pub image: RgbImage,
    /// The true image conic of each robot's top rim (same order as [`RobotScene::robots_mm`];
    /// `‖C‖_F = 1`, `pᵀCp = 0` on the rim).
    pub rim_conics: Vec<Matrix3<f64>>,
}

/// Grey albedos and tints of the scene's surfaces.
const PLATE_ALBEDO: f64 = 0.9;
const BODY_ALBEDO: f64 = 0.2;
const FLOOR_ALBEDO: [f64; 2] = [0.14, 0.24];
const BEYOND_HORIZON: f64 = 0.18;
const PLATE_TINT: [f64; 3] = [1.0, 1.0, 1.0];
const BODY_TINT: [f64; 3] = [0.85, 1.0, 1.25];
const FLOOR_TINT: [f64; 3] = [1.15, 1.0, 0.8];

impl RobotScene {
    /// A 640×480 scene of one robot at `robot_mm` with the default floor, lighting and noise.
    ///
    /// ```
    /// use homog_core::robot::{render::RobotScene, CameraPose, Intrinsics};
    /// let k = Intrinsics::new(500.0, 320.0, 240.0).unwrap();
    /// let pose = CameraPose::from_angles(1500.0, 0.5, 0.0, 0.0, [0.0, -1200.0]).unwrap();
    /// let scene = RobotScene::new(k, pose, 150.0, 240.0, [0.0, 0.0]);
    /// let r = scene.render().unwrap();
    /// assert_eq!((r.image.width(), r.image.height()), (640, 480));
    /// ```
    pub fn new(
        intrinsics: Intrinsics,
        pose: CameraPose,
        radius_mm: f64,
        robot_height_mm: f64,
        robot_mm: [f64; 2],
    ) -> RobotScene {
        RobotScene {
            intrinsics,
            pose,
            width: 640,
            height: 480,
            radius_mm,
            robot_height_mm,
            robots_mm: vec![robot_mm],
            checker_mm: 250.0,
            exposure: 1.0,
            light_gradient: [0.35, 0.2],
            noise_sigma: 2.0,
            supersampling: 4,
            seed: 1,
        }
    }

    /// Render the scene (see the module docs).
    ///
    /// Errors: [`Error::InvalidInput`] for a non-positive size, radius, checker size, exposure
    /// or supersampling, a negative robot height or noise, a robot whose rim does not image to
    /// an ellipse, or a camera below the rim plane.
    ///
    /// ```
    /// use homog_core::robot::{render::RobotScene, CameraPose, Intrinsics, Ellipse};
    /// let k = Intrinsics::new(500.0, 320.0, 240.0).unwrap();
    /// let pose = CameraPose::from_angles(1500.0, 0.0, 0.0, 0.0, [0.0, 0.0]).unwrap();
    /// let r = RobotScene::new(k, pose, 150.0, 240.0, [0.0, 0.0]).render().unwrap();
    /// // Looking straight down at the robot: its rim is a circle of f·R/H = 50 px at the centre.
    /// let e = Ellipse::from_conic(&r.rim_conics[0]).unwrap();
    /// assert!((e.axes[0] - 50.0).abs() < 1e-9 && (e.center.x - 320.0).abs() < 1e-9);
    /// assert!(r.image.get_pixel(320, 240).0[0] > 200); // the bright plate
    /// ```
    pub fn render(&self) -> Result<RenderedScene> {
        self.validate()?;
        let rim_conics = self
            .robots_mm
            .iter()
            .map(|c| self.pose.circle_conic(&self.intrinsics, *c, self.radius_mm))
            .collect::<Result<Vec<_>>>()?;
        let (w, h) = (self.width as usize, self.height as usize);
        let tracer = Tracer::new(self);
        // Surface labels at the pixel corners (u − ½, v − ½): a pixel whose four corners agree
        // is rendered with one ray, any other with supersampling² rays.
        let labels: Vec<u32> = (0..=h)
            .flat_map(|j| (0..=w).map(move |i| (i, j)))
            .map(|(i, j)| tracer.label(i as f64 - 0.5, j as f64 - 0.5))
            .collect();
        let s = self.supersampling as usize;
        let mut rng = Rng::new(self.seed ^ 0x0B07_5CE7E);
        let mut uni = move |a: f64, b: f64| {
            a + (b - a) * ((rng.next_u64() >> 11) as f64 / (1u64 << 53) as f64)
        };
        let mut img = RgbImage::new(self.width, self.height);
        for j in 0..h {
            for i in 0..w {
                let l00 = labels[j * (w + 1) + i];
                let uniform = l00 == labels[j * (w + 1) + i + 1]
                    && l00 == labels[(j + 1) * (w + 1) + i]
                    && l00 == labels[(j + 1) * (w + 1) + i + 1];
                let mut rgb = [0.0f64; 3];
                if uniform {
                    rgb = tracer.shade(i as f64, j as f64);
                } else {
                    for a in 0..s {
                        for b in 0..s {
                            let du = (a as f64 + 0.5) / s as f64 - 0.5;
                            let dv = (b as f64 + 0.5) / s as f64 - 0.5;
                            let c = tracer.shade(i as f64 + du, j as f64 + dv);
                            for k in 0..3 {
                                rgb[k] += c[k];
                            }
                        }
                    }
                    let n = (s * s) as f64;
                    for v in &mut rgb {
                        *v /= n;
                    }
                }
                let gain = self.exposure
                    * (1.0
                        + self.light_gradient[0] * (i as f64 / w as f64 - 0.5)
                        + self.light_gradient[1] * (j as f64 / h as f64 - 0.5));
                let (n1, n2) = gauss_pair(&mut uni);
                let (n3, _) = gauss_pair(&mut uni);
                let noise = [n1, n2, n3];
                let mut px = [0u8; 3];
                for k in 0..3 {
                    let v = 255.0 * gain * rgb[k] + self.noise_sigma * noise[k];
                    px[k] = v.round().clamp(0.0, 255.0) as u8;
                }
                img.put_pixel(i as u32, j as u32, Rgb(px));
            }
        }
        Ok(RenderedScene {
            image: img,
            rim_conics,
        })
    }

    fn validate(&self) -> Result<()> {
        let bad = |what: &'static str, reason: String| Err(Error::InvalidInput { what, reason });
        if self.width == 0 || self.height == 0 {
            return bad("size", format!("{}×{} is empty", self.width, self.height));
        }
        if u64::from(self.width) * u64::from(self.height) > 100_000_000 {
            return bad("size", "more than 100 megapixels".into());
        }
        super::check_robot_size(self.radius_mm, self.robot_height_mm)?;
        if !(self.checker_mm > 0.0 && self.checker_mm.is_finite()) {
            return bad(
                "checker_mm",
                format!("must be positive, got {}", self.checker_mm),
            );
        }
        if !(self.exposure > 0.0 && self.exposure.is_finite()) {
            return bad(
                "exposure",
                format!("must be positive, got {}", self.exposure),
            );
        }
        if !(self.noise_sigma >= 0.0 && self.noise_sigma.is_finite()) {
            return bad(
                "noise_sigma",
                format!("must be ≥ 0, got {}", self.noise_sigma),
            );
        }
        if !self.light_gradient.iter().all(|g| g.is_finite()) {
            return bad("light_gradient", "must be finite".into());
        }
        if self.supersampling == 0 || self.supersampling > 16 {
            return bad(
                "supersampling",
                format!("must be 1 … 16, got {}", self.supersampling),
            );
        }
        if self.robots_mm.iter().flatten().any(|v| !v.is_finite()) {
            return bad("robots_mm", "robot positions must be finite".into());
        }
        self.intrinsics.validate()
    }
}

/// Ray casting through the scene.
struct Tracer<'a> {
    scene: &'a RobotScene,
    /// Maps a pixel `(u, v, 1)` to a world ray direction: `R_wcᵀ·K⁻¹`.
    pixel_to_ray: Matrix3<f64>,
    centre: Vector3<f64>,
    /// Unit direction (in the floor plane) the body side is lit from.
    light: [f64; 2],
}

/// What a ray hits.
enum Hit {
    Plate,
    Body { robot: usize, at: Vector3<f64> },
    Floor { at: Vector3<f64> },
    Sky,
}

impl<'a> Tracer<'a> {
    fn new(scene: &'a RobotScene) -> Self {
        Tracer {
            scene,
            pixel_to_ray: scene.pose.r_wc.transpose() * scene.intrinsics.inverse_matrix(),
            centre: scene.pose.centre_mm(),
            light: [0.6, 0.8],
        }
    }

    fn trace(&self, u: f64, v: f64) -> (Hit, usize) {
        let d = self.pixel_to_ray * Vector3::new(u, v, 1.0);
        let c = self.centre;
        let r = self.scene.radius_mm;
        let mut best_t = f64::INFINITY;
        let mut best = (Hit::Sky, 0usize);
        if d.z < 0.0 {
            // The rim plane Z = 0 (plates).
            let t = -c.z / d.z;
            let p = c + d * t;
            for (i, q) in self.scene.robots_mm.iter().enumerate() {
                if (p.x - q[0]).powi(2) + (p.y - q[1]).powi(2) <= r * r && t < best_t {
                    best_t = t;
                    best = (Hit::Plate, i);
                }
            }
        }
        // The body sides: |(C + t·d)_XY − q| = R with −h ≤ Z ≤ 0, entering root.
        let a = d.x * d.x + d.y * d.y;
        if a > 0.0 {
            for (i, q) in self.scene.robots_mm.iter().enumerate() {
                let (ox, oy) = (c.x - q[0], c.y - q[1]);
                let b = ox * d.x + oy * d.y;
                let cc = ox * ox + oy * oy - r * r;
                let disc = b * b - a * cc;
                if disc < 0.0 {
                    continue;
                }
                let t = (-b - disc.sqrt()) / a;
                if t > 0.0 && t < best_t {
                    let p = c + d * t;
                    if p.z <= 0.0 && p.z >= -self.scene.robot_height_mm {
                        best_t = t;
                        best = (Hit::Body { robot: i, at: p }, i);
                    }
                }
            }
        }
        if d.z < 0.0 {
            let t = (-self.scene.robot_height_mm - c.z) / d.z;
            if t < best_t {
                best = (Hit::Floor { at: c + d * t }, 0);
            }
        }
        best
    }

    /// A label that changes across every edge: surface kind, robot, checker square parity.
    fn label(&self, u: f64, v: f64) -> u32 {
        match self.trace(u, v) {
            (Hit::Plate, i) => 4 + 2 * i as u32,
            (Hit::Body { .. }, i) => 5 + 2 * i as u32,
            (Hit::Floor { at }, _) => self.checker(at) as u32,
            (Hit::Sky, _) => 2,
        }
    }

    fn checker(&self, at: Vector3<f64>) -> usize {
        let s = self.scene.checker_mm;
        ((at.x / s).floor() as i64 + (at.y / s).floor() as i64).rem_euclid(2) as usize
    }

    /// The RGB radiance (before the lighting gain) seen at pixel `(u, v)`.
    fn shade(&self, u: f64, v: f64) -> [f64; 3] {
        let (grey, tint) = match self.trace(u, v).0 {
            Hit::Plate => (PLATE_ALBEDO, PLATE_TINT),
            Hit::Body { robot, at } => {
                let q = self.scene.robots_mm[robot];
                let r = self.scene.radius_mm;
                let (nx, ny) = ((at.x - q[0]) / r, (at.y - q[1]) / r);
                let lambert = nx * self.light[0] + ny * self.light[1];
                (BODY_ALBEDO * (0.8 + 0.2 * lambert), BODY_TINT)
            }
            Hit::Floor { at } => (FLOOR_ALBEDO[self.checker(at)], FLOOR_TINT),
            Hit::Sky => (BEYOND_HORIZON, FLOOR_TINT),
        };
        // Scale the tint to unit luma (Rec. 709 weights, as the image crate's grey conversion).
        let luma = 0.2126 * tint[0] + 0.7152 * tint[1] + 0.0722 * tint[2];
        [
            grey * tint[0] / luma,
            grey * tint[1] / luma,
            grey * tint[2] / luma,
        ]
    }
}
