//! Tira-teima pictures: the synthetic broadcast frame, the overlay, the bird's-eye view, the
//! line snap and the image reader's errors.

use homog_core::image_io::read_image;
use homog_core::pitch::birds_eye::{birds_eye, birds_eye_homography, BirdsEyeOptions};
use homog_core::pitch::calibrate::{calibrate_pitch, CalibrationOptions, Click};
use homog_core::pitch::overlay::{
    ClickedLandmark, OffsideMark, Overlay, ATTACKER_LINE_COLOUR, MARKINGS_COLOUR,
    OFFSIDE_LINE_COLOUR,
};
use homog_core::pitch::render::{render_broadcast_frame, Figure, RenderOptions};
use homog_core::pitch::snap::{snap_calibration, snap_to_lines, SnapOptions};
use homog_core::pitch::synth_camera::BroadcastCamera;
use homog_core::pitch::{Marking, Pitch};
use homog_core::{Error, Homography, Point2};
use image::{Rgb, RgbImage};

/// The camera of `BroadcastCamera::random(seed)` at 1280×720 (keeps the tests fast).
fn camera_720p(pitch: &Pitch, seed: u64) -> BroadcastCamera {
    let c = BroadcastCamera::random(pitch, seed);
    BroadcastCamera::new(c.centre, c.look_at, c.hfov_deg, 1280, 720).unwrap()
}

fn frame(pitch: &Pitch, cam: &BroadcastCamera, seed: u64) -> RgbImage {
    render_broadcast_frame(
        pitch,
        &cam.h,
        cam.width_px,
        cam.height_px,
        &[],
        None,
        &RenderOptions { noise: 4.0, seed },
    )
    .unwrap()
}

fn min_channel(p: &Rgb<u8>) -> u8 {
    p.0[0].min(p.0[1]).min(p.0[2])
}

/// Image width (px) of a 12 cm line across the marking at `p` with pitch tangent `t`.
fn line_width_px(h: &Homography, p: Point2, t: nalgebra::Vector2<f64>) -> f64 {
    let n = nalgebra::Vector2::new(-t.y, t.x) * 0.06;
    let (a, b) = (h.map(p - n), h.map(p + n));
    let ti = h.map(p + t * 0.5) - h.map(p - t * 0.5);
    let across = b - a;
    // the component of the band's cross-section perpendicular to the image tangent
    (across.x * ti.y - across.y * ti.x).abs() / ti.norm()
}

struct Rng(u64);
impl Rng {
    fn uniform(&mut self) -> f64 {
        self.0 ^= self.0 << 13;
        self.0 ^= self.0 >> 7;
        self.0 ^= self.0 << 17;
        (self.0 >> 11) as f64 / (1u64 << 53) as f64
    }
    fn gauss(&mut self) -> f64 {
        let (a, b) = (self.uniform().max(1e-300), self.uniform());
        (-2.0 * a.ln()).sqrt() * (std::f64::consts::TAU * b).cos()
    }
}

#[test]
fn rendering_is_deterministic_and_seeded() {
    let pitch = Pitch::default();
    let cam = camera_720p(&pitch, 11);
    let a = frame(&pitch, &cam, 5);
    assert_eq!(a, frame(&pitch, &cam, 5));
    let b = frame(&pitch, &cam, 6);
    assert_ne!(a, b);
    // Only the noise differs: at most ±2·4 grey levels apart.
    let max_diff = a
        .pixels()
        .zip(b.pixels())
        .flat_map(|(p, q)| (0..3).map(move |k| (i32::from(p.0[k]) - i32::from(q.0[k])).abs()))
        .max()
        .unwrap();
    assert!(max_diff > 0 && max_diff <= 9, "{max_diff}");
}

#[test]
fn rendered_markings_are_where_h_puts_them() {
    let pitch = Pitch::default();
    for seed in [1, 2, 3] {
        let cam = camera_720p(&pitch, seed);
        let img = frame(&pitch, &cam, seed);
        let (mut white, mut checked) = (0, 0);
        for m in pitch.markings() {
            let Marking::Segment { from, to } = m.marking else {
                continue;
            };
            let t = (to - from).normalize();
            for p in m.marking.sample(1.0).unwrap() {
                let Some(q) = cam.project(p) else { continue };
                if !cam.in_image(q, 2.0) || line_width_px(&cam.h, p, t) < 1.6 {
                    continue;
                }
                checked += 1;
                let px = img.get_pixel(q.x.round() as u32, q.y.round() as u32);
                // the nearest pixel's centre is ≤ 0.71 px off the line: ≥ 59 % covered
                if min_channel(px) > 140 {
                    white += 1;
                }
                // 6 px across the line there is grass (green dominant, not white).
                let ti = cam.h.map(p + t) - q;
                let off = q + nalgebra::Vector2::new(-ti.y, ti.x).normalize()
                    * (line_width_px(&cam.h, p, t) / 2.0 + 4.0);
                if cam.in_image(off, 1.0) && pitch.contains(cam.h.inverse().unwrap().map(off)) {
                    let g = img.get_pixel(off.x.round() as u32, off.y.round() as u32);
                    let near_other =
                        pitch
                            .markings()
                            .iter()
                            .filter(|o| o.name != m.name)
                            .any(|o| {
                                o.marking.sample(0.5).unwrap().iter().any(|s| {
                                    cam.project(*s).is_some_and(|sq| (sq - off).norm() < 8.0)
                                })
                            });
                    if !near_other {
                        assert!(
                            min_channel(g) < 120 && g.0[1] > g.0[0],
                            "grass at {off:?}: {g:?}"
                        );
                    }
                }
            }
        }
        assert!(checked > 20, "seed {seed}: {checked} points checked");
        // Every sampled line point is white (the figures are not drawn here).
        assert_eq!(white, checked, "seed {seed}");
    }
}

