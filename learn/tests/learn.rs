//! End-to-end tests of the learn crate on small generated datasets: training, save/load,
//! corrupt model files and layout checks. The detectors see the readings as in the pipeline,
//! classed by the robot's own [`Twin`]; they are scored on the truth.

use std::path::{Path, PathBuf};

use insideout_env::{EnvConfig, Label, Twin, TwinConfig};
use insideout_learn::prelude::*;
use insideout_learn::{LearnError, mean_baseline};

/// Short episodes (4.5 s) keep generation to about a second.
fn small_config() -> EnvConfig {
    let mut cfg = EnvConfig::default();
    cfg.episode.max_steps = 150;
    cfg
}

fn tmp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("insideout-learn-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    d
}

fn small(episodes: usize, seed: u64) -> Dataset {
    Dataset::generate(&small_config(), episodes, seed, 2, |_, _| {}).unwrap()
}

/// Every reading of `data` classed by the default twin of the robot it was recorded on.
fn twin_classes(data: &Dataset) -> Vec<Label> {
    let env = &data.meta.env;
    let twin = Twin::of_env(env, &TwinConfig::default()).unwrap();
    data.associate(&twin).unwrap()
}

fn flip_byte(path: &Path, at: usize) {
    let mut b = std::fs::read(path).unwrap();
    let i = at.min(b.len() - 1);
    b[i] ^= 0x10;
    std::fs::write(path, b).unwrap();
}

fn truncate(path: &Path) {
    let b = std::fs::read(path).unwrap();
    std::fs::write(path, &b[..b.len() / 2]).unwrap();
}

/// The network's own contribution: on ~5k training frames, 30 epochs of the world-hit-point
/// network (the paper's network read as "48 3-D observations + 6 joint angles") must beat the
/// same network left untrained (learning rate 1e-9) and predicting the mean position, each by
/// more than 2× (measured on the twin's classes: 0.49 m trained, 1.56 untrained, 1.57 the mean
/// on 777 test frames; on the truth labels 0.40 m trained, on 788). The residual
/// network's gain over the circle fit it corrects is ~10 % and needs the full dataset to show;
/// `tests/paper.rs` checks it on the small paper run.
#[test]
fn a_short_training_learns_and_save_load_is_exact() {
    let mut ecfg = small_config();
    ecfg.episode.max_steps = 300;
    let data = Dataset::generate(&ecfg, 20, 21, 2, |_, _| {}).unwrap();
    let s = data.split(&SplitConfig::default()).unwrap();
    let cfg = TrainConfig {
        epochs: 30,
        batch_size: 64,
        ..TrainConfig::default()
    };
    let fit = CircleFitConfig::default();
    let (lt, lv, lx) = (
        twin_classes(&s.train),
        twin_classes(&s.val),
        twin_classes(&s.test),
    );
    let (tr, va, test) = (
        Classed::new(&s.train, &lt).unwrap(),
        Classed::new(&s.val, &lv).unwrap(),
        Classed::new(&s.test, &lx).unwrap(),
    );
    let train = |kind: DetectorKind, cfg: &TrainConfig| {
        let det = Detector::train(kind, &fit, tr, va, cfg, 3).unwrap();
        let e = evaluate(&det, test).unwrap().overall;
        (det, e.rmse, e.frames)
    };
    let kind = DetectorKind::Network {
        layout: Layout::HitPoints,
        joints: true,
    };
    let (det, trained, frames) = train(kind, &cfg);
    let untrained_cfg = TrainConfig {
        epochs: 1,
        lr: 1e-9,
        ..cfg.clone()
    };
    let (_, untrained, _) = train(kind, &untrained_cfg);
    let mean = mean_baseline(&s.train, &s.test).unwrap().overall.rmse;
    assert!(frames > 500, "{frames} test frames");
    assert!(
        trained < 0.5 * untrained && trained < 0.5 * mean,
        "trained {trained:.3} m, untrained {untrained:.3} m, the mean {mean:.3} m"
    );

    let dir = tmp("model");
    det.save(&dir).unwrap();
    let back = Detector::load(&dir).unwrap();
    assert_eq!(back.kind(), kind);
    let (p, q) = (
        det.predict_dataset(test).unwrap(),
        back.predict_dataset(test).unwrap(),
    );
    assert_eq!(p, q);
    // Single-observation prediction agrees with the batch path, and is None without a reading
    // classed as the person.
    let i = (0..s.test.len()).find(|&i| test.sees_person(i)).unwrap();
    let one = back.predict(&s.test.observation(i), test.frame(i)).unwrap();
    let batch = p[i].unwrap();
    assert!((one[0] - batch[0]).abs() < 1e-5 && (one[1] - batch[1]).abs() < 1e-5);
    let j = (0..s.test.len()).find(|&j| !test.sees_person(j)).unwrap();
    assert_eq!(p[j], None);
    assert_eq!(back.predict(&s.test.observation(j), test.frame(j)), None);
    // Classes that are not one per reading are a layout error.
    assert!(matches!(
        back.try_predict(&s.test.observation(i), &test.frame(i)[1..]),
        Err(LearnError::Layout { .. })
    ));

    // Corrupt weight files are errors, not panics.
    let weights = dir.join("model.bpk");
    let good = std::fs::read(&weights).unwrap();
    truncate(&weights);
    let e = Detector::load(&dir).unwrap_err();
    assert!(matches!(e, LearnError::Corrupt { .. }), "{e}");
    std::fs::write(&weights, &good).unwrap();
    flip_byte(&weights, good.len() / 2);
    assert!(
        Detector::load(&dir)
            .unwrap_err()
            .to_string()
            .contains("checksum")
    );
    std::fs::write(&weights, &good).unwrap();
    std::fs::write(dir.join("detector.json"), "{\"format_version\": 1}").unwrap();
    assert!(matches!(
        Detector::load(&dir).unwrap_err(),
        LearnError::Json { .. }
    ));
    std::fs::remove_file(&weights).unwrap();
    assert!(Detector::load(&dir).is_err());
    std::fs::remove_dir_all(&dir).unwrap();

    // A model on data from a different sensor layout is a layout error.
    let mut other = small_config();
    other.sensors.rings.truncate(2);
    let two_rings = Dataset::generate(&other, 1, 1, 1, |_, _| {}).unwrap();
    let l2 = twin_classes(&two_rings);
    let e = det
        .predict_dataset(Classed::new(&two_rings, &l2).unwrap())
        .unwrap_err();
    assert!(matches!(e, LearnError::Layout { .. }), "{e}");
    assert!(e.to_string().contains("32 sensors"), "{e}");
    let obs = two_rings.observation(0);
    assert!(matches!(
        det.try_predict(&obs, &l2[..32]),
        Err(LearnError::Layout { .. })
    ));
}

