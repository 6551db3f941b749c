//! Every tracker config through TOML: round trips, a file's defaults equal `Default` (also
//! for a partial section, nested sections included), unknown fields are errors, and
//! validation names the dotted field.

use insideout_env::{HumanConfig, Room, SensorLayout, TofConfig};
use insideout_track::{
    BodyPrior, CloudConfig, ConeModel, ConstantVelocity, GateConfig, InitConfig, KalmanFilter,
    KfConfig, MAX_PARTICLES, MotionModel, ParticleFilter, PfConfig, RandomTurn, RayModelConfig,
    RayParticleFilter, RayPfConfig, Resampling,
};
use serde::Serialize;
use serde::de::DeserializeOwned;

fn round_trip<T: Serialize + DeserializeOwned + PartialEq + std::fmt::Debug>(v: &T) {
    let text = toml::to_string(v).unwrap();
    let back: T = toml::from_str(&text).unwrap_or_else(|e| panic!("{e}\n{text}"));
    assert_eq!(&back, v, "{text}");
}

fn parse<T: DeserializeOwned>(text: &str) -> Result<T, String> {
    toml::from_str(text).map_err(|e| e.to_string())
}

#[test]
fn every_config_round_trips() {
    let human = HumanConfig::default();
    let mut no_options = PfConfig::default();
    no_options.gate.reinit_sigmas = None;
    no_options.motion = MotionModel::ConstantVelocity(ConstantVelocity {
        accel_sigma: 0.9,
        damping_tau: None,
    });
    no_options.cloud.resampling = Resampling::Residual;
    let rt = PfConfig {
        motion: MotionModel::RandomTurn(RandomTurn::default()),
        ..PfConfig::default()
    };
    for c in [
        PfConfig::default(),
        no_options,
        rt,
        PfConfig::default().matched(&human),
    ] {
        round_trip(&c);
    }
    let mut kf = KfConfig::default();
    kf.motion.damping_tau = None;
    for c in [KfConfig::default(), kf, KfConfig::default().matched(&human)] {
        round_trip(&c);
    }
    for c in [
        RayPfConfig::default(),
        RayPfConfig::exact_cone(),
        RayPfConfig::continuous_cone().matched(&human),
        RayPfConfig::exact_cone().matched(&human),
    ] {
        round_trip(&c);
    }
    round_trip(&CloudConfig::default());
    round_trip(&InitConfig::default());
    round_trip(&GateConfig::default());
    round_trip(&MotionModel::default());
    round_trip(&RayModelConfig::default());
    round_trip(&BodyPrior::default());
}

#[test]
fn empty_files_and_sections_are_the_defaults() {
    // The whole config, and each section present but empty: `Default` every time, nested
    // sections included (a nested block whose serde default differed from its parent's
    // `Default` would show here).
    assert_eq!(parse::<PfConfig>("").unwrap(), PfConfig::default());
    for s in ["[cloud]", "[init]", "[gate]"] {
        assert_eq!(parse::<PfConfig>(s).unwrap(), PfConfig::default(), "{s}");
        assert_eq!(
            parse::<KfConfig>(if s == "[cloud]" { "" } else { s }).unwrap(),
            KfConfig::default()
        );
        assert_eq!(
            parse::<RayPfConfig>(s).unwrap(),
            RayPfConfig::default(),
            "{s}"
        );
    }
    assert_eq!(parse::<KfConfig>("[motion]").unwrap(), KfConfig::default());
    for s in ["[model]", "[model.body]", "[model]\n[model.body]"] {
        assert_eq!(
            parse::<RayPfConfig>(s).unwrap(),
            RayPfConfig::default(),
            "{s}"
        );
    }
    // A motion section names its kind; alone, it gets that model's defaults, which are the
    // ray filter's (random turn) and the particle filter's (constant velocity).
    let rt = "[motion]\nkind = \"random_turn\"";
    assert_eq!(parse::<RayPfConfig>(rt).unwrap(), RayPfConfig::default());
    assert_eq!(
        parse::<RayPfConfig>(&format!("{rt}\n[motion.walk]")).unwrap(),
        RayPfConfig::default()
    );
    let cv = "[motion]\nkind = \"constant_velocity\"";
    assert_eq!(parse::<PfConfig>(cv).unwrap(), PfConfig::default());
    // Every block's serde default is its `Default`.
    assert_eq!(parse::<CloudConfig>("").unwrap(), CloudConfig::default());
    assert_eq!(parse::<InitConfig>("").unwrap(), InitConfig::default());
    assert_eq!(parse::<GateConfig>("").unwrap(), GateConfig::default());
    assert_eq!(
        parse::<RayModelConfig>("").unwrap(),
        RayModelConfig::default()
    );
    assert_eq!(parse::<BodyPrior>("").unwrap(), BodyPrior::default());
    assert_eq!(
        parse::<ConstantVelocity>("").unwrap(),
        ConstantVelocity::default()
    );
    assert_eq!(parse::<RandomTurn>("").unwrap(), RandomTurn::default());
    // And the parents use the blocks' defaults.
    assert_eq!(PfConfig::default().cloud, CloudConfig::default());
    assert_eq!(RayPfConfig::default().init, InitConfig::default());
    assert_eq!(KfConfig::default().gate, GateConfig::default());
    assert_eq!(KfConfig::default().motion, ConstantVelocity::default());
    assert_eq!(
        PfConfig::default().motion,
        MotionModel::ConstantVelocity(ConstantVelocity::default())
    );
    assert_eq!(
        RayPfConfig::default().motion,
        MotionModel::RandomTurn(RandomTurn::default())
    );
    assert_eq!(RayPfConfig::default().model, RayModelConfig::default());
    assert_eq!(RayPfConfig::default(), RayPfConfig::continuous_cone());
}

