//! Target `h_file`: the H-file parser (`homog_cli::input::parse_homography`: JSON with an `"H"`
//! key, a bare JSON array, or 3 text lines of 3 numbers), then the operations on what it
//! returns (`Homography` map / invert / compose / normalise).

use homog_cli::input::parse_homography;
use homog_core::Point2;

use crate::check;

/// Probe points for the operations on a parsed H: the unit square, the origin, far points.
const PROBES: [(f64, f64); 7] = [
    (0.0, 0.0),
    (1.0, 0.0),
    (0.0, 1.0),
    (1.0, 1.0),
    (640.0, 480.0),
    (-1e6, 3e5),
    (1e12, -1e12),
];

/// Parse `data` (lossily decoded as UTF-8, as `read_homography` reads text) as an H file.
pub fn h_file(data: &[u8]) {
    let text = String::from_utf8_lossy(data);
    match parse_homography("fuzz.h", &text) {
        Ok(h) => {
            let probes: Vec<Point2> = PROBES.iter().map(|&(x, y)| Point2::new(x, y)).collect();
            check::homography_ops(&h, &probes);
        }
        Err(e) => {
            check::error(&e);
            assert!(
                format!("{e:#}").starts_with("fuzz.h"),
                "error does not name the file: {e:#}"
            );
        }
    }
}
