//! What a closed-loop run records: every frame's decision beside the truth it is scored
//! against ([`FrameRecord`]), one eyes' run of an episode ([`EyesRun`]) and an episode's runs
//! ([`EpisodeRuns`]). Plain data, below both the run that fills it (`run.rs`) and the figure
//! that draws it (`figure.rs`), so that neither of those imports the other's types.

use insideout_track::ssm::SsmTerms;

use super::controller::{Mode, Reason};
use super::eyes::EyesKind;

/// One frame of a closed-loop run: what the controller decided from its eyes, and the truth
/// it is scored against.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FrameRecord {
    /// Episode time (s).
    pub time: f32,
    /// The speed override commanded for the next frame.
    pub scale: f32,
    /// Full, reduced or stopped.
    pub mode: Mode,
    /// The separation the eyes implied (m; `None` without an estimate).
    pub separation: Option<f32>,
    /// `S_p` the eyes implied for the arm's joint speeds (m).
    pub protective_distance: Option<f32>,
    /// The true separation (the env's `Info::min_separation`, m).
    pub true_separation: f32,
    /// The least `separation - S_p` over the arm's link capsules, from the true person state
    /// (no uncertainty) and the arm's actual joint speeds (m): the full `S_p` where the frame's
    /// decision is not a stop already under way, else the stop's braking residual.
    pub true_margin: f32,
    /// Whether the arm moves: its commanded target changed during the last step, or one of
    /// its joint frames moved at `standstill_below` m/s or faster (the monitored standstill).
    pub moving: bool,
    /// Whether this frame belongs to a protective stop decided at an earlier frame, and so was
    /// held only to the stop's braking residual ([`insideout_track::ssm::SsmConfig::braking_residual`]).
    pub braking: bool,
    /// Whether the eyes failed this frame (an error, or an estimate that is not finite), so
    /// that the controller saw [`Sight::Fault`](crate::safety::Sight::Fault) and stopped.
    pub fault: bool,
    /// Why the controller chose `scale`.
    pub reason: Reason,
    /// The eyes' `S_p` terms at their binding capsule ([`crate::safety::Decision::terms`]).
    pub terms: Option<SsmTerms>,
    /// The link (1..=6) of the eyes' binding capsule.
    pub link: Option<usize>,
    /// The truth's `S_p` terms at its binding capsule, those `true_margin` comes from.
    pub true_terms: SsmTerms,
    /// The link (1..=6) of the truth's binding capsule.
    pub true_link: usize,
}

impl FrameRecord {
    /// The protective distance the truth requires, carried over to the nearest capsule
    /// (`true_separation - true_margin`, m).
    pub fn true_protective_distance(&self) -> f32 {
        self.true_separation - self.true_margin
    }

    /// The arm moves faster than the truth allows.
    pub fn violation(&self) -> bool {
        self.moving && self.true_margin < 0.0
    }

    /// The arm moves while touching the person.
    pub fn contact(&self) -> bool {
        self.moving && self.true_separation <= 0.0
    }
}

/// One closed-loop run of one episode.
#[derive(Clone, Debug, PartialEq)]
pub struct EyesRun {
    /// The eyes that drove the controller.
    pub eyes: EyesKind,
    /// Every frame, reset included.
    pub frames: Vec<FrameRecord>,
    /// Joint-space path the arm covered (rad, the sum of each step's joint-angle change).
    pub path: f64,
    /// Goals the arm reached: the times its program moved on to a new goal (the one under way
    /// at the end does not count).
    pub goals: usize,
}

/// One held-out episode: the unsupervised arm's path and each eyes' run.
#[derive(Clone, Debug, PartialEq)]
pub struct EpisodeRuns {
    /// The seed the episode was reset with.
    pub reset_seed: u64,
    /// Joint-space path of the arm with no supervision (`Action::Auto` throughout, rad).
    pub free_path: f64,
    /// Goals the unsupervised arm reached (as [`EyesRun::goals`]).
    pub free_goals: usize,
    /// One run per eyes, in `SafetyConfig::eyes` order (the oracle first).
    pub runs: Vec<EyesRun>,
}
