//! The twin's association against the truth labels on freshly generated episodes (their own
//! seed, never the paper's held-out ones), for a sweep of foreground margins `twin.k_sigma`
//! with the support rule off, then of the support rule's margin `twin.support_sigma` at the
//! default `k_sigma`: what each keeps of the person and lets through of the background. (The
//! defaults were chosen by the detector's and trackers' validation RMSE, see `TwinConfig`.) The floor ray (`sensors.floor_ray`) ranges the floor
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
        "{:>7} {:>7} {:>9} {:>9} {:>9} {:>9} {:>8} {:>8} {:>8} {:>8}",
        "k_sigma",
        "support",
        "person P",
        "person R",
        "arm P",
        "arm R",
        "p->bg",
        "bg->p",
        "p->arm",
        "arm->p"
    );
    // The foreground margin alone (the support rule off: its margin at the full one), then
    // the default margin with the support rule's margin swept.
    let plain = [2.5f32, 3.0, 3.5, 4.0, 4.5].map(|k| (k, k));
    let support = [2.0f32, 2.5, 3.0].map(|s| (4.5, s));
    for (k, s) in plain.into_iter().chain(support) {
        let cfg = TwinConfig {
            k_sigma: k,
            support_sigma: s,
            ..TwinConfig::default()
        };
        let twin = Twin::of_env(&env, &cfg)?;
        let sc = AssociationScore::new(&truth, &data.associate(&twin)?);
        println!(
            "{k:>7.2} {s:>7.2} {:>9.4} {:>9.4} {:>9.4} {:>9.4} {:>8} {:>8} {:>8} {:>8}",
            sc.person.precision,
            sc.person.recall,
            sc.arm.precision,
            sc.arm.recall,
            sc.person_as_background,
            sc.background_as_person,
            sc.person_as_arm,
            sc.arm_as_person
        );
    }
    Ok(())
}
