//! The football pitch (IFAB Law 1): its size, its markings as geometry and its named landmarks.
//!
//! ## Coordinates
//! Metres, origin at a corner, x along the touchline (`0 … length`), y along the goal line
//! (`0 … width`). The goal line at `x = 0` is the **left** one, the goal line at `x = length` the
//! **right** one; the touchline at `y = 0` is the **bottom** one, the touchline at `y = width`
//! the **top** one. Every landmark name uses these words, and nothing else.
//!
//! ## Markings (Law 1)
//! Touchlines, goal lines, halfway line, centre mark, centre circle (r = 9.15 m), and at each
//! end: the penalty area (16.5 m deep, 40.32 m wide: 16.5 m either side of the 7.32 m goal), the
//! goal area (5.5 m deep, 18.32 m wide), the penalty mark (11 m from the goal line), the penalty
//! arc (r = 9.15 m about the penalty mark, only its part outside the penalty area) and the corner
//! arcs (r = 1 m). Goal posts stand 7.32 m apart (inner faces), centred on the goal line.
//!
//! ## Landmarks (`W` = width, `L` = length, `c = W/2`)
//! | name | x | y |
//! |---|---|---|
//! | `left_bottom_corner` / `left_top_corner` | 0 | 0 / W |
//! | `right_bottom_corner` / `right_top_corner` | L | 0 / W |
//! | `halfway_bottom` / `halfway_top` (halfway line ∩ touchline) | L/2 | 0 / W |
//! | `centre_mark` | L/2 | c |
//! | `centre_circle_bottom` / `centre_circle_top` (circle ∩ halfway line) | L/2 | c ∓ 9.15 |
//!
//! and for each side `S` ∈ {`left`, `right`} (x below for `left`; `right` mirrors it,
//! `x → L − x`):
//!
//! | name | x | y |
//! |---|---|---|
//! | `S_penalty_area_bottom_goal_line` / `S_penalty_area_top_goal_line` | 0 | c ∓ 20.16 |
//! | `S_penalty_area_bottom_corner` / `S_penalty_area_top_corner` | 16.5 | c ∓ 20.16 |
//! | `S_goal_area_bottom_goal_line` / `S_goal_area_top_goal_line` | 0 | c ∓ 9.16 |
//! | `S_goal_area_bottom_corner` / `S_goal_area_top_corner` | 5.5 | c ∓ 9.16 |
//! | `S_goal_post_bottom` / `S_goal_post_top` (inner face of the post, on the goal line) | 0 | c ∓ 3.66 |
//! | `S_penalty_mark` | 11 | c |
//! | `S_penalty_arc_bottom` / `S_penalty_arc_top` (arc ∩ penalty-area line) | 16.5 | c ∓ √(9.15² − 5.5²) |
//!
//! 35 landmarks in all: every intersection of two straight markings (the corners, the halfway
//! line's ends, the penalty- and goal-area corners and where their side lines meet the goal
//! line), the marks, where the centre circle crosses the halfway line, where the penalty arcs
//! meet the penalty-area lines, and the goal posts' feet.
//!
//! ## Seed 000's preset (`"seed000"`, [`Pitch::seed_000`])
//! Starosky (2003) models a 110 m × 75 m pitch with 33 reference points (its Table 2). Its
//! table has errors, corrected here (the preset is the Law 1 geometry on 110 × 75):
//! * the penalty-area side lines are at y = 17.34 (= 37.5 − 20.16), not 21.00;
//! * the goal-area line at the top is at y = 46.66 (= 37.5 + 9.16), not 46.60;
//! * the top goal post is at y = 41.16 (= 37.5 + 3.66), not 41.21;
//! * the centre circle crosses the pitch's long axis at x = 45.85 (= 55 − 9.15), not 50.85;
//! * its points (9.15, 37.5) and (100.85, 37.5) are no marking: the penalty marks are 11 m from
//!   the goal line, at (11, 37.5) and (99, 37.5).

use std::f64::consts::{FRAC_PI_2, PI, TAU};

use crate::error::{Error, Result};
use crate::types::Point2;

