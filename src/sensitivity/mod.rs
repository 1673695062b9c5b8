//! Global sensitivity indices from model outputs: SALib's Sobol' (Saltelli
//! 2010, Jansen, Saltelli 2002) and Morris estimators as pure functions on
//! slices.
//!
//! Why here: a sweep's outputs already sit in memory in the sample's row
//! order, and the command and the Python package analyze millions of values
//! per output column; this module is the math only, knowing nothing of grids,
//! Arrow or files. The point estimates reproduce SALib 1.6.0's to rounding
//! (numpy's pairwise summation is replicated); the confidence intervals come
//! from a seeded, counter-based bootstrap, so they are the same for any number
//! of threads but are not SALib's draws.

mod morris;
mod numeric;
mod sobol;
#[cfg(test)]
mod tests;

pub use morris::{MorrisIndices, morris};
pub use sobol::{SobolIndices, sobol};

/// Bootstrap settings of the confidence intervals.
///
/// Each interval is `z` times the standard deviation (ddof = 1) of the
/// estimate over `resamples` resamples drawn with replacement; fewer than 2
/// resamples give NaN intervals (and 0 skips the bootstrap's cost).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Bootstrap {
    /// How many resamples (SALib's `num_resamples`, default 100).
    pub resamples: usize,
    /// The z-score of the confidence level, Φ⁻¹(0.5 + conf/2):
    /// 1.959963984540054 for 0.95.
    pub z: f64,
    /// The seed of the resamples' indices.
    pub seed: u64,
}

impl Default for Bootstrap {
    /// 100 resamples, a 95 % interval, seed 0.
    fn default() -> Self {
        Bootstrap {
            resamples: 100,
            z: 1.959963984540054,
            seed: 0,
        }
    }
}

/// Why an analysis cannot be done on the values given.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum SensitivityError {
    /// `dims` is 0.
    #[error("no parameters: dims must be at least 1")]
    NoDimensions,
    /// The outputs are not whole blocks of the design (2D+2 or D+2 rows per
    /// Saltelli base sample, D+1 points per Morris trajectory).
    #[error("{len} outputs are not a multiple of the design's block of {block}")]
    Length {
        /// How many outputs were given.
        len: usize,
        /// The rows per base sample or trajectory.
        block: usize,
    },
    /// Morris's points do not match the outputs: `x` must hold `dims` values
    /// per output.
    #[error("{x_len} input values for {points} outputs of {dims} parameters (expected {})", .points * .dims)]
    PointsShape {
        /// `x.len()`.
        x_len: usize,
        /// `y.len()`.
        points: usize,
        /// The parameters per point.
        dims: usize,
    },
    /// Fewer than 2 base samples or trajectories.
    #[error("{samples} base sample(s) or trajectory(ies): at least 2 are needed")]
    TooFewSamples {
        /// How many there are.
        samples: usize,
    },
    /// NaN or infinite values among the inputs or outputs.
    #[error("{count} non-finite value(s) in {input}, the first at index {first}")]
    NonFinite {
        /// `"y"` (the outputs) or `"x"` (Morris's points).
        input: &'static str,
        /// How many.
        count: usize,
        /// The index of the first in its slice.
        first: usize,
    },
    /// A step of a Morris trajectory changes no coordinate or several.
    #[error(
        "Morris trajectory {trajectory}, step {step}: {changed} coordinates change, not exactly one"
    )]
    MorrisStep {
        /// The trajectory (from 0).
        trajectory: usize,
        /// The step (from 0: between the trajectory's points `step` and `step + 1`).
        step: usize,
        /// How many coordinates change.
        changed: usize,
    },
    /// A Morris trajectory changes the same coordinate in two steps (so
    /// another one in none).
    #[error("Morris trajectory {trajectory}, step {step}: coordinate {coordinate} changes again")]
    MorrisRepeat {
        /// The trajectory (from 0).
        trajectory: usize,
        /// The step that changes it the second time.
        step: usize,
        /// The coordinate (from 0).
        coordinate: usize,
    },
}

/// `Err(NonFinite)` naming `input` if any value is NaN or infinite.
fn check_finite(values: &[f64], input: &'static str) -> Result<(), SensitivityError> {
    let mut bad = values.iter().enumerate().filter(|(_, v)| !v.is_finite());
    if let Some((first, _)) = bad.next() {
        return Err(SensitivityError::NonFinite {
            input,
            count: 1 + bad.count(),
            first,
        });
    }
    Ok(())
}
