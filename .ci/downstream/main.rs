//! A user's crate outside the workspace (built by `.ci/run`, see `.ci/downstream.sh`): the
//! README's step loop on `insideout-env`, plus the facade's ray particle filter fed by the
//! robot's own association, for 1,000 steps. It exits non-zero when what it measures is not
//! what the env promises.

use insideout::paper::{PaperConfig, tracker_room};
use insideout::track::{FrameInput, RayParticleFilter, Tracker};
use insideout_env::prelude::*;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let cfg = EnvConfig::default();
    // The robot's own association: its arm's geometry, its cell map, its sensors' noise model.
    let twin = Twin::of_env(&cfg, &TwinConfig::default())?;
    let mut assoc = Association::default();
    let paper = PaperConfig::default();
    let mut ray_pf = RayParticleFilter::new(
        paper.ray_pf.clone(),
        tracker_room(&paper),
        &cfg.sensors.layout(),
        7,
    )?;
    let dt = cfg.physics.sensor_period;
    let mut env = Env::new(cfg)?;
    env.reset(Some(42));
    let mut step = Step::default();
    let (mut seen, mut truly, mut both, mut resets) = (0u64, 0u64, 0u64, 0u64);
    let (mut sq, mut scored) = (0.0f64, 0u64);
    for i in 0..1000 {
        env.step_into(&Action::Auto, &mut step)?;
        twin.associate(&step.observation, &mut assoc)?;
        seen += assoc.person_returns() as u64;
        truly += step.info.human_returns() as u64;
        both += assoc
            .labels
            .iter()
            .zip(&step.info.labels)
            .filter(|(a, t)| **a == Label::Human && **t == Label::Human)
            .count() as u64;
        let frame = FrameInput::readings(dt, &step.observation.readings, &assoc.labels);
        ray_pf.step(&frame)?;
        let (p, h) = (ray_pf.estimate().position(), step.info.human);
        if !p.iter().all(|v| v.is_finite()) || !step.reward.is_finite() {
            return Err(format!("step {i}: estimate {p:?}, separation {}", step.reward).into());
        }
        if i >= 500 {
            sq += ((p[0] - h.x).powi(2) + (p[1] - h.y).powi(2)) as f64;
            scored += 1;
        }
        if step.terminated || step.truncated {
            env.reset(None);
            ray_pf.reset(resets);
            resets += 1;
        }
    }
    let precision = both as f64 / seen.max(1) as f64;
    let recall = both as f64 / truly.max(1) as f64;
    let rmse = (sq / scored.max(1) as f64).sqrt();
    println!(
        "downstream: 1000 steps, {truly} person returns, twin precision {precision:.4} recall \
         {recall:.4}, ray_pf RMSE {rmse:.3} m over steps 500..1000"
    );
    // Bounds: the paper run's held-out twin figures (precision 0.9996, recall 0.948) and ray_pf
    // (0.10 m) with room for one short episode.
    if truly < 100 || precision < 0.99 || recall < 0.85 || rmse > 0.3 {
        return Err("downstream check failed (bounds: >= 100 person returns, precision >= 0.99, \
                    recall >= 0.85, ray_pf RMSE <= 0.3 m)"
            .into());
    }
    Ok(())
}
