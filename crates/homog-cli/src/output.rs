//! Output: the JSON schema of `homog solve` (also an H file), H in text/CSV, numbers at full
//! `f64` precision (shortest round-trip form; non-finite values become JSON `null`).
//! Data go to stdout; diagnostics go to stderr (`main.rs`).

use std::io::{self, BufWriter, IsTerminal, LineWriter, Write};

use homog_core::{Degeneracy, Homography};
use serde::Serialize;
use serde_json::ser::{CompactFormatter, Formatter};

use crate::cli::HFormat;

/// A buffered stdout: line-buffered on a terminal, block-buffered otherwise.
pub fn stdout() -> Box<dyn Write> {
    let out = io::stdout();
    if out.is_terminal() {
        Box::new(LineWriter::new(out.lock()))
    } else {
        Box::new(BufWriter::with_capacity(64 * 1024, out.lock()))
    }
}

/// The degeneracy diagnostics of a robust estimate.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct DegeneracyJson {
    /// Inliers off the dominant line.
    pub off_line_inliers: usize,
    /// `σ8 / σ1` of the inliers' DLT matrix.
    pub conditioning: f64,
    /// `σ8 / σ9` (`null` for ∞ on exact data).
    pub singular_gap: f64,
    /// RMS distance of the destination inliers from their centroid, pixels.
    pub spread: f64,
}

impl From<Degeneracy> for DegeneracyJson {
    fn from(d: Degeneracy) -> Self {
        DegeneracyJson {
            off_line_inliers: d.off_line_inliers,
            conditioning: d.conditioning,
            singular_gap: d.singular_gap,
            spread: d.spread,
        }
    }
}

/// The output of `homog solve` (and of each `homog batch` line). Field names are stable.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SolveReport {
    /// H, row-major, `x_dst ~ H · x_src`.
    #[serde(rename = "H")]
    pub h: [[f64; 3]; 3],
    /// `"h33"`, `"unit"` or `"none"` (gauss-jordan's seed scale).
    pub normalization: &'static str,
    /// The method's kebab-case name.
    pub method: &'static str,
    /// Number of correspondences read.
    pub num_points: usize,
    /// gauss-jordan: the scale factors `s1, s2, s3`.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub scales: Option<[f64; 3]>,
    /// Robust: the inlier mask in input order.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub inliers: Option<Vec<bool>>,
    /// Robust: number of inliers.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub num_inliers: Option<usize>,
    /// Robust: hypotheses scored.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub iterations: Option<usize>,
    /// Robust: minimal samples drawn.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub sample_draws: Option<usize>,
    /// Robust: final cost under the method's scorer.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub score: Option<f64>,
    /// Robust: local-optimisation runs.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub lo_runs: Option<usize>,
    /// Robust, or dlt --refine: RMS of the (inlier) forward residual components, pixels.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub rms: Option<f64>,
    /// Robust: why the loop stopped.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub stop_reason: Option<&'static str>,
    /// Robust: degeneracy diagnostics.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub degeneracy: Option<DegeneracyJson>,
    /// dlt --refine: 9×9 covariance of row-major vec(H) at h33 = 1.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub covariance: Option<Vec<[f64; 9]>>,
}

impl SolveReport {
    /// A report with only H and the common fields.
    pub fn basic(
        h: [[f64; 3]; 3],
        normalization: &'static str,
        method: &'static str,
        num_points: usize,
    ) -> Self {
        SolveReport {
            h,
            normalization,
            method,
            num_points,
            scales: None,
            inliers: None,
            num_inliers: None,
            iterations: None,
            sample_draws: None,
            score: None,
            lo_runs: None,
            rms: None,
            stop_reason: None,
            degeneracy: None,
            covariance: None,
        }
    }
}

/// An H file as `invert` and `compose` print it.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct HFile {
    /// H, row-major.
    #[serde(rename = "H")]
    pub h: [[f64; 3]; 3],
    /// `"h33"`, `"unit"` or `"none"`.
    pub normalization: &'static str,
}

impl From<&Homography> for HFile {
    fn from(h: &Homography) -> Self {
        HFile {
            h: h.to_rows(),
            normalization: h.normalization().as_str(),
        }
    }
}

/// JSON with one top-level key a line and every value compact: readable, and `inliers` does
/// not take a thousand lines.
#[derive(Debug, Default)]
struct TopLevelLines {
    depth: usize,
}

impl Formatter for TopLevelLines {
    fn begin_object<W: ?Sized + Write>(&mut self, w: &mut W) -> io::Result<()> {
        self.depth += 1;
        w.write_all(b"{")
    }

    fn end_object<W: ?Sized + Write>(&mut self, w: &mut W) -> io::Result<()> {
        self.depth -= 1;
        w.write_all(if self.depth == 0 { b"\n}" } else { b"}" })
    }

    fn begin_object_key<W: ?Sized + Write>(&mut self, w: &mut W, first: bool) -> io::Result<()> {
        match (self.depth, first) {
            (1, true) => w.write_all(b"\n  "),
            (1, false) => w.write_all(b",\n  "),
            (_, true) => Ok(()),
            (_, false) => w.write_all(b", "),
        }
    }

