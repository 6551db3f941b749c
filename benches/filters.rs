//! Filter update costs: the particle filter at 10^3..10^6 particles (throughput in
//! particle-updates per second; targets < 20 us at 10^3, >= 100 M/s at 10^6 on 2 threads),
//! the same with the random-turn motion model, the Kalman filter, and the ray particle filter
//! at 1,000 particles with 48 readings, exact cone rays and the floor-plane wedge.
use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use insideout::env::{Action, Env, EnvConfig};
use insideout::track::prelude::*;
use rand::SeedableRng;
use rand::rngs::StdRng;

fn bench(c: &mut Criterion) {
    let mut rng = StdRng::seed_from_u64(1);
    let mut g = c.benchmark_group("pf_update");
    for n in [1_000usize, 10_000, 100_000, 1_000_000] {
        let cfg = PfConfig {
            num_particles: n,
            ..PfConfig::default()
        };
        let mut pf = ParticleFilter::new(cfg, &mut rng).unwrap();
        pf.step(0.03, Some([1.0, 1.0]), &mut rng).unwrap();
        g.throughput(Throughput::Elements(n as u64));
        if n >= 100_000 {
            g.sample_size(10);
        }
        let mut k = 0u32;
        g.bench_function(format!("{n}"), |b| {
            b.iter(|| {
                k += 1;
                let z = [1.0 + 0.01 * (k % 50) as f32, 1.0];
                pf.step(0.03, Some(z), &mut rng).unwrap()
            })
        });
    }
    g.finish();

    let mut g = c.benchmark_group("pf_random_turn_update");
    for n in [1_000usize, 1_000_000] {
        let cfg = PfConfig {
            num_particles: n,
            random_turn: Some(RandomTurn::default()),
            ..PfConfig::default()
        };
        let mut pf = ParticleFilter::new(cfg, &mut rng).unwrap();
        pf.step(0.03, Some([1.0, 1.0]), &mut rng).unwrap();
        g.throughput(Throughput::Elements(n as u64));
        if n >= 100_000 {
            g.sample_size(10);
        }
        let mut k = 0u32;
        g.bench_function(format!("{n}"), |b| {
            b.iter(|| {
                k += 1;
                let z = [1.0 + 0.01 * (k % 50) as f32, 1.0];
                pf.step(0.03, Some(z), &mut rng).unwrap()
            })
        });
    }
    g.finish();

    let mut kf = KalmanFilter::new(KfConfig::default()).unwrap();
    c.bench_function("kf_update", |b| {
        b.iter(|| kf.step(0.03, Some([1.0, 1.0])).unwrap())
    });

    let env_cfg = EnvConfig::default();
    let mut env = Env::new(env_cfg.clone()).unwrap();
    env.reset(Some(3));
    let readings = (0..2000)
        .map(|_| env.step(&Action::Auto).unwrap().observation)
        .find(|o| o.human_returns() > 0)
        .expect("a frame with a human return")
        .readings;
    let mut g = c.benchmark_group("ray_pf_update");
    g.throughput(Throughput::Elements(1000));
    for (name, rays) in [
        ("1000x48_cone_rays", env_cfg.sensors.rays_per_sensor),
        ("1000x48_wedge", 0),
    ] {
        let mut cfg = RayPfConfig::for_env(&env_cfg.human, &env_cfg.sensors);
        cfg.model.rays_per_sensor = rays;
        let mut ray = RayParticleFilter::new(cfg, &mut rng).unwrap();
        ray.step(0.03, &readings, &mut rng).unwrap();
        g.bench_function(name, |b| {
            b.iter(|| ray.step(0.03, &readings, &mut rng).unwrap())
        });
    }
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
