//! Diagnostic: on env frames with human returns, where does the ray model's likelihood peak
//! relative to the truth (grid search ±0.5 m, 1 cm, at the prior's middle radius)? Prints the
//! mean offset (bias) and RMSE, for the exact and the continuous cone. A diagnostic of the
//! beam model alone: the readings are classed by the truth labels
//! ([`insideout_env::Info::labels`]), not by an association.
//!
//! `cargo run --release -p insideout-track --example ray_peak -- [frames]`

use insideout_env::{Action, Env, EnvConfig};
use insideout_track::{RayModel, RayPfConfig};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let frames: usize = std::env::args().nth(1).map_or(Ok(300), |s| s.parse())?;
    let mut env = Env::new(EnvConfig::default())?;
    for (name, cfg) in [
        ("exact", RayPfConfig::exact_cone()),
        ("wedge", RayPfConfig::continuous_cone()),
    ] {
        let model = RayModel::new(cfg.model, env.sensor_layout())?;
        let radius = cfg.model.body.radius_mid();
        env.reset(Some(7));
        let (mut n, mut bx, mut by, mut s2, mut radial) = (0, 0.0f64, 0.0f64, 0.0f64, 0.0f64);
        while n < frames {
            let step = env.step(&Action::Auto)?;
            if step.info.human_returns() == 0 {
                continue;
            }
            let h = step.info.human;
            let mut best = (f32::NEG_INFINITY, 0.0, 0.0);
            for i in -50..=50 {
                for j in -50..=50 {
                    let (x, y) = (h.x + 0.01 * i as f32, h.y + 0.01 * j as f32);
                    let l = model.log_likelihood(
                        &step.observation.readings,
                        &step.info.labels,
                        x,
                        y,
                        radius,
                    )?;
                    if l > best.0 {
                        best = (l, x, y);
                    }
                }
            }
            let (ex, ey) = ((best.1 - h.x) as f64, (best.2 - h.y) as f64);
            let r = (h.x as f64).hypot(h.y as f64);
            radial += (ex * h.x as f64 + ey * h.y as f64) / r;
            bx += ex;
            by += ey;
            s2 += ex * ex + ey * ey;
            n += 1;
        }
        let n = n as f64;
        println!(
            "{name}: peak offset mean ({:.3}, {:.3}) m, radial (outward +) {:.3} m, rmse {:.3} m over {n} frames",
            bx / n,
            by / n,
            radial / n,
            (s2 / n).sqrt()
        );
    }
    Ok(())
}
