//! The flags of `homog robot calibrate|locate|detect|map` (the actions are `cmd/robot.rs`).

use std::path::PathBuf;

use clap::{Args, Subcommand};

const ELLIPSES_HELP: &str = "\
Examples:
  homog robot calibrate --radius 150 --robot-height 240 --focal 800 --principal-point 320,240 \\
      --displacement 900 --ellipses tests/data/robot/ellipses.txt > cal.json
  homog robot locate --calibration cal.json --ellipse 511.08,340.59,72.61,51.71,15.40
  homog robot calibrate --radius 180 --robot-height 200 --focal 380 --displacement 500 \\
      --draw out/ robot_1.png robot_2.png > cal.json
  homog robot locate --calibration cal.json robot_3.png

Images (PNG, JPEG, BMP, TIFF, TGA): the robot's top rim is detected in each (see `homog robot
detect --help`); without --principal-point the images' centre ((width - 1)/2, (height - 1)/2)
is used and diagnostics.principal_point_source says so; --draw DIR writes each image with its
detected ellipse as DIR/NAME_detected.png.

Ellipse file (one robot position per ellipse, in order; pixels, u right, v down):
  JSON: {\"ellipses\": [{\"center\": [u, v], \"axes\": [a, b], \"angle_deg\": θ}, …]}
        (semi-axes; θ = angle of the first axis from +u toward +v) or entries
        {\"conic\": [[c11, c12, c13], [c21, c22, c23], [c31, c32, c33]]} (pᵀCp = 0, p = (u, v, 1))
  text: one ellipse a line, \"u v a b angle_deg\" (whitespace or commas, # comments)

Angles of the result (degrees): tilt from the downward vertical (0 = looking straight down),
pan = heading of the image x-axis, pan_axis = azimuth of the optical axis, roll about the
optical axis (0 = image rows horizontal). World frame: origin at the rim centre of position 1,
+X toward position 2, Z up; height_mm is above the floor (rim plane + --robot-height).

Exit codes: 0 calibrated; 1 valid input but no calibration (inconsistent, ambiguous, scale
mismatch, degenerate, not detected); 2 bad input.";

const DETECT_HELP: &str = "\
Detection: grey level, an automatic (Otsu) threshold, morphological opening and closing, the
largest blob (refused, exit 1, when there is none, when two blobs of near-equal size compete or
when it touches the image border), the bright top plate inside it, sub-pixel rim points where
the grey profile crosses the local mid-level between plate and surroundings along rays from
the plate's centre, and a direct least-squares ellipse fit. Formats: PNG, JPEG, BMP, TIFF, TGA
(16-bit and colour images are converted to grey).

Output: {\"detections\": [{\"image\", \"center\", \"axes\", \"angle_deg\", \"residual_px\",
\"num_points\", \"rejected_points\", \"blob_threshold\", \"plate_threshold\", \"blob_area_px\",
\"plate_area_px\"}, …]} (pixels; origin at the centre of the top-left pixel, x right, y down).

Examples:
  homog robot detect robot_1.png
  homog robot detect --draw out/ robot_1.png robot_2.png";

const MAP_HELP: &str = "\
Examples:
  homog robot map --floor tests/data/robot/square.txt --principal-point 320,240 --locate 300,200

Floor file: rows \"X_mm Y_mm u v\" (a robot floor position and its image position), at least 4,
4 of them non-collinear; or JSON {\"floor_mm\": [[X, Y], …], \"image_px\": [[u, v], …]}.
Floor coordinates must be right-handed (Z = X × Y up) for the decomposition.";

/// `homog robot`.
#[derive(Debug, Clone, Args)]
pub struct RobotArgs {
    /// What to do.
    #[command(subcommand)]
    pub command: RobotCommand,
}

/// The `homog robot` subcommands.
#[derive(Debug, Clone, Subcommand)]
pub enum RobotCommand {
    /// Calibrate the camera from the robot's top-rim ellipses at ≥ 2 positions.
    #[command(after_help = ELLIPSES_HELP)]
    Calibrate(CalibrateArgs),
    /// Locate the robot on the floor from its rim ellipse on a calibrated camera.
    #[command(after_help = ELLIPSES_HELP)]
    Locate(LocateArgs),
    /// Detect the robot's top rim in images and print the fitted ellipses (JSON).
    #[command(after_help = DETECT_HELP)]
    Detect(DetectArgs),
    /// The floor↔image homography (virtual map) from ≥ 4 robot positions.
    #[command(after_help = MAP_HELP)]
    Map(MapArgs),
}

/// `homog robot calibrate`.
#[derive(Debug, Clone, Args)]
pub struct CalibrateArgs {
    /// Images of the robot, one per position (IMG1 IMG2 [IMG…]).
    #[arg(value_name = "IMG", conflicts_with = "ellipses")]
    pub images: Vec<PathBuf>,
    /// Ellipse file instead of images (format below).
    #[arg(long, value_name = "FILE")]
    pub ellipses: Option<PathBuf>,
    /// Radius of the robot's top rim (mm).
    #[arg(long = "radius", visible_alias = "radius-mm", value_name = "MM")]
    pub radius_mm: f64,
    /// Height of the top rim above the floor (mm).
    #[arg(
        long = "robot-height",
        visible_alias = "robot-height-mm",
        value_name = "MM",
        default_value_t = 0.0
    )]
    pub robot_height_mm: f64,
    /// Focal length (px).
    #[arg(long = "focal", visible_alias = "focal-px", value_name = "PX")]
    pub focal_px: f64,
    /// Principal point "X,Y" (px); needed with --ellipses (images default to their centre).
    #[arg(long, value_name = "X,Y")]
    pub principal_point: Option<String>,
    /// Distance between robot positions 1 and 2 (mm).
    #[arg(
        long = "displacement",
        visible_alias = "displacement-mm",
        value_name = "MM"
    )]
    pub displacement_mm: Option<f64>,
    /// Write each image with its detected rim ellipse into DIR (as NAME_detected.png).
    #[arg(long, value_name = "DIR", conflicts_with = "ellipses")]
    pub draw: Option<PathBuf>,
}

/// `homog robot detect`.
#[derive(Debug, Clone, Args)]
pub struct DetectArgs {
    /// Images of the robot.
    #[arg(value_name = "IMG", required = true)]
    pub images: Vec<PathBuf>,
    /// Write each image with its detected rim ellipse into DIR (as NAME_detected.png).
    #[arg(long, value_name = "DIR")]
    pub draw: Option<PathBuf>,
}

/// `homog robot locate`.
#[derive(Debug, Clone, Args)]
pub struct LocateArgs {
    /// The calibration JSON written by `homog robot calibrate`.
    #[arg(long, value_name = "CAL.json")]
    pub calibration: PathBuf,
    /// One ellipse "u,v,a,b,angle_deg" (px, semi-axes, degrees).
    #[arg(long, value_name = "U,V,A,B,ANGLE", allow_hyphen_values = true, conflicts_with_all = ["ellipses", "images"])]
    pub ellipse: Option<String>,
    /// An ellipse file (format below).
    #[arg(long, value_name = "FILE", conflicts_with = "images")]
    pub ellipses: Option<PathBuf>,
    /// Images of the robot.
    #[arg(value_name = "IMG")]
    pub images: Vec<PathBuf>,
}

/// `homog robot map`.
#[derive(Debug, Clone, Args)]
pub struct MapArgs {
    /// Floor file: rows "X_mm Y_mm u v" (format below).
    #[arg(long, value_name = "FLOOR.txt")]
    pub floor: PathBuf,
    /// Principal point "X,Y" (px): also decompose the map into focal length and pose.
    #[arg(long, value_name = "X,Y")]
    pub principal_point: Option<String>,
    /// Image points "u,v" to map to the floor (repeatable).
    #[arg(long = "locate", value_name = "U,V", allow_hyphen_values = true)]
    pub locate: Vec<String>,
}
