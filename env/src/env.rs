//! [`Env`]: the UR10 with its ToF rings and a walking person, behind Gymnasium's contract.
//!
//! ## Description
//! A UR10 arm on the floor moves to uniform random joint targets (the paper's setup) while a
//! person walks around it. Three rings of 16 time-of-flight rangers on the arm's links look
//! outward; the task is to find the person's floor position from their sparse returns.
//!
//! ## Action
//! [`Action::Auto`] (default): the paper's random joint targets, re-drawn every 2–4 s.
//! [`Action::AutoScaled`]`(s)`: the same at a speed override `s` in [0, 1] (the UR speed
//! slider: joint speed limits and the targets' clock scaled by `s`, slowing and stopping at the
//! acceleration limit). [`Action::JointTargets`]: six joint targets (rad) inside
//! [`Env::action_space`]. Either way the commanded target moves toward the goal no faster than
//! the UR10's joint speed limits.
//!
//! ## Observation
//! [`Observation::readings`]: one [`Reading`](crate::Reading) per single-zone sensor and per
//! zone of a multizone sensor, in [`Env::sensor_layout`] order (ring 0's 16 sensors, then ring
//! 1's...; a multizone sensor's zones together), each with its distance, label, status,
//! reported range sigma and the sensor's world-frame pose; plus the joint angles and
//! velocities.
//! No ground truth: the person's pose, the arm's targets and the true hit points are in
//! [`Info`]. Flattened by [`Observation::write_flat`] (the [`Env::observation_space`] order):
//!
//! | index | meaning | unit | range |
//! |---|---|---|---|
//! | 0..S | reading distance (`max_range` = no return): one per single-zone sensor, one per zone of a multizone sensor | m | [0, that reading's max_range] |
//! | S..S+6 | joint angles, base to wrist 3 | rad | [-2π, 2π] |
//! | S+6..S+12 | joint velocities | rad/s | ±1.5 × speed limit |
//!
//! ## Reward
//! The minimum distance between the person's capsule and any arm link's capsule surface (m);
//! negative when they overlap. It is what speed-and-separation monitoring keeps positive.
//!
//! ## Start state
//! Joint angles uniform in the target ranges, at rest (a dynamic arm held by its servos until
//! its gravity sag has settled); the person uniform in the room (outside the keep-out disc),
//! random heading, mean speed.
//!
//! ## Episode end
//! `truncated` after `episode.max_steps` steps (default 2000 = 60 s). `terminated` only when
//! `episode.terminate_on_contact` is set and an arm link touches the person.
//!
//! ## Timing
//! One step is one sensor period (default 30 ms = 15 physics steps of 2 ms). Bodies move, the
//! physics steps, and the rays are cast after the last physics step: rapier's queries see the
//! world as of the last step. Every sensor reports once per step, so the step follows the
//! slowest sensor: with multizone rings `physics.sensor_period` must be at least their frame
//! period (an 8×8 grid at 15 Hz: 68 ms), and a faster sensor reports its latest frame.
//!
//! ## Seeding
//! `reset(Some(seed))` re-seeds the env's generator; `reset(None)` continues it (from OS entropy
//! if the env was never seeded). Robot, walk and sensor noise draw from separate streams derived
//! from the episode seed, so changing the sensor model leaves the trajectories unchanged.

use rand::{RngExt, SeedableRng, rngs::StdRng};
use rapier3d::prelude::{Pose, Vector};
use serde::{Deserialize, Serialize};

use crate::action::{Action, check_scale, check_targets};
use crate::body::Body;
use crate::capsule::segment_distance;
use crate::caster::Caster;
use crate::config::EnvConfig;
use crate::crowd::Crowd;
use crate::error::{ConfigError, EnvError};
use crate::footprint::Footprints;
use crate::human::{HumanPose, Walker};
use crate::info::{Info, PersonTruth, RobotState};
use crate::label::Label;
use crate::observation::Observation;
use crate::reading::Reading;
use crate::robot::{ArmMode, LinkCapsule, NUM_JOINTS, TargetGenerator, uniform};
use crate::robot_model::RobotModel;
use crate::sensor::{Return, Sensor, SensorLayout};
use crate::space::BoxSpace;
use crate::tof::make_reading;
use crate::walk::WalkStep;
use crate::world::{FLOOR_HEIGHT, World};

