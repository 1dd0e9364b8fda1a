"""Type stubs of homog's native module (hand-written; checked by ``mypy.stubtest``).

Convention everywhere: ``x_dst ~ H · x_src``, H a row-major (3, 3) float64 array with
``H[2, 2] == 1`` (unit Frobenius norm when h33 is ~0), points (N, 2) in pixels.
"""

import os
from collections.abc import Iterable, Sequence
from typing import Any, Literal, final, overload

import numpy as np
from numpy.typing import ArrayLike, DTypeLike, NDArray

# The `robot` submodule (`homog._homog.robot`, re-exported as `homog.robot`); its stubs are
# in `robot.pyi`.
from . import robot as robot

__all__ = [
    "__version__",
    "robot",
    "HomogError",
    "DegenerateError",
    "NoConsensusError",
    "TooFewPointsError",
    "LengthMismatchError",
    "NonFiniteError",
    "AtInfinityError",
    "InvalidOptionError",
    "NumericalError",
    "UnknownNameError",
    "InvalidInputError",
    "ImageError",
    "NotDetectedError",
    "InconsistentError",
    "AmbiguousError",
    "ScaleMismatchError",
    "Homography",
    "homography_4pt",
    "homography_gauss_jordan",
    "homography_dlt",
    "project",
    "invert",
    "compose",
    "normalize",
    "RefineResult",
    "refine_homography",
    "RobustResult",
    "Degeneracy",
    "estimate_homography",
    "find_homography",
    "estimate_homography_batch",
    "Pitch",
    "PitchCalibration",
    "Measurement",
    "GroundPosition",
    "OffsideResult",
    "calibrate_pitch",
    "draw_offside",
    "birds_eye",
    "snap_calibration",
    "render_broadcast_frame",
]

__version__: str

_Method = Literal["ransac", "msac", "magsac", "lo-ransac", "lmeds"]
"""The robust methods (kebab-case, as the CLI spells them)."""
_StopReason = Literal["converged", "max_iterations", "max_sample_draws"]
_NormalizationName = Literal["h33", "unit", "none"]

_Pair = (
    tuple[ArrayLike, ArrayLike] | tuple[ArrayLike, ArrayLike, ArrayLike | None] | Sequence[ArrayLike]
)
"""An item of ``estimate_homography_batch``: ``(src, dst)`` or ``(src, dst, quality)``."""

class HomogError(ValueError):
    """Base class of every error homog reports (a ValueError)."""

class DegenerateError(HomogError):
    """The data do not determine a homography (collinear, coincident or folded points)."""

class NoConsensusError(HomogError):
    """The data are well posed but no model has enough inliers."""

class TooFewPointsError(HomogError):
    """Fewer correspondences than the method needs."""

class LengthMismatchError(HomogError):
    """Inputs that must have one entry per correspondence have different lengths."""

class NonFiniteError(HomogError):
    """An input holds NaN or infinity; the message names the input and the index."""

class UnknownNameError(HomogError):
    """A name (pitch landmark, preset …) that is not known; the message suggests the nearest."""

class InvalidInputError(HomogError):
    """A non-array input is malformed or out of range (pitch size, radius, image size …)."""

class ImageError(HomogError):
    """An image could not be read or decoded, or breaks the decoding limits."""

class NotDetectedError(HomogError):
    """Nothing plausible was found (no robot in the image, two equal blobs, cut by the border)."""

class InconsistentError(HomogError):
    """Measurements that must agree do not (e.g. circle poses disagree on the floor plane)."""

class AmbiguousError(HomogError):
    """Several solutions explain the data equally well."""

class ScaleMismatchError(HomogError):
    """A measured length disagrees with the known one (e.g. the robot displacement)."""

class AtInfinityError(HomogError):
    """A point maps to the line at infinity; the message names the point index."""

class InvalidOptionError(HomogError):
    """An option is out of its valid range or not a known name."""

class NumericalError(HomogError):
    """A numerical stage failed unexpectedly."""

@final
class Degeneracy:
    """Degeneracy diagnostics of the final consensus set."""

    def __new__(
        cls, off_line_inliers: int, conditioning: float, singular_gap: float, spread: float
    ) -> Degeneracy: ...
    @property
    def off_line_inliers(self) -> int:
        """Inliers farther than 3 × threshold from the inliers' dominant line."""
    @property
    def conditioning(self) -> float:
        """σ8 / σ1 of the inliers' normalised DLT design matrix."""
    @property
    def singular_gap(self) -> float:
        """σ8 / σ9 (inf on exact data)."""
    @property
    def spread(self) -> float:
        """RMS distance of the destination inliers from their centroid, pixels."""
    def __reduce__(self) -> tuple[type[Degeneracy], tuple[int, float, float, float]]: ...

