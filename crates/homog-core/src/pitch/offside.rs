//! Offside (IFAB Law 11) from clicked ground positions, with the margin's uncertainty.
//!
//! A player is in an offside position when he is in the opponents' half (the halfway line
//! itself does not count) and nearer to the opponents' goal line than both the ball and the
//! second-last opponent; level is not offside. So, with `s = +1` attacking towards
//! `x = length` ([`Attacking::Right`]) and `s = −1` towards `x = 0` ([`Attacking::Left`]), the
//! **offside line** is the one of these nearest the attacked goal line: the second-last
//! defender marked (with a single defender marked, that one — seed 000's two-player case), the
//! ball (if given), and the halfway line; the **margin** is `s·(x_attacker − x_line)` in metres,
//! positive beyond the line, and the verdict is offside iff the margin is > 0 (beyond
//! [`LEVEL_TOLERANCE_M`]). The margin's 95 %
//! interval comes from [`crate::pitch::uncertainty`] (the defining player is re-chosen in every
//! Monte Carlo draw); `too_close_to_call` is set when it contains 0.

use crate::error::{Error, Result};
use crate::pitch::calibrate::PitchCalibration;
use crate::pitch::uncertainty::Measurement;
use crate::types::Point2;

/// Margins within this distance of 0 (m) are "level" (onside): a micrometre, far below any
/// click's resolution, so that a level position computed in floating point is not offside.
pub const LEVEL_TOLERANCE_M: f64 = 1e-6;

/// Which goal line the attackers attack.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Attacking {
    /// Towards `x = length`.
    Right,
    /// Towards `x = 0`.
    Left,
}

impl Attacking {
    /// Parse `"right"` / `"left"`; anything else is an [`Error::UnknownName`] (with the nearest).
    ///
    /// ```
    /// use homog_core::pitch::offside::Attacking;
    /// assert_eq!(Attacking::parse("left").unwrap(), Attacking::Left);
    /// assert!(Attacking::parse("rigth").unwrap_err().to_string().contains("did you mean `right`"));
    /// ```
    pub fn parse(s: &str) -> Result<Attacking> {
        match s {
            "right" => Ok(Attacking::Right),
            "left" => Ok(Attacking::Left),
            _ => Err(Error::UnknownName {
                kind: "attacking direction",
                name: s.to_string(),
                suggestion: crate::pitch::model::nearest_name(s, ["right", "left"].into_iter())
                    .or_else(|| Some("right".to_string())),
            }),
        }
    }

    /// `"right"` / `"left"`.
    pub fn as_str(self) -> &'static str {
        match self {
            Attacking::Right => "right",
            Attacking::Left => "left",
        }
    }

    fn sign(self) -> f64 {
        match self {
            Attacking::Right => 1.0,
            Attacking::Left => -1.0,
        }
    }
}

/// What defines the offside line.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum LineDefinedBy {
    /// The defender with this index (in the order given): the second-last one, or the only one.
    Defender(usize),
    /// The ball, nearer the goal line than the second-last defender.
    Ball,
    /// The halfway line (the attacker cannot be offside in his own half).
    HalfwayLine,
}

impl LineDefinedBy {
    /// `"defender N"`, `"ball"` or `"halfway_line"`.
    pub fn label(self) -> String {
        match self {
            LineDefinedBy::Defender(i) => format!("defender {i}"),
            LineDefinedBy::Ball => "ball".into(),
            LineDefinedBy::HalfwayLine => "halfway_line".into(),
        }
    }
}

/// The verdict for one attacker.
#[derive(Debug, Clone, PartialEq)]
pub struct OffsideResult {
    /// In an offside position (margin > [`LEVEL_TOLERANCE_M`]; level is onside).
    pub offside: bool,
    /// The signed margin (m): positive = beyond the line (offside side), with std and interval.
    pub margin: Measurement,
    /// The margin's 95 % interval contains 0: the picture cannot decide.
    pub too_close_to_call: bool,
    /// What defines the offside line.
    pub defined_by: LineDefinedBy,
    /// The offside line's x (m).
    pub line_x: f64,
    /// The attacker's ground position (m).
    pub attacker: Point2,
    /// The offside line in the image (px): where `x = line_x` meets the two touchlines (a
    /// straight pitch line is straight in the image; the end points can lie outside the frame).
    pub line_image: [Point2; 2],
}

/// The offside line's x and what defines it for ground positions (m); `None` without defenders.
fn offside_line(
    defenders: &[Point2],
    ball: Option<Point2>,
    dir: Attacking,
    halfway_x: f64,
) -> (f64, LineDefinedBy) {
    let s = dir.sign();
    // Order the defenders by nearness to the attacked goal line (larger s·x first).
    let mut order: Vec<usize> = (0..defenders.len()).collect();
    order.sort_by(|a, b| (s * defenders[*b].x).total_cmp(&(s * defenders[*a].x)));
    let k = order[order.len().min(2) - 1];
    let mut best = (defenders[k].x, LineDefinedBy::Defender(k));
    if let Some(b) = ball {
        if s * b.x > s * best.0 {
            best = (b.x, LineDefinedBy::Ball);
        }
    }
    if s * halfway_x > s * best.0 {
        best = (halfway_x, LineDefinedBy::HalfwayLine);
    }
    best
}

