//! [`read`]: an MCAP file back into the robot's [`Observation`]s, frame by frame, with the
//! truth and the live run's decisions where the file has them.
//!
//! A frame is the sensor messages (`Range`, `ZoneFrame`, `SensorPoses`) stamped within half a
//! sensor period of its first: a sensor with no message in a frame is a dropout. Stamps count
//! from the log's first, and frames before the first joint state are skipped. Its joint state is the
//! latest `JointState` stamped at or before it. A `Range` carries no sigma, so a reading gets
//! its sensor's noise model at the reported range (as the env's sensors report it); its
//! status follows REP 117 (`+inf` or beyond `max_range` no target, `-inf` or below
//! `min_range` a return at `min_range`, `NaN` invalid). The readings' poses are the `SensorPoses` message's when the frame
//! has one (exact), else the robot's kinematics at the joint state (the robot model and the
//! sensor mounts of the config): what a ROS 2 bag of a real cell gives.

use std::collections::{BTreeMap, HashMap};
use std::path::Path;

use insideout_env::low_level::Sensor;
use insideout_env::{Body, NUM_JOINTS, Observation, Reading, RobotModel, SensorKind, Status};
use mcap::MessageStream;
use serde::Deserialize;

use super::config::RecordingConfig;
use super::messages::{self, JointState, Range, SensorPoses, Stamp, ZoneFrame, seconds_of};
use super::sensors::sensor_frames;
use super::writer::{METADATA_NAME, ROBOT_DESCRIPTION};
use crate::error::{Error, Result};
use crate::safety::{FrameTruth, Mode};

/// The largest file read (bytes): a recording is read whole.
pub const MAX_FILE_BYTES: u64 = 4 << 30;

/// One decision of the live run, as recorded.
#[derive(Clone, Debug, PartialEq, Deserialize)]
pub struct LiveDecision {
    /// `person`, `unknown`, `nobody` or `fault`.
    pub sight: String,
    /// The estimate's mean (x, y, vx, vy), with a person sighted.
    pub mean: Option<[f32; 4]>,
    /// Its covariance.
    pub cov: Option<[[f32; 4]; 4]>,
    /// The speed override.
    pub scale: f32,
    /// Full, reduced or stopped.
    pub mode: Mode,
    /// Why.
    pub reason: String,
    /// The separation the eyes implied (m).
    pub separation: Option<f32>,
    /// `S_p` the eyes implied (m).
    pub protective_distance: Option<f32>,
}

#[derive(Deserialize)]
struct TruthMessage {
    time: f32,
    human: [f32; 4],
    min_separation: f32,
    commanded: [f32; NUM_JOINTS],
    #[serde(default)]
    people: Vec<PersonMessage>,
}

#[derive(Deserialize)]
struct PersonMessage {
    id: u16,
    x: f32,
    y: f32,
    vx: f32,
    vy: f32,
    radius: f32,
    height: f32,
}

/// One frame of a log.
#[derive(Clone, Debug)]
pub struct LogFrame {
    /// What the robot sensed.
    pub observation: Observation,
    /// The scorer's truth, in a simulated log.
    pub truth: Option<FrameTruth>,
    /// The live run's decision, in a recording of ours.
    pub live: Option<LiveDecision>,
}

/// Where the frames' sensor poses came from.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum PoseSource {
    /// Every frame's `SensorPoses` message: the live run's own.
    Recorded,
    /// The robot's kinematics at the joint states, for at least one frame.
    Kinematics,
}

/// A log read back.
#[derive(Clone, Debug)]
pub struct Log {
    /// The config: the file's own metadata, or the one handed to [`read`].
    pub config: RecordingConfig,
    /// Every frame, in stamp order.
    pub frames: Vec<LogFrame>,
    /// Where the poses came from.
    pub poses: PoseSource,
    /// Messages read, and of them ignored (topics a replay does not use).
    pub messages: usize,
    /// See `messages`.
    pub ignored: usize,
    /// The live run's decisions the file holds (a replay that is exact matches every one).
    pub decisions: usize,
    /// Frames dropped for coming before the first joint state.
    pub skipped: usize,
}

#[derive(Default)]
struct Parts {
    ranges: Vec<(usize, Range)>,
    zones: Vec<(usize, ZoneFrame)>,
    poses: Option<SensorPoses>,
    truth: Option<FrameTruth>,
    live: Option<LiveDecision>,
}