/// Radius of the centre circle and of the penalty arcs (m).
pub const CIRCLE_RADIUS: f64 = 9.15;
/// Depth of the penalty area from the goal line (m).
pub const PENALTY_AREA_DEPTH: f64 = 16.5;
/// Half the width of the penalty area (m): 16.5 m beside each post plus half the 7.32 m goal.
pub const PENALTY_AREA_HALF_WIDTH: f64 = 20.16;
/// Depth of the goal area from the goal line (m).
pub const GOAL_AREA_DEPTH: f64 = 5.5;
/// Half the width of the goal area (m): 5.5 m beside each post plus half the goal.
pub const GOAL_AREA_HALF_WIDTH: f64 = 9.16;
/// Distance of the penalty mark from the goal line (m).
pub const PENALTY_MARK_DISTANCE: f64 = 11.0;
/// Half the distance between the goal posts' inner faces (m).
pub const GOAL_HALF_WIDTH: f64 = 3.66;
/// Radius of the corner arcs (m).
pub const CORNER_ARC_RADIUS: f64 = 1.0;
/// The length range the Laws of the Game allow (m).
pub const LENGTH_RANGE: (f64, f64) = (90.0, 120.0);
/// The width range the Laws of the Game allow (m).
pub const WIDTH_RANGE: (f64, f64) = (45.0, 90.0);

/// A football pitch of a given size (metres; see the module docs for the coordinates).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Pitch {
    length: f64,
    width: f64,
}

impl Default for Pitch {
    /// The FIFA standard 105 m × 68 m.
    fn default() -> Self {
        Pitch {
            length: 105.0,
            width: 68.0,
        }
    }
}

/// One painted marking, as geometry in pitch metres.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Marking {
    /// A straight line segment from `from` to `to`.
    Segment {
        /// One end (m).
        from: Point2,
        /// The other end (m).
        to: Point2,
    },
    /// A circular arc, counter-clockwise in pitch coordinates (from +x towards +y) from angle
    /// `start` to angle `end` (radians, `end > start`; a full circle spans `2π`).
    Arc {
        /// The centre (m).
        centre: Point2,
        /// The radius (m).
        radius: f64,
        /// Start angle (rad).
        start: f64,
        /// End angle (rad), greater than `start`.
        end: f64,
    },
    /// A mark (the centre mark, a penalty mark): a point.
    Spot {
        /// Its position (m).
        centre: Point2,
    },
}

impl Marking {
    /// The marking as a polyline in pitch metres whose consecutive points are at most
    /// `spacing_m` apart (along the marking), both ends included; a spot is one point.
    /// A non-positive or non-finite spacing is an [`Error::InvalidInput`].
    ///
    /// ```
    /// use homog_core::pitch::{Marking, Pitch};
    /// let halfway = Pitch::default().marking("halfway_line").unwrap();
    /// let pts = halfway.sample(1.0).unwrap();
    /// assert_eq!(pts.len(), 69); // 68 m in 1 m steps, both ends
    /// assert!(matches!(halfway, Marking::Segment { .. }));
    /// ```
    pub fn sample(&self, spacing_m: f64) -> Result<Vec<Point2>> {
        if !(spacing_m > 0.0 && spacing_m.is_finite()) {
            return Err(Error::InvalidInput {
                what: "sampling spacing",
                reason: format!("must be positive and finite (m), got {spacing_m}"),
            });
        }
        Ok(match *self {
            Marking::Segment { from, to } => {
                let n = ((to - from).norm() / spacing_m).ceil().max(1.0) as usize;
                (0..=n)
                    .map(|i| from + (to - from) * (i as f64 / n as f64))
                    .collect()
            }
            Marking::Arc {
                centre,
                radius,
                start,
                end,
            } => {
                let n = ((end - start) * radius / spacing_m).ceil().max(1.0) as usize;
                (0..=n)
                    .map(|i| {
                        let t = start + (end - start) * (i as f64 / n as f64);
                        Point2::new(centre.x + radius * t.cos(), centre.y + radius * t.sin())
                    })
                    .collect()
            }
            Marking::Spot { centre } => vec![centre],
        })
    }
}

/// A marking with its stable snake_case name (e.g. `left_penalty_area_front`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PitchMarking {
    /// The marking's name.
    pub name: &'static str,
    /// Its geometry.
    pub marking: Marking,
}

