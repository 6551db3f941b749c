//! The twin's association against the truth labels on freshly generated episodes, for a sweep
//! of foreground margins: how the default `twin.k_sigma` was chosen (on episodes of their own
//! seed, never the paper's held-out ones). Then, for the default twin, where its lost person
//! returns lie: how many read beyond the continuous cone's nearest floor point (a sensor that
//! integrates its cone would have ranged the floor there), and what a twin that knew the
//! simulator's own 9-ray pattern would reach (an analysis only: no real robot knows it).
//!
//! ```sh
//! cargo run --release --example association -- [episodes] [seed]
//! ```

use insideout::data::Dataset;
use insideout::env::{
    ArmMode, Association, EnvConfig, Label, Observation, Status, Twin, TwinConfig,
};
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
    for k in [2.0f32, 2.5, 3.0, 3.5, 4.0] {
        let cfg = TwinConfig {
            k_sigma: k,
            ..TwinConfig::default()
        };
        let twin = Twin::new(&env.sensors.layout(), &env.robot, &cfg)?;
        let s = AssociationScore::new(&truth, &data.associate(&twin)?);
        println!(
            "{k:>7.1} {:>9.4} {:>9.4} {:>9.4} {:>9.4} {:>8} {:>8} {:>8} {:>8}",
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
    // The default twin's lost person returns, and the 9-ray oracle.
    let cfg = TwinConfig::default();
    let layout = env.sensors.layout();
    let twin = Twin::new(&layout, &env.robot, &cfg)?;
    let s = data.sensors();
    let (mut obs, mut a) = (Observation::default(), Association::default());
    let (mut persons, mut lost, mut beyond) = (0usize, 0usize, 0usize);
    let (mut oracle_hit, mut oracle_classed) = (0usize, 0usize);
    for i in 0..data.len() {
        data.observation_into(i, &mut obs);
        twin.associate(&obs, &mut a)?;
        for (j, r) in obs.readings.iter().enumerate() {
            let t = truth[i * s + j];
            persons += (t == Label::Human) as usize;
            if t == Label::Human && a.labels[j] == Label::Static {
                lost += 1;
                beyond += (r.distance >= a.background[j]) as usize;
            }
            // The floor as the simulator samples it: the nearest of the cone's 9 rays.
            let sampled = (layout.sensors[j].cone.pattern(r.direction, r.up))
                .filter(|v| v[2] < 0.0)
                .map(|v| r.origin[2] / -v[2])
                .fold(f32::INFINITY, f32::min);
            let oracle_person = a.labels[j] == Label::Human
                || (a.labels[j] == Label::Static
                    && r.status == Status::Valid
                    && r.distance < sampled - cfg.k_sigma * r.sigma);
            oracle_classed += oracle_person as usize;
            oracle_hit += (oracle_person && t == Label::Human) as usize;
        }
    }
    println!(
        "default twin: {lost} of {persons} person returns classed static, {beyond} of them at or \
         beyond the continuous cone's floor point; recall without those {:.4}",
        (persons - lost) as f64 / (persons - beyond) as f64
    );
    println!(
        "knowing the simulator's 9-ray floor: person precision {:.4}, recall {:.4}",
        oracle_hit as f64 / oracle_classed as f64,
        oracle_hit as f64 / persons as f64
    );
    Ok(())
}
