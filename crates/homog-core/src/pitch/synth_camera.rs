//! Seeded synthetic broadcast cameras with exact ground truth (feature `synth`): the tests', the
//! benches' and the demo's source of pitch → image homographies.
//!
//! A pinhole camera (square pixels, principal point at the image centre, no distortion) stands
//! behind the bottom touchline (y = 0): 30–60 m from it, 15–40 m high, somewhere along the
//! pitch's middle half (x in `[L/4, 3L/4]`), with a horizontal field of view of 20–60°, and looks
//! at a random point of the pitch (image 1280×720 or 1920×1080), upright (no roll). With world
//! coordinates (x, y, z) = (pitch x, pitch y, up) and camera centre `C`, the camera's rows are
//! right `r = f × z`, down `d = f × r` and forward `f`; `P = K·[R | −R·C]` and the ground-plane
//! homography is `H = K·R·[e₁ e₂ −C]` (pitch metres → image pixels, origin at the centre of the
//! top-left pixel).

use nalgebra::{Matrix3, Vector3};

use crate::error::Result;
use crate::homography::Homography;
use crate::pitch::model::{Landmark, Pitch};
use crate::robust::Rng;
use crate::types::Point2;

/// A synthetic broadcast camera looking at a pitch.
#[derive(Debug, Clone, PartialEq)]
pub struct BroadcastCamera {
    /// The exact pitch → image homography (pitch metres → pixels).
    pub h: Homography,
    /// Image width (px).
    pub width_px: u32,
    /// Image height (px).
    pub height_px: u32,
    /// Camera centre in pitch coordinates (m; z = height above the ground).
    pub centre: [f64; 3],
    /// The pitch point at the image centre (m).
    pub look_at: Point2,
    /// Horizontal field of view (degrees).
    pub hfov_deg: f64,
}

impl BroadcastCamera {
    /// The camera at `centre` (m) looking at the ground point `look_at` (m) with a horizontal
    /// field of view `hfov_deg` over a `width_px × height_px` image.
    ///
    /// ```
    /// use homog_core::pitch::synth_camera::BroadcastCamera;
    /// use homog_core::Point2;
    /// let cam = BroadcastCamera::new([52.5, -40.0, 25.0], Point2::new(52.5, 34.0), 40.0, 1280, 720).unwrap();
    /// let c = cam.h.map(Point2::new(52.5, 34.0));
    /// assert!((c.x - 639.5).abs() < 1e-9 && (c.y - 359.5).abs() < 1e-9);
    /// ```
    pub fn new(
        centre: [f64; 3],
        look_at: Point2,
        hfov_deg: f64,
        width_px: u32,
        height_px: u32,
    ) -> Result<BroadcastCamera> {
        let c = Vector3::new(centre[0], centre[1], centre[2]);
        let f = (Vector3::new(look_at.x, look_at.y, 0.0) - c).normalize();
        let r = f.cross(&Vector3::z()).normalize();
        let d = f.cross(&r);
        let rot = Matrix3::from_rows(&[r.transpose(), d.transpose(), f.transpose()]);
        let (w, h) = (f64::from(width_px), f64::from(height_px));
        let focal = (w / 2.0) / (hfov_deg.to_radians() / 2.0).tan();
        let k = Matrix3::new(
            focal,
            0.0,
            (w - 1.0) / 2.0,
            0.0,
            focal,
            (h - 1.0) / 2.0,
            0.0,
            0.0,
            1.0,
        );
        let mut m = Matrix3::identity();
        m.set_column(2, &(-c));
        let hm = k * rot * m;
        Ok(BroadcastCamera {
            h: Homography::from_matrix(hm)?,
            width_px,
            height_px,
            centre,
            look_at,
            hfov_deg,
        })
    }

    /// A random broadcast camera (the distribution of the module docs), deterministic in
    /// `seed`, that sees at least six of the pitch's landmarks (drawn again until it does).
    ///
    /// ```
    /// use homog_core::pitch::{synth_camera::BroadcastCamera, Pitch};
    /// let pitch = Pitch::default();
    /// let cam = BroadcastCamera::random(&pitch, 3);
    /// assert!(cam.visible_landmarks(&pitch, 0.0).len() >= 6);
    /// assert_eq!(cam, BroadcastCamera::random(&pitch, 3));
    /// ```
    pub fn random(pitch: &Pitch, seed: u64) -> BroadcastCamera {
        let mut rng = Rng::new(seed ^ 0x0B40_ADCA_57ED);
        let mut uni = move |a: f64, b: f64| {
            a + (b - a) * ((rng.next_u64() >> 11) as f64 / (1u64 << 53) as f64)
        };
        let (l, w) = (pitch.length(), pitch.width());
        loop {
            let centre = [uni(0.25 * l, 0.75 * l), -uni(30.0, 60.0), uni(15.0, 40.0)];
            let look_at = Point2::new(uni(0.0, l), uni(0.15 * w, 0.85 * w));
            let hfov = uni(20.0, 60.0);
            let (wp, hp) = if uni(0.0, 1.0) < 0.5 {
                (1280, 720)
            } else {
                (1920, 1080)
            };
            if let Ok(cam) = BroadcastCamera::new(centre, look_at, hfov, wp, hp) {
                if cam.visible_landmarks(pitch, 0.0).len() >= 6 {
                    return cam;
                }
            }
        }
    }

    /// Where a pitch point (m) appears (px), or `None` when it is behind the camera.
    ///
    /// ```
    /// use homog_core::pitch::synth_camera::BroadcastCamera;
    /// use homog_core::Point2;
    /// let cam = BroadcastCamera::new([52.5, -40.0, 25.0], Point2::new(52.5, 34.0), 40.0, 1280, 720).unwrap();
    /// assert!(cam.project(Point2::new(52.5, -80.0)).is_none());   // behind the camera
    /// ```
    pub fn project(&self, p: Point2) -> Option<Point2> {
        let q = self.h.matrix() * Vector3::new(p.x, p.y, 1.0);
        // The third row of K·R·[e₁ e₂ −C] is the point's depth times a positive scale when the
        // homography is at its native scale; from_matrix may have flipped the sign, so compare
        // with the depth's sign at the look-at point (in front by construction).
        let q0 = self.h.matrix() * Vector3::new(self.look_at.x, self.look_at.y, 1.0);
        (q.z * q0.z > 0.0).then(|| Point2::new(q.x / q.z, q.y / q.z))
    }

    /// Whether an image point (px) is inside the image shrunk by `margin_px` on each side.
    pub fn in_image(&self, q: Point2, margin_px: f64) -> bool {
        q.x >= margin_px
            && q.y >= margin_px
            && q.x <= f64::from(self.width_px) - 1.0 - margin_px
            && q.y <= f64::from(self.height_px) - 1.0 - margin_px
    }

    /// The pitch's landmarks in front of the camera and inside the image (by at least
    /// `margin_px`), with their exact image positions (px).
    pub fn visible_landmarks(&self, pitch: &Pitch, margin_px: f64) -> Vec<(Landmark, Point2)> {
        pitch
            .landmarks()
            .into_iter()
            .filter_map(|l| {
                let q = self.project(l.position)?;
                self.in_image(q, margin_px).then_some((l, q))
            })
            .collect()
    }
}
