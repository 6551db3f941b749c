//! Property-based fuzzing of the files insideout reads: dataset directories (.npy + meta.json)
//! and saved detectors (detector.json + burnpack weights). Truncated, bit-flipped, emptied and
//! spliced files give an `Err` naming the problem — never a panic — and a file that still loads
//! loads consistently. The corpus in `tests/corpus/` holds hand-written malformed files.
//!
//! A flipped bit is caught by the checksum compare first, so a second pair of cases damages a
//! file and then records the damaged file's length and checksum in `meta.json` /
//! `detector.json`, as a forger would: the bytes reach the `.npy` decoder, the value checks and
//! burn's loader. Those errors must name the damaged file.

use std::path::{Path, PathBuf};
use std::sync::OnceLock;

use insideout::data::checksum::fnv1a64_hex;
use insideout::env::EnvConfig;
use insideout::learn::{
    CircleFitConfig, Classed, Dataset, Detector, DetectorKind, SplitConfig, TrainConfig,
};
use proptest::prelude::*;

/// A tiny dataset and a trained network, written once for all cases.
fn fixtures() -> &'static (PathBuf, PathBuf) {
    static F: OnceLock<(PathBuf, PathBuf)> = OnceLock::new();
    F.get_or_init(|| {
        let root = std::env::temp_dir().join(format!("insideout-fuzz-{}", std::process::id()));
        let mut env = EnvConfig::default();
        env.episode.max_steps = 40;
        let data = Dataset::generate(&env, 4, 5, 1, |_, _| {}).unwrap();
        let data_dir = root.join("data");
        data.save(&data_dir).unwrap();
        let s = data
            .split(&SplitConfig {
                train: 0.5,
                val: 0.25,
            })
            .unwrap();
        let cfg = TrainConfig {
            epochs: 1,
            ..TrainConfig::default()
        };
        let twin = insideout::paper::association::dataset_twin(&s.train).unwrap();
        let (lt, lv) = (
            s.train.associate(&twin).unwrap(),
            s.val.associate(&twin).unwrap(),
        );
        let det = Detector::train(
            DetectorKind::BEST,
            &CircleFitConfig::default(),
            Classed::new(&s.train, &lt).unwrap(),
            Classed::new(&s.val, &lv).unwrap(),
            &cfg,
            1,
        )
        .unwrap();
        let model_dir = root.join("model");
        det.save(&model_dir).unwrap();
        (data_dir, model_dir)
    })
}

/// A fresh copy of `src` in which `name` is replaced by `mutate(bytes)`.
fn mutated(src: &Path, name: &str, case: u64, mutate: impl Fn(Vec<u8>) -> Vec<u8>) -> PathBuf {
    let dst = src.with_file_name(format!(
        "{}-case{case}-{}",
        src.file_name().unwrap().to_string_lossy(),
        std::process::id()
    ));
    std::fs::create_dir_all(&dst).unwrap();
    for e in std::fs::read_dir(src).unwrap() {
        let e = e.unwrap();
        let bytes = std::fs::read(e.path()).unwrap();
        let out = if e.file_name() == name {
            mutate(bytes)
        } else {
            bytes
        };
        std::fs::write(dst.join(e.file_name()), out).unwrap();
    }
    dst
}

