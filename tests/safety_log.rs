//! The per-frame safety log (`insideout safety --log DIR`): what it writes is exactly what the
//! scorer scored, frame by frame, with the terms that made each decision.

use insideout::learn::{CircleFitConfig, Detector};
use insideout::safety::{
    self, EpisodeRuns, EyesKind, LOG_COLUMNS, Mode, SafetyConfig, SsmController,
};

#[test]
fn the_log_holds_every_frame_its_terms_and_its_score() {
    let mut cfg = SafetyConfig::default();
    cfg.paper.env.episode.max_steps = 600;
    let env = &cfg.paper.env;
    let controller = SsmController::new(&cfg.ssm, &cfg.controller, &env.robot, &env.room).unwrap();
    let detector = Detector::CircleFit(CircleFitConfig::default());
    let runs: Vec<_> = [EyesKind::Oracle, EyesKind::Nobody]
        .into_iter()
        .map(|k| safety::run_episode(&cfg, k, &controller, &detector, 0.1, 3, 1).unwrap())
        .collect();
    let episodes = [EpisodeRuns {
        reset_seed: 3,
        free_path: 1.0,
        free_goals: 0,
        runs,
    }];
    let dir = std::path::Path::new(env!("CARGO_TARGET_TMPDIR")).join("safety_log");
    let _ = std::fs::remove_dir_all(&dir);
    let written = safety::write_log(&dir, &episodes).unwrap();
    assert_eq!(written.len(), 3);
    let index = std::fs::read_to_string(dir.join("index.csv")).unwrap();
    assert_eq!(index.lines().count(), 3, "{index}");
    assert!(
        index.contains("episode_00_oracle.csv,0,3,oracle,601,"),
        "{index}"
    );
    for run in &episodes[0].runs {
        let text = std::fs::read_to_string(dir.join(format!("episode_00_{}.csv", run.eyes.name())))
            .unwrap();
        let mut lines = text.lines();
        assert_eq!(lines.next().unwrap(), LOG_COLUMNS.join(","));
        let rows: Vec<Vec<&str>> = lines.map(|l| l.split(',').collect()).collect();
        assert_eq!(rows.len(), run.frames.len());
        let col = |name: &str| LOG_COLUMNS.iter().position(|c| *c == name).unwrap();
        let num = |r: &Vec<&str>, name: &str| r[col(name)].parse::<f32>().unwrap();
        let mut reasons = std::collections::BTreeSet::new();
        for (r, f) in rows.iter().zip(&run.frames) {
            assert_eq!(r.len(), LOG_COLUMNS.len());
            // Exactly the scored values, and the terms that add up to the S_p judged by.
            assert_eq!(num(r, "time"), f.time);
            assert_eq!(num(r, "scale"), f.scale);
            assert_eq!(num(r, "true_margin"), f.true_margin);
            assert_eq!(num(r, "true_s_p"), f.true_terms.s_p);
            assert_eq!(r[col("violation")], if f.violation() { "1" } else { "0" });
            assert_eq!(r[col("contact")], if f.contact() { "1" } else { "0" });
            let sum: f32 = ["s_h", "s_r", "s_s", "c", "z_d", "z_r"]
                .iter()
                .map(|t| num(r, &format!("true_{t}")))
                .sum();
            assert!((sum - num(r, "true_s_p")).abs() < 1e-5, "{r:?}");
            if run.eyes == EyesKind::Oracle {
                // The oracle sees the true position, around the controller's broader body
                // (0.25 m against the simulated person's radius), so it measures no more
                // separation than the truth; its own terms add up to its S_p too.
                assert_eq!(num(r, "eyes_link") as usize, f.link.unwrap());
                assert!(
                    num(r, "eyes_separation") <= f.true_separation + 1e-6,
                    "{r:?}"
                );
                let sum: f32 = ["s_h", "s_r", "s_s", "c", "z_d", "z_r"]
                    .iter()
                    .map(|t| num(r, &format!("eyes_{t}")))
                    .sum();
                assert!((sum - num(r, "eyes_s_p")).abs() < 1e-5, "{r:?}");
            } else {
                assert_eq!(r[col("eyes_s_p")], "");
            }
            let stopped = f.mode == Mode::Stopped;
            assert_eq!(r[col("mode")] == "stopped", stopped);
            reasons.insert(r[col("reason")].to_string());
        }
        let violations = rows.iter().filter(|r| r[col("violation")] == "1").count();
        match run.eyes {
            EyesKind::Oracle => {
                assert_eq!(violations, 0);
                assert!(reasons.contains("slowed"), "{reasons:?}");
            }
            _ => {
                // The positive control: full speed throughout, and the log shows its violations.
                assert!(violations > 0);
                assert_eq!(reasons.into_iter().collect::<Vec<_>>(), ["clear"]);
            }
        }
    }
}