#[test]
fn partial_sections_change_only_what_they_name() {
    let c: PfConfig = parse("[cloud]\nnum_particles = 500").unwrap();
    let mut want = PfConfig::default();
    want.cloud.num_particles = 500;
    assert_eq!(c, want);

    let c: RayPfConfig =
        parse("[motion]\nkind = \"random_turn\"\n[motion.walk]\nturn_sigma = 2.0").unwrap();
    let mut t = RandomTurn::default();
    t.walk.turn_sigma = 2.0;
    assert_eq!(c.motion, MotionModel::RandomTurn(t));
    // The rest of the walk is the tracker's prior, not the simulator's walker.
    assert_ne!(
        t.walk.speed_std,
        insideout_env::WalkStats::default().speed_std
    );

    let c: RayPfConfig =
        parse("[model]\ncone = \"exact\"\n[model.body]\nradius_max = 0.3").unwrap();
    assert_eq!(c.model.cone, ConeModel::Exact);
    assert_eq!(c.model.body.radius_max, 0.3);
    assert_eq!(c.model.body.radius_min, BodyPrior::default().radius_min);
    assert_eq!(c.model.range_sigma, RayModelConfig::default().range_sigma);

    let c: KfConfig = parse("meas_sigma = 0.2\n[motion]\ndamping_tau = \"none\"").unwrap();
    assert_eq!(c.meas_sigma, 0.2);
    assert_eq!(c.motion.damping_tau, None);
    assert_eq!(
        c.motion.accel_sigma,
        ConstantVelocity::default().accel_sigma
    );
    let c: PfConfig = parse("[gate]\nreinit_sigmas = \"none\"").unwrap();
    assert_eq!(c.gate.reinit_sigmas, None);
    let c: PfConfig = parse("[gate]\nreinit_sigmas = 4").unwrap();
    assert_eq!(c.gate.reinit_sigmas, Some(4.0));
}

#[test]
fn unknown_fields_and_kinds_are_errors() {
    for (text, what) in [
        ("[cloud]\nnum_particle = 5", "num_particle"),
        ("meas_sigm = 0.1", "meas_sigm"),
        (
            "[motion]\nkind = \"random_turn\"\naccel_sigma = 1.0",
            "accel_sigma",
        ),
        (
            "[motion]\nkind = \"constant_velocity\"\npos_sigma = 1.0",
            "pos_sigma",
        ),
        (
            "[motion]\nkind = \"random_turn\"\n[motion.walk]\nspeed = 1.0",
            "speed",
        ),
        ("[motion]\nkind = \"teleport\"", "teleport"),
        ("[gate]\nreinit_sigmas = \"off\"", "off"),
    ] {
        let e = parse::<PfConfig>(text).unwrap_err();
        assert!(e.contains(what), "{text}: {e}");
    }
    let e = parse::<RayPfConfig>("[model]\ncone = \"sampled\"").unwrap_err();
    assert!(e.contains("sampled"), "{e}");
    let e = parse::<RayPfConfig>("[model.body]\nradius = 0.2").unwrap_err();
    assert!(e.contains("radius"), "{e}");
    let e = parse::<KfConfig>("[motion]\nkind = \"constant_velocity\"").unwrap_err();
    assert!(e.contains("kind"), "{e}");
}

