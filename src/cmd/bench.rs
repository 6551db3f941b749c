//! `insideout bench`: a short run (seconds) of every hot path, printed as a table or as one
//! JSON object so that two builds or two machines compare with one command. `--vs-mujoco` also
//! runs the MuJoCo anchor (`../shared/anchors/mujoco`, its pure-C loop) in the same invocation
//! and prints our figures over its figures (best against best: the anchor's fastest repetition
//! over the faster of our runs before and after it, the machine being shared). Single thread
//! unless a name says otherwise.

use std::path::{Path, PathBuf};
use std::process::Command;
use std::time::{Duration, Instant};

use anyhow::{Context, bail};
use insideout::env::low_level::{self, bench_scene::mid_episode, bench_scene::per_physics_step};
use insideout::env::prelude::*;
use insideout::env::{ArmMode, CasterKind, Room};
use insideout::learn::{CircleFitConfig, Classed, Dataset, Detector, DetectorKind, TrainConfig};
use insideout::track::{FrameInput, ParticleFilter, PfConfig, Tracker};
use serde_json::{Map, Value, json};

/// Options of `insideout bench`.
#[derive(clap::Args, Debug)]
pub struct Args {
    /// Print one JSON object of figures instead of a table.
    #[arg(long)]
    pub json: bool,
    /// Also run the MuJoCo anchor's pure-C loop (copied to a temporary folder; it pip-installs
    /// mujoco into a venv on first use) and report our steps/s over its steps/s.
    #[arg(long)]
    pub vs_mujoco: bool,
    /// The MuJoCo anchor folder.
    #[arg(long, default_value = "../shared/anchors/mujoco")]
    pub mujoco_dir: PathBuf,
    /// Seconds of timing per figure.
    #[arg(long, default_value_t = 0.5)]
    pub seconds: f64,
    /// Skip the detector figures (they first train a small network twice, for six epochs).
    #[arg(long)]
    pub no_detector: bool,
}

/// Runs the command.
pub fn run(args: Args) -> anyhow::Result<()> {
    if !(args.seconds.is_finite() && args.seconds > 0.0 && args.seconds <= 60.0) {
        bail!("--seconds must be in (0, 60], got {}", args.seconds);
    }
    let secs = args.seconds;
    let mut f = Map::new();
    rays(&mut f, secs)?;
    env_steps(&mut f, secs)?;
    association(&mut f, secs)?;
    filters(&mut f, secs)?;
    if !args.no_detector {
        detector(&mut f, secs)?;
    }
    if args.vs_mujoco {
        mujoco(&mut f, &args.mujoco_dir, secs)?;
    }
    if args.json {
        println!("{}", serde_json::to_string_pretty(&Value::Object(f))?);
    } else {
        for (k, v) in &f {
            println!("{k:<40} {v}");
        }
    }
    Ok(())
}

/// Calls of `f` per second over about `secs` seconds, after a short warm-up.
fn rate(secs: f64, mut f: impl FnMut() -> anyhow::Result<()>) -> anyhow::Result<f64> {
    for _ in 0..20 {
        f()?;
    }
    let budget = Duration::from_secs_f64(secs);
    let start = Instant::now();
    let mut n = 0u64;
    while start.elapsed() < budget {
        for _ in 0..16 {
            f()?;
        }
        n += 16;
    }
    Ok(n as f64 / start.elapsed().as_secs_f64())
}

/// Rays per second of full scans (48 sensors × `rays`) on `threads` threads, one env each.
fn scan_rate(rays: usize, caster: CasterKind, threads: usize, secs: f64) -> anyhow::Result<f64> {
    std::thread::scope(|s| {
        let workers: Vec<_> = (0..threads)
            .map(|_| {
                s.spawn(move || -> anyhow::Result<f64> {
                    let mut env = mid_episode(rays, caster)?;
                    let per_scan = (low_level::sensors(&env).len() * rays) as f64;
                    let mut out = Vec::new();
                    let r = rate(secs, || {
                        low_level::scan(&mut env, caster, &mut out);
                        Ok(())
                    })?;
                    Ok(r * per_scan)
                })
            })
            .collect();
        workers
            .into_iter()
            .map(|w| {
                w.join()
                    .map_err(|_| anyhow::anyhow!("a bench thread panicked"))?
            })
            .sum()
    })
}

