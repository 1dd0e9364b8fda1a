//! Tira-teima integration tests (pitch model, calibration, offside, uncertainty).
