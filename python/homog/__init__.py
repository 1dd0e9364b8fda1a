"""homog — fast, robust planar homography estimation.

Convention: ``x_dst ~ H · x_src`` with H a row-major (3, 3) float64 array, scaled to
``H[2, 2] == 1`` (unit Frobenius norm when h33 is ~0; results say which in
``.normalization``). Points are (N, 2) arrays (also (N, 1, 2) as OpenCV passes them, float32,
integers or nested lists), in pixels; thresholds are pixels of forward transfer error in the
destination image.

>>> import numpy as np, homog
>>> src = np.array([[0, 0], [100, 0], [100, 100], [0, 100], [50, 50], [20, 80]], float)
>>> r = homog.estimate_homography(src, 2 * src + 1)
>>> (r.H.round(9) + 0.0).tolist()       # + 0.0: no -0.0 in the printout
[[2.0, 0.0, 1.0], [0.0, 2.0, 1.0], [0.0, 0.0, 1.0]]

Everything here is implemented in Rust (``homog._homog``); this file only re-exports it.
``homog.dask`` (imported on demand) spreads many problems over a Dask cluster.
"""

from ._homog import (
    AtInfinityError,
    ScaleMismatchError,
    AmbiguousError,
    InconsistentError,
    NotDetectedError,
    ImageError,
    InvalidInputError,
    UnknownNameError,
    Degeneracy,
    DegenerateError,
    HomogError,
    Homography,
    InvalidOptionError,
    LengthMismatchError,
    NoConsensusError,
    NonFiniteError,
    NumericalError,
    RefineResult,
    RobustResult,
    TooFewPointsError,
    __version__,
    compose,
    estimate_homography,
    estimate_homography_batch,
    find_homography,
    homography_4pt,
    homography_dlt,
    homography_gauss_jordan,
    invert,
    normalize,
    project,
    refine_homography,
    Pitch,
    PitchCalibration,
    Measurement,
    GroundPosition,
    OffsideResult,
    calibrate_pitch,
    draw_offside,
    birds_eye,
    snap_calibration,
    render_broadcast_frame,
)

__all__ = [
    "AtInfinityError",
    "ScaleMismatchError",
    "AmbiguousError",
    "InconsistentError",
    "NotDetectedError",
    "ImageError",
    "InvalidInputError",
    "UnknownNameError",
    "Degeneracy",
    "DegenerateError",
    "HomogError",
    "Homography",
    "InvalidOptionError",
    "LengthMismatchError",
    "NoConsensusError",
    "NonFiniteError",
    "NumericalError",
    "RefineResult",
    "RobustResult",
    "TooFewPointsError",
    "__version__",
    "compose",
    "estimate_homography",
    "estimate_homography_batch",
    "find_homography",
    "homography_4pt",
    "homography_dlt",
    "homography_gauss_jordan",
    "invert",
    "normalize",
    "project",
    "refine_homography",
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
