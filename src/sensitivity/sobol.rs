//! Sobol' indices from outputs on a Saltelli design, as SALib 1.6.0's
//! `SALib.analyze.sobol.analyze` computes them: first order after Saltelli et
//! al. (2010), total order after Jansen (1999), second order after Saltelli
//! (2002), on the outputs standardized first.
//!
//! The outputs stay in the design's row order (per base sample the rows A,
//! AB_1..AB_D, [BA_1..BA_D,] B), so every estimate, point or bootstrap, is one
//! pass over whole rows summing all the estimators' terms at once. A resample
//! is a count of draws per row (one buffer per worker, reused), then a pass in
//! row order weighted by the counts: no copy of the data per resample, and no
//! random gathers from it (at N = 2^20, D = 4, 100 resamples went from 31 s
//! to 3-4 s on two shared cores).

use rayon::prelude::*;

use super::numeric::{draw, mean_std, pairwise, resample_key, sample_sd, sum};
use super::{Bootstrap, SensitivityError, check_finite};

/// Sobol' indices of each parameter, with their bootstrap confidence
/// intervals (half-widths).
#[derive(Clone, Debug, PartialEq)]
pub struct SobolIndices {
    /// First-order indices S1, one per parameter.
    pub s1: Vec<f64>,
    /// Confidence half-widths of `s1`.
    pub s1_conf: Vec<f64>,
    /// Total-order indices ST, one per parameter.
    pub st: Vec<f64>,
    /// Confidence half-widths of `st`.
    pub st_conf: Vec<f64>,
    /// D×D row-major, `S2[j][k]` for j < k; NaN elsewhere; None without second order.
    pub s2: Option<Vec<f64>>,
    /// Confidence half-widths of `s2`, laid out alike.
    pub s2_conf: Option<Vec<f64>>,
}

/// Where the estimators' terms sit in a row of the design and in a sum.
#[derive(Clone, Copy)]
struct Layout {
    dims: usize,
    second_order: bool,
    /// Outputs per base sample: 2D+2 with second order, else D+2.
    step: usize,
}

impl Layout {
    /// Second-order pairs j < k.
    fn pairs(self) -> usize {
        if self.second_order {
            self.dims * (self.dims - 1) / 2
        } else {
            0
        }
    }

    /// Terms summed per base sample: D first-order, D total-order, the pairs.
    fn terms(self) -> usize {
        2 * self.dims + self.pairs()
    }

    /// Adds `w` times the terms of one row (standardized outputs) to `acc`:
    /// B(AB_j − A), (A − AB_j)², BA_j·AB_k − A·B, as numpy evaluates them
    /// (with `w` = 1 the sums are numpy's to the bit).
    #[inline]
    fn add_terms(self, row: &[f64], w: f64, acc: &mut [f64]) {
        let d = self.dims;
        let (a, b) = (row[0], row[self.step - 1]);
        let (first, rest) = acc.split_at_mut(d);
        let (total, second) = rest.split_at_mut(d);
        for j in 0..d {
            let ab = row[1 + j];
            first[j] += w * (b * (ab - a));
            let e = a - ab;
            total[j] += w * (e * e);
        }
        if self.second_order {
            let a_b = a * b;
            let mut p = 0;
            for j in 0..d {
                let ba = row[1 + d + j];
                for k in j + 1..d {
                    second[p] += w * (ba * row[1 + k] - a_b);
                    p += 1;
                }
            }
        }
    }

    /// The indices [S1.., ST.., S2 pairs..] from the sums of `n` rows' terms
    /// and the variance of [A, B]; zeros when [A, B] is constant, and each
    /// ratio 0 when the variance is at most ε, as SALib.
    fn estimates(self, sums: &[f64], n: usize, var: f64, constant: bool) -> Vec<f64> {
        let d = self.dims;
        let mut out = vec![0.0; sums.len()];
        if constant || var <= f64::EPSILON {
            return out;
        }
        let n = n as f64;
        for j in 0..d {
            out[j] = (sums[j] / n) / var;
            out[d + j] = (0.5 * (sums[d + j] / n)) / var;
        }
        if self.second_order {
            let mut p = 2 * d;
            for j in 0..d {
                for k in j + 1..d {
                    out[p] = (sums[p] / n) / var - out[j] - out[k];
                    p += 1;
                }
            }
        }
        out
    }
}

