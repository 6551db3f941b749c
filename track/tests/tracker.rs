//! The three trackers behind the one trait: boxed and stepped in a loop they do exactly what
//! they do when called directly, and `reset(seed)` replays a run.

mod synthetic;

use insideout_env::Room;
use insideout_track::prelude::*;
use rand::SeedableRng;
use rand::rngs::StdRng;
use synthetic::{DT, Frame, layout, noisy, ring_readings, walk};

/// 300 frames of a walk: a noisy detection in 3 frames of 4, the ring's readings (classed by
/// the synthetic truth) on every frame.
fn frames() -> Vec<(Option<[f32; 2]>, Frame)> {
    let mut rng = StdRng::seed_from_u64(5);
    walk(5, 300, 1.0, 1.0)
        .iter()
        .enumerate()
        .map(|(k, p)| {
            let z = (k % 4 != 3).then(|| noisy(*p, 0.05, &mut rng));
            (z, ring_readings([0.0, 0.0], 1.0, p[0], p[1]))
        })
        .collect()
}

fn trackers(seed: u64) -> (ParticleFilter, KalmanFilter, RayParticleFilter) {
    let room = Room::default();
    (
        ParticleFilter::new(PfConfig::default(), room, seed).unwrap(),
        KalmanFilter::new(KfConfig::default(), room).unwrap(),
        RayParticleFilter::new(RayPfConfig::default(), room, &layout(1), seed + 1).unwrap(),
    )
}

#[test]
fn boxed_trackers_match_direct_calls() {
    let (mut pf, mut kf, mut ray) = trackers(7);
    let (a, b, c) = trackers(7);
    let mut boxed: Vec<(&str, Box<dyn Tracker>)> = vec![
        ("pf", Box::new(a)),
        ("kf", Box::new(b)),
        ("ray", Box::new(c)),
    ];
    let mut locked_at = [None; 3];
    for (k, (z, readings)) in frames().iter().enumerate() {
        let frame = FrameInput {
            dt: DT,
            detection: *z,
            readings: &readings.readings,
            labels: &readings.labels,
        };
        let direct = [
            pf.step(&frame).unwrap(),
            kf.step(&frame).unwrap(),
            ray.step(&frame).unwrap(),
        ];
        let want = [pf.estimate(), kf.estimate(), ray.estimate()];
        for (i, (name, t)) in boxed.iter_mut().enumerate() {
            assert_eq!(t.step(&frame).unwrap(), direct[i], "{name} at frame {k}");
            assert_eq!(t.estimate(), want[i], "{name} at frame {k}");
            if t.is_locked() && locked_at[i].is_none() {
                locked_at[i] = Some(k);
            }
        }
    }
    // Each tracker used its own part of the frame: the position trackers lock on the first
    // detection (frame 0), the ray filter on the first frame whose readings see the person.
    assert_eq!(locked_at[0], Some(0));
    assert_eq!(locked_at[1], Some(0));
    assert!(locked_at[2].is_some());
    let stats: Vec<_> = boxed.iter().map(|(_, t)| t.stats()).collect();
    assert_eq!(stats[0], pf.stats());
    assert_eq!(stats[2], ray.stats());
    // 300 frames, 75 without a detection.
    assert_eq!(stats[1].predicted, 75);
    assert_eq!(stats[1].corrected + stats[1].reinitialised, 225);
}

#[test]
fn reset_replays_the_run_and_a_new_seed_changes_it() {
    let frames = frames();
    let run = |t: &mut dyn Tracker| -> Vec<Estimate> {
        frames
            .iter()
            .take(120)
            .map(|(z, r)| {
                t.step(&FrameInput {
                    dt: DT,
                    detection: *z,
                    readings: &r.readings,
                    labels: &r.labels,
                })
                .unwrap();
                t.estimate()
            })
            .collect()
    };
    let (pf, kf, ray) = trackers(11);
    let mut all: Vec<Box<dyn Tracker>> = vec![Box::new(pf), Box::new(kf), Box::new(ray)];
    for (i, t) in all.iter_mut().enumerate() {
        t.reset(21);
        let first = run(t.as_mut());
        t.reset(21);
        assert!(!t.is_locked(), "tracker {i}");
        assert_eq!(t.stats(), FilterStats::default(), "tracker {i}");
        assert!(
            run(t.as_mut()) == first,
            "tracker {i}: reset(21) replays the run"
        );
        t.reset(22);
        let other = run(t.as_mut());
        if i == 1 {
            assert!(other == first, "the Kalman filter has no randomness");
        } else {
            assert!(other != first, "tracker {i}: a new seed, a new run");
        }
    }
    // A fresh filter seeded with 21 runs as a reset one does.
    let (mut fresh, _, _) = trackers(21);
    let mut reset = trackers(3).0;
    reset.reset(21);
    assert!(run(&mut fresh) == run(&mut reset));
}

#[test]
fn errors_leave_the_tracker_unchanged() {
    let (pf, kf, ray) = trackers(3);
    let readings = ring_readings([0.0, 0.0], 1.0, 1.2, 0.4);
    for mut t in [
        Box::new(pf) as Box<dyn Tracker>,
        Box::new(kf),
        Box::new(ray),
    ] {
        let good = FrameInput {
            dt: DT,
            detection: Some([1.2, 0.4]),
            readings: &readings.readings,
            labels: &readings.labels,
        };
        t.step(&good).unwrap();
        let before = (t.estimate(), t.stats());
        let bad_dt = FrameInput { dt: -0.1, ..good };
        assert_eq!(t.step(&bad_dt), Err(TrackError::InvalidTimeStep(-0.1)));
        assert_eq!((t.estimate(), t.stats()), before);
    }
    // The ray filter checks the readings against its layout.
    let (_, _, mut ray) = trackers(3);
    let short = FrameInput::readings(DT, &readings.readings[..15], &readings.labels[..15]);
    assert_eq!(
        ray.step(&short),
        Err(TrackError::ReadingCount {
            expected: 16,
            got: 15
        })
    );
    assert_eq!(ray.stats(), FilterStats::default());
    // And one class per reading.
    let unclassed = FrameInput::readings(DT, &readings.readings, &readings.labels[..15]);
    assert_eq!(
        ray.step(&unclassed),
        Err(TrackError::ReadingCount {
            expected: 16,
            got: 15
        })
    );
    assert_eq!(ray.stats(), FilterStats::default());
    // No readings at all: a predict-only frame.
    assert_eq!(
        ray.step(&FrameInput::readings(DT, &[], &[])).unwrap(),
        Update::Predicted
    );
}
