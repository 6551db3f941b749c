//! The sensors' ray caster: analytic ray tests over the scene's few colliders.
//!
//! The scene holds about ten colliders (the floor slab, the base cylinder, one capsule per arm
//! link, the person's capsule) and every ray is at most `max_range` (2 m) long, so a generic BVH
//! walk costs more than testing every candidate directly. Each scan, [`AnalyticCaster::gather`]
//! copies the colliders' world poses (as of the last physics step, the poses rapier's own queries
//! see) into a structure-of-arrays layout; each sensor then culls the shapes whose bounding sphere
//! lies outside its cone and range, and each ray is tested against the survivors in closed form.
//!
//! The results are those of rapier's query pipeline ([`crate::world::World::cast`], kept as the
//! reference and selectable with [`CasterKind::Rapier`]): same labels, same distances to within
//! float rounding (the test `tests/caster.rs` checks 1e-4 m over thousands of random frames). As
//! there, rays are solid: an origin inside a shape reads 0 m, labelled by that shape, and the
//! sensor's own link is invisible to it.

use rapier3d::prelude::{Pose, Vector};
use serde::{Deserialize, Serialize};

use crate::tof::{Label, Return, Sensor};
use crate::world::World;

/// Which ray caster the sensors use.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum CasterKind {
    /// Closed-form ray tests over the gathered colliders ([`AnalyticCaster`]). Default: it agrees
    /// with rapier and is several times faster.
    #[default]
    Analytic,
    /// Rapier's query pipeline (BVH walk + parry's shape casts): the reference.
    Rapier,
}

/// Index of a collider that belongs to no arm link (floor, person): never excluded.
const NO_LINK: u8 = u8::MAX;

/// Capsules in structure-of-arrays layout: segment `a`→`b` (world frame) and radius.
#[derive(Clone, Debug, Default)]
struct Capsules {
    ax: Vec<f32>,
    ay: Vec<f32>,
    az: Vec<f32>,
    bx: Vec<f32>,
    by: Vec<f32>,
    bz: Vec<f32>,
    radius: Vec<f32>,
    label: Vec<Label>,
    link: Vec<u8>,
}

impl Capsules {
    fn clear(&mut self) {
        for v in [
            &mut self.ax,
            &mut self.ay,
            &mut self.az,
            &mut self.bx,
            &mut self.by,
            &mut self.bz,
            &mut self.radius,
        ] {
            v.clear();
        }
        self.label.clear();
        self.link.clear();
    }

    fn push(&mut self, a: Vector, b: Vector, radius: f32, label: Label, link: u8) {
        self.ax.push(a.x);
        self.ay.push(a.y);
        self.az.push(a.z);
        self.bx.push(b.x);
        self.by.push(b.y);
        self.bz.push(b.z);
        self.radius.push(radius);
        self.label.push(label);
        self.link.push(link);
    }

    fn len(&self) -> usize {
        self.radius.len()
    }
}

/// A finite cylinder (world frame): centre, unit axis, half height, radius.
#[derive(Clone, Copy, Debug)]
struct Cylinder {
    centre: Vector,
    axis: Vector,
    half_height: f32,
    radius: f32,
    label: Label,
    link: u8,
}

/// An oriented box (world pose) with half extents.
#[derive(Clone, Copy, Debug)]
struct Cuboid {
    pose: Pose,
    half: Vector,
    label: Label,
    link: u8,
}

/// A shape's bounding sphere, for the per-sensor cull.
#[derive(Clone, Copy, Debug)]
struct Sphere {
    centre: Vector,
    radius: f32,
}

