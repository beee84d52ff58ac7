//! `v2xgw evaluate --truth TRUTH FUSED [--json] [--exclude-station ID]...`: the published road
//! users of a replay (its
//! NDJSON output) against the scenario's ground truth, per actor (see `v2xgw::evaluate`).

use std::path::{Path, PathBuf};

use anyhow::Context;
use v2xgw::evaluate::{evaluate, read_ndjson, PublishedObject};
use v2xgw_sim::truth::TruthStep;

/// Arguments of `v2xgw evaluate`.
#[derive(Debug, clap::Args)]
pub struct Args {
    #[command(flatten)]
    inputs: Inputs,
    /// Print JSON instead of the table.
    #[arg(long)]
    json: bool,
}

/// A replay's published road users and the ground truth they are judged against (`evaluate`
/// and `render`).
#[derive(Debug, clap::Args)]
pub(super) struct Inputs {
    /// The ground truth (NDJSON, docs/truth-format.md), as `v2xgw simulate` writes it.
    #[arg(long)]
    truth: PathBuf,
    /// The published road users (`v2xgw replay` NDJSON output, with `--per-source-sets` for
    /// each source's own sets; `-` for standard input).
    fused: PathBuf,
    /// Leave out the fused objects with a source sent by this station, and its own
    /// estimates (a sender known to be faulty); repeatable.
    #[arg(long = "exclude-station", value_name = "STATION_ID")]
    pub(super) excluded: Vec<u32>,
}

impl Inputs {
    /// Reads the truth and the published objects.
    pub(super) fn read(&self) -> anyhow::Result<(Vec<TruthStep>, Vec<PublishedObject>)> {
        Ok((read_truth(&self.truth)?, read_published(&self.fused)?))
    }
}

/// Prints the evaluation; succeeds when every published object was read.
pub fn run(args: &Args) -> anyhow::Result<bool> {
    let (truth, published) = args.inputs.read()?;
    let evaluation = evaluate(&truth, &published, &args.inputs.excluded);
    if args.json {
        println!("{}", serde_json::to_string(&evaluation)?);
    } else {
        print!("{}", evaluation.table());
    }
    Ok(true)
}

/// Reads a ground truth file.
fn read_truth(path: &Path) -> anyhow::Result<Vec<TruthStep>> {
    let name = path.display().to_string();
    let file = std::fs::File::open(path).with_context(|| format!("opening {name}"))?;
    v2xgw_sim::truth::read_ndjson(std::io::BufReader::new(file))
        .with_context(|| format!("reading {name}"))
}

/// Reads published objects from an NDJSON file, or standard input for `-`.
fn read_published(path: &Path) -> anyhow::Result<Vec<PublishedObject>> {
    let name = path.display().to_string();
    if name == "-" {
        return read_ndjson(std::io::stdin().lock(), &name);
    }
    let file = std::fs::File::open(path).with_context(|| format!("opening {name}"))?;
    read_ndjson(std::io::BufReader::new(file), &name)
}
