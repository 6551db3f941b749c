//! The analytic ray caster against rapier's query pipeline: the same labels and distances
//! (within 1e-4 m) over thousands of frames of random arm motion (dynamic and kinematic),
//! random teleported poses, sensor origins inside the person, and random free rays from inside
//! and outside every shape.

use insideout_env::low_level::{self, Return, World};
use insideout_env::prelude::*;
use insideout_env::{ArmMode, CasterKind, NUM_JOINTS, RingConfig};
use rand::{RngExt, SeedableRng, rngs::StdRng};
use rapier3d::prelude::{QueryFilter, Ray, Vector};

/// Agreement required with rapier. Exception: parry casts rays on cylinders with GJK, which ends
/// up to about a centimetre off the exact surface (and reports hits on rays that pass the rim by
/// a millimetre), while the analytic caster is exact there. Where the two differ, the analytic
/// return must match a reference that casts the base cylinder exactly, in f64, and everything
/// else through rapier; and such cases must be rare.
const TOL: f32 = 1e-4;

/// Exact (f64) distance from `o` along unit `d` to the default base cylinder (axis z, on the floor).
fn base_cylinder_distance(o: Vector, d: Vector) -> f64 {
    let base = insideout_env::RobotConfig::default();
    let (r, h) = (base.base_radius as f64, base.base_height as f64);
    let (ox, oy, oz) = (o.x as f64, o.y as f64, o.z as f64);
    let (dx, dy, dz) = (d.x as f64, d.y as f64, d.z as f64);
    if ox * ox + oy * oy <= r * r && (0.0..=h).contains(&oz) {
        return 0.0;
    }
    let mut best = f64::INFINITY;
    let a = dx * dx + dy * dy;
    if a > 0.0 {
        let b = ox * dx + oy * dy;
        let c = ox * ox + oy * oy - r * r;
        let disc = b * b - a * c;
        if disc >= 0.0 {
            let t = (-b - disc.sqrt()) / a;
            let z = oz + t * dz;
            if t >= 0.0 && (0.0..=h).contains(&z) {
                best = t;
            }
        }
    }
    if dz != 0.0 {
        for cap in [0.0, h] {
            let t = (cap - oz) / dz;
            let (x, y) = (ox + t * dx, oy + t * dy);
            if t >= 0.0 && x * x + y * y <= r * r {
                best = best.min(t);
            }
        }
    }
    best
}

/// Tallies of the comparison: returns agreeing to 1e-4 m, rays grazing the base cylinder
/// where rapier's GJK is off but the analytic return is exact, agreeing returns credited
/// to different rays of the cone (two rays within 1e-4 m of each other, which the two casters
/// may order differently; none in any test here, each tallied on its own), and a hit within
/// 1e-4 m of the range that one caster rounds inside it and the other outside.
#[derive(Default, Debug)]
struct Tally {
    exact: usize,
    gjk_off: usize,
    other_ray: usize,
    range_edge: usize,
}

/// The sensors' range in every test here (the default config's, m).
const RANGE: f32 = 2.0;

/// The reference with the base cylinder cast exactly: rapier's query pipeline for every other
/// collider, [`base_cylinder_distance`] for the base. Nearest over `dirs`.
fn exact_reference(
    world: &World,
    origin: Vector,
    dirs: &[Vector],
    exclude_link: usize,
    max: f32,
) -> Option<Return> {
    // A filter holds one excluded body and one excluded collider: the base's cylinder goes by collider.
    let base = world.physics.bodies[world.links[0]].colliders()[0];
    let mut filter = QueryFilter::default().exclude_collider(base);
    if let Some(link) = world.links.get(exclude_link) {
        filter = filter.exclude_rigid_body(*link);
    }
    let qp = world.physics.broad_phase.as_query_pipeline(
        world.physics.narrow_phase.query_dispatcher(),
        &world.physics.bodies,
        &world.physics.colliders,
        filter,
    );
    let mut best: Option<Return> = None;
    for d in dirs {
        if let Some((h, t)) = qp.cast_ray(&Ray::new(origin, *d), max, true) {
            let label = match world.physics.colliders[h].user_data {
                1 => Label::Robot,
                2 => Label::Human,
                _ => Label::Static,
            };
            if best.is_none_or(|b| t < b.distance) {
                best = Some(Return {
                    distance: t,
                    label,
                    ray: 0,
                });
            }
        }
        if exclude_link != 0 {
            let t = base_cylinder_distance(origin, *d) as f32;
            if t <= max && best.is_none_or(|b| t < b.distance) {
                best = Some(Return {
                    distance: t,
                    label: Label::Robot,
                    ray: 0,
                });
            }
        }
    }
    best
}

