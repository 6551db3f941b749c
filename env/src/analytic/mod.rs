//! [`AnalyticCaster`]: the sensors' default ray caster, analytic ray tests over the scene's
//! few colliders.
//!
//! The scene holds about ten colliders (the floor slab, the base cylinder, one capsule per arm
//! link, the person's capsule) and every ray is at most `max_range` (2 m) long, so a generic BVH
//! walk costs more than testing every candidate directly. [`AnalyticCaster::gather`] keeps the
//! scene's layout — which collider is which shape, its label, its link, and the world geometry of
//! the fixed ones (floor, base) — for the life of a world, and re-reads only the moving colliders'
//! world poses (as of the last physics step, the poses rapier's own queries see), and only when the
//! world's [`World::stamp`](crate::world::World::stamp) says something moved, into a
//! structure-of-arrays layout. A sensor with a cone of rays then culls, in one SIMD pass over the
//! shapes, those whose bounding sphere lies outside its cone and range, and casts its rays against
//! the survivors four at a time, one ray per SIMD lane (`packet.rs`): the rays of a cone share
//! their origin, so the origin-dependent part of each shape test is done once per shape. Single-ray
//! sensors go four to a packet instead, consecutive sensors of one link, one per lane with its own
//! origin, each shape culled by whether some lane's ray meets its bounding sphere: a sensor's cull
//! and a packet of one live ray cost it 73 ns, a lane of a shared packet about 23 ns.
//!
//! The results are those of rapier's query pipeline ([`crate::world::World::cast`], kept as the
//! reference and selectable with `sensors.caster = "rapier"`): same labels, same distances to within
//! float rounding (the test `tests/caster.rs` checks 1e-4 m over thousands of random frames). As
//! there, rays are solid: an origin inside a shape reads 0 m, labelled by that shape, and the
//! sensor's own link is invisible to it. Among a sensor's rays the nearest return wins, the
//! earlier ray on a tie, as in [`crate::world::World::cast`].
//!
//! One concern per file, each importing only those listed before it: `shapes.rs` (the shapes
//! in the world frame), `scalar.rs` (one ray against one shape), `packet.rs` (four rays
//! against one shape), `cull.rs` (bounding spheres and cones: which shapes a sensor can reach),
//! `scene.rs` ([`AnalyticCaster`] and how it gathers the scene), `scan.rs` (casting sensors
//! against it, the SIMD dispatch).

mod cull;
mod packet;
mod scalar;
mod scan;
mod scene;
mod shapes;

pub use scene::AnalyticCaster;