fn invalid(path: &Path, what: impl std::fmt::Display) -> Error {
    Error::invalid("replay", format!("{}: {what}", path.display()))
}

/// Reads `path`. The config is `config` when given, else the file's `insideout` metadata
/// (a log we did not write needs `config`). With `kinematics` the readings are posed from the
/// joint states even where the file holds their poses (what a bag without them gives).
pub fn read(path: &Path, config: Option<RecordingConfig>, kinematics: bool) -> Result<Log> {
    let len = std::fs::metadata(path)
        .map_err(|e| Error::io(path, e))?
        .len();
    if len > MAX_FILE_BYTES {
        return Err(invalid(
            path,
            format!("{len} bytes is more than the {MAX_FILE_BYTES} a replay reads whole"),
        ));
    }
    let buf = std::fs::read(path).map_err(|e| Error::io(path, e))?;
    let config = match config {
        Some(c) => c,
        None => own_config(path, &buf)?,
    };
    config.validate()?;
    check_robot_description(path, &buf, &config)?;
    let env = &config.safety.paper.env;
    let topics = &config.topics;
    let frames_of = sensor_frames(&env.sensors);
    let by_frame: HashMap<&str, usize> = (frames_of.iter().enumerate())
        .map(|(i, f)| (f.frame_id.as_str(), i))
        .collect();
    let mut parts: BTreeMap<Stamp, Parts> = BTreeMap::new();
    let mut joints: Vec<(Stamp, [f32; NUM_JOINTS], [f32; NUM_JOINTS])> = Vec::new();
    let (mut messages, mut ignored, mut decisions) = (0, 0, 0);
    let sensor_prefix = format!("{}/", topics.sensors.trim_end_matches('/'));
    let stream = MessageStream::new(&buf).map_err(|e| invalid(path, e))?;
    for m in stream {
        let m = m.map_err(|e| invalid(path, e))?;
        messages += 1;
        let topic = m.channel.topic.as_str();
        let schema = m.channel.schema.as_ref().map_or("", |s| s.name.as_str());
        let data = &m.data[..];
        let at = |e: Error| invalid(path, format!("{topic} at log time {} ns: {e}", m.log_time));
        if topic == topics.joint_states {
            let js = JointState::decode(data).map_err(at)?;
            let (q, qd) = joint_order(&js, &topics.joint_names, path)?;
            joints.push((js.stamp, q, qd));
        } else if topic == topics.sensor_poses {
            // With `kinematics` the poses are not used, but they still mark a frame: one in
            // which every sensor dropped out is a frame all the same.
            let p = SensorPoses::decode(data).map_err(at)?;
            let stamp = p.stamp;
            parts.entry(stamp).or_default().poses = Some(p);
        } else if topic.starts_with(&sensor_prefix) && schema == messages::RANGE {
            let r = Range::decode(data).map_err(at)?;
            let Some(&k) = by_frame.get(r.frame_id.as_str()) else {
                return Err(unknown_frame(path, &r.frame_id, frames_of.len()));
            };
            parts.entry(r.stamp).or_default().ranges.push((k, r));
        } else if topic.starts_with(&sensor_prefix) && schema == messages::ZONE_FRAME {
            let z = ZoneFrame::decode(data).map_err(at)?;
            let Some(&k) = by_frame.get(z.frame_id.as_str()) else {
                return Err(unknown_frame(path, &z.frame_id, frames_of.len()));
            };
            parts.entry(z.stamp).or_default().zones.push((k, z));
        } else if topic == topics.truth {
            let t: TruthMessage =
                serde_json::from_slice(data).map_err(|e| invalid(path, format!("{topic}: {e}")))?;
            let stamp = messages::stamp_of(t.time);
            parts.entry(stamp).or_default().truth = Some(FrameTruth {
                time: t.time,
                human: t.human,
                min_separation: t.min_separation,
                commanded: t.commanded,
                others: (t.people.iter())
                    .filter(|p| p.id != 0)
                    .map(|p| {
                        let body = Body {
                            radius: p.radius,
                            height: p.height,
                        };
                        ([p.x, p.y, p.vx, p.vy], body)
                    })
                    .collect(),
            });
        } else if topic == topics.decision {
            decisions += 1;
            let d: LiveDecision =
                serde_json::from_slice(data).map_err(|e| invalid(path, format!("{topic}: {e}")))?;
            parts.entry(m.log_time).or_default().live = Some(d);
        } else {
            ignored += 1;
        }
    }
    joints.sort_by_key(|j| j.0);
    // Stamps count from the log's first (a real bag's are wall-clock times, far beyond an f32
    // second's resolution); our own start at 0, so theirs are unchanged.
    let origin = (parts.keys().next().copied().into_iter())
        .chain(joints.first().map(|j| j.0))
        .min()
        .unwrap_or(0);
    let window = (f64::from(env.physics.sensor_period) * 0.5e9) as u64;
    let parts = group(parts, window);
    let model = RobotModel::from_config(&env.robot)?;
    let mounts = env.sensors.place(&model);
    let layout = env.sensors.layout();
    if parts.len().saturating_mul(layout.len()) > MAX_READINGS {
        return Err(invalid(
            path,
            format!(
                "{} frames of {} readings is more than the {MAX_READINGS} readings a replay holds: split the log",
                parts.len(),
                layout.len()
            ),
        ));
    }
    let mut frames = Vec::with_capacity(parts.len());
    let mut poses = PoseSource::Recorded;
    let mut skipped = 0;
    for (stamp, p) in parts {
        if p.ranges.is_empty() && p.zones.is_empty() && p.poses.is_none() {
            // Truth or decisions alone are no frame of the robot's.
            continue;
        }
        let at = joints.partition_point(|j| j.0 <= stamp);
        let Some(&(js_stamp, q, qd)) = at.checked_sub(1).and_then(|i| joints.get(i)) else {
            // A frame before the first joint state cannot be placed: a bag often starts so.
            skipped += 1;
            continue;
        };
        let mut obs = Observation {
            readings: layout
                .sensors
                .iter()
                .map(|s| Reading {
                    distance: s.cone.max_range,
                    status: Status::Dropout,
                    sigma: s.cone.noise_sigma(s.cone.max_range),
                    ..Reading::default()
                })
                .collect(),
            joint_angles: q,
            joint_velocities: qd,
            time: seconds_of(stamp - origin),
            joints_time: seconds_of(js_stamp - origin),
        };
        for (k, r) in &p.ranges {
            let i = frames_of[*k].readings.start;
            if frames_of[*k].kind != SensorKind::SingleZone {
                return Err(invalid(
                    path,
                    format!(
                        "{} is a multizone sensor: it sends ZoneFrame, not Range",
                        r.frame_id
                    ),
                ));
            }
            let cone = &layout.sensors[i].cone;
            let reading = &mut obs.readings[i];
            let (d, status) = range_reading(r.range, r.min_range, cone.max_range);
            reading.distance = d;
            reading.status = status;
            reading.sigma = cone.noise_sigma(d);
        }
        for (k, z) in &p.zones {
            let f = &frames_of[*k];
            let n = f.readings.len();
            if z.range.len() != n || z.status.len() != n || z.sigma.len() != n {
                return Err(invalid(
                    path,
                    format!(
                        "{} at {} s: {} zones expected, got {} ranges, {} statuses, {} sigmas",
                        z.frame_id,
                        seconds_of(stamp),
                        n,
                        z.range.len(),
                        z.status.len(),
                        z.sigma.len()
                    ),
                ));
            }
            for (j, i) in f.readings.clone().enumerate() {
                let status = Status::from_code(z.status[j]).ok_or_else(|| {
                    invalid(
                        path,
                        format!("{}: unknown zone status {}", z.frame_id, z.status[j]),
                    )
                })?;
                let r = &mut obs.readings[i];
                r.distance = z.range[j];
                r.status = status;
                r.sigma = z.sigma[j];
            }
        }
        match p.poses.as_ref().filter(|_| !kinematics) {
            Some(sp)
                if sp.origin.len() == 3 * obs.readings.len()
                    && sp.direction.len() == sp.origin.len()
                    && sp.up.len() == sp.origin.len() =>
            {
                for (i, r) in obs.readings.iter_mut().enumerate() {
                    r.origin = [sp.origin[3 * i], sp.origin[3 * i + 1], sp.origin[3 * i + 2]];
                    r.direction = [
                        sp.direction[3 * i],
                        sp.direction[3 * i + 1],
                        sp.direction[3 * i + 2],
                    ];
                    r.up = [sp.up[3 * i], sp.up[3 * i + 1], sp.up[3 * i + 2]];
                    r.place();
                }
            }
            Some(sp) => {
                return Err(invalid(
                    path,
                    format!(
                        "{} at {} s holds {} coordinates; the config's {} readings need {}",
                        topics.sensor_poses,
                        seconds_of(stamp),
                        sp.origin.len(),
                        obs.readings.len(),
                        3 * obs.readings.len()
                    ),
                ));
            }
            None => {
                poses = PoseSource::Kinematics;
                place_from_kinematics(&model, &mounts, &mut obs);
            }
        }
        frames.push(LogFrame {
            observation: obs,
            truth: p.truth,
            live: p.live,
        });
    }
    if frames.is_empty() && skipped > 0 {
        return Err(invalid(
            path,
            format!(
                "every one of its {skipped} frames comes before the first joint state on {}",
                topics.joint_states
            ),
        ));
    }
    if frames.is_empty() {
        return Err(invalid(
            path,
            format!(
                "no sensor messages under {sensor_prefix} or on {}: check the config's topics",
                topics.sensor_poses
            ),
        ));
    }
    Ok(Log {
        config,
        frames,
        poses,
        messages,
        ignored,
        decisions,
        skipped,
    })
}

