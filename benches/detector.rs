//! Detector benchmarks: inference at batch 1 (`Detector::predict`) and over three episodes
//! (`Detector::predict_dataset`, throughput per frame with a return), and training throughput
//! (samples/s of forward + backward + Nesterov SGD) of the default residual network. The
//! readings are classed by the robot's own twin, as in the pipeline: "with a return" means a
//! reading classed as the person.
use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use insideout::env::{EnvConfig, Twin, TwinConfig};
use insideout::learn::{
    CircleFitConfig, Classed, Dataset, Detector, DetectorKind, SplitConfig, TrainConfig,
};

fn bench(c: &mut Criterion) {
    let mut cfg = EnvConfig::default();
    cfg.episode.max_steps = 400;
    let data = Dataset::generate(&cfg, 6, 0, 0, |_, _| {}).expect("generate");
    let s = data.split(&SplitConfig::default()).expect("split");
    let one_epoch = TrainConfig {
        epochs: 1,
        ..TrainConfig::default()
    };
    let twin = Twin::of_env(&cfg, &TwinConfig::default()).expect("twin");
    let (lt, lv) = (
        s.train.associate(&twin).expect("associate"),
        s.val.associate(&twin).expect("associate"),
    );
    let train = Classed::new(&s.train, &lt).expect("classes");
    let val = Classed::new(&s.val, &lv).expect("classes");
    let det = Detector::train(
        DetectorKind::BEST,
        &CircleFitConfig::default(),
        train,
        val,
        &one_epoch,
        0,
    )
    .expect("train");
    let i = (0..s.train.len())
        .find(|&i| train.sees_person(i))
        .expect("a frame with a return classed as the person");
    let (obs, labels) = (s.train.observation(i), train.frame(i));
    let mut g = c.benchmark_group("detector");
    g.throughput(Throughput::Elements(1));
    g.bench_function("predict_batch1_residual", |b| {
        b.iter(|| det.predict(&obs, labels))
    });
    let circle = Detector::train(
        DetectorKind::CircleFit,
        &CircleFitConfig::default(),
        train,
        val,
        &one_epoch,
        0,
    )
    .expect("circle fit");
    g.bench_function("predict_batch1_circle_fit", |b| {
        b.iter(|| circle.predict(&obs, labels))
    });
    let ids: Vec<u32> = s.train.episode_ids();
    let batch = s.train.select(&ids[..3]);
    let lb = batch.associate(&twin).expect("associate");
    let batch = Classed::new(&batch, &lb).expect("classes");
    let with_returns = (0..batch.data().len())
        .filter(|&i| batch.sees_person(i))
        .count();
    g.throughput(Throughput::Elements(with_returns as u64));
    g.bench_function("predict_dataset_3_episodes_residual", |b| {
        b.iter(|| det.predict_dataset(batch).expect("predict"))
    });
    g.sample_size(10);
    // One training row per frame with a reading classed as the person.
    let rows = (0..s.train.len()).filter(|&i| train.sees_person(i)).count();
    g.throughput(Throughput::Elements(rows as u64));
    g.bench_function("train_epoch_residual", |b| {
        b.iter(|| {
            Detector::train(
                DetectorKind::BEST,
                &CircleFitConfig::default(),
                train,
                val,
                &one_epoch,
                0,
            )
            .expect("train")
        })
    });
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
