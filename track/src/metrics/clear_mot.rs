//! CLEAR MOT over a sequence of frames, matched as `motmetrics` matches (its
//! `MOTAccumulator.update`): a pair is a candidate when closer than the threshold; each truth
//! matched in the frame before keeps its track when that pair is still a candidate; the rest
//! are assigned by the Hungarian method, most pairs first, then the least summed distance; a
//! truth assigned a track other than the last it was ever matched to is an identity switch.

use std::collections::HashMap;

use serde::Serialize;

use super::assignment::assign;
use super::gospa::check_points;
use crate::TrackError;

/// The sequence's totals and its scores.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize)]
pub struct MotSummary {
    /// Frames scored.
    pub frames: usize,
    /// Truths over all frames (the people present, summed).
    pub objects: usize,
    /// Truth–track pairs matched, switches included.
    pub matches: usize,
    /// Truths no track matched.
    pub misses: usize,
    /// Tracks that matched no truth.
    pub false_positives: usize,
    /// Matches whose track is not the one the truth last had.
    pub switches: usize,
    /// `1 − (misses + false positives + switches) / objects` (1 when there are no objects and
    /// no errors).
    pub mota: f64,
    /// Mean distance of the matches (m); NaN with none.
    pub motp: f64,
}

/// The running CLEAR MOT state of one sequence.
#[derive(Clone, Debug)]
pub struct ClearMot {
    threshold: f64,
    /// Truth id → the track it was matched to last, ever.
    last: HashMap<u64, u64>,
    /// The pairs matched in the frame before.
    previous: HashMap<u64, u64>,
    distance_sum: f64,
    totals: MotSummary,
}

/// Identified floor points of one frame: `(id, [x, y])` (m).
pub type Objects<'a> = &'a [(u64, [f64; 2])];

impl ClearMot {
    /// A sequence scored with matches closer than `threshold` (m, in (0, 10]).
    ///
    /// # Errors
    /// [`TrackError::InvalidInput`] for a threshold out of range.
    pub fn new(threshold: f64) -> Result<ClearMot, TrackError> {
        if !(threshold > 0.0 && threshold <= 10.0) {
            return Err(TrackError::input(format!(
                "clear mot: threshold = {threshold} m, must be in (0, 10]"
            )));
        }
        Ok(ClearMot {
            threshold,
            last: HashMap::new(),
            previous: HashMap::new(),
            distance_sum: 0.0,
            totals: MotSummary::default(),
        })
    }

    /// Scores one frame: the people present (`truth`) and the tracks reported (`tracks`).
    ///
    /// # Errors
    /// [`TrackError::InvalidInput`] for a non-finite point, a repeated id on a side, or more
    /// than [`super::MAX_OBJECTS`] on a side; the sequence is then unchanged.
    pub fn frame(&mut self, truth: Objects, tracks: Objects) -> Result<(), TrackError> {
        for (side, set) in [("truth", truth), ("tracks", tracks)] {
            let points: Vec<[f64; 2]> = set.iter().map(|o| o.1).collect();
            check_points(side, &points)?;
            let mut ids: Vec<u64> = set.iter().map(|o| o.0).collect();
            ids.sort_unstable();
            if let Some(w) = ids.windows(2).find(|w| w[0] == w[1]) {
                return Err(TrackError::input(format!(
                    "{side}: id {} twice in a frame",
                    w[0]
                )));
            }
        }
        let dist = |i: usize, j: usize| {
            let (a, b) = (truth[i].1, tracks[j].1);
            (a[0] - b[0]).hypot(a[1] - b[1])
        };
        let candidate = |i: usize, j: usize| dist(i, j) < self.threshold;
        let mut truth_of = vec![None; tracks.len()];
        let mut track_of = vec![None; truth.len()];
        // Last frame's pairs hold while they are still candidates.
        for (i, (o, _)) in truth.iter().enumerate() {
            if let Some(h) = self.previous.get(o)
                && let Some(j) = tracks.iter().position(|(t, _)| t == h)
                && candidate(i, j)
            {
                track_of[i] = Some(j);
                truth_of[j] = Some(i);
            }
        }
        // The rest: as many candidate pairs as can be, then the least distance. A pair that is
        // no candidate costs more than all candidates together.
        let free_truth: Vec<usize> = (0..truth.len())
            .filter(|i| track_of[*i].is_none())
            .collect();
        let free_tracks: Vec<usize> = (0..tracks.len())
            .filter(|j| truth_of[*j].is_none())
            .collect();
        let barred = self.threshold * (super::MAX_OBJECTS as f64 + 1.0);
        let pairs = assign(free_truth.len(), free_tracks.len(), |a, b| {
            let (i, j) = (free_truth[a], free_tracks[b]);
            if candidate(i, j) { dist(i, j) } else { barred }
        });
        let mut switches = 0;
        for (a, b) in pairs.iter().enumerate() {
            let (i, Some(b)) = (free_truth[a], *b) else {
                continue;
            };
            let j = free_tracks[b];
            if !candidate(i, j) {
                continue;
            }
            if self
                .last
                .get(&truth[i].0)
                .is_some_and(|h| *h != tracks[j].0)
            {
                switches += 1;
            }
            track_of[i] = Some(j);
            truth_of[j] = Some(i);
        }
        self.previous.clear();
        let t = &mut self.totals;
        for (i, j) in track_of.iter().enumerate() {
            match j {
                Some(j) => {
                    self.previous.insert(truth[i].0, tracks[*j].0);
                    self.last.insert(truth[i].0, tracks[*j].0);
                    self.distance_sum += dist(i, *j);
                    t.matches += 1;
                }
                None => t.misses += 1,
            }
        }
        t.false_positives += truth_of.iter().filter(|i| i.is_none()).count();
        t.switches += switches;
        t.objects += truth.len();
        t.frames += 1;
        Ok(())
    }