fn files(dir: &Path) -> Vec<String> {
    let mut v: Vec<String> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    v.sort();
    v
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 64, failure_persistence: None, ..ProptestConfig::default() })]

    #[test]
    fn damaged_datasets_are_rejected_not_panicked_on(file in 0usize..64, pos in any::<u64>(), bit in 0u8..8, cut in any::<bool>(), case in any::<u64>()) {
        let (data_dir, _) = fixtures();
        let names = files(data_dir);
        let name = names[file % names.len()].clone();
        let dir = mutated(data_dir, &name, case, |mut b| {
            if b.is_empty() { return b; }
            let p = (pos % b.len() as u64) as usize;
            if cut { b.truncate(p) } else { b[p] ^= 1 << bit }
            b
        });
        let r = Dataset::load(&dir);
        // Every array is checksummed in meta.json, so only a flip in meta.json's own whitespace
        // or formatting can leave the dataset loadable.
        if let Ok(d) = &r {
            prop_assert!(name == "meta.json" && !cut, "damaged {name} loaded");
            prop_assert_eq!(d.len(), Dataset::load(data_dir).unwrap().len());
        } else {
            prop_assert!(!r.unwrap_err().to_string().is_empty());
        }
        let _ = std::fs::remove_dir_all(&dir);
    }

    #[test]
    fn damaged_models_are_rejected_not_panicked_on(file in 0usize..8, pos in any::<u64>(), bit in 0u8..8, cut in any::<bool>(), case in any::<u64>()) {
        let (data_dir, model_dir) = fixtures();
        let names = files(model_dir);
        let name = names[file % names.len()].clone();
        let dir = mutated(model_dir, &name, case, |mut b| {
            if b.is_empty() { return b; }
            let p = (pos % b.len() as u64) as usize;
            if cut { b.truncate(p) } else { b[p] ^= 1 << bit }
            b
        });
        match Detector::load(&dir) {
            Ok(det) => {
                // It loaded: it must still be a working detector for this data or say why not.
                let data = Dataset::load(data_dir).unwrap();
                let twin = insideout::paper::association::dataset_twin(&data).unwrap();
                let labels = data.associate(&twin).unwrap();
                match det.predict_dataset(Classed::new(&data, &labels).unwrap()) {
                    Ok(p) => prop_assert!(p.iter().flatten().all(|x| x[0].is_finite() && x[1].is_finite())),
                    Err(e) => prop_assert!(!e.to_string().is_empty()),
                }
            }
            Err(e) => prop_assert!(!e.to_string().is_empty()),
        }
        let _ = std::fs::remove_dir_all(&dir);
    }
}

/// Damages `bytes`: half the time inside the first 128 bytes (a `.npy` header, a burnpack's
/// table), else anywhere; flips one bit, truncates, or overwrites 8 bytes with `fill`.
fn damage(mut b: Vec<u8>, pos: u64, bit: u8, how: u8, fill: u64) -> Vec<u8> {
    if b.is_empty() {
        return b;
    }
    let p = if how & 4 == 0 {
        (pos % (b.len().min(128) as u64)) as usize
    } else {
        (pos % b.len() as u64) as usize
    };
    match how & 3 {
        0 => b.truncate(p),
        1 => b[p] ^= 1 << bit,
        _ => {
            for (k, x) in fill.to_le_bytes().iter().enumerate() {
                if let Some(y) = b.get_mut(p + k) {
                    *y = *x;
                }
            }
        }
    }
    b
}

