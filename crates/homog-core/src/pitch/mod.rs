//! The tira-teima (seed 000): a football pitch model, calibration of the pitch ↔ image
//! homography from clicked landmarks, image ↔ pitch mapping, distances and the offside verdict
//! (IFAB Law 11), each with its uncertainty.
//!
//! Pitch coordinates are metres, origin at a corner, x along the touchline (0 … length), y along
//! the goal line (0 … width). Image coordinates are pixels (origin at the centre of the top-left
//! pixel, x right, y down). The calibration's `H` maps pitch → image.
//!
//! * [`model`] — [`Pitch`], its [`Marking`]s and named [`Landmark`]s.
//! * [`calibrate`] — [`calibrate_pitch`]: clicks → [`PitchCalibration`] (image ↔ pitch).
//! * [`uncertainty`] — the covariance, [`Measurement`]s and the first-order / sampling rule.
//! * [`offside`] — Law 11: [`PitchCalibration::offside`] → [`OffsideResult`].
//! * `synth_camera` (feature `synth`) — seeded synthetic broadcast cameras with exact ground truth.
//! * The pictures (feature `image`): `draw` (anti-aliased lines, discs, labels), `overlay` (the
//!   calibration and the offside decision on the frame), `birds_eye` (the top-down view),
//!   `render` (feature `synth` too: a synthetic broadcast frame) and `snap` (refining a clicked
//!   calibration against the painted lines).

pub mod calibrate;
pub mod model;
pub mod offside;
#[cfg(feature = "synth")]
pub mod synth_camera;
pub mod uncertainty;

pub use calibrate::{
    calibrate_pitch, CalibrationMethod, CalibrationOptions, Click, PitchCalibration,
};
pub use model::{Landmark, Marking, Pitch, PitchMarking};
pub use offside::{Attacking, LineDefinedBy, OffsideResult};
pub use uncertainty::{Measurement, Position, UncertaintyMethod};

#[cfg(feature = "image")]
pub mod birds_eye;
#[cfg(feature = "image")]
pub mod draw;
#[cfg(feature = "image")]
mod ground;
#[cfg(feature = "image")]
pub mod overlay;
#[cfg(all(feature = "image", feature = "synth"))]
pub mod render;
#[cfg(feature = "image")]
pub mod snap;
