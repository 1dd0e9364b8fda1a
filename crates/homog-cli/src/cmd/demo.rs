//! `homog demo`: the main job on built-in data, as a readable report. One function per
//! section; add a section by writing `fn section_name(w) -> Result<()>` and listing it in
//! [`SECTIONS`].
//!
//! Section 3 embeds the BostonLib pair of the homogr set (Lebeda, Matas, Chum, BMVC 2012) from
//! `tests/data/homogr/` (its provenance: `tests/data/README.md`). Sections 4 and 5 are the two
//! applications: the tira-teima on a rendered broadcast frame and the robot calibration from
//! rendered images.

use std::io::Write;
use std::time::Instant;

use anyhow::{anyhow, bail, Context, Result};
use homog_core::synth::Problem;
use homog_core::{estimate_homography, homography_gauss_jordan, Point2, RobustOptions};

use crate::cmd::demo_section::{Section, BUILD};
use crate::cmd::Status;
use crate::input::{parse_homography, Plan, Table};
use crate::output;

const BOSTONLIB_PTS: &str = include_str!("../../../../tests/data/homogr/BostonLib_pts.txt");
const BOSTONLIB_MODEL: &str = include_str!("../../../../tests/data/homogr/BostonLib_model.txt");

/// The report's sections, in order.
const SECTIONS: [Section; 5] = [
    seed_000,
    synthetic,
    real_pair,
    crate::cmd::demo_tira_teima::section,
    crate::cmd::demo_robot::section,
];

/// Run `homog demo`.
pub fn run() -> Result<Status> {
    let mut out = output::stdout();
    for (i, section) in SECTIONS.iter().enumerate() {
        if i > 0 {
            writeln!(out)?;
        }
        section(&mut out)?;
    }
    out.flush()?;
    Ok(Status::Success)
}

/// (1) Seed 000's Fig. 27 system by Gauss–Jordan, next to the thesis' printed Fig. 28 values.
fn seed_000(w: &mut dyn Write) -> Result<()> {
    let pitch = [(93.5, 21.0), (93.5, 57.66), (104.5, 28.34), (110.0, 75.0)];
    let image = [(-119.0, -90.0), (-147.0, 32.0), (63.0, -40.0), (34.5, 54.0)];
    // Fig. 28 as printed: h11 … h33, then s1 … s3.
    let thesis = [
        9.36, -1.22, -903.30, 0.20, 1.69, -94.91, 0.01, 0.01, -0.97, 0.45, 0.67, 0.64,
    ];
    let src: Vec<Point2> = pitch.iter().map(|&(x, y)| Point2::new(x, y)).collect();
    let dst: Vec<Point2> = image.iter().map(|&(x, y)| Point2::new(x, y)).collect();
    let sol = homography_gauss_jordan(&src, &dst)?;
    writeln!(
        w,
        "1. Seed 000, Fig. 27: pitch (m) → image (px), solved by Gauss–Jordan (12 unknowns)"
    )?;
    for (p, q) in pitch.iter().zip(&image) {
        writeln!(
            w,
            "     ({:>5}, {:>5})  →  ({:>6}, {:>5})",
            p.0, p.1, q.0, q.1
        )?;
    }
    writeln!(
        w,
        "   H at the seed's scale and the scales s1..s3, next to the thesis' Fig. 28:"
    )?;
    writeln!(w, "     {:<5} {:>14} {:>10}", "", "homog", "Fig. 28")?;
    // nalgebra iterates column-major: the transpose's entries come out row-major
    let ours: Vec<f64> = (sol.h.transpose().iter().copied())
        .chain(sol.scales)
        .collect();
    let names = [
        "h11", "h12", "h13", "h21", "h22", "h23", "h31", "h32", "h33", "s1", "s2", "s3",
    ];
    for ((name, v), t) in names.iter().zip(&ours).zip(thesis) {
        writeln!(w, "     {name:<5} {v:>14.4} {t:>10.2}")?;
    }
    let h = sol.homography()?;
    let worst = src
        .iter()
        .zip(&dst)
        .map(|(p, q)| (h.map(*p) - q).norm())
        .fold(0.0, f64::max);
    writeln!(w, "   the four points are reproduced to {worst:.1e} px")?;
    Ok(())
}

