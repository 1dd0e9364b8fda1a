//! Camera calibration straight from images of the robot (feature `image`): detect the top rim
//! in each image ([`detect_robot`]), then calibrate from the rim conics ([`calibrate_camera`]).
//! Image i shows robot position i; positions 1 and 2 define the world frame (origin at the
//! centre of the rim at position 1, +X toward position 2, Z up) and the displacement W.

use image::DynamicImage;

use super::camera::{calibrate_camera, CalibrationOptions, RobotCalibration};
use super::detect::{detect_robot, DetectOptions, RobotDetection};
use super::Intrinsics;
use crate::error::{Error, Result};

/// A calibration from images and what each image's detection used.
#[derive(Debug, Clone, PartialEq)]
pub struct ImageCalibration {
    /// The camera calibration (height, tilt, pan, roll, position, diagnostics).
    pub calibration: RobotCalibration,
    /// The detection in each image, in the order given.
    pub detections: Vec<RobotDetection>,
    /// True when no principal point was given and the images' centre was used:
    /// `((width − 1)/2, (height − 1)/2)` in pixel coordinates whose origin is the centre of
    /// the top-left pixel.
    pub principal_point_is_image_centre: bool,
}

/// The centre of a `width × height` image in pixel coordinates (origin at the centre of the
/// top-left pixel): `((width − 1)/2, (height − 1)/2)`.
///
/// ```
/// assert_eq!(homog_core::robot::from_images::image_centre(640, 480), [319.5, 239.5]);
/// ```
pub fn image_centre(width: u32, height: u32) -> [f64; 2] {
    [
        (f64::from(width) - 1.0) / 2.0,
        (f64::from(height) - 1.0) / 2.0,
    ]
}

/// Detect the robot in each of `images` (≥ 2, one position each) and calibrate the camera of
/// focal length `focal_px`. With `principal_point = None` the images' centre is used (all
/// images must then have the same size) and the result says so.
///
/// Errors: [`Error::TooFewPoints`] for fewer than 2 images; [`Error::InvalidInput`] for images
/// of different sizes without a principal point or bad intrinsics; a detection's error, its
/// reason prefixed with `image i` (1-based); the errors of [`calibrate_camera`].
///
/// ```
/// use homog_core::robot::{from_images::calibrate_from_images, render::RobotScene};
/// use homog_core::robot::{detect::DetectOptions, CalibrationOptions, CameraPose, Intrinsics};
/// let k = Intrinsics::new(380.0, 319.5, 239.5).unwrap();
/// let truth = CameraPose::from_angles(2000.0, 40f64.to_radians(), 1.4, 0.0, [-1200.0, 100.0]).unwrap();
/// let images: Vec<_> = [[0.0, 0.0], [500.0, 0.0]].iter().map(|p| {
///     image::DynamicImage::ImageRgb8(RobotScene::new(k, truth, 180.0, 200.0, *p).render().unwrap().image)
/// }).collect();
/// let mut opts = CalibrationOptions::new(180.0);
/// (opts.robot_height_mm, opts.displacement_mm) = (200.0, Some(500.0));
/// let cal = calibrate_from_images(&images, 380.0, None, &opts, &DetectOptions::default()).unwrap();
/// assert!(cal.principal_point_is_image_centre);
/// assert!((cal.calibration.height_above_floor_mm() - 2200.0).abs() < 15.0);
/// assert!((cal.calibration.pose.tilt_rad.to_degrees() - 40.0).abs() < 0.3);
/// ```
pub fn calibrate_from_images(
    images: &[DynamicImage],
    focal_px: f64,
    principal_point: Option<[f64; 2]>,
    opts: &CalibrationOptions,
    detect: &DetectOptions,
) -> Result<ImageCalibration> {
    if images.len() < 2 {
        return Err(Error::TooFewPoints {
            needed: 2,
            got: images.len(),
        });
    }
    let detections = detect_all(images, detect)?;
    calibrate_from_detections(detections, focal_px, principal_point, opts)
}

/// [`calibrate_from_images`] on detections already made (e.g. to report or draw each one
/// before calibrating): with `principal_point = None` the centre of the detections' images.
///
/// Errors: as [`calibrate_from_images`], without the detection errors.
///
/// ```
/// use homog_core::robot::from_images::{calibrate_from_detections, calibrate_from_images};
/// use homog_core::robot::CalibrationOptions;
/// // Fewer than two positions cannot calibrate.
/// let e = calibrate_from_detections(Vec::new(), 500.0, None, &CalibrationOptions::new(150.0));
/// assert!(matches!(e, Err(homog_core::Error::TooFewPoints { needed: 2, got: 0 })));
/// ```
pub fn calibrate_from_detections(
    detections: Vec<RobotDetection>,
    focal_px: f64,
    principal_point: Option<[f64; 2]>,
    opts: &CalibrationOptions,
) -> Result<ImageCalibration> {
    if detections.len() < 2 {
        return Err(Error::TooFewPoints {
            needed: 2,
            got: detections.len(),
        });
    }
    let is_centre = principal_point.is_none();
    let pp = if let Some(pp) = principal_point {
        pp
    } else {
        let (w, h) = detections[0].image_size;
        if let Some((i, d)) = detections
            .iter()
            .enumerate()
            .find(|(_, d)| d.image_size != (w, h))
        {
            return Err(Error::InvalidInput {
                what: "images",
                reason: format!(
                    "image {} is {}×{} but image 1 is {w}×{h}: give the principal point, the \
                     image centre is not defined for images of different sizes",
                    i + 1,
                    d.image_size.0,
                    d.image_size.1
                ),
            });
        }
        image_centre(w, h)
    };
    let k = Intrinsics::new(focal_px, pp[0], pp[1])?;
    let conics: Vec<_> = detections.iter().map(|d| d.ellipse.conic).collect();
    let calibration = calibrate_camera(&conics, &k, opts)?;
    Ok(ImageCalibration {
        calibration,
        detections,
        principal_point_is_image_centre: is_centre,
    })
}

/// [`detect_robot`] on each image, errors naming the image (1-based).
fn detect_all(images: &[DynamicImage], opts: &DetectOptions) -> Result<Vec<RobotDetection>> {
    images
        .iter()
        .enumerate()
        .map(|(i, img)| {
            detect_robot(img, opts).map_err(|e| match e {
                Error::NotDetected { reason } => Error::NotDetected {
                    reason: format!("image {}: {reason}", i + 1),
                },
                Error::InvalidInput { what, reason } => Error::InvalidInput {
                    what,
                    reason: format!("image {}: {reason}", i + 1),
                },
                other => other,
            })
        })
        .collect()
}
