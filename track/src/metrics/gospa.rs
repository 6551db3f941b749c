//! GOSPA of one frame (α = 2): the optimal assignment of estimates to truths, each pair's
//! distance cut at `c`, and `c^p / 2` for every truth missed and every estimate false.

use serde::Serialize;

use super::MAX_OBJECTS;
use super::assignment::assign;
use crate::TrackError;

/// One frame's GOSPA and its three parts (`localisation + missed + false_tracks` =
/// `distance^p`).
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize)]
pub struct Gospa {
    /// The metric (m).
    pub distance: f64,
    /// Σ `d^p` over the assigned pairs, each closer than `c` (m^p).
    pub localisation: f64,
    /// `c^p / 2` for each truth no estimate is assigned to (m^p).
    pub missed: f64,
    /// `c^p / 2` for each estimate assigned to no truth (m^p).
    pub false_tracks: f64,
    /// Pairs assigned (closer than `c`).
    pub assigned: usize,
    /// Truths missed.
    pub missed_count: usize,
    /// Estimates false.
    pub false_count: usize,
}

/// GOSPA (α = 2) between the `truth` and the `estimates` of one frame (floor points, m) with
/// cut-off `c` (m, in (0, 10]) and order `p` (in [1, 4]); the setting is c = 1 m,
/// p = 2.
///
/// # Errors
/// [`TrackError::InvalidInput`] for `c` or `p` out of range, a non-finite point, or more than
/// [`MAX_OBJECTS`] points on a side.
pub fn gospa(
    truth: &[[f64; 2]],
    estimates: &[[f64; 2]],
    c: f64,
    p: f64,
) -> Result<Gospa, TrackError> {
    if !(c > 0.0 && c <= 10.0) {
        return Err(TrackError::input(format!(
            "gospa: c = {c} m, must be in (0, 10]"
        )));
    }
    if !(1.0..=4.0).contains(&p) {
        return Err(TrackError::input(format!(
            "gospa: p = {p}, must be in [1, 4]"
        )));
    }
    check_points("truth", truth)?;
    check_points("estimates", estimates)?;
    let cut = c.powf(p);
    let dist = |i: usize, j: usize| {
        let (a, b) = (truth[i], estimates[j]);
        (a[0] - b[0]).hypot(a[1] - b[1])
    };
    // A pair at c or beyond costs c^p either way, assigned or as one miss and one false.
    let pairs = assign(truth.len(), estimates.len(), |i, j| {
        dist(i, j).min(c).powf(p)
    });
    let mut out = Gospa::default();
    for (i, j) in pairs.iter().enumerate() {
        match j {
            Some(j) if dist(i, *j) < c => {
                out.localisation += dist(i, *j).powf(p);
                out.assigned += 1;
            }
            _ => out.missed_count += 1,
        }
    }
    out.false_count = estimates.len() - out.assigned;
    out.missed = cut / 2.0 * out.missed_count as f64;
    out.false_tracks = cut / 2.0 * out.false_count as f64;
    out.distance = (out.localisation + out.missed + out.false_tracks).powf(1.0 / p);
    Ok(out)
}

