//! `homog.robot` on images: image arguments (numpy arrays or file paths), `detect` and
//! `render`. Conversions only; the detection and the renderer are homog-core's
//! (`robot::detect`, `robot::render`).

use std::path::PathBuf;

use homog_core::image_io::read_image;
use homog_core::robot::detect::{detect_robot, DetectOptions, RobotDetection};
use homog_core::robot::render::RobotScene;
use homog_core::robot::{CameraPose, Ellipse as CoreEllipse, Intrinsics};
use homog_core::Error;
use image::{DynamicImage, ImageBuffer};
use numpy::{PyArrayDyn, PyArrayMethods, PyUntypedArrayMethods};
use pyo3::prelude::*;

use crate::errors::to_py_err;

fn invalid(what: &'static str, reason: impl Into<String>) -> PyErr {
    to_py_err(Error::InvalidInput {
        what,
        reason: reason.into(),
    })
}

/// True when `obj` is something [`image_arg`] accepts as an image rather than an ellipse:
/// a numpy array of 2 or 3 dimensions other than (3, 3), a `str` or an `os.PathLike`.
pub fn is_image(obj: &Bound<'_, PyAny>) -> bool {
    if obj.is_instance_of::<pyo3::types::PyString>() || obj.hasattr("__fspath__").unwrap_or(false) {
        return true;
    }
    if let Ok(a) = obj.cast::<numpy::PyUntypedArray>() {
        let shape = a.shape();
        return (shape.len() == 2 || shape.len() == 3) && shape != [3, 3];
    }
    false
}

/// An image from a numpy array — (H, W) grey or (H, W, 3) RGB or (H, W, 4) RGBA, uint8 or
/// uint16 — or from a file path (`str` or `os.PathLike`; PNG, JPEG, BMP, TIFF, TGA).
pub fn image_arg(obj: &Bound<'_, PyAny>, name: &'static str) -> PyResult<DynamicImage> {
    if obj.is_instance_of::<pyo3::types::PyString>() || obj.hasattr("__fspath__")? {
        let path: PathBuf = obj.extract()?;
        return read_image(&path).map_err(to_py_err);
    }
    if let Ok(a) = obj.cast::<PyArrayDyn<u8>>() {
        let ro = a.try_readonly()?;
        let v = ro.as_array();
        let data: Vec<u8> = v.iter().copied().collect();
        return from_samples(v.shape(), data, name);
    }
    if let Ok(a) = obj.cast::<PyArrayDyn<u16>>() {
        let ro = a.try_readonly()?;
        let v = ro.as_array();
        let data: Vec<u16> = v.iter().copied().collect();
        return from_samples16(v.shape(), data, name);
    }
    Err(invalid(
        name,
        "expected a numpy array (H, W), (H, W, 3) or (H, W, 4) of uint8 or uint16, or a file path",
    ))
}

/// (height, width, channels) of an image-shaped array.
fn image_shape(shape: &[usize], name: &'static str) -> PyResult<(u32, u32, usize)> {
    let (h, w, c) = match shape {
        [h, w] => (*h, *w, 1),
        [h, w, c] if matches!(c, 1 | 3 | 4) => (*h, *w, *c),
        _ => {
            return Err(invalid(
                name,
                format!("an image array must be (H, W), (H, W, 3) or (H, W, 4), got {shape:?}"),
            ))
        }
    };
    if h == 0 || w == 0 {
        return Err(invalid(name, format!("the image is empty ({w}×{h})")));
    }
    let too_big = !u64::try_from(w * h).is_ok_and(|p| p <= homog_core::image_io::MAX_PIXELS);
    let (Ok(w32), Ok(h32)) = (u32::try_from(w), u32::try_from(h)) else {
        return Err(invalid(name, "the image is too large"));
    };
    if too_big {
        return Err(invalid(name, "the image is larger than 100 megapixels"));
    }
    Ok((w32, h32, c))
}

