//! Person candidates: the frame's returns the twin classes as a person, grouped into one
//! candidate per person, each with a floor position and an uncertainty. Where the single-person
//! detectors fit every person return as one body, this stage lets two people be two: it is what
//! a multi-target tracker consumes.
//!
//! Grouping is single linkage on the returns' floor points: two returns closer than
//! `link` (m) are one person. A group is then fitted as [`crate::circle_fit`] fits a frame (the
//! pushed-out mean, refined by the circle fit), and its sigma shrinks with the returns it
//! holds. A group wider than one body at the cone's spread (`split_width`) is split in two
//! about its farthest pair, so that two people side by side are not merged silently.

use insideout_env::{Label, Observation};
use serde::{Deserialize, Serialize};

use crate::circle_fit::{CircleFitConfig, FloorHit, fit_circle, floor_hits, pushed_out};
use crate::error::LearnError;

/// How returns are grouped into candidates and how sure each is.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct CandidateConfig {
    /// Returns closer than this on the floor (m) are one person. Default 0.7: a body's width
    /// (0.4 m) plus the scatter of centre-ray points across a 25° cone (the return may come
    /// from anywhere in it: ±0.44 m at 2 m).
    pub link: f32,
    /// A group whose farthest pair is further apart than this (m) is split in two. Default
    /// 1.5. The trade-off: two people whose axes are closer than about 1 m come out as one
    /// candidate, while at 0.9 m one person's scattered returns split into two tracks far more
    /// often than people walk that close (the validation runs `insideout::people` records:
    /// the paper scene's MOTA 0.43 at link 0.5 m and split 0.9 m, 0.92 at 0.7 and 1.5).
    pub split_width: f32,
    /// One return's position sigma (m); a group of `n` has `sigma / √n`, not below
    /// `sigma_floor`. Default 0.35, chosen with the tracker's settings on validation seeds
    /// (`insideout::people` records the runs); twice the paper detector's RMSE with one return (0.18 m), as a
    /// centre-ray point's error is a cone's scatter, not a Gaussian.
    pub sigma: f32,
    /// The smallest sigma a candidate gets (m). Default 0.06.
    pub sigma_floor: f32,
    /// The body and fit of each group. Default [`CircleFitConfig::default`] (with every return
    /// kept: grouping is this stage's job).
    pub fit: CircleFitConfig,
}

impl Default for CandidateConfig {
    fn default() -> Self {
        CandidateConfig {
            link: 0.7,
            split_width: 1.5,
            sigma: 0.35,
            sigma_floor: 0.06,
            fit: CircleFitConfig {
                group_radius: f32::INFINITY,
                ..CircleFitConfig::default()
            },
        }
    }
}

impl CandidateConfig {
    /// Checks every field; the error names the first bad one.
    pub fn validate(&self) -> Result<(), LearnError> {
        for (field, v) in [
            ("candidates.link", self.link),
            ("candidates.split_width", self.split_width),
            ("candidates.sigma", self.sigma),
            ("candidates.sigma_floor", self.sigma_floor),
        ] {
            if !(v.is_finite() && v > 0.0 && v <= 10.0) {
                return Err(LearnError::config(field, v, "must be in (0, 10] m"));
            }
        }
        self.fit.validate()
    }
}

/// One person the frame's returns suggest.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Candidate {
    /// Floor position (m, world).
    pub position: [f32; 2],
    /// Position sigma per axis (m).
    pub sigma: f32,
    /// Returns in the group.
    pub returns: usize,
}

/// The candidates of `obs` classed by `labels` (one per reading) into `out` (reused); `hits`
/// is scratch.
pub fn candidates(
    obs: &Observation,
    labels: &[Label],
    cfg: &CandidateConfig,
    hits: &mut Vec<FloorHit>,
    out: &mut Vec<Candidate>,
) {
    out.clear();
    floor_hits(obs, labels, &cfg.fit, hits);
    let n = hits.len();
    // Single linkage by union-find over the pairs closer than `link` (a frame holds tens of
    // person returns at most).
    let mut parent: Vec<usize> = (0..n).collect();
    fn root(parent: &mut [usize], mut i: usize) -> usize {
        while parent[i] != i {
            parent[i] = parent[parent[i]];
            i = parent[i];
        }
        i
    }
    let l2 = cfg.link * cfg.link;
    for i in 0..n {
        for j in i + 1..n {
            if dist2(&hits[i], &hits[j]) < l2 {
                let (a, b) = (root(&mut parent, i), root(&mut parent, j));
                parent[a.max(b)] = a.min(b);
            }
        }
    }
    let mut groups: Vec<Vec<FloorHit>> = Vec::new();
    let mut group_of = vec![usize::MAX; n];
    for (i, h) in hits.iter().enumerate() {
        let r = root(&mut parent, i);
        if group_of[r] == usize::MAX {
            group_of[r] = groups.len();
            groups.push(Vec::new());
        }
        groups[group_of[r]].push(*h);
    }
    for g in groups {
        for part in split(g, cfg.split_width) {
            if let Some(c) = fit(&part, cfg) {
                out.push(c);
            }
        }
    }
}

fn dist2(a: &FloorHit, b: &FloorHit) -> f32 {
    (a.point[0] - b.point[0]).powi(2) + (a.point[1] - b.point[1]).powi(2)
}

