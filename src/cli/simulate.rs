//! `v2xgw simulate SCENARIO --pcap OUT --truth OUT [--seed N] [--config FILE]`: runs a scenario
//! with the `v2xgw-sim` crate; `--config` takes its `[station_types]` from a daemon
//! configuration, which only this binary can read.

use std::path::PathBuf;

use anyhow::Context;
use serde_json::json;
use v2xgw_sim::{Options, Scenario};

/// Arguments of `v2xgw simulate`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// The scenario file (TOML, see config/scenarios/README.md).
    scenario: PathBuf,
    /// Where to write the capture (pcap, Ethernet/IPv4/UDP to port 7943, C2P records).
    #[arg(long)]
    pcap: PathBuf,
    /// Where to write the ground truth (NDJSON, one line per step, see docs/truth-format.md).
    #[arg(long)]
    truth: PathBuf,
    /// Seed of the noise (default: the scenario's `seed`).
    #[arg(long)]
    seed: Option<u64>,
    /// Take `[station_types]` from this daemon configuration instead of the scenario's.
    #[arg(long)]
    config: Option<PathBuf>,
}

/// Runs the scenario and writes both outputs; prints a one-line JSON summary.
pub fn run(args: &Args) -> anyhow::Result<bool> {
    let mut scenario = Scenario::read(&args.scenario)?;
    if let Some(path) = &args.config {
        let name = path.display().to_string();
        let text = std::fs::read_to_string(path).with_context(|| format!("reading {name}"))?;
        let config = v2xgw::config::load(&name, &text).map_err(|errors| {
            let lines: Vec<String> = errors.iter().map(ToString::to_string).collect();
            anyhow::anyhow!("{}", lines.join("\n"))
        })?;
        scenario
            .set_station_types(config.station_types)
            .with_context(|| format!("the station types of {name}"))?;
    }
    let summary = v2xgw_sim::run(
        &scenario,
        &Options {
            pcap: args.pcap.clone(),
            truth: args.truth.clone(),
            seed: args.seed,
        },
    )?;
    println!(
        "{}",
        json!({
            "scenario": summary.scenario,
            "seed": summary.seed,
            "steps": summary.steps,
            "frames": summary.frames,
        })
    );
    Ok(true)
}