/// The analytic ray caster: the scene's shapes in world coordinates, refreshed by
/// [`AnalyticCaster::gather`] after each physics step. Holds its buffers across scans, so a
/// scan allocates nothing once the first gather has sized them.
#[derive(Clone, Debug, Default)]
pub struct AnalyticCaster {
    capsules: Capsules,
    capsule_bounds: Vec<Sphere>,
    cylinders: Vec<(Cylinder, Sphere)>,
    cuboids: Vec<(Cuboid, Sphere)>,
    /// Some collider has a shape this caster cannot test: every cast goes to rapier.
    unsupported: bool,
    /// Scratch: indices of the capsules, cylinders and cuboids that survive a sensor's cull.
    candidates: Vec<u8>,
    live_cylinders: Vec<u8>,
    live_cuboids: Vec<u8>,
}

impl AnalyticCaster {
    /// An empty caster; call [`AnalyticCaster::gather`] before casting.
    pub fn new() -> Self {
        Self::default()
    }

    /// Copies the world poses of every collider of `world`, as of its last physics step.
    pub fn gather(&mut self, world: &World) {
        self.capsules.clear();
        self.capsule_bounds.clear();
        self.cylinders.clear();
        self.cuboids.clear();
        self.unsupported = false;
        for (_, co) in world.physics.colliders.iter() {
            let pose = co.position();
            let label = crate::world::label_of_user_data(co.user_data);
            let link = co
                .parent()
                .and_then(|b| world.links.iter().position(|l| *l == b))
                .map_or(NO_LINK, |i| i as u8);
            let shape = co.shape();
            if let Some(c) = shape.as_capsule() {
                let a = pose.transform_point(c.segment.a);
                let b = pose.transform_point(c.segment.b);
                self.capsules.push(a, b, c.radius, label, link);
                self.capsule_bounds.push(Sphere {
                    centre: (a + b) * 0.5,
                    radius: (b - a).length() * 0.5 + c.radius,
                });
            } else if let Some(c) = shape.as_cylinder() {
                let cyl = Cylinder {
                    centre: pose.translation,
                    axis: pose.rotation * Vector::Y,
                    half_height: c.half_height,
                    radius: c.radius,
                    label,
                    link,
                };
                let bound = Sphere {
                    centre: cyl.centre,
                    radius: c.half_height.hypot(c.radius),
                };
                self.cylinders.push((cyl, bound));
            } else if let Some(c) = shape.as_cuboid() {
                let cub = Cuboid {
                    pose: *pose,
                    half: c.half_extents,
                    label,
                    link,
                };
                let bound = Sphere {
                    centre: pose.translation,
                    radius: c.half_extents.length(),
                };
                self.cuboids.push((cub, bound));
            } else {
                self.unsupported = true;
            }
        }
        // Size the scratch lists now so that no scan allocates.
        self.candidates.reserve(self.capsules.len());
        self.live_cylinders.reserve(self.cylinders.len());
        self.live_cuboids.reserve(self.cuboids.len());
    }

    /// Whether every collider gathered is one this caster can test (capsule, cylinder, cuboid).
    pub fn supports_scene(&self) -> bool {
        !self.unsupported
    }

    /// The nearest return among `sensor`'s rays (its link at `link_pose`), as
    /// [`World::cast`] computes it. Falls back to `world`'s rapier cast if the scene holds a
    /// shape this caster does not know.
    pub fn cast(
        &mut self,
        world: &World,
        sensor: &Sensor,
        link_pose: &Pose,
        max_range: f32,
    ) -> Option<Return> {
        if self.unsupported {
            return world.cast(sensor, link_pose, max_range);
        }
        let origin = link_pose.transform_point(sensor.origin);
        let axis = link_pose.rotation * sensor.rays[0];
        let own = sensor.link as u8;
        let cos = sensor.cos_half_angle();
        let cone = Cone {
            origin,
            axis,
            cos,
            sin: (1.0 - cos * cos).max(0.0).sqrt(),
            range: max_range,
        };
        self.cull(&cone, own);
        let mut best: Option<Return> = None;
        let mut limit = max_range;
        for dir in &sensor.rays {
            let dir = link_pose.rotation * *dir;
            if let Some(hit) = self.nearest(origin, dir, limit) {
                limit = hit.distance;
                best = Some(hit);
            }
        }
        best
    }