fn rays(f: &mut Map<String, Value>, secs: f64) -> anyhow::Result<()> {
    use CasterKind::{Analytic, Rapier};
    f.insert(
        "ray_scan_rays_per_s".into(),
        json!(scan_rate(1, Analytic, 1, secs)?),
    );
    f.insert(
        "ray_scan_rapier_rays_per_s".into(),
        json!(scan_rate(1, Rapier, 1, secs)?),
    );
    f.insert(
        "ray_scan_2t_rays_per_s".into(),
        json!(scan_rate(1, Analytic, 2, secs)?),
    );
    f.insert(
        "cone_scan_rays_per_s".into(),
        json!(scan_rate(9, Analytic, 1, secs)?),
    );
    f.insert(
        "cone_scan_rays_per_s_2threads".into(),
        json!(scan_rate(9, Analytic, 2, secs)?),
    );
    f.insert(
        "ray_cone_scan_rapier_rays_per_s".into(),
        json!(scan_rate(9, Rapier, 1, secs)?),
    );
    // One ray against the scene, the scene already gathered.
    let mut env = mid_episode(1, Analytic)?;
    let max = env.config().sensors.max_range;
    let r = &env.observation().readings[0];
    let (o, d) = (r.origin.into(), r.direction.into());
    let link = low_level::sensors(&env)[0].link;
    let caster = low_level::analytic_caster(&mut env).0.clone();
    let one = rate(secs, || {
        std::hint::black_box(caster.cast_ray(low_level::world(&env), o, d, link, max));
        Ok(())
    })?;
    f.insert("ray_single_ns".into(), json!(1e9 / one));
    let one_rapier = rate(secs, || {
        std::hint::black_box(low_level::world(&env).cast_ray(o, d, link, max));
        Ok(())
    })?;
    f.insert("ray_single_rapier_ns".into(), json!(1e9 / one_rapier));
    Ok(())
}

/// Steps per second of the 2 ms physics step alone (targets, walk and rapier; no sensing).
fn physics_rate(secs: f64) -> anyhow::Result<f64> {
    let mut env = Env::new(per_physics_step(CasterKind::Analytic))?;
    env.reset(Some(5));
    rate(secs, || {
        Ok(low_level::advance_blind(&mut env, &Action::Auto)?)
    })
}

/// Steps per second of the 2 ms physics step plus the 48 single-ray readings.
fn physics_rays_rate(caster: CasterKind, secs: f64) -> anyhow::Result<f64> {
    let mut env = Env::new(per_physics_step(caster))?;
    env.reset(Some(5));
    let mut step = Step::default();
    rate(secs, || Ok(env.step_into(&Action::Auto, &mut step)?))
}

/// Frames per second of one default 30 ms sensor frame (`env.step()`: 15 physics steps of
/// 2 ms, then 48 sensors × `rays` rays), the arm in `mode`: the anchor's `C_frame_*` job.
fn frame_rate(mode: ArmMode, rays: usize, secs: f64) -> anyhow::Result<f64> {
    let mut cfg = EnvConfig::default();
    cfg.robot.mode = mode;
    cfg.sensors.rays_per_sensor = rays;
    let mut env = Env::new(cfg)?;
    env.reset(Some(3));
    let mut step = Step::default();
    rate(secs, || {
        if env.is_done() {
            env.reset_in_place(None);
        }
        Ok(env.step_into(&Action::Auto, &mut step)?)
    })
}

/// The frame jobs, keyed `frames_per_s_{mode}_48x{rays}`.
const FRAME_JOBS: [(&str, ArmMode, usize); 4] = [
    ("frames_per_s_dynamic_48x1", ArmMode::Dynamic, 1),
    ("frames_per_s_dynamic_48x9", ArmMode::Dynamic, 9),
    ("frames_per_s_kinematic_48x1", ArmMode::Kinematic, 1),
    ("frames_per_s_kinematic_48x9", ArmMode::Kinematic, 9),
];

fn env_steps(f: &mut Map<String, Value>, secs: f64) -> anyhow::Result<()> {
    for (key, mode, rays) in FRAME_JOBS {
        f.insert(key.into(), json!(frame_rate(mode, rays, secs)?));
    }
    let dt = EnvConfig::default().physics.dt as f64;
    let physics = physics_rate(secs)?;
    f.insert("physics_steps_per_s".into(), json!(physics));
    f.insert("physics_real_time_factor".into(), json!(physics * dt));
    for (key, caster) in [
        ("physics_rays_steps_per_s", CasterKind::Analytic),
        ("physics_rays_rapier_steps_per_s", CasterKind::Rapier),
    ] {
        f.insert(key.into(), json!(physics_rays_rate(caster, secs)?));
    }
    let cfg = EnvConfig::default();
    let period = cfg.physics.sensor_period as f64;
    let mut env = Env::new(cfg.clone())?;
    env.reset(Some(3));
    let mut step = Step::default();
    let r = rate(secs, || {
        if env.is_done() {
            env.reset_in_place(None);
        }
        Ok(env.step_into(&Action::Auto, &mut step)?)
    })?;
    f.insert("env_steps_per_s".into(), json!(r));
    f.insert("env_real_time_factor".into(), json!(r * period));
    const ENVS: usize = 4;
    let actions = [Action::Auto; ENVS];
    for threads in [1, 2] {
        let mut v = VecEnv::new(cfg.clone(), ENVS, threads)?;
        v.reset(Some(1));
        let r = rate(secs, || {
            v.step(&actions)?;
            Ok(())
        })?;
        f.insert(
            format!("vec_env_{threads}t_steps_per_s"),
            json!(r * ENVS as f64),
        );
    }
    Ok(())
}

