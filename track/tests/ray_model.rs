//! The ray beam model on hand-built readings: its likelihood peaks at the person, not at the
//! body surface.

mod synthetic;

use insideout_track::RayModel;
use synthetic::ring_readings;

/// Grid search of the log-likelihood in a ±0.4 m square around `truth`, 1 cm cells.
fn argmax(model: &RayModel, readings: &[insideout_env::Reading], truth: [f32; 2]) -> [f32; 2] {
    let mut best = (f32::NEG_INFINITY, truth);
    for i in -40..=40 {
        for j in -40..=40 {
            let p = [truth[0] + 0.01 * i as f32, truth[1] + 0.01 * j as f32];
            let l = model.log_likelihood(readings, p[0], p[1]);
            if l > best.0 {
                best = (l, p);
            }
        }
    }
    best.1
}

#[test]
fn likelihood_peaks_within_6cm_of_the_person() {
    // Noise-free readings: use the model's tight settings (its defaults are widened for the
    // env's correlated model errors). Tolerance 6 cm: with one or two returns the bearing
    // inside a 25° cone is only loosely fixed, by the NoReturn neighbours.
    let model = RayModel {
        range_sigma_abs: 0.02,
        lateral_sigma: 0.03,
        hit_prob: 0.9,
        ..RayModel::default()
    };
    for (truth, z) in [
        ([1.2f32, 0.5f32], 1.0f32),
        ([-0.7, 1.1], 0.8),
        ([0.3, -1.4], 1.3),
    ] {
        let readings = ring_readings([0.0, 0.0], z, truth[0], truth[1]);
        let humans = readings.iter().filter(|r| r.is_human()).count();
        assert!(humans >= 1, "the ring sees the person at {truth:?}");
        let best = argmax(&model, &readings, truth);
        let err = (best[0] - truth[0]).hypot(best[1] - truth[1]);
        assert!(
            err < 0.06,
            "peak {best:?} vs truth {truth:?}: {err} m ({humans} human returns)"
        );
        // The naive estimate, the mean return point, sits on the body surface ~0.2 m short.
        let hits: Vec<_> = readings.iter().filter(|r| r.is_human()).collect();
        let mx = hits.iter().map(|r| r.point[0]).sum::<f32>() / hits.len() as f32;
        let my = hits.iter().map(|r| r.point[1]).sum::<f32>() / hits.len() as f32;
        let naive = (mx - truth[0]).hypot(my - truth[1]);
        assert!(naive > 0.15, "surface bias of the naive estimate: {naive}");
    }
}

#[test]
fn expected_range_matches_the_capsule_cast_on_the_centre_ray() {
    let model = RayModel::default();
    let readings = ring_readings([0.0, 0.0], 1.0, 1.5, 0.0);
    // Sensor 0 looks along +x from (0.08, 0, 1): the capsule surface is at 1.5 - 0.2 - 0.08.
    let (t, miss) = model.expected_range(&readings[0], 1.5, 0.0).unwrap();
    assert!((t - 1.22).abs() < 1e-4 && miss == 0.0, "{t} {miss}");
    assert!((readings[0].distance - 1.22).abs() < 1e-3);
    // Sensor 4 looks along +y: the person is 90° off its axis, far outside the cone.
    let (_, miss) = model.expected_range(&readings[4], 1.5, 0.0).unwrap();
    assert!(miss > 1.0, "{miss}");
}

#[test]
fn no_return_is_evidence_of_absence() {
    let model = RayModel::default();
    // Person far behind the ring's reach: every reading is NoReturn.
    let readings = ring_readings([0.0, 0.0], 1.0, 5.0, 5.0);
    assert!(readings.iter().all(|r| !r.is_human()));
    // A spot right in front of a sensor is much less likely than one out of every cone's
    // reach.
    let seen = model.log_likelihood(&readings, 1.0, 0.0);
    let unseen = model.log_likelihood(&readings, 1.9, 1.9);
    assert!(unseen - seen > 1.5, "seen {seen}, unseen {unseen}");
}

#[test]
fn cone_pattern_matches_the_env() {
    use insideout_env::tof::cone_directions;
    use rapier3d::prelude::Vector as Vec3;
    let axis = Vec3::new(0.6, 0.8, 0.0);
    let up = Vec3::new(0.0, 0.0, 1.0);
    let env = cone_directions(axis, up, 12.5f32.to_radians(), 9);
    let ours = insideout_track::ray_model::cone_rays(
        axis.to_array(),
        up.to_array(),
        12.5f32.to_radians(),
        9,
    );
    for (a, b) in env.iter().zip(&ours) {
        let d = (a.x - b[0]).abs() + (a.y - b[1]).abs() + (a.z - b[2]).abs();
        assert!(d < 1e-5, "{a:?} vs {b:?}");
    }
}

#[test]
fn exact_cone_rays_locate_the_person_better_than_the_wedge() {
    // Single-frame likelihood peaks over env-like ring frames: the exact rays know which
    // directions of the cone were sampled, the wedge only its outline.
    let exact = RayModel::default();
    let wedge = RayModel {
        rays_per_sensor: 0,
        ..RayModel::default()
    };
    let (mut e_exact, mut e_wedge, mut n) = (0.0f32, 0.0f32, 0);
    for k in 0..12 {
        let a = 0.5 * k as f32;
        let r = 0.9 + 0.08 * k as f32;
        let truth = [r * a.cos(), r * a.sin()];
        let readings = ring_readings([0.0, 0.0], 1.0, truth[0], truth[1]);
        if !readings.iter().any(|r| r.is_human()) {
            continue;
        }
        for (m, e) in [(&exact, &mut e_exact), (&wedge, &mut e_wedge)] {
            let p = argmax(m, &readings, truth);
            *e += (p[0] - truth[0]).powi(2) + (p[1] - truth[1]).powi(2);
        }
        n += 1;
    }
    assert!(n >= 10, "{n} frames with a return");
    let (exact, wedge) = ((e_exact / n as f32).sqrt(), (e_wedge / n as f32).sqrt());
    // Measured: exact 0.061 m, wedge 0.108 m. A single frame with one to three returns
    // leaves the bearing inside a cone ambiguous, so even the exact model errs by ~6 cm; the
    // filter's motion model and neighbouring frames do the rest.
    assert!(exact < 0.75 * wedge, "exact {exact} m vs wedge {wedge} m");
    assert!(exact < 0.075, "exact {exact} m, wedge {wedge} m");
}
