//! Reading the inputs of `homog robot`: ellipse files, floor-correspondence files and the
//! calibration JSON written by `homog robot calibrate`.
//!
//! **Ellipse file** (one robot position per ellipse, in order):
//! * JSON: `{"ellipses": [E, …]}` with each E either
//!   `{"center": [u, v], "axes": [a, b], "angle_deg": θ}` (pixels; semi-axes; θ the angle of
//!   the first axis from +u toward +v, in degrees) or `{"conic": [[c11, c12, c13], [c21, c22,
//!   c23], [c31, c32, c33]]}` (`pᵀCp = 0` for `p = (u, v, 1)`, any scale);
//! * text: one ellipse a line, `u v a b angle_deg` (whitespace or commas, `#` comments, an
//!   optional header line).
//!
//! **Floor file:** rows `X_mm Y_mm u v` (a floor position and its image position), or JSON
//! `{"floor_mm": [[X, Y], …], "image_px": [[u, v], …]}`.

use anyhow::{anyhow, bail, Context, Result};
use homog_core::robot::{
    CalibrationDiagnostics, CameraPose, Ellipse, Intrinsics, RobotCalibration,
};
use homog_core::Point2;
use nalgebra::Matrix3;
use serde_json::{Map, Value};

use crate::input::{check_lengths, json_error, numbers_of, points_of, InputPath, Plan, Table};

/// Read the whole input as text, with the number of lines before its first non-blank byte.
fn read_text(input: &InputPath) -> Result<String> {
    input.read_to_string_limited(MAX_FILE_BYTES, "a robot input file")
}

/// Ellipse, floor and calibration files larger than this are refused (real ones are a few kB).
const MAX_FILE_BYTES: u64 = 64 << 20;

fn leading_lines(text: &str) -> (usize, &str) {
    let trimmed = text.trim_start();
    let skipped = &text[..text.len() - trimmed.len()];
    (skipped.matches('\n').count(), trimmed)
}

/// Parse one ellipse given as `"u,v,a,b,angle_deg"` (the `--ellipse` flag).
pub fn parse_ellipse_spec(spec: &str) -> Result<Ellipse> {
    let v: Vec<f64> = spec
        .split(',')
        .map(|s| s.trim().parse::<f64>())
        .collect::<Result<_, _>>()
        .map_err(|_| {
            anyhow!("--ellipse: expected \"u,v,a,b,angle_deg\" (five numbers), got {spec:?}")
        })?;
    let &[u, w, a, b, angle] = v.as_slice() else {
        bail!(
            "--ellipse: expected five numbers \"u,v,a,b,angle_deg\", got {}",
            v.len()
        );
    };
    Ok(Ellipse::from_parameters(
        Point2::new(u, w),
        [a, b],
        angle.to_radians(),
    )?)
}

/// Parse `"x,y"` (e.g. `--principal-point`).
pub fn parse_pair(flag: &str, spec: &str) -> Result<Point2> {
    let v: Vec<f64> = spec
        .split(',')
        .map(|s| s.trim().parse::<f64>())
        .collect::<Result<_, _>>()
        .map_err(|_| anyhow!("{flag}: expected \"x,y\", got {spec:?}"))?;
    match v.as_slice() {
        [x, y] if x.is_finite() && y.is_finite() => Ok(Point2::new(*x, *y)),
        _ => bail!("{flag}: expected two finite numbers \"x,y\", got {spec:?}"),
    }
}

