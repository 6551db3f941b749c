//! Record and replay: a recorded episode replayed through the robot's side of the loop gives
//! the live run's estimates and decisions to the last bit; a multizone ring's zone frames and
//! readings posed from the joint states replay exactly on the kinematic arm; bad files and
//! configs are errors that name the file and the field.

use std::path::PathBuf;

use insideout::env::{ArmMode, Scene, SensorKind, Status};
use insideout::recording::{self, PoseSource, RecordingConfig};
use insideout::safety::EyesKind;

fn dir(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("insideout-rec-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    d
}

/// A one-frame ROS 2 bag stamped in wall-clock time: a joint state with `velocity` and one
/// ranger's reading.
fn write_bag(path: &std::path::Path, velocity: Vec<f64>) {
    use insideout::recording::messages::{self, JointState, Range};
    use std::collections::BTreeMap;
    let file = std::io::BufWriter::new(std::fs::File::create(path).unwrap());
    let mut w = mcap::Writer::new(file).unwrap();
    let mut channel = |name: &str, topic: &str| {
        let schema = messages::schema(name).unwrap();
        let id = w.add_schema(name, "ros2msg", schema.as_bytes()).unwrap();
        w.add_channel(id, topic, "cdr", &BTreeMap::new()).unwrap()
    };
    let (js, range) = (
        channel(messages::JOINT_STATE, "/joint_states"),
        channel(messages::RANGE, "/tof/r0_s00"),
    );
    // A real bag's wall-clock stamp (2025-12-17): far past an f32 second's resolution.
    let stamp = 1_766_000_000_030_000_000;
    let joint = JointState {
        stamp,
        name: insideout::recording::JOINT_NAMES.map(String::from).to_vec(),
        position: vec![0.0, -1.57, 1.2, -1.2, -1.57, 0.0],
        velocity,
    };
    let reading = Range {
        stamp,
        frame_id: "tof_r0_s00".into(),
        field_of_view: 0.436,
        min_range: 0.0,
        max_range: 2.0,
        range: 1.25,
    };
    for (ch, data) in [(js, joint.encode()), (range, reading.encode())] {
        let header = mcap::records::MessageHeader {
            channel_id: ch,
            sequence: 0,
            log_time: stamp,
            publish_time: stamp,
        };
        w.write_to_known_channel(&header, &data).unwrap();
    }
    w.finish().unwrap();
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
    assert_eq!(kin.frames.len(), log.frames.len());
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
    // The config's joint names order a message's joints.
    let mut other = cfg.clone();
    other.topics.joint_names.swap(0, 1);
    let swapped = recording::read(path, Some(other), false).unwrap();
    let own = recording::read(path, None, false).unwrap();
    let (a, b) = (&own.frames[5].observation, &swapped.frames[5].observation);
    assert_eq!(
        (a.joint_angles[0], a.joint_angles[1]),
        (b.joint_angles[1], b.joint_angles[0])
    );
    // Topics where nothing was recorded.
    let mut other = cfg.clone();
    other.topics.sensors = "/ranges".into();
    other.topics.sensor_poses = "/poses".into();
    let e = recording::read(path, Some(other), false)
        .unwrap_err()
        .to_string();
    assert!(e.contains("/ranges/"), "{e}");
    // A joint state without velocities: refused, not read as an arm at rest.
    let bag = out.join("no_velocities.mcap");
    write_bag(&bag, Vec::new());
    let e = recording::read(&bag, Some(cfg.clone()), false)
        .unwrap_err()
        .to_string();
    assert!(e.contains("no velocity for shoulder_pan_joint"), "{e}");
    // The same bag with them reads, posed from the joint states.
    write_bag(&bag, vec![0.0; 6]);
    let log = recording::read(&bag, Some(cfg.clone()), false).unwrap();
    assert_eq!(log.poses, PoseSource::Kinematics);
    assert_eq!(log.frames.len(), 1);
    let o = &log.frames[0].observation;
    assert_eq!(
        (o.time, o.joints_time),
        (0.0, 0.0),
        "stamps count from the log's first"
    );
    let r = &o.readings;
    assert_eq!((r[0].status, r[0].distance), (Status::Valid, 1.25));
    assert!(
        r[1..].iter().all(|r| r.status == Status::Dropout),
        "a silent sensor is a dropout"
    );
    // A URDF robot's recording carries its description; a replay refuses a changed file.
    let urdf = out.join("arm.urdf");
    let shipped = concat!(env!("CARGO_MANIFEST_DIR"), "/env/robots/ur10.urdf");
    std::fs::copy(shipped, &urdf).unwrap();
    let mut own = cfg.clone();
    own.safety.paper.env.robot.urdf = Some(urdf.clone());
    let rec = recording::record(&own, &out.join("urdf"), 1, 9000, &mut |_, _| {}).unwrap();
    recording::read(&rec[0].path, None, false).unwrap();
    let mut text = std::fs::read_to_string(&urdf).unwrap();
    text.push_str("<!-- edited -->\n");
    std::fs::write(&urdf, text).unwrap();
    let e = recording::read(&rec[0].path, None, false)
        .unwrap_err()
        .to_string();
    assert!(e.contains("not the robot this was recorded with"), "{e}");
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