/// The most readings (frames × readings a frame) a replay holds in memory (about 1.3 GB).
pub const MAX_READINGS: usize = 20_000_000;

/// Merges the parts whose stamps lie within `window` ns of a frame's first: rangers that stamp
/// their messages apart (a real cell's) make one frame, not one frame each.
fn group(parts: BTreeMap<Stamp, Parts>, window: u64) -> Vec<(Stamp, Parts)> {
    let mut out: Vec<(Stamp, Parts)> = Vec::new();
    for (stamp, p) in parts {
        match out.last_mut() {
            Some((start, frame)) if stamp - *start < window => {
                frame.ranges.extend(p.ranges);
                frame.zones.extend(p.zones);
                frame.poses = frame.poses.take().or(p.poses);
                frame.truth = frame.truth.take().or(p.truth);
                frame.live = frame.live.take().or(p.live);
            }
            _ => out.push((stamp, p)),
        }
    }
    out
}

/// Every reading's pose from the joint angles: the link poses of the robot's own model and
/// the sensors' mounts.
pub fn place_from_kinematics(model: &RobotModel, mounts: &[Sensor], obs: &mut Observation) {
    let links = model.forward_kinematics(&obs.joint_angles);
    for (r, s) in obs.readings.iter_mut().zip(mounts) {
        let pose = links[(s.link.max(1) - 1).min(NUM_JOINTS - 1)];
        s.place_reading(&pose, r);
    }
}

