//! Beam geometry: where a person's vertical capsule, centred at a floor point with a given
//! radius, meets one sensor's cone. Two models of the cone:
//!
//! - **Exact** (the simulator's sampled pattern): the layout's [`Cone::pattern`] rays from the
//!   reading's `direction` and `up`, each cast against the body's vertical cylinder. The
//!   expected range is the nearest ray's hit; a body no ray meets gets the floor-plane distance
//!   to the nearest ray as a lateral miss. With a 25° cone the return usually comes from an
//!   off-axis ray, and knowing which directions were sampled halved the ray filter's error on
//!   the env — but a real single-zone sensor integrates its cone continuously, so this model
//!   knows something only the simulator knows.
//! - **Wedge** (the continuous cone): rays run close to horizontal and the capsule is vertical,
//!   so the cone becomes a wedge around the centre ray's horizontal direction (half-angle
//!   widened by `1 / cos(elevation)`); the expected range is the distance to the nearest
//!   capsule point inside the wedge (`D - r` when the centre is inside, the edge ray's hit
//!   otherwise), converted back to a 3-D range along the centre ray's elevation. A capsule
//!   beside the wedge gets a lateral miss instead.
//!
//! A zone of a multizone sensor is a beam like any other: its cone is the zone's
//! (`Cone::zone`): the exact model casts the zone's sampled rays ([`Cone::pattern`]), the wedge
//! uses the equal-area half-angle of the zone's square. A return's range is taken with the
//! sensor's calibrated bias removed.
//!
//! The radius comes per particle (the ray filter estimates it), so every routine takes it
//! alongside the position. Frames: world, metres.

use std::ops::Range;

use insideout_env::{Cone, Label, Reading};

/// Smallest horizontal fraction of a centre ray (cos of its elevation) the model uses: rays
/// steeper than about 78° from horizontal degenerate the floor-plane wedge and see at most
/// the person's head or feet.
const MIN_HORIZONTAL: f32 = 0.2;

/// The capsule's horizontal radius at height `z` for a body of radius `r` and height `top`
/// standing on the floor: `r` along its straight part `[r, top - r]`, less on the rounded
/// ends, 0 above the head and below the floor. Branch-free, for the particle loops.
#[inline(always)]
pub(crate) fn profile(r: f32, top: f32, z: f32) -> f32 {
    let dz = (z - (top - r)).max(r - z).max(0.0);
    let v = (r * r - dz * dz).max(0.0).sqrt();
    if dz < r { v } else { 0.0 }
}

/// One cone ray prepared for the cylinder test in the floor plane.
#[derive(Clone, Copy, Debug, Default)]
pub(crate) struct ConeRay {
    /// Horizontal part of the unit ray.
    d: [f32; 2],
    /// 1 / |horizontal part|² (0 for a vertical ray, which cannot meet a vertical body at a
    /// usable range).
    inv_a: f32,
    /// Vertical part of the unit ray.
    dz: f32,
    /// Whether the ray, within the cone's range, passes heights where some body of the prior
    /// is rounded (head or feet): only then is the capsule profile worth its two extra square
    /// roots per particle.
    rounded: bool,
}

/// The heights the exact rays are sorted by: the prior's largest radius and the body height
/// (m). Below `radius_max` and above `top - radius_max` some body of the prior is rounded;
/// outside `[0, top]` no body is.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Heights {
    pub radius_max: f32,
    pub top: f32,
}

/// One reading prepared for the particle loops: its geometry and its measurement.
#[derive(Clone, Debug)]
pub(crate) struct Beam {
    /// Sensor origin (m).
    pub o: [f32; 3],
    /// Unit horizontal direction of the centre ray.
    pub u: [f32; 2],
    /// 1 / (horizontal fraction of the centre ray).
    pub inv_h: f32,
    /// Vertical component of the unit centre ray.
    pub dz: f32,
    /// Sine and cosine of the wedge half-angle in the floor plane.
    sin_w: f32,
    cos_w: f32,
    /// Sine of the cone's half-angle.
    pub sin_half: f32,
    /// The measured distance, clamped to the cone's range (m).
    pub d: f32,
    /// The cone's range (m).
    pub max_range: f32,
    /// Whether the reading is a return from the person.
    pub human: bool,
    /// Floor-plane box (xmin, xmax, ymin, ymax) outside which this beam cannot affect a
    /// particle.
    pub reach: [f32; 4],
    /// Whether the beam is modelled by its exact rays (else by the wedge).
    pub exact: bool,
    /// The exact cone rays that can meet a body, as a range into the frame's ray list.
    pub rays: Range<usize>,
}

