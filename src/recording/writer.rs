//! [`EpisodeWriter`]: one closed-loop episode as an MCAP file, frame by frame. The raw sensor
//! stream as ROS 2 messages (what a replay reads), the truth and the live run's decisions
//! (what a replay is scored and compared against), and what Foxglove draws: the arm's and the
//! people's capsules, the fixtures, every ray coloured by its class, the returns, the track
//! with its covariance, and plots of the speed scale, the separation and `S_p`.

use std::collections::BTreeMap;
use std::fs::File;
use std::io::BufWriter;
use std::path::{Path, PathBuf};

use insideout_env::low_level::Sensor;
use insideout_env::rapier3d::prelude::{Matrix, Pose, Rotation, Vector};
use insideout_env::{CellShape, EnvConfig, Label, RobotModel, SensorKind, Status};
use mcap::records::{MessageHeader, Metadata};
use mcap::{Attachment, Compression, WriteOptions, Writer};
use serde_json::json;

use super::config::RecordingConfig;
use super::foxglove::{self, Entity, Rgba};
use super::messages::{
    self, JointState, Range, SensorPoses, Stamp, ZoneFrame, encode_track, stamp_of,
};
use super::sensors::{SensorFrame, sensor_frames};
use crate::error::{Error, Result};
use crate::safety::{FrameTruth, FrameView, Sight};

/// The metadata record that holds the [`RecordingConfig`] (JSON under the key `config`).
pub const METADATA_NAME: &str = "insideout";

/// The attachment that holds a URDF robot's description, as `robot.urdf` read when recording.
pub const ROBOT_DESCRIPTION: &str = "robot_description.urdf";

/// The most particles drawn (evenly strided through the cloud), on every
/// `PARTICLE_EVERY`th frame (10 Hz at the paper's 30 ms): the cloud's shape and motion at a
/// fifth of the file, where every particle of every frame would be most of it.
const MAX_DRAWN_PARTICLES: usize = 200;
const PARTICLE_EVERY: usize = 3;

/// The frame of link `i` (0: the base, fixed in the world).
fn link_frame(i: usize) -> String {
    if i == 0 {
        "world".into()
    } else {
        format!("link_{i}")
    }
}

const ARM: Rgba = [0.55, 0.6, 0.68, 1.0];
const PERSON: Rgba = [0.85, 0.2, 0.2, 0.8];
const OTHER: Rgba = [0.55, 0.3, 0.75, 0.8];
const FIXTURE: Rgba = [0.7, 0.6, 0.45, 0.9];
/// Ray colours by the robot's class of the reading.
fn class_color(l: Label) -> Rgba {
    match l {
        Label::Human => [1.0, 0.15, 0.1, 1.0],
        Label::Robot => [0.2, 0.5, 1.0, 0.8],
        Label::Static => [0.3, 0.8, 0.3, 0.8],
        Label::NoReturn => [0.6, 0.6, 0.6, 0.25],
        Label::Dropout => [1.0, 0.8, 0.0, 0.8],
    }
}

struct Channels {
    joint_states: u16,
    sensors: Vec<u16>,
    poses: u16,
    truth: u16,
    decision: u16,
    track: u16,
    tf: u16,
    scene: u16,
    returns: u16,
    particles: u16,
}

/// Writes one episode; [`EpisodeWriter::finish`] closes the file.
pub struct EpisodeWriter {
    mcap: Writer<BufWriter<File>>,
    path: PathBuf,
    ch: Channels,
    sensors: Vec<SensorFrame>,
    /// The readings' mounts in their links' frames, for the sensors' `/tf` frames.
    mounts: Vec<Sensor>,
    model: RobotModel,
    env: EnvConfig,
    seq: u32,
    frames: usize,
    /// The joint states' names (`topics.joint_names`).
    joint_names: Vec<String>,
}

