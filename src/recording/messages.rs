//! The ROS 2 messages of a recording (CDR, `cdr.rs`), with their `ros2msg` schema text
//! as rosbag2 stores it in MCAP (the type's `.msg`, then each dependency after a line of `=`
//! and `MSG: pkg/Type`):
//!
//! - `sensor_msgs/msg/JointState`: the arm's joint state, joint names from the robot model.
//! - `sensor_msgs/msg/Range`: one single-zone ranger's reading, REP 117's convention: `+inf`
//!   for no target, `NaN` for a reading the sensor flagged invalid; a dropout is no message.
//!   The message has no sigma: a reader sets the sensor's noise model at the reported range.
//! - `insideout_msgs/msg/ZoneFrame` (ours, documented in `docs/recording.md`): one multizone
//!   sensor's frame, zones row-major with ST's driver's per-zone status and sigma.
//! - `insideout_msgs/msg/SensorPoses` (ours): every reading's sensor pose in the world frame
//!   as the robot's kinematics placed it, so that a replay uses the very poses of the live
//!   run; a log without it gets them from the joint states and the robot model.
//! - `geometry_msgs/msg/PoseWithCovarianceStamped`: a track, which Foxglove draws with its
//!   covariance ellipse.

use super::cdr::{CdrReader, CdrWriter};
use crate::error::{Error, Result};

const SEPARATOR: &str =
    "================================================================================";

const TIME: &str = "int32 sec\nuint32 nanosec\n";
const HEADER: &str = "builtin_interfaces/Time stamp\nstring frame_id\n";

/// A message type's schema: its name and `ros2msg` text with dependencies.
pub fn schema(name: &str) -> Option<String> {
    let deps = |own: &str, deps: &[(&str, &str)]| {
        let mut s = own.to_string();
        for (n, t) in deps {
            s.push_str(&format!("{SEPARATOR}\nMSG: {n}\n{t}"));
        }
        s
    };
    let header = [
        ("std_msgs/Header", HEADER),
        ("builtin_interfaces/Time", TIME),
    ];
    Some(match name {
        JOINT_STATE => deps(
            "std_msgs/Header header\nstring[] name\nfloat64[] position\nfloat64[] velocity\nfloat64[] effort\n",
            &header,
        ),
        RANGE => deps(
            "uint8 ULTRASOUND=0\nuint8 INFRARED=1\nstd_msgs/Header header\nuint8 radiation_type\nfloat32 field_of_view\nfloat32 min_range\nfloat32 max_range\nfloat32 range\n",
            &header,
        ),
        ZONE_FRAME => deps(
            "# One frame of a multizone ToF sensor, zones row-major as ST's driver reports them.\n\
             std_msgs/Header header\n\
             uint8 zones_per_side\n\
             float32 field_of_view_x # rad\n\
             float32 field_of_view_y # rad\n\
             float32 max_range # m\n\
             float32[] range # m; max_range where status is not 0\n\
             uint8[] status # 0 valid, 1 no target, 2 invalid, 3 dropout\n\
             float32[] sigma # m, the driver's range_sigma_mm / 1000\n",
            &header,
        ),
        SENSOR_POSES => deps(
            "# Every reading's sensor pose, world frame, in reading order, as the robot's kinematics placed it.\n\
             std_msgs/Header header\n\
             float32[] origin # m, 3 per reading\n\
             float32[] direction # unit axis, 3 per reading (the env's sensor frame's +z; the /tf frame's +x)\n\
             float32[] up # unit reference, 3 per reading (the env's sensor frame's +x; the /tf frame's +z)\n",
            &header,
        ),
        POSE_COV => deps(
            "std_msgs/Header header\ngeometry_msgs/PoseWithCovariance pose\n",
            &[
                ("std_msgs/Header", HEADER),
                ("builtin_interfaces/Time", TIME),
                (
                    "geometry_msgs/PoseWithCovariance",
                    "geometry_msgs/Pose pose\nfloat64[36] covariance\n",
                ),
                (
                    "geometry_msgs/Pose",
                    "geometry_msgs/Point position\ngeometry_msgs/Quaternion orientation\n",
                ),
                ("geometry_msgs/Point", "float64 x\nfloat64 y\nfloat64 z\n"),
                (
                    "geometry_msgs/Quaternion",
                    "float64 x 0\nfloat64 y 0\nfloat64 z 0\nfloat64 w 1\n",
                ),
            ],
        ),
        _ => return None,
    })
}

