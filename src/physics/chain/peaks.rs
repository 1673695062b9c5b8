//! Exact resonance peaks of each mass: the maximum over w ≥ 0 of |X_j(w)|.
//!
//! |X_j(w)|² is a ratio of polynomials in s = w², so its stationary points on
//! w > 0 are the positive real roots of one polynomial ([`super::poly`]). Each
//! root of its companion matrix with a positive real part and an imaginary
//! part at most half its modulus (a real root that rounding pushed off the
//! axis, as a close pair of peaks can be) starts a Newton iteration in s on
//!
//! ```text
//! h(s) = d|X_j|²/ds = g(w) / (2w),   g(w) = d|X_j|²/dw = 2 Re(conj(X_j) X_j'),
//! h'(s) = (g'(w) w − g(w)) / (4w³),  g'(w) = 2 |X_j'|² + 2 Re(conj(X_j) X_j''),
//! ```
//!
//! with X, X', X'' from the tridiagonal solve and its derivatives
//! ([`super::solve`]): accurate where the monomial coefficients are not. A
//! converged root with g' < 0 is a local maximum. Then, per mass j:
//!
//! - `amplitude` = max(|X_j(0)|, the local maxima) · |drive|: the value is the
//!   response at that frequency, so |X_j(frequency)| equals it;
//! - `frequency` = where, `None` when the maximum is the static one at w = 0;
//! - `count` = the number of distinct local maxima on w > 0. w = 0 is not
//!   counted: every |X_j| is even in w, so w = 0 is always stationary and is
//!   a maximum exactly when the curve falls from there, which `frequency =
//!   None` already tells. A local maximum on w > 0 lower than the static
//!   value still counts.
//!
//! **Undamped chains** (every c = 0). Every mode is undamped and |X_j| is
//! infinite at each natural frequency the excitation reaches and mass j
//! feels: `amplitude` = +inf (0 when the drive is 0, as for one mass),
//! `frequency` = wn_1 (the lowest; its mode shape has no node, so it always
//! shows), and `count` = the number of such infinite peaks plus the finite
//! local maxima between them (stationary points of X_j itself, the roots of
//! Q_j). A mode counts as reaching mass j unless its shape (faer's
//! eigenvector) has a node, |φ| ≤ 1e−10 of its largest component, at mass j
//! or at the driven mass: a mode with a node there cancels out of X_j.
//! A damped chain has no mode with exactly zero damping (that needs a mode
//! shape that no damper strains, a coincidence of the parameters that floating
//! point does not represent), so its peaks are finite.
//!
//! **One mass, force.** The closed forms of [`System`]: bit for bit the single
//! mass's peak_amplitude and resonance_frequency.
//!
//! Per-system cost: one companion eigenproblem of degree ≤ 4n − 3 per mass
//! plus a few O(n) solves per root; nothing is allocated.

use faer::c64;

use super::modes::natural_frequencies;
use super::solve::{Lu, unit_rhs, with_derivatives};
use super::{Chain, ChainWorkspace, Excitation, MAX_DOFS, MAX_PEAK_DEGREE, poly};
use crate::physics::sdof::System;

/// The resonance peak of one mass.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Peak {
    /// Maximum over w ≥ 0 of the steady-state amplitude, m (+inf when an
    /// undamped mode reaches the mass; 0 when the drive is 0).
    pub amplitude: f64,
    /// Where the maximum is, rad/s; `None` when it is at w = 0.
    pub frequency: Option<f64>,
    /// The number of local maxima of the amplitude on w > 0.
    pub count: u32,
}

/// The peaks of every mass of one chain.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Peaks {
    n: usize,
    peaks: [Peak; MAX_DOFS],
}

impl Peaks {
    /// Mass j's peak at index j − 1.
    pub fn peaks(&self) -> &[Peak] {
        &self.peaks[..self.n]
    }
}