    /// The totals so far, with MOTA and MOTP.
    pub fn summary(&self) -> MotSummary {
        let mut s = self.totals;
        let errors = (s.misses + s.false_positives + s.switches) as f64;
        s.mota = if s.objects > 0 {
            1.0 - errors / s.objects as f64
        } else if errors == 0.0 {
            1.0
        } else {
            f64::NEG_INFINITY
        };
        s.motp = self.distance_sum / s.matches as f64;
        s
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn clear_mot_of_a_hand_scored_sequence() {
        // Two people, A (id 1) and B (id 2), walking 2 m apart; tracks 10 and 20.
        let mut m = ClearMot::new(0.5).unwrap();
        // Frame 1: both tracked, 0.1 and 0.2 m off.
        m.frame(
            &[(1, [0.0, 0.0]), (2, [2.0, 0.0])],
            &[(10, [0.1, 0.0]), (20, [2.0, 0.2])],
        )
        .unwrap();
        // Frame 2: track 20 lost, a false track 30 far away; A still with 10.
        m.frame(
            &[(1, [0.0, 0.0]), (2, [2.0, 0.0])],
            &[(10, [0.0, 0.3]), (30, [5.0, 5.0])],
        )
        .unwrap();
        // Frame 3: B picked up by a new track 40: a switch (B's last track was 20).
        m.frame(
            &[(1, [0.0, 0.0]), (2, [2.0, 0.0])],
            &[(10, [0.0, 0.0]), (40, [2.4, 0.0])],
        )
        .unwrap();
        // Frame 4: 10 drifts 0.45 m off A but keeps it though 40 is as near (the previous
        // pair holds); 40 stays on B. No switch.
        m.frame(
            &[(1, [0.0, 0.0]), (2, [2.0, 0.0])],
            &[(10, [0.45, 0.0]), (40, [2.0, 0.0])],
        )
        .unwrap();
        let s = m.summary();
        assert_eq!((s.frames, s.objects, s.matches), (4, 8, 7));
        assert_eq!((s.misses, s.false_positives, s.switches), (1, 1, 1));
        assert!((s.mota - (1.0 - 3.0 / 8.0)).abs() < 1e-12, "{}", s.mota);
        let d = 0.1 + 0.2 + 0.3 + 0.0 + 0.4 + 0.45 + 0.0;
        assert!((s.motp - d / 7.0).abs() < 1e-12, "{}", s.motp);
    }

    #[test]
    fn a_previous_pair_holds_against_a_nearer_track_and_a_far_one_is_a_miss() {
        let mut m = ClearMot::new(1.0).unwrap();
        m.frame(&[(1, [0.0, 0.0])], &[(7, [0.5, 0.0])]).unwrap();
        // A nearer track appears; 7 is still within the threshold, so 1 keeps 7 and the new
        // track is false.
        m.frame(&[(1, [0.0, 0.0])], &[(7, [0.8, 0.0]), (8, [0.1, 0.0])])
            .unwrap();
        // 7 leaves the threshold: 8 takes over, a switch.
        m.frame(&[(1, [0.0, 0.0])], &[(7, [1.5, 0.0]), (8, [0.1, 0.0])])
            .unwrap();
        let s = m.summary();
        assert_eq!(
            (s.matches, s.false_positives, s.switches, s.misses),
            (3, 2, 1, 0)
        );
        // An empty sequence is perfect; errors with nobody present are -inf.
        assert_eq!(ClearMot::new(1.0).unwrap().summary().mota, 1.0);
        let mut ghost = ClearMot::new(1.0).unwrap();
        ghost.frame(&[], &[(3, [0.0, 0.0])]).unwrap();
        assert_eq!(ghost.summary().mota, f64::NEG_INFINITY);
    }

    #[test]
    fn bad_frames_are_errors_and_change_nothing() {
        assert!(ClearMot::new(0.0).is_err());
        let mut m = ClearMot::new(1.0).unwrap();
        let e = m
            .frame(&[(1, [0.0, 0.0]), (1, [1.0, 0.0])], &[])
            .unwrap_err()
            .to_string();
        assert!(e.contains("id 1 twice"), "{e}");
        let e = m
            .frame(&[], &[(2, [f64::INFINITY, 0.0])])
            .unwrap_err()
            .to_string();
        assert!(e.contains("tracks[0]"), "{e}");
        assert_eq!(m.summary().frames, 0);
    }
}
