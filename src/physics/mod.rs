//! Pure physics: closed forms of the oscillator, with no knowledge of Arrow,
//! rayon or files. Every formula is a small function whose doc comment holds
//! its equation.
//!
//! [`sdof`], the single oscillator's closed forms, is the API; the exact
//! time-domain metrics (`time`) and the chains on faer (`chain`) are
//! reachable for the project's own tests and benches only.

pub(crate) mod atan;
#[doc(hidden)]
pub mod chain;
pub mod sdof;
pub(crate) mod sincos;
#[doc(hidden)]
pub mod time;
