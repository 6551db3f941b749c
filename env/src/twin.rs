//! [`Twin`]: the robot's own model of what each sensor should read with nobody in the cell, and
//! the association that follows from it — the stage between the [`Observation`] and anything
//! that estimates the person.
//!
//! A real ranger reports a distance, a status and a sigma, never what it hit. The twin predicts,
//! for every reading, the range of the nearest background surface inside the sensor's
//! *continuous* field of view (the round cone of a single-zone sensor; for a zone of a multizone
//! sensor, the cone that circumscribes its square): the robot's own links, posed by forward
//! kinematics from the observation's joint angles with the arm's published link dimensions, and
//! the static surfaces of the [`CellMap`]. It never reads the simulator's world, its ray
//! pattern, or the person. A return clearly shorter than every background surface it could come
//! from is foreground (with one person in the cell: the person).
//!
//! Classes, per reading, as [`Label`]s so they compare one to one with the truth
//! ([`crate::Info::labels`]):
//! - the sensor's status is not valid → [`Label::NoReturn`] (no target: the cone is free out to
//!   its range) or [`Label::Dropout`] (invalid or lost: no evidence);
//! - the range, bias taken out, falls within the range span of one of the arm's parts in the
//!   cone, widened by `k_sigma` reported sigmas plus `margin` plus `arm_margin` (the arm's
//!   pose is known less well than the cell's: joint-state timing, link tolerances) →
//!   [`Label::Robot`];
//! - it is at or beyond the static background, less `k_sigma` sigmas plus `margin` →
//!   [`Label::Static`];
//! - otherwise, in front of every surface that could explain it → [`Label::Human`]
//!   (foreground: with one person in the cell, the person);
//! - support: a return classed static that lies at least `support_sigma` sigmas (plus
//!   `margin`) in front of the static background is foreground after all when its field of
//!   view meets, at or in front of that background, the person that one of the frame's clear
//!   foreground returns implies: a vertical capsule of the `person` body standing on the
//!   floor just behind the return (its axis one radius beyond the return's point on the
//!   cone's axis, horizontally). Feet and shins near the floor fall within `k_sigma` sigmas
//!   of the floor's nearest point in a tilted cone, where range alone cannot tell them from
//!   the floor's noise; beside a person the robot already sees, a smaller margin can. Only
//!   clear returns seed a person, so a promoted return never promotes another.
//!
//! Geometry (exact for a sphere and a plane): the nearest point of a sphere of centre `c` and
//! radius `r` inside a cone of apex `o`, axis `u`, half-angle `a` lies on the cone ray nearest in
//! angle to `c − o`; a plane's nearest point lies on the cone ray steepest toward it. A capsule is
//! the union of spheres along its segment, sampled every half radius, its nearest range made
//! conservative by the sampling's largest gap (3 % of the radius). A box is ranged in closed
//! form (`cone_range.rs`).
//!
//! Cost (it runs on every frame of every estimate): the planes are ranged four readings at a
//! time ([`Twin::plane_lanes`]); each valid reading culls all of the arm's parts at once by
//! their bounding spheres in SIMD lanes ([`PartLanes`]); a part it keeps is sampled only where
//! its segment can be in the cone ([`Field::sample_window`]). Each shortcut only skips work
//! whose outcome is known, so the classes are those of the plain loops they replace.

use serde::{Deserialize, Serialize};

use crate::body::Body;
use crate::cell::{CellMap, CellShape};
use crate::cone_range::OrientedBox;
use crate::config::EnvConfig;
use crate::error::{ConfigError, EnvError};
use crate::label::Label;
use crate::observation::Observation;
use crate::reading::Reading;
use crate::robot::{NUM_JOINTS, RobotConfig};
use crate::robot_model::RobotModel;
use crate::sensor::{Cone, SensorLayout};
use crate::simd::{F, LANES};
use crate::status::Status;
use crate::validate::{check_finite, check_range};

/// The twin's settings: how far in front of the background a return must be to count as
/// foreground. `Default`: the margins tuned on validation episodes. (The cell it predicts the
/// background from is the robot's map of it, handed to [`Twin::new`].)
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct TwinConfig {
    /// Foreground margin in the reading's reported range sigmas. Default 4.5: of 3.5, 4.0 and
    /// 4.5, the margin with the lowest validation RMSE of the paper's filter (`paper
    /// --validation`: 0.1080, 0.1061, 0.1044 m; the ray filter 0.0829, 0.0820, 0.0821 m). A
    /// floor return is its nearest range in the cone plus noise (the floor ray), so a lower
    /// margin keeps more of the person's feet and lets more of the floor's noise tail through
    /// as the person (`examples/association.rs` sweeps it).
    pub k_sigma: f32,
    /// Foreground margin added to `k_sigma` sigmas (m). Default 0.
    pub margin: f32,
    /// Extra tolerance (m) of the arm's own surfaces, on top of `k_sigma` sigmas and `margin`:
    /// a return this much short of a link's predicted range is still the link. Default 0.03.
    pub arm_margin: f32,
    /// Foreground margin (reported range sigmas, plus `margin`) of a return beside a person
    /// the frame's clear foreground returns imply (the support rule of the module docs).
    /// Default 2.5: of 2.0, 2.5, 3.0 and off (4.5), the margin with the lowest validation
    /// RMSE of the detector and the paper's filter (`paper --validation`: detector 0.1094,
    /// 0.1077, 0.1083, 0.1093 m; the paper's filter 0.1033, 0.1022, 0.1048, 0.1044 m; the ray
    /// filter 0.0831, 0.0824, 0.0826, 0.0821 m). At `k_sigma` or above, the rule changes
    /// nothing.
    pub support_sigma: f32,
    /// The person the support rule assumes behind a clear foreground return. Default: the
    /// nominal adult of [`Body`] (radius 0.2 m, height 1.75 m), the detectors' prior too. The
    /// rule barely depends on it: on the paper's validation readings, radius 0.15 and 0.25 m
    /// keep 98.11 % and 98.13 % of the person's returns (0.2 m: 98.12 %).
    pub person: Body,
}

impl Default for TwinConfig {
    fn default() -> Self {
        TwinConfig {
            k_sigma: 4.5,
            margin: 0.0,
            arm_margin: 0.03,
            support_sigma: 2.5,
            person: Body::default(),
        }
    }
}