/// A `Range`'s value as the env's reading: distance and status (REP 117: `-inf` is an object
/// too close to range, the nearest return there is, so it and a value below `min_range` are a
/// return at `min_range`; `+inf` or beyond `max_range` is no target; `NaN` is invalid).
fn range_reading(range: f32, min_range: f32, max_range: f32) -> (f32, Status) {
    if range.is_nan() {
        (max_range, Status::Invalid)
    } else if range < min_range.max(0.0) {
        (min_range.clamp(0.0, max_range), Status::Valid)
    } else if range > max_range {
        (max_range, Status::NoTarget)
    } else {
        (range, Status::Valid)
    }
}

fn unknown_frame(path: &Path, frame: &str, n: usize) -> Error {
    invalid(
        path,
        format!(
            "no sensor of the config's {n} has the frame {frame:?} (they are tof_r<ring>_s<kk>)"
        ),
    )
}

/// The joint state's angles and velocities in the order of `names`.
fn joint_order(
    js: &JointState,
    names: &[String],
    path: &Path,
) -> Result<([f32; NUM_JOINTS], [f32; NUM_JOINTS])> {
    let (mut q, mut qd) = ([0.0; NUM_JOINTS], [0.0; NUM_JOINTS]);
    for (j, n) in names.iter().enumerate().take(NUM_JOINTS) {
        let Some(i) = js.name.iter().position(|m| m == n) else {
            return Err(invalid(
                path,
                format!("a joint state has no joint {n:?} (it names {:?})", js.name),
            ));
        };
        let Some(&p) = js.position.get(i) else {
            return Err(invalid(
                path,
                format!("a joint state has no position for {n}"),
            ));
        };
        // The protective distance needs the joints' speeds: a state without them is refused
        // rather than read as an arm at rest.
        let Some(&v) = js.velocity.get(i) else {
            return Err(invalid(
                path,
                format!("a joint state has no velocity for {n}: SSM needs the joints' speeds"),
            ));
        };
        q[j] = p as f32;
        qd[j] = v as f32;
        if !(q[j].is_finite() && qd[j].is_finite()) {
            return Err(invalid(path, format!("joint {n}'s state is not finite")));
        }
    }
    Ok((q, qd))
}

