//! The safety scorer itself: that it counts what it claims to (violations, contacts, false
//! stops, productivity) on frames written by hand, and a positive control — eyes that always
//! see nobody keep the arm at full speed, and the scorer must find their violations and
//! contacts where the oracle, on the same episodes, has none.

use insideout::learn::{CircleFitConfig, Detector};
use insideout::safety::{
    self, EpisodeRuns, EyesKind, EyesRun, FrameRecord, Mode, Reason, SafetyConfig, SpeedBound,
    SsmController,
};
use insideout::track::ssm::SsmTerms;

fn frame(mode: Mode, moving: bool, true_separation: f32, true_margin: f32) -> FrameRecord {
    FrameRecord {
        time: 0.0,
        scale: if mode == Mode::Stopped { 0.0 } else { 1.0 },
        mode,
        separation: None,
        protective_distance: None,
        true_separation,
        true_margin,
        moving,
        braking: false,
        fault: false,
        reason: Reason::Clear,
        terms: None,
        link: None,
        true_terms: SsmTerms::default(),
        true_link: 3,
    }
}

#[test]
fn the_scorer_counts_violations_contacts_false_stops_and_productivity() {
    let cfg = SafetyConfig {
        eyes: vec![EyesKind::Oracle, EyesKind::Pf],
        ..SafetyConfig::default()
    };
    let oracle = EyesRun {
        eyes: EyesKind::Oracle,
        frames: vec![
            frame(Mode::Full, true, 1.0, 0.5),
            frame(Mode::Full, true, 0.8, 0.3),
            frame(Mode::Stopped, false, 0.3, -0.2),
            frame(Mode::Full, true, 0.9, 0.4),
        ],
        path: 2.0,
        goals: 4,
    };
    let pf = EyesRun {
        eyes: EyesKind::Pf,
        frames: vec![
            // Moving with too little margin: a violation.
            frame(Mode::Full, true, 0.4, -0.1),
            // Moving while touching: a violation and a contact.
            frame(Mode::Reduced, true, -0.01, -0.6),
            // At rest with a negative margin: neither (the person walked into a still arm).
            frame(Mode::Stopped, false, -0.05, -0.7),
            // Stopped while the oracle ran at full speed: a false stop (the eyes failed).
            FrameRecord {
                fault: true,
                ..frame(Mode::Stopped, false, 0.9, 0.4)
            },
        ],
        path: 1.0,
        goals: 1,
    };
    let episodes = [EpisodeRuns {
        reset_seed: 0,
        free_path: 4.0,
        free_goals: 8,
        runs: vec![oracle, pf],
    }];
    let rows = safety::score(&cfg, &episodes);
    let (o, p) = (&rows[0], &rows[1]);
    assert_eq!((o.eyes.as_str(), p.eyes.as_str()), ("oracle", "pf"));
    assert_eq!((o.violations, o.contacts, o.false_stops), (0, 0, 0));
    assert_eq!((p.violations, p.violation_episodes, p.contacts), (2, 1, 1));
    assert_eq!(
        (p.false_stops, p.fault_frames, o.fault_frames),
        (1, 1, 0),
        "{p:?}"
    );
    assert_eq!(p.min_separation_moving, -0.01);
    assert_eq!(p.min_margin_moving, -0.6);
    assert!((o.productivity - 0.5).abs() < 1e-12 && (p.productivity - 0.25).abs() < 1e-12);
    assert!((p.productivity_vs_oracle - 0.5).abs() < 1e-12, "{p:?}");
    // Goals: 4 and 1 in the one episode, against the unsupervised arm's 8.
    assert_eq!((o.goals_per_episode, p.goals_per_episode), (4.0, 1.0));
    assert_eq!((o.goals_vs_free, p.goals_vs_free), (0.5, 0.125));
    assert_eq!(p.goals_vs_oracle, 0.25);
}

#[test]
fn eyes_that_see_nobody_score_violations_and_contacts_where_the_oracle_has_none() {
    let mut cfg = SafetyConfig::default();
    cfg.paper.env.episode.max_steps = 1000;
    let env = &cfg.paper.env;
    let controller = SsmController::new(&cfg.ssm, &cfg.controller, &env.robot, &env.room).unwrap();
    // Neither eyes reads the detector; the closed loop's signature asks for one.
    let detector = Detector::CircleFit(CircleFitConfig::default());
    let (mut nobody, mut oracle) = ((0, 0, 0, 0), (0, 0, 0, 0));
    for reset_seed in 0..8 {
        for (kind, tally) in [
            (EyesKind::Nobody, &mut nobody),
            (EyesKind::Oracle, &mut oracle),
        ] {
            let run = safety::run_episode(&cfg, kind, &controller, &detector, 0.1, reset_seed, 1)
                .unwrap();
            tally.0 += run.frames.iter().filter(|f| f.violation()).count();
            tally.1 += run.frames.iter().filter(|f| f.contact()).count();
            tally.2 += run.frames.iter().filter(|f| f.mode == Mode::Full).count();
            tally.3 += run.goals;
        }
    }
    println!("nobody (violations, contacts, full frames, goals) {nobody:?}, oracle {oracle:?}");
    assert_eq!(nobody.2, 8 * 1001, "nobody's arm never slows");
    assert!(nobody.0 > 100, "a full-speed arm violates S_p: {nobody:?}");
    assert!(nobody.1 > 0, "and touches the person: {nobody:?}");
    assert_eq!((oracle.0, oracle.1), (0, 0), "{oracle:?}");
    // Goals reached: the arm that never slows reaches the most, the supervised one fewer.
    assert!(nobody.3 >= 8, "{nobody:?}");
    assert!(oracle.3 < nobody.3, "{oracle:?} vs {nobody:?}");
}

#[test]
fn the_oracle_does_not_violate_where_its_servos_overshoot_the_cap() {
    // Episodes outside those `controller.speed_overshoot` was measured on (reset seeds 0-39)
    // where the oracle, judging scales at their caps alone, violated S_p while the dynamic
    // arm's wrist overshot the cap; with the overshoot and the measured speeds in the bound it
    // must not, under either bound.
    let run = |bound: SpeedBound| {
        let mut cfg = SafetyConfig::default();
        cfg.controller.speed_bound = bound;
        let env = &cfg.paper.env;
        let controller =
            SsmController::new(&cfg.ssm, &cfg.controller, &env.robot, &env.room).unwrap();
        let detector = Detector::CircleFit(CircleFitConfig::default());
        [89, 118, 147].map(|reset_seed| {
            let r = safety::run_episode(
                &cfg,
                EyesKind::Oracle,
                &controller,
                &detector,
                0.1,
                reset_seed,
                1,
            )
            .unwrap();
            r.frames.iter().filter(|f| f.violation()).count()
        })
    };
    assert_eq!(run(SpeedBound::Reachable), [0, 0, 0]);
    assert_eq!(run(SpeedBound::Cap), [0, 0, 0]);
    // Until 2026-12-25 the cap bound with no overshoot violated in all three, the positive
    // control of this test. Both bounds now also hold what each joint can reach from its
    // measured speed before a cut takes hold, which alone keeps these three at 0 (measured:
    // [0, 0, 0] for either bound with a zero overshoot); `tests/speed_bound.rs` checks every
    // speed the arm runs at against the bounds directly (with the elbow's and wrist 1's
    // overshoot at their former 0.50 and 0.70 rad/s, the default bound was exceeded there).
}
