//! Faults to a safe state (`insideout safety --faults`): each injected fault reaches the
//! reaction it is documented to have, within a stated time, and a faulted run is the
//! fault-free run until the onset. The paper's filter on the circle-fit detector keeps these
//! runs cheap (no training); the reactions under test sit below the eyes (sensor monitor,
//! watchdog, controller), so which tracker sees does not change them.

use insideout::learn::{CircleFitConfig, Detector};
use insideout::safety::{
    self, EyesKind, EyesRun, FaultKind, FaultTrace, FaultsConfig, Injector, Mode, SafetyConfig,
    SsmController,
};

const RESET_SEEDS: [u64; 8] = [3, 11, 27, 30, 41, 56, 62, 77];

fn setup() -> (SafetyConfig, FaultsConfig) {
    let mut cfg = SafetyConfig::default();
    // 24 s episodes, the fault from 5 s for 8 s: the braking check needs episodes whose
    // fault-free arm moves at the onset (at 5 s, 4 of the 8; at 6 s, 1; at 7 s, none).
    cfg.paper.env.episode.max_steps = 800;
    let faults = FaultsConfig {
        eyes: EyesKind::Pf,
        onset: 5.0,
        duration: 8.0,
        ..FaultsConfig::default()
    };
    cfg.faults = Some(faults.clone());
    cfg.validate().unwrap();
    (cfg, faults)
}

/// Every reset seed run with `kind` injected (or none), the pf eyes seeded alike.
fn runs(
    cfg: &SafetyConfig,
    faults: &FaultsConfig,
    kind: Option<FaultKind>,
) -> Vec<(EyesRun, FaultTrace)> {
    let env = &cfg.paper.env;
    let controller = SsmController::new(&cfg.ssm, &cfg.controller, &env.robot, &env.room).unwrap();
    let detector = Detector::CircleFit(CircleFitConfig::default());
    let layout = env.sensors.layout();
    RESET_SEEDS
        .iter()
        .map(|&reset_seed| {
            let inj = kind.map(|k| Injector::new(k, faults, &layout));
            let (run, trace) = safety::run_faulted(
                cfg,
                EyesKind::Pf,
                &controller,
                &detector,
                0.1,
                reset_seed,
                7,
                inj,
            )
            .unwrap();
            (run, trace.unwrap_or_default())
        })
        .collect()
}

#[test]
fn every_stopping_fault_stops_the_arm_within_its_braking_time() {
    let (cfg, faults) = setup();
    let clean = runs(&cfg, &faults, None);
    let clean_path: f64 = clean.iter().map(|(r, _)| r.path).sum();
    // The honest streams never trip the watchdog, and the fault-free arm moves in the window.
    let window = |r: &EyesRun| {
        (r.frames.iter())
            .filter(|f| f.time >= faults.onset && f.time < faults.onset + faults.duration)
            .filter(|f| f.mode == Mode::Stopped)
            .count()
    };
    assert!(clean.iter().all(|(r, _)| r.frames.iter().all(|f| !f.fault)));
    let clean_stopped: usize = clean.iter().map(|(r, _)| window(r)).sum();
    let frames_in_window = RESET_SEEDS.len() * (faults.duration / 0.03).round() as usize;
    assert!(
        clean_stopped * 4 < frames_in_window * 3,
        "the fault-free arm stopped {clean_stopped} of {frames_in_window} frames"
    );
    for kind in [
        FaultKind::FrozenFrame,
        FaultKind::EyesError,
        FaultKind::NanEstimate,
        FaultKind::FrozenJoints,
    ] {
        let faulted = runs(&cfg, &faults, Some(kind));
        // Until the onset a faulted run is the fault-free one, frame for frame.
        for ((f, _), (c, _)) in faulted.iter().zip(&clean) {
            let before = |r: &EyesRun| -> Vec<f32> {
                (r.frames.iter())
                    .take_while(|x| x.time < faults.onset)
                    .map(|x| x.scale)
                    .collect()
            };
            assert_eq!(before(f), before(c), "{kind:?}");
        }
        let row = safety::score_fault(kind, &faults, &faulted, clean_path);
        println!("{row:?}");
        assert_eq!((row.violations, row.contacts), (0, 0), "{row:?}");
        assert_eq!(row.never_safe, 0, "{row:?}");
        // A stop from full speed: the servo lag, then at most 3.8 rad/s braked at 7.5 rad/s².
        let max = row.time_to_safe_max.unwrap();
        assert!(max <= 0.6, "{kind:?}: {max} s to a standstill");
        // Stopped through the fault.
        assert!(row.stopped_during_fault >= 0.97, "{row:?}");
        assert!(row.productivity_vs_clean < 0.9, "{row:?}");
        // Where the fault-free arm moved at the onset, the faulted one braked to a standstill.
        let mut braked = 0;
        for ((f, t), (c, _)) in faulted.iter().zip(&clean) {
            let at = c
                .frames
                .iter()
                .position(|x| x.time >= faults.onset)
                .unwrap();
            if !c.frames[at].moving {
                continue;
            }
            let safe = (at..f.frames.len())
                .find(|&i| t.active[i] && t.safe[i])
                .unwrap();
            let took = f.frames[safe].time - faults.onset;
            assert!(took > 0.0 && took <= 0.6, "{kind:?}: {took} s");
            braked += 1;
        }
        assert!(
            braked >= 2,
            "{kind:?}: only {braked} episodes moving at the onset"
        );
    }
}