/// A named landmark: a point a user can click (see the module docs for the list).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Landmark {
    /// The landmark's stable snake_case name.
    pub name: &'static str,
    /// Its pitch position (m).
    pub position: Point2,
}

/// The preset names [`Pitch::preset`] knows.
pub const PRESETS: [&str; 2] = ["standard", "seed000"];

impl Pitch {
    /// A pitch of `length × width` metres; sizes outside the Laws of the Game (length 90–120 m,
    /// width 45–90 m, width below length) are an [`Error::InvalidInput`].
    ///
    /// ```
    /// use homog_core::pitch::Pitch;
    /// assert_eq!(Pitch::new(105.0, 68.0).unwrap(), Pitch::default());
    /// assert!(Pitch::new(130.0, 68.0).is_err());
    /// ```
    pub fn new(length: f64, width: f64) -> Result<Pitch> {
        let check = |v: f64, (lo, hi): (f64, f64), what: &'static str| {
            if v.is_finite() && (lo..=hi).contains(&v) {
                Ok(())
            } else {
                Err(Error::InvalidInput {
                    what,
                    reason: format!(
                        "{v} m is outside the Laws of the Game ({lo}–{hi} m, IFAB Law 1)"
                    ),
                })
            }
        };
        check(length, LENGTH_RANGE, "pitch length")?;
        check(width, WIDTH_RANGE, "pitch width")?;
        if width >= length {
            return Err(Error::InvalidInput {
                what: "pitch width",
                reason: format!("{width} m is not less than the length {length} m"),
            });
        }
        Ok(Pitch { length, width })
    }

    /// Seed 000's 110 m × 75 m pitch, with the Law 1 markings (its table's errors corrected:
    /// see the module docs).
    ///
    /// ```
    /// use homog_core::pitch::Pitch;
    /// let p = Pitch::seed_000();
    /// let c = p.landmark("left_penalty_area_bottom_goal_line").unwrap();
    /// assert!((c.y - 17.34).abs() < 1e-12);   // the seed printed 21.00
    /// ```
    pub fn seed_000() -> Pitch {
        Pitch {
            length: 110.0,
            width: 75.0,
        }
    }

    /// A pitch by preset name: `"standard"` (105 × 68) or `"seed000"` (110 × 75). Another name
    /// is an [`Error::UnknownName`] suggesting the nearest preset.
    ///
    /// ```
    /// use homog_core::pitch::Pitch;
    /// assert_eq!(Pitch::preset("seed000").unwrap(), Pitch::seed_000());
    /// assert!(Pitch::preset("seed00").unwrap_err().to_string().contains("seed000"));
    /// ```
    pub fn preset(name: &str) -> Result<Pitch> {
        match name {
            "standard" => Ok(Pitch::default()),
            "seed000" => Ok(Pitch::seed_000()),
            _ => Err(Error::UnknownName {
                kind: "pitch preset",
                name: name.to_string(),
                suggestion: nearest_name(name, PRESETS.iter().copied()),
            }),
        }
    }

    /// The length (m, along the touchline, x).
    pub fn length(&self) -> f64 {
        self.length
    }

    /// The width (m, along the goal line, y).
    pub fn width(&self) -> f64 {
        self.width
    }

    /// Every marking with its name: `bottom_touchline`, `top_touchline`, `left_goal_line`,
    /// `right_goal_line`, `halfway_line`, `centre_circle`, `centre_mark`, and for each side `S`:
    /// `S_penalty_area_bottom`, `S_penalty_area_top` (the side lines), `S_penalty_area_front`,
    /// `S_goal_area_bottom`, `S_goal_area_top`, `S_goal_area_front`, `S_penalty_mark`,
    /// `S_penalty_arc`; and the corner arcs `left_bottom_corner_arc`, … (23 + 4).
    ///
    /// ```
    /// use homog_core::pitch::Pitch;
    /// let m = Pitch::default().markings();
    /// assert_eq!(m.len(), 27);
    /// assert!(m.iter().any(|m| m.name == "right_penalty_arc"));
    /// ```
    pub fn markings(&self) -> Vec<PitchMarking> {
        let (l, w) = (self.length, self.width);
        let c = w / 2.0;
        let p = Point2::new;
        let seg = |name, a: Point2, b: Point2| PitchMarking {
            name,
            marking: Marking::Segment { from: a, to: b },
        };
        let arc = |name, centre: Point2, radius, start, end| PitchMarking {
            name,
            marking: Marking::Arc {
                centre,
                radius,
                start,
                end,
            },
        };
        let spot = |name, centre| PitchMarking {
            name,
            marking: Marking::Spot { centre },
        };
        // Half-angle of the penalty arc outside the area: cos θ = (16.5 − 11) / 9.15.
        let theta = ((PENALTY_AREA_DEPTH - PENALTY_MARK_DISTANCE) / CIRCLE_RADIUS).acos();
        let (pd, ph, gd, gh) = (
            PENALTY_AREA_DEPTH,
            PENALTY_AREA_HALF_WIDTH,
            GOAL_AREA_DEPTH,
            GOAL_AREA_HALF_WIDTH,
        );
        let mut v = vec![
            seg("bottom_touchline", p(0.0, 0.0), p(l, 0.0)),
            seg("top_touchline", p(0.0, w), p(l, w)),
            seg("left_goal_line", p(0.0, 0.0), p(0.0, w)),
            seg("right_goal_line", p(l, 0.0), p(l, w)),
            seg("halfway_line", p(l / 2.0, 0.0), p(l / 2.0, w)),
            arc("centre_circle", p(l / 2.0, c), CIRCLE_RADIUS, 0.0, TAU),
            spot("centre_mark", p(l / 2.0, c)),
            seg("left_penalty_area_bottom", p(0.0, c - ph), p(pd, c - ph)),
            seg("left_penalty_area_top", p(0.0, c + ph), p(pd, c + ph)),
            seg("left_penalty_area_front", p(pd, c - ph), p(pd, c + ph)),
            seg("left_goal_area_bottom", p(0.0, c - gh), p(gd, c - gh)),
            seg("left_goal_area_top", p(0.0, c + gh), p(gd, c + gh)),
            seg("left_goal_area_front", p(gd, c - gh), p(gd, c + gh)),
            spot("left_penalty_mark", p(PENALTY_MARK_DISTANCE, c)),
            arc(
                "left_penalty_arc",
                p(PENALTY_MARK_DISTANCE, c),
                CIRCLE_RADIUS,
                -theta,
                theta,
            ),
            seg("right_penalty_area_bottom", p(l, c - ph), p(l - pd, c - ph)),
            seg("right_penalty_area_top", p(l, c + ph), p(l - pd, c + ph)),
            seg(
                "right_penalty_area_front",
                p(l - pd, c - ph),
                p(l - pd, c + ph),
            ),
            seg("right_goal_area_bottom", p(l, c - gh), p(l - gd, c - gh)),
            seg("right_goal_area_top", p(l, c + gh), p(l - gd, c + gh)),
            seg(
                "right_goal_area_front",
                p(l - gd, c - gh),
                p(l - gd, c + gh),
            ),
            spot("right_penalty_mark", p(l - PENALTY_MARK_DISTANCE, c)),
            arc(
                "right_penalty_arc",
                p(l - PENALTY_MARK_DISTANCE, c),
                CIRCLE_RADIUS,
                PI - theta,
                PI + theta,
            ),
        ];
        let r = CORNER_ARC_RADIUS;
        v.push(arc(
            "left_bottom_corner_arc",
            p(0.0, 0.0),
            r,
            0.0,
            FRAC_PI_2,
        ));
        v.push(arc("right_bottom_corner_arc", p(l, 0.0), r, FRAC_PI_2, PI));
        v.push(arc("right_top_corner_arc", p(l, w), r, PI, 1.5 * PI));
        v.push(arc("left_top_corner_arc", p(0.0, w), r, 1.5 * PI, TAU));
        v
    }

    /// A marking by name (see [`Pitch::markings`]); an unknown name is an
    /// [`Error::UnknownName`] suggesting the nearest one.
    ///
    /// ```
    /// use homog_core::pitch::Pitch;
    /// assert!(Pitch::default().marking("centre_circle").is_ok());
    /// assert!(Pitch::default().marking("centre_circel").is_err());
    /// ```
    pub fn marking(&self, name: &str) -> Result<Marking> {
        let all = self.markings();
        all.iter()
            .find(|m| m.name == name)
            .map(|m| m.marking)
            .ok_or_else(|| Error::UnknownName {
                kind: "marking",
                name: name.to_string(),
                suggestion: nearest_name(name, all.iter().map(|m| m.name)),
            })
    }

    /// Every named landmark (35; the list and the naming scheme are in the module docs), in a
    /// fixed order: the pitch-wide ones, then the left end, then the right end.
    ///
    /// ```
    /// use homog_core::pitch::Pitch;
    /// let lm = Pitch::default().landmarks();
    /// assert_eq!(lm.len(), 35);
    /// assert_eq!(lm[0].name, "left_bottom_corner");
    /// ```
    pub fn landmarks(&self) -> Vec<Landmark> {
        let (l, w) = (self.length, self.width);
        let c = w / 2.0;
        let arc_dy = (CIRCLE_RADIUS * CIRCLE_RADIUS
            - (PENALTY_AREA_DEPTH - PENALTY_MARK_DISTANCE).powi(2))
        .sqrt();
        let mut v: Vec<Landmark> = Vec::with_capacity(35);
        let mut add = |name: &'static str, x: f64, y: f64| {
            v.push(Landmark {
                name,
                position: Point2::new(x, y),
            });
        };
        add("left_bottom_corner", 0.0, 0.0);
        add("left_top_corner", 0.0, w);
        add("right_bottom_corner", l, 0.0);
        add("right_top_corner", l, w);
        add("halfway_bottom", l / 2.0, 0.0);
        add("halfway_top", l / 2.0, w);
        add("centre_mark", l / 2.0, c);
        add("centre_circle_bottom", l / 2.0, c - CIRCLE_RADIUS);
        add("centre_circle_top", l / 2.0, c + CIRCLE_RADIUS);
        // (name, distance from the goal line, y) for the left end; the right end mirrors x.
        let end: [(&str, &str, f64, f64); 13] = [
            (
                "left_penalty_area_bottom_goal_line",
                "right_penalty_area_bottom_goal_line",
                0.0,
                c - PENALTY_AREA_HALF_WIDTH,
            ),
            (
                "left_penalty_area_top_goal_line",
                "right_penalty_area_top_goal_line",
                0.0,
                c + PENALTY_AREA_HALF_WIDTH,
            ),
            (
                "left_penalty_area_bottom_corner",
                "right_penalty_area_bottom_corner",
                PENALTY_AREA_DEPTH,
                c - PENALTY_AREA_HALF_WIDTH,
            ),
            (
                "left_penalty_area_top_corner",
                "right_penalty_area_top_corner",
                PENALTY_AREA_DEPTH,
                c + PENALTY_AREA_HALF_WIDTH,
            ),
            (
                "left_goal_area_bottom_goal_line",
                "right_goal_area_bottom_goal_line",
                0.0,
                c - GOAL_AREA_HALF_WIDTH,
            ),
            (
                "left_goal_area_top_goal_line",
                "right_goal_area_top_goal_line",
                0.0,
                c + GOAL_AREA_HALF_WIDTH,
            ),
            (
                "left_goal_area_bottom_corner",
                "right_goal_area_bottom_corner",
                GOAL_AREA_DEPTH,
                c - GOAL_AREA_HALF_WIDTH,
            ),
            (
                "left_goal_area_top_corner",
                "right_goal_area_top_corner",
                GOAL_AREA_DEPTH,
                c + GOAL_AREA_HALF_WIDTH,
            ),
            (
                "left_goal_post_bottom",
                "right_goal_post_bottom",
                0.0,
                c - GOAL_HALF_WIDTH,
            ),
            (
                "left_goal_post_top",
                "right_goal_post_top",
                0.0,
                c + GOAL_HALF_WIDTH,
            ),
            (
                "left_penalty_mark",
                "right_penalty_mark",
                PENALTY_MARK_DISTANCE,
                c,
            ),
            (
                "left_penalty_arc_bottom",
                "right_penalty_arc_bottom",
                PENALTY_AREA_DEPTH,
                c - arc_dy,
            ),
            (
                "left_penalty_arc_top",
                "right_penalty_arc_top",
                PENALTY_AREA_DEPTH,
                c + arc_dy,
            ),
        ];
        for &(name, _, d, y) in &end {
            add(name, d, y);
        }
        for &(_, name, d, y) in &end {
            add(name, l - d, y);
        }
        v
    }

    /// A landmark's pitch position (m) by name; an unknown name is an [`Error::UnknownName`]
    /// suggesting the nearest known name (by edit distance).
    ///
    /// ```
    /// use homog_core::pitch::Pitch;
    /// use homog_core::Error;
    /// let p = Pitch::default();
    /// assert_eq!(p.landmark("centre_mark").unwrap().x, 52.5);
    /// match p.landmark("centre_mrk") {
    ///     Err(Error::UnknownName { suggestion, .. }) => assert_eq!(suggestion.as_deref(), Some("centre_mark")),
    ///     _ => unreachable!(),
    /// }
    /// ```
    pub fn landmark(&self, name: &str) -> Result<Point2> {
        let all = self.landmarks();
        all.iter()
            .find(|l| l.name == name)
            .map(|l| l.position)
            .ok_or_else(|| Error::UnknownName {
                kind: "landmark",
                name: name.to_string(),
                suggestion: nearest_name(name, all.iter().map(|l| l.name)),
            })
    }

    /// Whether a pitch point (m) lies on the pitch (boundary included).
    ///
    /// ```
    /// use homog_core::{pitch::Pitch, Point2};
    /// assert!(Pitch::default().contains(Point2::new(105.0, 0.0)));
    /// assert!(!Pitch::default().contains(Point2::new(-0.1, 3.0)));
    /// ```
    pub fn contains(&self, p: Point2) -> bool {
        (0.0..=self.length).contains(&p.x) && (0.0..=self.width).contains(&p.y)
    }
}