impl Beam {
    /// The beam of reading `r`, classed `label` (the twin's association, or the truth for the
    /// oracle baselines), taken with cone `cone`; `grow` (m) widens its reach box (the
    /// largest body radius plus the lateral tolerance); `exact` (the body's heights) appends
    /// the cone's sampled rays that can meet a body to `rays`. `None` for readings that carry
    /// no evidence: dropouts, non-finite numbers and near-vertical rays.
    pub fn new(
        r: &Reading,
        label: Label,
        cone: &Cone,
        grow: f32,
        exact: Option<Heights>,
        rays: &mut Vec<ConeRay>,
    ) -> Option<Beam> {
        let human = match label {
            Label::Human => true,
            Label::NoReturn | Label::Static | Label::Robot => false,
            Label::Dropout => return None,
        };
        let [dx, dy, dz] = r.direction;
        let h = dx.hypot(dy);
        if h.is_nan()
            || h < MIN_HORIZONTAL
            || !r.distance.is_finite()
            || !r.origin.iter().all(|v| v.is_finite())
        {
            return None;
        }
        let u = [dx / h, dy / h];
        let sin_half = cone.half_angle.sin();
        let sin_w = (sin_half / h).min(1.0);
        let cos_w = (1.0 - sin_w * sin_w).sqrt();
        let d = r.distance.clamp(0.0, cone.max_range);
        // A return's range with the sensor's calibrated bias taken out (`true + bias_abs +
        // bias_rel · true`, inverted; no change for an unbiased sensor); "nothing within range"
        // stays at the range.
        let d = if label.is_return() {
            cone.unbiased(d)
        } else {
            d
        };
        // Box around the wedge out to the return's horizontal reach, grown by the body and
        // the lateral tolerance.
        let l = d * h;
        let e1 = [u[0] * cos_w - u[1] * sin_w, u[0] * sin_w + u[1] * cos_w];
        let e2 = [u[0] * cos_w + u[1] * sin_w, -u[0] * sin_w + u[1] * cos_w];
        let mut reach = [
            f32::INFINITY,
            f32::NEG_INFINITY,
            f32::INFINITY,
            f32::NEG_INFINITY,
        ];
        for p in [
            [0.0, 0.0],
            [l * e1[0], l * e1[1]],
            [l * e2[0], l * e2[1]],
            [l * u[0], l * u[1]],
        ] {
            reach[0] = reach[0].min(r.origin[0] + p[0] - grow);
            reach[1] = reach[1].max(r.origin[0] + p[0] + grow);
            reach[2] = reach[2].min(r.origin[1] + p[1] - grow);
            reach[3] = reach[3].max(r.origin[1] + p[1] + grow);
        }
        let start = rays.len();
        // The pattern is built from the reading's own frame; without a usable `up` (a
        // hand-built reading) the beam falls back to the wedge.
        let up_len = r.up.iter().map(|v| v * v).sum::<f32>().sqrt();
        let exact = exact.filter(|_| up_len.is_finite() && up_len > 0.5);
        if let Some(hs) = exact {
            let (o, reach) = (r.origin[2], cone.max_range);
            rays.extend(cone.pattern(r.direction, r.up).filter_map(|c| {
                let a = c[0] * c[0] + c[1] * c[1];
                let (z0, z1) = (o.min(o + reach * c[2]), o.max(o + reach * c[2]));
                // Entirely above the head or below the floor: it cannot see the body.
                (z1 >= 0.0 && z0 <= hs.top).then_some(ConeRay {
                    d: [c[0], c[1]],
                    inv_a: if a > 1e-6 { 1.0 / a } else { 0.0 },
                    dz: c[2],
                    rounded: z0 < hs.radius_max || z1 > hs.top - hs.radius_max,
                })
            }));
        }
        Some(Beam {
            o: r.origin,
            u,
            inv_h: 1.0 / h,
            dz,
            sin_w,
            cos_w,
            sin_half,
            d,
            max_range: cone.max_range,
            human,
            reach,
            exact: exact.is_some(),
            rays: start..rays.len(),
        })
    }

