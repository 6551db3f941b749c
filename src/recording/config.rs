//! [`RecordingConfig`]: what a recording was made with and a replay needs — the eyes, the
//! detector, the trackers' seed, the topic names, and the safety experiment's config (the
//! robot, its sensors, the SSM terms). `insideout record` stores it in every file (the
//! `insideout` metadata record) and beside the files as `replay.json`; a replay of a log we
//! did not write takes it from `--config`.

use std::path::{Path, PathBuf};

use insideout_learn::Detector;
use serde::{Deserialize, Serialize};

use crate::config_file::read_onto_default;
use crate::error::{Error, Result};
use crate::safety::{EyesKind, SafetyConfig};

/// The default joint names of the joint states (Universal Robots' ROS 2 driver's).
pub const JOINT_NAMES: [&str; 6] = [
    "shoulder_pan_joint",
    "shoulder_lift_joint",
    "elbow_joint",
    "wrist_1_joint",
    "wrist_2_joint",
    "wrist_3_joint",
];

/// The topics a recording writes and a replay reads.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct Topics {
    /// `sensor_msgs/msg/JointState`. Default `/joint_states`.
    pub joint_states: String,
    /// The sensors' topics' prefix: sensor `tof_r0_s00` publishes on `{sensors}/r0_s00`
    /// (`sensor_msgs/msg/Range`, or `insideout_msgs/msg/ZoneFrame` for a multizone one).
    /// A replay matches a message to its sensor by the header's `frame_id`. Default `/tof`.
    pub sensors: String,
    /// `insideout_msgs/msg/SensorPoses`: the readings' poses from the robot's kinematics.
    /// A log without it gets them from the joint states. Default `/insideout/sensor_poses`.
    pub sensor_poses: String,
    /// The truth (JSON; a simulated log's only). Default `/truth`.
    pub truth: String,
    /// The live run's decisions (JSON), which a replay compares its own with. Default
    /// `/insideout/decision`.
    pub decision: String,
    /// The track (`geometry_msgs/msg/PoseWithCovarianceStamped`). Default `/insideout/track`.
    pub track: String,
    /// The joint state's names of joints 1..=6, in order (a replay reorders a message by
    /// them). Default Universal Robots' driver's (`shoulder_pan_joint`, ...).
    pub joint_names: Vec<String>,
}

impl Default for Topics {
    fn default() -> Self {
        Topics {
            joint_states: "/joint_states".into(),
            sensors: "/tof".into(),
            sensor_poses: "/insideout/sensor_poses".into(),
            truth: "/truth".into(),
            decision: "/insideout/decision".into(),
            track: "/insideout/track".into(),
            joint_names: JOINT_NAMES.iter().map(|s| s.to_string()).collect(),
        }
    }
}

impl Topics {
    /// The topic of the sensor whose frame is `frame_id`.
    pub fn sensor_topic(&self, frame_id: &str) -> String {
        let short = frame_id.strip_prefix("tof_").unwrap_or(frame_id);
        format!("{}/{short}", self.sensors.trim_end_matches('/'))
    }

    fn validate(&self) -> Result<()> {
        let all = [
            ("topics.joint_states", &self.joint_states),
            ("topics.sensors", &self.sensors),
            ("topics.sensor_poses", &self.sensor_poses),
            ("topics.truth", &self.truth),
            ("topics.decision", &self.decision),
            ("topics.track", &self.track),
        ];
        for (i, (field, t)) in all.iter().enumerate() {
            if !t.starts_with('/') || t.len() < 2 || t.chars().any(char::is_whitespace) {
                return Err(Error::invalid(
                    *field,
                    format!("must be a ROS topic name like /joint_states, got {t:?}"),
                ));
            }
            if let Some((other, _)) = all[..i].iter().find(|(_, o)| o == t) {
                return Err(Error::invalid(*field, format!("{t} is also {other}")));
            }
        }
        if self.joint_names.len() != JOINT_NAMES.len() {
            return Err(Error::invalid(
                "topics.joint_names",
                format!("name the arm's 6 joints, got {}", self.joint_names.len()),
            ));
        }
        for (i, n) in self.joint_names.iter().enumerate() {
            if n.is_empty() || self.joint_names[..i].contains(n) {
                return Err(Error::invalid(
                    "topics.joint_names",
                    format!("joint {} is empty or named twice ({n:?})", i + 1),
                ));
            }
        }
        Ok(())
    }
}

