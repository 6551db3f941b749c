//! Below the Gymnasium contract: the rapier world, the sensors' link-frame geometry, the ray
//! casters and the hooks benchmarks use to time one stage alone. Documented and tested, but
//! not part of the env's stable surface: a step loop never needs it.

pub mod bench_scene;

pub use crate::analytic::AnalyticCaster;
pub use crate::field::Field;
pub use crate::sensor::{Return, Sensor};
pub use crate::world::{World, arm_joint};

use crate::action::Action;
use crate::caster::CasterKind;
use crate::env::Env;
use crate::error::EnvError;

/// The env's rapier world, for inspecting or drawing it. In kinematic mode its broad phase may
/// lag the last step: cast through [`queried_world`].
pub fn world(env: &Env) -> &World {
    &env.world
}

/// The env's rapier world with its broad phase refitted to the last step
/// ([`World::refresh_queries`]): what rapier's own queries ([`World::cast_ray`]) need in
/// kinematic mode.
pub fn queried_world(env: &mut Env) -> &World {
    env.world.refresh_queries();
    &env.world
}

/// The sensors' link-frame geometry, in reading order.
pub fn sensors(env: &Env) -> &[Sensor] {
    &env.sensors
}

/// The noise-free nearest return of every sensor against the world as of the last physics
/// step, cast with `caster` (whatever the config says), into `out` (one entry per sensor,
/// resized to fit). For benchmarks and for checking the casters against each other.
pub fn scan(env: &mut Env, caster: CasterKind, out: &mut Vec<Option<Return>>) {
    out.resize(env.sensors.len(), None);
    if caster == CasterKind::Rapier {
        env.world.refresh_queries();
    }
    let poses = env.world.link_poses();
    let max = env.config().sensors.max_range;
    env.caster
        .scan(caster, &env.world, &env.sensors, &poses, max, |i, r| {
            out[i] = r
        });
}

/// The analytic caster with the world's colliders gathered as of the last physics step, and
/// that world, for casting arbitrary rays ([`AnalyticCaster::cast_ray`], which casts through
/// the world's rapier queries when the scene holds a shape the caster does not know: those
/// queries are brought up to date here for it).
pub fn analytic_caster(env: &mut Env) -> (&AnalyticCaster, &World) {
    env.caster.analytic.gather(&env.world);
    if !env.caster.analytic.supports_scene() {
        env.world.refresh_queries();
    }
    (&env.caster.analytic, &env.world)
}

/// Advances one sensor period like [`Env::step`] — targets, walk, physics — but casts no rays
/// and leaves the observation and ground truth as they were. For benchmarks that time the
/// physics alone; the episode's step count does not advance.
pub fn advance_blind(env: &mut Env, action: &Action) -> Result<(), EnvError> {
    env.apply_action(action)?;
    env.advance_physics();
    Ok(())
}