#[test]
fn geometric_detectors_need_no_training_and_round_trip() {
    let data = small(3, 8);
    let s = data.split(&SplitConfig::default()).unwrap();
    let (lt, lv, lx) = (
        twin_classes(&s.train),
        twin_classes(&s.val),
        twin_classes(&s.test),
    );
    let test = Classed::new(&s.test, &lx).unwrap();
    let det = Detector::train(
        DetectorKind::PushedOut,
        &CircleFitConfig::default(),
        Classed::new(&s.train, &lt).unwrap(),
        Classed::new(&s.val, &lv).unwrap(),
        &TrainConfig::default(),
        0,
    )
    .unwrap();
    // The detector's own arithmetic, on the truth labels: an answer on every frame with a
    // person return. Measured 0.128 m on these frames (0.114 on the paper's full data).
    let truth = s.test.truth_labels();
    let e = evaluate(&det, Classed::new(&s.test, &truth).unwrap()).unwrap();
    assert!(
        e.overall.rmse > 0.09 && e.overall.rmse < 0.15,
        "{}",
        e.overall.rmse
    );
    assert_eq!(e.missed, 0);
    // As the pipeline runs it, on the twin's classes: measured 0.132 m; the frames missed are
    // exactly those with a person return where the twin classes no reading as the person
    // (measured: 1 of 130).
    let e = evaluate(&det, test).unwrap();
    assert!(
        e.overall.rmse > 0.09 && e.overall.rmse < 0.15,
        "{}",
        e.overall.rmse
    );
    let unseen = (0..s.test.len())
        .filter(|&i| s.test.human_returns[i] > 0 && !test.sees_person(i))
        .count();
    assert_eq!(e.missed, unseen);
    assert!(
        unseen * 20 < e.overall.frames,
        "{unseen} of {} frames",
        e.overall.frames
    );
    let dir = tmp("geom");
    det.save(&dir).unwrap();
    let back = Detector::load(&dir).unwrap();
    assert_eq!(back.kind(), DetectorKind::PushedOut);
    assert_eq!(
        back.predict_dataset(test).unwrap(),
        det.predict_dataset(test).unwrap()
    );
    std::fs::remove_dir_all(&dir).unwrap();
    assert_eq!(
        "residual-no-joints".parse::<DetectorKind>().unwrap(),
        DetectorKind::Network {
            layout: Layout::Residual,
            joints: false
        }
    );
    assert!("lasers".parse::<DetectorKind>().is_err());
}
