//! `insideout bench` (placeholder until its issue lands).

/// Arguments of `insideout bench`.
#[derive(clap::Args, Debug)]
pub struct Args {}

/// Runs the command.
pub fn run(_args: Args) -> anyhow::Result<()> {
    anyhow::bail!("`insideout bench` is not built yet")
}