/// Everything a recording was made with and its replay runs with.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct RecordingConfig {
    /// The eyes that drove the controller (and that the replay runs). Default `ray_pf`. Not
    /// the oracle: it reads the simulator's truth, which a robot's log does not have.
    pub eyes: EyesKind,
    /// The detector the eyes are handed: `circle-fit` or `pushed-out` (geometric, built from
    /// `safety.paper.fit`), or the directory of a trained one (`insideout train`). Default
    /// `circle-fit`. The ray filter reads the rays, not the detection.
    pub detector: String,
    /// The detector-alone eyes' spread per axis (m): its validation RMSE. Default 0.15.
    pub detector_rmse: f32,
    /// The episode's reset seed (a recording's own; a replay does not simulate).
    pub reset_seed: u64,
    /// The trackers' seed.
    pub tracker_seed: u64,
    /// The topic names.
    pub topics: Topics,
    /// The robot, its sensors and timing, the trackers' and the controller's settings: as
    /// `insideout safety`'s config file.
    pub safety: SafetyConfig,
}

impl Default for RecordingConfig {
    fn default() -> Self {
        RecordingConfig {
            eyes: EyesKind::RayPf,
            detector: "circle-fit".into(),
            detector_rmse: 0.15,
            reset_seed: 0,
            tracker_seed: 3,
            topics: Topics::default(),
            safety: SafetyConfig::default(),
        }
    }
}

impl RecordingConfig {
    /// Reads a `.toml` or `.json` file over the defaults and validates it.
    pub fn from_file(path: &Path) -> Result<RecordingConfig> {
        let cfg: RecordingConfig = read_onto_default(path)?;
        cfg.validate()?;
        Ok(cfg)
    }

    /// Checks every field; errors name the dotted field.
    pub fn validate(&self) -> Result<()> {
        if self.eyes == EyesKind::Oracle {
            return Err(Error::invalid(
                "eyes",
                "the oracle reads the simulator's truth, which a log of a robot does not hold: \
                 record and replay sensing eyes (ray_pf, pf, kf, detector, blind) or nobody",
            ));
        }
        if !(self.detector_rmse.is_finite() && self.detector_rmse > 0.0) {
            return Err(Error::invalid(
                "detector_rmse",
                format!("must be a finite spread > 0 m, got {}", self.detector_rmse),
            ));
        }
        if self.detector.is_empty() {
            return Err(Error::invalid(
                "detector",
                "name circle-fit, pushed-out or a trained detector's directory",
            ));
        }
        if self.safety.paper.oracle_labels {
            return Err(Error::invalid(
                "safety.paper.oracle_labels",
                "a recording's eyes class the readings with the robot's own twin: the truth \
                 labels are not in a robot's log",
            ));
        }
        self.topics.validate()?;
        self.safety.validate()
    }

    /// The detector [`RecordingConfig::detector`] names.
    pub fn build_detector(&self) -> Result<Detector> {
        let fit = self.safety.paper.fit;
        match self.detector.as_str() {
            "circle-fit" => Ok(Detector::CircleFit(fit)),
            "pushed-out" => Ok(Detector::PushedOut(fit)),
            dir => Ok(Detector::load(PathBuf::from(dir))?),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bad_fields_are_named() {
        let mut c = RecordingConfig::default();
        c.validate().unwrap();
        c.topics.truth = c.topics.decision.clone();
        let e = c.validate().unwrap_err().to_string();
        assert!(
            e.contains("topics.decision") && e.contains("topics.truth"),
            "{e}"
        );
        let mut c = RecordingConfig::default();
        c.topics.joint_states = "joint_states".into();
        assert!(
            c.validate()
                .unwrap_err()
                .to_string()
                .contains("topics.joint_states")
        );
        let mut c = RecordingConfig::default();
        c.topics.joint_names.pop();
        assert!(
            c.validate()
                .unwrap_err()
                .to_string()
                .contains("joint_names")
        );
        let c = RecordingConfig {
            eyes: EyesKind::Oracle,
            ..RecordingConfig::default()
        };
        assert!(c.validate().unwrap_err().to_string().contains("`eyes`"));
        let c = RecordingConfig {
            detector_rmse: f32::NAN,
            ..RecordingConfig::default()
        };
        assert!(
            c.validate()
                .unwrap_err()
                .to_string()
                .contains("detector_rmse")
        );
    }

    #[test]
    fn the_config_survives_json_exactly() {
        let c = RecordingConfig::default();
        let back: RecordingConfig =
            serde_json::from_str(&serde_json::to_string(&c).unwrap()).unwrap();
        assert_eq!(back, c);
        assert_eq!(c.topics.sensor_topic("tof_r2_s15"), "/tof/r2_s15");
    }
}
