//! Robots from URDF through the whole env: the rapier arm follows the model, the rings sit on
//! its links, the twin reads the same model, and a URDF of the UR10 moves and measures as the
//! built-in arm does.

use insideout_env::low_level;
use insideout_env::prelude::*;
use insideout_env::{ArmMode, NUM_JOINTS, RobotModel};

fn ur5e(mode: ArmMode) -> EnvConfig {
    let mut cfg = EnvConfig::default();
    cfg.robot.model = "ur5e".into();
    cfg.robot.mode = mode;
    cfg
}

#[test]
fn the_rapier_ur5e_follows_its_model_and_its_rings_sit_on_its_links() {
    let q = [0.4, -1.2, 0.9, -0.7, 1.1, 2.0];
    for mode in [ArmMode::Kinematic, ArmMode::Dynamic] {
        let mut env = Env::new(ur5e(mode)).unwrap();
        env.reset(Some(5));
        env.set_state(q, 1.5, 1.5).unwrap();
        let model = env.robot_model().clone();
        assert_eq!(model.name(), "ur5e");
        let fk = model.forward_kinematics(&q);
        let poses = low_level::world(&env).link_poses();
        for i in 0..NUM_JOINTS {
            let d = (poses[i + 1].translation - fk[i].translation).length();
            assert!(d < 1e-3, "{mode:?}: link {} off by {d} m", i + 1);
            let rot = poses[i + 1].rotation.angle_between(fk[i].rotation);
            assert!(rot < 5e-3, "{mode:?}: link {} rotated by {rot} rad", i + 1);
        }
        // Every sensor stands `standoff` off its link's main capsule, level with its middle.
        let standoff = env.config().sensors.standoff;
        for s in low_level::sensors(&env) {
            let c = model.main_capsule(s.link);
            let axis = (c.b - c.a).normalize();
            let rel = s.origin - c.a;
            let off = (rel - axis * rel.dot(axis)).length();
            assert!(
                (off - c.radius - standoff).abs() < 1e-5,
                "link {}: {off} m",
                s.link
            );
            let along = rel.dot(axis) / (c.b - c.a).length();
            assert!((along - 0.5).abs() < 1e-5, "link {}: at {along}", s.link);
        }
    }
}

#[test]
fn a_urdf_of_the_ur10_moves_and_measures_as_the_built_in_arm() {
    // The same joint trajectory and walk (the seeds draw the same), the same capsules in the
    // world: the separation agrees to float rounding at every frame. The rings' azimuths are
    // set in the link frames, which URDF places otherwise, so the readings differ.
    let mut built_in = EnvConfig::default();
    built_in.robot.mode = ArmMode::Kinematic;
    let mut urdf = built_in.clone();
    urdf.robot.urdf = Some(concat!(env!("CARGO_MANIFEST_DIR"), "/robots/ur10.urdf").into());
    let (mut a, mut b) = (Env::new(built_in).unwrap(), Env::new(urdf).unwrap());
    assert_eq!(b.robot_model().name(), "ur10");
    a.reset(Some(11));
    b.reset(Some(11));
    let mut worst = 0.0f32;
    let mut robot_returns = 0;
    for _ in 0..600 {
        let (sa, sb) = (
            a.step(&Action::Auto).unwrap(),
            b.step(&Action::Auto).unwrap(),
        );
        assert_eq!(sa.observation.joint_angles, sb.observation.joint_angles);
        worst = worst.max((sa.info.min_separation - sb.info.min_separation).abs());
        robot_returns += sb
            .info
            .labels
            .iter()
            .filter(|l| **l == Label::Robot)
            .count();
    }
    assert!(worst < 1e-5, "separations differ by {worst} m");
    // The URDF arm's own links are in its rays' way as the built-in's are.
    assert!(robot_returns > 100, "{robot_returns} returns off the arm");
}

#[test]
fn the_twin_of_a_ur5e_tells_its_own_arm_from_the_person() {
    // The twin reads the UR5e from the same config: the returns off its own links are the arm,
    // the person's are foreground.
    let cfg = ur5e(ArmMode::Kinematic);
    let twin = Twin::of_env(&cfg, &TwinConfig::default()).unwrap();
    let mut env = Env::new(cfg).unwrap();
    env.reset(Some(3));
    let mut assoc = Association::default();
    let (mut arm, mut arm_kept, mut person, mut person_kept, mut called, mut called_right) =
        (0, 0, 0, 0, 0, 0);
    for _ in 0..2000 {
        let s = env.step(&Action::Auto).unwrap();
        twin.associate(&s.observation, &mut assoc).unwrap();
        for (truth, got) in s.info.labels.iter().zip(&assoc.labels) {
            arm += usize::from(*truth == Label::Robot);
            arm_kept += usize::from(*truth == Label::Robot && *got == Label::Robot);
            person += usize::from(*truth == Label::Human);
            person_kept += usize::from(*truth == Label::Human && *got == Label::Human);
            called += usize::from(*got == Label::Human);
            called_right += usize::from(*got == Label::Human && *truth == Label::Human);
        }
    }
    let arm_recall = arm_kept as f64 / arm as f64;
    let recall = person_kept as f64 / person as f64;
    let precision = called_right as f64 / called as f64;
    eprintln!(
        "arm {arm_kept}/{arm} = {arm_recall:.4}; person recall {recall:.4} of {person}, \
         precision {precision:.4} of {called}"
    );
    assert!(arm > 500 && person > 1000, "arm {arm}, person {person}");
    // Measured on this seed: the arm 7075 of 7075, the person's recall 0.9699, precision 0.9974.
    assert!(
        arm_recall > 0.99,
        "own-arm returns kept as the arm: {arm_recall}"
    );
    assert!(
        recall > 0.96 && precision > 0.99,
        "recall {recall}, precision {precision}"
    );
}

#[test]
fn a_robot_the_env_cannot_build_is_a_config_error_naming_it() {
    let mut cfg = EnvConfig::default();
    cfg.robot.model = "panda".into();
    let e = Env::new(cfg).err().unwrap().to_string();
    assert!(e.contains("robot.model") && e.contains("ur5e"), "{e}");
    let mut cfg = EnvConfig::default();
    cfg.robot.urdf = Some("no/such/arm.urdf".into());
    let e = Env::new(cfg).err().unwrap().to_string();
    assert!(e.contains("no/such/arm.urdf"), "{e}");
    let mut cfg = EnvConfig::default();
    cfg.robot.model = "ur5e".into();
    cfg.robot.urdf = Some("mine.urdf".into());
    let e = Env::new(cfg).err().unwrap().to_string();
    assert!(e.contains("robot.urdf") && e.contains("not both"), "{e}");
    // The model reads from a config's TOML as a user writes it.
    let cfg: EnvConfig = toml::from_str("[robot]\nmodel = \"ur5e\"\n").unwrap();
    assert_eq!(RobotModel::from_config(&cfg.robot).unwrap().name(), "ur5e");
}
