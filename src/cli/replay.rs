//! `v2xgw replay CAPTURE --config FILE [--speed 1.0|max]`: the daemon's pipeline fed from
//! pcap/pcapng, with capture (or C2P) time stamps as the clock. The same capture and config
//! give byte-identical output.

use std::io::IsTerminal;
use std::path::PathBuf;
use std::time::{Duration, Instant};

use anyhow::Context;
use indicatif::{ProgressBar, ProgressStyle};
use serde_json::json;
use v2xgw_codec::link::capture::{read_capture, CapturedFrame};

use v2xgw::outputs::compact::compact_json;
use v2xgw::outputs::ndjson::NdjsonSink;
use v2xgw::outputs::object_json;
use v2xgw::pipeline::{Pipeline, Publication};

/// Arguments of `v2xgw replay`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// The capture (pcap or pcapng). UDP datagrams to or from an input's port are that
    /// input's; GN frames on 802.11, radiotap or Ethernet are taken directly.
    capture: PathBuf,
    /// The configuration file.
    #[arg(long)]
    config: PathBuf,
    /// Replay speed: `max` (as fast as possible) or a factor of real time (1.0: as captured).
    #[arg(long, default_value = "max")]
    speed: Speed,
    /// Where fused objects go: `-` for stdout or a file (truncated first); default the
    /// config's `outputs.ndjson` (appended to).
    #[arg(long)]
    ndjson: Option<String>,
    /// Give each source of a fused object its own track's sets, whatever the config's
    /// `outputs.per_source_sets` (for `v2xgw evaluate` per source).
    #[arg(long)]
    per_source_sets: bool,
    /// The form of each object written: `full` (the NDJSON output's) or `compact` (what the
    /// planner receives by default).
    #[arg(long, value_enum, default_value = "full")]
    form: Form,
}

/// The form of the objects `v2xgw replay` writes.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
enum Form {
    /// `docs/fused-object.schema.json`.
    Full,
    /// `docs/planner-object.schema.json`.
    Compact,
}

/// Replay pacing.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Speed {
    /// No pacing.
    Max,
    /// A factor of real time (> 0).
    Factor(f64),
}

impl std::str::FromStr for Speed {
    type Err = String;

    fn from_str(s: &str) -> Result<Self, Self::Err> {
        if s == "max" {
            return Ok(Speed::Max);
        }
        match s.parse::<f64>() {
            Ok(f) if f.is_finite() && f > 0.0 => Ok(Speed::Factor(f)),
            _ => Err(format!(
                "`{s}`: expected `max` or a positive factor such as 1.0"
            )),
        }
    }
}

/// Replays the capture; prints the accounting to stderr at the end. `Ok(false)` when some
/// datagram was rejected.
pub fn run(args: &Args) -> anyhow::Result<bool> {
    let mut config = super::load_config(&args.config)?;
    config.outputs.per_source_sets |= args.per_source_sets;
    super::init_logging(&config.log);
    let bytes = std::fs::read(&args.capture)
        .with_context(|| format!("reading {}", args.capture.display()))?;
    let frames = read_capture(&bytes).with_context(|| args.capture.display().to_string())?;
    let mut pipeline = Pipeline::new(&config).map_err(anyhow::Error::msg)?;
    let destination = args.ndjson.as_deref().unwrap_or(&config.outputs.ndjson);
    // A file named here holds this replay's output only (the configured one is appended to,
    // as the daemon does).
    if let Some(path) = args
        .ndjson
        .as_deref()
        .filter(|p| !matches!(*p, "-" | "stdout"))
    {
        std::fs::File::create(path).with_context(|| format!("truncating {path}"))?;
    }
    let mut sink = NdjsonSink::open(destination, config.outputs.rotate_bytes)
        .with_context(|| format!("opening {destination}"))?;
    let progress = progress_bar(frames.len() as u64);
    let pacer = Pacer::new(args.speed, frames.first());
    let mut summary = ReplaySummary::default();
    for frame in &frames {
        pacer.wait_for(frame);
        match pipeline.ingest_frame(frame) {
            Some(ingested) => {
                for publication in &ingested.publications {
                    write(&mut sink, publication, args.form, &mut summary)?;
                }
            }
            None => summary.frames_not_obu += 1,
        }
        progress.inc(1);
    }
    if let Some(publication) = pipeline.flush() {
        write(&mut sink, &publication, args.form, &mut summary)?;
    }
    sink.flush()?;
    progress.finish_and_clear();
    let accounting = pipeline.accounting();
    eprintln!(
        "{}",
        json!({
            "frames": frames.len(),
            "frames_not_obu": summary.frames_not_obu,
            "publications": summary.publications,
            "objects_published": summary.objects,
            "tracks": pipeline.track_count(),
            "failed_steps": pipeline.failed_steps(),
            "balanced": accounting.balances(),
            "accounting": accounting,
            "senders": pipeline.senders(),
        })
    );
    Ok(accounting.rejected.is_empty())
}

/// Counts of the replay itself.
#[derive(Default)]
struct ReplaySummary {
    frames_not_obu: u64,
    publications: u64,
    objects: u64,
}

fn write(
    sink: &mut NdjsonSink,
    publication: &Publication,
    form: Form,
    summary: &mut ReplaySummary,
) -> anyhow::Result<()> {
    summary.publications += 1;
    for object in &publication.objects {
        summary.objects += 1;
        match form {
            Form::Full => sink.write_line(&object_json(object))?,
            Form::Compact => sink.write_line(&compact_json(object).map_err(anyhow::Error::msg)?)?,
        }
    }
    Ok(())
}

fn progress_bar(frames: u64) -> ProgressBar {
    if !std::io::stderr().is_terminal() {
        return ProgressBar::hidden();
    }
    let bar = ProgressBar::new(frames);
    if let Ok(style) = ProgressStyle::with_template("{bar:40} {pos}/{len} frames {elapsed}") {
        bar.set_style(style);
    }
    bar
}

/// Sleeps so that frames are replayed at `speed` times their captured pace.
struct Pacer {
    speed: Speed,
    start: Instant,
    first_ns: u128,
}

impl Pacer {
    fn new(speed: Speed, first: Option<&CapturedFrame>) -> Self {
        Self {
            speed,
            start: Instant::now(),
            first_ns: first.map_or(0, |f| f.time_unix_ns),
        }
    }

    fn wait_for(&self, frame: &CapturedFrame) {
        let Speed::Factor(factor) = self.speed else {
            return;
        };
        let offset_s = frame.time_unix_ns.saturating_sub(self.first_ns) as f64 / 1e9 / factor;
        let due = self.start + Duration::from_secs_f64(offset_s);
        if let Some(wait) = due.checked_duration_since(Instant::now()) {
            std::thread::sleep(wait);
        }
    }
}