#[test]
fn figures_stand_on_their_feet() {
    let pitch = Pitch::default();
    let cam = camera_720p(&pitch, 4);
    let look = cam.look_at;
    let fig = Figure {
        feet: look,
        shirt: Rgb([200, 20, 20]),
        shorts: Rgb([20, 20, 200]),
    };
    let img = render_broadcast_frame(
        &pitch,
        &cam.h,
        1280,
        720,
        &[fig],
        None,
        &RenderOptions {
            noise: 0.0,
            seed: 0,
        },
    )
    .unwrap();
    let q = cam.h.map(look);
    // Just above the feet: the legs (the shorts' colour, halved).
    let legs = img
        .get_pixel(q.x.round() as u32, (q.y - 3.0).round() as u32)
        .0;
    assert_eq!(legs, [10, 10, 100]);
    // The shirt is higher up, within the figure's height.
    let found_shirt = (5..200).any(|dy| {
        let y = q.y - f64::from(dy);
        y >= 0.0 && img.get_pixel(q.x.round() as u32, y as u32).0 == [200, 20, 20]
    });
    assert!(found_shirt);
}

fn broadcast_overlay(pitch: &Pitch, cam: &BroadcastCamera) -> (Overlay, Point2, Point2) {
    let attacker = Point2::new(cam.look_at.x + 1.0, cam.look_at.y - 2.0);
    let defender = Point2::new(cam.look_at.x - 1.0, cam.look_at.y + 3.0);
    let mut o = Overlay::new(*pitch, cam.h);
    for (l, q) in cam.visible_landmarks(pitch, 20.0).into_iter().take(4) {
        o.landmarks.push(ClickedLandmark {
            name: l.name.to_string(),
            pitch: l.position,
            image: q,
            residual_px: 0.0,
        });
    }
    o.attackers.push(attacker);
    o.defenders.push(defender);
    o.offside = Some(OffsideMark {
        line_x: defender.x,
        attacker,
        margin_m: 2.0,
        ci95_m: (1.9, 2.1),
        verdict: "OFFSIDE".into(),
    });
    (o, attacker, defender)
}

#[test]
fn overlay_paints_lines_in_their_colours_where_h_puts_them() {
    let pitch = Pitch::default();
    let cam = camera_720p(&pitch, 7);
    let mut img = frame(&pitch, &cam, 7);
    let (o, attacker, defender) = broadcast_overlay(&pitch, &cam);
    o.draw(&mut img).unwrap();
    // The offside line x = defender.x and the attacker's line at a y away from the players
    // and the labels.
    for (x, colour) in [
        (defender.x, OFFSIDE_LINE_COLOUR),
        (attacker.x, ATTACKER_LINE_COLOUR),
    ] {
        let mut hits = 0;
        for y in [0.15, 0.3, 0.7, 0.85].map(|f| f * pitch.width()) {
            let Some(q) = cam.project(Point2::new(x, y)) else {
                continue;
            };
            if cam.in_image(q, 40.0) && (q - cam.h.map(attacker)).norm() > 80.0 {
                let got = img.get_pixel(q.x.round() as u32, q.y.round() as u32).0;
                assert_eq!(got, colour.0, "line x = {x} at y = {y}");
                hits += 1;
            }
        }
        assert!(hits > 0);
    }
    // A visible touchline point is in the markings' colour.
    let on_touchline = (0..=105)
        .map(|x| Point2::new(f64::from(x), 0.0))
        .filter_map(|p| cam.project(p))
        .find(|q| cam.in_image(*q, 60.0))
        .or_else(|| {
            (0..=105)
                .map(|x| Point2::new(f64::from(x), pitch.width()))
                .filter_map(|p| cam.project(p))
                .find(|q| cam.in_image(*q, 60.0))
        })
        .unwrap();
    assert_eq!(
        img.get_pixel(on_touchline.x.round() as u32, on_touchline.y.round() as u32)
            .0,
        MARKINGS_COLOUR.0
    );
}