/// `g` whole, or in two about its farthest pair when that pair is wider than `width`.
fn split(g: Vec<FloorHit>, width: f32) -> Vec<Vec<FloorHit>> {
    let mut far = (0, 0, 0.0f32);
    for i in 0..g.len() {
        for j in i + 1..g.len() {
            let d = dist2(&g[i], &g[j]);
            if d > far.2 {
                far = (i, j, d);
            }
        }
    }
    if far.2 <= width * width {
        return vec![g];
    }
    let (a, b) = (g[far.0], g[far.1]);
    let (near_a, near_b): (Vec<FloorHit>, Vec<FloorHit>) =
        g.into_iter().partition(|h| dist2(h, &a) <= dist2(h, &b));
    vec![near_a, near_b]
}

fn fit(part: &[FloorHit], cfg: &CandidateConfig) -> Option<Candidate> {
    let start = pushed_out(part)?;
    let position = fit_circle(part, start, &cfg.fit);
    let n = part.len();
    Some(Candidate {
        position,
        sigma: (cfg.sigma / (n as f32).sqrt()).max(cfg.sigma_floor),
        returns: n,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use insideout_env::Reading;

    /// Returns on the near side of people at `people`, seen from the origin: for each person,
    /// `k` rays fanned across their body.
    fn frame(people: &[[f32; 2]], k: usize) -> (Observation, Vec<Label>) {
        let mut obs = Observation::default();
        let mut labels = Vec::new();
        for p in people {
            let range = (p[0] * p[0] + p[1] * p[1]).sqrt();
            let (ux, uy) = (p[0] / range, p[1] / range);
            for s in 0..k {
                // Across the body's 0.4 m, on its front surface.
                let off = -0.15 + 0.3 * s as f32 / (k - 1).max(1) as f32;
                let (x, y) = (p[0] - 0.2 * ux - off * uy, p[1] - 0.2 * uy + off * ux);
                let d = (x * x + y * y).sqrt();
                obs.readings.push(Reading {
                    distance: d,
                    direction: [x / d, y / d, 0.0],
                    point: [x, y, 1.0],
                    ..Reading::default()
                });
                labels.push(Label::Human);
            }
        }
        // A floor return the twin kept as background: no candidate.
        obs.readings.push(Reading::default());
        labels.push(Label::Static);
        (obs, labels)
    }

    #[test]
    fn two_people_apart_are_two_candidates_near_their_axes() {
        let cfg = CandidateConfig::default();
        let (mut hits, mut out) = (Vec::new(), Vec::new());
        let people = [[1.5, 0.0], [0.0, -1.8]];
        let (obs, labels) = frame(&people, 4);
        candidates(&obs, &labels, &cfg, &mut hits, &mut out);
        assert_eq!(out.len(), 2, "{out:?}");
        for (c, p) in out.iter().zip(&people) {
            let e = (c.position[0] - p[0]).hypot(c.position[1] - p[1]);
            assert!(e < 0.05, "{c:?} against {p:?}: {e} m");
            assert_eq!(c.returns, 4);
            assert!((c.sigma - 0.35 / 2.0).abs() < 1e-6);
        }
        // Nobody: no candidate.
        let (obs, labels) = frame(&[], 4);
        candidates(&obs, &labels, &cfg, &mut hits, &mut out);
        assert!(out.is_empty());
    }

    #[test]
    fn two_people_side_by_side_are_split_and_one_person_is_not() {
        let cfg = CandidateConfig::default();
        let (mut hits, mut out) = (Vec::new(), Vec::new());
        // Axes 1.3 m apart at 1.5 m: their returns' gap (1.0 m) is more than the link, and two
        // groups they are. At 1.0 m the gap closes (0.7 m ≤ link) and the group, 1.3 m wide,
        // is not split: one candidate between them (the documented trade-off).
        let (obs, labels) = frame(&[[1.5, -0.65], [1.5, 0.65]], 4);
        candidates(&obs, &labels, &cfg, &mut hits, &mut out);
        assert_eq!(out.len(), 2, "{out:?}");
        assert!(
            out.iter().all(|c| (c.position[1].abs() - 0.65).abs() < 0.1),
            "{out:?}"
        );
        let (obs, labels) = frame(&[[1.5, -0.5], [1.5, 0.5]], 4);
        candidates(&obs, &labels, &cfg, &mut hits, &mut out);
        assert_eq!(out.len(), 1, "{out:?}");
        // Wider than split_width: three abreast (axes 0.7 m apart), 1.7 m of returns, split
        // about the farthest pair.
        let (obs, labels) = frame(&[[1.5, -0.7], [1.5, 0.0], [1.5, 0.7]], 4);
        candidates(&obs, &labels, &cfg, &mut hits, &mut out);
        assert_eq!(out.len(), 2, "{out:?}");
        // One person seen by six rays: one candidate, sigma at 0.35/√6.
        let (obs, labels) = frame(&[[1.2, 0.4]], 6);
        candidates(&obs, &labels, &cfg, &mut hits, &mut out);
        assert_eq!(out.len(), 1);
        assert!((out[0].sigma - 0.35 / 6f32.sqrt()).abs() < 1e-6);
    }

    #[test]
    fn bad_settings_name_their_field() {
        let cfg = CandidateConfig {
            link: f32::NAN,
            ..CandidateConfig::default()
        };
        assert!(
            cfg.validate()
                .unwrap_err()
                .to_string()
                .contains("candidates.link")
        );
        assert!(CandidateConfig::default().validate().is_ok());
    }
}
