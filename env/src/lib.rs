//! # insideout-env
//!
//! A simulated work cell for inside-out human sensing: a UR10 arm (a rapier3d multibody of six
//! revolute joints driven by joint motors) carries three rings of 16 single-zone time-of-flight
//! rangers on its links, while a person (a kinematic capsule) walks around it. Each step yields
//! the rangers' readings — every return labelled by what it hit, which is how the paper solves
//! data association — together with the joint state and the person's true floor position.
//!
//! The API follows Gymnasium: [`Env::reset`] / [`Env::step`], Box spaces, seeding, a
//! [`VecEnv`] with next-step auto-reset. Data flows one way, world → readings → observation;
//! the `learn` and `track` crates consume [`Observation`] and [`HumanPose`] and nothing else.
//!
//! Layout: `config.rs` (timing and the aggregate config), `robot.rs` (UR10 kinematics and joint
//! targets), `human.rs` (the walk), `tof.rs` (the rangers), `world.rs` (the rapier scene and
//! ray casts), `env.rs` (the Gymnasium contract), `vec_env.rs`, `samples.rs`, `space.rs`,
//! `capsule.rs` (capsule distances and ray casts), `caster.rs` (the sensors' analytic ray caster), `bench_scene.rs` (the scenes benchmarks share), `render.rs` (top-down figures).
//!
//! ```no_run
//! use insideout_env::prelude::*;
//! let mut env = Env::new(EnvConfig::default())?;
//! let (_obs, _info) = env.reset(Some(42));
//! for _ in 0..100 {
//!     let step = env.step(&Action::Auto)?;
//!     let seen = step.observation.human_returns();
//!     println!("{seen} returns on the person; truth ({:.2}, {:.2}) m", step.info.human.x, step.info.human.y);
//! }
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

#![warn(missing_docs)]

pub mod bench_scene;
pub mod capsule;
pub mod caster;
pub mod config;
pub mod env;
pub mod error;
pub mod human;
pub mod render;
pub mod robot;
pub mod samples;
pub mod space;
pub mod tof;
pub mod vec_env;
pub mod world;

pub use caster::{AnalyticCaster, CasterKind};
pub use config::{EnvConfig, EpisodeConfig, PhysicsConfig};
pub use env::{Action, Env, Info, Observation, RobotState, Step};
pub use error::{ConfigError, EnvError};
pub use human::{HumanConfig, HumanPose};
/// The physics engine, re-exported so that users can name its types ([`rapier3d::prelude::Vector`]
/// in [`AnalyticCaster::cast_ray`], the [`world::World`]'s sets) without a version to match.
pub use rapier3d;
pub use robot::{NUM_JOINTS, RobotConfig};
pub use samples::{Sample, Samples};
pub use space::BoxSpace;
pub use tof::{Label, Reading, RingConfig, TofConfig};
pub use vec_env::VecEnv;

/// The names a step loop needs.
pub mod prelude {
    pub use crate::{Action, Env, EnvConfig, HumanPose, Label, Observation, Reading, Step, VecEnv};
}