fn json_ellipse(name: &str, i: usize, e: &Value) -> Result<Ellipse> {
    let obj = e
        .as_object()
        .ok_or_else(|| anyhow!("{name}: \"ellipses\"[{i}] must be an object"))?;
    let ctx = |m: String| anyhow!("{name}: \"ellipses\"[{i}]: {m}");
    if let Some(c) = obj.get("conic") {
        let rows = c
            .as_array()
            .filter(|r| r.len() == 3)
            .ok_or_else(|| ctx("\"conic\" must be 3 rows of 3 numbers".into()))?;
        let mut m = Matrix3::zeros();
        for (r, row) in rows.iter().enumerate() {
            let vals = row
                .as_array()
                .filter(|v| v.len() == 3)
                .ok_or_else(|| ctx("\"conic\" must be 3 rows of 3 numbers".into()))?;
            for (c, v) in vals.iter().enumerate() {
                *m.get_mut((r, c))
                    .ok_or_else(|| ctx("\"conic\" must be 3×3".into()))? = v
                    .as_f64()
                    .filter(|x| x.is_finite())
                    .ok_or_else(|| ctx("\"conic\" entries must be finite numbers".into()))?;
            }
        }
        return Ellipse::from_conic(&m).map_err(|e| ctx(e.to_string()));
    }
    let centre = numbers_of(obj, "center").map_err(ctx)?;
    let axes = numbers_of(obj, "axes").map_err(ctx)?;
    let angle = obj
        .get("angle_deg")
        .and_then(Value::as_f64)
        .ok_or_else(|| ctx("missing number \"angle_deg\" (or give \"conic\")".into()))?;
    let (&[cx, cy], &[a, b]) = (centre.as_slice(), axes.as_slice()) else {
        return Err(ctx(
            "\"center\" and \"axes\" must have two numbers each".into()
        ));
    };
    Ellipse::from_parameters(Point2::new(cx, cy), [a, b], angle.to_radians())
        .map_err(|e| ctx(e.to_string()))
}

/// Read an ellipse file (see the module docs).
pub fn read_ellipses(input: &InputPath) -> Result<Vec<Ellipse>> {
    let name = input.name();
    let text = read_text(input)?;
    let (skipped, body) = leading_lines(&text);
    if body.starts_with('{') {
        let v: Value = serde_json::from_str(body).map_err(|e| json_error(&name, &e, skipped))?;
        let list = v
            .get("ellipses")
            .and_then(Value::as_array)
            .ok_or_else(|| anyhow!("{name}: expected a JSON object with an \"ellipses\" array"))?;
        return list
            .iter()
            .enumerate()
            .map(|(i, e)| json_ellipse(&name, i, e))
            .collect();
    }
    let mut table = Table::new(name.clone(), text.as_bytes(), 0);
    let header = table.header()?.map(<[String]>::to_vec);
    let plan = Plan::new(header.as_deref(), None, 5, None).with_context(|| name.clone())?;
    let mut out = Vec::new();
    let mut vals = Vec::with_capacity(5);
    while let Some((line, s)) = table.next_row()? {
        plan.parse_into(s, &mut vals)
            .map_err(|e| anyhow!("{name}:{line}: {e} (rows are \"u v a b angle_deg\")"))?;
        let &[u, v, a, b, angle, ..] = vals.as_slice() else {
            bail!("{name}:{line}: expected 5 numbers (rows are \"u v a b angle_deg\")");
        };
        out.push(
            Ellipse::from_parameters(Point2::new(u, v), [a, b], angle.to_radians())
                .map_err(|e| anyhow!("{name}:{line}: {e}"))?,
        );
    }
    if out.is_empty() {
        bail!("{name}: no ellipses (the input has no data lines)");
    }
    Ok(out)
}

/// Read a floor file: floor positions (mm) and image positions (px).
pub fn read_floor(input: &InputPath) -> Result<(Vec<Point2>, Vec<Point2>)> {
    let name = input.name();
    let text = read_text(input)?;
    let (skipped, body) = leading_lines(&text);
    if body.starts_with('{') {
        let v: Value = serde_json::from_str(body).map_err(|e| json_error(&name, &e, skipped))?;
        let obj = v.as_object().ok_or_else(|| {
            anyhow!("{name}: expected a JSON object with \"floor_mm\" and \"image_px\"")
        })?;
        let floor = points_of(obj, "floor_mm").map_err(|e| anyhow!("{name}: {e}"))?;
        let image = points_of(obj, "image_px").map_err(|e| anyhow!("{name}: {e}"))?;
        check_lengths(("floor_mm", floor.len()), ("image_px", image.len()))
            .map_err(|e| anyhow!("{name}: {e}"))?;
        return Ok((floor, image));
    }
    let mut table = Table::new(name.clone(), text.as_bytes(), 0);
    let header = table.header()?.map(<[String]>::to_vec);
    let plan = Plan::new(header.as_deref(), None, 4, None).with_context(|| name.clone())?;
    let (mut floor, mut image) = (Vec::new(), Vec::new());
    let mut vals = Vec::with_capacity(4);
    while let Some((line, s)) = table.next_row()? {
        plan.parse_into(s, &mut vals)
            .map_err(|e| anyhow!("{name}:{line}: {e} (rows are \"X_mm Y_mm u v\")"))?;
        let &[x, y, u, v, ..] = vals.as_slice() else {
            bail!("{name}:{line}: expected 4 numbers (rows are \"X_mm Y_mm u v\")");
        };
        floor.push(Point2::new(x, y));
        image.push(Point2::new(u, v));
    }
    if floor.is_empty() {
        bail!("{name}: no floor positions (the input has no data lines)");
    }
    Ok((floor, image))
}

