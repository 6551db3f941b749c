//! [`Dataset::generate`]: simulating a dataset with the vectorised env.

use insideout_env::{Action, EnvConfig, VecEnv};

use super::Dataset;
use crate::error::DataError;

/// Most frames one generated dataset may hold (about 40 GB of arrays at 48 sensors): a
/// config asking for more is an error before anything is allocated.
pub const MAX_FRAMES: usize = 50_000_000;

impl Dataset {
    /// Simulates `episodes` episodes of `cfg` with [`Action::Auto`] on `threads` worker threads
    /// (0 = one per core). Episode `e` is reset with `seed + e`, so the result does not depend
    /// on `threads`. `progress(frames_done, frames_total)` is called after every step.
    pub fn generate(
        cfg: &EnvConfig,
        episodes: usize,
        seed: u64,
        threads: usize,
        mut progress: impl FnMut(usize, usize),
    ) -> Result<Dataset, DataError> {
        cfg.validate()?;
        let per_episode = cfg.episode.max_steps as usize + 1;
        if episodes == 0 || episodes.saturating_mul(per_episode) > MAX_FRAMES {
            return Err(DataError::config(
                "episodes",
                episodes,
                format!(
                    "must be at least 1 and at most {MAX_FRAMES} frames in all ({per_episode} per episode)"
                ),
            ));
        }
        let total = episodes * per_episode;
        // The batch width only changes speed: each sub-env is reset with its own episode's seed.
        let width = episodes.min(8);
        let mut vec = VecEnv::new(cfg.clone(), width, threads)?;
        let mut out = Dataset::empty(cfg, seed);
        out.reserve(total);
        let mut done_frames = 0;
        let mut first = 0;
        while first < episodes {
            let n = width.min(episodes - first);
            if n < vec.len() {
                // The last batch steps only the envs it needs.
                vec = VecEnv::new(cfg.clone(), n, threads)?;
            }
            let mut chunks: Vec<Dataset> = (0..n).map(|_| Dataset::empty(cfg, seed)).collect();
            for c in &mut chunks {
                c.reserve(per_episode);
            }
            let mut alive = vec![true; n];
            let steps = vec.reset(Some(seed.wrapping_add(first as u64)));
            let episode_seeds: Vec<u64> = steps[..n].iter().map(|s| s.info.episode_seed).collect();
            for (i, c) in chunks.iter_mut().enumerate() {
                c.push(&steps[i].observation, &steps[i].info, (first + i) as u32);
            }
            done_frames += n;
            let actions = vec![Action::Auto; n];
            while alive.iter().any(|&a| a) {
                let steps = vec.step(&actions)?;
                for (i, c) in chunks.iter_mut().enumerate() {
                    if alive[i] {
                        c.push(&steps[i].observation, &steps[i].info, (first + i) as u32);
                        done_frames += 1;
                        alive[i] = !(steps[i].terminated || steps[i].truncated);
                    }
                }
                progress(done_frames.min(total), total);
            }
            for (i, c) in chunks.into_iter().enumerate() {
                out.meta
                    .reset_seeds
                    .push(seed.wrapping_add((first + i) as u64));
                out.meta.episode_seeds.push(episode_seeds[i]);
                out.append(c);
            }
            first += n;
        }
        out.meta.episodes = episodes as u32;
        progress(total, total);
        Ok(out)
    }
}
