//! Z_d's calibrated multiplier (`src/safety/calibration.rs`): the score is the error toward
//! the arm in the eyes' own standard deviations, so an eyes that reports twice the spread
//! gets half the multiplier and the same margin in metres; a score's sign says closer or
//! farther; a config that cannot be calibrated names its field.

use insideout::data::Dataset;
use insideout::learn::{CircleFitConfig, Detector};
use insideout::safety::{self, EyesKind, SafetyConfig, SsmController};
use insideout::track::Estimate;
use insideout::track::ssm::UncertaintyRegion;

fn config() -> SafetyConfig {
    let mut cfg = SafetyConfig::default();
    cfg.paper.env.episode.max_steps = 600;
    cfg
}

fn controller(cfg: &SafetyConfig) -> SsmController {
    let env = &cfg.paper.env;
    SsmController::new(&cfg.ssm, &cfg.controller, &env.robot, &env.room).unwrap()
}

#[test]
fn the_score_is_the_error_toward_the_arm_in_the_eyes_own_sigma() {
    let cfg = config();
    let c = controller(&cfg);
    let q = [0.0, -1.2, 1.0, 0.0, 1.2, 0.0];
    let body = cfg.paper.env.human.body;
    let est = Estimate {
        mean: [1.6, 0.4, 0.0, 0.0],
        cov: [
            [0.04, 0.0, 0.0, 0.0],
            [0.0, 0.01, 0.0, 0.0],
            [0.0, 0.0, 0.1, 0.0],
            [0.0, 0.0, 0.0, 0.1],
        ],
    };
    let u = c.arm().closest_approach(&q, est.position(), &body).along();
    let sigma = (0.04 * u[0] * u[0] + 0.01 * u[1] * u[1]).sqrt();
    // The person truly 0.15 m closer to the arm along the line than estimated: the
    // separation shrinks by 0.15 |u|² (`u` is the floor part of a 3-D unit vector), in σ.
    let closer = [1.6 - 0.15 * u[0], 0.4 - 0.15 * u[1]];
    let s = safety::along_line_score(&c, &q, &est, closer, &body).unwrap();
    let expected = 0.15 * (u[0] * u[0] + u[1] * u[1]) / sigma;
    assert!((s - expected).abs() < 1e-4, "{s} vs {expected}");
    // Farther: negative, the same size.
    let farther = [1.6 + 0.15 * u[0], 0.4 + 0.15 * u[1]];
    let f = safety::along_line_score(&c, &q, &est, farther, &body).unwrap();
    assert!((f + s).abs() < 1e-3, "{f} vs {s}");
    // Across the line it does not count.
    let across = [1.6 - 0.15 * u[1], 0.4 + 0.15 * u[0]];
    let x = safety::along_line_score(&c, &q, &est, across, &body).unwrap();
    assert!(x.abs() < 0.05 * s, "{x}");
    // No spread along the line: no score.
    let point = Estimate {
        cov: [[0.0; 4]; 4],
        ..est
    };
    assert_eq!(
        safety::along_line_score(&c, &q, &point, closer, &body),
        None
    );
}

#[test]
fn twice_the_reported_spread_halves_the_multiplier() {
    let cfg = config();
    let c = controller(&cfg);
    let val = Dataset::generate(&cfg.paper.env, 2, 40, 1, |_, _| {}).unwrap();
    // The detector alone reports its given RMSE as its spread; its detections do not change.
    let detector = Detector::CircleFit(CircleFitConfig::default());
    let at = |rmse: f32| {
        let coverage = cfg.calibration.coverage;
        safety::calibrate(
            &cfg.paper,
            coverage,
            EyesKind::Detector,
            &c,
            &detector,
            rmse,
            &val,
            1,
        )
        .unwrap()
    };
    let (narrow, wide) = (at(0.1), at(0.2));
    println!("{narrow:?}\n{wide:?}");
    assert_eq!(narrow.frames, wide.frames);
    assert!(
        narrow.frames > 740,
        "too few frames for the quantile: {narrow:?}"
    );
    assert!(narrow.k > 0.0 && narrow.k.is_finite(), "{narrow:?}");
    assert!(
        (wide.k - narrow.k / 2.0).abs() < 1e-4 * narrow.k,
        "{} vs {}",
        wide.k,
        narrow.k
    );
    // The margin in metres is what the errors need, whatever the spread claims: the circle
    // fit's errors toward the arm reach decimetres, not millimetres or metres.
    let margin = narrow.k * 0.1;
    assert!((0.05..1.0).contains(&margin), "{margin} m");
}

#[test]
fn a_calibration_that_cannot_run_names_its_field() {
    let mut cfg = config();
    cfg.calibration.coverage = 1.0;
    let e = cfg.validate().unwrap_err().to_string();
    assert!(e.contains("calibration.coverage"), "{e}");
    let mut cfg = config();
    cfg.ssm.position_uncertainty.region = UncertaintyRegion::Ellipse95;
    let e = cfg.validate().unwrap_err().to_string();
    assert!(e.contains("calibration.enabled"), "{e}");
    cfg.calibration.enabled = false;
    cfg.validate().unwrap();
}