impl TwinConfig {
    /// Checks every field; the error names the first bad one (`twin.k_sigma`).
    pub fn validate(&self) -> Result<(), ConfigError> {
        check_range("twin.k_sigma", self.k_sigma, 0.0, 20.0)?;
        check_finite("twin.margin", self.margin)?;
        check_range("twin.margin", self.margin, -0.5, 0.5)?;
        check_range("twin.arm_margin", self.arm_margin, 0.0, 0.5)?;
        check_range("twin.support_sigma", self.support_sigma, 0.0, 20.0)?;
        self.person.validate("twin.person")
    }
}

/// One frame's association: per reading (layout order), the twin's class and the predicted
/// background range.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Association {
    /// The twin's class of each reading (see the module docs).
    pub labels: Vec<Label>,
    /// The nearest static surface of the cell inside each sensor's continuous field of view
    /// (m, along the cone's ray); infinite when none is in front of the sensor. Not capped at
    /// the sensor's range. (The arm's parts are checked only against a reading's own range,
    /// where they can explain it.)
    pub background: Vec<f32>,
    /// For each "no target" reading, the nearest static surface along the sensor's axis (m):
    /// where a working sensor must range something, since its axis is where it is most
    /// sensitive (the cone's edge may graze a surface a working sensor still misses).
    /// Infinite for every other reading and where the axis meets nothing. What
    /// [`crate::SensorMonitor::check_dark`] tests a silent sensor against.
    pub axis_background: Vec<f32>,
}

impl Association {
    /// Readings classed as the person.
    pub fn person_returns(&self) -> usize {
        self.labels.iter().filter(|l| **l == Label::Human).count()
    }
}

/// A capsule of the robot's model, in the frame of the link that carries it.
#[derive(Clone, Copy, Debug)]
struct ArmPart {
    /// Carrying link, 0 (base) to 6.
    link: usize,
    a: [f32; 3],
    b: [f32; 3],
    radius: f32,
}

/// Most capsules the arm model has (two per UR10 link and the base).
const MAX_PARTS: usize = 2 * NUM_JOINTS + 1;

/// SIMD registers that hold one lane per part.
const PART_REGS: usize = MAX_PARTS.div_ceil(LANES);

/// A posed capsule, world frame, with what every field it is tested against needs: its
/// segment's axis, midpoint and half-length.
#[derive(Clone, Copy, Debug, Default)]
struct Capsule {
    /// Carrying link, 0 (base) to 6; none for a cell shape.
    link: usize,
    a: [f32; 3],
    /// `b − a`.
    ab: [f32; 3],
    radius: f32,
    mid: [f32; 3],
    half_len: f32,
}

impl Capsule {
    fn new(link: usize, a: [f32; 3], b: [f32; 3], radius: f32) -> Capsule {
        let ab = sub(b, a);
        Capsule {
            link,
            a,
            ab,
            radius,
            mid: std::array::from_fn(|i| 0.5 * (a[i] + b[i])),
            half_len: 0.5 * dot(ab, ab).sqrt(),
        }
    }
}

/// A frame's posed parts as bounding spheres (centre, half-length, radius), one SIMD lane
/// each: the cull that every valid reading runs over all parts at once before it looks at
/// any part in detail.
struct PartLanes {
    x: [F; PART_REGS],
    y: [F; PART_REGS],
    z: [F; PART_REGS],
    half_len: [F; PART_REGS],
    radius: [F; PART_REGS],
    /// Bit `i`: part `i` is posed.
    posed: u32,
    /// Bit `i` of entry `k`: part `i` is carried by link `k` (a ring never ranges its own link).
    on_link: [u32; NUM_JOINTS + 1],
}

impl PartLanes {
    fn new(caps: &[Capsule]) -> PartLanes {
        let mut v = [[0.0f32; PART_REGS * LANES]; 5];
        let mut on_link = [0u32; NUM_JOINTS + 1];
        for (i, c) in caps.iter().enumerate() {
            [v[0][i], v[1][i], v[2][i]] = c.mid;
            (v[3][i], v[4][i]) = (c.half_len, c.radius);
            on_link[c.link] |= 1 << i;
        }
        let lane = |k: usize| -> [F; PART_REGS] {
            std::array::from_fn(|r| F::from(std::array::from_fn(|l| v[k][r * LANES + l])))
        };
        PartLanes {
            x: lane(0),
            y: lane(1),
            z: lane(2),
            half_len: lane(3),
            radius: lane(4),
            posed: (1u32 << caps.len()) - 1,
            on_link,
        }
    }

    /// Bit `i`: part `i` may explain a return at `d` (m) of `field` within `tol` (m) — it is
    /// not on `link`, its bounding sphere's centre is neither nearer than `d − tol − h` nor
    /// farther than `d + tol + h + r` (`h` its half-length, `r` its radius), and the sphere
    /// is not clearly outside the cone (by 1 mm, so that rounding never drops a part that
    /// [`Field::sphere_span`] would keep).
    fn candidates(&self, field: &Field, link: usize, d: f32, tol: f32) -> u32 {
        let s = F::splat;
        let (ox, oy, oz) = (s(field.o[0]), s(field.o[1]), s(field.o[2]));
        let (ux, uy, uz) = (s(field.u[0]), s(field.u[1]), s(field.u[2]));
        let (cos2, sin_a) = (s(field.cos_a * field.cos_a), s(field.sin_a));
        let (d, tol, limit) = (s(d), s(tol), s(d + tol));
        let zero = s(0.0);
        let mut mask = 0u32;
        for r in 0..PART_REGS {
            let (vx, vy, vz) = (self.x[r] - ox, self.y[r] - oy, self.z[r] - oz);
            let l2 = vx * vx + vy * vy + vz * vz;
            let below = d - self.half_len[r] - tol;
            let above = limit + self.half_len[r] + self.radius[r];
            let off_range =
                (below.simd_gt(zero) & l2.simd_lt(below * below)) | l2.simd_gt(above * above);
            // The centre's distance past the cone's surface, perp·cos a − vu·sin a, beyond
            // the sphere's reach; squared, to spare a root (rounding is far inside the 1 mm).
            let vu = vx * ux + vy * uy + vz * uz;
            let perp2 = (l2 - vu * vu).fast_max(zero);
            let reach = self.half_len[r] + self.radius[r] + s(1e-3) + vu * sin_a;
            let off_cone = reach.simd_lt(zero) | (perp2 * cos2).simd_gt(reach * reach);
            mask |= (!(off_range | off_cone)).to_bitmask() << (LANES * r);
        }
        mask & self.posed & !self.on_link.get(link).copied().unwrap_or(0)
    }
}

