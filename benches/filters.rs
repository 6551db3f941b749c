//! Filter update costs: the particle filter at 10^3..10^6 particles (throughput in
//! particle-updates per second; targets < 20 us at 10^3, >= 100 M/s at 10^6 on 2 threads),
//! the same with the random-turn motion model, the Kalman filter, and the ray particle filter
//! at 1,000 particles with 48 readings (an env frame with a human return, classed by the
//! robot's own twin as in the pipeline), exact cone rays and the continuous-cone wedge.
use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use insideout::env::{Action, Association, Env, EnvConfig, Room, Twin, TwinConfig};
use insideout::track::RandomTurn;
use insideout::track::prelude::*;

/// A detection-only frame at `z`.
fn at(z: [f32; 2]) -> FrameInput<'static> {
    FrameInput::detection(0.03, Some(z))
}

fn pf_group(c: &mut Criterion, group: &str, motion: MotionModel, sizes: &[usize]) {
    let mut g = c.benchmark_group(group);
    for &n in sizes {
        let mut cfg = PfConfig {
            motion,
            ..PfConfig::default()
        };
        cfg.cloud.num_particles = n;
        let mut pf = ParticleFilter::new(cfg, Room::default(), 1).unwrap();
        pf.step(&at([1.0, 1.0])).unwrap();
        g.throughput(Throughput::Elements(n as u64));
        if n >= 100_000 {
            g.sample_size(10);
        }
        let mut k = 0u32;
        g.bench_function(format!("{n}"), |b| {
            b.iter(|| {
                k += 1;
                pf.step(&at([1.0 + 0.01 * (k % 50) as f32, 1.0])).unwrap()
            })
        });
    }
    g.finish();
}

fn bench(c: &mut Criterion) {
    pf_group(
        c,
        "pf_update",
        PfConfig::default().motion,
        &[1_000, 10_000, 100_000, 1_000_000],
    );
    pf_group(
        c,
        "pf_random_turn_update",
        MotionModel::RandomTurn(RandomTurn::default()),
        &[1_000, 1_000_000],
    );

    let mut kf = KalmanFilter::new(KfConfig::default(), Room::default()).unwrap();
    c.bench_function("kf_update", |b| {
        b.iter(|| kf.step(&at([1.0, 1.0])).unwrap())
    });

    let env_cfg = EnvConfig::default();
    let twin = Twin::of_env(&env_cfg, &TwinConfig::default()).unwrap();
    let mut env = Env::new(env_cfg).unwrap();
    env.reset(Some(3));
    let mut a = Association::default();
    let readings = (0..2000)
        .map(|_| env.step(&Action::Auto).unwrap())
        .find(|s| {
            twin.associate(&s.observation, &mut a).unwrap();
            s.info.human_returns() > 0 && a.person_returns() > 0
        })
        .expect("a frame with a human return")
        .observation
        .readings;
    let layout = env.sensor_layout().clone();
    let frame = FrameInput::readings(0.03, &readings, &a.labels);
    let mut g = c.benchmark_group("ray_pf_update");
    g.throughput(Throughput::Elements(1000));
    for (name, cfg) in [
        ("1000x48_cone_rays", RayPfConfig::exact_cone()),
        ("1000x48_wedge", RayPfConfig::continuous_cone()),
    ] {
        let mut ray = RayParticleFilter::new(cfg, Room::default(), &layout, 2).unwrap();
        ray.step(&frame).unwrap();
        g.bench_function(name, |b| b.iter(|| ray.step(&frame).unwrap()));
    }
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
