//! Command-line interface: argument parsing and the subcommands.

mod check_config;
mod decode;
mod encode;
mod evaluate;
mod loadgen;
mod render;
mod replay;
mod run;
mod simulate;
mod status;

use std::process::ExitCode;

use anyhow::Context;
use clap::{Parser, Subcommand};

/// In-vehicle V2X gateway: decodes ETSI CAM, CPM and DENM and fuses what stations perceive.
#[derive(Debug, Parser)]
#[command(name = "v2xgw", version, about)]
pub struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Debug, Subcommand)]
enum Command {
    /// Decode facilities PDUs (UPER) and print one JSON object per message (NDJSON).
    Decode(decode::Args),
    /// Encode messages given as NDJSON (the `decode` output, or its "message" member) to UPER hex.
    Encode(encode::Args),
    /// Replay a capture through the daemon's pipeline and print the fused objects (NDJSON).
    Replay(replay::Args),
    /// Run the gateway daemon: UDP inputs to fused objects, until SIGINT or SIGTERM.
    Run(run::Args),
    /// Print a running daemon's accounting from its metrics endpoint.
    Status(status::Args),
    /// Send a daemon a simulated CAM/CPM load at a set rate; report its losses, latency and
    /// resources.
    Loadgen(loadgen::Args),
    /// Validate a configuration file: prints "FILE: ok", or each error with its key and line.
    CheckConfig(check_config::Args),
    /// Run a scenario file: write the C2P capture of its CAMs and CPMs and its ground truth.
    Simulate(simulate::Args),
    /// Evaluate a replay's published road users against a scenario's ground truth, per actor.
    Evaluate(evaluate::Args),
    /// Draw SVG scene maps and per-actor plots of a replay against a scenario's ground truth.
    Render(render::Args),
}

impl Cli {
    /// Runs the chosen subcommand; the exit code is 0 when every input was handled, 1 otherwise.
    pub fn run(self) -> ExitCode {
        let result = match self.command {
            Command::Decode(args) => decode::run(&args),
            Command::Encode(args) => encode::run(&args),
            Command::CheckConfig(args) => check_config::run(&args),
            Command::Replay(args) => replay::run(&args),
            Command::Run(args) => run::run(&args),
            Command::Status(args) => status::run(&args),
            Command::Loadgen(args) => loadgen::run(&args),
            Command::Simulate(args) => simulate::run(&args),
            Command::Evaluate(args) => evaluate::run(&args),
            Command::Render(args) => render::run(&args),
        };
        match result {
            Ok(true) => ExitCode::SUCCESS,
            Ok(false) => ExitCode::FAILURE,
            // The reader went away (`v2xgw decode ... | head`): not an error of ours.
            Err(error) if is_broken_pipe(&error) => ExitCode::SUCCESS,
            Err(error) => {
                eprintln!("v2xgw: {error:#}");
                ExitCode::from(2)
            }
        }
    }
}

/// Reads and validates a configuration file; every problem is in the error, one per line.
fn load_config(path: &std::path::Path) -> anyhow::Result<v2xgw::config::Config> {
    let name = path.display().to_string();
    let bytes = std::fs::read(path).with_context(|| format!("reading {name}"))?;
    v2xgw::config::load_bytes(&name, &bytes).map_err(|errors| {
        let lines: Vec<String> = errors.iter().map(ToString::to_string).collect();
        anyhow::anyhow!("invalid configuration:\n{}", lines.join("\n"))
    })
}

/// Sends tracing output to stderr as `[log]` says (its level unless RUST_LOG says otherwise).
fn init_logging(log: &v2xgw::config::Log) {
    use v2xgw::config::{LogFormat, LogLevel};
    let default = match log.level {
        LogLevel::Error => "error",
        LogLevel::Warn => "warn",
        LogLevel::Info => "info",
        LogLevel::Debug => "debug",
        LogLevel::Trace => "trace",
    };
    let filter = tracing_subscriber::EnvFilter::try_from_default_env()
        .unwrap_or_else(|_| tracing_subscriber::EnvFilter::new(default));
    // Colours only for a person at a terminal, not for journald, a file or a pipe.
    let ansi = std::io::IsTerminal::is_terminal(&std::io::stderr());
    let builder = tracing_subscriber::fmt()
        .with_env_filter(filter)
        .with_writer(std::io::stderr);
    // A second initialisation (tests) keeps the first subscriber.
    let _ = match log.format {
        LogFormat::Text => builder.with_ansi(ansi).try_init(),
        LogFormat::Json => builder.json().try_init(),
    };
}

fn is_broken_pipe(error: &anyhow::Error) -> bool {
    error
        .downcast_ref::<std::io::Error>()
        .is_some_and(|e| e.kind() == std::io::ErrorKind::BrokenPipe)
}
