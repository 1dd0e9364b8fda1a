//! Robot-calibration integration tests (ellipse fit, circle pose, camera, floor map, legacy).
