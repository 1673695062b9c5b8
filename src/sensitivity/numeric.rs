//! The sums and draws the estimators share: numpy's pairwise summation over
//! rows of several quantities at once, the mean and deviation helpers, and the
//! counter-based bootstrap indices.
//!
//! Pairwise summation keeps the point estimates within rounding of SALib's
//! (numpy sums contiguous arrays this way); the tree's shape depends only on
//! the length, so splitting it across threads changes no bit. The bootstrap
//! index of draw `i` of resample `r` is a pure function of (seed, r, i), so
//! resamples can run on any thread in any order.

/// numpy's pairwise block: below it, 8 interleaved accumulators.
const BLOCK: usize = 128;
/// Rows above which the two halves of a split are summed on two threads.
const PARALLEL_ROWS: usize = 1 << 14;

/// Sums `k` quantities over rows `lo..lo + n` into `out` (length `k`), the
/// way numpy's `pairwise_sum` sums each one: `add_row(i, acc)` adds row `i`'s
/// terms to `acc` (`acc[q] += term_q(i)`).
pub(super) fn pairwise<F>(lo: usize, n: usize, add_row: &F, out: &mut [f64])
where
    F: Fn(usize, &mut [f64]) + Sync,
{
    let k = out.len();
    out.fill(0.0);
    if n < 8 {
        for i in lo..lo + n {
            add_row(i, out);
        }
    } else if n <= BLOCK {
        let mut r = vec![0.0; 8 * k];
        let full = n - n % 8;
        for i in (0..full).step_by(8) {
            for (u, acc) in r.chunks_exact_mut(k).enumerate() {
                add_row(lo + i + u, acc);
            }
        }
        for (q, o) in out.iter_mut().enumerate() {
            let r = |u: usize| r[u * k + q];
            *o = ((r(0) + r(1)) + (r(2) + r(3))) + ((r(4) + r(5)) + (r(6) + r(7)));
        }
        for i in full..n {
            add_row(lo + i, out);
        }
    } else {
        let mut n2 = n / 2;
        n2 -= n2 % 8;
        let mut right = vec![0.0; k];
        if n >= PARALLEL_ROWS {
            rayon::join(
                || pairwise(lo, n2, add_row, out),
                || pairwise(lo + n2, n - n2, add_row, &mut right),
            );
        } else {
            pairwise(lo, n2, add_row, out);
            pairwise(lo + n2, n - n2, add_row, &mut right);
        }
        for (o, r) in out.iter_mut().zip(&right) {
            *o += r;
        }
    }
}

/// numpy's `sum` of `term(i)` for `i` in `0..n`.
pub(super) fn sum<F>(n: usize, term: F) -> f64
where
    F: Fn(usize) -> f64 + Sync,
{
    let mut out = [0.0];
    pairwise(0, n, &|i, acc: &mut [f64]| acc[0] += term(i), &mut out);
    out[0]
}

/// numpy's `mean` and `std(ddof)` of `term(i)` for `i` in `0..n` (two passes).
pub(super) fn mean_std<F>(n: usize, ddof: usize, term: F) -> (f64, f64)
where
    F: Fn(usize) -> f64 + Sync,
{
    let mean = sum(n, &term) / n as f64;
    let ss = sum(n, |i| {
        let d = term(i) - mean;
        d * d
    });
    (mean, (ss / (n - ddof) as f64).sqrt())
}

/// The standard deviation (ddof = 1) of `values`, NaN for fewer than two.
pub(super) fn sample_sd(values: impl Iterator<Item = f64> + Clone) -> f64 {
    let n = values.clone().count();
    if n < 2 {
        return f64::NAN;
    }
    let mean = values.clone().sum::<f64>() / n as f64;
    let ss: f64 = values.map(|v| (v - mean) * (v - mean)).sum();
    (ss / (n - 1) as f64).sqrt()
}

/// SplitMix64's output function (Steele, Lea and Flood 2014) of state `x`:
/// the state advanced by the golden gamma, then mixed.
pub(super) const fn splitmix64(x: u64) -> u64 {
    let mut z = x.wrapping_add(0x9E37_79B9_7F4A_7C15);
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

/// The key of bootstrap resample `r` under `seed`.
pub(super) fn resample_key(seed: u64, r: usize) -> u64 {
    splitmix64(seed ^ splitmix64(r as u64))
}

/// Draw `i` of the resample keyed `key`: an index in `0..n`, the `i`-th
/// output of a SplitMix64 stream reduced by Lemire's multiply-shift (bias at
/// most n / 2^64).
#[inline]
pub(super) fn draw(key: u64, i: usize, n: usize) -> usize {
    let h = splitmix64(key.wrapping_add((i as u64).wrapping_mul(0x9E37_79B9_7F4A_7C15)));
    ((u128::from(h) * n as u128) >> 64) as usize
}
