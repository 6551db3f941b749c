//! Ray-cast throughput as a user would measure it: rays per second for query batches of 1, 48
//! (a scan, one ray per sensor) and 48 × 9 (a scan with the cone model) rays, through the
//! analytic caster (the default) and rapier's query pipeline, on 1 and 2 threads. A batch
//! includes its set-up: gathering the scene (analytic) or building the query pipeline (rapier).
//!
//! `cargo run --release --example raycast_throughput [-- SECONDS]` (default 1 s a figure)

use std::time::{Duration, Instant};

use insideout::env::CasterKind;
use insideout::env::low_level::{self, bench_scene::mid_episode};
use insideout::env::prelude::*;

/// Rays per second of batches of `batch` rays (1, 48 or 432) on one thread for `secs`.
fn rays_per_s(batch: usize, caster: CasterKind, secs: f64) -> Result<f64, String> {
    let rays = if batch == 48 * 9 { 9 } else { 1 };
    let mut env = mid_episode(rays, caster).map_err(|e| e.to_string())?;
    let max = env.config().sensors.max_range;
    let (o, d) = {
        let r = &env.observation().readings[0];
        (r.origin.into(), r.direction.into())
    };
    let link = low_level::sensors(&env)[0].link;
    let mut out = Vec::new();
    let mut run = |env: &mut Env| {
        if batch == 1 {
            match caster {
                CasterKind::Analytic => {
                    let (caster, world) = low_level::analytic_caster(env);
                    std::hint::black_box(caster.cast_ray(world, o, d, link, max));
                }
                CasterKind::Rapier => {
                    std::hint::black_box(low_level::world(env).cast_ray(o, d, link, max));
                }
            }
        } else {
            low_level::scan(env, caster, &mut out);
        }
    };
    for _ in 0..100 {
        run(&mut env);
    }
    let start = Instant::now();
    let mut n = 0u64;
    while start.elapsed() < Duration::from_secs_f64(secs) {
        for _ in 0..256 {
            run(&mut env);
        }
        n += 256;
    }
    Ok((n * batch as u64) as f64 / start.elapsed().as_secs_f64())
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let secs: f64 = match std::env::args().nth(1) {
        Some(s) => s
            .parse()
            .map_err(|_| format!("SECONDS must be a number, got {s:?}"))?,
        None => 1.0,
    };
    println!(
        "{:<10} {:<9} {:>8} {:>16}",
        "caster", "batch", "threads", "rays/s"
    );
    for caster in [CasterKind::Analytic, CasterKind::Rapier] {
        for batch in [1, 48, 48 * 9] {
            for threads in [1, 2] {
                // Each thread casts against its own env: the scene is per env, as in a VecEnv.
                let total: Result<f64, String> = std::thread::scope(|s| {
                    let handles: Vec<_> = (0..threads)
                        .map(|_| s.spawn(move || rays_per_s(batch, caster, secs)))
                        .collect();
                    handles
                        .into_iter()
                        .map(|h| h.join().map_err(|_| "a worker panicked".to_string())?)
                        .sum()
                });
                let name = format!("{caster:?}").to_lowercase();
                println!(
                    "{name:<10} {batch:<9} {threads:>8} {:>14.2} M",
                    total? / 1e6
                );
            }
        }
    }
    Ok(())
}