@final
class RobustResult:
    """The outcome of :func:`estimate_homography` (immutable; compares by value; pickles)."""

    def __new__(
        cls,
        H: ArrayLike,
        inliers: Sequence[bool] | NDArray[np.bool_],
        iterations: int,
        sample_draws: int,
        score: float,
        lo_runs: int,
        rms: float,
        stop_reason: _StopReason,
        degeneracy: Degeneracy,
        normalization: _NormalizationName,
    ) -> RobustResult: ...
    @property
    def H(self) -> NDArray[np.float64]:
        """(3, 3) homography, ``x_dst ~ H · x_src`` (a new array on each access)."""
    @property
    def inliers(self) -> NDArray[np.bool_]:
        """(N,) bool inlier mask, in input order."""
    @property
    def num_inliers(self) -> int:
        """Number of inliers."""
    @property
    def iterations(self) -> int:
        """Hypotheses scored (rejected samples excluded)."""
    @property
    def sample_draws(self) -> int:
        """Minimal samples drawn, rejected ones included."""
    @property
    def score(self) -> float:
        """The final model's cost under the method's scorer (lower is better)."""
    @property
    def lo_runs(self) -> int:
        """Local-optimisation runs."""
    @property
    def rms(self) -> float:
        """RMS of the inliers' forward residual components, pixels."""
    @property
    def stop_reason(self) -> _StopReason:
        """Why the loop stopped."""
    @property
    def degeneracy(self) -> Degeneracy:
        """Degeneracy diagnostics of the consensus set."""
    @property
    def normalization(self) -> _NormalizationName:
        """How H's scale was fixed."""
    def __reduce__(self) -> tuple[type[RobustResult], tuple[object, ...]]: ...

@final
class RefineResult:
    """The outcome of :func:`refine_homography` (immutable; compares by value; pickles)."""

    def __new__(
        cls,
        H: ArrayLike,
        rms: float,
        initial_rms: float,
        sigma: float,
        covariance: ArrayLike,
        covariance_unit: ArrayLike,
        iterations: int,
        converged: bool,
        normalization: _NormalizationName,
    ) -> RefineResult: ...
    @property
    def H(self) -> NDArray[np.float64]:
        """(3, 3) refined homography."""
    @property
    def rms(self) -> float:
        """RMS of the residual components at the end, pixels."""
    @property
    def initial_rms(self) -> float:
        """RMS of the residual components at the start, pixels."""
    @property
    def sigma(self) -> float:
        """Residual standard deviation ``sqrt(SSR / (m - 8))``."""
    @property
    def covariance(self) -> NDArray[np.float64]:
        """(9, 9) covariance of row-major vec(H) for the estimated noise."""
    @property
    def covariance_unit(self) -> NDArray[np.float64]:
        """(9, 9) covariance of row-major vec(H) for a noise of 1 px."""
    @property
    def iterations(self) -> int:
        """LM iterations taken."""
    @property
    def converged(self) -> bool:
        """Whether the cost converged before max_iterations."""
    @property
    def normalization(self) -> _NormalizationName:
        """How H's scale was fixed."""
    def __reduce__(self) -> tuple[type[RefineResult], tuple[object, ...]]: ...

@final
class Homography:
    """A checked, normalised homography, ``x_dst ~ H · x_src`` (immutable; pickles)."""

    def __new__(cls, H: ArrayLike, normalization: _NormalizationName | None = None) -> Homography: ...
    @staticmethod
    def from_matrix(H: ArrayLike) -> Homography:
        """Same as ``Homography(H)``."""
    @property
    def H(self) -> NDArray[np.float64]:
        """The (3, 3) float64 matrix (a new array on each access)."""
    @property
    def normalization(self) -> _NormalizationName:
        """How the scale was fixed."""
    def map(self, pts: ArrayLike) -> NDArray[np.float64]:
        """Map (N, 2) points, as :func:`project`."""
    def inverse(self) -> Homography:
        """The inverse map."""
    def compose(self, first: Homography) -> Homography:
        """``self ∘ first``: apply ``first``, then ``self``."""
    def __matmul__(self, first: Homography, /) -> Homography: ...
    def __rmatmul__(self, value: Homography, /) -> Homography: ...
    def normalized(self, how: Literal["h33", "unit"] = "h33") -> Homography:
        """The same map at another scale."""
    def __array__(self, dtype: DTypeLike | None = None, copy: bool | None = None) -> NDArray[Any]: ...
    def __reduce__(self) -> tuple[type[Homography], tuple[NDArray[np.float64], str]]: ...