    /// Whether the reach box misses the particles' bounding box `bb` (xmin, xmax, ymin,
    /// ymax).
    pub fn misses(&self, bb: &[f32; 4]) -> bool {
        let r = &self.reach;
        r[1] < bb[0] || r[0] > bb[1] || r[3] < bb[2] || r[2] > bb[3]
    }

    /// The wedge's expected 3-D range (m) of the nearest return from a body of radius `rad`
    /// and height `top` centred at `(x, y)`, and the body's signed lateral margin (m): how far
    /// it lies outside the wedge, negative by how deep the wedge reaches into it. With a
    /// positive margin the range is that of the wedge edge's closest approach. The radius is the capsule's at the height band the cone spans
    /// at the body nearest its straight part (less for a cone that sees only the head or the
    /// feet; a cone entirely above or below the body cannot see it: infinite range and miss).
    #[inline(always)]
    pub fn wedge(&self, x: f32, y: f32, rad: f32, top: f32) -> (f32, f32) {
        let (wx, wy) = (x - self.o[0], y - self.o[1]);
        let dist = (wx * wx + wy * wy).sqrt();
        let along = dist * self.inv_h;
        let zc = self.o[2] + along * self.dz;
        let slack = along * self.sin_half;
        let z = zc.clamp(rad, top - rad).clamp(zc - slack, zc + slack);
        let rad = profile(rad, top, z);
        let s = wx * self.u[0] + wy * self.u[1];
        let l = (wx * self.u[1] - wy * self.u[0]).abs();
        let inside = l * self.cos_w <= s * self.sin_w;
        let a = s * self.cos_w + l * self.sin_w;
        // Signed distance of the centre from the wedge's nearer edge (negative inside); behind
        // the sensor the closest approach is the origin itself.
        let edge = l * self.cos_w - s * self.sin_w;
        let edge = if a < 0.0 { dist } else { edge };
        let off = edge.abs();
        let miss = edge - rad;
        let chord = (rad * rad - off * off).max(0.0).sqrt();
        let t_edge = (a - chord).max(0.0);
        let t_h = if inside {
            (dist - rad).max(0.0)
        } else {
            t_edge
        };
        let seen = rad > 0.0;
        (
            if seen {
                t_h * self.inv_h
            } else {
                f32::INFINITY
            },
            if seen { miss } else { f32::INFINITY },
        )
    }

    /// The exact cone's `(range, signed margin)` for every particle of a chunk (positions `x`, `y`,
    /// radii `rad`, body height `top`), into `t` and `miss` (`ts` is scratch): each ray of
    /// `rays` (this beam's) cast against the body's capsule (the rounded head and feet matter:
    /// a ray over the shoulder that a full cylinder would stop is a no-return, which would
    /// otherwise read as evidence of a thinner person; on the env, a 0.25 m person was read as
    /// 0.23 m without this and its 95% region held the truth 73% of the time). A ray passing
    /// above the head or below the floor carries no information. The margin is, over the
    /// rays, the smallest floor-plane distance from a ray to the body's surface (the capsule's
    /// radius at the height where the ray enters its full-radius cylinder), negative by how
    /// deep the deepest ray passes inside it. When some ray hits, the range is the nearest
    /// hit; otherwise it is where the nearest ray passes the body, as in the wedge.
    #[allow(clippy::too_many_arguments)]
    pub fn exact(
        &self,
        rays: &[ConeRay],
        x: &[f32],
        y: &[f32],
        rad: &[f32],
        top: f32,
        t: &mut [f32],
        miss: &mut [f32],
        ts: &mut [f32],
    ) {
        let n = x.len();
        let (y, rad) = (&y[..n], &rad[..n]);
        let (t, miss, ts) = (&mut t[..n], &mut miss[..n], &mut ts[..n]);
        t.fill(f32::INFINITY);
        miss.fill(f32::INFINITY);
        ts.fill(f32::INFINITY);
        for ray in rays {
            if ray.rounded {
                self.cast::<true>(ray, x, y, rad, top, t, miss, ts);
            } else {
                self.cast::<false>(ray, x, y, rad, top, t, miss, ts);
            }
        }
        for i in 0..n {
            let any = t[i] < f32::INFINITY;
            t[i] = if any { t[i] } else { ts[i] };
        }
    }

