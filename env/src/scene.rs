//! [`Scene`]: the named cells shipped with the crate — what is on the floor around the robot
//! (the fixtures of [`crate::CellMap`]) and who walks there ([`crate::HumanConfig`]s), on top
//! of any robot, rings and timing. Each is a TOML file under `env/scenes/`, compiled in, so a
//! crate that depends on ours has them too:
//!
//! | name | what is in the cell |
//! |---|---|
//! | `paper` | the paper's: the floor, one person wandering (the defaults) |
//! | `workbench` | a table 1.1–1.5 m in front of the base, a fence 1.5 m to its right, an operator working at the table, a passer-by |
//! | `shared-floor` | a pillar, a parts cart, three passers-by |
//!
//! In the shipped scenes other than `paper` every person watches the arm and has a body drawn
//! from the adult population. A scene sets the room, the cell and the people of an
//! [`EnvConfig`] ([`Scene::apply`]); the robot, the sensors, the physics and the episode stay
//! the config's.

use std::str::FromStr;

use crate::config::EnvConfig;
use crate::error::ConfigError;

/// A shipped scene; see the module docs.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub enum Scene {
    /// The paper's cell (the defaults).
    #[default]
    Paper,
    /// A table, a fence, an operator and a passer-by.
    Workbench,
    /// A pillar, a cart and three passers-by.
    SharedFloor,
}

impl Scene {
    /// Every shipped scene, in the order of the module docs' table.
    pub const ALL: [Scene; 3] = [Scene::Paper, Scene::Workbench, Scene::SharedFloor];

    /// The scene's name, as the CLI and Python take it.
    pub fn name(self) -> &'static str {
        match self {
            Scene::Paper => "paper",
            Scene::Workbench => "workbench",
            Scene::SharedFloor => "shared-floor",
        }
    }

    /// The scene's file (TOML, an [`EnvConfig`] that sets only the room, the cell and the
    /// people); empty for `paper`.
    pub fn toml(self) -> &'static str {
        match self {
            Scene::Paper => "",
            Scene::Workbench => include_str!("../scenes/workbench.toml"),
            Scene::SharedFloor => include_str!("../scenes/shared-floor.toml"),
        }
    }

    /// The scene on the paper's defaults.
    pub fn config(self) -> Result<EnvConfig, ConfigError> {
        let mut cfg = EnvConfig::default();
        self.apply(&mut cfg)?;
        Ok(cfg)
    }

    /// Replaces `cfg`'s room, cell and people with the scene's, and validates the result
    /// (the scene must fit the config's robot and sensors).
    pub fn apply(self, cfg: &mut EnvConfig) -> Result<(), ConfigError> {
        let scene: EnvConfig = toml::from_str(self.toml()).map_err(|e| ConfigError::Parse {
            path: format!("<scene {}>", self.name()).into(),
            message: e.to_string(),
        })?;
        cfg.room = scene.room;
        cfg.cell = scene.cell;
        cfg.human = scene.human;
        cfg.people = scene.people;
        cfg.validate()
    }
}

impl FromStr for Scene {
    type Err = ConfigError;

    /// A scene by name; an unknown name is an error that lists the shipped ones.
    fn from_str(name: &str) -> Result<Scene, ConfigError> {
        Scene::ALL
            .into_iter()
            .find(|s| s.name() == name)
            .ok_or_else(|| {
                let names: Vec<&str> = Scene::ALL.iter().map(|s| s.name()).collect();
                let why = if name == "panda-bench" {
                    " (panda-bench needs the Franka Panda, an arm of 7 joints; insideout drives arms of 6, \
                     such as robot.model = \"ur5e\" or a robot.urdf of six joints)"
                        .to_string()
                } else {
                    String::new()
                };
                ConfigError::invalid(
                    "scene",
                    name,
                    format!("must be one of {}{why}", names.join(", ")),
                )
            })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::behaviour::Behaviour;

    #[test]
    fn every_scene_parses_validates_and_is_what_its_docs_say() {
        assert_eq!(Scene::Paper.config().unwrap(), EnvConfig::default());
        let bench = Scene::Workbench.config().unwrap();
        assert_eq!(bench.cell.shapes.len(), 3);
        assert!(matches!(bench.human.behaviour, Behaviour::Operator { .. }));
        assert_eq!(bench.people.len(), 1);
        let floor = Scene::SharedFloor.config().unwrap();
        assert_eq!(floor.people.len(), 2);
        for cfg in [&bench, &floor] {
            assert!(cfg.persons().all(|p| p.avoid_arm && p.draw_body));
            // The robot and sensors are the paper's.
            assert_eq!(cfg.robot, EnvConfig::default().robot);
            assert_eq!(cfg.sensors, EnvConfig::default().sensors);
        }
        for s in Scene::ALL {
            assert_eq!(s.name().parse::<Scene>().unwrap(), s);
        }
        let e = "panda-bench".parse::<Scene>().unwrap_err().to_string();
        assert!(
            e.contains("scene") && e.contains("7 joints") && e.contains("workbench"),
            "{e}"
        );
        // A scene keeps the config's robot: applied to a dynamic arm, it stays dynamic.
        let mut cfg = EnvConfig::default();
        cfg.robot.mode = crate::ArmMode::Dynamic;
        Scene::Workbench.apply(&mut cfg).unwrap();
        assert_eq!(cfg.robot.mode, crate::ArmMode::Dynamic);
        assert_eq!(cfg.cell, bench.cell);
    }
}
