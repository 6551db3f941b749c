//! Everyone in a cell, tracked ([`insideout::people::PeopleTracker`]): the robot's twin classes
//! the readings, the person candidates group its person returns, and the multi-target tracker
//! keeps one track a person. Scored against every person's
//! truth with GOSPA (c = 1 m, p = 2, its three parts) and CLEAR MOT (a match within 1 m):
//! over everyone in the cell, and in the region within `NEAR` of the base, whom the rings can
//! reach (the truths and the tracks inside it).
//!
//! `cargo run --release --example cells [-- EPISODES [STEPS [SEED]]]` (default 10 episodes of
//! 2000 frames, 60 s, per scene, reset seeds 9000 + e: seeds no other run uses).
//!
//! The defaults of `CandidateConfig` and `MultiConfig` were chosen on validation seeds
//! (`-- 2 2000 8000`), MOTA over everyone in the paper / workbench / shared-floor scenes; each
//! row changes the settings named from the row above:
//!
//! | link, split (m) | sigma (m) | gate | accel | coast (s) | merge (m) | MOTA |
//! |---|---|---|---|---|---|---|
//! | 0.5, 0.9 | 0.18 | 11.8 | 1.5 | 1.5 | 0.3 | 0.428 / 0.448 / 0.554 |
//! | 0.6, 1.3 | | | | | | 0.596 / 0.562 / 0.571 |
//! | | | | | 0.6 | | 0.756 / 0.618 / 0.697 |
//! | | 0.3 | 20 | | | 0.5 | 0.822 / 0.653 / 0.723 |
//! | | | 30 | 3 | | 0.6 | 0.853 / 0.642 / 0.723 |
//! | 0.7, 1.5 | 0.35 | | | | 0.7 | 0.921 / 0.685 / 0.718 |
//! | | | | | 0.9 | | **0.924 / 0.703 / 0.718** (the defaults) |
//! | 0.8, 1.7 | 0.4 | | | 0.6 | 0.8 | 0.941 / 0.691 / 0.698 |
//!
//! (Also tried: coast 1.0 s with accel 3 and sigma 0.25 on the second row, 0.724 / 0.608 /
//! 0.674; coast 0.9 s with four hits to confirm on the fifth, 0.839 / 0.629 / 0.717.)

use insideout::env::prelude::*;
use insideout::env::{ArmMode, Scene};
use insideout::learn::CandidateConfig;
use insideout::people::PeopleTracker;
use insideout::track::MultiConfig;
use insideout::track::metrics::{ClearMot, gospa};

/// A person within this horizontal distance of the base (m) is within the rings' reach: the
/// arm reaches 1.3 m, a ranger 2 m beyond its link, but rarely both along the floor.
const NEAR: f32 = 2.0;

/// GOSPA's mean parts over the frames, and the CLEAR MOT state, of one truth set.
struct Score {
    gospa: [f64; 4],
    frames: usize,
    mot: ClearMot,
}

impl Score {
    fn new() -> Score {
        Score {
            gospa: [0.0; 4],
            frames: 0,
            mot: ClearMot::new(1.0).expect("a valid threshold"),
        }
    }

    fn frame(
        &mut self,
        truth: &[(u64, [f64; 2])],
        tracks: &[(u64, [f64; 2])],
    ) -> Result<(), Box<dyn std::error::Error>> {
        let t: Vec<[f64; 2]> = truth.iter().map(|x| x.1).collect();
        let e: Vec<[f64; 2]> = tracks.iter().map(|x| x.1).collect();
        let g = gospa(&t, &e, 1.0, 2.0)?;
        for (acc, v) in
            self.gospa
                .iter_mut()
                .zip([g.distance, g.localisation, g.missed, g.false_tracks])
        {
            *acc += v;
        }
        self.frames += 1;
        self.mot.frame(truth, tracks)?;
        Ok(())
    }

    fn print(&self, what: &str, dt: f64) {
        let n = self.frames.max(1) as f64;
        let s = self.mot.summary();
        let person_minutes = s.objects as f64 * dt / 60.0;
        println!(
            "  {what:<10} GOSPA {:.3} m (localisation {:.3}, missed {:.3}, false {:.3} m²)  \
             MOTA {:.3}  MOTP {:.3} m  switches {} ({:.2}/person-min)  misses {}  false {}  \
             person-frames {}",
            self.gospa[0] / n,
            self.gospa[1] / n,
            self.gospa[2] / n,
            self.gospa[3] / n,
            s.mota,
            s.motp,
            s.switches,
            s.switches as f64 / person_minutes.max(1e-9),
            s.misses,
            s.false_positives,
            s.objects
        );
    }
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let mut args = std::env::args().skip(1);
    let mut arg = |name: &str, default: u64| -> Result<u64, String> {
        match args.next() {
            Some(s) => s
                .parse()
                .map_err(|_| format!("{name} must be a whole number, got {s:?}")),
            None => Ok(default),
        }
    };
    let episodes = arg("EPISODES", 10)?;
    let steps = arg("STEPS", 2000)?;
    let seed = arg("SEED", 9000)?;
    for scene in [Scene::Paper, Scene::Workbench, Scene::SharedFloor] {
        let mut cfg = EnvConfig::default();
        cfg.robot.mode = ArmMode::Kinematic;
        cfg.episode.max_steps = steps as u32;
        scene.apply(&mut cfg)?;
        let dt = f64::from(cfg.physics.sensor_period);
        let mut people = PeopleTracker::new(
            &cfg,
            &TwinConfig::default(),
            CandidateConfig::default(),
            MultiConfig::default(),
        )?;
        let mut env = Env::new(cfg)?;
        let mut step = Step::default();
        let (mut all, mut near) = (Score::new(), Score::new());
        let mut seen_candidates = 0usize;
        for e in 0..episodes {
            env.reset(Some(seed + e));
            people.reset();
            // Ids across episodes must not collide in the scorer: offset each episode's.
            let base = e * 1000;
            while !env.is_done() {
                env.step_into(&Action::Auto, &mut step)?;
                let tracks: Vec<(u64, [f64; 2])> = people
                    .step(&step.observation, dt as f32)?
                    .iter()
                    .map(|t| (t.id, t.position.map(f64::from)))
                    .collect();
                seen_candidates += people.candidates().len();
                let truth: Vec<(u64, [f64; 2])> = step
                    .info
                    .people
                    .iter()
                    .map(|p| {
                        (
                            base + u64::from(p.id),
                            [f64::from(p.pose.x), f64::from(p.pose.y)],
                        )
                    })
                    .collect();
                all.frame(&truth, &tracks)?;
                let within: Vec<(u64, [f64; 2])> = truth
                    .iter()
                    .copied()
                    .filter(|(_, p)| p[0].hypot(p[1]) <= f64::from(NEAR))
                    .collect();
                // A region of interest: its truths and its tracks.
                let inside: Vec<(u64, [f64; 2])> = tracks
                    .iter()
                    .copied()
                    .filter(|(_, p)| p[0].hypot(p[1]) <= f64::from(NEAR))
                    .collect();
                near.frame(&within, &inside)?;
            }
        }
        println!(
            "{} ({} episodes of {} frames; {:.2} candidates a frame):",
            scene.name(),
            episodes,
            steps,
            seen_candidates as f64 / all.frames.max(1) as f64
        );
        all.print("everyone", dt);
        near.print(&format!("≤ {NEAR} m"), dt);
    }
    Ok(())
}
