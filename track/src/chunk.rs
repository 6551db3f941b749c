//! Fixed-size chunks: the unit of parallel work. Every chunk draws from its own generator,
//! seeded from the step's seed and the chunk's index, so a run gives the same numbers on one
//! thread or sixteen.

use rand::SeedableRng;
use rand::rngs::SmallRng;

/// Particles per chunk. Big enough to amortise a rayon task and small enough that one chunk's
/// four state arrays (64 KiB) stay in L2.
pub const CHUNK: usize = 4096;

fn splitmix64(mut z: u64) -> u64 {
    z = z.wrapping_add(0x9E37_79B9_7F4A_7C15);
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

/// The generator of chunk `index` for a step whose seed is `seed`.
pub fn chunk_rng(seed: u64, index: usize) -> SmallRng {
    SmallRng::seed_from_u64(splitmix64(seed ^ splitmix64(index as u64)))
}

/// Seeds for successive stages of one step, derived from one draw of the caller's generator.
pub fn stage_seed(seed: u64, stage: u64) -> u64 {
    splitmix64(seed.wrapping_add(stage.wrapping_mul(0xD1B5_4A32_D192_ED03)))
}

/// Runs `f(chunk_index, item)` over the items, in parallel when there is more than one: a
/// single chunk runs on the calling thread, because handing one job to rayon's pool costs
/// microseconds, as much as a whole 1,000-particle update.
pub fn map_chunks<T, R, F>(items: Vec<T>, f: F) -> Vec<R>
where
    T: Send,
    R: Send,
    F: Fn(usize, T) -> R + Sync + Send,
{
    use rayon::prelude::*;
    if items.len() <= 1 {
        items
            .into_iter()
            .enumerate()
            .map(|(i, t)| f(i, t))
            .collect()
    } else {
        items
            .into_par_iter()
            .enumerate()
            .map(|(i, t)| f(i, t))
            .collect()
    }
}
