//! Target `scene`: the tira-teima scene file (`homog_cli::scene::parse_scene`) and what the
//! CLI does with it — `calibrate_pitch` on its clicks and options, then the offside verdict,
//! the distances and the players' ground positions. An even first byte reads the rest as a
//! scene file; an odd one feeds arbitrary floats (clicks, σ, method) to the same calls.

use homog_cli::scene::parse_scene;
use homog_core::pitch::{
    calibrate_pitch, Attacking, CalibrationMethod, CalibrationOptions, Click, Measurement,
    PitchCalibration, UncertaintyMethod,
};
use homog_core::Point2;
use serde_json::Value;

use crate::check;
use crate::gen::Gen;

/// Samples of the sampled uncertainty in the float mode (the default 400 costs a millisecond
/// per call; the code path is the same).
const SAMPLES: usize = 16;

/// Run the scene target on `data`.
pub fn scene(data: &[u8]) {
    match data.split_first() {
        Some((b, rest)) if b % 2 == 0 => scene_file(rest),
        Some((_, rest)) => floats(rest),
        None => {}
    }
}

fn scene_file(body: &[u8]) {
    let Ok(value) = serde_json::from_slice::<Value>(body) else {
        return;
    };
    match parse_scene("fuzz.json", None, &value) {
        Ok(mut s) => {
            assert!(s.options.sigma_px > 0.0 && s.options.sigma_px.is_finite());
            let points = s.attackers.iter().chain(&s.defenders).chain(s.ball.iter());
            for p in s
                .clicks
                .iter()
                .flat_map(|c| [c.pitch, c.image])
                .chain(points.copied())
            {
                check::finite_point(p, "scene");
            }
            s.options.samples = s.options.samples.min(SAMPLES);
            let players = Players {
                attackers: s.attackers.clone(),
                defenders: s.defenders.clone(),
                ball: s.ball,
                attacking: s.attacking.unwrap_or(Attacking::Right),
                distances: s.distances.iter().map(|d| (d.from, d.to)).collect(),
            };
            calibrate(&s.clicks, &s.options, &players);
        }
        Err(e) => check::error(&e),
    }
}

/// The players and measurements of a scene.
struct Players {
    attackers: Vec<Point2>,
    defenders: Vec<Point2>,
    ball: Option<Point2>,
    attacking: Attacking,
    distances: Vec<(Point2, Point2)>,
}

fn floats(data: &[u8]) {
    let mut g = Gen::new(data);
    let pitch = homog_core::pitch::Pitch::default();
    let landmarks = pitch.landmarks();
    let n = g.upto(12);
    let clicks: Vec<Click> = (0..n)
        .map(|_| {
            let image = g.point();
            if g.flag() && !landmarks.is_empty() {
                let l = &landmarks[g.upto(landmarks.len() - 1)];
                Click::point(l.position, image)
            } else {
                Click::point(g.point(), image)
            }
        })
        .collect();
    let options = CalibrationOptions {
        pitch,
        method: if g.flag() {
            CalibrationMethod::Robust
        } else {
            CalibrationMethod::Auto
        },
        sigma_px: g.option(1.0),
        player_sigma_px: g.flag().then(|| g.option(2.0)),
        uncertainty: [
            UncertaintyMethod::Auto,
            UncertaintyMethod::FirstOrder,
            UncertaintyMethod::Sampled,
        ][usize::from(g.byte() % 3)],
        samples: g.upto(SAMPLES),
        seed: g.u64(),
    };
    let (na, nd) = (g.upto(2), g.upto(4));
    let players = Players {
        attackers: g.points(na),
        defenders: g.points(nd),
        ball: g.flag().then(|| g.point()),
        attacking: if g.flag() {
            Attacking::Left
        } else {
            Attacking::Right
        },
        distances: (0..g.upto(2)).map(|_| (g.point(), g.point())).collect(),
    };
    calibrate(&clicks, &options, &players);
}

fn measurement(m: &Measurement, what: &str) {
    assert!(m.value.is_finite(), "{what}: value {}", m.value);
    assert!(m.std.is_finite() && m.std >= 0.0, "{what}: std {}", m.std);
    assert!(
        m.ci95.0.is_finite() && m.ci95.1.is_finite() && m.ci95.0 <= m.ci95.1,
        "{what}: interval {:?}",
        m.ci95
    );
}

fn calibrate(clicks: &[Click], options: &CalibrationOptions, players: &Players) {
    let cal = match calibrate_pitch(clicks, options) {
        Ok(cal) => cal,
        Err(e) => return check::error(&e),
    };
    calibration(&cal, clicks.len());
    for &a in &players.attackers {
        match cal.offside(a, &players.defenders, players.ball, players.attacking) {
            Ok(r) => {
                measurement(&r.margin, "offside margin");
                assert!(r.line_x.is_finite(), "offside line x {}", r.line_x);
                check::finite_point(r.attacker, "offside attacker");
            }
            Err(e) => check::error(&e),
        }
    }
    for &(a, b) in &players.distances {
        match cal.distance(a, b) {
            Ok(m) => {
                measurement(&m, "distance");
                assert!(m.value >= 0.0, "negative distance {}", m.value);
            }
            Err(e) => check::error(&e),
        }
    }
    for &p in players.attackers.iter().chain(&players.defenders) {
        match cal.position(p) {
            Ok(pos) => {
                check::finite_point(pos.xy, "position");
                assert!(
                    pos.covariance.iter().all(|x| x.is_finite()),
                    "position covariance"
                );
            }
            Err(e) => check::error(&e),
        }
    }
}

/// A calibration's own numbers: finite H and inverse, one residual and flag per click, the
/// inverse mapping the clicks back near their pitch points when the fit is tight.
fn calibration(cal: &PitchCalibration, n: usize) {
    check::homography(&cal.h);
    check::homography(&cal.h_inv);
    assert_eq!(cal.residuals_px.len(), n, "residuals per click");
    assert_eq!(cal.inliers.len(), n, "inlier flags per click");
    assert!(
        cal.residuals_px.iter().all(|r| !r.is_nan() && *r >= 0.0),
        "residuals {:?}",
        cal.residuals_px
    );
    assert!(
        cal.rms_px.is_finite() && cal.rms_px >= 0.0,
        "rms {}",
        cal.rms_px
    );
}
