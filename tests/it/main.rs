//! The integration tests, as one test binary (one link, one run) whose
//! modules share the helpers of [`common`]. Each module tests one concern
//! through the library's API or the real `msd-sweep` binary.

mod chain;
mod cli;
mod command;
mod common;
mod cube;
mod damping_ratio;
mod design;
mod electrical;
mod estimate;
mod faults;
mod float_encoding;
mod frequency_hz;
mod fuzz_grid;
mod interop;
mod layers;
mod links;
mod modes;
mod output;
mod peaks;
mod plot;
mod random;
mod readme;
mod record_batches;
mod shard;
mod slurm;
mod step_info;
mod time_domain;
mod units;
mod verify;
mod views;
