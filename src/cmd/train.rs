//! `insideout train` (placeholder until its issue lands).

/// Arguments of `insideout train`.
#[derive(clap::Args, Debug)]
pub struct Args {}

/// Runs the command.
pub fn run(_args: Args) -> anyhow::Result<()> {
    anyhow::bail!("`insideout train` is not built yet")
}