#[test]
fn validation_names_the_dotted_field() {
    let room = Room::default();
    let layout: SensorLayout = TofConfig::default().layout();
    let pf = |text: &str| {
        ParticleFilter::new(parse(text).unwrap(), room, 0)
            .unwrap_err()
            .field()
            .unwrap()
            .to_string()
    };
    assert_eq!(pf("[cloud]\nnum_particles = 0"), "cloud.num_particles");
    assert_eq!(
        pf("[cloud]\nnum_particles = 4000000000"),
        "cloud.num_particles"
    );
    assert_eq!(pf("[cloud]\ness_threshold = 2.0"), "cloud.ess_threshold");
    assert_eq!(pf("[init]\npos_sigma = -1.0"), "init.pos_sigma");
    assert_eq!(pf("[gate]\nreinit_sigmas = 0.0"), "gate.reinit_sigmas");
    assert_eq!(pf("meas_sigma = 0.0"), "meas_sigma");
    assert_eq!(
        pf("[motion]\nkind = \"constant_velocity\"\ndamping_tau = 0.0"),
        "motion.damping_tau"
    );
    assert_eq!(
        pf("[motion]\nkind = \"random_turn\"\n[motion.walk]\nspeed_max = 5.0"),
        "motion.walk.speed_max"
    );
    assert_eq!(
        pf("[motion]\nkind = \"random_turn\"\n[motion.walk]\nspeed_min = 2.5"),
        "motion.walk.speed_min"
    );
    let ray = |text: &str| {
        RayParticleFilter::new(parse(text).unwrap(), room, &layout, 0)
            .unwrap_err()
            .field()
            .unwrap()
            .to_string()
    };
    assert_eq!(
        ray("[model.body]\nradius_min = 0.0"),
        "model.body.radius_min"
    );
    assert_eq!(
        ray("[model.body]\nradius_max = 0.1"),
        "model.body.radius_max"
    );
    assert_eq!(ray("[model.body]\nheight = 0.3"), "model.body.height");
    assert_eq!(ray("[model]\nmiss_sigma = 0.0"), "model.miss_sigma");
    assert_eq!(ray("[model]\noutlier_prob = 1.5"), "model.outlier_prob");
    assert_eq!(
        ray("[motion]\nkind = \"random_turn\"\npos_sigma = -0.1"),
        "motion.pos_sigma"
    );
    let kf = |text: &str| {
        KalmanFilter::new(parse(text).unwrap(), room)
            .unwrap_err()
            .field()
            .unwrap()
            .to_string()
    };
    assert_eq!(kf("[motion]\naccel_sigma = -1.0"), "motion.accel_sigma");
    assert_eq!(kf("[init]\nvel_sigma = 0.0"), "init.vel_sigma");
    assert_eq!(kf("[gate]\nreject_margin = -1.0"), "gate.reject_margin");
    // The particle limit is a named, cheap error, not an allocation failure.
    let e = ParticleFilter::new(
        parse("[cloud]\nnum_particles = 4000000000").unwrap(),
        room,
        0,
    )
    .unwrap_err()
    .to_string();
    assert!(
        e.contains("cloud.num_particles") && e.contains(&MAX_PARTICLES.to_string()),
        "{e}"
    );
}

#[test]
fn matched_configs_set_the_priors_and_keep_the_rest() {
    // A person unlike the defaults, so every matched value differs from its default.
    let mut human = HumanConfig::default();
    human.walk.speed_mean = 0.6;
    human.walk.speed_std = 0.1;
    human.walk.turn_sigma = 0.5;
    human.body.radius = 0.3;
    human.body.height = 1.9;
    let w = human.walk;
    // ConstantVelocity::matched's closed form: 1.6 × the walk's acceleration spread.
    let q = 0.5 * (0.6f32 * 0.6 + 0.1 * 0.1) * 0.5 * 0.5 + 0.1 * 0.1 / w.speed_tau;
    let cv = ConstantVelocity {
        accel_sigma: 1.6 * q.sqrt(),
        damping_tau: Some(2.0 / (0.5 * 0.5)),
    };
    let close = |a: &ConstantVelocity| {
        (a.accel_sigma - cv.accel_sigma).abs() < 1e-5 && a.damping_tau == cv.damping_tau
    };

    let mut pf = PfConfig {
        meas_sigma: 0.2,
        ..PfConfig::default()
    };
    pf.cloud.num_particles = 500;
    let m = pf.clone().matched(&human);
    let MotionModel::ConstantVelocity(got) = m.motion else {
        panic!("{m:?}")
    };
    assert!(close(&got), "{got:?} against {cv:?}");
    assert_eq!(
        (m.meas_sigma, m.cloud, m.init, m.gate),
        (0.2, pf.cloud, pf.init, pf.gate)
    );

    let kf = KfConfig {
        meas_sigma: 0.2,
        ..KfConfig::default()
    };
    let m = kf.clone().matched(&human);
    assert!(close(&m.motion), "{:?} against {cv:?}", m.motion);
    assert_eq!((m.meas_sigma, m.init, m.gate), (0.2, kf.init, kf.gate));

    let mut ray = RayPfConfig::default();
    ray.cloud.num_particles = 500;
    let m = ray.clone().matched(&human);
    let MotionModel::RandomTurn(rt) = m.motion else {
        panic!("{m:?}")
    };
    assert_eq!(rt.walk, w);
    assert_eq!(rt.pos_sigma, RandomTurn::default().pos_sigma);
    let b = m.model.body;
    assert_eq!((b.radius_min, b.radius_max, b.height), (0.3, 0.3, 1.9));
    assert_eq!((b.radius_jitter, b.radius_spread_min), (0.0, 0.0));
    assert_eq!((m.cloud, m.init, m.gate), (ray.cloud, ray.init, ray.gate));
    assert_eq!(m.model.cone, ray.model.cone);
}