/// `sensor_msgs/msg/JointState`.
pub const JOINT_STATE: &str = "sensor_msgs/msg/JointState";
/// `sensor_msgs/msg/Range`.
pub const RANGE: &str = "sensor_msgs/msg/Range";
/// `insideout_msgs/msg/ZoneFrame`.
pub const ZONE_FRAME: &str = "insideout_msgs/msg/ZoneFrame";
/// `insideout_msgs/msg/SensorPoses`.
pub const SENSOR_POSES: &str = "insideout_msgs/msg/SensorPoses";
/// `geometry_msgs/msg/PoseWithCovarianceStamped`.
pub const POSE_COV: &str = "geometry_msgs/msg/PoseWithCovarianceStamped";

/// A ROS time stamp in nanoseconds since the episode's start (negative stamps are refused).
pub type Stamp = u64;

/// Seconds (an episode time, f32 as the env keeps it) to a stamp, rounded to the nanosecond.
pub fn stamp_of(t: f32) -> Stamp {
    (f64::from(t.max(0.0)) * 1e9).round() as u64
}

/// A stamp back to the env's f32 seconds: exact for every time the env produces (a
/// nanosecond is far below half a unit in the last place of an f32 time of 0.02 s or more).
pub fn seconds_of(s: Stamp) -> f32 {
    (s as f64 * 1e-9) as f32
}

fn write_header(w: &mut CdrWriter, stamp: Stamp, frame_id: &str) {
    w.i32((stamp / 1_000_000_000) as i32);
    w.u32((stamp % 1_000_000_000) as u32);
    w.string(frame_id);
}

fn read_header(r: &mut CdrReader<'_>, what: &str) -> Result<(Stamp, String)> {
    let sec = r.i32()?;
    let nsec = r.u32()?;
    if sec < 0 || nsec >= 1_000_000_000 {
        return Err(Error::invalid(
            what,
            format!("header stamp {sec} s {nsec} ns is not a time since the start"),
        ));
    }
    Ok((sec as u64 * 1_000_000_000 + u64::from(nsec), r.string()?))
}

/// `sensor_msgs/msg/JointState`.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct JointState {
    /// Header stamp.
    pub stamp: Stamp,
    /// Joint names.
    pub name: Vec<String>,
    /// Joint angles (rad).
    pub position: Vec<f64>,
    /// Joint velocities (rad/s).
    pub velocity: Vec<f64>,
}

impl JointState {
    /// CDR bytes.
    pub fn encode(&self) -> Vec<u8> {
        let mut w = CdrWriter::new();
        write_header(&mut w, self.stamp, "");
        w.len(self.name.len());
        for n in &self.name {
            w.string(n);
        }
        for v in [&self.position, &self.velocity] {
            w.len(v.len());
            for x in v {
                w.f64(*x);
            }
        }
        w.len(0);
        w.finish()
    }

    /// From CDR bytes.
    pub fn decode(data: &[u8]) -> Result<JointState> {
        let mut r = CdrReader::new(data, JOINT_STATE)?;
        let (stamp, _) = read_header(&mut r, JOINT_STATE)?;
        Ok(JointState {
            stamp,
            name: r.strings()?,
            position: r.f64s()?,
            velocity: r.f64s()?,
        })
    }
}

