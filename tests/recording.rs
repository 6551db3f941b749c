//! Record and replay: a recorded episode replayed through the robot's side of the loop gives
//! the live run's estimates and decisions to the last bit; a multizone ring's zone frames and
//! readings posed from the joint states replay exactly on the kinematic arm; bad files and
//! configs are errors that name the file and the field.

use std::path::PathBuf;

use insideout::env::{ArmMode, Scene, SensorKind};
use insideout::recording::{self, PoseSource, RecordingConfig};
use insideout::safety::EyesKind;

fn dir(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("insideout-rec-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    d
}

#[test]
fn a_recorded_episode_replays_bit_for_bit() {
    let mut cfg = RecordingConfig::default();
    cfg.safety.paper.env.episode.max_steps = 300;
    let out = dir("paper");
    let rec = recording::record(&cfg, &out, 1, 9000, &mut |_, _| {}).unwrap();
    let live = &rec[0].summary;
    assert_eq!(live.frames, 301);
    // The person comes close enough for the controller to slow and stop the arm: a replay
    // that only reproduced full speed would not show that it decides as the live run did.
    assert!(live.reduced > 0 && live.stopped > 0, "{live:?}");
    let log = recording::read(&rec[0].path, None, false).unwrap();
    assert_eq!(log.poses, PoseSource::Recorded);
    let replayed = recording::replay(&log, &rec[0].path).unwrap();
    assert_eq!(replayed.live.frames, 301);
    assert_eq!(replayed.live.identical, 301, "{:?}", replayed.live);
    assert_eq!(
        &replayed.summary, live,
        "the replay's report is the live run's"
    );
    // replay.json is the episode's config: a log without our metadata replays with it.
    let json = RecordingConfig::from_file(&out.join("replay.json")).unwrap();
    assert_eq!(json, log.config);

    // The dynamic arm's readings posed from its joint states by the robot's model (what a
    // ROS 2 bag without the poses gives) lie within a millimetre of the simulator's, but not
    // on them: the multibody's link poses are its own integration, not the model's forward
    // kinematics, so such a replay is close, not bit-exact (the kinematic arm's is exact).
    let kin = recording::read(&rec[0].path, None, true).unwrap();
    assert_eq!(kin.poses, PoseSource::Kinematics);
    let mut worst = 0.0f32;
    for (a, b) in log.frames.iter().zip(&kin.frames) {
        for (r, s) in a.observation.readings.iter().zip(&b.observation.readings) {
            for k in 0..3 {
                worst = worst.max((r.origin[k] - s.origin[k]).abs());
            }
        }
    }
    eprintln!("dynamic arm: readings posed from the joint states lie {worst:e} m off");
    assert!(worst < 1e-3, "posed from the joint states {worst} m off");
    let _ = std::fs::remove_dir_all(&out);
}

#[test]
fn zone_frames_and_kinematic_poses_replay_exactly() {
    let mut cfg = RecordingConfig::default();
    let env = &mut cfg.safety.paper.env;
    Scene::Workbench.apply(env).unwrap();
    env.robot.mode = ArmMode::Kinematic;
    env.episode.max_steps = 200;
    env.sensors.multizone.zones = 4;
    env.sensors.multizone.frame_period = 0.03;
    env.sensors.rings[2].kind = Some(SensorKind::Multizone);
    cfg.eyes = EyesKind::Pf;
    let out = dir("zones");
    let rec = recording::record(&cfg, &out, 1, 9100, &mut |_, _| {}).unwrap();
    let live = &rec[0].summary;
    for kinematics in [false, true] {
        let log = recording::read(&rec[0].path, None, kinematics).unwrap();
        let n = log.frames[0].observation.readings.len();
        assert_eq!(n, 2 * 16 + 16 * 16, "two single-zone rings and a 4×4 ring");
        let replayed = recording::replay(&log, &rec[0].path).unwrap();
        assert_eq!(
            (replayed.live.identical, replayed.live.frames),
            (201, 201),
            "kinematics {kinematics}"
        );
        assert_eq!(replayed.summary.digest, live.digest);
    }
    let _ = std::fs::remove_dir_all(&out);
}

#[test]
fn bad_logs_and_configs_are_named_errors() {
    let mut cfg = RecordingConfig::default();
    cfg.safety.paper.env.episode.max_steps = 20;
    let out = dir("bad");
    let rec = recording::record(&cfg, &out, 1, 9000, &mut |_, _| {}).unwrap();
    let path = &rec[0].path;
    // A file cut short.
    let bytes = std::fs::read(path).unwrap();
    let cut = out.join("cut.mcap");
    std::fs::write(&cut, &bytes[..bytes.len() / 2]).unwrap();
    let e = recording::read(&cut, None, false).unwrap_err().to_string();
    assert!(e.contains("cut.mcap"), "{e}");
    // A config of another robot: two rings where the file has three.
    let mut other = cfg.clone();
    other.safety.paper.env.sensors.rings.pop();
    let e = recording::read(path, Some(other), false)
        .unwrap_err()
        .to_string();
    assert!(e.contains("tof_r2_s00"), "{e}");
    // A joint the log does not name.
    let mut other = cfg.clone();
    other.topics.joint_names[0] = "base_joint".into();
    let e = recording::read(path, Some(other), false)
        .unwrap_err()
        .to_string();
    assert!(e.contains("base_joint"), "{e}");
    // Topics where nothing was recorded.
    let mut other = cfg.clone();
    other.topics.sensors = "/ranges".into();
    other.topics.sensor_poses = "/poses".into();
    let e = recording::read(path, Some(other), false)
        .unwrap_err()
        .to_string();
    assert!(e.contains("/ranges/"), "{e}");
    // Not a file at all.
    assert!(recording::read(&out.join("none.mcap"), None, false).is_err());
    // The oracle cannot be recorded: a robot's log has no truth to see by.
    let mut oracle = cfg.clone();
    oracle.eyes = EyesKind::Oracle;
    let e = recording::record(&oracle, &out, 1, 0, &mut |_, _| {})
        .unwrap_err()
        .to_string();
    assert!(e.contains("`eyes`"), "{e}");
    let _ = std::fs::remove_dir_all(&out);
}
