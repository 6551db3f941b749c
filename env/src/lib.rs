//! # insideout-env
//!
//! A simulated work cell for inside-out human sensing: a UR10 arm (a rapier3d multibody of six
//! revolute joints driven by joint servos) carries three rings of 16 single-zone time-of-flight
//! rangers on its links, while a person (a kinematic capsule) walks around it. Each step yields
//! the rangers' readings (distance, status, sigma, pose: what a real ranger reports) and the
//! joint state, in the [`Observation`]; the ground truth (the person's pose, what each return
//! really hit, the true hit points) comes beside it in [`Info`], never inside it. Telling the
//! person from the background is the robot's own job: the [`Twin`] predicts each sensor's
//! background from the arm's own geometry and the [`CellMap`], and classes every reading.
//!
//! The API follows Gymnasium: [`Env::reset`] / [`Env::step`], Box spaces, seeding, a
//! [`VecEnv`] with next-step auto-reset. Data flows one way, world → readings → observation;
//! the `learn` and `track` crates estimate from [`Observation`]s (and the facts they are
//! given: the [`SensorLayout`], a [`Room`], a [`Body`] and [`WalkStats`] prior) and score
//! against [`Info`].
//!
//! The facts of the scene are small types defined once and passed where needed: [`Body`] (the
//! person's capsule), [`WalkStats`] (how a person walks, and the walk law every model of it
//! uses), [`Room`] (the fenced floor), [`SensorLayout`] (each sensor's mounting and [`Cone`]).
//!
//! Layout, one concept per file: `config.rs` (the aggregate config), `physics.rs` (time steps
//! and solver), `robot.rs` (UR10 kinematics and joint targets), `body.rs`, `walk.rs`,
//! `room.rs`, `human.rs` (the simulated walker), `sensor.rs` (sensor geometry and layout),
//! `tof.rs` (the ranger model), `zones.rs` (multizone rangers: kinds, zone grid), `label.rs`,
//! `status.rs`, `reading.rs`, `world.rs` (the rapier scene), `caster.rs` + `analytic/` (ray
//! casting: the caster kinds, and the analytic caster one concern per file), `simd.rs` (the
//! SIMD lanes rays are kept and cast in), `frame.rs` (link poses as matrices, for sensing),
//! `observation.rs`, `cell.rs` (the cell's static surfaces, as the robot is told them),
//! `twin.rs` (the background twin: association from the robot's own model), `info.rs`, `action.rs`, `env.rs` (the Gymnasium contract), `vec_env.rs`,
//! `samples.rs`, `space.rs`, `monitor.rs` (the robot's check for stuck sensors), `capsule.rs`
//! (capsule distances and ray casts), `render.rs` (the env's frame drawn from above),
//! `plot/` (figures in world metres as SVG or PNG, knowing nothing of the env: what the
//! project's figures are drawn with), `validate.rs` (the checks configs are built from),
//! `low_level/` (the world, casters and benchmark hooks below the contract).
//!
//! ```no_run
//! use insideout_env::prelude::*;
//! let mut env = Env::new(EnvConfig::default())?;
//! let (_obs, _info) = env.reset(Some(42));
//! for _ in 0..100 {
//!     let step = env.step(&Action::Auto)?;
//!     let seen = step.info.human_returns();
//!     println!("{seen} returns on the person; truth ({:.2}, {:.2}) m", step.info.human.x, step.info.human.y);
//! }
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

#![warn(missing_docs)]

mod action;
mod analytic;
mod behaviour;
mod body;
mod capsule;
mod caster;
mod cell;
mod cone_range;
mod config;
mod crowd;
mod env;
mod error;
mod field;
mod footprint;
mod frame;
mod human;
mod info;
mod label;
pub mod low_level;
mod monitor;
mod observation;
mod physics;
pub mod plot;
pub mod population;
mod reading;
pub mod render;
mod robot;
mod robot_model;
mod room;
mod samples;
mod scene;
mod sensor;
mod simd;
mod space;
mod status;
#[cfg(test)]
mod testing;
mod tof;
mod twin;
mod validate;
mod vec_env;
mod walk;
mod world;
pub mod zones;

pub use action::Action;
pub use behaviour::{Activity, Behaviour};
pub use body::Body;
pub use caster::CasterKind;
pub use cell::{CellMap, CellShape, MAX_CELL_SHAPES};
pub use config::{EnvConfig, EpisodeConfig, MAX_PEOPLE};
pub use crowd::ARM_MARGIN;
pub use env::{Env, Step};
pub use error::{ConfigError, EnvError};
pub use footprint::Footprints;
pub use human::{HumanConfig, HumanPose};
pub use info::{Info, PersonTruth, RobotState};
pub use label::Label;
pub use monitor::{DARK_FRAMES, SensorMonitor};
pub use observation::Observation;
pub use physics::PhysicsConfig;
/// The physics engine, re-exported so that users can name its types ([`rapier3d::prelude::Vector`]
/// in [`low_level::AnalyticCaster::cast_ray`], the [`low_level::World`]'s sets) without a
/// version to match.
pub use rapier3d;
pub use reading::Reading;
pub use robot::{ArmMode, NUM_JOINTS, RobotConfig, SHIPPED_MODELS};
pub use robot_model::{JointLimit, MAX_LINK_CAPSULES, RobotModel};
pub use room::Room;
pub use samples::{Sample, Samples};
pub use scene::Scene;
pub use sensor::{Cone, SensorLayout, SensorSpec};
pub use space::BoxSpace;
pub use status::Status;
pub use tof::{RingConfig, TofConfig};
pub use twin::{Association, Twin, TwinConfig};
pub use vec_env::VecEnv;
pub use walk::{WalkStats, WalkStep};
pub use zones::{MultizoneConfig, SensorKind, ZoneCell};

/// The UR10's kinematics (standard DH, Universal Robots' parameters) and its links as
/// capsules, in the link frames: for separation monitoring and drawing.
pub mod kinematics {
    pub use crate::robot::{
        LINK_NAMES, LinkCapsule, UR10_A, UR10_ALPHA, UR10_D, UR10_MASS, dh_transform,
        forward_kinematics, link_axis, link_capsules,
    };
}

/// Capsule geometry: segment distances (the human–arm separation) and the analytic ray cast
/// against a vertical capsule (what the casters are checked against).
pub mod geometry {
    pub use crate::capsule::{ray_vertical_capsule, segment_distance};
}

/// The names a step loop needs.
pub mod prelude {
    pub use crate::{
        Action, Association, Env, EnvConfig, HumanPose, Info, Label, Observation, Reading, Step,
        Twin, TwinConfig, VecEnv,
    };
}