fn from_samples(shape: &[usize], data: Vec<u8>, name: &'static str) -> PyResult<DynamicImage> {
    let (w, h, c) = image_shape(shape, name)?;
    let img = match c {
        1 => ImageBuffer::from_raw(w, h, data).map(DynamicImage::ImageLuma8),
        3 => ImageBuffer::from_raw(w, h, data).map(DynamicImage::ImageRgb8),
        _ => ImageBuffer::from_raw(w, h, data).map(DynamicImage::ImageRgba8),
    };
    img.ok_or_else(|| invalid(name, "the array's size does not match its shape"))
}

fn from_samples16(shape: &[usize], data: Vec<u16>, name: &'static str) -> PyResult<DynamicImage> {
    let (w, h, c) = image_shape(shape, name)?;
    let img = match c {
        1 => ImageBuffer::from_raw(w, h, data).map(DynamicImage::ImageLuma16),
        3 => ImageBuffer::from_raw(w, h, data).map(DynamicImage::ImageRgb16),
        _ => ImageBuffer::from_raw(w, h, data).map(DynamicImage::ImageRgba16),
    };
    img.ok_or_else(|| invalid(name, "the array's size does not match its shape"))
}

/// Detect the robot in one image argument (the GIL released around the detection).
pub fn detect_arg(
    py: Python<'_>,
    obj: &Bound<'_, PyAny>,
    name: &'static str,
) -> PyResult<RobotDetection> {
    let img = image_arg(obj, name)?;
    py.detach(|| detect_robot(&img, &DetectOptions::default()))
        .map_err(to_py_err)
}

/// The rendered image (H, W, 3) and the true rim ellipses.
pub type Rendered = (numpy::ndarray::Array3<u8>, Vec<CoreEllipse>);

/// Render a synthetic image of cylindrical robots (see `homog.robot.render`).
#[allow(clippy::too_many_arguments)]
pub fn render(
    py: Python<'_>,
    robots_mm: &[(f64, f64)],
    radius_mm: f64,
    robot_height_mm: f64,
    camera_height_mm: f64,
    tilt_deg: f64,
    pan_axis_deg: f64,
    roll_deg: f64,
    camera_position_mm: (f64, f64),
    focal_px: f64,
    principal_point: Option<(f64, f64)>,
    size: (u32, u32),
    exposure: f64,
    light_gradient: (f64, f64),
    noise_sigma: f64,
    seed: u64,
) -> PyResult<Rendered> {
    let (w, h) = size;
    let pp = principal_point.unwrap_or_else(|| {
        let c = homog_core::robot::from_images::image_centre(w, h);
        (c[0], c[1])
    });
    let k = Intrinsics::new(focal_px, pp.0, pp.1).map_err(to_py_err)?;
    let pose = CameraPose::from_angles(
        camera_height_mm,
        tilt_deg.to_radians(),
        pan_axis_deg.to_radians(),
        roll_deg.to_radians(),
        [camera_position_mm.0, camera_position_mm.1],
    )
    .map_err(to_py_err)?;
    let mut scene = RobotScene::new(k, pose, radius_mm, robot_height_mm, [0.0, 0.0]);
    scene.robots_mm = robots_mm.iter().map(|p| [p.0, p.1]).collect();
    (scene.width, scene.height) = (w, h);
    scene.exposure = exposure;
    scene.light_gradient = [light_gradient.0, light_gradient.1];
    scene.noise_sigma = noise_sigma;
    scene.seed = seed;
    let r = py.detach(|| scene.render()).map_err(to_py_err)?;
    let ellipses = r
        .rim_conics
        .iter()
        .map(CoreEllipse::from_conic)
        .collect::<homog_core::Result<Vec<_>>>()
        .map_err(to_py_err)?;
    let (w, h) = (r.image.width() as usize, r.image.height() as usize);
    let arr = numpy::ndarray::Array3::from_shape_vec((h, w, 3), r.image.into_raw())
        .map_err(|e| invalid("image", e.to_string()))?;
    Ok((arr, ellipses))
}
