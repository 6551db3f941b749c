//! Writes a synthetic multi-person sequence (four people, one who comes and goes; tracks with
//! noise, outliers, dropouts, new ids and an id swap; a false track now and then) with our
//! GOSPA of each frame and our CLEAR MOT totals, as JSON on stdout, for
//! `metrics_reference.py` to score with the reference implementations (Stone Soup 1.9.1's
//! GOSPAMetric, motmetrics 1.4.0) and compare:
//!
//! ```text
//! cargo run --release -p insideout-track --example metrics_reference > /tmp/metrics.json
//! python3 -m venv /tmp/mm && /tmp/mm/bin/pip install motmetrics==1.4.0 stonesoup==1.9.1
//! /tmp/mm/bin/python track/examples/metrics_reference.py /tmp/metrics.json
//! ```

use insideout_track::metrics::{ClearMot, gospa};

/// The CLEAR MOT match threshold (m) both sides use.
const THRESHOLD: f64 = 0.8;

fn main() {
    let mut z = 12345u64;
    let mut u = || {
        z = z
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (z >> 11) as f64 / (1u64 << 53) as f64
    };
    let mut mot = ClearMot::new(THRESHOLD).unwrap();
    let mut frames = Vec::new();
    let mut pos = [[0.0f64, 0.0], [1.5, 0.0], [0.0, 1.5], [1.0, 1.0]];
    let mut ids = [10u64, 20, 30, 40];
    let mut next_id = 100u64;
    for f in 0..400 {
        for p in pos.iter_mut() {
            p[0] += (u() - 0.5) * 0.2;
            p[1] += (u() - 0.5) * 0.2;
        }
        let present: Vec<usize> = (0..4).filter(|k| !(*k == 3 && (f / 50) % 2 == 1)).collect();
        let truth: Vec<(u64, [f64; 2])> = present.iter().map(|&k| (k as u64 + 1, pos[k])).collect();
        let mut tracks = Vec::new();
        for &k in &present {
            if u() < 0.1 {
                continue;
            }
            if u() < 0.02 {
                ids[k] = next_id;
                next_id += 1;
            }
            let s = if u() < 0.1 { 0.9 } else { 0.25 };
            tracks.push((
                ids[k],
                [pos[k][0] + (u() - 0.5) * s, pos[k][1] + (u() - 0.5) * s],
            ));
        }
        if u() < 0.15 {
            tracks.push((999, [u() * 3.0, u() * 3.0]));
        }
        if f % 97 == 5 {
            ids.swap(0, 1);
        }
        let t: Vec<[f64; 2]> = truth.iter().map(|x| x.1).collect();
        let e: Vec<[f64; 2]> = tracks.iter().map(|x| x.1).collect();
        let g = gospa(&t, &e, 1.0, 2.0).unwrap();
        mot.frame(&truth, &tracks).unwrap();
        let fmt = |v: &[(u64, [f64; 2])]| {
            v.iter()
                .map(|(i, p)| format!("[{i},{},{}]", p[0], p[1]))
                .collect::<Vec<_>>()
                .join(",")
        };
        frames.push(format!(
            "{{\"truth\":[{}],\"tracks\":[{}],\"gospa\":[{},{},{},{}]}}",
            fmt(&truth),
            fmt(&tracks),
            g.distance,
            g.localisation,
            g.missed,
            g.false_tracks
        ));
    }
    let s = mot.summary();
    println!(
        "{{\"threshold\":{THRESHOLD},\"frames\":[{}],\"mot\":{{\"mota\":{},\"motp\":{},\"switches\":{},\"misses\":{},\"fp\":{},\"matches\":{},\"objects\":{}}}}}",
        frames.join(","),
        s.mota,
        s.motp,
        s.switches,
        s.misses,
        s.false_positives,
        s.matches,
        s.objects
    );
}
