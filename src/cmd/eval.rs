//! `insideout eval` (placeholder until its issue lands).

/// Arguments of `insideout eval`.
#[derive(clap::Args, Debug)]
pub struct Args {}

/// Runs the command.
pub fn run(_args: Args) -> anyhow::Result<()> {
    anyhow::bail!("`insideout eval` is not built yet")
}
