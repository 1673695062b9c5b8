//! Pure physics: closed forms of the oscillator, with no knowledge of Arrow,
//! rayon or files. Every formula is a small function whose doc comment holds
//! its equation.
//!
//! [`sdof`], the single oscillator's closed forms, is the API; the exact
//! time-domain metrics (`time`) and the chains on faer (`chain`) are
//! reachable (with the `internals` feature) for the project's own tests
//! and benches only.

pub(crate) mod atan;
#[cfg(feature = "internals")]
#[doc(hidden)]
pub mod chain;
#[cfg(not(feature = "internals"))]
#[allow(
    dead_code,
    unused_imports,
    reason = "its oracle entry points serve the integration tests"
)]
pub(crate) mod chain;
pub mod sdof;
pub(crate) mod sincos;
#[cfg(feature = "internals")]
#[doc(hidden)]
pub mod time;
#[cfg(not(feature = "internals"))]
#[allow(
    dead_code,
    unused_imports,
    reason = "its oracle entry points serve the integration tests"
)]
pub(crate) mod time;