/// The twin's association of one frame (48 single-zone sensors, the kinematic paper arm), over
/// 500 recorded frames in turn, and its share of a kinematic 48×9 env frame (measured above).
fn association(f: &mut Map<String, Value>, secs: f64) -> anyhow::Result<()> {
    let mut cfg = EnvConfig::default();
    cfg.robot.mode = ArmMode::Kinematic;
    let twin = Twin::new(&cfg.sensors.layout(), &cfg.robot, &TwinConfig::default())?;
    let mut env = Env::new(cfg)?;
    env.reset(Some(3));
    let frames: Vec<Observation> = (0..500)
        .map(|_| Ok(env.step(&Action::Auto)?.observation))
        .collect::<anyhow::Result<_>>()?;
    let mut assoc = Association::default();
    let mut k = 0;
    let per_s = rate(secs, || {
        twin.associate(&frames[k % frames.len()], &mut assoc)?;
        k += 1;
        Ok(())
    })?;
    let us = 1e6 / per_s;
    f.insert("assoc_us_per_frame".into(), json!(us));
    if let Some(fps) = f.get("frames_per_s_kinematic_48x9").and_then(Value::as_f64) {
        f.insert(
            "assoc_share_of_kinematic_48x9_frame".into(),
            json!(us * fps / 1e6),
        );
    }
    Ok(())
}

fn filters(f: &mut Map<String, Value>, secs: f64) -> anyhow::Result<()> {
    let dt = EnvConfig::default().physics.sensor_period;
    for n in [1_000usize, 1_000_000] {
        let mut cfg = PfConfig::default();
        cfg.cloud.num_particles = n;
        let mut pf = ParticleFilter::new(cfg, Room::default(), 11)?;
        // A person walking a circle at 1 m/s, detected every frame.
        let mut t = 0.0f32;
        let mut z = || {
            t += dt;
            let a = t / 1.2;
            [1.2 * a.cos(), 1.2 * a.sin()]
        };
        let per_s = rate(if n > 10_000 { secs * 2.0 } else { secs }, || {
            pf.step(&FrameInput::detection(dt, Some(z())))?;
            Ok(())
        })?;
        if n == 1_000 {
            f.insert("pf_1k_update_us".into(), json!(1e6 / per_s));
        } else {
            f.insert("pf_1m_updates_per_s".into(), json!(per_s * n as f64));
        }
    }
    Ok(())
}

fn detector(f: &mut Map<String, Value>, secs: f64) -> anyhow::Result<()> {
    // A small dataset: the network's size, not its accuracy, sets the timing. Six epochs: one
    // (about 20 steps of batch 128) was too short to time; with it, two shards read 68k-78k
    // samples/s in four runs once the one-shard training had moved to a thread of its own,
    // 91k and 97k in two runs before.
    // Episodes of 1024 frames (the reset frame and 1023 steps): the last one is the batch.
    let mut cfg = EnvConfig::default();
    cfg.episode.max_steps = 1023;
    let data = Dataset::generate(&cfg, 4, 21, 0, |_, _| {})?;
    let (train, val) = (data.select(&[0, 1, 2]), data.select(&[3]));
    let tc = TrainConfig {
        epochs: 6,
        ..TrainConfig::default()
    };
    let fit = CircleFitConfig::default();
    let twin = Twin::new(&cfg.sensors.layout(), &cfg.robot, &TwinConfig::default())?;
    let (lt, lv) = (train.associate(&twin)?, val.associate(&twin)?);
    let (train, val) = (Classed::new(&train, &lt)?, Classed::new(&val, &lv)?);
    let det = Detector::train(DetectorKind::BEST, &fit, train, val, &tc, 5)?;
    if let Detector::Network(n) = &det {
        f.insert("train_samples_per_s".into(), json!(n.samples_per_second));
    }
    // The same training with each batch split in two, a thread each (`train.shards = 2`).
    let sharded = TrainConfig { shards: 2, ..tc };
    if let Detector::Network(n) =
        Detector::train(DetectorKind::BEST, &fit, train, val, &sharded, 5)?
    {
        f.insert(
            "train_samples_per_s_2shards".into(),
            json!(n.samples_per_second),
        );
    }
    let i = (0..val.data().len())
        .find(|&i| val.sees_person(i))
        .context("no frame of the small dataset sees the person")?;
    let obs = val.data().observation(i);
    let one = rate(secs, || {
        std::hint::black_box(det.predict(&obs, val.frame(i)));
        Ok(())
    })?;
    f.insert("detector_batch1_us".into(), json!(1e6 / one));
    let per_s = rate(secs, || {
        std::hint::black_box(det.predict_dataset(val)?);
        Ok(())
    })?;
    f.insert(
        format!("detector_batch{}_us", val.data().len()),
        json!(1e6 / per_s),
    );
    Ok(())
}

