//! `trasse simulate`: write a simulated drive (or an error scenario) along a track.

use std::path::PathBuf;

/// Arguments of `trasse simulate`.
#[derive(clap::Args)]
pub struct Args {
    /// Track definition (TOML, see examples/tracks/)
    #[arg(long)]
    pub track: PathBuf,
    /// Output directory (created)
    #[arg(long)]
    pub out: PathBuf,
    /// Random seed; the same seed gives the same files
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Drive duration in minutes (the track is driven up to this long)
    #[arg(long)]
    pub minutes: Option<f64>,
    /// A thesis chapter-5 error scenario written as trajectory CSV instead of a drive
    #[arg(long)]
    pub scenario: Option<String>,
}

pub fn run(_args: &Args) -> anyhow::Result<()> {
    anyhow::bail!("simulate is not implemented yet")
}