/// Sobol' indices of `dims` parameters from the outputs `y` of a Saltelli
/// design (SALib's `saltelli` or `sobol` sample, in its row order), with or
/// without second order, and bootstrap confidence intervals.
///
/// Agrees with `SALib.analyze.sobol.analyze` (1.6.0) on S1, ST and S2 to
/// rounding; the intervals use this crate's seeded resamples. Outputs that are
/// all equal give indices and intervals of 0, as SALib.
///
/// # Errors
///
/// [`SensitivityError::NoDimensions`], [`SensitivityError::Length`] when
/// `y.len()` is not a multiple of 2·dims+2 (D+2 without second order),
/// [`SensitivityError::TooFewSamples`] below 2 base samples,
/// [`SensitivityError::NonFinite`] for NaN or infinite outputs.
pub fn sobol(
    y: &[f64],
    dims: usize,
    second_order: bool,
    boot: &Bootstrap,
) -> Result<SobolIndices, SensitivityError> {
    if dims == 0 {
        return Err(SensitivityError::NoDimensions);
    }
    let step = if second_order { 2 * dims + 2 } else { dims + 2 };
    let layout = Layout {
        dims,
        second_order,
        step,
    };
    if !y.len().is_multiple_of(step) {
        return Err(SensitivityError::Length {
            len: y.len(),
            block: step,
        });
    }
    let n = y.len() / step;
    if n < 2 {
        return Err(SensitivityError::TooFewSamples { samples: n });
    }
    check_finite(y, "y")?;

    let (mean, std) = mean_std(y.len(), 0, |i| y[i]);
    if std <= 0.0 {
        // SALib divides 0 by 0 here and its estimators give 0 for the NaNs.
        return Ok(assemble(
            layout,
            &vec![0.0; layout.terms()],
            &vec![0.0; layout.terms()],
        ));
    }
    let z: Vec<f64> = y.par_iter().map(|v| (v - mean) / std).collect();

    // [A, B] as numpy's np.r_[A, B]: A's n values, then B's.
    let a_b = |i: usize| {
        if i < n {
            z[i * step]
        } else {
            z[(i - n) * step + step - 1]
        }
    };
    let m = sum(2 * n, a_b) / (2 * n) as f64;
    let var = sum(2 * n, |i| {
        let e = a_b(i) - m;
        e * e
    }) / (2 * n) as f64;
    let (lo, hi) = (0..2 * n)
        .map(a_b)
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), v| {
            (lo.min(v), hi.max(v))
        });
    let constant = hi - lo <= f64::EPSILON;

    let mut sums = vec![0.0; layout.terms()];
    let add_row =
        |i: usize, acc: &mut [f64]| layout.add_terms(&z[i * step..(i + 1) * step], 1.0, acc);
    pairwise(0, n, &add_row, &mut sums);
    let point = layout.estimates(&sums, n, var, constant);

    let batches: Vec<Vec<Vec<f64>>> = (0..boot.resamples.div_ceil(BATCH))
        .into_par_iter()
        .map(|b| {
            let keys: Vec<u64> = (b * BATCH..((b + 1) * BATCH).min(boot.resamples))
                .map(|r| resample_key(boot.seed, r))
                .collect();
            resample(layout, &z, &keys, constant)
        })
        .collect();
    let resampled: Vec<Vec<f64>> = batches.into_iter().flatten().collect();
    let conf: Vec<f64> = (0..layout.terms())
        .map(|q| boot.z * sample_sd(resampled.iter().map(|e| e[q])))
        .collect();
    Ok(assemble(layout, &point, &conf))
}

/// Rows per flush of a resample's partial sums into its totals.
const FLUSH: usize = 256;

/// Resamples drawn and summed together, in one pass over the outputs.
const BATCH: usize = 8;

/// The indices of bootstrap resamples of the base samples, one per key
/// (drawn with replacement by the key). The draws only count how often each
/// row is taken; one streaming pass then computes each row's terms once and
/// adds them to every resample's sums, weighted by its counts, which reads
/// the outputs in order instead of gathering rows at random from memory, and
/// once for the batch instead of once a resample. Each resample's sums are
/// those a pass of its own would give, to the bit.
fn resample(layout: Layout, z: &[f64], keys: &[u64], constant: bool) -> Vec<Vec<f64>> {
    let n = z.len() / layout.step;
    let step = layout.step;
    let r = keys.len();
    // counts[i * r + j]: how often resample j takes row i.
    let mut counts = vec![0u32; n * r];
    for (j, &key) in keys.iter().enumerate() {
        for i in 0..n {
            counts[draw(key, i, n) * r + j] += 1;
        }
    }
    let k = 4 + layout.terms();
    // Per resample: [ΣA, ΣB, ΣA², ΣB², terms..], totals and partial sums of
    // FLUSH rows.
    let mut total = vec![0.0; k * r];
    let mut part = vec![0.0; k * r];
    // One row's [A, B, A², B², terms..].
    let mut terms = vec![0.0; k];
    for (block, rows) in counts.chunks(FLUSH * r).zip(z.chunks(FLUSH * step)) {
        for (w_row, row) in block.chunks_exact(r).zip(rows.chunks_exact(step)) {
            if w_row.iter().all(|&w| w == 0) {
                continue;
            }
            let (a, b) = (row[0], row[step - 1]);
            terms[..4].copy_from_slice(&[a, b, a * a, b * b]);
            terms[4..].fill(0.0);
            layout.add_terms(row, 1.0, &mut terms[4..]);
            for (&w, acc) in w_row.iter().zip(part.chunks_exact_mut(k)) {
                if w == 0 {
                    continue;
                }
                let w = f64::from(w);
                for (s, &t) in acc.iter_mut().zip(&terms) {
                    *s += w * t;
                }
            }
        }
        for (t, p) in total.iter_mut().zip(part.iter_mut()) {
            *t += std::mem::take(p);
        }
    }
    let two_n = (2 * n) as f64;
    total
        .chunks_exact(k)
        .map(|t| {
            let m = (t[0] + t[1]) / two_n;
            let var = (t[2] + t[3]) / two_n - m * m;
            layout.estimates(&t[4..], n, var, constant)
        })
        .collect()
}

/// Lays out `[S1.., ST.., S2 pairs..]` values and intervals as the result.
fn assemble(layout: Layout, point: &[f64], conf: &[f64]) -> SobolIndices {
    let d = layout.dims;
    let matrix = |v: &[f64]| {
        let mut m = vec![f64::NAN; d * d];
        let mut p = 2 * d;
        for j in 0..d {
            for k in j + 1..d {
                m[j * d + k] = v[p];
                p += 1;
            }
        }
        m
    };
    SobolIndices {
        s1: point[..d].to_vec(),
        s1_conf: conf[..d].to_vec(),
        st: point[d..2 * d].to_vec(),
        st_conf: conf[d..2 * d].to_vec(),
        s2: layout.second_order.then(|| matrix(point)),
        s2_conf: layout.second_order.then(|| matrix(conf)),
    }
}
