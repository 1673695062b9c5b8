//! The tables that pass from the engine to the writers, below both: neither
//! layer imports the other, both import this one.
//!
//! - [`Chunk`]: the column buffers of a range of rows of the metrics table,
//!   in run form, which the kernel fills and the sink writes;
//! - [`Layout`]: a table's columns in file order, where each column's values
//!   come from ([`Source`]), and the file's settings ([`Compression`],
//!   [`FloatEncoding`], rows per row group, metadata);
//! - [`TableBatch`]: rows handed over whole (the trajectory table).

pub mod batch;
pub mod chunk;
pub mod layout;

pub use batch::TableBatch;
pub use chunk::{Buffer, Chunk};
pub use layout::{Column, Compression, FloatEncoding, Layout, META_GRID, META_VERSION, Source};
