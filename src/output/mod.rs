//! The output layer: writes what the engine hands it, computes nothing.
//!
//! [`sink`] assembles row groups of the metrics table, [`trajectory`] writes
//! the trajectory table, [`direct`] is the output file (direct I/O with a
//! writer thread), and [`parquet`] holds the Parquet encoders and file writer.

pub mod direct;
pub mod parquet;
pub mod sink;
pub mod trajectory;