    /// The nearest hit of one world-frame ray (unit `dir`) up to `max_range`, ignoring the
    /// colliders of link `exclude_link` (0..=6; any other value excludes nothing).
    pub fn cast_ray(
        &mut self,
        origin: Vector,
        dir: Vector,
        exclude_link: usize,
        max_range: f32,
    ) -> Option<Return> {
        let own = u8::try_from(exclude_link).unwrap_or(NO_LINK);
        let cone = Cone {
            origin,
            axis: dir,
            cos: 1.0,
            sin: 0.0,
            range: max_range,
        };
        self.cull(&cone, own);
        self.nearest(origin, dir, max_range)
    }

    /// Keeps the shapes of other links whose bounding sphere the cone can reach.
    fn cull(&mut self, cone: &Cone, own: u8) {
        self.candidates.clear();
        for (i, s) in self.capsule_bounds.iter().enumerate() {
            if self.capsules.link[i] != own && cone.reaches(s) {
                self.candidates.push(i as u8);
            }
        }
        self.live_cylinders.clear();
        for (i, (c, s)) in self.cylinders.iter().enumerate() {
            if c.link != own && cone.reaches(s) {
                self.live_cylinders.push(i as u8);
            }
        }
        self.live_cuboids.clear();
        for (i, (c, s)) in self.cuboids.iter().enumerate() {
            if c.link != own && cone.reaches(s) {
                self.live_cuboids.push(i as u8);
            }
        }
    }

    /// The nearest hit of one ray among the culled capsules and every cylinder and cuboid.
    fn nearest(&self, origin: Vector, dir: Vector, limit: f32) -> Option<Return> {
        let mut best_t = f32::INFINITY;
        let mut best_label = Label::NoReturn;
        let c = &self.capsules;
        for &i in &self.candidates {
            let i = i as usize;
            let a = Vector::new(c.ax[i], c.ay[i], c.az[i]);
            let b = Vector::new(c.bx[i], c.by[i], c.bz[i]);
            let t = ray_capsule(origin, dir, a, b, c.radius[i]);
            if t < best_t {
                best_t = t;
                best_label = c.label[i];
            }
        }
        for &i in &self.live_cylinders {
            let cyl = &self.cylinders[i as usize].0;
            let t = ray_cylinder(origin, dir, cyl);
            if t < best_t {
                best_t = t;
                best_label = cyl.label;
            }
        }
        for &i in &self.live_cuboids {
            let cub = &self.cuboids[i as usize].0;
            let t = ray_cuboid(origin, dir, cub);
            if t < best_t {
                best_t = t;
                best_label = cub.label;
            }
        }
        (best_t <= limit).then_some(Return {
            distance: best_t,
            label: best_label,
        })
    }
}

/// A sensor's cone: unit centre `axis` and the cosine and sine of its half-angle (the widest
/// ray's angle from the axis).
#[derive(Clone, Copy, Debug)]
struct Cone {
    origin: Vector,
    axis: Vector,
    cos: f32,
    sin: f32,
    range: f32,
}

impl Cone {
    /// Whether sphere `s` can meet a ray of the cone. Without trigonometry: with `p` and `q` the
    /// sphere centre's distances along and off the axis, and `θ` its angle off the axis, the
    /// sphere (angular radius `β`, `sin β = ρ/l`) is reached iff `θ − half ≤ β`, i.e.
    /// `l·sin(θ − half) = q·cos − p·sin ≤ ρ` while `l·cos(θ − half) = p·cos + q·sin ≥ 0`.
    /// Padded by a millimetre so grazing hits are never culled.
    fn reaches(&self, s: &Sphere) -> bool {
        const MARGIN: f32 = 1e-3;
        let rho = s.radius + MARGIN;
        let v = s.centre - self.origin;
        let l2 = v.length_squared();
        if l2 <= rho * rho {
            return true;
        }
        let reach = self.range + rho;
        if l2 > reach * reach {
            return false;
        }
        let p = v.dot(self.axis);
        let q = (l2 - p * p).max(0.0).sqrt();
        p * self.cos + q * self.sin >= 0.0 && q * self.cos - p * self.sin <= rho
    }
}