impl EpisodeWriter {
    /// Creates `path` for an episode run with `cfg` on the arm `model`; attaches the robot's
    /// URDF when the config names one, and the config as metadata.
    pub fn create(path: &Path, cfg: &RecordingConfig, model: &RobotModel) -> Result<EpisodeWriter> {
        let file = File::create(path).map_err(|e| Error::io(path, e))?;
        let opts = WriteOptions::new()
            .compression(Some(Compression::Zstd))
            .profile("")
            .library(concat!("insideout ", env!("CARGO_PKG_VERSION")));
        let mcap_err =
            |e: mcap::McapError| Error::invalid("recording", format!("{}: {e}", path.display()));
        let mut mcap = opts.create(BufWriter::new(file)).map_err(mcap_err)?;
        let env = cfg.safety.paper.env.clone();
        let topics = &cfg.topics;
        let ros = |mcap: &mut Writer<_>, name: &str, topic: &str| -> Result<u16> {
            let schema = messages::schema(name).unwrap_or_default();
            let id = mcap
                .add_schema(name, "ros2msg", schema.as_bytes())
                .map_err(mcap_err)?;
            mcap.add_channel(id, topic, "cdr", &BTreeMap::new())
                .map_err(mcap_err)
        };
        let joint_states = ros(&mut mcap, messages::JOINT_STATE, &topics.joint_states)?;
        let sensors = sensor_frames(&env.sensors);
        let mut sensor_ch = Vec::with_capacity(sensors.len());
        for s in &sensors {
            let ty = match s.kind {
                SensorKind::SingleZone => messages::RANGE,
                SensorKind::Multizone => messages::ZONE_FRAME,
            };
            sensor_ch.push(ros(&mut mcap, ty, &topics.sensor_topic(&s.frame_id))?);
        }
        let poses = ros(&mut mcap, messages::SENSOR_POSES, &topics.sensor_poses)?;
        let track = ros(&mut mcap, messages::POSE_COV, &topics.track)?;
        let fox = |mcap: &mut Writer<_>, name: &str, topic: &str| -> Result<u16> {
            let schema = foxglove::schema(name).unwrap_or_default();
            let id = mcap
                .add_schema(name, "jsonschema", schema.as_bytes())
                .map_err(mcap_err)?;
            mcap.add_channel(id, topic, "json", &BTreeMap::new())
                .map_err(mcap_err)
        };
        let tf = fox(&mut mcap, foxglove::FRAME_TRANSFORMS, "/tf")?;
        let scene = fox(&mut mcap, foxglove::SCENE_UPDATE, "/scene")?;
        let returns = fox(&mut mcap, foxglove::POINT_CLOUD, "/tof/returns")?;
        let particles = fox(&mut mcap, foxglove::POINT_CLOUD, "/insideout/particles")?;
        // Our own JSON messages, schemaless (Foxglove plots any JSON field).
        let truth = mcap
            .add_channel(0, &topics.truth, "json", &BTreeMap::new())
            .map_err(mcap_err)?;
        let decision = mcap
            .add_channel(0, &topics.decision, "json", &BTreeMap::new())
            .map_err(mcap_err)?;
        let config =
            serde_json::to_string(cfg).map_err(|e| Error::invalid("recording", e.to_string()))?;
        mcap.write_metadata(&Metadata {
            name: METADATA_NAME.into(),
            metadata: BTreeMap::from([("config".to_string(), config)]),
        })
        .map_err(mcap_err)?;
        if let Some(urdf) = &env.robot.urdf {
            let data = std::fs::read(urdf).map_err(|e| Error::io(urdf, e))?;
            mcap.attach(&Attachment {
                log_time: 0,
                create_time: 0,
                name: ROBOT_DESCRIPTION.into(),
                media_type: "application/xml".into(),
                data: data.into(),
            })
            .map_err(mcap_err)?;
        }
        Ok(EpisodeWriter {
            mcap,
            path: path.to_path_buf(),
            ch: Channels {
                joint_states,
                sensors: sensor_ch,
                poses,
                truth,
                decision,
                track,
                tf,
                scene,
                returns,
                particles,
            },
            mounts: env.sensors.place(model),
            sensors,
            model: model.clone(),
            env,
            seq: 0,
            frames: 0,
            joint_names: cfg.topics.joint_names.clone(),
        })
    }

    fn put(&mut self, channel: u16, stamp: Stamp, data: &[u8]) -> Result<()> {
        self.seq = self.seq.wrapping_add(1);
        let header = MessageHeader {
            channel_id: channel,
            sequence: self.seq,
            log_time: stamp,
            publish_time: stamp,
        };
        let path = &self.path;
        self.mcap
            .write_to_known_channel(&header, data)
            .map_err(|e| Error::invalid("recording", format!("{}: {e}", path.display())))
    }

    fn put_json(&mut self, channel: u16, stamp: Stamp, v: &serde_json::Value) -> Result<()> {
        self.put(channel, stamp, v.to_string().as_bytes())
    }

