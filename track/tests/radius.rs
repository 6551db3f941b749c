//! The ray filter learns the person's body radius from the readings: on synthetic frames of
//! thin and broad persons its estimate converges to the truth, starting from the prior's
//! middle.

mod synthetic;

use insideout_env::Room;
use insideout_track::prelude::*;
use synthetic::{DT, Frame, layout, ring_at, walk};

/// Readings from two rings at different heights and places, so the person is seen from two
/// sides as an arm's rings see it from several links; classed by the synthetic truth.
fn frame(p: [f32; 4], radius: f32) -> Frame {
    let mut r = ring_at([0.0, 0.0], 1.0, 0.0, p[0], p[1], radius);
    r.extend(ring_at([0.3, -0.3], 1.3, 0.2, p[0], p[1], radius));
    r
}

fn estimate_radius(truth: f32, cfg: RayPfConfig, seed: u64) -> (f32, f32) {
    let path = walk(seed, 1500, 1.0, 1.0);
    let mut f = RayParticleFilter::new(cfg, Room::default(), &layout(2), seed).unwrap();
    let (mut sum, mut n) = (0.0, 0);
    for (k, p) in path.iter().enumerate() {
        let readings = frame(*p, truth);
        f.step(&readings.input(DT)).unwrap();
        if k >= 1000 {
            sum += f.body_radius();
            n += 1;
        }
    }
    (f.body_radius(), sum / n as f32)
}

#[test]
fn radius_converges_to_thin_and_broad_persons() {
    // Exact cone (it knows how these readings were made, so an error is the filter's, not the
    // model's): measured within 0.006 m of the truth over the last 500 of 1500 frames.
    for truth in [0.16f32, 0.24] {
        for seed in [3, 4] {
            let (last, mean) = estimate_radius(truth, RayPfConfig::exact_cone(), seed);
            assert!(
                (mean - truth).abs() < 0.012 && (last - truth).abs() < 0.02,
                "truth {truth}, seed {seed}: mean {mean}, last {last}"
            );
        }
    }
    // The continuous cone does not know the 9 sampled rays and reads a radius biased toward
    // its negative evidence, but it still tells a thin person from a broad one.
    let thin = estimate_radius(0.16, RayPfConfig::continuous_cone(), 3).1;
    let broad = estimate_radius(0.24, RayPfConfig::continuous_cone(), 3).1;
    assert!(broad - thin > 0.04, "thin {thin}, broad {broad}");
}