/// Asserts the analytic return `a` of the rays from `origin` along `dirs` equals rapier's `r`,
/// or, where they differ, the exact reference.
#[allow(clippy::too_many_arguments)]
fn agree(
    world: &World,
    a: Option<Return>,
    r: Option<Return>,
    origin: Vector,
    dirs: &[Vector],
    exclude_link: usize,
    tally: &mut Tally,
    what: &str,
) {
    let same = |x: Option<Return>, y: Option<Return>| match (x, y) {
        (None, None) => true,
        (Some(x), Some(y)) => x.label == y.label && (x.distance - y.distance).abs() <= TOL,
        _ => false,
    };
    if same(a, r) {
        tally.exact += 1;
        // The ray index says which direction of the cone returned (the reading's hit point).
        if let (Some(x), Some(y)) = (a, r)
            && x.ray != y.ray
        {
            tally.other_ray += 1;
        }
        return;
    }
    // One return at the range's edge, the other none.
    let at_edge = |x: Option<Return>| x.is_none_or(|x| x.distance >= RANGE - TOL);
    if at_edge(a) && at_edge(r) && a.is_none() != r.is_none() {
        tally.range_edge += 1;
        return;
    }
    let exact = exact_reference(world, origin, dirs, exclude_link, RANGE);
    assert!(
        same(a, exact),
        "{what}: analytic {a:?} vs rapier {r:?} (exact {exact:?})"
    );
    tally.gjk_off += 1;
}

/// Compares both casters on every sensor of the env's current frame.
fn compare_frame(
    env: &mut Env,
    a: &mut Vec<Option<Return>>,
    r: &mut Vec<Option<Return>>,
    tally: &mut Tally,
    what: &str,
) {
    low_level::scan(env, CasterKind::Analytic, a);
    low_level::scan(env, CasterKind::Rapier, r);
    let poses = low_level::world(env).link_poses();
    for (i, (x, y)) in a.iter().zip(r.iter()).enumerate() {
        let s = &low_level::sensors(env)[i];
        let pose = &poses[s.link];
        let dirs: Vec<Vector> = s.rays.iter().map(|d| pose.rotation * *d).collect();
        let origin = pose.transform_point(s.origin);
        let what = format!("{what}, sensor {i}");
        agree(
            low_level::world(env),
            *x,
            *y,
            origin,
            &dirs,
            s.link,
            tally,
            &what,
        );
    }
}

/// Most returns agree with rapier; the GJK exceptions are rare.
fn assert_mostly_exact(t: &Tally) {
    eprintln!("{t:?}");
    assert!(
        t.gjk_off * 200 < t.exact,
        "too many base-cylinder disagreements: {t:?}"
    );
    assert!(
        t.other_ray * 10_000 <= t.exact,
        "too many returns credited to another ray: {t:?}"
    );
    assert!(
        t.range_edge * 10_000 <= t.exact,
        "too many hits rounded across the range: {t:?}"
    );
}