/// Four readings' fields of view, from [`Twin::plane_lanes`]: unit axes and the nearest
/// range of the cell's planes in each field and along each axis (m).
struct PlaneLanes {
    u: [[f32; 3]; LANES],
    field: [f32; LANES],
    axis: [f32; LANES],
}

/// The background twin; see the module docs. Build once per layout, then
/// [`Twin::associate`] every frame (it keeps no state between frames).
#[derive(Clone, Debug)]
pub struct Twin {
    /// Per reading: the sensor's link, its cone, and the cosine and sine of its field's
    /// half-angle.
    cones: Vec<(usize, Cone, [f32; 2])>,
    /// The arm's chain (the config's model or URDF): poses the parts.
    model: RobotModel,
    parts: Vec<ArmPart>,
    /// The cell's planes (unit normal, offset) and its capsules, apart: the planes are
    /// ranged four readings at a time ([`Twin::plane_lanes`]).
    planes: Vec<([f32; 3], f32)>,
    fixtures: Vec<Capsule>,
    boxes: Vec<OrientedBox>,
    k_sigma: f32,
    margin: f32,
    arm_margin: f32,
    support_sigma: f32,
    person: Body,
}

impl Twin {
    /// The twin of a robot with sensor `layout` (each sensor's link and cone, as the robot's
    /// integrator knows them) and the arm geometry of `robot` (its model or URDF, link radii
    /// and base, read by [`RobotModel::from_config`]: the published dimensions, not the
    /// simulator's live world), in the cell its integrator
    /// mapped as `cell`, with the settings `cfg`.
    ///
    /// # Errors
    /// [`ConfigError::Invalid`] naming the bad field of `cfg`, `robot` or `cell`.
    pub fn new(
        layout: &SensorLayout,
        robot: &RobotConfig,
        cell: &CellMap,
        cfg: &TwinConfig,
    ) -> Result<Twin, ConfigError> {
        cfg.validate()?;
        robot.validate()?;
        cell.validate()?;
        let model = RobotModel::from_config(robot)?;
        let mut parts = vec![ArmPart {
            link: 0,
            // The base cylinder as a capsule whose top reaches the cylinder's top.
            a: [0.0, 0.0, -robot.base_radius],
            b: [0.0, 0.0, robot.base_height - robot.base_radius],
            radius: robot.base_radius,
        }];
        for c in model.capsules() {
            parts.push(ArmPart {
                link: c.link,
                a: c.a.to_array(),
                b: c.b.to_array(),
                radius: c.radius,
            });
        }
        debug_assert!(parts.len() <= MAX_PARTS);
        let cones = layout
            .sensors
            .iter()
            .map(|s| {
                let half = field_half_angle(&s.cone);
                (s.link, s.cone, [half.cos(), half.sin()])
            })
            .collect();
        let (mut planes, mut fixtures, mut boxes) = (Vec::new(), Vec::new(), Vec::new());
        for shape in &cell.shapes {
            match *shape {
                CellShape::Plane { normal, offset } => planes.push((normal, offset)),
                CellShape::Capsule { a, b, radius } => {
                    fixtures.push(Capsule::new(usize::MAX, a, b, radius))
                }
                CellShape::Box {
                    center,
                    half_extents,
                    yaw,
                } => boxes.push(OrientedBox::upright(center, half_extents, yaw)),
            }
        }
        Ok(Twin {
            cones,
            model,
            parts,
            planes,
            fixtures,
            boxes,
            k_sigma: cfg.k_sigma,
            margin: cfg.margin,
            arm_margin: cfg.arm_margin,
            support_sigma: cfg.support_sigma,
            person: cfg.person,
        })
    }

    /// The twin of the robot an env config describes: its sensor layout, its arm's dimensions
    /// and its cell map ([`Twin::new`] with `env`'s `sensors`, `robot` and `cell`: what the
    /// robot's integrator enters; nothing of the simulated person or walk is read).
    ///
    /// # Errors
    /// As [`Twin::new`].
    pub fn of_env(env: &EnvConfig, cfg: &TwinConfig) -> Result<Twin, ConfigError> {
        Twin::new(&env.sensors.layout(), &env.robot, &env.cell, cfg)
    }

    /// Readings per frame the twin expects.
    pub fn len(&self) -> usize {
        self.cones.len()
    }

    /// Whether the layout has no sensors.
    pub fn is_empty(&self) -> bool {
        self.cones.is_empty()
    }

    /// Classifies every reading of `obs` into `out` (its buffers reused).
    ///
    /// # Errors
    /// [`EnvError::ReadingCount`] when `obs` does not hold one reading per sensor.
    pub fn associate(&self, obs: &Observation, out: &mut Association) -> Result<(), EnvError> {
        let n = self.cones.len();
        if obs.readings.len() != n {
            return Err(EnvError::ReadingCount {
                expected: n,
                got: obs.readings.len(),
            });
        }
        // Every reading's entries are written below; these are placeholders.
        out.labels.clear();
        out.labels.resize(n, Label::Dropout);
        out.background.clear();
        out.background.resize(n, f32::INFINITY);
        out.axis_background.clear();
        out.axis_background.resize(n, f32::INFINITY);
        // A non-finite joint angle poses nothing: the arm is then no background.
        let q_ok = obs.joint_angles.iter().all(|q| q.is_finite());
        let poses = self.model.forward_kinematics(&obs.joint_angles);
        let mut caps = [Capsule::default(); MAX_PARTS];
        let mut m = 0;
        if q_ok {
            for p in &self.parts {
                let (a, b) = if p.link == 0 {
                    (p.a, p.b)
                } else {
                    let pose = &poses[p.link - 1];
                    (
                        pose.transform_point(p.a.into()).to_array(),
                        pose.transform_point(p.b.into()).to_array(),
                    )
                };
                caps[m] = Capsule::new(p.link, a, b, p.radius);
                m += 1;
            }
        }
        let lanes = PartLanes::new(&caps[..m]);
        let outs = (out.labels.chunks_mut(LANES))
            .zip(out.background.chunks_mut(LANES))
            .zip(out.axis_background.chunks_mut(LANES));
        let ins = obs.readings.chunks(LANES).zip(self.cones.chunks(LANES));
        for ((chunk, cones), ((labels, background), axis)) in ins.zip(outs) {
            let planes = self.plane_lanes(chunk, cones);
            for (l, (r, (link, cone, half))) in chunk.iter().zip(cones).enumerate() {
                if !(finite(r.origin) && finite(r.direction)) {
                    (labels[l], background[l], axis[l]) =
                        (Label::Dropout, f32::INFINITY, f32::INFINITY);
                    continue;
                }
                let field = Field {
                    o: r.origin,
                    u: planes.u[l],
                    cos_a: half[0],
                    sin_a: half[1],
                };
                background[l] = self.fixture_range(&field, planes.field[l]);
                labels[l] =
                    self.classify(r, *link, cone, &field, background[l], &caps[..m], &lanes);
                axis[l] = if r.status == Status::NoTarget {
                    let along = Field {
                        cos_a: 1.0,
                        sin_a: 0.0,
                        ..field
                    };
                    self.fixture_range(&along, planes.axis[l])
                } else {
                    f32::INFINITY
                };
            }
        }
        if self.support_sigma < self.k_sigma {
            self.support(obs, out);
        }
        Ok(())
    }