/// The known name nearest to `name` by edit distance (Levenshtein), if it is within a third of
/// the name's length (at least 2 edits): a typo gets a suggestion, a different word does not.
///
/// ```
/// use homog_core::pitch::model::nearest_name;
/// let known = ["attacking", "defenders"];
/// assert_eq!(nearest_name("atacking", known.into_iter()).as_deref(), Some("attacking"));
/// assert_eq!(nearest_name("xyz", known.into_iter()), None);
/// ```
pub fn nearest_name<'a>(name: &str, known: impl Iterator<Item = &'a str>) -> Option<String> {
    let limit = (name.chars().count() / 3).max(2);
    known
        .map(|k| (edit_distance(name, k), k))
        .filter(|(d, _)| *d <= limit)
        .min_by_key(|(d, _)| *d)
        .map(|(_, k)| k.to_string())
}

/// Levenshtein distance between two strings (characters).
fn edit_distance(a: &str, b: &str) -> usize {
    let b: Vec<char> = b.chars().collect();
    let mut prev: Vec<usize> = (0..=b.len()).collect();
    let mut cur = vec![0; b.len() + 1];
    for (i, ca) in a.chars().enumerate() {
        cur[0] = i + 1;
        for (j, cb) in b.iter().enumerate() {
            let sub = prev[j] + usize::from(ca != *cb);
            cur[j + 1] = sub.min(prev[j + 1] + 1).min(cur[j] + 1);
        }
        std::mem::swap(&mut prev, &mut cur);
    }
    prev[b.len()]
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn landmark_names_are_unique_snake_case_and_on_the_pitch() {
        let p = Pitch::default();
        let lm = p.landmarks();
        let mut names: Vec<&str> = lm.iter().map(|l| l.name).collect();
        names.sort_unstable();
        names.dedup();
        assert_eq!(names.len(), 35);
        for l in &lm {
            assert!(l.name.chars().all(|c| c.is_ascii_lowercase() || c == '_'));
            assert!(p.contains(l.position), "{}", l.name);
        }
    }

    #[test]
    fn law_1_distances_hold() {
        let p = Pitch::default();
        let d = |a: &str, b: &str| (p.landmark(a).unwrap() - p.landmark(b).unwrap()).norm();
        assert!((d("left_goal_post_bottom", "left_goal_post_top") - 7.32).abs() < 1e-12);
        assert!(
            (d(
                "left_goal_area_bottom_goal_line",
                "left_goal_area_bottom_corner"
            ) - 5.5)
                .abs()
                < 1e-12
        );
        assert!((d("left_penalty_mark", "left_penalty_arc_top") - 9.15).abs() < 1e-12);
        assert!((d("centre_mark", "centre_circle_top") - 9.15).abs() < 1e-12);
        assert!(
            (d(
                "right_penalty_area_top_corner",
                "right_penalty_area_bottom_corner"
            ) - 40.32)
                .abs()
                < 1e-12
        );
        assert!(
            (d("right_penalty_mark", "right_goal_area_top_goal_line") - (11.0f64.hypot(9.16)))
                .abs()
                < 1e-12
        );
    }

    #[test]
    fn penalty_arc_lies_outside_the_area_and_ends_on_its_line() {
        let p = Pitch::default();
        for (name, front) in [
            ("left_penalty_arc", 16.5),
            ("right_penalty_arc", 105.0 - 16.5),
        ] {
            let pts = p.marking(name).unwrap().sample(0.1).unwrap();
            let first = pts[0];
            let last = pts[pts.len() - 1];
            assert!((first.x - front).abs() < 1e-9 && (last.x - front).abs() < 1e-9);
            for q in &pts {
                assert!(
                    (q - Point2::new(if front < 50.0 { 11.0 } else { 94.0 }, 34.0)).norm() - 9.15
                        < 1e-9
                );
                if front < 50.0 {
                    assert!(q.x >= front - 1e-9);
                } else {
                    assert!(q.x <= front + 1e-9);
                }
            }
        }
    }

    #[test]
    fn corner_arcs_stay_on_the_pitch() {
        let p = Pitch::default();
        for m in p.markings() {
            for q in m.marking.sample(0.05).unwrap() {
                assert!(
                    q.x > -1e-9 && q.x < 105.0 + 1e-9 && q.y > -1e-9 && q.y < 68.0 + 1e-9,
                    "{}",
                    m.name
                );
            }
        }
    }

    #[test]
    fn sizes_outside_the_laws_are_refused() {
        for (l, w) in [
            (89.9, 60.0),
            (121.0, 60.0),
            (100.0, 44.0),
            (100.0, 91.0),
            (f64::NAN, 60.0),
        ] {
            assert!(
                matches!(Pitch::new(l, w), Err(Error::InvalidInput { .. })),
                "{l} {w}"
            );
        }
        assert!(Pitch::new(90.0, 90.0).is_err());
        assert!(Pitch::new(120.0, 90.0).is_ok());
    }

    #[test]
    fn typos_get_the_nearest_name_and_nonsense_gets_none() {
        let p = Pitch::default();
        let sugg = |n: &str| match p.landmark(n) {
            Err(Error::UnknownName { suggestion, .. }) => suggestion,
            _ => panic!("{n} should be unknown"),
        };
        assert_eq!(sugg("centre_mrk").as_deref(), Some("centre_mark"));
        assert_eq!(
            sugg("left_penalty_area_top_cornr").as_deref(),
            Some("left_penalty_area_top_corner")
        );
        assert_eq!(sugg("xyz"), None);
        assert_eq!(edit_distance("kitten", "sitting"), 3);
    }

    #[test]
    fn seed_000_preset_has_the_corrected_values() {
        let p = Pitch::seed_000();
        let y = |n: &str| p.landmark(n).unwrap().y;
        assert!((y("right_penalty_area_bottom_corner") - 17.34).abs() < 1e-12);
        assert!((y("left_goal_area_top_corner") - 46.66).abs() < 1e-12);
        assert!((y("left_goal_post_top") - 41.16).abs() < 1e-12);
        assert!((y("centre_circle_top") - 46.65).abs() < 1e-12);
        assert_eq!(
            p.landmark("right_penalty_mark").unwrap(),
            Point2::new(99.0, 37.5)
        );
    }
}
