//! Not part of the API: the engine, the registry's tables, the neutral
//! table types and the views, for the project's own integration tests,
//! benches and examples, which test them from outside the crate. Anything
//! here may change in any release.

/// The column registry (`crate::columns`).
pub mod columns {
    pub use crate::columns::*;
}

/// The engine (`crate::engine`).
pub mod engine {
    pub use crate::engine::{cube, kernel, layout, sweep, trajectory};
}

/// The types between engine and writer (`crate::table`).
pub mod table {
    pub use crate::table::*;
}

/// `plot` and `inspect` (`crate::view`).
pub mod view {
    pub use crate::view::*;
}
