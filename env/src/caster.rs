//! [`CasterKind`]: which ray caster the sensors use, and the one place that dispatches on it.

use rapier3d::prelude::{Pose, Vector};
use serde::{Deserialize, Serialize};

use crate::analytic::AnalyticCaster;
use crate::robot::NUM_JOINTS;
use crate::sensor::{Return, Sensor};
use crate::world::World;

/// Which ray caster the sensors use.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum CasterKind {
    /// Closed-form ray tests over the gathered colliders (`analytic.rs`). Default: it agrees
    /// with rapier to 1e-4 m and is faster.
    #[default]
    Analytic,
    /// Rapier's query pipeline (BVH walk + parry's shape casts): the reference.
    Rapier,
}

/// Both casters behind one scan: the analytic one keeps its gathered scene between calls.
#[derive(Clone, Debug, Default)]
pub(crate) struct Caster {
    pub analytic: AnalyticCaster,
}

impl Caster {
    /// Readies `world` for a scan by `kind`: gathers the analytic caster's scene, and refits
    /// rapier's queries wherever rapier will cast — for the rapier caster, and for the
    /// analytic one when the scene is more than it holds (it then hands every cast to rapier,
    /// which must not see a stale broad phase).
    pub fn prepare(&mut self, kind: CasterKind, world: &mut World) {
        let rapier = match kind {
            CasterKind::Rapier => true,
            CasterKind::Analytic => {
                self.analytic.gather(world);
                !self.analytic.supports_scene()
            }
        };
        if rapier {
            world.refresh_queries();
        }
    }

    /// The noise-free nearest return of every sensor against `world` as of its last physics
    /// step (`poses`: the links' world poses), cast by `kind`; `f(i, return)` per sensor.
    pub fn scan(
        &mut self,
        kind: CasterKind,
        world: &World,
        sensors: &[Sensor],
        poses: &[Pose; NUM_JOINTS + 1],
        max_range: f32,
        mut f: impl FnMut(usize, Option<Return>),
    ) {
        match kind {
            CasterKind::Analytic => self.analytic.scan(world, sensors, poses, max_range, f),
            CasterKind::Rapier => {
                for (i, s) in sensors.iter().enumerate() {
                    f(i, world.cast(s, &poses[s.link], max_range));
                }
            }
        }
    }

    /// The nearest hit of one world-frame ray (unit `dir`) within `max_range`, ignoring link
    /// `exclude_link`'s colliders, cast by `kind` against `world` as of the last
    /// [`Caster::scan`].
    pub fn cast_ray(
        &self,
        kind: CasterKind,
        world: &World,
        origin: Vector,
        dir: Vector,
        exclude_link: usize,
        max_range: f32,
    ) -> Option<Return> {
        match kind {
            CasterKind::Analytic => {
                self.analytic
                    .cast_ray(world, origin, dir, exclude_link, max_range)
            }
            CasterKind::Rapier => world.cast_ray(origin, dir, exclude_link, max_range),
        }
    }
}