def homography_4pt(src: ArrayLike, dst: ArrayLike) -> NDArray[np.float64]:
    """H from exactly four correspondences (closed form); (3, 3), h33 = 1."""

def homography_gauss_jordan(
    src: ArrayLike, dst: ArrayLike
) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """The seed's 12-unknown system: ``(H at the seed's scale, scales s1..s3)``."""

def homography_dlt(
    src: ArrayLike, dst: ArrayLike, weights: ArrayLike | None = None
) -> NDArray[np.float64]:
    """Hartley-normalised (optionally weighted) DLT for N ≥ 4; (3, 3), h33 = 1."""

def refine_homography(
    src: ArrayLike,
    dst: ArrayLike,
    H: ArrayLike,
    *,
    residual: Literal["forward", "symmetric"] = "forward",
    loss: Literal["squared", "huber", "cauchy"] = "squared",
    loss_scale: float | None = None,
    max_iterations: int = 50,
    tolerance: float = 1e-12,
) -> RefineResult:
    """Levenberg–Marquardt refinement of H on the geometric error, with its covariance."""

def project(H: ArrayLike, pts: ArrayLike) -> NDArray[np.float64]:
    """Map (N, 2) points through H; raises AtInfinityError naming a point at infinity."""

def invert(H: ArrayLike) -> NDArray[np.float64]:
    """The inverse homography, h33 = 1."""

def compose(A: ArrayLike, B: ArrayLike) -> NDArray[np.float64]:
    """``A ∘ B`` (B first, then A): the matrix ``A @ B``, h33 = 1."""

def normalize(H: ArrayLike, how: Literal["h33", "unit"] = "h33") -> NDArray[np.float64]:
    """Rescale H: h33 = 1 (unit-norm fallback) or unit Frobenius norm."""

def estimate_homography(
    src: ArrayLike,
    dst: ArrayLike,
    *,
    method: _Method = "lo-ransac",
    threshold: float = 3.0,
    confidence: float = 0.999,
    max_iterations: int = 10000,
    min_iterations: int = 0,
    max_sample_draws: int = 0,
    seed: int = 0,
    quality: ArrayLike | None = None,
    refine: bool = True,
) -> RobustResult:
    """Robustly estimate H from correspondences with outliers (GIL released)."""

def find_homography(
    srcPoints: ArrayLike,
    dstPoints: ArrayLike,
    method: int | str = 0,
    ransacReprojThreshold: float = 3.0,
    mask: NDArray[np.uint8] | None = None,
    maxIters: int = 2000,
    confidence: float = 0.995,
    *,
    threshold: float | None = None,
    max_iterations: int | None = None,
    min_iterations: int = 0,
    max_sample_draws: int = 0,
    seed: int = 0,
    quality: ArrayLike | None = None,
    refine: bool = True,
) -> tuple[NDArray[np.float64], NDArray[np.uint8]] | tuple[None, None]:
    """``cv2.findHomography``'s signature and result: ``(H, mask (N, 1) uint8)`` or ``(None, None)``.

    ``method`` is an OpenCV constant (0, ``cv2.LMEDS``, ``cv2.RANSAC``, ``cv2.RHO``, the
    ``cv2.USAC_*`` ones) or a homog method name in any case; ``threshold`` / ``max_iterations``
    are homog's names of ``ransacReprojThreshold`` / ``maxIters`` (give one of each pair).
    """