    /// A valid, finite reading's range with the bias taken out, its sigma, and its foreground
    /// tolerance (m): what [`Twin::classify`] decides with.
    fn range_sigma(&self, r: &Reading, cone: &Cone) -> (f32, f32, f32) {
        let d = cone.unbiased(r.distance);
        let sigma = cone.sigma_of(r.sigma, d);
        (d, sigma, self.k_sigma * sigma + self.margin)
    }

    /// The support rule (module docs) over one classified frame: promotes to the person each
    /// static return close enough in front of its background whose field meets the person
    /// behind a clear foreground return. A frame with no such return, or no clear one,
    /// costs a scan of its labels.
    fn support(&self, obs: &Observation, out: &mut Association) {
        let n = out.labels.len();
        for i in 0..n {
            if out.labels[i] != Label::Static {
                continue;
            }
            // A static label implies a valid, finite reading with a finite origin and axis.
            let (r, (_, cone, half)) = (&obs.readings[i], &self.cones[i]);
            let (d, sigma, _) = self.range_sigma(r, cone);
            let stat = out.background[i];
            if stat - d < self.support_sigma * sigma + self.margin {
                continue;
            }
            let field = Field::new(r.origin, r.direction, *half);
            let supported = (0..n).any(|j| {
                out.labels[j] == Label::Human
                    && self
                        .clear_person(&obs.readings[j], &self.cones[j].1, out.background[j])
                        .is_some_and(|body| {
                            field
                                .capsule_span(&body, stat)
                                .is_some_and(|(near, _)| near <= stat)
                        })
            });
            if supported {
                out.labels[i] = Label::Human;
            }
        }
    }

    /// The person a foreground return implies (module docs), when the return is clear of its
    /// background by the full foreground tolerance; `None` for one the support rule promoted.
    fn clear_person(&self, r: &Reading, cone: &Cone, background: f32) -> Option<Capsule> {
        let (d, _, tol) = self.range_sigma(r, cone);
        if d >= background - tol {
            return None;
        }
        let u = unit(r.direction);
        let p = [r.origin[0] + u[0] * d, r.origin[1] + u[1] * d];
        let h = (u[0] * u[0] + u[1] * u[1]).sqrt();
        let rho = self.person.radius;
        // A return from straight above gives no direction to stand back along.
        let (cx, cy) = if h > 1e-3 {
            (p[0] + rho * u[0] / h, p[1] + rho * u[1] / h)
        } else {
            (p[0], p[1])
        };
        let top = (self.person.height - rho).max(rho);
        Some(Capsule::new(usize::MAX, [cx, cy, rho], [cx, cy, top], rho))
    }

    /// The nearest range in `field` of the cell's planes, `planes` (from
    /// [`Twin::plane_lanes`]), and of its capsules and boxes (m).
    fn fixture_range(&self, field: &Field, planes: f32) -> f32 {
        let mut near = planes;
        for c in &self.fixtures {
            if let Some((range, _)) = field.capsule_span(c, f32::INFINITY) {
                near = near.min(range);
            }
        }
        for b in &self.boxes {
            // A box wholly beyond the nearest surface so far cannot be nearer.
            let v = sub(b.centre, field.o);
            if dot(v, v).sqrt() - b.bounding_radius() >= near {
                continue;
            }
            if let Some(range) = b.range_in_cone(field.o, field.u, field.cos_a, field.sin_a) {
                near = near.min(range);
            }
        }
        near
    }

    /// For up to four readings and their cones: each field's unit axis, and the nearest range
    /// of the cell's planes in its field of view and along its axis (m; infinite when none),
    /// lane by lane — the scalar `Field::plane_range`'s operations in its order (a test holds
    /// the two equal bit for bit).
    fn plane_lanes(&self, chunk: &[Reading], cones: &[(usize, Cone, [f32; 2])]) -> PlaneLanes {
        let s = F::splat;
        let (zero, one, inf) = (s(0.0), s(1.0), s(f32::INFINITY));
        // Lanes past the last reading: a benign field, never read.
        let mut v = [[0.0f32; LANES]; 8];
        (v[5], v[6]) = ([1.0; LANES], [1.0; LANES]);
        for (l, (r, c)) in chunk.iter().zip(cones).enumerate() {
            [v[0][l], v[1][l], v[2][l]] = r.origin;
            [v[3][l], v[4][l], v[5][l]] = r.direction;
            [v[6][l], v[7][l]] = c.2;
        }
        let [ox, oy, oz, dx, dy, dz, cos_a, sin_a] = v.map(F::from);
        let (o, d) = ([ox, oy, oz], [dx, dy, dz]);
        // Field::new's unit axis.
        let n = (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]).sqrt();
        let pos = n.simd_gt(zero);
        let u = [
            pos.bitselect(d[0] / n, zero),
            pos.bitselect(d[1] / n, zero),
            pos.bitselect(d[2] / n, one),
        ];
        let (mut near, mut near_axis) = (inf, inf);
        for &([nx, ny, nz], offset) in &self.planes {
            let h = s(nx) * o[0] + s(ny) * o[1] + s(nz) * o[2] - s(offset);
            let cos_phi = -(s(nx) * u[0] + s(ny) * u[1] + s(nz) * u[2]);
            let sin_phi = (one - cos_phi * cos_phi).fast_max(zero).sqrt();
            let steep = cos_phi
                .simd_ge(cos_a)
                .bitselect(one, cos_phi * cos_a + sin_phi * sin_a);
            // Along the axis (half-angle 0): cos_phi itself, at most 1.
            let steep_axis = cos_phi.simd_ge(one).bitselect(one, cos_phi);
            let range = |c: F| {
                let ahead = c.simd_le(s(1e-6)).bitselect(inf, h / c);
                h.simd_le(zero).bitselect(zero, ahead)
            };
            near = near.fast_min(range(steep));
            near_axis = near_axis.fast_min(range(steep_axis));
        }
        let [ux, uy, uz] = u.map(F::to_array);
        PlaneLanes {
            u: std::array::from_fn(|l| [ux[l], uy[l], uz[l]]),
            field: near.to_array(),
            axis: near_axis.to_array(),
        }
    }

    /// The class of one reading (its origin and direction finite) in `field`, its field of
    /// view, with `stat` the nearest range of the cell's static surfaces in it.
    #[allow(clippy::too_many_arguments)]
    fn classify(
        &self,
        r: &Reading,
        link: usize,
        cone: &Cone,
        field: &Field,
        stat: f32,
        caps: &[Capsule],
        lanes: &PartLanes,
    ) -> Label {
        match r.status {
            Status::NoTarget => Label::NoReturn,
            Status::Invalid | Status::Dropout => Label::Dropout,
            Status::Valid if !r.distance.is_finite() => Label::Dropout,
            Status::Valid => {
                let (d, _, tol) = self.range_sigma(r, cone);
                let arm_tol = tol + self.arm_margin;
                // An arm part explains the return when the return lies in its range span in
                // the cone ([nearest, farthest front point]) widened by the tolerance; only
                // the parts the lanes' cull keeps are looked at in detail.
                let mut left = lanes.candidates(field, link, d, arm_tol);
                let mut explained = false;
                while left != 0 && !explained {
                    let c = &caps[left.trailing_zeros() as usize];
                    left &= left - 1;
                    explained = field.capsule_explains(c, d, arm_tol);
                }
                if explained {
                    Label::Robot
                } else if d >= stat - tol {
                    Label::Static
                } else {
                    Label::Human
                }
            }
        }
    }
}