    /// Writes one frame of the live run.
    pub fn frame(&mut self, v: &FrameView<'_>) -> Result<()> {
        let obs = v.observation;
        let t = stamp_of(obs.time);
        // The raw stream, as a ROS 2 robot would publish it.
        let js = JointState {
            stamp: stamp_of(obs.joints_time),
            name: self.joint_names.clone(),
            position: obs.joint_angles.iter().map(|&x| f64::from(x)).collect(),
            velocity: obs.joint_velocities.iter().map(|&x| f64::from(x)).collect(),
        };
        self.put(self.ch.joint_states, t, &js.encode())?;
        let tof = &self.env.sensors;
        let mut out = Vec::with_capacity(self.sensors.len());
        for (k, s) in self.sensors.iter().enumerate() {
            let readings = &obs.readings[s.readings.clone()];
            let bytes = match s.kind {
                SensorKind::SingleZone => {
                    let r = &readings[0];
                    let range = match r.status {
                        Status::Valid => r.distance,
                        Status::NoTarget => f32::INFINITY,
                        Status::Invalid => f32::NAN,
                        // No frame arrived: no message.
                        Status::Dropout => continue,
                    };
                    Range {
                        stamp: t,
                        frame_id: s.frame_id.clone(),
                        field_of_view: tof.fov,
                        min_range: 0.0,
                        max_range: tof.max_range,
                        range,
                    }
                    .encode()
                }
                SensorKind::Multizone => ZoneFrame {
                    stamp: t,
                    frame_id: s.frame_id.clone(),
                    zones_per_side: tof.multizone.zones as u8,
                    field_of_view: tof.multizone.fov,
                    max_range: tof.multizone.max_range,
                    range: readings.iter().map(|r| r.distance).collect(),
                    status: readings.iter().map(|r| r.status.code()).collect(),
                    sigma: readings.iter().map(|r| r.sigma).collect(),
                }
                .encode(),
            };
            out.push((self.ch.sensors[k], bytes));
        }
        for (ch, bytes) in out {
            self.put(ch, t, &bytes)?;
        }
        let poses = SensorPoses {
            stamp: t,
            origin: obs.readings.iter().flat_map(|r| r.origin).collect(),
            direction: obs.readings.iter().flat_map(|r| r.direction).collect(),
            up: obs.readings.iter().flat_map(|r| r.up).collect(),
        };
        self.put(self.ch.poses, t, &poses.encode())?;
        // The truth, and the live run's decision.
        let truth = FrameTruth::of(v.info);
        let people: Vec<_> = (v.info.people.iter())
            .map(|p| json!({"id": p.id, "x": p.pose.x, "y": p.pose.y, "vx": p.pose.vx, "vy": p.pose.vy, "radius": p.body.radius, "height": p.body.height, "separation": p.separation}))
            .collect();
        let labels: Vec<u8> = v.info.labels.iter().map(|l| l.code()).collect();
        self.put_json(
            self.ch.truth,
            t,
            &json!({
                "time": truth.time,
                "human": truth.human,
                "heading": v.info.human.heading,
                "min_separation": truth.min_separation,
                "commanded": truth.commanded,
                "people": people,
                "labels": labels,
            }),
        )?;
        let d = v.decision;
        let (sight, est) = match v.sight {
            Sight::Person(e) => ("person", Some(e)),
            Sight::Unknown => ("unknown", None),
            Sight::Nobody => ("nobody", None),
            Sight::Fault => ("fault", None),
        };
        let r = v.record;
        self.put_json(
            self.ch.decision,
            t,
            &json!({
                "time": obs.time,
                "sight": sight,
                "mean": est.map(|e| e.mean),
                "cov": est.map(|e| e.cov),
                "scale": d.scale,
                "mode": d.mode,
                "reason": d.reason.name(),
                "separation": d.separation,
                "protective_distance": d.protective_distance,
                "true_separation": r.true_separation,
                "true_margin": r.true_margin,
                "moving": r.moving,
                "violation": r.violation(),
            }),
        )?;
        if let Some(e) = est {
            let c = e.position_cov();
            let cov = c.map(|row| row.map(f64::from));
            let z = 0.05;
            let bytes = encode_track(t, e.mean[0].into(), e.mean[1].into(), z, cov);
            self.put(self.ch.track, t, &bytes)?;
        }
        self.draw(v, t)?;
        self.frames += 1;
        Ok(())
    }

