//! `homog project`: map points through H (or H⁻¹), streaming: a line is written as soon as it
//! is read (output is flushed whenever no further complete input line is buffered).

use std::io::{Read, Write};

use anyhow::{anyhow, bail, Context, Result};
use homog_core::{Homography, Point2};

use crate::cli::PointFormat;
use crate::cmd::Status;
use crate::config::ProjectConfig;
use crate::input::{json_error, peek_first_byte, points_of, read_homography, Plan, Table};
use crate::output::{self, write_number};

/// Writes mapped points in the chosen format.
struct PointSink {
    format: PointFormat,
    count: usize,
}

impl PointSink {
    fn begin(&self, w: &mut dyn Write) -> std::io::Result<()> {
        match self.format {
            PointFormat::Text => Ok(()),
            PointFormat::Csv => w.write_all(b"u,v\n"),
            PointFormat::Json => w.write_all(b"{\"points\": ["),
        }
    }

    fn point(&mut self, w: &mut dyn Write, p: Point2) -> std::io::Result<()> {
        match self.format {
            PointFormat::Text | PointFormat::Csv => {
                write_number(w, p.x)?;
                w.write_all(if self.format == PointFormat::Csv {
                    b","
                } else {
                    b" "
                })?;
                write_number(w, p.y)?;
                w.write_all(b"\n")?;
            }
            PointFormat::Json => {
                w.write_all(if self.count == 0 { b"[" } else { b", [" })?;
                write_number(w, p.x)?;
                w.write_all(b", ")?;
                write_number(w, p.y)?;
                w.write_all(b"]")?;
            }
        }
        self.count += 1;
        Ok(())
    }

    fn end(&self, w: &mut dyn Write) -> std::io::Result<()> {
        match self.format {
            PointFormat::Json => w.write_all(b"]}\n"),
            _ => Ok(()),
        }
    }
}

/// `place` (only evaluated on error) names the input position, e.g. `points.txt:3`.
fn map_point(h: &Homography, p: Point2, place: impl FnOnce() -> String) -> Result<Point2> {
    // the core's input rule: a coordinate beyond MAX_COORDINATE is a unit error, not a point
    if !(p.x.abs().max(p.y.abs()) <= homog_core::MAX_COORDINATE)
        && p.x.is_finite()
        && p.y.is_finite()
    {
        bail!(
            "{}: coordinate of ({}, {}) is too large (|value| > {:e}; rescale the points)",
            place(),
            p.x,
            p.y,
            homog_core::MAX_COORDINATE
        );
    }
    h.try_map(p).ok_or_else(|| {
        anyhow!(
            "{}: point ({}, {}) maps to infinity under the homography",
            place(),
            p.x,
            p.y
        )
    })
}

/// Run `homog project`.
pub fn run(cfg: &ProjectConfig) -> Result<Status> {
    let h = read_homography(&cfg.homography)?;
    let h = if cfg.inverse {
        h.inverse().ok_or_else(|| {
            anyhow!(
                "{}: the homography is not invertible",
                cfg.homography.name()
            )
        })?
    } else {
        h
    };
    let name = cfg.input.name();
    let mut reader = cfg.input.open()?;
    let mut skipped = 0;
    let first = peek_first_byte(&mut reader, &mut skipped).with_context(|| name.clone())?;
    let mut out = output::stdout();
    let mut sink = PointSink {
        format: cfg.format,
        count: 0,
    };
    sink.begin(&mut out)?;
    if first == Some(b'{') {
        if cfg.columns.is_some() {
            anyhow::bail!("{name}: --columns does not apply to JSON input");
        }
        let mut text = String::new();
        reader
            .read_to_string(&mut text)
            .with_context(|| name.clone())?;
        let v: serde_json::Value =
            serde_json::from_str(&text).map_err(|e| json_error(&name, &e, skipped))?;
        let obj = v
            .as_object()
            .ok_or_else(|| anyhow!("{name}: expected a JSON object with \"points\""))?;
        let pts = points_of(obj, "points").map_err(|e| anyhow!("{name}: {e}"))?;
        for (i, p) in pts.into_iter().enumerate() {
            let q = map_point(&h, p, || format!("{name}: \"points\"[{i}]"))?;
            sink.point(&mut out, q)?;
        }
    } else {
        let mut table = Table::new(name.clone(), reader, skipped);
        let header = table.header()?.map(<[String]>::to_vec);
        let plan = Plan::new(header.as_deref(), cfg.columns.as_deref(), 2, None)
            .with_context(|| name.clone())?;
        let mut vals = Vec::with_capacity(2);
        loop {
            // Streaming: before a read that may block, push out what is already mapped.
            if !table.reader().buffer().contains(&b'\n') {
                out.flush()?;
            }
            let Some((line, s)) = table.next_row()? else {
                break;
            };
            plan.parse_into(s, &mut vals)
                .map_err(|e| anyhow!("{name}:{line}: {e}"))?;
            let &[x, y, ..] = vals.as_slice() else {
                bail!("{name}:{line}: expected 2 numbers");
            };
            let q = map_point(&h, Point2::new(x, y), || format!("{name}:{line}"))?;
            sink.point(&mut out, q)?;
        }
    }
    sink.end(&mut out)?;
    out.flush()?;
    Ok(Status::Success)
}