#[test]
fn a_dark_or_stuck_ranger_becomes_a_dropout() {
    let (cfg, faults) = setup();
    let clean = runs(&cfg, &faults, None);
    let clean_path: f64 = clean.iter().map(|(r, _)| r.path).sum();
    for kind in [FaultKind::DarkRanger, FaultKind::StuckRanger] {
        let faulted = runs(&cfg, &faults, Some(kind));
        let row = safety::score_fault(kind, &faults, &faulted, clean_path);
        println!("{row:?}");
        assert_eq!((row.violations, row.contacts), (0, 0), "{row:?}");
        // Unmonitored, every faulted reading would be believed in every episode. A dark
        // ranger is caught once its axis meets the floor within range (3 of these 8 fault
        // windows never do), a stuck one after the monitor's window of flat returns.
        assert!(row.never_safe <= 4, "{row:?}");
        let evidence = row.evidence_share.unwrap();
        assert!(evidence < 0.6, "{kind:?}: {evidence}");
        // A register frozen on a return is caught after the monitor's window of 10 flat
        // returns (0.27 s), wherever it froze.
        if kind == FaultKind::StuckRanger {
            let max = row.time_to_safe_max.unwrap();
            assert!(max <= 0.3, "{row:?}");
            assert!(evidence < 0.1, "{row:?}");
        }
        // The monitor does not stop the arm for one sensor.
        assert!(row.stopped_during_fault < 0.6, "{row:?}");
    }
}

#[test]
fn a_fault_plan_that_cannot_run_names_its_field() {
    let (cfg, faults) = setup();
    let cases: [(FaultsConfig, &str); 5] = [
        (
            FaultsConfig {
                sensor: 48,
                ..faults.clone()
            },
            "faults.sensor",
        ),
        (
            FaultsConfig {
                ring: 3,
                ..faults.clone()
            },
            "faults.ring",
        ),
        (
            FaultsConfig {
                onset: 24.0,
                ..faults.clone()
            },
            "faults.onset",
        ),
        (
            FaultsConfig {
                duration: f32::NAN,
                ..faults.clone()
            },
            "faults.duration",
        ),
        (
            FaultsConfig {
                eyes: EyesKind::Oracle,
                ..faults.clone()
            },
            "faults.eyes",
        ),
    ];
    for (f, field) in cases {
        let c = SafetyConfig {
            faults: Some(f),
            ..cfg.clone()
        };
        let e = c.validate().unwrap_err().to_string();
        assert!(e.contains(field), "{field}: {e}");
    }
}