#[test]
fn casters_agree_over_random_episodes_single_rays_and_cones() {
    let (mut a, mut r) = (Vec::new(), Vec::new());
    let mut tally = Tally::default();
    let mut labels = [0usize; 4];
    let mut frames = 0;
    // The kinematic arm places its colliders itself and refits rapier's broad phase only for
    // rapier's queries: both casters must still see the same scene.
    for (rays, seed, mode) in [
        (1, 11u64, ArmMode::Dynamic),
        (9, 12, ArmMode::Dynamic),
        (1, 13, ArmMode::Dynamic),
        (9, 14, ArmMode::Kinematic),
    ] {
        let mut cfg = EnvConfig::default();
        cfg.sensors.rays_per_sensor = rays;
        cfg.robot.mode = mode;
        let mut env = Env::new(cfg).unwrap();
        env.reset(Some(seed));
        for _ in 0..800 {
            env.step(&Action::Auto).unwrap();
            let what = format!("rays {rays} seed {seed} {mode:?}");
            compare_frame(&mut env, &mut a, &mut r, &mut tally, &what);
            for x in a.iter().flatten() {
                labels[x.label as usize] += 1;
            }
            frames += 1;
        }
    }
    assert_eq!(frames, 3200);
    assert_mostly_exact(&tally);
    // The frames exercise every kind of return.
    let [_, human, robot, stat] = labels;
    assert!(human > 1000 && robot > 100 && stat > 1000, "{labels:?}");
}

#[test]
fn casters_agree_for_every_ray_count_per_sensor() {
    // The analytic caster casts a cone in chunks of up to four packets of four rays, each
    // chunk length its own code path: 1 to 20 rays (every tail from one packet to four,
    // and a second chunk), 33 and 64, for 40 kinematic frames each.
    let (mut a, mut r) = (Vec::new(), Vec::new());
    let mut tally = Tally::default();
    let mut hits = 0;
    for rays in (1..=20).chain([33, 64]) {
        let mut cfg = EnvConfig::default();
        cfg.sensors.rays_per_sensor = rays;
        cfg.robot.mode = ArmMode::Kinematic;
        let mut env = Env::new(cfg).unwrap();
        env.reset(Some(40 + rays as u64));
        for k in 0..40 {
            env.step(&Action::Auto).unwrap();
            compare_frame(
                &mut env,
                &mut a,
                &mut r,
                &mut tally,
                &format!("{rays} rays, frame {k}"),
            );
            hits += a.iter().flatten().count();
        }
    }
    assert!(hits > 5_000, "{hits} returns");
    assert_mostly_exact(&tally);
}

#[test]
fn sensors_on_their_links_surface_see_past_their_own_link_on_every_link() {
    // With no standoff a sensor's origin lies on its own link's capsule, inside it by a
    // rounding half the time: only the own-link exclusion keeps it from reading 0 m Robot.
    // A ring on each of the six links, so every link's exclusion mask is used.
    let mut cfg = EnvConfig::default();
    cfg.sensors.rays_per_sensor = 9;
    cfg.sensors.standoff = 0.0;
    cfg.sensors.rings = (1..=NUM_JOINTS)
        .map(|link| RingConfig {
            link,
            position: 0.5,
            kind: None,
        })
        .collect();
    cfg.robot.mode = ArmMode::Kinematic;
    let mut env = Env::new(cfg).unwrap();
    env.reset(Some(21));
    let (mut a, mut r) = (Vec::new(), Vec::new());
    let mut tally = Tally::default();
    for k in 0..300 {
        env.step(&Action::Auto).unwrap();
        compare_frame(&mut env, &mut a, &mut r, &mut tally, &format!("frame {k}"));
        let own = a
            .iter()
            .flatten()
            .filter(|x| x.distance < 1e-3 && x.label == Label::Robot)
            .count();
        assert_eq!(own, 0, "frame {k}: a sensor read its own link");
    }
    assert_mostly_exact(&tally);
}

#[test]
fn casters_agree_on_teleported_poses_and_origins_inside_the_person() {
    // Cones, and single rays (cast four sensors to a packet, each lane its own origin).
    for rays in [9, 1] {
        teleported_poses_agree(rays);
    }
}

