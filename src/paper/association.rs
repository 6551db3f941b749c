//! The pipeline's association stage: every reading classed by the robot's own
//! [`Twin`] — or, for the `--oracle-labels` baselines, by the simulator's truth — and the twin
//! scored against the truth ([`AssociationScore`]).

use insideout_data::Dataset;
use insideout_env::{Label, SensorLayout, Status, Twin};
use serde::Serialize;

use super::config::PaperConfig;
use crate::error::Result;

/// The twin of the experiment's robot: its sensor layout, its arm's dimensions and its cell
/// map (the env's: the integrator's map of the simulated cell), with the settings `cfg.twin`.
pub fn twin(cfg: &PaperConfig, layout: &SensorLayout) -> Result<Twin> {
    Ok(Twin::new(layout, &cfg.env.robot, &cfg.env.cell, &cfg.twin)?)
}

/// The default twin of the robot a dataset was recorded on (its sensor layout and arm from
/// the dataset's env config, its cell map too): for the commands that take a dataset.
pub fn dataset_twin(data: &Dataset) -> Result<Twin> {
    let env = &data.meta.env;
    Ok(Twin::of_env(env, &insideout_env::TwinConfig::default())?)
}

/// The classes the estimators get for every reading of `data` (N·S, frame-major): the twin's,
/// or with `cfg.oracle_labels` the truth's ([`oracle_labels`]).
pub fn classes(cfg: &PaperConfig, data: &Dataset, twin: &Twin) -> Result<Vec<Label>> {
    if cfg.oracle_labels {
        Ok(oracle_labels(data))
    } else {
        Ok(data.associate(twin)?)
    }
}

/// What an oracle classifier hands on for a reading of status `status` whose return truly hit
/// `truth`: the truth, except that a reading the robot itself reports as no measurement (the
/// [`insideout_env::SensorMonitor`] turns a stuck sensor's readings into dropouts) stays a
/// dropout.
pub fn oracle_label(truth: Label, status: Status) -> Label {
    match status {
        Status::Valid | Status::NoTarget => truth,
        Status::Invalid | Status::Dropout => Label::Dropout,
    }
}

/// [`oracle_label`] for every reading of `data` (N·S, frame-major).
pub fn oracle_labels(data: &Dataset) -> Vec<Label> {
    let statuses = data.statuses.iter().map(|&c| Status::from_code(c));
    (data.truth_labels().into_iter().zip(statuses))
        .map(|(l, s)| oracle_label(l, s.unwrap_or(Status::Dropout)))
        .collect()
}

/// Precision and recall of one class.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize)]
pub struct ClassScore {
    /// Readings the twin put in the class that truly are (NaN when it put none there).
    pub precision: f64,
    /// Readings truly of the class that the twin put there (NaN when there were none).
    pub recall: f64,
    /// Readings truly of the class.
    pub truth: u64,
    /// Readings the twin put in the class.
    pub classed: u64,
}

/// The twin's association against the truth labels, over every reading of a set of frames.
#[derive(Clone, Debug, Default, PartialEq, Serialize)]
pub struct AssociationScore {
    /// Readings scored.
    pub readings: u64,
    /// The person (foreground).
    pub person: ClassScore,
    /// The robot's own links.
    pub arm: ClassScore,
    /// Static background (the floor, fixtures).
    pub background: ClassScore,
    /// Person returns classed as static background: mostly legs and feet where a tilted cone's
    /// lower edge meets the floor.
    pub person_as_background: u64,
    /// Static returns classed as the person.
    pub background_as_person: u64,
    /// Person returns classed as the arm: the person behind or beside a link inside part of a
    /// cone.
    pub person_as_arm: u64,
    /// Arm returns classed as the person.
    pub arm_as_person: u64,
}

impl AssociationScore {
    /// Scores `twin` against `truth` (same length and order).
    pub fn new(truth: &[Label], twin: &[Label]) -> AssociationScore {
        let mut m = [[0u64; 5]; 5];
        for (&t, &c) in truth.iter().zip(twin) {
            m[t.code() as usize][c.code() as usize] += 1;
        }
        let class = |l: Label| {
            let k = l.code() as usize;
            let hit = m[k][k] as f64;
            let truth: u64 = m[k].iter().sum();
            let classed: u64 = m.iter().map(|row| row[k]).sum();
            let ratio = |n: u64| if n == 0 { f64::NAN } else { hit / n as f64 };
            ClassScore {
                precision: ratio(classed),
                recall: ratio(truth),
                truth,
                classed,
            }
        };
        let at = |t: Label, c: Label| m[t.code() as usize][c.code() as usize];
        AssociationScore {
            readings: truth.len().min(twin.len()) as u64,
            person: class(Label::Human),
            arm: class(Label::Robot),
            background: class(Label::Static),
            person_as_background: at(Label::Human, Label::Static),
            background_as_person: at(Label::Static, Label::Human),
            person_as_arm: at(Label::Human, Label::Robot),
            arm_as_person: at(Label::Robot, Label::Human),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn scores_count_the_confusions_by_hand() {
        use Label::*;
        let truth = [Human, Human, Human, Human, Static, Static, Robot, NoReturn];
        let twin = [Human, Human, Static, Robot, Human, Static, Robot, NoReturn];
        let s = AssociationScore::new(&truth, &twin);
        assert_eq!(s.readings, 8);
        // Person: 3 classed (two right), 4 true.
        assert_eq!((s.person.classed, s.person.truth), (3, 4));
        assert!((s.person.precision - 2.0 / 3.0).abs() < 1e-12);
        assert!((s.person.recall - 0.5).abs() < 1e-12);
        assert!((s.background.precision - 0.5).abs() < 1e-12);
        assert!((s.arm.recall - 1.0).abs() < 1e-12 && (s.arm.precision - 0.5).abs() < 1e-12);
        assert_eq!(
            (
                s.person_as_background,
                s.background_as_person,
                s.person_as_arm,
                s.arm_as_person
            ),
            (1, 1, 1, 0)
        );
    }
}