/// Distance along the ray `origin + t·dir` (unit `dir`) to a capsule `a`→`b` of radius `r`;
/// 0 when the origin is inside; `INFINITY` on a miss.
#[inline]
fn ray_capsule(origin: Vector, dir: Vector, a: Vector, b: Vector, r: f32) -> f32 {
    let ba = b - a;
    let oa = origin - a;
    let baba = ba.dot(ba);
    let bard = ba.dot(dir);
    let baoa = ba.dot(oa);
    let rr = r * r;
    // Inside: the closest segment point is within r.
    let s = if baba > 0.0 {
        (baoa / baba).clamp(0.0, 1.0)
    } else {
        0.0
    };
    let q = oa - ba * s;
    if q.dot(q) <= rr {
        return 0.0;
    }
    // The side: solve on the plane perpendicular to the axis, with cross products (less
    // cancellation than differences of dot products; parry does the same).
    let dp = dir.cross(ba);
    let op = oa.cross(ba);
    let k2 = dp.dot(dp);
    if k2 > 0.0 {
        let k1 = op.dot(dp);
        let k0 = op.dot(op) - rr * baba;
        let h = k1 * k1 - k2 * k0;
        if h < 0.0 {
            return f32::INFINITY;
        }
        let t = (-k1 - h.sqrt()) / k2;
        let y = baoa + t * bard;
        if y > 0.0 && y < baba {
            return if t >= 0.0 { t } else { f32::INFINITY };
        }
        // Off the side's span: the nearer cap's sphere.
        let c = if y <= 0.0 { a } else { b };
        return ray_sphere(origin, dir, c, rr);
    }
    // Parallel to the axis: only the cap it runs into.
    let c = if bard > 0.0 { a } else { b };
    ray_sphere(origin, dir, c, rr)
}

/// Entry distance of a ray from outside into a sphere (centre `c`, squared radius `rr`).
#[inline]
fn ray_sphere(origin: Vector, dir: Vector, c: Vector, rr: f32) -> f32 {
    let oc = origin - c;
    let b = oc.dot(dir);
    let h = b * b - (oc.dot(oc) - rr);
    if h < 0.0 {
        return f32::INFINITY;
    }
    let t = -b - h.sqrt();
    if t >= 0.0 { t } else { f32::INFINITY }
}

/// Distance to a finite cylinder; 0 inside; `INFINITY` on a miss.
fn ray_cylinder(origin: Vector, dir: Vector, cyl: &Cylinder) -> f32 {
    let o = origin - cyl.centre;
    let oz = o.dot(cyl.axis);
    let dz = dir.dot(cyl.axis);
    let op = o - cyl.axis * oz;
    let dp = dir - cyl.axis * dz;
    let rr = cyl.radius * cyl.radius;
    let h = cyl.half_height;
    if op.dot(op) <= rr && oz.abs() <= h {
        return 0.0;
    }
    let mut best = f32::INFINITY;
    let a = dp.dot(dp);
    if a > 0.0 {
        let b = op.dot(dp);
        let c = op.dot(op) - rr;
        let disc = b * b - a * c;
        if disc >= 0.0 {
            let t = (-b - disc.sqrt()) / a;
            if t >= 0.0 && (oz + t * dz).abs() <= h {
                best = t;
            }
        }
    }
    if dz != 0.0 {
        for cap in [-h, h] {
            let t = (cap - oz) / dz;
            if t >= 0.0 && t < best {
                let p = op + dp * t;
                if p.dot(p) <= rr {
                    best = t;
                }
            }
        }
    }
    best
}