/// The half-angle (rad) of the round cone that holds a reading's whole field of view: the
/// cone's own for a single-zone sensor; for a zone, the one through the corners of its square.
fn field_half_angle(cone: &Cone) -> f32 {
    match &cone.zone {
        None => cone.half_angle,
        Some(cell) => {
            let [a, b] = cell.bounds();
            let ta = (0.5 * (a[1] - a[0])).tan();
            let tb = (0.5 * (b[1] - b[0])).tan();
            (ta * ta + tb * tb).sqrt().atan()
        }
    }
}

/// A continuous field of view: apex, unit axis, half-angle.
#[derive(Clone, Copy, Debug)]
struct Field {
    o: [f32; 3],
    u: [f32; 3],
    cos_a: f32,
    sin_a: f32,
}

fn finite(v: [f32; 3]) -> bool {
    v[0].is_finite() && v[1].is_finite() && v[2].is_finite()
}

fn sub(a: [f32; 3], b: [f32; 3]) -> [f32; 3] {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}

fn dot(a: [f32; 3], b: [f32; 3]) -> f32 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

/// `v` scaled to unit length; straight up for a zero vector (never a sensor's axis).
fn unit(v: [f32; 3]) -> [f32; 3] {
    let n = dot(v, v).sqrt();
    if n > 0.0 {
        [v[0] / n, v[1] / n, v[2] / n]
    } else {
        [0.0, 0.0, 1.0]
    }
}

impl Field {
    /// The field of apex `o`, axis `dir` and a half-angle of cosine and sine `half` (the
    /// main pass builds its fields in [`Twin::plane_lanes`], whose scalar reference this is
    /// too; the support rule builds the few it needs here).
    fn new(o: [f32; 3], dir: [f32; 3], half: [f32; 2]) -> Field {
        Field {
            o,
            u: unit(dir),
            cos_a: half[0],
            sin_a: half[1],
        }
    }

    /// Nearest range of the plane `normal · p = offset`: the scalar reference of
    /// [`Twin::plane_lanes`] (free side `> offset`) in the field.
    #[cfg(test)]
    fn plane_range(&self, normal: [f32; 3], offset: f32) -> f32 {
        let h = dot(normal, self.o) - offset;
        if h <= 0.0 {
            // The apex is on or behind the surface: it is touching.
            return 0.0;
        }
        // φ: the angle between the axis and the way into the plane; the steepest ray of the
        // field is at max(φ − a, 0) from it.
        let cos_psi =
            crate::field::round_steepest_cos(-dot(normal, self.u), self.cos_a, self.sin_a);
        if cos_psi <= 1e-6 {
            f32::INFINITY
        } else {
            h / cos_psi
        }
    }

    /// The sphere's nearest range in the field and the range of its centre (the farthest a
    /// point of its front can be), `None` when the field misses it.
    fn sphere_span(&self, c: [f32; 3], r: f32) -> Option<(f32, f32)> {
        let v = sub(c, self.o);
        let vu = dot(v, self.u);
        // Wholly behind the sensor's plane: outside any forward cone (half-angle < 90°).
        if vu < -r {
            return None;
        }
        let l = dot(v, v).sqrt();
        if l <= r {
            return Some((0.0, l + r));
        }
        let cos_t = vu / l;
        if cos_t >= self.cos_a {
            return Some((l - r, l));
        }
        let sin_t = (1.0 - cos_t * cos_t).max(0.0).sqrt();
        // δ = θ − a, the angle from the nearest cone ray to the centre.
        let cos_d = cos_t * self.cos_a + sin_t * self.sin_a;
        let sin_d = sin_t * self.cos_a - cos_t * self.sin_a;
        if cos_d <= 0.0 {
            return None;
        }
        let p = l * sin_d;
        if p >= r {
            return None;
        }
        let near = l * cos_d - (r * r - p * p).sqrt();
        Some((near.max(0.0), l))
    }

    /// A capsule's span in the field (see [`Field::sphere_span`]), `None` when the field misses
    /// it or its bounding sphere lies wholly beyond `limit` (m).
    fn capsule_span(&self, c: &Capsule, limit: f32) -> Option<(f32, f32)> {
        let (slack, samples) = self.capsule_samples(c, limit)?;
        let (near, far) = samples.reduce(|(bn, bf), (n, f)| (bn.min(n), bf.max(f)))?;
        // A front point of the capsule in the field lies within a radius of some sample's centre.
        Some(((near - slack).max(0.0), far + c.radius))
    }

