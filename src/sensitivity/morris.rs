//! Morris's elementary effects (Morris 1991; μ* after Campolongo et al. 2007)
//! from outputs on a trajectory design, as SALib 1.6.0's
//! `SALib.analyze.morris.analyze` computes them without scaling or groups.
//!
//! Each step of a trajectory must change exactly one coordinate, and each
//! coordinate once; only the sign of the change is read, so the points may be
//! in the unit cube or mapped through any increasing function. The bootstrap
//! resamples whole trajectories, keyed by (seed, resample) like the Sobol'
//! one, so its intervals do not depend on the thread count.

use rayon::prelude::*;

use super::numeric::{draw, resample_key, sample_sd};
use super::{Bootstrap, SensitivityError, check_finite};

/// Morris screening measures of each parameter.
#[derive(Clone, Debug, PartialEq)]
pub struct MorrisIndices {
    /// μ: the mean elementary effect.
    pub mu: Vec<f64>,
    /// μ*: the mean absolute elementary effect.
    pub mu_star: Vec<f64>,
    /// σ: the standard deviation (ddof = 1) of the elementary effects.
    pub sigma: Vec<f64>,
    /// Confidence half-width of `mu_star`.
    pub mu_star_conf: Vec<f64>,
}

/// Morris's μ, μ* and σ of `dims` parameters from the design's points `x`
/// and outputs `y`, with a bootstrap interval of μ*.
///
/// x: the design's points row-major (points × dims), in the unit cube or
/// mapped through any increasing function (only the sign of each step's change
/// is used, as SALib does); delta: the unit-cube step. The points come in
/// trajectories of dims+1; the elementary effect of a step is
/// (y_after − y_before)/delta when its coordinate increased, and
/// (y_before − y_after)/delta when it decreased.
///
/// # Errors
///
/// [`SensitivityError::NoDimensions`], [`SensitivityError::Length`] when
/// `y.len()` is not a multiple of dims+1, [`SensitivityError::PointsShape`]
/// unless `x.len() == y.len() * dims`, [`SensitivityError::TooFewSamples`]
/// below 2 trajectories, [`SensitivityError::NonFinite`] in `y` or `x`,
/// [`SensitivityError::MorrisStep`] and [`SensitivityError::MorrisRepeat`]
/// for steps that are not one-at-a-time.
pub fn morris(
    x: &[f64],
    y: &[f64],
    dims: usize,
    delta: f64,
    boot: &Bootstrap,
) -> Result<MorrisIndices, SensitivityError> {
    if dims == 0 {
        return Err(SensitivityError::NoDimensions);
    }
    let block = dims + 1;
    if !y.len().is_multiple_of(block) {
        return Err(SensitivityError::Length {
            len: y.len(),
            block,
        });
    }
    if x.len() != y.len() * dims {
        return Err(SensitivityError::PointsShape {
            x_len: x.len(),
            points: y.len(),
            dims,
        });
    }
    let t = y.len() / block;
    if t < 2 {
        return Err(SensitivityError::TooFewSamples { samples: t });
    }
    check_finite(y, "y")?;
    check_finite(x, "x")?;

    let ee = elementary_effects(x, y, dims, delta)?;
    let ee = ee.as_slice();
    // numpy reduces SALib's (D, T) effects, laid out like these, along the
    // strided axis: a plain running sum over the trajectories, in order.
    let column = |j: usize| ee.iter().skip(j).step_by(dims).copied();
    let mut mu = Vec::with_capacity(dims);
    let mut mu_star = Vec::with_capacity(dims);
    let mut sigma = Vec::with_capacity(dims);
    let n = t as f64;
    for j in 0..dims {
        let m = column(j).sum::<f64>() / n;
        let ss: f64 = column(j).map(|e| (e - m) * (e - m)).sum();
        mu.push(m);
        sigma.push((ss / (n - 1.0)).sqrt());
        mu_star.push(column(j).map(f64::abs).sum::<f64>() / n);
    }

    let resampled: Vec<Vec<f64>> = (0..boot.resamples)
        .into_par_iter()
        .map_init(
            || vec![0u32; t],
            |counts, r| {
                // As the Sobol' bootstrap: count the draws, then one pass in order.
                let key = resample_key(boot.seed, r);
                for i in 0..t {
                    counts[draw(key, i, t)] += 1;
                }
                let mut acc = vec![0.0; dims];
                for (count, row) in counts.iter_mut().zip(ee.chunks_exact(dims)) {
                    let w = f64::from(std::mem::take(count));
                    for (a, e) in acc.iter_mut().zip(row) {
                        *a += w * e.abs();
                    }
                }
                acc.iter().map(|a| a / t as f64).collect::<Vec<f64>>()
            },
        )
        .collect();
    let mu_star_conf = (0..dims)
        .map(|j| boot.z * sample_sd(resampled.iter().map(|m| m[j])))
        .collect();
    Ok(MorrisIndices {
        mu,
        mu_star,
        sigma,
        mu_star_conf,
    })
}

/// The elementary effects, trajectories × dims row-major.
fn elementary_effects(
    x: &[f64],
    y: &[f64],
    dims: usize,
    delta: f64,
) -> Result<Vec<f64>, SensitivityError> {
    let block = dims + 1;
    let t = y.len() / block;
    let mut ee = vec![0.0; t * dims];
    let mut seen = vec![false; dims];
    for trajectory in 0..t {
        seen.fill(false);
        for step in 0..dims {
            let p = trajectory * block + step;
            let before = &x[p * dims..][..dims];
            let after = &x[(p + 1) * dims..][..dims];
            let mut changed = 0;
            let mut coordinate = 0;
            for (c, (b, a)) in before.iter().zip(after).enumerate() {
                if a != b {
                    changed += 1;
                    coordinate = c;
                }
            }
            if changed != 1 {
                return Err(SensitivityError::MorrisStep {
                    trajectory,
                    step,
                    changed,
                });
            }
            if std::mem::replace(&mut seen[coordinate], true) {
                return Err(SensitivityError::MorrisRepeat {
                    trajectory,
                    step,
                    coordinate,
                });
            }
            let (y_before, y_after) = (y[p], y[p + 1]);
            ee[trajectory * dims + coordinate] = if after[coordinate] > before[coordinate] {
                (y_after - y_before) / delta
            } else {
                (y_before - y_after) / delta
            };
        }
    }
    Ok(ee)
}