/// `sensor_msgs/msg/Range`.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Range {
    /// Header stamp.
    pub stamp: Stamp,
    /// The sensor's frame (`tof_r0_s00`).
    pub frame_id: String,
    /// Full field of view (rad).
    pub field_of_view: f32,
    /// Minimum range (m).
    pub min_range: f32,
    /// Maximum range (m).
    pub max_range: f32,
    /// The range (m; `+inf` no target, `NaN` invalid).
    pub range: f32,
}

impl Range {
    /// CDR bytes.
    pub fn encode(&self) -> Vec<u8> {
        let mut w = CdrWriter::new();
        write_header(&mut w, self.stamp, &self.frame_id);
        w.u8(1); // INFRARED
        w.f32(self.field_of_view);
        w.f32(self.min_range);
        w.f32(self.max_range);
        w.f32(self.range);
        w.finish()
    }

    /// From CDR bytes.
    pub fn decode(data: &[u8]) -> Result<Range> {
        let mut r = CdrReader::new(data, RANGE)?;
        let (stamp, frame_id) = read_header(&mut r, RANGE)?;
        let _radiation = r.u8()?;
        Ok(Range {
            stamp,
            frame_id,
            field_of_view: r.f32()?,
            min_range: r.f32()?,
            max_range: r.f32()?,
            range: r.f32()?,
        })
    }
}

/// `insideout_msgs/msg/ZoneFrame`.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct ZoneFrame {
    /// Header stamp.
    pub stamp: Stamp,
    /// The sensor's frame.
    pub frame_id: String,
    /// 4 or 8.
    pub zones_per_side: u8,
    /// Field of view across and along (rad).
    pub field_of_view: [f32; 2],
    /// Maximum range (m).
    pub max_range: f32,
    /// Per zone, row-major (m).
    pub range: Vec<f32>,
    /// Per zone: [`insideout_env::Status`] codes.
    pub status: Vec<u8>,
    /// Per zone (m).
    pub sigma: Vec<f32>,
}

impl ZoneFrame {
    /// CDR bytes.
    pub fn encode(&self) -> Vec<u8> {
        let mut w = CdrWriter::new();
        write_header(&mut w, self.stamp, &self.frame_id);
        w.u8(self.zones_per_side);
        w.f32(self.field_of_view[0]);
        w.f32(self.field_of_view[1]);
        w.f32(self.max_range);
        w.len(self.range.len());
        self.range.iter().for_each(|v| w.f32(*v));
        w.len(self.status.len());
        self.status.iter().for_each(|v| w.u8(*v));
        w.len(self.sigma.len());
        self.sigma.iter().for_each(|v| w.f32(*v));
        w.finish()
    }

    /// From CDR bytes.
    pub fn decode(data: &[u8]) -> Result<ZoneFrame> {
        let mut r = CdrReader::new(data, ZONE_FRAME)?;
        let (stamp, frame_id) = read_header(&mut r, ZONE_FRAME)?;
        Ok(ZoneFrame {
            stamp,
            frame_id,
            zones_per_side: r.u8()?,
            field_of_view: [r.f32()?, r.f32()?],
            max_range: r.f32()?,
            range: r.f32s()?,
            status: r.u8s()?,
            sigma: r.f32s()?,
        })
    }
}

/// `insideout_msgs/msg/SensorPoses`.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct SensorPoses {
    /// Header stamp (the readings').
    pub stamp: Stamp,
    /// 3 per reading (m).
    pub origin: Vec<f32>,
    /// 3 per reading.
    pub direction: Vec<f32>,
    /// 3 per reading.
    pub up: Vec<f32>,
}

impl SensorPoses {
    /// CDR bytes.
    pub fn encode(&self) -> Vec<u8> {
        let mut w = CdrWriter::new();
        write_header(&mut w, self.stamp, "world");
        for v in [&self.origin, &self.direction, &self.up] {
            w.len(v.len());
            v.iter().for_each(|x| w.f32(*x));
        }
        w.finish()
    }