    /// Whether a return at `d` (m) can come from the capsule: `d` lies in its span (see
    /// [`Field::capsule_span`] with the limit `d + tol`) widened by `tol` (m). It stops at the
    /// first sample that settles it: the span only grows with every sample.
    fn capsule_explains(&self, c: &Capsule, d: f32, tol: f32) -> bool {
        let Some((slack, mut samples)) = self.capsule_samples(c, d + tol) else {
            return false;
        };
        let (mut near, mut far) = (f32::INFINITY, f32::NEG_INFINITY);
        samples.any(|(n, f)| {
            (near, far) = (near.min(n), far.max(f));
            d >= (near - slack).max(0.0) - tol && d <= far + c.radius + tol
        })
    }

    /// The spans ([`Field::sphere_span`]) of a capsule's sampled spheres that the field meets,
    /// and the sampling's slack (m): between two sampled spheres the capsule bulges past their
    /// union by at most that much. `None` when the field misses the capsule's bounding sphere or
    /// that sphere lies wholly beyond `limit` (m).
    fn capsule_samples<'a>(
        &'a self,
        c: &'a Capsule,
        limit: f32,
    ) -> Option<(f32, impl Iterator<Item = (f32, f32)> + 'a)> {
        let r = c.radius;
        let len = 2.0 * c.half_len;
        // Cull by the bounding sphere first: most parts are outside most cones.
        let (near, _) = self.sphere_span(c.mid, c.half_len + r)?;
        if near > limit {
            return None;
        }
        let step = 0.5 * r;
        let n = (len / step).ceil().max(1.0) as usize;
        let h = 0.5 * len / n as f32;
        let slack = r - (r * r - h * h).max(0.0).sqrt();
        let (first, last) = self.sample_window(c, n)?;
        let samples = (first..=last).filter_map(move |k| {
            let t = k as f32 / n as f32;
            let (a, ab) = (c.a, c.ab);
            self.sphere_span([a[0] + t * ab[0], a[1] + t * ab[1], a[2] + t * ab[2]], r)
        });
        Some((slack, samples))
    }

    /// The samples `k / n` (`k` in `0..=n`) of a capsule's segment whose spheres the field can
    /// meet: those whose centre lies in this cone dilated by the radius. The dilation lies
    /// inside the cone of the same axis and angle whose apex is `radius / sin a` farther back,
    /// so the window is where the segment is inside that cone (`f(t) = (w·u)² − cos²a |w|² ≥
    /// 0`, a quadratic in `t`), widened by a sample each way and 0.1 mm so that rounding never
    /// drops a sample that meets the field. `None` when no sample can.
    fn sample_window(&self, c: &Capsule, n: usize) -> Option<(usize, usize)> {
        if self.sin_a < 1e-3 {
            return Some((0, n));
        }
        let back = (c.radius * 1.001 + 1e-4) / self.sin_a;
        let apex = [
            self.o[0] - back * self.u[0],
            self.o[1] - back * self.u[1],
            self.o[2] - back * self.u[2],
        ];
        let w0 = sub(c.a, apex);
        let (p0, q) = (dot(w0, self.u), dot(c.ab, self.u));
        let c2 = self.cos_a * self.cos_a;
        let qa = q * q - c2 * dot(c.ab, c.ab);
        let qb = 2.0 * (p0 * q - c2 * dot(w0, c.ab));
        let qc = p0 * p0 - c2 * dot(w0, w0);
        let f = |t: f32| (qa * t + qb) * t + qc;
        // The hull of {t in [0, 1] : f(t) >= 0}: from an end where f holds, else from the
        // root nearest that end inside [0, 1].
        let disc = qb * qb - 4.0 * qa * qc;
        if qa.abs() < 1e-6 || !disc.is_finite() {
            // Nearly along the cone's surface: no window worth the rounding.
            return Some((0, n));
        }
        let roots = if disc < 0.0 {
            [f32::NAN; 2]
        } else {
            // The stable pair of roots.
            let s = -0.5 * (qb + qb.signum() * disc.sqrt());
            let (r1, r2) = (s / qa, if s != 0.0 { qc / s } else { 0.0 });
            [r1.min(r2), r1.max(r2)]
        };
        let inside = |t: &&f32| (0.0..=1.0).contains(*t);
        let (at0, at1) = (f(0.0) >= 0.0, f(1.0) >= 0.0);
        let lo = match (at0, roots.iter().find(inside)) {
            (true, _) => 0.0,
            (false, Some(t)) => *t,
            (false, None) if at1 => 1.0,
            (false, None) => return None,
        };
        let hi = match (at1, roots.iter().rev().find(inside)) {
            (true, _) => 1.0,
            (false, Some(t)) => *t,
            (false, None) => lo,
        };
        let nf = n as f32;
        let first = ((lo * nf).floor() - 1.0).max(0.0) as usize;
        let last = (((hi * nf).ceil() + 1.0) as usize).min(n);
        Some((first, last))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::EnvConfig;
    use crate::testing::random_unit;
    use rand::{RngExt, SeedableRng, rngs::StdRng};

    fn deg(d: f32) -> f32 {
        d.to_radians()
    }

    fn cs(a: f32) -> [f32; 2] {
        [a.cos(), a.sin()]
    }

    /// First hit of the unit ray from the origin along `d` on the sphere (c, r).
    fn ray_sphere(d: [f32; 3], c: [f32; 3], r: f32) -> Option<f32> {
        let b = dot(d, c);
        let disc = b * b - (dot(c, c) - r * r);
        (disc >= 0.0).then(|| b - disc.sqrt()).filter(|t| *t >= 0.0)
    }

    #[test]
    fn a_tilted_cone_meets_the_floor_at_its_steepest_ray() {
        let e = deg(30.0);
        let a = deg(12.5);
        let f = Field::new([0.0, 0.0, 1.0], [e.cos(), 0.0, -e.sin()], cs(a));
        let r = f.plane_range([0.0, 0.0, 1.0], 0.0);
        let want = 1.0 / (e + a).sin();
        assert!((r - want).abs() < 1e-5, "{r} vs {want}");
        // Pointing up: the floor is not in the field.
        let up = Field::new([0.0, 0.0, 1.0], [0.0, 0.0, 1.0], cs(a));
        assert!(up.plane_range([0.0, 0.0, 1.0], 0.0).is_infinite());
        // Straight down: the height.
        let down = Field::new([0.0, 0.0, 1.0], [0.0, 0.0, -1.0], cs(a));
        assert!((down.plane_range([0.0, 0.0, 1.0], 0.0) - 1.0).abs() < 1e-6);
    }

    #[test]
    fn a_sphere_beside_the_axis_is_met_by_the_cone_edge() {
        let a = deg(12.5);
        let f = Field::new([0.0; 3], [1.0, 0.0, 0.0], cs(a));
        // On the axis: its front.
        let (near, far) = f.sphere_span([1.0, 0.0, 0.0], 0.1).unwrap();
        assert!((near - 0.9).abs() < 1e-6 && (far - 1.0).abs() < 1e-6);
        // 20° off the axis at 1 m, radius 0.15: the edge ray at 12.5° passes sin(7.5°) m from
        // its centre, inside it.
        let t = deg(20.0);
        let c = [t.cos(), t.sin(), 0.0];
        let (near, _) = f.sphere_span(c, 0.15).unwrap();
        let p = deg(7.5).sin();
        let want = deg(7.5).cos() - (0.15f32 * 0.15 - p * p).sqrt();
        assert!((near - want).abs() < 1e-5, "{near} vs {want}");
        // Checked against a dense sampling of the cone.
        let mut best = f32::INFINITY;
        for i in 0..=200 {
            let th = a * i as f32 / 200.0;
            let d = [th.cos(), th.sin(), 0.0];
            if let Some(t) = ray_sphere(d, c, 0.15) {
                best = best.min(t);
            }
        }
        assert!((near - best).abs() < 1e-3, "{near} vs sampled {best}");
        // 30° off: missed.
        let t = deg(30.0);
        assert!(f.sphere_span([t.cos(), t.sin(), 0.0], 0.15).is_none());
    }

    #[test]
    fn a_capsule_span_is_conservative_and_tight() {
        let cap = |a, b| Capsule::new(0, a, b, 0.05);
        let f = Field::new([0.0; 3], [1.0, 0.0, 0.0], cs(deg(12.5)));
        // A vertical capsule across the axis at 1 m: its front at 0.95 m, the sampling's
        // conservative slack at most 14 % of the radius.
        let (near, far) = f
            .capsule_span(&cap([1.0, 0.0, -1.0], [1.0, 0.0, 1.0]), f32::INFINITY)
            .unwrap();
        assert!(near <= 0.95 && near > 0.95 - 0.14 * 0.05, "{near}");
        // Wholly beyond the limit: not looked at; within it, seen.
        let short = cap([1.0, 0.0, -0.1], [1.0, 0.0, 0.1]);
        assert!(f.capsule_span(&short, 0.5).is_none());
        assert!(f.capsule_span(&short, 1.0).is_some());
        // The farthest front point in the cone: the sphere at the cone's edge (1.033 m) plus r.
        assert!((1.03..=1.1).contains(&far), "{far}");
        assert!(
            f.capsule_span(&cap([1.0, 1.0, -1.0], [1.0, 1.0, 1.0]), f32::INFINITY)
                .is_none()
        );
    }

    /// The span over every sample of the segment, none skipped.
    fn span_of_all_samples(f: &Field, c: &Capsule) -> Option<(f32, f32)> {
        let r = c.radius;
        let n = ((2.0 * c.half_len) / (0.5 * r)).ceil().max(1.0) as usize;
        let h = c.half_len / n as f32;
        let slack = r - (r * r - h * h).max(0.0).sqrt();
        let mut best: Option<(f32, f32)> = None;
        for k in 0..=n {
            let t = k as f32 / n as f32;
            let s = std::array::from_fn(|i| c.a[i] + t * c.ab[i]);
            if let Some((near, far)) = f.sphere_span(s, r) {
                let (bn, bf) = best.unwrap_or((near, far));
                best = Some((bn.min(near), bf.max(far)));
            }
        }
        best.map(|(near, far)| ((near - slack).max(0.0), far + r))
    }

    /// Random capsules about random cones: many cross the field, many graze it, some lie along
    /// its surface (a segment on a cone ray, pushed out by about its radius).
    fn random_cases(seed: u64, count: usize) -> Vec<(Field, Capsule)> {
        let mut rng = StdRng::seed_from_u64(seed);
        let v = |x: rapier3d::prelude::Vector| x.to_array();
        (0..count)
            .map(|k| {
                let half = deg(rng.random_range(2.0..30.0));
                let u = v(random_unit(&mut rng));
                let f = Field::new([0.1, -0.2, 0.8], u, cs(half));
                let radius = rng.random_range(0.02..0.12);
                let (a, b) = if k % 3 == 0 {
                    // Along the cone's surface: a ray at the half-angle, off by ± a radius.
                    let side = v(random_unit(&mut rng));
                    let perp = sub(side, u.map(|x| x * dot(side, u)));
                    let n = dot(perp, perp).sqrt();
                    let ray: [f32; 3] =
                        std::array::from_fn(|i| half.cos() * u[i] + half.sin() * perp[i] / n);
                    let out = radius * rng.random_range(0.8..1.2) / half.cos();
                    let p =
                        |t: f32| std::array::from_fn(|i| f.o[i] + t * ray[i] + out * perp[i] / n);
                    (p(rng.random_range(0.0..1.0)), p(rng.random_range(0.5..2.5)))
                } else {
                    let p = |rng: &mut StdRng| {
                        std::array::from_fn(|i| f.o[i] + rng.random_range(-1.5..1.5))
                    };
                    (p(&mut rng), p(&mut rng))
                };
                (f, Capsule::new(1, a, b, radius))
            })
            .collect()
    }

    #[test]
    fn the_sample_window_drops_no_sample_the_field_meets() {
        let cases = random_cases(5, 20_000);
        let (mut met, mut explained) = (0, 0);
        for (f, c) in &cases {
            let want = span_of_all_samples(f, c);
            // With no limit the span is over the window's samples alone.
            assert_eq!(f.capsule_span(c, f32::INFINITY), want, "{f:?} {c:?}");
            met += want.is_some() as usize;
            // Stopping at the first sample that settles it decides as the whole span does.
            for (d, tol) in [(0.3, 0.05), (0.9, 0.1), (1.6, 0.02)] {
                let whole = f
                    .capsule_span(c, d + tol)
                    .is_some_and(|(near, far)| d >= near - tol && d <= far + tol);
                assert_eq!(f.capsule_explains(c, d, tol), whole, "{f:?} {c:?} {d}");
                explained += whole as usize;
            }
        }
        assert!(explained > 300, "{explained} returns explained");
        // The cases exercise the window: a good share of the capsules are in the field.
        assert!(met > 4_000, "{met} of {} capsules met", cases.len());
    }

    #[test]
    fn the_lanes_cull_keeps_every_part_that_can_explain_a_return() {
        let mut rng = StdRng::seed_from_u64(6);
        let cases = random_cases(7, 2_000);
        let (mut kept, mut explaining) = (0, 0);
        for group in cases.chunks(MAX_PARTS) {
            let f = group[0].0;
            let caps: Vec<Capsule> = group.iter().map(|(_, c)| *c).collect();
            let lanes = PartLanes::new(&caps);
            for _ in 0..20 {
                let (d, tol) = (rng.random_range(0.0..2.5), rng.random_range(0.0..0.2));
                let mask = lanes.candidates(&f, 0, d, tol);
                for (i, c) in caps.iter().enumerate() {
                    // The range cull, one part at a time: its bounding sphere's centre
                    // within [d − tol − h, d + tol + h + r] of the apex.
                    let l = dot(sub(c.mid, f.o), sub(c.mid, f.o)).sqrt();
                    let in_range = l >= d - tol - c.half_len - 1e-4
                        && l <= d + tol + c.half_len + c.radius + 1e-4;
                    let explains = in_range
                        && span_of_all_samples(&f, c).is_some_and(|(near, far)| {
                            near <= d + tol && d >= near - tol && d <= far + tol
                        });
                    if explains {
                        explaining += 1;
                        assert!(mask & (1 << i) != 0, "part {i} dropped: {c:?}, d {d}");
                    }
                    kept += (mask >> i) as usize & 1;
                }
                // A ring never ranges its own link: parts on link 1 are never candidates.
                assert_eq!(lanes.candidates(&f, 1, d, tol), 0);
            }
        }
        // The cull is a cull: it drops most parts, and the parts that explain are many.
        assert!(
            explaining > 100 && kept < 2_000 * 20 / 2,
            "{explaining} {kept}"
        );
    }

    #[test]
    fn the_plane_lanes_are_the_scalar_plane_range_bit_for_bit() {
        let cfg = EnvConfig::default();
        let layout = cfg.sensors.layout();
        let cell = CellMap {
            shapes: vec![
                CellShape::Plane {
                    normal: [0.0, 0.0, 1.0],
                    offset: 0.0,
                },
                // A wall 1.2 m in front of the base.
                CellShape::Plane {
                    normal: [-1.0, 0.0, 0.0],
                    offset: -1.2,
                },
            ],
        };
        let twin = Twin::new(&layout, &cfg.robot, &cell, &TwinConfig::default()).unwrap();
        let mut rng = StdRng::seed_from_u64(8);
        let (mut finite_field, mut touching) = (0, 0);
        for _ in 0..200 {
            // Readings from random apexes, some below the floor or behind the wall, along random
            // directions of random length (one in 13 of length zero).
            let chunk: Vec<Reading> = (0..LANES - 1 + rng.random_range(0..2))
                .map(|k| Reading {
                    origin: [
                        rng.random_range(-0.5..1.5),
                        rng.random_range(-1.0..1.0),
                        rng.random_range(-0.2..1.8),
                    ],
                    direction: if k == 2 && rng.random_range(0..4) == 0 {
                        [0.0; 3]
                    } else {
                        (random_unit(&mut rng) * rng.random_range(0.5..2.0)).to_array()
                    },
                    ..Reading::default()
                })
                .collect();
            let at = rng.random_range(0..layout.len() - LANES);
            let cones = &twin.cones[at..at + chunk.len()];
            let lanes = twin.plane_lanes(&chunk, cones);
            for (l, (r, c)) in chunk.iter().zip(cones).enumerate() {
                let field = Field::new(r.origin, r.direction, c.2);
                let axis = Field::new(r.origin, r.direction, [1.0, 0.0]);
                let scalar = |f: &Field| {
                    twin.planes
                        .iter()
                        .map(|&(n, o)| f.plane_range(n, o))
                        .fold(f32::INFINITY, f32::min)
                };
                let (want, want_axis) = (scalar(&field), scalar(&axis));
                assert_eq!(lanes.u[l].map(f32::to_bits), field.u.map(f32::to_bits));
                assert_eq!(lanes.field[l].to_bits(), want.to_bits(), "{r:?}");
                assert_eq!(lanes.axis[l].to_bits(), want_axis.to_bits(), "{r:?}");
                finite_field += (want.is_finite() && want > 0.0) as usize;
                touching += (want == 0.0) as usize;
            }
        }
        // Both branches of the range are exercised.
        assert!(
            finite_field > 200 && touching > 20,
            "{finite_field} {touching}"
        );
    }

    #[test]
    fn statuses_class_without_geometry() {
        let cfg = EnvConfig::default();
        let layout = cfg.sensors.layout();
        let twin = Twin::of_env(&cfg, &TwinConfig::default()).unwrap();
        let mut obs = Observation {
            readings: vec![Reading::default(); layout.len()],
            ..Observation::default()
        };
        for (k, r) in obs.readings.iter_mut().enumerate() {
            r.direction = [1.0, 0.0, 0.0];
            r.origin = [0.0, 0.0, 1.0];
            r.distance = 2.0;
            r.status = [Status::NoTarget, Status::Invalid, Status::Dropout][k % 3];
        }
        let mut out = Association::default();
        twin.associate(&obs, &mut out).unwrap();
        for (k, l) in out.labels.iter().enumerate() {
            let want = [Label::NoReturn, Label::Dropout, Label::Dropout][k % 3];
            assert_eq!(*l, want, "reading {k}");
        }
        obs.readings.pop();
        assert!(matches!(
            twin.associate(&obs, &mut out),
            Err(EnvError::ReadingCount {
                expected: 48,
                got: 47
            })
        ));
        let person = Body {
            radius: 0.0,
            height: 1.75,
        };
        for (bad, field) in [
            (
                TwinConfig {
                    k_sigma: f32::NAN,
                    ..TwinConfig::default()
                },
                "twin.k_sigma",
            ),
            (
                TwinConfig {
                    support_sigma: -1.0,
                    ..TwinConfig::default()
                },
                "twin.support_sigma",
            ),
            (
                TwinConfig {
                    person,
                    ..TwinConfig::default()
                },
                "twin.person.radius",
            ),
        ] {
            let e = Twin::of_env(&cfg, &bad).unwrap_err().to_string();
            assert!(e.contains(field), "{e}");
        }
    }
}