/// Rejects a side with too many points or a non-finite one.
pub(super) fn check_points(side: &str, points: &[[f64; 2]]) -> Result<(), TrackError> {
    if points.len() > MAX_OBJECTS {
        return Err(TrackError::input(format!(
            "{side}: {} points, at most {MAX_OBJECTS} a frame",
            points.len()
        )));
    }
    if let Some(k) = points
        .iter()
        .position(|q| !(q[0].is_finite() && q[1].is_finite()))
    {
        return Err(TrackError::input(format!(
            "{side}[{k}] = {:?} is not a finite point",
            points[k]
        )));
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn close(a: f64, b: f64) -> bool {
        (a - b).abs() < 1e-9
    }

    #[test]
    fn gospa_of_hand_computed_frames() {
        // Empty against empty: 0. One truth alone: c^p / 2 = 0.5, distance √0.5.
        assert_eq!(gospa(&[], &[], 1.0, 2.0).unwrap().distance, 0.0);
        let g = gospa(&[[0.0, 0.0]], &[], 1.0, 2.0).unwrap();
        assert!(close(g.missed, 0.5) && close(g.distance, 0.5f64.sqrt()) && g.missed_count == 1);
        // Two people, two tracks 0.3 and 0.4 m off, a third track 3 m away (false), and the
        // cross assignment is worse: localisation 0.09 + 0.16 = 0.25, false 0.5, total 0.75.
        let truth = [[0.0, 0.0], [2.0, 0.0]];
        let est = [[2.0, 0.4], [0.3, 0.0], [5.0, 5.0]];
        let g = gospa(&truth, &est, 1.0, 2.0).unwrap();
        assert!(close(g.localisation, 0.25), "{g:?}");
        assert_eq!((g.assigned, g.missed_count, g.false_count), (2, 0, 1));
        assert!(close(g.false_tracks, 0.5) && close(g.distance, 0.75f64.sqrt()));
        // A track 1.2 m from its person (beyond c) is one miss and one false: 0.5 + 0.5.
        let g = gospa(&[[0.0, 0.0]], &[[1.2, 0.0]], 1.0, 2.0).unwrap();
        assert_eq!((g.assigned, g.missed_count, g.false_count), (0, 1, 1));
        assert!(close(g.distance, 1.0));
        // p = 1, c = 2: a pair 1.5 m apart costs 1.5; a missed truth 1.
        let g = gospa(&[[0.0, 0.0], [9.0, 9.0]], &[[1.5, 0.0]], 2.0, 1.0).unwrap();
        assert!(close(g.distance, 2.5) && close(g.missed, 1.0));
    }

    #[test]
    fn gospa_is_the_minimum_over_every_assignment() {
        // Brute force over all partial assignments of 4 truths and 3 estimates, at pseudo-random
        // points: the metric's own definition, with no assignment solver.
        let mut z = 7u64;
        let mut next = || {
            z = z
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            (z >> 33) as f64 / (1u64 << 31) as f64 * 2.0
        };
        for _ in 0..200 {
            let truth: Vec<[f64; 2]> = (0..4).map(|_| [next(), next()]).collect();
            let est: Vec<[f64; 2]> = (0..3).map(|_| [next(), next()]).collect();
            let d = |i: usize, j: usize| (truth[i][0] - est[j][0]).hypot(truth[i][1] - est[j][1]);
            let mut best = f64::INFINITY;
            // Each estimate picks a truth or none (4 = none); truths used at most once.
            for code in 0..5usize.pow(3) {
                let pick = [code % 5, code / 5 % 5, code / 25];
                let used: Vec<usize> = pick.iter().copied().filter(|t| *t < 4).collect();
                let mut dedup = used.clone();
                dedup.sort_unstable();
                dedup.dedup();
                if dedup.len() != used.len() {
                    continue;
                }
                let mut cost = 0.5 * (4 + 3 - 2 * used.len()) as f64;
                // A pair beyond c costs c^p = 1, the same as leaving both unassigned.
                for (j, t) in pick.iter().enumerate() {
                    if *t < 4 {
                        cost += d(*t, j).min(1.0).powi(2);
                    }
                }
                best = best.min(cost);
            }
            let g = gospa(&truth, &est, 1.0, 2.0).unwrap();
            assert!(
                (g.distance.powi(2) - best).abs() < 1e-7,
                "{} against {best}",
                g.distance.powi(2)
            );
        }
    }

    #[test]
    fn bad_input_is_an_error_naming_it() {
        let e = gospa(&[[f64::NAN, 0.0]], &[], 1.0, 2.0)
            .unwrap_err()
            .to_string();
        assert!(e.contains("truth[0]"), "{e}");
        assert!(
            gospa(&[], &[], 0.0, 2.0)
                .unwrap_err()
                .to_string()
                .contains("c = 0")
        );
        assert!(
            gospa(&[], &[], 1.0, 0.5)
                .unwrap_err()
                .to_string()
                .contains("p = 0.5")
        );
        let many = vec![[0.0, 0.0]; MAX_OBJECTS + 1];
        assert!(
            gospa(&[], &many, 1.0, 2.0)
                .unwrap_err()
                .to_string()
                .contains("estimates")
        );
    }
}
