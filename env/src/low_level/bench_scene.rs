//! The scenes every throughput measurement uses (the `insideout bench` command, the criterion
//! benches, the raycast example), defined once so their figures measure the same work.

use crate::action::Action;
use crate::caster::CasterKind;
use crate::config::EnvConfig;
use crate::env::Env;
use crate::error::EnvError;

/// The MuJoCo anchor's job: one env step is one 2 ms physics step with 48 single rays cast
/// after it, by `caster`, in an episode that never truncates. A frame of one physics step
/// has no room for the robot's 8 ms override delay (nothing here overrides the speed), so the
/// delay is 0. The anchor casts exactly those 48 rays: no floor ray
/// ([`crate::TofConfig::floor_ray`]).
pub fn per_physics_step(caster: CasterKind) -> EnvConfig {
    let mut cfg = EnvConfig::default();
    cfg.physics.sensor_period = cfg.physics.dt;
    cfg.robot.override_delay = 0.0;
    cfg.sensors.rays_per_sensor = 1;
    cfg.sensors.floor_ray = false;
    cfg.sensors.caster = caster;
    cfg.episode.max_steps = u32::MAX;
    cfg
}

/// The default scene with `rays` rays per sensor cast by `caster`, reset with seed 7 and
/// stepped 20 times so the arm and the person are mid-motion.
pub fn mid_episode(rays: usize, caster: CasterKind) -> Result<Env, EnvError> {
    let mut cfg = EnvConfig::default();
    cfg.sensors.rays_per_sensor = rays;
    cfg.sensors.caster = caster;
    let mut env = Env::new(cfg)?;
    env.reset(Some(7));
    for _ in 0..20 {
        env.step(&Action::Auto)?;
    }
    Ok(env)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_per_physics_step_scene_is_a_valid_env() {
        // Its 2 ms frame once held the default 8 ms override delay, which `validate` rejects:
        // `insideout bench` failed on it.
        for caster in [CasterKind::Analytic, CasterKind::Rapier] {
            let cfg = per_physics_step(caster);
            assert_eq!(cfg.physics.sensor_period, cfg.physics.dt);
            Env::new(cfg).unwrap();
        }
    }
}