fn num(obj: &Map<String, Value>, key: &str) -> Result<f64, String> {
    obj.get(key)
        .and_then(Value::as_f64)
        .ok_or_else(|| format!("missing number \"{key}\""))
}

/// Read a calibration written by `homog robot calibrate`.
pub fn read_calibration(input: &InputPath) -> Result<RobotCalibration> {
    let name = input.name();
    let text = read_text(input)?;
    let (skipped, body) = leading_lines(&text);
    let v: Value = serde_json::from_str(body).map_err(|e| json_error(&name, &e, skipped))?;
    let obj = v.as_object().ok_or_else(|| {
        anyhow!("{name}: expected the JSON object written by `homog robot calibrate`")
    })?;
    let err = |m: String| anyhow!("{name}: {m}");
    let pp = numbers_of(obj, "principal_point").map_err(err)?;
    let &[ppx, ppy] = pp.as_slice() else {
        bail!("{name}: \"principal_point\" must have two numbers");
    };
    let intrinsics = Intrinsics::new(num(obj, "focal_px").map_err(err)?, ppx, ppy)?;
    let rows = obj
        .get("r_wc")
        .and_then(Value::as_array)
        .filter(|r| r.len() == 3)
        .ok_or_else(|| anyhow!("{name}: \"r_wc\" must be 3 rows of 3 numbers"))?;
    let mut r = Matrix3::zeros();
    for (i, row) in rows.iter().enumerate() {
        let vals = row
            .as_array()
            .filter(|v| v.len() == 3)
            .ok_or_else(|| anyhow!("{name}: \"r_wc\" must be 3 rows of 3 numbers"))?;
        for (j, x) in vals.iter().enumerate() {
            *r.get_mut((i, j))
                .ok_or_else(|| anyhow!("{name}: \"r_wc\" must be 3×3"))? = x
                .as_f64()
                .ok_or_else(|| anyhow!("{name}: \"r_wc\" entries must be numbers"))?;
        }
    }
    let position = numbers_of(obj, "position_mm").map_err(err)?;
    let &[px, py] = position.as_slice() else {
        bail!("{name}: \"position_mm\" must have two numbers");
    };
    let pose = CameraPose::from_rotation(r, num(obj, "plane_height_mm").map_err(err)?, [px, py])
        .with_context(|| name.clone())?;
    let positions_mm = points_of(obj, "positions_mm")
        .map_err(err)?
        .iter()
        .map(|p| [p.x, p.y])
        .collect();
    let d = obj
        .get("diagnostics")
        .and_then(Value::as_object)
        .ok_or_else(|| anyhow!("{name}: missing object \"diagnostics\""))?;
    let diagnostics = CalibrationDiagnostics {
        spread_deg: num(d, "spread_deg").map_err(err)?,
        margin_deg: d
            .get("margin_deg")
            .and_then(Value::as_f64)
            .unwrap_or(f64::INFINITY),
        heights_mm: numbers_of(d, "heights_mm").map_err(err)?,
        height_disagreement: num(d, "height_disagreement").map_err(err)?,
        displacement_est_mm: num(d, "displacement_est_mm").map_err(err)?,
        hypotheses: numbers_of(d, "hypotheses")
            .map_err(err)?
            .iter()
            .map(|h| usize::from(*h > 0.5))
            .collect(),
        frontal: d
            .get("frontal")
            .and_then(Value::as_array)
            .map(|a| a.iter().map(|b| b.as_bool().unwrap_or(false)).collect())
            .unwrap_or_default(),
    };
    Ok(RobotCalibration {
        pose,
        intrinsics,
        radius_mm: num(obj, "radius_mm").map_err(err)?,
        robot_height_mm: num(obj, "robot_height_mm").map_err(err)?,
        positions_mm,
        diagnostics,
    })
}