/// Runs the anchor's quick pure-C loop from a temporary copy and records its figures and ours
/// over them.
fn mujoco(f: &mut Map<String, Value>, dir: &Path, secs: f64) -> anyhow::Result<()> {
    let tmp = std::env::temp_dir().join(format!("insideout-mujoco-{}", std::process::id()));
    let status = Command::new("cp")
        .arg("-r")
        .arg(dir)
        .arg(&tmp)
        .status()
        .with_context(|| format!("copying {}", dir.display()))?;
    if !status.success() {
        bail!("cannot copy the MuJoCo anchor from {}", dir.display());
    }
    // One venv for every run, so that mujoco is installed once.
    let venv = std::env::temp_dir().join("insideout-mujoco-venv");
    let out = Command::new(tmp.join("run.sh"))
        .args(["--quick", "--no-pybullet"])
        .env("ANCHOR_VENV", &venv)
        .output()
        .context("running the MuJoCo anchor's run.sh")?;
    if !out.status.success() {
        bail!(
            "the MuJoCo anchor failed: {}",
            String::from_utf8_lossy(&out.stderr)
        );
    }
    let path = tmp.join("results_c_quick.json");
    let text =
        std::fs::read_to_string(&path).with_context(|| format!("reading {}", path.display()))?;
    let rows: Vec<Value> = serde_json::from_str(&text)?;
    let field = |name: &str, stat: &str| -> anyhow::Result<f64> {
        rows.iter()
            .find(|r| r["name"] == name)
            .and_then(|r| r[stat].as_f64())
            .with_context(|| format!("{name}.{stat} missing from {}", path.display()))
    };
    // The machine is shared: compare best against best. The anchor's best repetition is its
    // "max" steps/s; ours is the better of the runs before and after it.
    for (ours_key, mj_name, mj_key) in [
        (
            "physics_rays_steps_per_s",
            "C_steps_per_s_48_rangers",
            "mujoco_physics_rays_steps_per_s",
        ),
        (
            "physics_steps_per_s",
            "C_steps_per_s_no_rangers",
            "mujoco_physics_steps_per_s",
        ),
    ] {
        let (median, best) = (field(mj_name, "median")?, field(mj_name, "max")?);
        f.insert(mj_key.into(), json!(median));
        f.insert(format!("{mj_key}_best"), json!(best));
        let before = f.get(ours_key).and_then(Value::as_f64).unwrap_or(0.0);
        let after = if ours_key == "physics_steps_per_s" {
            physics_rate(secs)?
        } else {
            physics_rays_rate(CasterKind::Analytic, secs)?
        };
        let ours = before.max(after);
        f.insert(format!("{ours_key}_best"), json!(ours));
        let ratio = mj_key
            .replace("mujoco_", "ratio_")
            .replace("_steps_per_s", "_vs_mujoco");
        f.insert(ratio, json!(ours / best));
    }
    // The env's own job, one sensor frame: ours over the anchor's, best against best.
    for (key, mode, rays) in FRAME_JOBS {
        let mj_name = format!(
            "C_frame_{}_frames_per_s",
            key.trim_start_matches("frames_per_s_")
        );
        let (median, best) = (field(&mj_name, "median")?, field(&mj_name, "max")?);
        let mj_key = format!("mujoco_{key}");
        f.insert(mj_key.clone(), json!(median));
        f.insert(format!("{mj_key}_best"), json!(best));
        let before = f.get(key).and_then(Value::as_f64).unwrap_or(0.0);
        let ours = before.max(frame_rate(mode, rays, secs)?);
        f.insert(format!("{key}_best"), json!(ours));
        f.insert(
            format!(
                "ratio_{}_vs_mujoco",
                key.trim_start_matches("frames_per_s_")
            ),
            json!(ours / best),
        );
    }
    std::fs::remove_dir_all(&tmp).ok();
    Ok(())
}
