//! The multi-person pipeline end to end on a shipped scene: the twin's classes, the person
//! candidates and the multi-target tracker, scored with GOSPA and CLEAR MOT against every
//! person's truth (`insideout cells` is the full run).

use insideout::env::prelude::*;
use insideout::env::{ArmMode, Scene};
use insideout::learn::CandidateConfig;
use insideout::people::PeopleTracker;
use insideout::track::MultiConfig;
use insideout::track::metrics::{ClearMot, gospa};

#[test]
fn three_people_crossing_are_tracked_as_three() {
    let mut cfg = EnvConfig::default();
    cfg.robot.mode = ArmMode::Kinematic;
    cfg.episode.max_steps = 1000;
    Scene::SharedFloor.apply(&mut cfg).unwrap();
    let mut people = PeopleTracker::new(
        &cfg,
        &TwinConfig::default(),
        CandidateConfig::default(),
        MultiConfig::default(),
    )
    .unwrap();
    let mut env = Env::new(cfg).unwrap();
    let mut mot = ClearMot::new(1.0).unwrap();
    let (mut gospa_sum, mut frames, mut most_tracks) = (0.0, 0, 0);
    let mut step = Step::default();
    env.reset(Some(7100));
    while !env.is_done() {
        env.step_into(&Action::Auto, &mut step).unwrap();
        let tracks: Vec<(u64, [f64; 2])> = people
            .step(&step.observation, 0.03)
            .unwrap()
            .iter()
            .map(|t| (t.id, t.position.map(f64::from)))
            .collect();
        let truth: Vec<(u64, [f64; 2])> = (step.info.people.iter())
            .map(|p| (u64::from(p.id), [f64::from(p.pose.x), f64::from(p.pose.y)]))
            .collect();
        most_tracks = most_tracks.max(tracks.len());
        let (t, e): (Vec<[f64; 2]>, Vec<[f64; 2]>) = (
            truth.iter().map(|x| x.1).collect(),
            tracks.iter().map(|x| x.1).collect(),
        );
        gospa_sum += gospa(&t, &e, 1.0, 2.0).unwrap().distance;
        frames += 1;
        mot.frame(&truth, &tracks).unwrap();
    }
    let s = mot.summary();
    let mean_gospa = gospa_sum / f64::from(frames);
    // Measured on this seed: MOTA 0.710, GOSPA 0.641 m, MOTP 0.205 m, up to 4 tracks at once. A
    // candidate stage that merged everyone, or a tracker that let clutter through, falls far
    // below: one track for three people holds MOTA under 0.4.
    assert!(s.mota > 0.6, "MOTA {}", s.mota);
    assert!(mean_gospa < 0.8, "GOSPA {mean_gospa} m");
    assert!(s.motp < 0.3, "MOTP {} m", s.motp);
    assert!(most_tracks >= 3, "at most {most_tracks} tracks at once");
    eprintln!(
        "MOTA {:.3} GOSPA {mean_gospa:.3} MOTP {:.3} switches {} tracks {most_tracks}",
        s.mota, s.motp, s.switches
    );
}