const NO_PEAK: Peak = Peak {
    amplitude: f64::NAN,
    frequency: None,
    count: 0,
};

/// Newton iterations before a start is given up.
const MAX_ITERATIONS: usize = 60;

/// Two maxima closer than this (relative) are one.
const SAME_ROOT: f64 = 1e-7;

/// The exact peaks of every mass of `chain` (see the module doc). Allocates nothing.
pub fn peaks(chain: &Chain, ws: &mut ChainWorkspace) -> Peaks {
    if chain.n > 1 || chain.excitation == Excitation::Base {
        return general(chain, ws);
    }
    // The tolerance only classifies; the peak does not depend on it.
    let s = System::new(chain.m[0], chain.k[0], chain.c[0], chain.drive, 1e-9);
    let mut out = Peaks {
        n: 1,
        peaks: [NO_PEAK; MAX_DOFS],
    };
    out.peaks[0] = Peak {
        amplitude: s.peak_amplitude,
        frequency: s.resonance_frequency,
        count: u32::from(s.resonance_frequency.is_some()),
    };
    out
}

/// [`peaks`] by the polynomial roots, whatever n (the tests run it on one mass too).
pub(super) fn general(chain: &Chain, ws: &mut ChainWorkspace) -> Peaks {
    let n = chain.n;
    let mut out = Peaks {
        n,
        peaks: [NO_PEAK; MAX_DOFS],
    };
    if chain.is_undamped() {
        undamped(chain, ws, &mut out.peaks);
    } else {
        damped(chain, ws, &mut out.peaks);
    }
    let drive = chain.drive.abs();
    for p in &mut out.peaks[..n] {
        // As for one mass: nothing moves without a drive, even at resonance.
        p.amplitude = if drive == 0.0 {
            0.0
        } else {
            drive * p.amplitude
        };
    }
    out
}

/// |z| as the response rows compute it.
#[inline]
fn magnitude(z: c64) -> f64 {
    (z.re * z.re + z.im * z.im).sqrt()
}

/// X̂_j, X̂_j', X̂_j'' at w = sqrt(s) (`None` where Z is singular).
fn at(chain: &Chain, j: usize, s: f64) -> Option<(f64, c64, c64, c64)> {
    let zero = c64::new(0.0, 0.0);
    let (mut x, mut dx, mut ddx) = ([zero; MAX_DOFS], [zero; MAX_DOFS], [zero; MAX_DOFS]);
    let w = s.sqrt();
    with_derivatives(chain, w, &mut x, &mut dx, &mut ddx)?;
    Some((w, x[j], dx[j], ddx[j]))
}

/// g'(w) = d²|X_j|²/dw².
fn curvature(x: c64, dx: c64, ddx: c64) -> f64 {
    2.0 * dx.norm_sqr() + 2.0 * (x.conj() * ddx).re
}

/// A stationary point of |X_j|² reached by Newton from s0 = w0²:
/// (w, |X̂_j(w)|, whether a local maximum).
fn newton(chain: &Chain, j: usize, s0: f64) -> Option<(f64, f64, bool)> {
    let mut s = s0;
    let mut converged = false;
    for _ in 0..MAX_ITERATIONS {
        let (w, x, dx, ddx) = at(chain, j, s)?;
        let g = 2.0 * (x.conj() * dx).re;
        // Δs = −h/h' = −2w² g / (g' w − g), kept within [−s/2, s] so that
        // s stays positive and a far start cannot jump across the axis.
        let step = (-2.0 * s * g / (curvature(x, dx, ddx) * w - g)).clamp(-0.5 * s, s);
        if !step.is_finite() {
            return None;
        }
        s += step;
        if step.abs() <= 1e-13 * s {
            converged = true;
            break;
        }
    }
    if !converged {
        return None;
    }
    let (w, x, dx, ddx) = at(chain, j, s)?;
    Some((w, magnitude(x), curvature(x, dx, ddx) < 0.0))
}

