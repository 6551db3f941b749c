//! `insideout paper` (placeholder until its issue lands).

/// Arguments of `insideout paper`.
#[derive(clap::Args, Debug)]
pub struct Args {}

/// Runs the command.
pub fn run(_args: Args) -> anyhow::Result<()> {
    anyhow::bail!("`insideout paper` is not built yet")
}
