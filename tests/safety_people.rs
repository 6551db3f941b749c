//! Safety with several people in the cell: the scorer judges the arm against whoever its
//! motion endangers most (not person 0 alone), the oracle keeps clear of everyone, and the
//! `people` eyes (the ray filter plus every multi-target track as an obstacle) keep the
//! workbench's operator and passer-by safe where the single-target ray filter alone does not
//! always.

use insideout::env::{Body, Observation, RobotModel, Scene};
use insideout::learn::Detector;
use insideout::safety::{
    Decision, EyesKind, FrameTruth, Mode, Reason, SafetyConfig, Scorer, controller_for, run_episode,
};

#[test]
fn a_second_person_at_a_moving_link_is_a_violation() {
    let cfg = SafetyConfig::default();
    let controller = controller_for(&cfg, None, &[]).unwrap();
    let env = &cfg.paper.env;
    let model = RobotModel::from_config(&env.robot).unwrap();
    let q = [0.0, -1.57, 1.2, -1.2, -1.57, 0.0];
    let obs = Observation {
        joint_angles: q,
        joint_velocities: [0.0, 0.5, 0.5, 0.0, 0.0, 0.0],
        ..Observation::default()
    };
    let decision = Decision {
        scale: 1.0,
        mode: Mode::Full,
        protective: false,
        separation: None,
        protective_distance: None,
        reason: Reason::Clear,
        terms: None,
        link: None,
    };
    // Person 0 far off in a corner; the arm's program moves on (a new commanded target).
    let mut truth = FrameTruth {
        time: 0.03,
        human: [1.9, 1.9, 0.0, 0.0],
        min_separation: 2.0,
        commanded: [0.1; 6],
        others: Vec::new(),
    };
    let score = |truth: &FrameTruth| {
        let mut s = Scorer::new(model.clone(), env.human.body, 0.03, &q, [0.0; 6]);
        s.score(&cfg, &controller, &obs, truth, &decision)
    };
    let alone = score(&truth);
    assert!(alone.moving && alone.true_margin > 0.0, "{alone:?}");
    assert!(!alone.violation());
    // A second person at the base column: the margin is theirs, and negative.
    truth.others.push(([0.25, 0.0, 0.0, 0.0], Body::default()));
    let crowded = score(&truth);
    assert!(crowded.true_margin < 0.0, "{crowded:?}");
    assert!(crowded.violation());
    assert!(crowded.true_margin < alone.true_margin - 1.0);
}

#[test]
fn the_oracle_and_the_people_eyes_keep_clear_of_everyone_at_the_workbench() {
    let mut cfg = SafetyConfig {
        eyes: vec![EyesKind::People],
        ..SafetyConfig::default()
    };
    Scene::Workbench.apply(&mut cfg.paper.env).unwrap();
    cfg.paper.env.episode.max_steps = 1000;
    let detector = Detector::CircleFit(cfg.paper.fit);
    let mut near = 0;
    for kind in [EyesKind::Oracle, EyesKind::People] {
        let controller = controller_for(&cfg, Some(kind), &[]).unwrap();
        for seed in [9000, 9001] {
            let run = run_episode(&cfg, kind, &controller, &detector, 0.15, seed, 5).unwrap();
            let violations = run.frames.iter().filter(|f| f.violation()).count();
            let contacts = run.frames.iter().filter(|f| f.contact()).count();
            assert_eq!((violations, contacts), (0, 0), "{kind:?} seed {seed}");
            // Someone comes within a metre of the arm while it moves: the zeros are earned.
            near += run
                .frames
                .iter()
                .filter(|f| f.moving && f.true_separation < 1.0)
                .count();
        }
    }
    assert!(
        near > 50,
        "only {near} moving frames with someone within 1 m"
    );
}
