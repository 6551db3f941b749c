//! Quick timings of one filter update (the numbers `benches/filters.rs` measures with
//! criterion, without building the facade): PF at 10^3..10^6 particles, KF, and the ray PF at
//! 1,000 particles on one env frame of 48 readings with a human return (classed by the robot's
//! own [`Twin`], as in the pipeline, which sees the person there too), exact and continuous
//! cone.
//!
//! `cargo run --release -p insideout-track --example filter_timing`

use std::time::Instant;

use insideout_env::{Action, Association, Env, EnvConfig, Twin, TwinConfig};
use insideout_track::prelude::*;

fn time<F: FnMut()>(mut f: F, min_s: f64) -> f64 {
    for _ in 0..3 {
        f();
    }
    let (mut n, t0) = (0u64, Instant::now());
    while t0.elapsed().as_secs_f64() < min_s {
        f();
        n += 1;
    }
    t0.elapsed().as_secs_f64() / n as f64
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    println!("rayon threads: {}", rayon::current_num_threads());
    let env_cfg = EnvConfig::default();
    let room = env_cfg.room;
    for n in [1_000usize, 10_000, 100_000, 1_000_000] {
        let mut cfg = PfConfig::default();
        cfg.cloud.num_particles = n;
        let mut pf = ParticleFilter::new(cfg, room, 1)?;
        pf.step(&FrameInput::detection(0.03, Some([1.0, 1.0])))?;
        let mut k = 0u32;
        let t = time(
            || {
                k += 1;
                let z = [1.0 + 0.01 * (k % 50) as f32, 1.0];
                pf.step(&FrameInput::detection(0.03, Some(z))).unwrap();
            },
            1.0,
        );
        println!(
            "pf  N={n:>8}: {:>10.2} us/update  {:>7.1} M particle-updates/s",
            t * 1e6,
            n as f64 / t / 1e6
        );
    }
    let mut kf = KalmanFilter::new(KfConfig::default(), room)?;
    let t = time(
        || {
            kf.step(&FrameInput::detection(0.03, Some([1.0, 1.0])))
                .unwrap();
        },
        0.5,
    );
    println!("kf: {:.3} us/update", t * 1e6);
    let twin = Twin::of_env(&env_cfg, &TwinConfig::default())?;
    let mut env = Env::new(env_cfg)?;
    env.reset(Some(3));
    let (mut frame, mut a) = (None, Association::default());
    for _ in 0..2000 {
        let s = env.step(&Action::Auto)?;
        twin.associate(&s.observation, &mut a)?;
        if s.info.human_returns() > 0 && a.person_returns() > 0 {
            frame = Some((s.observation.readings.clone(), a.labels.clone()));
            break;
        }
    }
    let (readings, labels) = frame.ok_or("no frame with a human return")?;
    for (name, cfg) in [
        ("exact", RayPfConfig::exact_cone()),
        ("wedge", RayPfConfig::continuous_cone()),
    ] {
        let mut ray = RayParticleFilter::new(cfg, room, env.sensor_layout(), 1)?;
        let frame = FrameInput::readings(0.03, &readings, &labels);
        ray.step(&frame)?;
        let t = time(
            || {
                ray.step(&frame).unwrap();
            },
            1.0,
        );
        println!(
            "ray pf {name} N=1000, {} readings: {:.1} us/update",
            readings.len(),
            t * 1e6
        );
    }
    Ok(())
}
