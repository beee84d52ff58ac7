//! The v2xgw gateway as a library: configuration, the pipeline (link -> codec -> frames ->
//! estimator -> fused objects), its outputs and the daemon around it (the scenario simulator
//! is the `v2xgw-sim` crate).
//! The `v2xgw` binary's command line (`src/cli`) is a thin layer over these modules; the
//! benchmarks and tests use them directly.

pub mod config;
pub mod daemon;
pub mod evaluate;
pub mod outputs;
pub mod pipeline;
pub mod render;