    /// From CDR bytes.
    pub fn decode(data: &[u8]) -> Result<SensorPoses> {
        let mut r = CdrReader::new(data, SENSOR_POSES)?;
        let (stamp, _) = read_header(&mut r, SENSOR_POSES)?;
        Ok(SensorPoses {
            stamp,
            origin: r.f32s()?,
            direction: r.f32s()?,
            up: r.f32s()?,
        })
    }
}

/// `geometry_msgs/msg/PoseWithCovarianceStamped` of a floor track: position (x, y, `z`) in
/// the world frame, identity orientation, the position block of the covariance (the rest 0,
/// the rotations' variances large: unknown).
pub fn encode_track(stamp: Stamp, x: f64, y: f64, z: f64, cov_xy: [[f64; 2]; 2]) -> Vec<u8> {
    let mut w = CdrWriter::new();
    write_header(&mut w, stamp, "world");
    for v in [x, y, z, 0.0, 0.0, 0.0, 1.0] {
        w.f64(v);
    }
    let mut cov = [0.0; 36];
    cov[0] = cov_xy[0][0];
    cov[1] = cov_xy[0][1];
    cov[6] = cov_xy[1][0];
    cov[7] = cov_xy[1][1];
    for i in 3..6 {
        cov[i * 6 + i] = 1e3;
    }
    cov.iter().for_each(|v| w.f64(*v));
    w.finish()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn messages_round_trip() {
        let js = JointState {
            stamp: 1_230_000_000,
            name: vec!["a".into(), "elbow".into()],
            position: vec![0.5, -1.25],
            velocity: vec![0.0, 3.0],
        };
        assert_eq!(JointState::decode(&js.encode()).unwrap(), js);
        let r = Range {
            stamp: 30_000_000,
            frame_id: "tof_r0_s00".into(),
            field_of_view: 0.436,
            min_range: 0.0,
            max_range: 2.0,
            range: f32::INFINITY,
        };
        assert_eq!(Range::decode(&r.encode()).unwrap(), r);
        let z = ZoneFrame {
            stamp: 5,
            frame_id: "tof_r1_s03".into(),
            zones_per_side: 4,
            field_of_view: [0.78, 0.78],
            max_range: 4.0,
            range: vec![1.0; 16],
            status: vec![0; 16],
            sigma: vec![0.01; 16],
        };
        assert_eq!(ZoneFrame::decode(&z.encode()).unwrap(), z);
        let p = SensorPoses {
            stamp: 7,
            origin: vec![1.0, 2.0, 3.0],
            direction: vec![0.0, 0.0, 1.0],
            up: vec![1.0, 0.0, 0.0],
        };
        assert_eq!(SensorPoses::decode(&p.encode()).unwrap(), p);
        // A range message cut short names its type.
        let bytes = r.encode();
        let err = Range::decode(&bytes[..bytes.len() - 2]).unwrap_err();
        assert!(err.to_string().contains("sensor_msgs/msg/Range"), "{err}");
    }

    #[test]
    fn stamps_round_trip_the_envs_times() {
        // Every frame time of an hour at the paper's 30 ms period, accumulated in f32 as a
        // long episode might, and the exact multiples.
        let mut t = 0.0f32;
        for k in 0..120_000u32 {
            for v in [t, k as f32 * 0.03] {
                assert_eq!(seconds_of(stamp_of(v)), v, "t = {v}");
            }
            t += 0.03;
        }
    }

    #[test]
    fn schemas_name_their_dependencies() {
        let s = schema(RANGE).unwrap();
        assert!(s.contains("MSG: std_msgs/Header") && s.contains("MSG: builtin_interfaces/Time"));
        assert!(schema(POSE_COV).unwrap().contains("float64[36] covariance"));
        assert!(schema("nope/msg/X").is_none());
    }
}
