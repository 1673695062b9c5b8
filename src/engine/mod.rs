//! The engine: a sweep's index space cut into chunks, evaluated in parallel
//! and handed over in order ([`sweep`]); a chunk of points turned into column
//! buffers by the model's closed forms ([`kernel`]).

mod chain;
pub mod estimate;
pub mod kernel;
pub mod layout;
pub mod sweep;
pub mod trajectory;
