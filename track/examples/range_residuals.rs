//! Diagnostic: is the beam model biased? On env frames of a person of known radius, (1) the
//! human returns' measured range minus the model's expected range at the true position and
//! radius, and (2) the body radius that maximises the frames' summed likelihood at the true
//! position (all readings, and human returns only), for the exact and the continuous cone.
//! A diagnostic of the beam model alone: the readings are classed by the truth labels
//! ([`insideout_env::Info::labels`]), not by an association.
//!
//! `HUMAN_BODY_RADIUS=0.25 cargo run --release -p insideout-track --example range_residuals -- [frames]`

use insideout_env::{Action, Env, EnvConfig, Label};
use insideout_track::{RayModel, RayPfConfig};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let frames: usize = std::env::args().nth(1).map_or(Ok(3000), |s| s.parse())?;
    let mut cfg = EnvConfig::default();
    if let Some(r) = std::env::var("HUMAN_BODY_RADIUS")
        .ok()
        .and_then(|v| v.parse().ok())
    {
        cfg.human.body.radius = r;
    }
    let radius = cfg.human.body.radius;
    let mut env = Env::new(cfg)?;
    let grid: Vec<f32> = (0..=20).map(|k| 0.13 + 0.007 * k as f32).collect();
    for (name, c) in [
        ("exact", RayPfConfig::exact_cone()),
        ("wedge", RayPfConfig::continuous_cone()),
    ] {
        let model = RayModel::new(c.model, env.sensor_layout())?;
        env.reset(Some(1000));
        let (mut n, mut s1, mut s2, mut misses) = (0usize, 0.0f64, 0.0f64, 0usize);
        let (mut all, mut humans) = (vec![0.0f64; grid.len()], vec![0.0f64; grid.len()]);
        for _ in 0..frames {
            let step = env.step(&Action::Auto)?;
            if step.truncated {
                env.reset(None);
            }
            let h = step.info.human;
            let readings = &step.observation.readings;
            let labels = &step.info.labels;
            if step.info.human_returns() > 0 {
                // The same frame with every non-human reading made a dropout (no evidence).
                let only: Vec<Label> = labels
                    .iter()
                    .map(|&l| match l {
                        Label::Human => l,
                        _ => Label::Dropout,
                    })
                    .collect();
                for (k, &rad) in grid.iter().enumerate() {
                    all[k] += model.log_likelihood(readings, labels, h.x, h.y, rad)? as f64;
                    humans[k] += model.log_likelihood(readings, &only, h.x, h.y, rad)? as f64;
                }
            }
            let person = readings.iter().zip(labels).enumerate();
            for (i, (r, _)) in person.filter(|(_, (_, l))| **l == Label::Human) {
                let Some((t, miss)) = model.expected_range(i, r, h.x, h.y, radius) else {
                    continue;
                };
                if miss > 0.0 {
                    misses += 1;
                    continue;
                }
                let e = (r.distance - t) as f64;
                s1 += e;
                s2 += e * e;
                n += 1;
            }
        }
        let best = |t: &[f64]| {
            let k = (0..t.len())
                .max_by(|&a, &b| t[a].total_cmp(&t[b]))
                .unwrap_or(0);
            grid[k]
        };
        let m = s1 / n.max(1) as f64;
        println!(
            "{name}: person radius {radius}; {n} human returns, measured - expected range {m:.4} ± {:.4} m, \
             {misses} outside the modelled cone; most likely radius at the truth {:.3} (all readings), {:.3} (human returns only)",
            (s2 / n.max(1) as f64 - m * m).max(0.0).sqrt(),
            best(&all),
            best(&humans)
        );
    }
    Ok(())
}