    fn begin_object_value<W: ?Sized + Write>(&mut self, w: &mut W) -> io::Result<()> {
        w.write_all(b": ")
    }

    fn begin_array_value<W: ?Sized + Write>(&mut self, w: &mut W, first: bool) -> io::Result<()> {
        if first {
            Ok(())
        } else {
            w.write_all(b", ")
        }
    }

    fn write_f64<W: ?Sized + Write>(&mut self, w: &mut W, v: f64) -> io::Result<()> {
        CompactFormatter.write_f64(w, unsigned_zero(v))
    }
}

/// `v`, with `-0.0` as `0.0`: a sign on zero means nothing to a reader of H or of a point
/// (it is an artefact of the arithmetic), and `-0.0` in the output only confuses.
fn unsigned_zero(v: f64) -> f64 {
    if v == 0.0 {
        0.0
    } else {
        v
    }
}

/// Write `value` as JSON, one top-level key a line, and a final newline.
pub fn write_json<W: Write + ?Sized, T: Serialize>(w: &mut W, value: &T) -> io::Result<()> {
    let mut ser = serde_json::Serializer::with_formatter(&mut *w, TopLevelLines::default());
    value.serialize(&mut ser).map_err(io::Error::from)?;
    w.write_all(b"\n")
}

/// Write a number in its shortest round-trip form (`1.0`, `9.349207674238633`, `1e-7`).
/// `-0.0` is written `0.0`.
pub fn write_number<W: Write + ?Sized>(w: &mut W, v: f64) -> io::Result<()> {
    serde_json::to_writer(&mut *w, &unsigned_zero(v)).map_err(io::Error::from)
}

/// Write H as 3 lines of 3 numbers separated by `sep` (a valid H file).
pub fn write_rows<W: Write + ?Sized>(w: &mut W, rows: &[[f64; 3]; 3], sep: &str) -> io::Result<()> {
    for row in rows {
        for (i, v) in row.iter().enumerate() {
            if i > 0 {
                w.write_all(sep.as_bytes())?;
            }
            write_number(w, *v)?;
        }
        w.write_all(b"\n")?;
    }
    Ok(())
}

/// Write an H in the chosen format: `json` writes `value` (which has an "H" key), `text` and
/// `csv` write only the matrix `rows`.
pub fn write_h<W: Write + ?Sized, T: Serialize>(
    w: &mut W,
    format: HFormat,
    rows: &[[f64; 3]; 3],
    value: &T,
) -> io::Result<()> {
    match format {
        HFormat::Json => write_json(w, value),
        HFormat::Text => write_rows(w, rows, " "),
        HFormat::Csv => write_rows(w, rows, ","),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn json_layout_and_non_finite_values() {
        let mut r = SolveReport::basic(
            [[1.0, 0.0, 0.5], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]],
            "h33",
            "msac",
            4,
        );
        r.degeneracy = Some(DegeneracyJson {
            off_line_inliers: 3,
            conditioning: 0.25,
            singular_gap: f64::INFINITY,
            spread: 1e-7,
        });
        let mut buf = Vec::new();
        write_json(&mut buf, &r).unwrap();
        let s = String::from_utf8(buf).unwrap();
        assert_eq!(
            s,
            "{\n  \"H\": [[1.0, 0.0, 0.5], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]],\n  \"normalization\": \"h33\",\n  \
             \"method\": \"msac\",\n  \"num_points\": 4,\n  \"degeneracy\": {\"off_line_inliers\": 3, \
             \"conditioning\": 0.25, \"singular_gap\": null, \"spread\": 1e-7}\n}\n"
        );
        let v: serde_json::Value = serde_json::from_str(&s).unwrap();
        assert!(v["degeneracy"]["singular_gap"].is_null());
    }

    #[test]
    fn text_rows_round_trip() {
        let rows = [
            [9.349207674238633, -1.0, 0.1],
            [0.0, 1.0, 2.0],
            [1e-7, 0.0, 1.0],
        ];
        let mut buf = Vec::new();
        write_rows(&mut buf, &rows, " ").unwrap();
        let s = String::from_utf8(buf).unwrap();
        assert_eq!(s, "9.349207674238633 -1.0 0.1\n0.0 1.0 2.0\n1e-7 0.0 1.0\n");
    }

    #[test]
    fn negative_zero_is_written_as_zero() {
        let rows = [[-0.0, 1.0, -0.0], [0.0, -2.5, 0.0], [-0.0, -0.0, 1.0]];
        let mut buf = Vec::new();
        write_rows(&mut buf, &rows, " ").unwrap();
        assert_eq!(
            String::from_utf8(buf).unwrap(),
            "0.0 1.0 0.0\n0.0 -2.5 0.0\n0.0 0.0 1.0\n"
        );
        let mut buf = Vec::new();
        write_json(
            &mut buf,
            &HFile {
                h: rows,
                normalization: "h33",
            },
        )
        .unwrap();
        let s = String::from_utf8(buf).unwrap();
        assert!(!s.contains("-0"), "{s}");
        assert!(
            s.contains("[[0.0, 1.0, 0.0], [0.0, -2.5, 0.0], [0.0, 0.0, 1.0]]"),
            "{s}"
        );
    }
}