/// (2) A robust estimate on a synthetic problem with ground truth.
fn synthetic(w: &mut dyn Write) -> Result<()> {
    let (n, ratio, sigma, seed) = (1000, 0.5, 1.0, 0);
    let p = Problem::generate(n, ratio, sigma, seed);
    let opts = RobustOptions::default();
    let t = Instant::now();
    let r = estimate_homography(&p.src, &p.dst, &opts)?;
    let ms = t.elapsed().as_secs_f64() * 1e3;
    let truth = p.is_inlier.iter().filter(|b| **b).count();
    let hits = r
        .inliers
        .iter()
        .zip(&p.is_inlier)
        .filter(|(a, b)| **a && **b)
        .count();
    writeln!(
        w,
        "2. Robust estimate ({}, default options) on a synthetic problem: {n} matches, {:.0} % outliers, σ = {sigma} px, seed {seed}",
        opts.method,
        ratio * 100.0
    )?;
    writeln!(w, "     time            {ms:.2} ms{BUILD}")?;
    writeln!(
        w,
        "     inliers         {} found, {truth} true; {hits} of the found are true",
        r.num_inliers
    )?;
    writeln!(
        w,
        "     error to truth  {:.3} px (mean over the true inliers)",
        p.error_to_truth(&r.h)
    )?;
    writeln!(w, "     inlier rms      {:.3} px", r.rms)?;
    writeln!(
        w,
        "     iterations      {} ({} draws, {} LO runs, stop: {})",
        r.iterations,
        r.sample_draws,
        r.lo_runs,
        r.stop_reason.as_str()
    )?;
    Ok(())
}

/// (3) The BostonLib pair: estimate on the tentative matches, score on the 8 validation points.
fn real_pair(w: &mut dyn Write) -> Result<()> {
    let name = "BostonLib_pts.txt";
    let mut table = Table::new(name, BOSTONLIB_PTS.as_bytes(), 0);
    let plan = Plan::new(None, None, 7, None)?;
    let (mut src, mut dst, mut val) = (Vec::new(), Vec::new(), Vec::new());
    let mut v = Vec::with_capacity(7);
    while let Some((line, s)) = table.next_row()? {
        plan.parse_into(s, &mut v)
            .map_err(|e| anyhow!("{name}:{line}: {e}"))?;
        let &[x, y, _, u, w, _, validation, ..] = v.as_slice() else {
            bail!("{name}:{line}: expected 7 numbers");
        };
        let (a, b) = (Point2::new(x, y), Point2::new(u, w));
        if validation == 0.0 {
            src.push(a);
            dst.push(b);
        } else {
            val.push(a);
        }
    }
    // The model maps B → A; the A → B ground truth is its inverse.
    let b_to_a = parse_homography("BostonLib_model.txt", BOSTONLIB_MODEL)?;
    let truth = b_to_a
        .inverse()
        .context("BostonLib_model.txt is not invertible")?;
    let opts = RobustOptions::default();
    let t = Instant::now();
    let r = estimate_homography(&src, &dst, &opts)?;
    let ms = t.elapsed().as_secs_f64() * 1e3;
    let errors: Vec<f64> = val
        .iter()
        .map(|a| (r.h.map(*a) - truth.map(*a)).norm())
        .collect();
    let mean = errors.iter().sum::<f64>() / errors.len().max(1) as f64;
    let max = errors.iter().copied().fold(0.0, f64::max);
    writeln!(
        w,
        "3. Real pair: homogr/BostonLib (Lebeda, Matas, Chum, BMVC 2012), image A → image B"
    )?;
    writeln!(
        w,
        "     matches         {} tentative (flag 0), {} validation points (flag 1)",
        src.len(),
        val.len()
    )?;
    writeln!(
        w,
        "     time            {ms:.2} ms ({}, default options)",
        opts.method
    )?;
    writeln!(
        w,
        "     inliers         {} ({:.0} %)",
        r.num_inliers,
        100.0 * r.num_inliers as f64 / src.len().max(1) as f64
    )?;
    writeln!(
        w,
        "     validation      mean error {mean:.2} px, max {max:.2} px (vs the inverse of BostonLib_model.txt)"
    )?;
    Ok(())
}
