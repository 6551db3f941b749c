//! The (observation, ground-truth pose) stream that `learn` and `track` consume.

use serde::{Deserialize, Serialize};

use crate::env::{Action, Env, Info, Observation};
use crate::error::EnvError;
use crate::human::HumanPose;

/// One frame: what the robot sensed, and where the person really was.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Sample {
    /// The observation.
    pub observation: Observation,
    /// The person's ground-truth floor pose (world frame).
    pub pose: HumanPose,
    /// Full ground truth.
    pub info: Info,
    /// Episode index within this stream, from 0.
    pub episode: u64,
}

/// An endless iterator of samples from an env driven by [`Action::Auto`], auto-resetting.
/// Each episode starts with its reset frame (step 0).
pub struct Samples<'a> {
    env: &'a mut Env,
    episode: u64,
    fresh: bool,
}

impl Env {
    /// Resets with `seed` and yields samples forever; take what you need.
    pub fn samples(&mut self, seed: Option<u64>) -> Samples<'_> {
        self.reset_in_place(seed);
        Samples {
            env: self,
            episode: 0,
            fresh: true,
        }
    }
}

impl Iterator for Samples<'_> {
    type Item = Result<Sample, EnvError>;

    fn next(&mut self) -> Option<Self::Item> {
        if self.fresh {
            self.fresh = false;
        } else if self.env.is_done() {
            self.env.reset_in_place(None);
            self.episode += 1;
        } else if let Err(e) = self.env.step(&Action::Auto) {
            return Some(Err(e));
        }
        let info = *self.env.info();
        Some(Ok(Sample {
            observation: self.env.observation().clone(),
            pose: info.human,
            info,
            episode: self.episode,
        }))
    }
}
