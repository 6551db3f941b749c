//! The twin's association against the truth labels on freshly generated episodes (their own
//! seed, never the paper's held-out ones), for a sweep of foreground margins `twin.k_sigma`:
//! what each margin keeps of the person and lets through of the background. (The default was
//! chosen by the trackers' validation RMSE, see `TwinConfig::k_sigma`.) The floor ray (`sensors.floor_ray`) ranges the floor
//! at its nearest point in each field, so a floor return is that range plus the sensor's noise
//! and the margin trades the two confusions as the noise's tail does.
//!
//! ```sh
//! cargo run --release --example association -- [episodes] [seed]
//! ```

use insideout::data::Dataset;
use insideout::env::{ArmMode, EnvConfig, Twin, TwinConfig};
use insideout::paper::association::AssociationScore;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let mut args = std::env::args().skip(1);
    let episodes: usize = args.next().map_or(Ok(10), |a| a.parse())?;
    let seed: u64 = args.next().map_or(Ok(4242), |a| a.parse())?;
    let mut env = EnvConfig::default();
    env.robot.mode = ArmMode::Kinematic;
    let data = Dataset::generate(&env, episodes, seed, 0, |_, _| {})?;
    let truth = data.truth_labels();
    println!(
        "{episodes} episodes (seed {seed}), {} frames, {} readings",
        data.len(),
        truth.len()
    );
    println!(
        "{:>7} {:>9} {:>9} {:>9} {:>9} {:>8} {:>8} {:>8} {:>8}",
        "k_sigma", "person P", "person R", "arm P", "arm R", "p->bg", "bg->p", "p->arm", "arm->p"
    );
    for k in [2.5f32, 3.0, 3.25, 3.5, 3.75, 4.0] {
        let cfg = TwinConfig {
            k_sigma: k,
            ..TwinConfig::default()
        };
        let twin = Twin::new(&env.sensors.layout(), &env.robot, &cfg)?;
        let s = AssociationScore::new(&truth, &data.associate(&twin)?);
        println!(
            "{k:>7.2} {:>9.4} {:>9.4} {:>9.4} {:>9.4} {:>8} {:>8} {:>8} {:>8}",
            s.person.precision,
            s.person.recall,
            s.arm.precision,
            s.arm.recall,
            s.person_as_background,
            s.background_as_person,
            s.person_as_arm,
            s.arm_as_person
        );
    }
    Ok(())
}