/// The joint speed (rad/s, from the change of angle over one physics step) below which a
/// dynamic arm counts as settled at reset. Read from the angles, not the reported joint
/// velocities: the joint motors the servos replaced left those at up to 0.018 rad/s while the
/// angles stood still (the servos: 0.0008 rad/s, over ten resets; `env/tests/arm_motion.rs`).
const SETTLED_SPEED: f32 = 1e-3;

/// How long (s) a dynamic arm's joints must stay below [`SETTLED_SPEED`] to count as settled.
const SETTLED_FOR: f32 = 0.05;

/// The longest a dynamic arm is held to settle at reset (s): about twice the slowest settling
/// measured at the defaults (0.42 s), whatever `physics.dt`.
const SETTLE_TIME: f32 = 1.0;

/// The result of [`Env::step`].
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Step {
    /// What the robot senses after the step.
    pub observation: Observation,
    /// Minimum human–arm separation (m); see the module docs.
    pub reward: f32,
    /// A real end of the episode (contact, when `terminate_on_contact`).
    pub terminated: bool,
    /// The time limit was reached.
    pub truncated: bool,
    /// Ground truth.
    pub info: Info,
}

/// The environment. See the module docs for the full contract.
pub struct Env {
    cfg: EnvConfig,
    layout: SensorLayout,
    pub(crate) sensors: Vec<Sensor>,
    /// The arm's published model (built in, or the config's URDF), read once.
    model: RobotModel,
    pub(crate) world: World,
    pub(crate) caster: Caster,
    /// Each sensor's nearest sampled return of the scan under way (one per sensor, kept to
    /// spare an allocation per step).
    returns: Vec<Option<Return>>,
    /// Each person's walk, in id order (person 0 the config's `human`).
    walkers: Vec<Walker>,
    /// Per person, where the cell's fixtures leave them no room: what their walker keeps out
    /// of (for their body of this episode).
    footprints: Vec<Footprints>,
    /// Per person, their walk law at `physics.dt`.
    walk_steps: Vec<WalkStep>,
    /// The people and the arm's links as the walkers see them, brought up to date every
    /// physics step when there is more than one person or someone watches the arm (the links
    /// of a kinematic arm that has not moved are kept).
    crowd: Crowd,
    /// Whether some person keeps clear of the arm (the crowd then carries its links).
    watch_arm: bool,
    targets: TargetGenerator,
    automatic: bool,
    /// A speed override on its way to the arm ([`crate::RobotConfig::override_delay`]) and the
    /// physics step of the frame it arrives at (none on an episode's first step).
    pending_scale: Option<(f32, usize)>,
    seed_rng: StdRng,
    seeded: bool,
    robot_rng: StdRng,
    /// Per person, the stream their body and walk draw from (person 0: the episode's walk
    /// stream, as before there were several people).
    human_rngs: Vec<StdRng>,
    sensor_rng: StdRng,
    obs: Observation,
    info: Info,
    done: bool,
}

/// The world poses of the arm's links (0 = base) at joint angles `q`: where the kinematic
/// arm is posed, from the same forward kinematics.
fn link_poses_at(model: &RobotModel, q: &[f32; NUM_JOINTS]) -> [Pose; NUM_JOINTS + 1] {
    let fk = model.forward_kinematics(q);
    std::array::from_fn(|i| if i == 0 { Pose::IDENTITY } else { fk[i - 1] })
}

/// A fresh world of `cfg`: the arm at `q0`, the fixtures, and every person where their walker
/// stands (person 0 before the fixtures, the others after them, so that a cell of one person
/// is the world it always was).
fn build_world(
    cfg: &EnvConfig,
    model: &RobotModel,
    walkers: &[Walker],
    q0: &[f32; NUM_JOINTS],
) -> World {
    let first = &walkers[0];
    let (x, y) = (first.pose.x, first.pose.y);
    let mut world = World::new(&cfg.physics, &cfg.robot, model, &first.body, q0, x, y);
    world.add_fixtures(&cfg.cell);
    let others: Vec<(Body, [f32; 2])> = walkers[1..]
        .iter()
        .map(|w| (w.body, [w.pose.x, w.pose.y]))
        .collect();
    world.add_people(&others);
    world
}