    /// One ray against every particle of a chunk, folded into the running nearest hit `t`,
    /// smallest margin `miss` and its closest approach `ts`. `ROUNDED`: the ray passes heights
    /// where the capsule's ends matter, so the radius is taken where the ray enters the body.
    #[allow(clippy::too_many_arguments)]
    #[inline(always)]
    fn cast<const ROUNDED: bool>(
        &self,
        ray: &ConeRay,
        x: &[f32],
        y: &[f32],
        rad: &[f32],
        top: f32,
        t: &mut [f32],
        miss: &mut [f32],
        ts: &mut [f32],
    ) {
        let o = self.o;
        let n = x.len();
        let (y, rad) = (&y[..n], &rad[..n]);
        let (t, miss, ts) = (&mut t[..n], &mut miss[..n], &mut ts[..n]);
        for i in 0..n {
            let (wx, wy) = (x[i] - o[0], y[i] - o[1]);
            let proj = ray.d[0] * wx + ray.d[1] * wy;
            // Closest approach along the 3-D ray (s) and squared floor-plane distance.
            let s = proj * ray.inv_a;
            let w2 = wx * wx + wy * wy;
            let perp2 = (w2 - proj * s).max(0.0);
            let r0 = rad[i];
            let ahead = s > 0.0;
            // The floor distance the margin starts from: to the ray, or behind the sensor to
            // the origin.
            let reach = if ahead { perp2.sqrt() } else { w2.sqrt() };
            let (r, tk, clear) = if ROUNDED {
                // Where the ray enters the full-radius cylinder (or, if it passes outside,
                // its closest approach). Entered along the straight part, that is the hit;
                // above or below it the ray can only meet the body through the end sphere
                // there (the column over the straight part is the sphere's or empty), which
                // is solved exactly. The margin takes the capsule's radius at that height,
                // and a ray that misses the end sphere is at least its clearance from it
                // away: a ray over the shoulder is not evidence against the body.
                let enter = s - ((r0 * r0 - perp2).max(0.0) * ray.inv_a).sqrt();
                let z = o[2] + enter * ray.dz;
                let on_side = perp2 <= r0 * r0 && z >= r0 && z <= top - r0;
                let (tk, clear) = if on_side {
                    (enter, f32::NEG_INFINITY)
                } else {
                    let zc = if z < r0 { r0 } else { top - r0 };
                    let (ox, oy, oz) = (-wx, -wy, o[2] - zc);
                    let b = ox * ray.d[0] + oy * ray.d[1] + oz * ray.dz;
                    let dd = ray.d[0] * ray.d[0] + ray.d[1] * ray.d[1] + ray.dz * ray.dz;
                    let oo = ox * ox + oy * oy + oz * oz;
                    let h = b * b - dd * (oo - r0 * r0);
                    if h >= 0.0 {
                        ((-b - h.sqrt()) / dd, f32::NEG_INFINITY)
                    } else {
                        (f32::INFINITY, (oo - b * b / dd).max(0.0).sqrt() - r0)
                    }
                };
                let hit = ahead && tk >= 0.0 && r0 > 0.0;
                let tk = if hit { tk } else { f32::INFINITY };
                (profile(r0, top, z), tk, clear)
            } else {
                let r2 = r0 * r0;
                let th = s - ((r2 - perp2).max(0.0) * ray.inv_a).sqrt();
                let hit = ahead && r0 > 0.0 && perp2 <= r2 && th >= 0.0;
                (r0, if hit { th } else { f32::INFINITY }, f32::NEG_INFINITY)
            };
            let seen = r > 0.0;
            let gap = (reach - r).max(clear);
            let mk = if seen && ahead { gap } else { f32::INFINITY };
            t[i] = if tk < t[i] { tk } else { t[i] };
            let better = mk < miss[i];
            miss[i] = if better { mk } else { miss[i] };
            ts[i] = if better { s.max(0.0) } else { ts[i] };
        }
    }
}
