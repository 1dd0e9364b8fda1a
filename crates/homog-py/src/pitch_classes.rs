//! The two Python classes of the tira-teima that both `pitch.rs` (their methods) and
//! `pictures.rs` (the drawings, which take and return them) use: `homog.Pitch` and
//! `homog.PitchCalibration`. Their methods are in `pitch.rs`.

use pyo3::prelude::*;

/// A football pitch (IFAB Law 1): metres, origin at a corner, x along the touchline
/// (0 … length), y along the goal line (0 … width). ``left`` is the goal line at x = 0,
/// ``right`` the one at x = length; ``bottom`` the touchline at y = 0, ``top`` at y = width.
///
/// Arguments:
///     length: touchline length in metres (90–120). Default 105.
///     width: goal line length in metres (45–90). Default 68.
///
/// Raises:
///     InvalidInputError: a size outside the Laws of the Game.
///
/// Example:
///     >>> import homog
///     >>> p = homog.Pitch()
///     >>> p.landmark("right_penalty_mark")
///     (94.0, 34.0)
///     >>> len(p.landmarks), homog.Pitch.preset("seed000").length
///     (35, 110.0)
#[pyclass(frozen, eq, module = "homog", name = "Pitch", from_py_object)]
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PyPitch(pub(crate) homog_core::pitch::Pitch);

/// A calibrated broadcast frame: the pitch → image homography and what its uncertainty
/// stands on. Made by :func:`calibrate_pitch`.
///
/// Example:
///     >>> import homog
///     >>> H = [[12.0, 3.0, 20.0], [0.5, -4.0, 500.0], [0.0, 0.004, 1.0]]
///     >>> pitch_pts = [[60, 0], [105, 0], [105, 68], [60, 68], [80, 30]]
///     >>> cal = homog.calibrate_pitch(homog.project(H, pitch_pts), pitch_points=pitch_pts)
///     >>> cal.image_to_pitch(homog.project(H, [[90, 30]])).round(6).tolist()
///     [[90.0, 30.0]]
///     >>> float(cal.residuals_px.max()) < 1e-6, cal.uncertainty
///     (True, 'first_order')
#[pyclass(frozen, module = "homog", skip_from_py_object)]
#[derive(Debug, Clone)]
pub struct PitchCalibration(pub(crate) homog_core::pitch::PitchCalibration);