@overload
def estimate_homography_batch(
    pairs: Iterable[_Pair],
    *,
    method: _Method = "lo-ransac",
    threshold: float = 3.0,
    confidence: float = 0.999,
    max_iterations: int = 10000,
    min_iterations: int = 0,
    max_sample_draws: int = 0,
    seed: int = 0,
    refine: bool = True,
    errors: Literal["raise"] = "raise",
) -> list[RobustResult]: ...
@overload
def estimate_homography_batch(
    pairs: Iterable[_Pair],
    *,
    method: _Method = "lo-ransac",
    threshold: float = 3.0,
    confidence: float = 0.999,
    max_iterations: int = 10000,
    min_iterations: int = 0,
    max_sample_draws: int = 0,
    seed: int = 0,
    refine: bool = True,
    errors: Literal["return"],
) -> list[RobustResult | ValueError | TypeError]: ...
@overload
def estimate_homography_batch(
    pairs: Iterable[_Pair],
    *,
    method: _Method = "lo-ransac",
    threshold: float = 3.0,
    confidence: float = 0.999,
    max_iterations: int = 10000,
    min_iterations: int = 0,
    max_sample_draws: int = 0,
    seed: int = 0,
    refine: bool = True,
    errors: Literal["raise", "return"] = "raise",
) -> list[RobustResult] | list[RobustResult | ValueError | TypeError]: ...

def _robust_option_defaults() -> dict[str, object]: ...
def _force_panic_for_tests() -> None: ...

_ROBUST_FIELD_NAMES: list[str]

# ---------------------------------------------------------------- tira-teima (pitch)

_Attacking = Literal["right", "left"]
_CalibrationMethod = Literal["auto", "robust"]
_UncertaintyName = Literal["auto", "first_order", "sampled"]

@final
class Pitch:
    """A football pitch (IFAB Law 1), metres, origin at a corner, x along the touchline."""

    def __new__(cls, length: float = 105.0, width: float = 68.0) -> Pitch: ...
    @staticmethod
    def preset(name: str) -> Pitch:
        """``"standard"`` (105 × 68) or ``"seed000"`` (110 × 75)."""
    @property
    def length(self) -> float:
        """Length (m, x)."""
    @property
    def width(self) -> float:
        """Width (m, y)."""
    @property
    def landmarks(self) -> dict[str, tuple[float, float]]:
        """Every named landmark: name → (x, y) in metres."""
    def landmark(self, name: str) -> tuple[float, float]:
        """One landmark's (x, y) in metres."""
    def markings(self, spacing_m: float = 0.5) -> dict[str, NDArray[np.float64]]:
        """Every marking as an (N, 2) polyline in metres."""

@final
class Measurement:
    """A value with its standard deviation and 95 % interval."""

    @property
    def value(self) -> float:
        """The estimate."""
    @property
    def std(self) -> float:
        """Its standard deviation."""
    @property
    def ci95(self) -> tuple[float, float]:
        """The 95 % interval (lo, hi)."""
    @property
    def method(self) -> Literal["first_order", "sampled"]:
        """How the interval was computed."""

@final
class GroundPosition:
    """A ground position (m) with its 2×2 covariance (m²)."""

    @property
    def xy(self) -> tuple[float, float]:
        """(x, y) in metres."""
    @property
    def covariance(self) -> NDArray[np.float64]:
        """(2, 2) covariance, m²."""

@final
class OffsideResult:
    """The offside verdict for one attacker (IFAB Law 11)."""

    @property
    def offside(self) -> bool:
        """In an offside position (level is onside)."""
    @property
    def margin(self) -> float:
        """Signed margin in metres, positive = beyond the offside line."""
    @property
    def std(self) -> float:
        """Standard deviation of the margin (m)."""
    @property
    def ci95(self) -> tuple[float, float]:
        """95 % interval of the margin (m)."""
    @property
    def measurement(self) -> Measurement:
        """The margin as a Measurement."""
    @property
    def too_close_to_call(self) -> bool:
        """The margin's interval contains 0."""
    @property
    def line_x(self) -> float:
        """The offside line's x (m)."""
    @property
    def defining_defender(self) -> int | None:
        """Index of the defender defining the line (None: the ball or the halfway line)."""
    @property
    def defined_by(self) -> str:
        """``"defender N"``, ``"ball"`` or ``"halfway_line"``."""
    @property
    def attacker(self) -> tuple[float, float]:
        """The attacker's ground position (m)."""
    @property
    def line_image(self) -> NDArray[np.float64]:
        """(2, 2) image end points of the offside line across the pitch (px)."""