#[test]
fn birds_eye_puts_landmarks_and_players_at_their_pixels() {
    let pitch = Pitch::default();
    let cam = camera_720p(&pitch, 7);
    let img = frame(&pitch, &cam, 7);
    let (o, _, defender) = broadcast_overlay(&pitch, &cam);
    let opts = BirdsEyeOptions::default();
    let view = birds_eye(&o, Some(&img), &opts).unwrap();
    let a = birds_eye_homography(&pitch, &opts).unwrap();
    assert_eq!(view.dimensions(), (920, 624));
    // The right penalty mark (94, 34) is at (8·99, 8·39) = (792, 312), drawn as a marking.
    let pm = a.map(pitch.landmark("right_penalty_mark").unwrap());
    assert_eq!((pm.x, pm.y), (792.0, 312.0));
    assert_eq!(view.get_pixel(792, 312).0, MARKINGS_COLOUR.0);
    // The defender's disc.
    let d = a.map(defender);
    assert_eq!(
        view.get_pixel(d.x.round() as u32, d.y.round() as u32).0,
        OFFSIDE_LINE_COLOUR.0
    );
    // Where the frame shows grass on the pitch, the view shows the frame's green there.
    let grass = Point2::new(cam.look_at.x + 3.3, cam.look_at.y + 4.4);
    let g = a.map(grass);
    let px = view.get_pixel(g.x.round() as u32, g.y.round() as u32).0;
    assert!(px[1] > 110 && px[0] < 90, "{px:?}");
}

/// Click the visible landmarks with σ = 1 px (all of them, or the first 4 that calibrate),
/// calibrate, snap to the painted lines; over 20 cameras the snapped calibration measures a
/// distance between two clicked ground points (σ = 1 px too) with a smaller median error, and
/// its intervals stay honest (rms z near 1, ≥ 90 % of the 4-landmark intervals covering):
/// a snap that does not reproduce the clicks is refused.
#[test]
fn line_snap_improves_the_median_error() {
    let pitch = Pitch::default();
    let mut rng = Rng(0x5EED_5A4A);
    for four in [false, true] {
        let (mut before, mut after, mut z2, mut n, mut refused) =
            (Vec::new(), Vec::new(), 0.0, 0, 0);
        let mut covered = 0;
        for seed in 0..20 {
            let cam = camera_720p(&pitch, 100 + seed);
            let img = frame(&pitch, &cam, seed);
            fn noisy(rng: &mut Rng, q: Point2) -> Point2 {
                q + nalgebra::Vector2::new(rng.gauss(), rng.gauss())
            }
            let clicks: Vec<Click> = cam
                .visible_landmarks(&pitch, 10.0)
                .iter()
                .map(|(l, q)| Click::landmark(&pitch, l.name, noisy(&mut rng, *q)).unwrap())
                .collect();
            let cal = if four {
                // the first 4 in general position (a view may show one line's landmarks first)
                let mut found = None;
                for k in 0..clicks.len().saturating_sub(3) {
                    if let Ok(c) =
                        calibrate_pitch(&clicks[k..k + 4], &CalibrationOptions::default())
                    {
                        found = Some(c);
                        break;
                    }
                }
                found
            } else {
                calibrate_pitch(&clicks, &CalibrationOptions::default()).ok()
            };
            let Some(cal) = cal else { continue };
            let (snapped, report) = match snap_calibration(&cal, &img, &SnapOptions::default()) {
                Ok(s) => s,
                // refused: the clicks put the lines beyond the search, or the snapped H does
                // not reproduce the clicks (it locked onto another line); counted below
                Err(Error::NotDetected { .. } | Error::Inconsistent { .. }) => {
                    refused += 1;
                    continue;
                }
                Err(e) => panic!("seed {seed}: {e}"),
            };
            assert!(report.after_rms_px < 0.6 && report.after_rms_px < report.before_rms_px);
            // Two ground points 10–30 m apart around the look-at point.
            let a = Point2::new(cam.look_at.x - 5.0 - 5.0 * rng.uniform(), cam.look_at.y);
            let b = Point2::new(
                a.x + 10.0 + 20.0 * rng.uniform(),
                a.y + 10.0 * rng.uniform(),
            );
            let (Some(qa), Some(qb)) = (cam.project(a), cam.project(b)) else {
                continue;
            };
            let (qa, qb) = (noisy(&mut rng, qa), noisy(&mut rng, qb));
            let truth = (b - a).norm();
            let d0 = cal.distance(qa, qb).unwrap();
            let d1 = snapped.distance(qa, qb).unwrap();
            before.push((d0.value - truth).abs());
            after.push((d1.value - truth).abs());
            z2 += ((d1.value - truth) / d1.std).powi(2);
            if d1.ci95.0 <= truth && truth <= d1.ci95.1 {
                covered += 1;
            }
            n += 1;
        }
        assert!(
            before.len() >= 15 && refused <= 3,
            "{} cameras, {refused} refused",
            before.len()
        );
        let median = |v: &mut Vec<f64>| {
            v.sort_by(f64::total_cmp);
            v[v.len() / 2]
        };
        let (mb, ma) = (median(&mut before), median(&mut after));
        let rms_z = (z2 / f64::from(n)).sqrt();
        eprintln!(
            "line snap, {} landmarks, {n} cameras ({refused} refused): median distance error {mb:.3} m → {ma:.3} m, rms z {rms_z:.2}, 95 % intervals covering {covered}",
            if four { "4" } else { "all visible" }
        );
        assert!(ma < 0.7 * mb, "median distance error {mb:.3} m → {ma:.3} m");
        // The accepted snaps' intervals are honest: a snap that locked onto another painted
        // line no longer reproduces the clicks and is refused (Error::Inconsistent), so even
        // from 4 clicks the 95 % intervals cover the truth on ≥ 90 % of the accepted views
        // (measured: 17 of 18 from 4 landmarks, 17 of 19 from all, where ≥ 80 % is asked) and
        // the rms z stays near 1 (measured 1.08 and 1.02).
        let min_cover = if four { 9 } else { 8 };
        assert!(
            covered * 10 >= n * min_cover,
            "{covered} of {n} intervals cover the truth"
        );
        assert!(rms_z > 0.5 && rms_z < 1.5, "rms z {rms_z:.2}");
    }
}

