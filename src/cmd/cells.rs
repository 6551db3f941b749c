//! `insideout cells`: everyone in each shipped scene tracked (the twin's classes, the person
//! candidates, the multi-target tracker; [`insideout::people`]) and scored with GOSPA and
//! CLEAR MOT, over everyone in the cell and within 2 m of the base.

use insideout::env::Scene;
use insideout::people::{NEAR, PeopleScore, run_scene};
use insideout::provenance::Provenance;
use serde_json::json;

/// Arguments of `insideout cells`.
#[derive(clap::Args, Debug)]
pub struct Args {
    /// One shipped scene (`paper`, `workbench`, `shared-floor`) instead of all three.
    #[arg(long)]
    pub scene: Option<Scene>,
    /// Episodes a scene.
    #[arg(long, default_value_t = 10, value_parser = clap::value_parser!(u64).range(1..=10_000))]
    pub episodes: u64,
    /// Frames an episode (30 ms each).
    #[arg(long, default_value_t = 2000, value_parser = clap::value_parser!(u32).range(1..=1_000_000))]
    pub steps: u32,
    /// Reset seed of the first episode (episode e is reset with seed + e). The default's
    /// seeds are used by no other run; the tracker's settings were chosen on 8000 + e.
    #[arg(long, default_value_t = 9000)]
    pub seed: u64,
    /// Print one JSON object instead of the table.
    #[arg(long)]
    pub json: bool,
}

/// Runs the command.
pub fn run(args: Args) -> anyhow::Result<()> {
    let scenes = match args.scene {
        Some(s) => vec![s],
        None => Scene::ALL.to_vec(),
    };
    let started = std::time::Instant::now();
    let mut rows = Vec::new();
    for scene in scenes {
        rows.push(run_scene(scene, args.episodes, args.steps, args.seed)?);
    }
    if args.json {
        let mut out = json!({"seconds": started.elapsed().as_secs_f64(), "seed": args.seed,
            "near_m": NEAR, "scenes": rows});
        Provenance::of_this_process().stamp(&mut out);
        println!("{out}");
        return Ok(());
    }
    println!(
        "{:<13} {:<9} {:>7} {:>7} {:>7} {:>7} {:>6} {:>6} {:>9} {:>7} {:>6}",
        "scene",
        "region",
        "GOSPA",
        "loc",
        "missed",
        "false",
        "MOTA",
        "MOTP",
        "IDSW/min",
        "misses",
        "false"
    );
    for r in &rows {
        let line = |region: &str, s: &PeopleScore| {
            println!(
                "{:<13} {:<9} {:>7.3} {:>7.3} {:>7.3} {:>7.3} {:>6.3} {:>6.3} {:>9.2} {:>7} {:>6}",
                r.scene,
                region,
                s.gospa,
                s.gospa_localisation,
                s.gospa_missed,
                s.gospa_false,
                s.mota,
                s.motp,
                s.switches_per_person_minute,
                s.misses,
                s.false_tracks
            )
        };
        line("everyone", &r.everyone);
        line(&format!("<= {NEAR} m"), &r.near);
    }
    println!(
        "GOSPA in m (c = 1 m, p = 2), its parts in m²; CLEAR MOT matches within 1 m; {} episodes \
         of {} frames a scene from seed {}",
        args.episodes, args.steps, args.seed
    );
    Ok(())
}
