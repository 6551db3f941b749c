//! End to end on a small run: the paper pipeline produces a finite table, a JSON object with
//! every documented key, and both image files; the same seed reproduces it.

use insideout::paper::{self, PaperConfig};

fn small() -> PaperConfig {
    let mut cfg = PaperConfig {
        episodes: 6,
        ..PaperConfig::default()
    };
    cfg.env.episode.max_steps = 300;
    cfg.train.epochs = 3;
    cfg
}

#[test]
fn small_paper_run_gives_a_finite_table_and_both_figures() {
    let cfg = small();
    let dir = std::env::temp_dir().join(format!("insideout-paper-{}", std::process::id()));
    let mut stages = Vec::new();
    let mut progress = |s: &str, _d: usize, _t: usize| {
        if stages.last().map(String::as_str) != Some(s) {
            stages.push(s.to_string());
        }
    };
    let r = paper::run(&cfg, 3, Some(&dir), &mut progress).unwrap();
    assert_eq!(stages, ["simulate", "train", "track"]);
    let j = r.to_json();
    for key in [
        "nn_rmse",
        "pf_rmse",
        "kf_rmse",
        "ray_pf_rmse",
        "pf_rmse_gap1s",
        "kf_rmse_gap1s",
        "ray_pf_rmse_gap1s",
        "pf_rmse_all",
        "kf_rmse_all",
        "ray_pf_rmse_all",
        "pf_cover95",
        "kf_cover95",
        "ray_pf_cover95",
        "coverage",
        "frames",
        "seconds",
    ] {
        assert!(j.get(key).is_some(), "missing {key} in {j}");
    }
    for key in [
        "nn_rmse",
        "pf_rmse",
        "kf_rmse",
        "ray_pf_rmse",
        "pf_rmse_all",
        "coverage",
    ] {
        let v = j[key].as_f64().unwrap_or(f64::NAN);
        assert!(v.is_finite() && v >= 0.0, "{key} = {v}");
    }
    // Even a tiny run must locate the person far better than the workspace's size.
    assert!(j["nn_rmse"].as_f64().unwrap() < 0.5, "{j}");
    assert!(j["pf_rmse"].as_f64().unwrap() < 0.5, "{j}");
    assert_eq!(
        j["frames"].as_u64().unwrap() as usize,
        r.test_episodes * 301
    );
    for ext in ["png", "svg"] {
        let p = dir.join(format!("trajectory.{ext}"));
        let len = std::fs::metadata(&p).map(|m| m.len()).unwrap_or(0);
        assert!(len > 1000, "{} missing or empty", p.display());
    }
    let again = paper::run(&cfg, 3, None, &mut |_, _, _| {}).unwrap();
    assert_eq!(again.scores, r.scores, "same seed, different scores");
}