/// Sets `file`'s recorded length and checksum to those of `bytes` in a JSON record list.
fn rerecord(
    json: &[u8],
    bytes: &[u8],
    set: impl Fn(&mut serde_json::Value, u64, String),
) -> Vec<u8> {
    let mut v: serde_json::Value = serde_json::from_slice(json).unwrap();
    set(&mut v, bytes.len() as u64, fnv1a64_hex(bytes));
    serde_json::to_vec_pretty(&v).unwrap()
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 96, failure_persistence: None, ..ProptestConfig::default() })]

    #[test]
    fn forged_datasets_reach_the_decoder_and_are_rejected_by_name(file in 0usize..64, pos in any::<u64>(), bit in 0u8..8, how in 0u8..8, fill in any::<u64>(), case in any::<u64>()) {
        let (data_dir, _) = fixtures();
        let arrays: Vec<String> = files(data_dir).into_iter().filter(|f| f.ends_with(".npy")).collect();
        let name = arrays[file % arrays.len()].clone();
        let damaged = damage(std::fs::read(data_dir.join(&name)).unwrap(), pos, bit, how, fill);
        let dir = mutated(data_dir, &name, case, |_| damaged.clone());
        let meta = std::fs::read(dir.join("meta.json")).unwrap();
        let meta = rerecord(&meta, &damaged, |v, len, sum| {
            for a in v["arrays"].as_array_mut().unwrap() {
                if a["file"] == name.as_str() {
                    a["bytes"] = len.into();
                    a["fnv1a64"] = sum.clone().into();
                }
            }
        });
        std::fs::write(dir.join("meta.json"), meta).unwrap();
        match Dataset::load(&dir) {
            // A flip in a value that is still valid (a distance within range, a label code that
            // exists) loads: then it is the same size of dataset.
            Ok(d) => prop_assert_eq!(d.len(), Dataset::load(data_dir).unwrap().len()),
            Err(e) => {
                let msg = e.to_string();
                prop_assert!(msg.contains(&name), "error for damaged {} does not name it: {}", name, msg);
            }
        }
        let _ = std::fs::remove_dir_all(&dir);
    }

    #[test]
    fn forged_model_weights_reach_the_loader_and_are_rejected_by_name(pos in any::<u64>(), bit in 0u8..8, how in 0u8..8, fill in any::<u64>(), case in any::<u64>()) {
        let (data_dir, model_dir) = fixtures();
        let weights = files(model_dir).into_iter().find(|f| !f.ends_with(".json")).unwrap();
        let damaged = damage(std::fs::read(model_dir.join(&weights)).unwrap(), pos, bit, how, fill);
        let dir = mutated(model_dir, &weights, case, |_| damaged.clone());
        let json = std::fs::read(dir.join("detector.json")).unwrap();
        let json = rerecord(&json, &damaged, |v, len, sum| {
            v["network"]["weights_bytes"] = len.into();
            v["network"]["weights_fnv1a64"] = sum.into();
        });
        std::fs::write(dir.join("detector.json"), json).unwrap();
        match Detector::load(&dir) {
            // A forged file that decodes is a model: it predicts finite positions or says why not.
            Ok(det) => {
                let data = Dataset::load(data_dir).unwrap();
                let twin = insideout::paper::association::dataset_twin(&data).unwrap();
                let labels = data.associate(&twin).unwrap();
                match det.predict_dataset(Classed::new(&data, &labels).unwrap()) {
                    Ok(p) => prop_assert!(p.iter().flatten().all(|x| x[0].is_finite() && x[1].is_finite())),
                    Err(e) => prop_assert!(!e.to_string().is_empty()),
                }
            }
            Err(e) => {
                let msg = e.to_string();
                prop_assert!(msg.contains(&weights), "error for damaged {} does not name it: {}", weights, msg);
            }
        }
        let _ = std::fs::remove_dir_all(&dir);
    }
}

#[test]
fn corpus_of_malformed_files_gives_errors() {
    let corpus = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/corpus");
    let mut checked = 0;
    for e in std::fs::read_dir(corpus.join("config")).unwrap() {
        let p = e.unwrap().path();
        let err =
            EnvConfig::from_file(&p).expect_err(&format!("{} should be rejected", p.display()));
        assert!(!err.to_string().is_empty());
        checked += 1;
    }
    let (data_dir, model_dir) = fixtures();
    for e in std::fs::read_dir(corpus.join("meta")).unwrap() {
        let p = e.unwrap().path();
        let text = std::fs::read(&p).unwrap();
        let dir = mutated(data_dir, "meta.json", checked as u64, |_| text.clone());
        assert!(
            Dataset::load(&dir).is_err(),
            "{} accepted as meta.json",
            p.display()
        );
        let dir2 = mutated(model_dir, "detector.json", checked as u64, |_| text.clone());
        assert!(
            Detector::load(&dir2).is_err(),
            "{} accepted as detector.json",
            p.display()
        );
        let _ = std::fs::remove_dir_all(&dir);
        let _ = std::fs::remove_dir_all(&dir2);
        checked += 1;
    }
    assert!(checked >= 8, "corpus too small: {checked}");
}