impl PitchCalibration {
    /// Judge offside for the attacker clicked at `attacker_px` against the defenders clicked at
    /// `defenders_px` (at least one; the goalkeeper included if visible) and the ball, attacking
    /// in `attacking` (see the module docs for the rule and the margin's sign).
    ///
    /// ```
    /// # use homog_core::pitch::calibrate::{calibrate_pitch, CalibrationOptions, Click};
    /// # use homog_core::{Homography, Point2};
    /// use homog_core::pitch::offside::{Attacking, LineDefinedBy};
    /// # let truth = Homography::from_rows([[12.0, 3.0, 20.0], [0.5, -4.0, 500.0], [0.0, 0.004, 1.0]]).unwrap();
    /// # let pts = [(60.0, 0.0), (105.0, 0.0), (105.0, 68.0), (60.0, 68.0), (80.0, 30.0)];
    /// # let clicks: Vec<Click> = pts.iter().map(|&(x, y)| Click::point(Point2::new(x, y), truth.map(Point2::new(x, y)))).collect();
    /// let cal = calibrate_pitch(&clicks, &CalibrationOptions::default()).unwrap();
    /// let px = |x: f64, y: f64| truth.map(Point2::new(x, y));
    /// // Goalkeeper at 103 m, last outfield defender at 88 m, attacker at 90 m.
    /// let r = cal.offside(px(90.0, 30.0), &[px(103.0, 34.0), px(88.0, 40.0)], None, Attacking::Right).unwrap();
    /// assert!(r.offside && (r.margin.value - 2.0).abs() < 1e-6);
    /// assert_eq!(r.defined_by, LineDefinedBy::Defender(1));
    /// ```
    pub fn offside(
        &self,
        attacker_px: Point2,
        defenders_px: &[Point2],
        ball_px: Option<Point2>,
        attacking: Attacking,
    ) -> Result<OffsideResult> {
        if defenders_px.is_empty() {
            return Err(Error::InvalidInput {
                what: "defenders",
                reason: "at least one defender (or the goalkeeper) must be marked".into(),
            });
        }
        let nd = defenders_px.len();
        let mut pts = Vec::with_capacity(nd + 2);
        pts.push(attacker_px);
        pts.extend_from_slice(defenders_px);
        if let Some(b) = ball_px {
            pts.push(b);
        }
        let pitch = self.options.pitch;
        let halfway = pitch.length() / 2.0;
        let has_ball = ball_px.is_some();
        let s = attacking.sign();
        let margin_of = |x: &[Point2]| {
            let (lx, _) = offside_line(&x[1..=nd], has_ball.then(|| x[nd + 1]), attacking, halfway);
            s * (x[0].x - lx)
        };
        let margin = self.measure(&pts, margin_of)?;
        let ground = self.image_to_pitch_points(&pts)?;
        let (line_x, defined_by) = offside_line(
            &ground[1..=nd],
            has_ball.then(|| ground[nd + 1]),
            attacking,
            halfway,
        );
        let ends = self.pitch_to_image_points(&[
            Point2::new(line_x, 0.0),
            Point2::new(line_x, pitch.width()),
        ])?;
        Ok(OffsideResult {
            offside: margin.value > LEVEL_TOLERANCE_M,
            too_close_to_call: margin.ci95.0 <= 0.0 && margin.ci95.1 >= 0.0,
            margin,
            defined_by,
            line_x,
            attacker: ground[0],
            line_image: [ends[0], ends[1]],
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn p(x: f64, y: f64) -> Point2 {
        Point2::new(x, y)
    }

    #[test]
    fn law_11_line() {
        let h = 52.5;
        // One defender: that one (the seed's two-player case).
        assert_eq!(
            offside_line(&[p(80.0, 3.0)], None, Attacking::Right, h),
            (80.0, LineDefinedBy::Defender(0))
        );
        // Goalkeeper not the last: the second-last by position.
        let d = [p(70.0, 3.0), p(85.0, 10.0), p(90.0, 30.0)];
        assert_eq!(
            offside_line(&d, None, Attacking::Right, h),
            (85.0, LineDefinedBy::Defender(1))
        );
        assert_eq!(
            offside_line(&d, None, Attacking::Left, h),
            (52.5, LineDefinedBy::HalfwayLine)
        );
        let d2 = [p(20.0, 3.0), p(5.0, 10.0), p(30.0, 30.0)];
        assert_eq!(
            offside_line(&d2, None, Attacking::Left, h),
            (20.0, LineDefinedBy::Defender(0))
        );
        // Ball ahead of the second-last defender.
        assert_eq!(
            offside_line(&d, Some(p(88.0, 1.0)), Attacking::Right, h),
            (88.0, LineDefinedBy::Ball)
        );
        assert_eq!(
            offside_line(&d, Some(p(80.0, 1.0)), Attacking::Right, h),
            (85.0, LineDefinedBy::Defender(1))
        );
        // Defenders deep in the other half: the halfway line.
        assert_eq!(
            offside_line(&[p(40.0, 1.0), p(30.0, 1.0)], None, Attacking::Right, h).1,
            LineDefinedBy::HalfwayLine
        );
    }
}
