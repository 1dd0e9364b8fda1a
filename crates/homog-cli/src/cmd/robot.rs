//! `homog robot calibrate|locate|map`: fixed-camera calibration from a cylindrical robot.
//!
//! Converts the inputs, calls `homog_core::robot` and formats JSON; no numerics here.

use std::io::Write;
use std::path::{Path, PathBuf};

use anyhow::{bail, Result};
use homog_core::image_io::read_image;
use homog_core::robot::detect::{detect_robot, DetectOptions, RobotDetection};
use homog_core::robot::from_images::calibrate_from_detections;
use homog_core::robot::overlay::draw_detection;
use homog_core::robot::{
    calibrate_camera, CalibrationOptions, CameraPose, Ellipse, Intrinsics, Located,
    RobotCalibration, VirtualMap,
};
use homog_core::Point2;
use serde::Serialize;

use crate::cli::robot::{CalibrateArgs, DetectArgs, LocateArgs, MapArgs, RobotArgs, RobotCommand};
use crate::cmd::Status;
use crate::input::InputPath;
use crate::output;
use crate::robot_input::{
    parse_ellipse_spec, parse_pair, read_calibration, read_ellipses, read_floor,
};

/// Run `homog robot`.
pub fn run(args: &RobotArgs) -> Result<Status> {
    match &args.command {
        RobotCommand::Calibrate(a) => calibrate(a),
        RobotCommand::Locate(a) => locate(a),
        RobotCommand::Detect(a) => detect(a),
        RobotCommand::Map(a) => map(a),
    }
}

/// Read the images (decoding limits of `homog_core::image_io`).
fn read_images(paths: &[PathBuf]) -> Result<Vec<image::DynamicImage>> {
    Ok(paths
        .iter()
        .map(|p| read_image(p))
        .collect::<homog_core::Result<Vec<_>>>()?)
}

/// Detect the robot in one image, the error naming the file.
fn detect_one(path: &Path, img: &image::DynamicImage) -> Result<RobotDetection> {
    detect_robot(img, &DetectOptions::default()).map_err(|e| name_image_error(path, e))
}

/// A detection error with the file's name in front (keeping its variant for the exit code).
fn name_image_error(path: &Path, e: homog_core::Error) -> anyhow::Error {
    let name = path.display();
    match e {
        homog_core::Error::NotDetected { reason } => homog_core::Error::NotDetected {
            reason: format!("{name}: {reason}"),
        }
        .into(),
        other => anyhow::Error::from(other).context(name.to_string()),
    }
}

/// Write each image with its detection drawn into `dir` as `NAME_detected.png`.
fn draw_all(
    dir: &Path,
    paths: &[PathBuf],
    images: &[image::DynamicImage],
    detections: &[RobotDetection],
) -> Result<()> {
    std::fs::create_dir_all(dir).map_err(|e| anyhow::anyhow!("{}: {e}", dir.display()))?;
    for ((path, img), det) in paths.iter().zip(images).zip(detections) {
        let stem = path
            .file_stem()
            .map_or_else(|| "image".into(), |s| s.to_string_lossy().into_owned());
        let out = dir.join(format!("{stem}_detected.png"));
        let drawn = image::DynamicImage::ImageRgb8(draw_detection(img, det));
        crate::image_files::save_image(&drawn, &out)?;
    }
    Ok(())
}

/// What a detection used, in the JSON output.
#[derive(Debug, Serialize)]
struct DetectionJson {
    image: String,
    #[serde(flatten)]
    ellipse: EllipseJson,
    num_points: usize,
    rejected_points: usize,
    blob_threshold: u8,
    plate_threshold: u8,
    blob_area_px: usize,
    plate_area_px: usize,
}

fn detection_json(path: &Path, d: &RobotDetection) -> DetectionJson {
    DetectionJson {
        image: path.display().to_string(),
        ellipse: EllipseJson::from(&d.ellipse),
        num_points: d.num_points(),
        rejected_points: d.rejected_points,
        blob_threshold: d.blob_threshold,
        plate_threshold: d.plate_threshold,
        blob_area_px: d.blob_area_px,
        plate_area_px: d.plate_area_px,
    }
}

#[derive(Debug, Serialize)]
struct DetectReport {
    detections: Vec<DetectionJson>,
}

fn detect(a: &DetectArgs) -> Result<Status> {
    let images = read_images(&a.images)?;
    let detections = a
        .images
        .iter()
        .zip(&images)
        .map(|(p, img)| detect_one(p, img))
        .collect::<Result<Vec<_>>>()?;
    if let Some(dir) = &a.draw {
        draw_all(dir, &a.images, &images, &detections)?;
    }
    let report = DetectReport {
        detections: a
            .images
            .iter()
            .zip(&detections)
            .map(|(p, d)| detection_json(p, d))
            .collect(),
    };
    let mut out = output::stdout();
    output::write_json(&mut out, &report)?;
    out.flush()?;
    Ok(Status::Success)
}

