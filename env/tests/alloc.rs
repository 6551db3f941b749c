//! Heap use per step after reset, counted by a global allocator that tallies every allocation.
//!
//! The env's own work — targets, walk, both ray casters, readings, the observation copy — allocates
//! nothing per step, and a kinematic-mode step allocates nothing at all. Rapier's
//! `PhysicsPipeline::step` does, and that cannot be changed from here:
//! its multibody solver builds nalgebra `DVector`s (clones, `from_element`, matrix-vector
//! products) and its island solver a cursor `Vec`, about 15 allocations (~0.8 kB) per 2 ms
//! physics step on this scene. The tests pin both facts: sensing allocates exactly nothing,
//! and rapier's count stays at what was measured.
//!
//! This file is its own test binary, so the counting allocator sees only this env. Tests run in
//! parallel threads of the same process, so the counter is per thread.

use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;

use insideout_env::CasterKind;
use insideout_env::low_level;
use insideout_env::prelude::*;

struct Counting;

thread_local! {
    static ALLOCS: Cell<u64> = const { Cell::new(0) };
    static BYTES: Cell<u64> = const { Cell::new(0) };
}

fn count(bytes: usize) {
    // `try_with`: thread-local storage may already be gone while a thread shuts down.
    let _ = ALLOCS.try_with(|c| c.set(c.get() + 1));
    let _ = BYTES.try_with(|c| c.set(c.get() + bytes as u64));
}

// SAFETY: every call is forwarded unchanged to the system allocator; counting touches only
// const-initialised thread-locals, which never allocate.
unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        count(layout.size());
        // SAFETY: forwarded with the caller's layout.
        unsafe { System.alloc(layout) }
    }
    unsafe fn alloc_zeroed(&self, layout: Layout) -> *mut u8 {
        count(layout.size());
        // SAFETY: forwarded with the caller's layout.
        unsafe { System.alloc_zeroed(layout) }
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        count(new_size);
        // SAFETY: forwarded with the caller's pointer and layout.
        unsafe { System.realloc(ptr, layout, new_size) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        // SAFETY: forwarded with the caller's pointer and layout.
        unsafe { System.dealloc(ptr, layout) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

fn counters() -> (u64, u64) {
    (ALLOCS.with(Cell::get), BYTES.with(Cell::get))
}

/// Two twins of one seeded episode, warmed up by `warm` steps: the physics of both runs the
/// same (sensing draws from its own random stream), so what `step_into` allocates beyond
/// `advance_blind` is sensing's.
fn twins(cfg: &EnvConfig, warm: usize) -> (Env, Env, Step) {
    let mut out = Step::default();
    let mut a = Env::new(cfg.clone()).unwrap();
    let mut b = Env::new(cfg.clone()).unwrap();
    a.reset_in_place(Some(4));
    b.reset_in_place(Some(4));
    for _ in 0..warm {
        a.step_into(&Action::Auto, &mut out).unwrap();
        low_level::advance_blind(&mut b, &Action::Auto).unwrap();
    }
    (a, b, out)
}

/// Allocations and bytes of `f`.
fn counted(f: impl FnOnce()) -> (u64, u64) {
    let (a0, b0) = counters();
    f();
    let (a1, b1) = counters();
    (a1 - a0, b1 - b0)
}

#[test]
fn the_counter_sees_allocations() {
    let (n, bytes) = counted(|| {
        let v: Vec<u64> = std::hint::black_box(vec![1, 2, 3]);
        assert_eq!(v.len(), 3);
    });
    assert_eq!((n, bytes), (1, 24));
}

#[test]
fn sensing_allocates_nothing_and_rapier_allocates_what_was_measured() {
    const STEPS: usize = 300;
    for caster in [CasterKind::Analytic, CasterKind::Rapier] {
        let mut cfg = EnvConfig::default();
        cfg.sensors.caster = caster;
        let substeps = cfg.physics.substeps() as u64;
        let (mut a, mut b, mut out) = twins(&cfg, 20);
        let with_sensing = counted(|| {
            for _ in 0..STEPS {
                a.step_into(&Action::Auto, &mut out).unwrap();
            }
        });
        let physics_only = counted(|| {
            for _ in 0..STEPS {
                low_level::advance_blind(&mut b, &Action::Auto).unwrap();
            }
        });
        assert_eq!(
            with_sensing, physics_only,
            "{caster:?}: sensing allocated (step_into vs physics alone, (count, bytes) over {STEPS} steps)"
        );
        let physics_steps = STEPS as u64 * substeps;
        let (n, bytes) = physics_only;
        eprintln!(
            "{caster:?}: rapier allocates {:.1} times, {:.0} B per physics step",
            n as f64 / physics_steps as f64,
            bytes as f64 / physics_steps as f64
        );
        // Measured 3.0 blocks and 274 B a step (2026-12-20, after the vendored rapier kept its
        // solver velocity vectors, factorizes the plain mass matrix only when asked and skips
        // the solver's workers when nothing is to be solved; 8.4 and 659 B before that, 15.2
        // and 824 B before its energy guard kept its buffers).
        assert!(
            n <= 4 * physics_steps && bytes <= 340 * physics_steps,
            "rapier's step allocates more than measured: {n} allocations, {bytes} B in {physics_steps} steps"
        );
        // A scan on its own allocates nothing.
        let mut returns = Vec::new();
        low_level::scan(&mut a, caster, &mut returns);
        let scan = counted(|| {
            for _ in 0..100 {
                low_level::scan(&mut a, caster, &mut returns);
            }
        });
        assert_eq!(scan, (0, 0), "{caster:?}: a scan allocated");
    }
}

#[test]
fn a_kinematic_step_allocates_nothing() {
    // Kinematic arm: no multibody, and the links' colliders are placed directly; rapier's
    // collision-detection update (about 16 allocations, 15 kB a call) runs only for rapier's
    // own queries, which the default caster never makes.
    const STEPS: usize = 300;
    let mut cfg = EnvConfig::default();
    cfg.robot.mode = insideout_env::ArmMode::Kinematic;
    let mut env = Env::new(cfg).unwrap();
    env.reset_in_place(Some(4));
    let mut out = Step::default();
    for _ in 0..20 {
        env.step_into(&Action::Auto, &mut out).unwrap();
    }
    let counts = counted(|| {
        for _ in 0..STEPS {
            env.step_into(&Action::Auto, &mut out).unwrap();
        }
    });
    assert_eq!(
        counts,
        (0, 0),
        "a kinematic env.step() allocated ((count, bytes) over {STEPS} steps)"
    );
    // A reset episode allocates nothing either once warm (the walk and the readings reuse
    // their buffers).
    env.reset_in_place(Some(5));
    env.step_into(&Action::Auto, &mut out).unwrap();
    let again = counted(|| {
        for _ in 0..STEPS {
            env.step_into(&Action::Auto, &mut out).unwrap();
        }
    });
    assert_eq!(again, (0, 0), "after a reset");
}
