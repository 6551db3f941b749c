//! `insideout generate` (placeholder until its issue lands).

/// Arguments of `insideout generate`.
#[derive(clap::Args, Debug)]
pub struct Args {}

/// Runs the command.
pub fn run(_args: Args) -> anyhow::Result<()> {
    anyhow::bail!("`insideout generate` is not built yet")
}