fn teleported_poses_agree(rays: usize) {
    let mut cfg = EnvConfig::default();
    cfg.sensors.rays_per_sensor = rays;
    let robot = cfg.robot.clone();
    let (body, room) = (cfg.human.body, cfg.room);
    let mut env = Env::new(cfg).unwrap();
    env.reset(Some(3));
    let mut rng = StdRng::seed_from_u64(99);
    let (mut a, mut r) = (Vec::new(), Vec::new());
    let mut tally = Tally::default();
    let mut inside = 0;
    for k in 0..1500 {
        let q: [f32; NUM_JOINTS] =
            std::array::from_fn(|j| rng.random_range(robot.joint_low[j]..=robot.joint_high[j]));
        let obs = env.set_state(q, 1.5, 1.5).unwrap().clone();
        // Put the person on top of a random sensor when that is a legal spot, else anywhere.
        let s = &obs.readings[rng.random_range(0..obs.readings.len())];
        let (mut x, mut y) = (s.origin[0], s.origin[1]);
        let on_sensor = room.contains([x, y]) && s.origin[2] < body.height - body.radius;
        if !on_sensor {
            x = rng.random_range(-room.half..=room.half);
            y = rng.random_range(-room.half..=room.half);
            if !room.contains([x, y]) {
                continue;
            }
        }
        env.set_state(q, x, y).unwrap();
        compare_frame(
            &mut env,
            &mut a,
            &mut r,
            &mut tally,
            &format!("{rays} rays, pose {k}"),
        );
        if on_sensor {
            let zeros = a
                .iter()
                .flatten()
                .filter(|x| x.distance == 0.0 && x.label == Label::Human)
                .count();
            assert!(
                zeros >= 1,
                "{rays} rays, pose {k}: a sensor inside the person must read 0 m Human"
            );
            inside += zeros;
        }
    }
    assert!(
        inside >= 50,
        "{rays} rays: only {inside} sensors inside the person"
    );
    assert_mostly_exact(&tally);
}

#[test]
fn casters_agree_on_free_rays_from_inside_and_outside_every_shape() {
    let mut rng = StdRng::seed_from_u64(7);
    let mut zero = [0usize; 4];
    let mut tally = Tally::default();
    let mut hits = 0;
    // Kinematic frames too: rapier's reference must be cast on its refitted broad phase
    // (`queried_world`), as the analytic caster casts on the placed colliders.
    for (mode, frames) in [(ArmMode::Dynamic, 300), (ArmMode::Kinematic, 100)] {
        let mut cfg = EnvConfig::default();
        cfg.robot.mode = mode;
        let max = cfg.sensors.max_range;
        let mut env = Env::new(cfg).unwrap();
        env.reset(Some(5));
        for frame in 0..frames {
            env.step(&Action::Auto).unwrap();
            let poses = low_level::world(&env).link_poses();
            for k in 0..200 {
                // Half the origins near a random link (often inside it), half anywhere in the cell.
                let origin = if k % 2 == 0 {
                    let p = poses[rng.random_range(0..=NUM_JOINTS)].translation;
                    p + Vector::new(
                        rng.random_range(-0.1..0.1),
                        rng.random_range(-0.1..0.1),
                        rng.random_range(-0.1..0.1),
                    )
                } else {
                    Vector::new(
                        rng.random_range(-2.5..2.5),
                        rng.random_range(-2.5..2.5),
                        rng.random_range(-0.05..2.0),
                    )
                };
                let dir = Vector::new(
                    rng.random_range(-1.0..1.0),
                    rng.random_range(-1.0..1.0),
                    rng.random_range(-1.0..1.0),
                );
                if dir.length() < 1e-3 {
                    continue;
                }
                let dir = dir.normalize();
                // Exclude a random link, or (7) nothing.
                let exclude = rng.random_range(0..=NUM_JOINTS + 1);
                let reference =
                    low_level::queried_world(&mut env).cast_ray(origin, dir, exclude, max);
                let (caster, world) = low_level::analytic_caster(&mut env);
                let got = caster.cast_ray(world, origin, dir, exclude, max);
                let what = format!("{mode:?} frame {frame} ray {k}");
                agree(
                    low_level::world(&env),
                    got,
                    reference,
                    origin,
                    &[dir],
                    exclude,
                    &mut tally,
                    &what,
                );
                if let Some(g) = got {
                    hits += 1;
                    if g.distance == 0.0 {
                        zero[g.label as usize] += 1;
                    }
                }
            }
        }
    }
    assert!(hits > 10_000, "{hits}");
    assert_mostly_exact(&tally);
    // Origins inside a link, inside the base and below the floor all read 0.
    assert!(zero[Label::Robot as usize] > 100, "{zero:?}");
    assert!(zero[Label::Static as usize] > 100, "{zero:?}");
}

