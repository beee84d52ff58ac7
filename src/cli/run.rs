//! `v2xgw run --config FILE`: the daemon (see the `daemon` module).

use std::path::PathBuf;

/// Arguments of `v2xgw run`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// The configuration file (re-read on SIGHUP).
    #[arg(long)]
    config: PathBuf,
}

/// Runs until SIGINT or SIGTERM, then returns `Ok(true)` (exit code 0).
pub fn run(args: &Args) -> anyhow::Result<bool> {
    let config = super::load_config(&args.config)?;
    super::init_logging(&config.log);
    v2xgw::daemon::run(&args.config, config)?;
    Ok(true)
}
