//! Repeated correspondences count once: support, the consensus verdict and the error for too
//! few distinct pairs.

use homog_core::{estimate_homography, Error, Point2, RobustOptions};

use crate::scale::problem_px;

fn repeat(p: &[Point2], copies: usize) -> Vec<Point2> {
    p.iter()
        .flat_map(|q| std::iter::repeat_n(*q, copies))
        .collect()
}

#[test]
fn four_distinct_pairs_repeated_report_four_inliers() {
    let (s, d) = problem_px(4, 0.0, 0, 3);
    let r =
        estimate_homography(&repeat(&s, 30), &repeat(&d, 30), &RobustOptions::default()).unwrap();
    assert_eq!(r.num_inliers, 4);
    assert_eq!(r.inliers.len(), 120);
    assert!(r.inliers.iter().all(|&b| b));
}

#[test]
fn three_distinct_pairs_are_refused_as_duplicates() {
    let (s, d) = problem_px(3, 0.0, 0, 4);
    let e = estimate_homography(&repeat(&s, 40), &repeat(&d, 40), &RobustOptions::default())
        .unwrap_err();
    assert_eq!(
        e,
        Error::TooFewDistinct {
            needed: 4,
            distinct: 3,
            given: 120
        }
    );
    assert!(e.to_string().contains("duplicates"), "{e}");
    // −0.0 and +0.0 are the same coordinate
    let mut s2 = repeat(&s, 2);
    s2[1] = Point2::new(s2[0].x, -0.0 * s2[0].y);
    s2[0] = Point2::new(s2[0].x, 0.0 * s2[0].y);
    let mut d2 = repeat(&d, 2);
    d2[1] = d2[0];
    assert!(matches!(
        estimate_homography(&s2, &d2, &RobustOptions::default()),
        Err(Error::TooFewDistinct { distinct: 3, .. })
    ));
}

#[test]
fn copies_change_nothing_but_the_mask_length() {
    let (s, d) = problem_px(200, 0.5, 60, 9);
    let opts = RobustOptions::default();
    let quality: Vec<f64> = (0..600).map(|i| f64::from(i % 7)).collect();
    // a pair's quality is the best of its copies'
    let best: Vec<f64> = quality
        .chunks(3)
        .map(|c| c.iter().copied().fold(0.0, f64::max))
        .collect();
    for (q, qd) in [(None, None), (Some(&quality[..]), Some(&best[..]))] {
        let base = estimate_homography(
            &s,
            &d,
            &RobustOptions {
                quality: qd,
                ..opts
            },
        )
        .unwrap();
        let o = RobustOptions { quality: q, ..opts };
        let r = estimate_homography(&repeat(&s, 3), &repeat(&d, 3), &o).unwrap();
        assert_eq!(r.h, base.h);
        assert_eq!(r.num_inliers, base.num_inliers);
        assert!(
            r.num_inliers > 100 && r.num_inliers <= 140,
            "{}",
            r.num_inliers
        );
        assert_eq!(r.inliers, repeat_mask(&base.inliers, 3));
    }
}

fn repeat_mask(m: &[bool], copies: usize) -> Vec<bool> {
    m.iter()
        .flat_map(|b| std::iter::repeat_n(*b, copies))
        .collect()
}
