//! Tira-teima integration tests (pitch model, calibration, offside, uncertainty).

use homog_core::pitch::synth_camera::BroadcastCamera;
use homog_core::pitch::Pitch;
use homog_core::Point2;

#[test]
fn pitch_broadcast_cameras_see_the_pitch_upright_and_in_range() {
    let pitch = Pitch::default();
    for seed in 0..200 {
        let cam = BroadcastCamera::random(&pitch, seed);
        let [x, y, z] = cam.centre;
        assert!(
            (26.25..=78.75).contains(&x)
                && (-60.0..=-30.0).contains(&y)
                && (15.0..=40.0).contains(&z)
        );
        assert!((20.0..=60.0).contains(&cam.hfov_deg));
        assert!(matches!(
            (cam.width_px, cam.height_px),
            (1280, 720) | (1920, 1080)
        ));
        // The look-at point is at the image centre; x grows to the right; the far touchline
        // is above the near one (smaller v).
        let c = cam.project(cam.look_at).unwrap();
        assert!((c.x - (f64::from(cam.width_px) - 1.0) / 2.0).abs() < 1e-6);
        let a = cam
            .project(Point2::new(cam.look_at.x, cam.look_at.y + 1.0))
            .unwrap();
        let b = cam
            .project(Point2::new(cam.look_at.x + 1.0, cam.look_at.y))
            .unwrap();
        assert!(a.y < c.y && b.x > c.x, "seed {seed}");
        assert!(cam.visible_landmarks(&pitch, 0.0).len() >= 6);
    }
}