    /// What Foxglove draws of the frame: the links' frames (the arm's capsules are locked to
    /// them, and the sensors' frames fixed in them, both sent about once a second), the
    /// people, the returns coloured by the robot's class, and the particle cloud.
    fn draw(&mut self, v: &FrameView<'_>, t: Stamp) -> Result<()> {
        let obs = v.observation;
        let links = self.model.forward_kinematics(&obs.joint_angles);
        let mut transforms: Vec<_> = (links.iter().enumerate())
            .map(|(i, p)| foxglove::transform(t, "world", &link_frame(i + 1), p))
            .collect();
        let mut entities = Vec::new();
        // The static parts again about once a second: a viewer that seeks shows the latest
        // message of each topic, and should find the arm and the fixtures there.
        let every = (1.0 / self.env.physics.sensor_period).round().max(1.0) as usize;
        if self.frames.is_multiple_of(every) {
            transforms.extend(self.sensor_transforms(t));
            entities.extend(self.arm_entities(t));
            entities.push(self.fixtures().finish(t));
        }
        self.put_json(self.ch.tf, t, &json!({"transforms": transforms}))?;
        let mut people = Entity::new("people");
        for p in &v.info.people {
            let (r, h) = (p.body.radius, p.body.height);
            let color = if p.id == 0 { PERSON } else { OTHER };
            people.capsule(
                Vector::new(p.pose.x, p.pose.y, r),
                Vector::new(p.pose.x, p.pose.y, (h - r).max(r)),
                r,
                color,
            );
        }
        entities.push(people.finish(t));
        self.put_json(self.ch.scene, t, &foxglove::scene_update(entities))?;
        let labels = v.eyes.map_or(&[][..], |e| e.labels());
        let points: Vec<_> = (obs.readings.iter().enumerate())
            .filter(|(_, r)| r.status == Status::Valid)
            .map(|(i, r)| {
                let l = labels.get(i).copied().unwrap_or(Label::Static);
                (r.point, class_color(l))
            })
            .collect();
        self.put_json(self.ch.returns, t, &foxglove::point_cloud(t, &points))?;
        let cloud = v.eyes.and_then(|e| e.particles());
        if let Some(p) = cloud.filter(|_| self.frames.is_multiple_of(PARTICLE_EVERY)) {
            let n = p.x.len();
            let stride = n.div_ceil(MAX_DRAWN_PARTICLES).max(1);
            let xy: Vec<[f32; 2]> = (0..n).step_by(stride).map(|i| [p.x[i], p.y[i]]).collect();
            self.put_json(self.ch.particles, t, &foxglove::floor_points(t, &xy))?;
        }
        Ok(())
    }

    /// Each sensor's frame in its link's (ROS's convention for a ranger: +x along its axis,
    /// +z toward the sensor's reference direction), from the mounts of the config.
    fn sensor_transforms(&self, t: Stamp) -> Vec<serde_json::Value> {
        let mounts = &self.mounts;
        (self.sensors.iter())
            .filter_map(|s| {
                let m = mounts.get(s.readings.start)?;
                // A multizone sensor's axis is its zones' centre rays' mean (a symmetric grid).
                let zones = mounts.get(s.readings.clone())?;
                let x = zones.iter().map(|z| z.rays[0]).sum::<Vector>().normalize();
                let z = m.up - x * m.up.dot(x);
                let rot = if z.length() > 1e-6 {
                    let z = z.normalize();
                    Rotation::from_mat3(&Matrix::from_cols(x, z.cross(x), z))
                } else {
                    Rotation::from_rotation_arc(Vector::X, x)
                };
                let pose = Pose::from_parts(m.origin, rot);
                Some(foxglove::transform(
                    t,
                    &link_frame(m.link),
                    &s.frame_id,
                    &pose,
                ))
            })
            .collect()
    }

    /// The arm's capsules, one entity per link locked to the link's frame.
    fn arm_entities(&self, t: Stamp) -> Vec<serde_json::Value> {
        (0..=self
            .model
            .capsules()
            .iter()
            .map(|c| c.link)
            .max()
            .unwrap_or(0))
            .filter_map(|i| {
                let mut e = Entity::new(format!("arm_{i}")).in_frame(&link_frame(i));
                let mut any = false;
                for c in self.model.link_capsules(i) {
                    e.capsule(c.a, c.b, c.radius, ARM);
                    any = true;
                }
                any.then(|| e.finish(t))
            })
            .collect()
    }

    /// The cell's fixtures (the floor is Foxglove's grid).
    fn fixtures(&self) -> Entity {
        let mut e = Entity::new("fixtures");
        for s in &self.env.cell.shapes {
            match *s {
                CellShape::Box {
                    center,
                    half_extents,
                    yaw,
                } => e.cuboid(
                    &Pose::from_parts(Vector::from(center), Rotation::from_rotation_z(yaw)),
                    Vector::from(half_extents) * 2.0,
                    FIXTURE,
                ),
                CellShape::Capsule { a, b, radius } => {
                    e.capsule(Vector::from(a), Vector::from(b), radius, FIXTURE)
                }
                // A wall or fence: a thin panel across the room, 2 m high.
                CellShape::Plane { normal, offset } if !s.is_floor() => {
                    let n = Vector::from(normal).normalize();
                    let c = n * offset + Vector::new(0.0, 0.0, 1.0);
                    let rot = Rotation::from_rotation_arc(Vector::X, n);
                    e.cuboid(
                        &Pose::from_parts(c, rot),
                        Vector::new(0.02, 8.0, 2.0),
                        FIXTURE,
                    );
                }
                CellShape::Plane { .. } => {}
            }
        }
        e
    }

    /// Closes the file; returns its path and the frames written.
    pub fn finish(mut self) -> Result<(PathBuf, usize)> {
        let path = self.path.clone();
        self.mcap
            .finish()
            .map_err(|e| Error::invalid("recording", format!("{}: {e}", path.display())))?;
        Ok((path, self.frames))
    }
}
