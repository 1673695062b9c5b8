//! The write pipeline: a grid's sweep into its files.
//!
//! [`estimate`]: the files' sizes without writing them, from samples written
//! by the real writers into a byte counter.

pub mod estimate;

#[cfg(test)]
mod tests;
