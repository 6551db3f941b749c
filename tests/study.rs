//! The layout study on a tiny grid — two single-zone layouts, 4 and 16 sensors per ring, six
//! 10 s episodes each: the JSON has every documented key per layout, the denser layout sees the
//! person in more frames, and the figure is written. And the study's config: the built-in grid
//! round-trips through a file, a multizone layout's step follows its frame period, and a bad
//! value names its field before anything runs.

use insideout::env::SensorKind;
use insideout::study::{self, LayoutConfig, StudyConfig};

/// The documented keys of one layout in `insideout study --json`.
const KEYS: [&str; 15] = [
    "name",
    "kind",
    "zones",
    "sensors",
    "rays_per_frame",
    "coverage",
    "assoc_person_precision",
    "assoc_person_recall",
    "detector_rmse",
    "best_tracker",
    "tracker_rmse",
    "tracker_rmse_gap1s",
    "tracker_rmse_all",
    "cover95",
    "frames_per_s",
];

fn write(name: &str, text: &str) -> std::path::PathBuf {
    let dir = std::env::temp_dir().join(format!("insideout-study-cfg-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let p = dir.join(name);
    std::fs::write(&p, text).unwrap();
    p
}

#[test]
fn tiny_grid_reports_every_key_and_more_sensors_see_the_person_more_often() {
    let mut cfg = StudyConfig {
        episode_seconds: 10.0,
        layouts: vec![
            LayoutConfig::on_paper_rings("sparse", SensorKind::SingleZone, 4),
            LayoutConfig::on_paper_rings("dense", SensorKind::SingleZone, 16),
        ],
        ..StudyConfig::default()
    };
    cfg.paper.episodes = 6;
    cfg.paper.train.epochs = 5;
    let dir = std::env::temp_dir().join(format!("insideout-study-{}", std::process::id()));
    let mut stages = Vec::new();
    let r = study::run(&cfg, 5, Some(&dir), &mut |s, _, _| {
        if stages.last().map(String::as_str) != Some(s) {
            stages.push(s.to_string());
        }
    })
    .unwrap();
    assert_eq!(stages[0], "sparse: simulate");
    assert_eq!(stages.last().unwrap(), "dense: track");
    let j = r.to_json();
    println!("{j}");
    assert!(j["seconds"].as_f64().unwrap() > 0.0);
    let rows = j["layouts"].as_array().unwrap();
    assert_eq!(rows.len(), 2);
    for row in rows {
        let obj = row.as_object().unwrap();
        let mut keys: Vec<&str> = obj.keys().map(String::as_str).collect();
        keys.sort_unstable();
        let mut want = KEYS.to_vec();
        want.sort_unstable();
        assert_eq!(keys, want);
        assert_eq!(row["kind"], "single_zone");
        assert_eq!(row["zones"], 1);
        for k in ["detector_rmse", "tracker_rmse", "tracker_rmse_all"] {
            let v = row[k]
                .as_f64()
                .unwrap_or_else(|| panic!("{k} is {}", row[k]));
            assert!(v > 0.0 && v < 2.0, "{k} = {v}");
        }
        assert!(row["frames_per_s"].as_f64().unwrap() > 0.0);
        let best = row["best_tracker"].as_str().unwrap();
        assert!(["pf", "kf", "ray_pf"].contains(&best), "{best}");
    }
    let (sparse, dense) = (&r.layouts[0], &r.layouts[1]);
    assert_eq!((sparse.sensors, dense.sensors), (12, 48));
    assert_eq!((sparse.rays_per_frame, dense.rays_per_frame), (108, 432));
    assert!(
        dense.coverage > sparse.coverage,
        "coverage {} (48 sensors) vs {} (12)",
        dense.coverage,
        sparse.coverage
    );
    for ext in ["png", "svg"] {
        let p = dir.join(format!("study.{ext}"));
        assert!(std::fs::metadata(&p).unwrap().len() > 1000, "{p:?}");
        assert!(r.figures.contains(&p));
    }
}

#[test]
fn the_default_grid_round_trips_and_a_multizone_step_follows_its_frame() {
    let def = StudyConfig::default();
    def.validate().unwrap();
    assert_eq!(def.layouts.len(), 5);
    assert!(!def.paper.paper_network);
    let p = write("full.toml", &toml::to_string(&def).unwrap());
    assert_eq!(StudyConfig::from_file(&p).unwrap(), def);
    // A partial file: one shared field changed, the grid replaced.
    let p = write(
        "partial.toml",
        "episode_seconds = 20.0\n[paper]\nepisodes = 9\n[[layouts]]\nname = \"mz\"\n\
         [layouts.sensors]\nkind = \"multizone\"\nsensors_per_ring = 2\n",
    );
    let cfg = StudyConfig::from_file(&p).unwrap();
    assert_eq!(cfg.paper.episodes, 9);
    assert!(!cfg.paper.paper_network);
    assert_eq!(cfg.layouts.len(), 1);
    let mz = &cfg.layouts[0];
    assert_eq!((mz.kind_name(), mz.zones()), ("multizone", 64));
    let pc = cfg.paper_for(mz).unwrap();
    // 1/15 s rounded up to whole 2 ms physics steps; 20 s of them.
    assert!((pc.env.physics.sensor_period - 0.068).abs() < 1e-6);
    assert_eq!(pc.env.episode.max_steps, 294);
    pc.validate().unwrap();
    let sz = cfg.paper_for(&def.layouts[0]).unwrap();
    assert!((sz.env.physics.sensor_period - 0.030).abs() < 1e-6);
    assert_eq!(sz.env.episode.max_steps, 667);
}

#[test]
fn a_bad_config_names_the_field_before_anything_runs() {
    let mz = "[[layouts]]\nname = \"a\"\n";
    for (text, field) in [
        (
            format!(
                "{mz}[layouts.sensors]\nkind = \"multizone\"\n[layouts.sensors.multizone]\nzones = 5\n"
            ),
            "layouts[0].sensors.multizone.zones",
        ),
        (
            format!("{mz}sensor_period = 0.03\n[layouts.sensors]\nkind = \"multizone\"\n"),
            "layouts[0].sensor_period",
        ),
        (
            format!("{mz}[layouts.sensors]\nsensors_per_ring = 0\n"),
            "layouts[0].sensors.sensors_per_ring",
        ),
        (format!("{mz}{mz}"), "layouts[1].name"),
        ("episode_seconds = -1.0\n".into(), "episode_seconds"),
        ("layouts = []\n".into(), "layouts"),
        ("episode_secondz = 3.0\n".into(), "episode_secondz"),
        (format!("{mz}sensorz = 3\n"), "sensorz"),
        ("[paper]\nepisodes = 2\n".into(), "episodes"),
        (
            "exclude_from_best = [\"ray_pff\"]\n".into(),
            "exclude_from_best[0]",
        ),
        (
            "[paper.env.sensors]\nsensors_per_ring = 4\n".into(),
            "paper.env.sensors",
        ),
    ] {
        let p = write("bad.toml", &text);
        let e = StudyConfig::from_file(&p).unwrap_err().to_string();
        assert!(e.contains(field), "{text:?} gave {e}");
    }
}
