//! The trackers the paper experiment compares, by name. Adding one is one line here.

use insideout_env::{Body, Footprints, Room, SensorLayout};
use insideout_track::{KalmanFilter, ParticleFilter, RayParticleFilter, RayPfConfig, Tracker};

use super::config::PaperConfig;
use crate::error::Result;

/// The floor a tracker assumes the person can stand on: the cell's fence (`cfg.env.room.half`,
/// what the robot's integrator enters) and, around the base, only the arm's own volume — the
/// base cylinder plus the smallest body radius of the trackers' prior. Not the simulated
/// walker's 0.6 m keep-out disc, which is a fact of the simulator's walk, not of the cell.
pub fn tracker_room(cfg: &PaperConfig) -> Room {
    Room {
        half: cfg.env.room.half,
        keep_out: cfg.env.robot.base_radius + cfg.ray_pf.model.body.radius_min,
    }
}

/// The trackers compared, in table order, named, for the cell of `cfg` ([`tracker_room`]) and the
/// robot's `layout`; each owns a generator seeded from `seed`:
/// - `pf`: the paper's particle filter on the detector's output;
/// - `kf`: a constant-velocity Kalman filter on the same;
/// - `ray_pf`: the particle filter on the raw rays with a continuous-cone sensor model (what a
///   real VL53L0X allows);
/// - `ray_pf_exact`: the same filter given the simulator's exact 9-ray cone pattern (a
///   model-matched upper bound that would not transfer to a real sensor).
pub fn build_trackers(
    cfg: &PaperConfig,
    layout: &SensorLayout,
    seed: u64,
) -> Result<Vec<(&'static str, Box<dyn Tracker>)>> {
    let room = tracker_room(cfg);
    let human = &cfg.env.human;
    let m = cfg.matched_priors;
    let pf = if m {
        cfg.pf.clone().matched(human)
    } else {
        cfg.pf.clone()
    };
    let kf = if m {
        cfg.kf.clone().matched(human)
    } else {
        cfg.kf.clone()
    };
    let ray = |c: &RayPfConfig| {
        if m {
            c.clone().matched(human)
        } else {
            c.clone()
        }
    };
    let s = |k: u64| seed.wrapping_add(k);
    let exact = ray(&cfg.ray_pf_exact);
    let fixtures = if cfg.tracker_fixtures {
        tracker_fixtures(cfg)
    } else {
        Footprints::default()
    };
    let clear = |f: RayParticleFilter| f.with_fixtures(fixtures.clone());
    Ok(vec![
        (
            "pf",
            Box::new(ParticleFilter::new(pf, room, s(0))?.with_fixtures(fixtures.clone())),
        ),
        ("kf", Box::new(KalmanFilter::new(kf, room)?)),
        (
            "ray_pf",
            Box::new(clear(RayParticleFilter::new(
                ray(&cfg.ray_pf),
                room,
                layout,
                s(1),
            )?)),
        ),
        (
            "ray_pf_exact",
            Box::new(clear(RayParticleFilter::new(exact, room, layout, s(2))?)),
        ),
    ])
}

/// The cell's fixtures as the particle filters keep clear of them: the env's cell map (what
/// the robot's integrator entered, the map the twin ranges too), for the smallest body the
/// ray filter's prior allows (a slimmer person could stand nearer).
pub fn tracker_fixtures(cfg: &PaperConfig) -> Footprints {
    let b = &cfg.ray_pf.model.body;
    Footprints::new(
        &cfg.env.cell,
        &Body {
            radius: b.radius_min,
            height: b.height,
        },
    )
}
