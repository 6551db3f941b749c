//! End-to-end tests of the data crate on small generated datasets: .npy round trip and env
//! replay, determinism across thread counts, whole-episode splits, corrupt files.

use std::path::{Path, PathBuf};

use insideout_data::{DataError, Dataset, NO_PERSON, SplitConfig};
use insideout_env::{Env, EnvConfig};

/// Short episodes (4.5 s) keep generation to about a second.
fn small_config() -> EnvConfig {
    let mut cfg = EnvConfig::default();
    cfg.episode.max_steps = 150;
    cfg
}

fn tmp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("insideout-data-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    d
}

fn small(episodes: usize, seed: u64) -> Dataset {
    Dataset::generate(&small_config(), episodes, seed, 2, |_, _| {}).unwrap()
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

#[test]
fn dataset_round_trips_through_npy_and_replays_the_env() {
    let data = small(3, 11);
    assert_eq!(data.len(), 3 * 151);
    assert_eq!(data.episode_ids(), vec![0, 1, 2]);
    let dir = tmp("roundtrip");
    data.save(&dir).unwrap();
    let back = Dataset::load(&dir).unwrap();
    assert_eq!(back.distances, data.distances);
    assert_eq!(back.labels, data.labels);
    assert_eq!(back.points, data.points);
    assert_eq!(back.poses, data.poses);
    assert_eq!(back.meta.env, data.meta.env);
    assert_eq!(back.meta.reset_seeds, vec![11, 12, 13]);
    // Episode 1 is what a fresh env gives for reset(Some(seed + 1)), frame by frame.
    let mut env = Env::new(small_config()).unwrap();
    let (_, r) = back.episode_ranges()[1].clone();
    for (i, s) in r.zip(env.samples(Some(12))) {
        let s = s.unwrap();
        assert_eq!(back.observation(i), s.observation, "frame {i}");
        assert_eq!(back.pose(i), s.info.human);
        let whose: Vec<u8> = (s.info.hit_person.iter())
            .map(|p| p.map_or(NO_PERSON, |k| k as u8))
            .collect();
        assert_eq!(
            back.hit_person[i * back.sensors()..(i + 1) * back.sensors()],
            whose[..]
        );
        let hits: Vec<f32> = s.info.true_hits.iter().flatten().copied().collect();
        assert_eq!(back.true_hits(i), &hits[..]);
    }
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn generation_does_not_depend_on_the_thread_count() {
    let cfg = small_config();
    let a = Dataset::generate(&cfg, 3, 5, 1, |_, _| {}).unwrap();
    let b = Dataset::generate(&cfg, 3, 5, 2, |_, _| {}).unwrap();
    assert_eq!(a, b);
    let c = Dataset::generate(&cfg, 3, 6, 2, |_, _| {}).unwrap();
    assert_ne!(a.poses, c.poses);
}

#[test]
fn splits_are_by_whole_episodes() {
    let data = small(10, 1);
    let s = data.split(&SplitConfig::default()).unwrap();
    let (tr, va, te) = (
        s.train.episode_ids(),
        s.val.episode_ids(),
        s.test.episode_ids(),
    );
    assert_eq!((tr.len(), va.len(), te.len()), (7, 2, 1));
    assert!(tr.iter().all(|e| !va.contains(e) && !te.contains(e)));
    assert!(va.iter().all(|e| !te.contains(e)));
    // Contiguous: train is the first 7 episode indices, validation the next 2, test the last.
    assert_eq!((tr[0], tr[6], va[0], va[1], te[0]), (0, 6, 7, 8, 9));
    assert_eq!(s.train.len() + s.val.len() + s.test.len(), data.len());
    assert!(small(2, 1).split(&SplitConfig::default()).is_err());
}

#[test]
fn bad_dataset_files_are_typed_errors() {
    let data = small(1, 3);
    let dir = tmp("baddata");
    let fresh = || {
        data.save(&dir).unwrap();
    };
    fresh();
    truncate(&dir.join("points.npy"));
    let e = Dataset::load(&dir).unwrap_err();
    assert!(matches!(e, DataError::Corrupt { .. }), "{e}");
    assert!(e.to_string().contains("points.npy"));
    fresh();
    flip_byte(&dir.join("labels.npy"), 200);
    let e = Dataset::load(&dir).unwrap_err();
    assert!(e.to_string().contains("checksum"), "{e}");
    fresh();
    std::fs::remove_file(dir.join("poses.npy")).unwrap();
    let e = Dataset::load(&dir).unwrap_err();
    assert!(
        matches!(e, DataError::Io { .. }) && e.to_string().contains("poses.npy"),
        "{e}"
    );
    fresh();
    let meta = dir.join("meta.json");
    let text = std::fs::read_to_string(&meta).unwrap();
    std::fs::write(&meta, &text[..text.len() / 3]).unwrap();
    assert!(matches!(
        Dataset::load(&dir).unwrap_err(),
        DataError::Json { .. }
    ));
    // A frame count that disagrees with the arrays is a shape error naming the array.
    fresh();
    let n = data.len();
    std::fs::write(
        &meta,
        text.replace(&format!("\"frames\": {n}"), "\"frames\": 7"),
    )
    .unwrap();
    let e = Dataset::load(&dir).unwrap_err();
    assert!(matches!(e, DataError::Inconsistent { .. }), "{e}");
    assert!(e.to_string().contains("distances.npy"), "{e}");
    // Whose return must agree with the labels: a person's id exactly where a person was hit
    // (saved afresh, so the checksums hold and the consistency check must catch it).
    let mut bad = data.clone();
    let k = bad.hit_person.len() - 1;
    bad.hit_person[k] = if bad.hit_person[k] == NO_PERSON {
        0
    } else {
        NO_PERSON
    };
    bad.save(&dir).unwrap();
    let e = Dataset::load(&dir).unwrap_err();
    assert!(e.to_string().contains("hit_person.npy"), "{e}");
    assert!(matches!(
        Dataset::load(tmp("none")).unwrap_err(),
        DataError::Io { .. }
    ));
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn scrambling_changes_every_truth_column_and_nothing_else() {
    let data = small(1, 4);
    let mut s = data.clone();
    s.scramble_truth(7);
    assert_eq!(
        Dataset::truth_files(),
        [
            "poses.npy",
            "true_hits.npy",
            "labels.npy",
            "human_returns.npy",
            "hit_person.npy"
        ]
    );
    let changed = |a: &[f32], b: &[f32]| a.iter().zip(b).filter(|(x, y)| x != y).count();
    assert!(changed(&s.poses, &data.poses) > data.poses.len() * 99 / 100);
    assert!(changed(&s.true_hits, &data.true_hits) > data.true_hits.len() * 99 / 100);
    // Labels: random codes of the five classes, most of them changed.
    let flipped = (s.labels.iter())
        .zip(&data.labels)
        .filter(|(a, b)| a != b)
        .count();
    assert!(
        flipped > data.labels.len() * 7 / 10,
        "{flipped} labels changed"
    );
    assert!(s.labels.iter().all(|&c| c < 5));
    let counted = (s.human_returns.iter())
        .zip(&data.human_returns)
        .filter(|(a, b)| a != b);
    assert!(counted.count() > data.human_returns.len() * 9 / 10);
    // Whose return: random ids 0..=16 (16 stands for none here), nearly all changed.
    let moved = (s.hit_person.iter())
        .zip(&data.hit_person)
        .filter(|(a, b)| a != b)
        .count();
    assert!(moved > data.hit_person.len() * 9 / 10, "{moved} changed");
    assert!(s.poses.iter().all(|v| v.abs() <= 10.0));
    for i in 0..data.len() {
        assert_eq!(s.observation(i), data.observation(i));
    }
}

#[test]
fn a_dataset_of_a_scene_says_whose_return_each_reading_was() {
    let mut cfg = small_config();
    insideout_env::Scene::Workbench.apply(&mut cfg).unwrap();
    let data = Dataset::generate(&cfg, 2, 5, 2, |_, _| {}).unwrap();
    let human = insideout_env::Label::Human.code();
    let mut whose = [0usize; 3];
    for (&p, &l) in data.hit_person.iter().zip(&data.labels) {
        assert_eq!(p != NO_PERSON, l == human);
        if p != NO_PERSON {
            whose[usize::from(p).min(2)] += 1;
        }
    }
    // The workbench's operator (0) and passer-by (1) are both seen; nobody else exists.
    assert!(whose[0] > 0 && whose[1] > 0 && whose[2] == 0, "{whose:?}");
}