/// The unit static response |X̂_j(0)| of every mass.
fn static_response(chain: &Chain) -> [f64; MAX_DOFS] {
    let mut x = [c64::new(0.0, 0.0); MAX_DOFS];
    unit_rhs(chain, 0.0, &mut x);
    Lu::new(chain, 0.0).solve(&mut x[..chain.n]);
    x.map(magnitude)
}

/// The local maxima of mass j on w > 0 found from the roots of its peak
/// polynomial, into `maxima` as (w, |X̂_j|), distinct and ascending in w; `near_pole`
/// rejects the roots at an undamped pole. Returns how many.
fn local_maxima(
    chain: &Chain,
    ws: &mut ChainWorkspace,
    j: usize,
    near_pole: impl Fn(f64) -> bool,
    maxima: &mut [(f64, f64); MAX_PEAK_DEGREE],
) -> usize {
    ws.poly.peak_polynomial(chain, j);
    let roots = poly::roots(ws);
    let w2 = ws.poly.w2;
    let mut count = 0;
    for r in 0..roots {
        let (re, im) = (ws.poly.roots_re[r], ws.poly.roots_im[r]);
        if !(re > 0.0) || im.abs() > 0.5 * re.hypot(im) {
            continue;
        }
        if let Some((w, value, true)) = newton(chain, j, re * w2)
            && !near_pole(w)
            && value.is_finite()
        {
            maxima[count] = (w, value);
            count += 1;
        }
    }
    let found = &mut maxima[..count];
    found.sort_by(|a, b| a.0.total_cmp(&b.0));
    // Several starts can reach the same maximum.
    let mut distinct = 0;
    for i in 0..count {
        if distinct > 0 && found[i].0 - found[distinct - 1].0 <= SAME_ROOT * found[i].0 {
            continue;
        }
        found[distinct] = found[i];
        distinct += 1;
    }
    distinct
}

fn damped(chain: &Chain, ws: &mut ChainWorkspace, out: &mut [Peak; MAX_DOFS]) {
    ws.poly.build(chain);
    let x0 = static_response(chain);
    let mut maxima = [(0.0, 0.0); MAX_PEAK_DEGREE];
    for j in 0..chain.n {
        let count = local_maxima(chain, ws, j, |_| false, &mut maxima);
        let mut peak = Peak {
            amplitude: x0[j],
            frequency: None,
            count: count as u32,
        };
        for &(w, value) in &maxima[..count] {
            if value > peak.amplitude {
                peak.amplitude = value;
                peak.frequency = Some(w);
            }
        }
        out[j] = peak;
    }
}

fn undamped(chain: &Chain, ws: &mut ChainWorkspace, out: &mut [Peak; MAX_DOFS]) {
    let n = chain.n;
    let mut wn = [0.0; MAX_DOFS];
    if !natural_frequencies(chain, ws, true, &mut wn) {
        return;
    }
    let f = chain.driven();
    // Whether mode r has a node at mass i.
    let mut node = [[false; MAX_DOFS]; MAX_DOFS];
    for r in 0..n {
        let v = ws.vectors.col(r);
        let largest = (0..n).map(|i| v[i].abs()).fold(0.0, f64::max);
        for i in 0..n {
            node[r][i] = v[i].abs() <= 1e-10 * largest;
        }
    }
    ws.poly.build(chain);
    let mut maxima = [(0.0, 0.0); MAX_PEAK_DEGREE];
    for j in 0..n {
        let poles = (0..n)
            .filter(|&r| r == 0 || !(node[r][j] || node[r][f]))
            .count();
        let near_pole = |w: f64| wn[..n].iter().any(|&p| (w - p).abs() <= 1e-9 * p);
        let finite = local_maxima(chain, ws, j, near_pole, &mut maxima);
        out[j] = Peak {
            amplitude: f64::INFINITY,
            frequency: Some(wn[0]),
            count: (poles + finite) as u32,
        };
    }
}