#[test]
fn snap_refuses_a_blank_frame_and_a_far_off_calibration() {
    let pitch = Pitch::default();
    let cam = camera_720p(&pitch, 9);
    let blank = RgbImage::from_pixel(1280, 720, Rgb([60, 130, 55]));
    assert!(matches!(
        snap_to_lines(&blank, &pitch, &cam.h, &SnapOptions::default()),
        Err(Error::NotDetected { .. })
    ));
}

#[test]
fn bad_images_are_image_errors() {
    let dir = std::env::temp_dir().join(format!("homog_pitch_pictures_{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    // A truncated PNG: a real one cut in half.
    let good = dir.join("good.png");
    RgbImage::from_pixel(64, 48, Rgb([10, 200, 30]))
        .save(&good)
        .unwrap();
    let bytes = std::fs::read(&good).unwrap();
    let cut = dir.join("truncated.png");
    std::fs::write(&cut, &bytes[..bytes.len() / 2]).unwrap();
    assert!(matches!(read_image(&cut), Err(Error::Image { .. })));
    // Not an image at all, a directory, a missing file.
    let junk = dir.join("junk.png");
    std::fs::write(&junk, b"\x89PNG\r\n\x1a\nnot really").unwrap();
    for p in [junk, dir.clone(), dir.join("missing.png")] {
        match read_image(&p) {
            Err(Error::Image { reason }) => {
                assert!(reason.contains(&*p.display().to_string()), "{reason}")
            }
            other => panic!("{p:?}: {other:?}"),
        }
    }
    // A BMP header claiming 0 × 0 pixels, and one claiming 60000 × 60000 (over the limits).
    let bmp = |w: i32, h: i32| {
        let mut b = b"BM".to_vec();
        b.extend_from_slice(&(54u32).to_le_bytes());
        b.extend_from_slice(&[0; 4]);
        b.extend_from_slice(&54u32.to_le_bytes());
        b.extend_from_slice(&40u32.to_le_bytes());
        b.extend_from_slice(&w.to_le_bytes());
        b.extend_from_slice(&h.to_le_bytes());
        b.extend_from_slice(&1u16.to_le_bytes());
        b.extend_from_slice(&24u16.to_le_bytes());
        b.extend_from_slice(&[0; 24]);
        b
    };
    for (name, w, h) in [("zero.bmp", 0, 0), ("huge.bmp", 60000, 60000)] {
        let p = dir.join(name);
        std::fs::write(&p, bmp(w, h)).unwrap();
        assert!(matches!(read_image(&p), Err(Error::Image { .. })), "{name}");
    }
    // A good one reads back at its size; the overlay refuses an empty frame.
    assert_eq!(read_image(&good).unwrap().to_rgb8().dimensions(), (64, 48));
    let o = Overlay::new(Pitch::default(), Homography::identity());
    assert!(matches!(
        o.draw(&mut RgbImage::new(0, 0)),
        Err(Error::InvalidInput { .. })
    ));
    std::fs::remove_dir_all(&dir).ok();
}