/// A recording of a URDF robot carries its description: the config's `robot.urdf` must still
/// hold the same, or the replay would drive another robot than the one recorded.
fn check_robot_description(path: &Path, buf: &[u8], config: &RecordingConfig) -> Result<()> {
    let Some(urdf) = &config.safety.paper.env.robot.urdf else {
        return Ok(());
    };
    let Some(summary) = mcap::Summary::read(buf).map_err(|e| invalid(path, e))? else {
        return Ok(());
    };
    let index = (summary.attachment_indexes.iter()).find(|a| a.name == ROBOT_DESCRIPTION);
    let Some(index) = index else {
        return Ok(());
    };
    let recorded = mcap::read::attachment(buf, index).map_err(|e| invalid(path, e))?;
    let now = std::fs::read(urdf).map_err(|e| {
        invalid(
            path,
            format!(
                "robot.urdf {} cannot be read ({e}); the recording's own description is its {ROBOT_DESCRIPTION} attachment",
                urdf.display()
            ),
        )
    })?;
    if now != recorded.data.as_ref() {
        return Err(invalid(
            path,
            format!(
                "robot.urdf {} is not the robot this was recorded with (its {ROBOT_DESCRIPTION} attachment differs)",
                urdf.display()
            ),
        ));
    }
    Ok(())
}

/// The `insideout` metadata record's config.
fn own_config(path: &Path, buf: &[u8]) -> Result<RecordingConfig> {
    let summary = mcap::Summary::read(buf).map_err(|e| invalid(path, e))?;
    let missing = || {
        invalid(
            path,
            "no `insideout` metadata: a log we did not write needs --config (a recording's \
             replay.json, edited for the robot)",
        )
    };
    let summary = summary.ok_or_else(missing)?;
    for idx in &summary.metadata_indexes {
        if idx.name != METADATA_NAME {
            continue;
        }
        let m = mcap::read::metadata(buf, idx).map_err(|e| invalid(path, e))?;
        let text = m.metadata.get("config").ok_or_else(missing)?;
        return serde_json::from_str(text).map_err(|e| invalid(path, format!("its config: {e}")));
    }
    Err(missing())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ranges_follow_rep_117() {
        assert_eq!(range_reading(1.25, 0.0, 2.0), (1.25, Status::Valid));
        assert_eq!(range_reading(2.0, 0.0, 2.0), (2.0, Status::Valid));
        assert_eq!(
            range_reading(f32::INFINITY, 0.0, 2.0),
            (2.0, Status::NoTarget)
        );
        assert_eq!(range_reading(2.5, 0.0, 2.0), (2.0, Status::NoTarget));
        // Too close to range is the nearest return there is, not no evidence.
        assert_eq!(
            range_reading(f32::NEG_INFINITY, 0.03, 2.0),
            (0.03, Status::Valid)
        );
        assert_eq!(range_reading(0.01, 0.03, 2.0), (0.03, Status::Valid));
        assert_eq!(range_reading(f32::NAN, 0.0, 2.0), (2.0, Status::Invalid));
    }

    #[test]
    fn rangers_stamped_apart_make_one_frame() {
        let mut parts = BTreeMap::new();
        for (stamp, k) in [(1_000, 0), (1_004_000, 1), (14_000_000, 2), (31_000_000, 0)] {
            let p: &mut Parts = parts.entry(stamp).or_default();
            p.ranges.push((k, Range::default()));
        }
        // Half of 30 ms: the first three are one frame, the fourth the next.
        let frames = group(parts, 15_000_000);
        assert_eq!(frames.len(), 2);
        assert_eq!((frames[0].0, frames[0].1.ranges.len()), (1_000, 3));
        assert_eq!((frames[1].0, frames[1].1.ranges.len()), (31_000_000, 1));
    }
}
