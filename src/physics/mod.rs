//! Pure physics: closed forms of the oscillator, with no knowledge of Arrow,
//! rayon or files. Every formula is a small function whose doc comment holds
//! its equation.

pub mod atan;
pub mod chain;
pub mod sdof;
pub mod sincos;
pub mod time;