fn calibrate_images(a: &CalibrateArgs) -> Result<Status> {
    let images = read_images(&a.images)?;
    let pp = a
        .principal_point
        .as_deref()
        .map(|s| parse_pair("--principal-point", s).map(|p| [p.x, p.y]))
        .transpose()?;
    let mut opts = CalibrationOptions::new(a.radius_mm);
    opts.robot_height_mm = a.robot_height_mm;
    opts.displacement_mm = a.displacement_mm;
    // Detect first (errors name the file), then calibrate from the detections' conics.
    let detections = a
        .images
        .iter()
        .zip(&images)
        .map(|(p, img)| detect_one(p, img))
        .collect::<Result<Vec<_>>>()?;
    if let Some(dir) = &a.draw {
        draw_all(dir, &a.images, &images, &detections)?;
    }
    let cal = calibrate_from_detections(detections, a.focal_px, pp, &opts)?;
    let ellipses: Vec<Ellipse> = cal.detections.iter().map(|d| d.ellipse).collect();
    let source = if cal.principal_point_is_image_centre {
        "image centre ((width - 1)/2, (height - 1)/2)"
    } else {
        "given"
    };
    let mut json = calibration_json(&cal.calibration, &ellipses, source);
    json.detections = a
        .images
        .iter()
        .zip(&cal.detections)
        .map(|(p, d)| detection_json(p, d))
        .collect();
    let mut out = output::stdout();
    output::write_json(&mut out, &json)?;
    out.flush()?;
    Ok(Status::Success)
}

/// An ellipse in the JSON output.
#[derive(Debug, Serialize)]
pub struct EllipseJson {
    center: [f64; 2],
    axes: [f64; 2],
    angle_deg: f64,
    residual_px: f64,
}

impl From<&Ellipse> for EllipseJson {
    fn from(e: &Ellipse) -> Self {
        EllipseJson {
            center: [e.center.x, e.center.y],
            axes: e.axes,
            angle_deg: e.angle.to_degrees(),
            residual_px: e.residual,
        }
    }
}

#[derive(Debug, Serialize)]
struct DiagnosticsJson {
    spread_deg: f64,
    margin_deg: Option<f64>,
    heights_mm: Vec<f64>,
    height_disagreement: f64,
    displacement_est_mm: f64,
    hypotheses: Vec<usize>,
    frontal: Vec<bool>,
    principal_point_source: &'static str,
}

#[derive(Debug, Serialize)]
struct PoseJson {
    tilt_deg: f64,
    pan_deg: f64,
    pan_axis_deg: f64,
    roll_deg: f64,
    position_mm: [f64; 2],
}

impl From<&CameraPose> for PoseJson {
    fn from(p: &CameraPose) -> Self {
        PoseJson {
            tilt_deg: p.tilt_rad.to_degrees(),
            pan_deg: p.pan_rad.to_degrees(),
            pan_axis_deg: p.pan_axis_rad.to_degrees(),
            roll_deg: p.roll_rad.to_degrees(),
            position_mm: p.position_mm,
        }
    }
}

#[derive(Debug, Serialize)]
struct CalibrationJson {
    height_mm: f64,
    plane_height_mm: f64,
    #[serde(flatten)]
    pose: PoseJson,
    focal_px: f64,
    principal_point: [f64; 2],
    radius_mm: f64,
    robot_height_mm: f64,
    r_wc: [[f64; 3]; 3],
    positions_mm: Vec<[f64; 2]>,
    ellipses: Vec<EllipseJson>,
    #[serde(skip_serializing_if = "Vec::is_empty")]
    detections: Vec<DetectionJson>,
    diagnostics: DiagnosticsJson,
}

fn calibration_json(
    cal: &RobotCalibration,
    ellipses: &[Ellipse],
    pp_source: &'static str,
) -> CalibrationJson {
    let d = &cal.diagnostics;
    let r = &cal.pose.r_wc;
    CalibrationJson {
        height_mm: cal.height_above_floor_mm(),
        plane_height_mm: cal.pose.height_mm,
        pose: PoseJson::from(&cal.pose),
        focal_px: cal.intrinsics.focal_px,
        principal_point: [cal.intrinsics.cx, cal.intrinsics.cy],
        radius_mm: cal.radius_mm,
        robot_height_mm: cal.robot_height_mm,
        r_wc: std::array::from_fn(|i| std::array::from_fn(|j| r[(i, j)])),
        positions_mm: cal.positions_mm.clone(),
        ellipses: ellipses.iter().map(EllipseJson::from).collect(),
        detections: Vec::new(),
        diagnostics: DiagnosticsJson {
            spread_deg: d.spread_deg,
            margin_deg: d.margin_deg.is_finite().then_some(d.margin_deg),
            heights_mm: d.heights_mm.clone(),
            height_disagreement: d.height_disagreement,
            displacement_est_mm: d.displacement_est_mm,
            hypotheses: d.hypotheses.clone(),
            frontal: d.frontal.clone(),
            principal_point_source: pp_source,
        },
    }
}

