//! `v2xgw render --truth TRUTH FUSED --out DIR [--scenario FILE] [--at S]... [--every S]
//! [--window W,E,S,N] [--exclude-station ID]...`: SVG scene maps and per-actor plots of a
//! replay (see `v2xgw::render`).

use std::path::PathBuf;

use anyhow::Context;
use v2xgw::render::{render, Options, Window};

use super::evaluate::Inputs;

/// Arguments of `v2xgw render`.
#[derive(Debug, clap::Args)]
pub struct Args {
    #[command(flatten)]
    inputs: Inputs,
    /// Directory to write the SVG files to (made if missing).
    #[arg(long)]
    out: PathBuf,
    /// The scenario file: adds station names, road-side units and sensor ranges.
    #[arg(long)]
    scenario: Option<PathBuf>,
    /// A scene map at this time after the first step, s (the nearest step); repeatable.
    #[arg(long = "at", value_name = "SECONDS")]
    at_s: Vec<f64>,
    /// A scene map every this many seconds (default: 1 s when no --at is given).
    #[arg(long = "every", value_name = "SECONDS")]
    every_s: Option<f64>,
    /// The map's extent, m in the truth's ENU frame (default: every road user over the run).
    #[arg(long, value_name = "WEST,EAST,SOUTH,NORTH")]
    window: Option<Window>,
}

/// Writes the pictures and prints each file's path.
pub fn run(args: &Args) -> anyhow::Result<bool> {
    let (truth, published) = args.inputs.read()?;
    let scenario = args
        .scenario
        .as_deref()
        .map(v2xgw_sim::scenario::Scenario::read)
        .transpose()?;
    let every_s = match (args.every_s, args.at_s.is_empty()) {
        (None, true) => Some(1.0),
        (every, _) => every,
    };
    let options = Options {
        at_s: args.at_s.clone(),
        every_s,
        window: args.window,
        excluded: args.inputs.excluded.clone(),
    };
    let pictures = render(&truth, &published, scenario.as_ref(), &options)?;
    std::fs::create_dir_all(&args.out).with_context(|| format!("making {}", args.out.display()))?;
    for picture in pictures {
        let path = args.out.join(&picture.file_name);
        std::fs::write(&path, picture.svg)
            .with_context(|| format!("writing {}", path.display()))?;
        println!("{}", path.display());
    }
    Ok(true)
}