@final
class PitchCalibration:
    """A calibrated frame: H pitch (m) → image (px), residuals and uncertainty."""

    @property
    def H(self) -> NDArray[np.float64]:
        """(3, 3) homography pitch → image."""
    @property
    def residuals_px(self) -> NDArray[np.float64]:
        """(N,) reprojection residual of each click, px."""
    @property
    def rms_px(self) -> float:
        """RMS of the used clicks' residual components, px."""
    @property
    def inliers(self) -> NDArray[np.bool_]:
        """(N,) which clicks were used."""
    @property
    def uncertainty(self) -> Literal["first_order", "sampled"]:
        """How this calibration's intervals are computed."""
    @property
    def pitch(self) -> Pitch:
        """The pitch."""
    def image_to_pitch(self, pts: ArrayLike) -> NDArray[np.float64]:
        """(N, 2) px → (N, 2) m."""
    def pitch_to_image(self, pts: ArrayLike) -> NDArray[np.float64]:
        """(N, 2) m → (N, 2) px."""
    def position(self, pt_px: ArrayLike) -> GroundPosition:
        """Ground position under one pixel with its covariance."""
    def distance(self, a_px: ArrayLike, b_px: ArrayLike) -> Measurement:
        """Ground distance (m) between two pixels."""
    def offside(
        self,
        attacker_px: ArrayLike,
        defenders_px: ArrayLike,
        ball_px: ArrayLike | None = None,
        attacking: _Attacking = "right",
    ) -> OffsideResult:
        """Law 11 verdict with the margin's interval."""
    def draw_offside(
        self,
        frame: str | os.PathLike[str] | NDArray[np.uint8],
        attacker_px: ArrayLike | None = None,
        defenders_px: ArrayLike | None = None,
        ball_px: ArrayLike | None = None,
        attacking: _Attacking = "right",
        free_kick_circle: bool = False,
        path: str | os.PathLike[str] | None = None,
    ) -> NDArray[np.uint8] | None:
        """The overlay on the frame: (H, W, 3) uint8, or None when written to ``path``."""
    def birds_eye(
        self,
        frame: str | os.PathLike[str] | NDArray[np.uint8] | None = None,
        attacker_px: ArrayLike | None = None,
        defenders_px: ArrayLike | None = None,
        ball_px: ArrayLike | None = None,
        attacking: _Attacking = "right",
        free_kick_circle: bool = False,
        scale_px_per_m: float = 8.0,
        margin_m: float = 5.0,
        path: str | os.PathLike[str] | None = None,
    ) -> NDArray[np.uint8] | None:
        """The top-down view: (H, W, 3) uint8, or None when written to ``path``."""
    def snap(
        self, frame: str | os.PathLike[str] | NDArray[np.uint8], search_px: float = 12.0
    ) -> tuple[PitchCalibration, dict[str, float | int]]:
        """The calibration refined against the frame's painted lines, and the fit's report."""

def calibrate_pitch(
    image_points: ArrayLike,
    pitch_points: ArrayLike | None = None,
    landmarks: Sequence[str] | None = None,
    pitch: Pitch | None = None,
    sigma_px: float = 1.0,
    player_sigma_px: float | None = None,
    method: _CalibrationMethod = "auto",
    uncertainty: _UncertaintyName = "auto",
    samples: int = 400,
    seed: int = 0,
) -> PitchCalibration: ...

def draw_offside(
    calibration: PitchCalibration,
    frame: str | os.PathLike[str] | NDArray[np.uint8],
    attacker_px: ArrayLike | None = None,
    defenders_px: ArrayLike | None = None,
    ball_px: ArrayLike | None = None,
    attacking: _Attacking = "right",
    free_kick_circle: bool = False,
    path: str | os.PathLike[str] | None = None,
) -> NDArray[np.uint8] | None: ...
def birds_eye(
    calibration: PitchCalibration,
    frame: str | os.PathLike[str] | NDArray[np.uint8] | None = None,
    attacker_px: ArrayLike | None = None,
    defenders_px: ArrayLike | None = None,
    ball_px: ArrayLike | None = None,
    attacking: _Attacking = "right",
    free_kick_circle: bool = False,
    scale_px_per_m: float = 8.0,
    margin_m: float = 5.0,
    path: str | os.PathLike[str] | None = None,
) -> NDArray[np.uint8] | None: ...
def snap_calibration(
    calibration: PitchCalibration,
    frame: str | os.PathLike[str] | NDArray[np.uint8],
    search_px: float = 12.0,
) -> tuple[PitchCalibration, dict[str, float | int]]: ...
def render_broadcast_frame(
    H: ArrayLike,
    width: int,
    height: int,
    pitch: Pitch | None = None,
    attackers: ArrayLike | None = None,
    defenders: ArrayLike | None = None,
    ball: ArrayLike | None = None,
    noise: float = 4.0,
    seed: int = 0,
    path: str | os.PathLike[str] | None = None,
) -> NDArray[np.uint8] | None: ...