fn calibrate(a: &CalibrateArgs) -> Result<Status> {
    if !a.images.is_empty() {
        return calibrate_images(a);
    }
    let Some(file) = &a.ellipses else {
        bail!("give the rim ellipses with --ellipses FILE (or images IMG1 IMG2 …)");
    };
    let Some(pp) = &a.principal_point else {
        bail!("--ellipses needs --principal-point X,Y (the principal point cannot be taken from an image centre without images)");
    };
    let pp = parse_pair("--principal-point", pp)?;
    let ellipses = read_ellipses(&InputPath::from_arg(Some(file)))?;
    let k = Intrinsics::new(a.focal_px, pp.x, pp.y)?;
    let mut opts = CalibrationOptions::new(a.radius_mm);
    opts.robot_height_mm = a.robot_height_mm;
    opts.displacement_mm = a.displacement_mm;
    let conics: Vec<_> = ellipses.iter().map(|e| e.conic).collect();
    let cal = calibrate_camera(&conics, &k, &opts)?;
    let mut out = output::stdout();
    output::write_json(&mut out, &calibration_json(&cal, &ellipses, "given"))?;
    out.flush()?;
    Ok(Status::Success)
}

#[derive(Debug, Serialize)]
struct LocatedJson {
    position_mm: [f64; 2],
    distance_mm: f64,
    normal_error_deg: f64,
    ellipse: EllipseJson,
}

fn located_json(l: &Located, e: &Ellipse) -> LocatedJson {
    LocatedJson {
        position_mm: l.position_mm,
        distance_mm: l.distance_mm,
        normal_error_deg: l.normal_error_deg,
        ellipse: EllipseJson::from(e),
    }
}

#[derive(Debug, Serialize)]
struct LocateReport {
    positions: Vec<LocatedJson>,
}

fn locate(a: &LocateArgs) -> Result<Status> {
    let cal = read_calibration(&InputPath::from_arg(Some(&a.calibration)))?;
    let ellipses = match (&a.ellipse, &a.ellipses) {
        (None, None) if !a.images.is_empty() => {
            let images = read_images(&a.images)?;
            a.images
                .iter()
                .zip(&images)
                .map(|(p, img)| detect_one(p, img).map(|d| d.ellipse))
                .collect::<Result<Vec<_>>>()?
        }
        (Some(spec), None) => vec![parse_ellipse_spec(spec)?],
        (None, Some(file)) => read_ellipses(&InputPath::from_arg(Some(file)))?,
        _ => bail!(
            "give the robot's rim as --ellipse \"u,v,a,b,angle_deg\", --ellipses FILE or an image"
        ),
    };
    let positions = ellipses
        .iter()
        .map(|e| Ok(located_json(&cal.locate_ellipse(e)?, e)))
        .collect::<Result<Vec<_>>>()?;
    let mut out = output::stdout();
    output::write_json(&mut out, &LocateReport { positions })?;
    out.flush()?;
    Ok(Status::Success)
}

#[derive(Debug, Serialize)]
struct DecompositionJson {
    focal_px: f64,
    focal_estimates_px: [f64; 2],
    principal_point: [f64; 2],
    height_mm: f64,
    #[serde(flatten)]
    pose: PoseJson,
}

#[derive(Debug, Serialize)]
struct MapPoint {
    image_px: [f64; 2],
    floor_mm: [f64; 2],
}

#[derive(Debug, Serialize)]
struct MapReport {
    #[serde(rename = "H")]
    h: [[f64; 3]; 3],
    points: usize,
    rms_px: f64,
    #[serde(skip_serializing_if = "Option::is_none")]
    decomposition: Option<DecompositionJson>,
    #[serde(skip_serializing_if = "Vec::is_empty")]
    located: Vec<MapPoint>,
}

fn map(a: &MapArgs) -> Result<Status> {
    let (floor, image) = read_floor(&InputPath::from_arg(Some(&a.floor)))?;
    let m = VirtualMap::fit(&floor, &image)?;
    let decomposition = a
        .principal_point
        .as_deref()
        .map(|pp| -> Result<DecompositionJson> {
            let pp = parse_pair("--principal-point", pp)?;
            let d = m.decompose(pp)?;
            Ok(DecompositionJson {
                focal_px: d.focal_px,
                focal_estimates_px: d.focal_estimates_px,
                principal_point: [pp.x, pp.y],
                height_mm: d.pose.height_mm,
                pose: PoseJson::from(&d.pose),
            })
        })
        .transpose()?;
    let located = a
        .locate
        .iter()
        .map(|spec| {
            let p: Point2 = parse_pair("--locate", spec)?;
            let f = m.locate(p)?;
            Ok(MapPoint {
                image_px: [p.x, p.y],
                floor_mm: [f.x, f.y],
            })
        })
        .collect::<Result<Vec<_>>>()?;
    let report = MapReport {
        h: m.floor_to_image.to_rows(),
        points: floor.len(),
        rms_px: m.rms_px,
        decomposition,
        located,
    };
    let mut out = output::stdout();
    output::write_json(&mut out, &report)?;
    out.flush()?;
    Ok(Status::Success)
}