/// The crowd's links: the arm's capsules at `poses`, world frame.
fn fill_links(crowd: &mut Crowd, capsules: &[LinkCapsule], poses: &[Pose]) {
    crowd.set_links(capsules.iter().map(|c| {
        let p = &poses[c.link];
        (p.transform_point(c.a), p.transform_point(c.b), c.radius)
    }));
}

/// Derives independent stream seeds from one episode seed (SplitMix64 finaliser).
fn stream_seed(seed: u64, stream: u64) -> u64 {
    let mut z = seed.wrapping_add(stream.wrapping_mul(0x9E37_79B9_7F4A_7C15));
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

impl Env {
    /// Builds an environment after validating `cfg`. Call [`Env::reset`] before stepping.
    pub fn new(mut cfg: EnvConfig) -> Result<Env, ConfigError> {
        cfg.validate()?;
        let model = RobotModel::from_config(&cfg.robot)?;
        cfg.robot = model.limit(&cfg.robot)?;
        let sensors = cfg.sensors.place(&model);
        let mut rng = StdRng::seed_from_u64(0);
        let q0 = std::array::from_fn(|j| (cfg.robot.joint_low[j] + cfg.robot.joint_high[j]) / 2.0);
        let footprints: Vec<Footprints> = cfg
            .persons()
            .map(|p| Footprints::new(&cfg.cell, &p.body))
            .collect();
        // Placeholders until the first reset places everyone.
        let walkers: Vec<Walker> = cfg
            .persons()
            .zip(&footprints)
            .map(|(p, f)| Walker::start(p, p.body, &cfg.room, f, &Crowd::default(), &mut rng))
            .collect();
        let world = build_world(&cfg, &model, &walkers, &q0);
        let watch_arm = cfg.persons().any(|p| p.avoid_arm);
        let targets = TargetGenerator::new(&cfg.robot, q0, &mut rng);
        let n = sensors.len();
        let persons = walkers.len();
        Ok(Env {
            layout: cfg.sensors.layout(),
            sensors,
            model,
            world,
            caster: Caster::default(),
            returns: vec![None; n],
            walkers,
            footprints,
            walk_steps: cfg.persons().map(|p| p.walk.step(cfg.physics.dt)).collect(),
            crowd: Crowd::default(),
            watch_arm,
            targets,
            automatic: true,
            pending_scale: None,
            seed_rng: StdRng::seed_from_u64(0),
            seeded: false,
            robot_rng: StdRng::seed_from_u64(0),
            human_rngs: (0..persons).map(|_| StdRng::seed_from_u64(0)).collect(),
            sensor_rng: rng,
            obs: Observation {
                readings: vec![Reading::default(); n],
                ..Observation::default()
            },
            info: Info {
                true_hits: vec![[0.0; 3]; n],
                labels: vec![Label::NoReturn; n],
                hit_person: vec![None; n],
                people: vec![PersonTruth::default(); persons],
                ..Info::default()
            },
            done: true,
            cfg,
        })
    }

    /// The configuration this env was built with.
    pub fn config(&self) -> &EnvConfig {
        &self.cfg
    }

    /// Every sensor's mounting and cone, in reading order: what a ray-level model of the
    /// readings is given.
    pub fn sensor_layout(&self) -> &SensorLayout {
        &self.layout
    }

    /// The latest observation (as returned by the last `reset`/`step`).
    pub fn observation(&self) -> &Observation {
        &self.obs
    }

    /// The latest ground truth.
    pub fn info(&self) -> &Info {
        &self.info
    }

    /// The arm's model: its chain, capsules, masses and limits (the config's `robot.model` or
    /// `robot.urdf`, read when the env was built).
    pub fn robot_model(&self) -> &RobotModel {
        &self.model
    }

    /// The arm's link capsules (link frames): for rendering and separation monitoring.
    pub fn capsules(&self) -> &[LinkCapsule] {
        self.model.capsules()
    }

    /// Starts a new episode. `Some(seed)` re-seeds (bit-identical episodes for equal seeds and
    /// configs on the same build and machine); `None` continues the env's generator.
    pub fn reset(&mut self, seed: Option<u64>) -> (Observation, Info) {
        self.reset_in_place(seed);
        (self.obs.clone(), self.info.clone())
    }

    /// [`Env::reset`] without copying the observation out; read it with [`Env::observation`].
    pub fn reset_in_place(&mut self, seed: Option<u64>) {
        match seed {
            Some(s) => {
                self.seed_rng = StdRng::seed_from_u64(s);
                self.seeded = true;
            }
            None if !self.seeded => {
                self.seed_rng = rand::make_rng::<StdRng>();
                self.seeded = true;
            }
            None => {}
        }
        let episode_seed: u64 = self.seed_rng.random();
        self.robot_rng = StdRng::seed_from_u64(stream_seed(episode_seed, 1));
        for (k, rng) in self.human_rngs.iter_mut().enumerate() {
            // Person 0 keeps stream 2; the others take streams 16, 17, ... past it.
            let stream = if k == 0 { 2 } else { 15 + k as u64 };
            *rng = StdRng::seed_from_u64(stream_seed(episode_seed, stream));
        }
        self.sensor_rng = StdRng::seed_from_u64(stream_seed(episode_seed, 3));
        let r = &self.cfg.robot;
        let q0: [f32; NUM_JOINTS] =
            std::array::from_fn(|j| uniform(&mut self.robot_rng, r.joint_low[j], r.joint_high[j]));
        self.targets = TargetGenerator::new(r, q0, &mut self.robot_rng);
        self.automatic = true;
        self.pending_scale = None;
        self.start_people(&q0);
        // A fresh world: no broad-phase, island or warm-start state carries over between episodes.
        self.world = build_world(&self.cfg, &self.model, &self.walkers, &q0);
        let r = &self.cfg.robot;
        // One physics step at rest so the query pipeline sees the scene (rapier's queries lag a step).
        self.world.command(r, &q0, &[0.0; NUM_JOINTS]);
        self.world.step();
        if r.mode == ArmMode::Dynamic {
            self.settle();
        }
        self.info.human = HumanPose::default();
        self.info.robot = RobotState::default();
        self.info.min_separation = 0.0;
        self.info.time = 0.0;
        self.info.step = 0;
        self.info.episode_seed = episode_seed;
        self.done = false;
        self.sense();
    }

    /// Draws this episode's bodies and starting points, person 0 first: each clear of the
    /// people placed before them and, for a person who watches the arm, of the arm at `q0`.
    fn start_people(&mut self, q0: &[f32; NUM_JOINTS]) {
        self.crowd.people.clear();
        self.crowd.clear_links();
        if self.watch_arm {
            fill_links(
                &mut self.crowd,
                self.model.capsules(),
                &link_poses_at(&self.model, q0),
            );
        }
        for (k, person) in self.cfg.persons().enumerate() {
            let rng = &mut self.human_rngs[k];
            let body = person.episode_body(rng);
            if person.draw_body {
                self.footprints[k] = Footprints::new(&self.cfg.cell, &body);
            }
            let w = Walker::start(
                person,
                body,
                &self.cfg.room,
                &self.footprints[k],
                &self.crowd,
                rng,
            );
            self.crowd.people.push(([w.pose.x, w.pose.y], body.radius));
            self.walkers[k] = w;
        }
    }

    /// Whether the walkers need the [`Crowd`]: more than one person, or one who watches the arm.
    fn crowded(&self) -> bool {
        self.walkers.len() > 1 || self.watch_arm
    }

    /// Holds a dynamic arm at its start pose until it is still. Placed at rest, it sags under
    /// gravity and rings (up to 0.24 rad/s, for up to about 0.4 s, measured with the joint
    /// motors the servos replaced) before its servos hold it; a real arm holds its pose before
    /// a cell starts, so the first frame must not see that ringing (a safety monitor would
    /// score it as the arm moving). Physics steps until no joint angle has changed faster
    /// than [`SETTLED_SPEED`] for [`SETTLED_FOR`] (one still step is not enough: a ringing
    /// joint stands still at each turn), for at most [`SETTLE_TIME`]; the walk and the clock
    /// wait. A non-finite angle never counts as still.
    fn settle(&mut self) {
        let dt = self.cfg.physics.dt;
        // Below 1 µrad (a few f32 steps of an angle near π) a change is rounding, not motion.
        let per_step = (SETTLED_SPEED * dt).max(1e-6);
        let needed = (SETTLED_FOR / dt).ceil() as usize;
        let limit = (SETTLE_TIME / dt).ceil() as usize;
        let (mut q, mut still) = (self.world.joint_angles(), 0);
        for _ in 0..limit {
            self.world.step();
            let now = self.world.joint_angles();
            let at_rest = (0..NUM_JOINTS).all(|j| (now[j] - q[j]).abs() < per_step);
            q = now;
            still = if at_rest { still + 1 } else { 0 };
            if still >= needed {
                break;
            }
        }
    }

    /// Advances one sensor period. Errors on an invalid action or after the episode ended.
    pub fn step(&mut self, action: &Action) -> Result<Step, EnvError> {
        let mut out = Step::default();
        self.step_into(action, &mut out)?;
        Ok(out)
    }

    /// [`Env::step`] into a caller-owned [`Step`], reusing its buffers: no allocation per step.
    pub fn step_into(&mut self, action: &Action, out: &mut Step) -> Result<(), EnvError> {
        self.advance(action)?;
        out.observation.copy_from(&self.obs);
        out.reward = self.info.min_separation;
        out.terminated = self.cfg.episode.terminate_on_contact && self.info.min_separation <= 0.0;
        out.truncated = self.info.step >= self.cfg.episode.max_steps;
        out.info.copy_from(&self.info);
        self.done = out.terminated || out.truncated;
        Ok(())
    }

    /// Teleports the arm to joint angles `q` (rad, at rest, holding there) and the person to floor
    /// point (`x`, `y`) (m, standing still), steps the physics once so the rays see it, and senses.
    /// For tests and scripted scenes; the episode goes on from there. Unlike [`Env::reset`] it
    /// does not let a dynamic arm settle, so the rays see the links at `q` itself; the servos then
    /// hold the arm against gravity, ringing for a few tenths of a second.
    pub fn set_state(
        &mut self,
        q: [f32; NUM_JOINTS],
        x: f32,
        y: f32,
    ) -> Result<&Observation, EnvError> {
        check_targets(&self.cfg.robot, &q)?;
        let r = &self.cfg.robot;
        if !(x.is_finite()
            && y.is_finite()
            && self.cfg.room.contains([x, y])
            && self.footprints[0].contains([x, y]))
        {
            return Err(EnvError::Config(ConfigError::invalid(
                "human position",
                (x, y),
                "must lie inside the room, outside the keep-out disc and clear of the cell's fixtures",
            )));
        }
        self.targets.goal = q;
        self.targets.commanded = q;
        self.targets.commanded_rate = [0.0; NUM_JOINTS];
        self.automatic = false;
        let w = &mut self.walkers[0];
        w.pose = HumanPose {
            x,
            y,
            heading: w.pose.heading,
            vx: 0.0,
            vy: 0.0,
        };
        self.world.set_joint_angles(&q);
        self.world.command(r, &q, &[0.0; NUM_JOINTS]);
        self.world.set_human(0, x, y);
        self.world.step();
        self.sense();
        Ok(&self.obs)
    }

    /// Whether the episode has ended (a `reset` is due).
    pub fn is_done(&self) -> bool {
        self.done
    }

    fn advance(&mut self, action: &Action) -> Result<(), EnvError> {
        self.apply_action(action)?;
        self.advance_physics();
        self.info.step += 1;
        self.info.time = self.info.step as f32 * self.cfg.physics.sensor_period;
        self.sense();
        if !self.info.min_separation.is_finite()
            || self.obs.joint_angles.iter().any(|q| !q.is_finite())
        {
            self.done = true;
            return Err(EnvError::Diverged {
                time: self.info.time,
                what: "arm state",
            });
        }
        Ok(())
    }

    /// Checks the episode is running and takes on `action`'s targets.
    pub(crate) fn apply_action(&mut self, action: &Action) -> Result<(), EnvError> {
        if self.done {
            return Err(EnvError::NeedsReset);
        }
        let scale = match action {
            Action::Auto => 1.0,
            Action::AutoScaled(s) => {
                check_scale(*s)?;
                *s
            }
            Action::JointTargets(q) => {
                check_targets(&self.cfg.robot, q)?;
                self.automatic = false;
                self.targets.goal = *q;
                1.0
            }
        };
        if !matches!(action, Action::JointTargets(_)) && !self.automatic {
            self.automatic = true;
            self.targets.draw(&self.cfg.robot, &mut self.robot_rng);
        }
        let delay = (self.cfg.robot.override_delay / self.cfg.physics.dt).round() as usize;
        // The first step of an episode: no override was in flight, the first one holds from
        // the start (the arm rests at reset).
        let first = self.info.step == 0;
        if matches!(action, Action::JointTargets(_)) || delay == 0 || first {
            self.targets.speed_scale = scale;
            self.pending_scale = None;
        } else {
            self.pending_scale = Some((scale, delay));
        }
        Ok(())
    }

    /// One sensor period of targets, walk and physics. Dynamic arm: a rapier step every `dt`
    /// with the servos on the commanded trajectory. Kinematic arm: the trajectory and then the
    /// walk advance every `dt` as in dynamic mode (the same draws: the two draw from streams
    /// of their own), and one rapier step at the end poses the links and the person where they
    /// are then: nothing in between is observed, and people who watch the arm keep clear of
    /// the pose it takes there, the only one the world ever holds.
    pub(crate) fn advance_physics(&mut self) {
        let dt = self.cfg.physics.dt;
        let dynamic = self.cfg.robot.mode == ArmMode::Dynamic;
        for i in 0..self.cfg.physics.substeps() {
            if let Some((scale, at)) = self.pending_scale
                && i >= at
            {
                self.targets.speed_scale = scale;
                self.pending_scale = None;
            }
            self.targets
                .advance(&self.cfg.robot, dt, self.automatic, &mut self.robot_rng);
            if dynamic {
                self.world.command(
                    &self.cfg.robot,
                    &self.targets.commanded,
                    &self.targets.commanded_rate,
                );
            }
            if dynamic {
                self.walk(dynamic, dt);
                self.place_people();
                self.world.step();
            }
        }
        if !dynamic {
            // The walk after the trajectory: the walkers keep clear of the arm where the
            // period's end poses it, so its links are worked out once a period, not once a
            // physics step.
            for _ in 0..self.cfg.physics.substeps() {
                self.walk(dynamic, dt);
            }
            self.world.command(
                &self.cfg.robot,
                &self.targets.commanded,
                &self.targets.commanded_rate,
            );
            self.place_people();
            self.world.step();
        }
    }

    /// One physics step of every person's walk. With a crowd, each walker sees the others
    /// where they are (those before it in id order already moved) and the arm's links where
    /// they are at this step: the dynamic arm's bodies as of the last physics step, the
    /// kinematic arm at the angles it is posed at at the end of the period.
    fn walk(&mut self, dynamic: bool, dt: f32) {
        if !self.crowded() {
            self.walkers[0].advance(
                &self.walk_steps[0],
                &self.cfg.room,
                &self.footprints[0],
                None,
                dt,
                &mut self.human_rngs[0],
            );
            return;
        }
        self.crowd.people.clear();
        self.crowd.people.extend(
            self.walkers
                .iter()
                .map(|w| ([w.pose.x, w.pose.y], w.body.radius)),
        );
        if self.watch_arm {
            if dynamic {
                fill_links(
                    &mut self.crowd,
                    self.model.capsules(),
                    &self.world.link_poses(),
                );
            } else if !self.crowd.links_are_at(&self.targets.commanded) {
                // The kinematic arm holds the period's end angles for the whole walk of a
                // period (and for whole periods while it waits at a goal): its links are
                // worked out once for them.
                let q = self.targets.commanded;
                fill_links(
                    &mut self.crowd,
                    self.model.capsules(),
                    &link_poses_at(&self.model, &q),
                );
                self.crowd.note_links_at(&q);
            }
        }
        for (k, w) in self.walkers.iter_mut().enumerate() {
            w.advance(
                &self.walk_steps[k],
                &self.cfg.room,
                &self.footprints[k],
                Some((&self.crowd, k)),
                dt,
                &mut self.human_rngs[k],
            );
            self.crowd.people[k].0 = [w.pose.x, w.pose.y];
        }
    }

    /// Every person's capsule where their walk is, at the next physics step.
    fn place_people(&mut self) {
        for (k, w) in self.walkers.iter().enumerate() {
            self.world.set_human(k, w.pose.x, w.pose.y);
        }
    }

    /// Casts the rays and fills the observation and ground truth from the current world.
    fn sense(&mut self) {
        self.caster
            .prepare(self.cfg.sensors.caster, &mut self.world);
        let poses = self.world.link_poses();
        let (sensors, layout, obs, info, rng) = (
            &self.sensors,
            &self.layout.sensors,
            &mut self.obs,
            &mut self.info,
            &mut self.sensor_rng,
        );
        let tof = &self.cfg.sensors;
        let returns = &mut self.returns;
        self.caster.scan(
            tof.caster,
            &self.world,
            sensors,
            &poses,
            tof.scan_range(),
            |i, ret| returns[i] = ret,
        );
        for (i, s) in sensors.iter().enumerate() {
            let cone = &layout[i].cone;
            let pose = &poses[s.link];
            let mut ret = returns[i];
            let mut floor_dir = None;
            // The floor ray: where the field comes nearest the floor, unless a sampled ray
            // already returned nearer than that point, which is then the reading either way.
            let origin = pose.transform_point(s.origin);
            if tof.floor_ray
                && let Some((range, dir)) = s.field.moved(pose).nearest_on_plane(
                    origin,
                    Vector::Z,
                    FLOOR_HEIGHT,
                    cone.max_range,
                )
                && ret.is_none_or(|r| range < r.distance)
                // Nothing beyond the floor point matters: the floor is hit there.
                && let Some(hit) = self.caster.cast_ray(
                    tof.caster,
                    &self.world,
                    origin,
                    dir,
                    s.link,
                    range * (1.0 + 1e-4) + 1e-4,
                )
                && ret.is_none_or(|r| hit.distance < r.distance)
            {
                ret = Some(hit);
                floor_dir = Some(dir);
            }
            (info.true_hits[i], info.labels[i]) =
                make_reading(cone, s, pose, ret, floor_dir, rng, &mut obs.readings[i]);
        }
        self.obs.joint_angles = self.world.joint_angles();
        self.obs.joint_velocities = self.world.joint_velocities();
        self.obs.time = self.info.time;
        self.obs.joints_time = self.info.time;
        for w in &mut self.walkers {
            w.resolve_heading();
        }
        self.info.human = self.walkers[0].pose;
        self.info.robot = RobotState {
            joint_angles: self.obs.joint_angles,
            joint_velocities: self.obs.joint_velocities,
            commanded: self.targets.commanded,
            goal: self.targets.goal,
        };
        let mut closest = f32::INFINITY;
        for (k, w) in self.walkers.iter().enumerate() {
            let separation = self.separation(w, &poses);
            closest = closest.min(separation);
            self.info.people[k] = PersonTruth {
                id: k as u16,
                pose: w.pose,
                body: w.body,
                activity: w.activity(),
                separation,
            };
        }
        self.info.min_separation = closest;
        self.attribute_person_returns();
    }

    /// The separation (m) between a person's capsule and the nearest of the arm's.
    fn separation(&self, w: &Walker, poses: &[Pose]) -> f32 {
        let b = &w.body;
        let (x, y) = (w.pose.x, w.pose.y);
        let (z0, z1) = b.axis_ends();
        let (hp, hq) = (Vector::new(x, y, z0), Vector::new(x, y, z1));
        let mut closest = f32::INFINITY;
        for c in self.model.capsules() {
            let p = &poses[c.link];
            let (a, e) = (p.transform_point(c.a), p.transform_point(c.b));
            // A capsule whose box is plainly farther from the person's axis than the nearest
            // so far (by 0.1 mm, more than the squares' rounding) cannot lower the minimum.
            let gap =
                |lo: f32, hi: f32, s: f32, t: f32| (s.min(t) - hi).max(lo - s.max(t)).max(0.0);
            let (gx, gy, gz) = (
                gap(x, x, a.x, e.x),
                gap(y, y, a.y, e.y),
                gap(z0, z1, a.z, e.z),
            );
            let beat = closest + c.radius + b.radius + 1e-4;
            if beat > 0.0 && gx * gx + gy * gy + gz * gz >= beat * beat {
                continue;
            }
            closest = closest.min(segment_distance(a, e, hp, hq) - c.radius - b.radius);
        }
        closest
    }

    /// Fills `info.hit_person`: for each return labelled the person, the person whose capsule
    /// surface its true hit lies on (the nearest to it, signed: a sensor inside a capsule is
    /// that person's). People never overlap, so the nearest is the one the ray hit.
    fn attribute_person_returns(&mut self) {
        let info = &mut self.info;
        for (i, slot) in info.hit_person.iter_mut().enumerate() {
            *slot = (info.labels[i] == Label::Human).then(|| {
                if self.walkers.len() == 1 {
                    return 0;
                }
                let h = Vector::from(info.true_hits[i]);
                let mut best = (f32::INFINITY, 0u16);
                for (k, w) in self.walkers.iter().enumerate() {
                    // Farther on the floor than the nearest so far (by 0.1 mm, more than the
                    // squares' rounding): this person cannot be nearer.
                    let (dx, dy) = (h.x - w.pose.x, h.y - w.pose.y);
                    let beat = best.0 + w.body.radius + 1e-4;
                    if beat > 0.0 && dx * dx + dy * dy >= beat * beat {
                        continue;
                    }
                    let (z0, z1) = w.body.axis_ends();
                    let (a, b) = (
                        Vector::new(w.pose.x, w.pose.y, z0),
                        Vector::new(w.pose.x, w.pose.y, z1),
                    );
                    let d = segment_distance(a, b, h, h) - w.body.radius;
                    if d < best.0 {
                        best = (d, k as u16);
                    }
                }
                best.1
            });
        }
    }

    /// The flat observation's bounds (see the table in the module docs).
    pub fn observation_space(&self) -> BoxSpace {
        let n = self.sensors.len();
        let tau = std::f32::consts::TAU;
        let mut low = vec![0.0; n];
        let mut high: Vec<f32> = self
            .layout
            .sensors
            .iter()
            .map(|s| s.cone.max_range)
            .collect();
        let mut names: Vec<String> = self
            .layout
            .sensors
            .iter()
            .enumerate()
            .map(|(i, s)| match s.cone.zone {
                None => format!("sensor[{i}].distance (m)"),
                Some(z) => format!("sensor[{i}].zone[{},{}].distance (m)", z.i, z.j),
            })
            .collect();
        for j in 0..NUM_JOINTS {
            low.push(-tau);
            high.push(tau);
            names.push(format!("joint[{j}].angle (rad)"));
        }
        for j in 0..NUM_JOINTS {
            let v = 1.5 * self.cfg.robot.max_speed[j];
            low.push(-v);
            high.push(v);
            names.push(format!("joint[{j}].velocity (rad/s)"));
        }
        BoxSpace { low, high, names }
    }

    /// The bounds of [`Action::JointTargets`]: the configured target ranges (rad).
    pub fn action_space(&self) -> BoxSpace {
        let r = &self.cfg.robot;
        BoxSpace {
            low: r.joint_low.to_vec(),
            high: r.joint_high.to_vec(),
            names: (0..NUM_JOINTS)
                .map(|j| format!("joint[{j}].target (rad)"))
                .collect(),
        }
    }
}
