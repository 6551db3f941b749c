//! Ray casting against the scene (floor, base, six link capsules, the person), single thread:
//! one ray, a full scan of the 48 sensors with one ray each, and a scan with the 9-ray cone
//! model, through the analytic caster and through rapier's query pipeline (the reference).
//! Throughput is in rays.
//!
//! `cargo bench --bench raycast`

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use insideout::env::CasterKind;
use insideout::env::low_level::{self, bench_scene::mid_episode};
use insideout::env::prelude::*;
use insideout::env::rapier3d::prelude::Vector;

/// A mid-episode env whose sensors cast `rays` rays each (the default, analytic caster).
fn env_with(rays: usize) -> Env {
    mid_episode(rays, CasterKind::Analytic).expect("the default scene steps")
}

fn one_ray(c: &mut Criterion) {
    let mut env = env_with(1);
    let max = env.config().sensors.max_range;
    // The centre ray of every sensor in turn, so hits and misses mix as in a scan.
    let rays: Vec<(Vector, Vector, usize)> = env
        .observation()
        .readings
        .iter()
        .zip(low_level::sensors(&env))
        .map(|(r, s)| (r.origin.into(), r.direction.into(), s.link))
        .collect();
    let mut g = c.benchmark_group("raycast/one_ray");
    g.throughput(Throughput::Elements(1));
    let mut k = 0;
    g.bench_function("rapier", |b| {
        b.iter(|| {
            let (o, d, link) = rays[k % rays.len()];
            k += 1;
            low_level::world(&env).cast_ray(o, d, link, max)
        })
    });
    let caster = low_level::analytic_caster(&mut env).0.clone();
    g.bench_function("analytic", |b| {
        b.iter(|| {
            let (o, d, link) = rays[k % rays.len()];
            k += 1;
            caster.cast_ray(low_level::world(&env), o, d, link, max)
        })
    });
    // A query batch of one ray: the caster gathers the scene for it.
    g.bench_function("analytic_with_gather", |b| {
        b.iter(|| {
            let (o, d, link) = rays[k % rays.len()];
            k += 1;
            let (caster, world) = low_level::analytic_caster(&mut env);
            caster.cast_ray(world, o, d, link, max)
        })
    });
    g.finish();
}

fn scans(c: &mut Criterion) {
    for rays in [1, 9] {
        let mut env = env_with(rays);
        let n = (low_level::sensors(&env).len() * rays) as u64;
        let mut g = c.benchmark_group(format!("raycast/scan_48x{rays}"));
        g.throughput(Throughput::Elements(n));
        let mut out = Vec::new();
        for caster in [CasterKind::Analytic, CasterKind::Rapier] {
            let name = format!("{caster:?}").to_lowercase();
            g.bench_function(name, |b| {
                b.iter(|| low_level::scan(&mut env, caster, &mut out))
            });
        }
        g.finish();
    }
}

criterion_group!(benches, one_ray, scans);
criterion_main!(benches);