/// Distance to an oriented box (slab test in its frame); 0 inside; `INFINITY` on a miss.
fn ray_cuboid(origin: Vector, dir: Vector, cub: &Cuboid) -> f32 {
    let inv = cub.pose.rotation.inverse();
    let o = inv * (origin - cub.pose.translation);
    let d = inv * dir;
    let (mut t0, mut t1) = (0.0f32, f32::INFINITY);
    for k in 0..3 {
        let (ok, dk, hk) = (o[k], d[k], cub.half[k]);
        if dk == 0.0 {
            if ok.abs() > hk {
                return f32::INFINITY;
            }
        } else {
            let inv_d = 1.0 / dk;
            let (mut near, mut far) = ((-hk - ok) * inv_d, (hk - ok) * inv_d);
            if near > far {
                std::mem::swap(&mut near, &mut far);
            }
            t0 = t0.max(near);
            t1 = t1.min(far);
            if t0 > t1 {
                return f32::INFINITY;
            }
        }
    }
    t0
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn capsule_side_cap_inside_and_miss() {
        let (a, b) = (Vector::new(0.0, 0.0, 0.2), Vector::new(0.0, 0.0, 1.55));
        let t = ray_capsule(Vector::new(-2.0, 0.0, 1.0), Vector::X, a, b, 0.2);
        assert!((t - 1.8).abs() < 1e-6, "{t}");
        let t = ray_capsule(Vector::new(0.0, 0.0, 3.0), -Vector::Z, a, b, 0.2);
        assert!((t - 1.25).abs() < 1e-6, "{t}");
        let t = ray_capsule(Vector::new(-2.0, 0.0, 1.0), -Vector::X, a, b, 0.2);
        assert_eq!(t, f32::INFINITY);
        let t = ray_capsule(Vector::new(0.1, 0.0, 1.0), Vector::X, a, b, 0.2);
        assert_eq!(t, 0.0);
    }

    #[test]
    fn cylinder_side_and_cap() {
        let cyl = Cylinder {
            centre: Vector::new(0.0, 0.0, 0.5),
            axis: Vector::Z,
            half_height: 0.5,
            radius: 0.1,
            label: Label::Robot,
            link: 0,
        };
        let t = ray_cylinder(Vector::new(1.0, 0.0, 0.5), -Vector::X, &cyl);
        assert!((t - 0.9).abs() < 1e-6, "{t}");
        let t = ray_cylinder(Vector::new(0.05, 0.0, 2.0), -Vector::Z, &cyl);
        assert!((t - 1.0).abs() < 1e-6, "{t}");
        let t = ray_cylinder(Vector::new(0.2, 0.0, 2.0), -Vector::Z, &cyl);
        assert_eq!(t, f32::INFINITY);
    }

    #[test]
    fn cone_cull_keeps_what_the_cone_reaches() {
        let s = Sphere {
            centre: Vector::new(1.0, 0.3, 0.0),
            radius: 0.1,
        };
        let half = 12.5_f32.to_radians();
        let cone = |axis: Vector, half: f32, range: f32| Cone {
            origin: Vector::ZERO,
            axis,
            cos: half.cos(),
            sin: half.sin(),
            range,
        };
        // 16.7° off the axis at 1.04 m, 5.5° of angular radius: a 12.5° cone reaches it, a ray does not.
        assert!(cone(Vector::X, half, 2.0).reaches(&s));
        assert!(!cone(Vector::X, 0.0, 2.0).reaches(&s));
        assert!(!cone(-Vector::X, half, 2.0).reaches(&s));
        assert!(!cone(Vector::X, half, 0.5).reaches(&s));
        // A sphere around the origin is always reached.
        let around = Sphere {
            centre: Vector::new(0.05, 0.0, 0.0),
            radius: 0.1,
        };
        assert!(cone(-Vector::X, 0.0, 2.0).reaches(&around));
    }
}