#[test]
fn a_scene_with_more_shapes_than_the_caster_holds_falls_back_to_rapier() {
    // The default scene has nine colliders; the analytic caster holds sixteen. Add static
    // boxes in the person's place: seven more are still cast analytically, an eighth sends
    // every cast to rapier. Either way the returns are rapier's, for cones and single rays
    // (whose cast walks the shapes on its own path).
    let q0 = [0.0, -1.6, 1.2, -1.2, -1.57, 0.0];
    for (rays, extra, supported) in [(9, 7, true), (9, 8, false), (1, 7, true)] {
        let mut cfg = EnvConfig::default();
        cfg.sensors.rays_per_sensor = rays;
        let max = cfg.sensors.max_range;
        let env = Env::new(cfg.clone()).unwrap();
        let sensors = low_level::sensors(&env).to_vec();
        let mut world = World::new(
            &cfg.physics,
            &cfg.robot,
            env.robot_model(),
            &cfg.human.body,
            &q0,
            2.5,
            2.5,
        );
        for k in 0..extra {
            let boxed = rapier3d::prelude::ColliderBuilder::cuboid(0.15, 0.15, 0.6)
                .translation(Vector::new(0.5 * (k as f32 - 3.5), 0.9, 0.6))
                .build();
            world.physics.colliders.insert(boxed);
        }
        world.step();
        world.touch();
        let mut caster = low_level::AnalyticCaster::new();
        caster.gather(&world);
        assert_eq!(caster.supports_scene(), supported, "{extra} boxes");
        let mut boxes = 0;
        let poses = world.link_poses();
        for s in &sensors {
            let got = caster.cast(&world, s, &poses[s.link], max);
            let want = world.cast(s, &poses[s.link], max);
            assert_eq!(
                got.map(|r| (r.label, r.ray)),
                want.map(|r| (r.label, r.ray))
            );
            if let (Some(g), Some(w)) = (got, want) {
                assert!((g.distance - w.distance).abs() < TOL, "{g:?} {w:?}");
            }
            // A static return above the floor is a box (the room has no walls).
            boxes += got.is_some_and(|r| {
                let pose = &poses[s.link];
                let hit = pose.transform_point(s.origin)
                    + pose.rotation * s.rays[r.ray as usize] * r.distance;
                r.label == Label::Static && hit.z > 0.01
            }) as usize;
        }
        // Some sensor of every case sees a box.
        assert!(boxes > 0, "{rays} rays, {extra} boxes: no sensor saw a box");
        // Free rays from around the cell at the boxes' row, which walk the shapes on a path of
        // their own.
        let mut rng = StdRng::seed_from_u64(extra as u64);
        let mut on_boxes = 0;
        for _ in 0..500 {
            let origin = Vector::new(
                rng.random_range(-2.0..2.0),
                rng.random_range(-0.5..0.3),
                rng.random_range(0.1..1.5),
            );
            let to = Vector::new(rng.random_range(-1.6..1.6), 0.9, rng.random_range(0.0..1.2));
            let dir = (to - origin).normalize();
            let got = caster.cast_ray(&world, origin, dir, NUM_JOINTS + 1, max);
            let want = world.cast_ray(origin, dir, NUM_JOINTS + 1, max);
            assert_eq!(
                got.map(|r| r.label),
                want.map(|r| r.label),
                "from {origin:?}"
            );
            if let (Some(g), Some(w)) = (got, want) {
                assert!((g.distance - w.distance).abs() < TOL, "{g:?} {w:?}");
                on_boxes +=
                    (g.label == Label::Static && (origin + dir * g.distance).z > 0.01) as usize;
            }
        }
        assert!(
            on_boxes > 50,
            "{extra} boxes: {on_boxes} free rays ended on a box"
        );
    }
}
