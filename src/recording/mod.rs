//! Record and replay: closed-loop episodes as MCAP files (the container of ROS 2 bags) that
//! Foxglove opens, and the robot's side of the loop run again on a log — ours or a ROS 2 bag
//! of a real cell.
//!
//! Files: `config.rs` ([`RecordingConfig`], [`Topics`]), `cdr.rs` (ROS 2's CDR encoding),
//! `messages.rs` (the ROS 2 messages and their schemas), `foxglove.rs` (Foxglove's scene,
//! transform and point-cloud messages), `sensors.rs` (the sensors' ROS frames),
//! `layout.rs` (the Foxglove layout, [`foxglove_layout`]), `writer.rs` ([`EpisodeWriter`]), `record.rs` ([`record`]), `reader.rs` ([`read`]: a log
//! back into observations), `replay.rs` ([`replay`]), `summary.rs` (the report both print,
//! [`EpisodeSummary`]). `docs/recording.md` documents the topics and messages.

mod cdr;
mod config;
mod foxglove;
mod layout;
pub mod messages;
mod reader;
mod record;
mod replay;
mod sensors;
mod summary;
mod writer;

pub use config::{JOINT_NAMES, RecordingConfig, Topics};
pub use layout::foxglove_layout;
pub use reader::{LiveDecision, Log, LogFrame, PoseSource, read};
pub use record::{Recorded, record};
pub use replay::{Comparison, Replayed, replay};
pub use sensors::{SensorFrame, sensor_frames};
pub use summary::{Digest, EpisodeSummary, SummaryBuilder, table};
pub use writer::{EpisodeWriter, METADATA_NAME};
