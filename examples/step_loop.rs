//! A plain `env.step()` loop: steps per second, and how often the person is seen — by the
//! robot's own association (its [`Twin`]: arm model, cell map, the sensors' noise) against the
//! simulator's truth labels (`info.labels`, which no real sensor reports).
//!
//! `cargo run --release --example step_loop [-- STEPS]`

use std::time::Instant;

use insideout::env::prelude::*;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let steps: u64 = match std::env::args().nth(1) {
        Some(s) => s
            .parse()
            .map_err(|_| format!("STEPS must be a whole number, got {s:?}"))?,
        None => 20_000,
    };
    let cfg = EnvConfig::default();
    let twin = Twin::of_env(&cfg, &TwinConfig::default())?;
    let mut assoc = Association::default();
    let mut env = Env::new(cfg)?;
    let mut step = Step::default();
    env.reset(Some(0));
    let (mut seen, mut human_returns, mut episodes) = (0u64, 0u64, 1u64);
    let (mut twin_returns, mut both) = (0u64, 0u64);
    let start = Instant::now();
    for _ in 0..steps {
        if env.is_done() {
            env.reset(None);
            episodes += 1;
        }
        env.step_into(&Action::Auto, &mut step)?;
        twin.associate(&step.observation, &mut assoc)?;
        let n = step.info.human_returns() as u64;
        human_returns += n;
        seen += (n > 0) as u64;
        twin_returns += assoc.person_returns() as u64;
        both += assoc
            .labels
            .iter()
            .zip(&step.info.labels)
            .filter(|(a, t)| **a == Label::Human && **t == Label::Human)
            .count() as u64;
    }
    let secs = start.elapsed().as_secs_f64();
    let cfg = env.config();
    let sim = steps as f64 * cfg.physics.sensor_period as f64;
    println!("{steps} env steps ({episodes} episodes, {sim:.0} s simulated) in {secs:.2} s");
    println!(
        "  {:.0} env steps/s, {:.0} physics steps/s, real-time factor {:.0}x",
        steps as f64 / secs,
        steps as f64 * cfg.physics.substeps() as f64 / secs,
        sim / secs
    );
    println!(
        "  steps with >= 1 human return: {:.1}%   human returns per step: {:.2} (of {} sensors, {} rays each)",
        100.0 * seen as f64 / steps as f64,
        human_returns as f64 / steps as f64,
        cfg.sensors.num_sensors(),
        cfg.sensors.rays_per_sensor
    );
    println!(
        "  the twin's person class: precision {:.4}, recall {:.4} against the truth labels",
        both as f64 / twin_returns.max(1) as f64,
        both as f64 / human_returns.max(1) as f64
    );
    Ok(())
}
