//! Exact resonance peaks of each mass: the maximum over w ≥ 0 of |X_j(w)|,
//! its frequency, and the number of local maxima on w > 0.
//!
//! |X_j(w)|² is a ratio of polynomials in s = w², so its stationary points
//! are the positive real roots of one polynomial, P_j ([`super::poly`]). They
//! are found by Newton's method on 1/|X_j|² through the tridiagonal solve
//! ([`super::solve`]), which is accurate where the polynomial's coefficients
//! are not, started from: for three masses or more, the maxima that the
//! factored form isolates ([`super::isolate`]); else the roots of P_j, when
//! their inclusion disks prove that every stationary point was found
//! ([`poly::certified_positive_roots`]); else also a sampling around each
//! underdamped mode and the stationary points of the undamped X_j. Undamped
//! chains have infinite peaks at the natural frequencies that reach mass j;
//! one forced mass takes the closed forms of [`System`], bit for bit.
//!
//! The derivation, the sources and the proofs are in `docs/chain-peaks.md`.

use faer::c64;

use super::isolate::{Maximum, Model};
use super::modes::natural_frequencies;
use super::solve::{Lu, Probe, unit_rhs};
use super::{Chain, ChainWorkspace, Excitation, MAX_DOFS, MAX_PEAK_DEGREE, Modes, poly};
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

/// A companion root r with |Im r| ≤ this · Re r may be a real root that
/// rounding moved off the axis (a near double root comes out as a complex
/// pair ~sqrt(ε) off it) and starts a Newton iteration; a genuinely complex
/// one that close to the axis makes Newton wander and fail, which costs
/// iterations but never a wrong result.
const NEAR_REAL: f64 = 1e-4;

/// The fewest masses for which the factored form is tried first: for two,
/// the closed-form roots of P_j (degree ≤ 5) are cheaper.
const ISOLATE_FROM: usize = 3;

/// Two maxima closer than this (relative) are one.
const SAME_ROOT: f64 = 1e-7;

/// Samples of g per mode window, and the window's half-width in ζ|λ|.
const WINDOW_POINTS: usize = 25;
const WINDOW_WIDTHS: f64 = 10.0;

/// The most starts of one mass of each kind: roots of Q_j (≤ 2n − 2) and
/// brackets (a maximum and, rarely, a second one per mode window).
const SEEDS: usize = 2 * MAX_DOFS;
const BRACKETS: usize = 4 * MAX_DOFS;

/// The most local maxima collected for one mass before deduplication.
const MAX_FOUND: usize = MAX_PEAK_DEGREE + SEEDS + BRACKETS;

/// The local maxima (w, |X̂_j(w)|) collected for each mass: scratch of the
/// workspace, so that no search initialises its 40 kB.
pub(crate) type Found = [List<(f64, f64), MAX_FOUND>; MAX_DOFS];

/// A fresh [`Found`].
pub(crate) fn found_scratch() -> Box<Found> {
    Box::new([List::new((0.0, 0.0)); MAX_DOFS])
}

/// The exact peaks of every mass of `chain` (see the module doc); `modes`
/// are the chain's own, from `super::modes`. Allocates nothing.
pub fn peaks(chain: &Chain, modes: &Modes, ws: &mut ChainWorkspace) -> Peaks {
    if chain.n > 1 || chain.excitation == Excitation::Base {
        return general(chain, modes, ws);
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

/// [`peaks`] by the general method, whatever n (the tests run it on one mass too).
pub(super) fn general(chain: &Chain, modes: &Modes, ws: &mut ChainWorkspace) -> Peaks {
    general_by(chain, modes, ws, 0, Method::Proven)
}

/// The peaks of the weighted amplitude w^q |X_j| of every mass by the general
/// method, with the starts of `method` (the tests compare the two methods).
pub(super) fn general_by(
    chain: &Chain,
    modes: &Modes,
    ws: &mut ChainWorkspace,
    q: u32,
    method: Method,
) -> Peaks {
    let n = chain.n;
    let mut out = Peaks {
        n,
        peaks: [NO_PEAK; MAX_DOFS],
    };
    search(chain, modes, ws, (Weight(q), method), 0..n, &mut out.peaks);
    out
}

/// Which starts of the damped search run (module doc).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(super) enum Method {
    /// The roots of P_j; the other two sources only for the masses where the
    /// roots do not prove that Newton found every stationary point.
    Proven,
    /// All three sources for every mass (the tests' reference).
    #[cfg(test)]
    Full,
}

/// The peak over w ≥ 0 of the weighted amplitude w^q·|X_j(w)| of mass `j`
/// (0-based), for an even power `q`: q = 2 is the acceleration amplitude
/// w²|X_j|, in m/s². The same search as [`peaks`] (module doc) on
/// u = w^{2q} |X_j|²; besides its local maxima, the weighted amplitude can
/// have its supremum as w → ∞ (when the dampers let w^q |X_j| tend to a
/// non-zero limit, or grow), and then `amplitude` is that limit (or +inf) and
/// `frequency` is +inf. At w = 0 it is 0, so a positive peak always has a
/// frequency. Allocates nothing.
///
/// # Panics
/// When `q` is odd or `j` is not a mass of the chain.
pub fn weighted_peak(
    chain: &Chain,
    modes: &Modes,
    ws: &mut ChainWorkspace,
    j: usize,
    q: u32,
) -> Peak {
    assert!(q.is_multiple_of(2), "the weight w^q needs an even q");
    assert!(j < chain.n, "no mass {j} in a chain of {}", chain.n);
    let mut out = [NO_PEAK; MAX_DOFS];
    search(
        chain,
        modes,
        ws,
        (Weight(q), Method::Proven),
        j..j + 1,
        &mut out,
    );
    out[j]
}

/// The most local maxima the amplitude of one mass can have over w > 0:
/// 2n − 1 for n masses. |X_j|² is N(s)/D(s) in s = w², D of degree 2n and
/// N of at most 2n − 1 (2n − 2 under a force, 2n − 1 on a moving ground,
/// whose drive k_1 + i·w·c_1 adds one), so its derivative's numerator
/// N'D − ND' has degree at most 4n − 2: at most 4n − 2 stationary points on
/// s > 0. Maxima and minima alternate, and the last is a maximum (|X_j|
/// falls to 0 as w → ∞), so at most 2n − 1 of them are maxima.
pub const MAX_MAXIMA: usize = 2 * MAX_DOFS - 1;

/// Every local maximum (w, |X_j(w)|) of mass `j`'s amplitude on w > 0,
/// ascending in w, into `out`; returns how many (`count` of its [`Peak`]).
/// Valid right after [`peaks`] on `chain` with this workspace (a later
/// search replaces them).
pub fn local_maxima(
    chain: &Chain,
    peaks: &Peaks,
    ws: &ChainWorkspace,
    j: usize,
    out: &mut [(f64, f64); MAX_MAXIMA],
) -> usize {
    let peak = peaks.peaks()[j];
    if chain.n == 1 && chain.excitation != Excitation::Base {
        // The closed form's one maximum, if any (see `peaks`).
        return match peak.frequency {
            Some(w) => {
                out[0] = (w, peak.amplitude);
                1
            }
            None => 0,
        };
    }
    let Some(found) = ws.found.as_ref() else {
        return 0;
    };
    let list = &found[j].items[..found[j].len.min(MAX_MAXIMA)];
    out[..list.len()].copy_from_slice(list);
    list.len()
}

/// The power q of the weight w^q of the amplitude whose peaks are searched.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
struct Weight(u32);

impl Weight {
    const NONE: Weight = Weight(0);

    /// The weighted amplitude w^q |X̂| from |X̂|.
    fn apply(self, w: f64, magnitude: f64) -> f64 {
        if self.0 == 0 {
            magnitude
        } else {
            w.powi(self.0 as i32) * magnitude
        }
    }

    /// (g̃, g̃'): the slope and curvature of u = w^{2q}|X̂|², divided by
    /// w^{2q} (which changes neither the stationary points nor the signs),
    /// from u₀ = |X̂|² and its g, g'.
    fn slopes(self, w: f64, u0: f64, g: f64, curv: f64) -> (f64, f64) {
        if self.0 == 0 {
            return (g, curv);
        }
        let q2 = 2.0 * self.0 as f64;
        (
            q2 * u0 / w + g,
            q2 * (q2 - 1.0) * u0 / (w * w) + 2.0 * q2 * g / w + curv,
        )
    }
}

/// The peaks of the masses `masses` of the weighted amplitude into `out`.
fn search(
    chain: &Chain,
    modes: &Modes,
    ws: &mut ChainWorkspace,
    (weight, method): (Weight, Method),
    masses: std::ops::Range<usize>,
    out: &mut [Peak; MAX_DOFS],
) {
    if chain.is_undamped() {
        undamped(chain, ws, weight, masses.clone(), out);
    } else {
        damped(chain, modes, ws, (weight, method), masses.clone(), out);
    }
    for p in &mut out[masses] {
        p.amplitude = driven(chain, p.amplitude);
    }
}

/// The peak of the actual drive from the unit drive's: as for one mass,
/// nothing moves without a drive, even at resonance.
fn driven(chain: &Chain, unit: f64) -> f64 {
    let drive = chain.drive.abs();
    if drive == 0.0 { 0.0 } else { drive * unit }
}

/// X̂_j(w), X̂_j'(w) and X̂_j''(w) of the unit drive at one w, however they
/// are computed: by the tridiagonal solve ([`Probe`]) or, for classical
/// damping, by the modal sum (`super::classical`).
pub(super) trait Evaluate {
    /// Evaluates at w (X̂'' only when `second`); false (and the values
    /// undefined) where the response is singular.
    fn eval(&mut self, chain: &Chain, w: f64, second: bool) -> bool;
    /// (X̂_j, X̂_j', X̂_j'') of mass `j` (0-based) from the last evaluation.
    fn values(&self, j: usize) -> (c64, c64, c64);
}

impl Evaluate for Probe {
    #[inline]
    fn eval(&mut self, chain: &Chain, w: f64, second: bool) -> bool {
        Probe::eval(self, chain, w, second)
    }

    #[inline]
    fn values(&self, j: usize) -> (c64, c64, c64) {
        (self.x[j], self.dx[j], self.ddx[j])
    }
}

/// |z| as the response rows compute it.
#[inline]
fn magnitude(z: c64) -> f64 {
    (z.re * z.re + z.im * z.im).sqrt()
}

/// |X̂_j| and the weighted g̃, g̃' ([`Weight::slopes`]) at w (`None` where Z
/// is singular).
fn at(
    chain: &Chain,
    probe: &mut impl Evaluate,
    weight: Weight,
    j: usize,
    w: f64,
) -> Option<(f64, f64, f64)> {
    if !probe.eval(chain, w, true) {
        return None;
    }
    let (x, dx, ddx) = probe.values(j);
    let (g, curv) = weight.slopes(w, x.norm_sqr(), slope(x, dx), curvature(x, dx, ddx));
    Some((magnitude(x), g, curv))
}

/// g(w) = d|X_j|²/dw.
fn slope(x: c64, dx: c64) -> f64 {
    2.0 * (x.conj() * dx).re
}

/// g'(w) = d²|X_j|²/dw².
fn curvature(x: c64, dx: c64, ddx: c64) -> f64 {
    2.0 * dx.norm_sqr() + 2.0 * (x.conj() * ddx).re
}

/// The Newton step towards a stationary point of u = |X̂_j|² in some
/// variable t, from u, u_t and u_tt: Newton on d(1/u)/dt = 0, not on
/// du/dt = 0. Near a resonance u is close to a Lorentzian A / (1 + (t − t0)²/γ²),
/// whose reciprocal is a parabola, so this step lands on the peak from
/// anywhere in the window, where Newton on du/dt converges only within about
/// γ/√3 of it. The stationary points are the same (u > 0).
#[inline]
fn reciprocal_step(u: f64, ut: f64, utt: f64) -> f64 {
    ut * u / (2.0 * ut * ut - utt * u)
}

/// A stationary point of |X_j|² reached by Newton in s from s0 = w0²:
/// (w, |X̂_j(w)|, whether a local maximum).
fn newton(
    chain: &Chain,
    probe: &mut impl Evaluate,
    weight: Weight,
    j: usize,
    s0: f64,
) -> Option<(f64, f64, bool)> {
    let mut s = s0;
    for _ in 0..MAX_ITERATIONS {
        let w = s.sqrt();
        let (x, g, curv) = at(chain, probe, weight, j, w)?;
        // Newton on d(1/u)/ds = 0, u = |X̂_j|² (see `reciprocal_step`), in s.
        // Kept within [−s/2, s] so that s stays positive and a far start
        // cannot jump across the axis.
        let u = x * x;
        let (us, uss) = (g / (2.0 * w), (curv * w - g) / (4.0 * w * w * w));
        let step = reciprocal_step(u, us, uss).clamp(-0.5 * s, s);
        if !step.is_finite() {
            return None;
        }
        if step.abs() <= 1e-13 * s {
            // Converged: report the point just evaluated (the next step is
            // below its rounding), so that |X̂_j(w)| is the value at w.
            return Some((w, weight.apply(w, x), curv < 0.0));
        }
        s += step;
    }
    None
}

/// The maximum of |X_j| in (lo, hi), where g(lo) > 0 ≥ g(hi): Newton in w,
/// bisecting whenever its step would leave the bracket. (w, |X̂_j(w)|).
fn bracketed(
    chain: &Chain,
    probe: &mut impl Evaluate,
    weight: Weight,
    j: usize,
    mut lo: f64,
    mut hi: f64,
) -> Option<(f64, f64)> {
    let mut w = 0.5 * (lo + hi);
    for _ in 0..4 * MAX_ITERATIONS {
        let (x, g, curv) = at(chain, probe, weight, j, w)?;
        if g > 0.0 {
            lo = w;
        } else {
            hi = w;
        }
        let newton = w + reciprocal_step(x * x, g, curv);
        let next = if newton > lo && newton < hi {
            newton
        } else {
            0.5 * (lo + hi)
        };
        // Converged when Newton's own step is below rounding, wherever it
        // points: at the maximum the computed g has a random sign, so one of
        // the ends sits on it and the step would otherwise be replaced by
        // bisections that creep up to it.
        if g == 0.0 || (newton - w).abs() <= 1e-13 * w || hi - lo <= 1e-15 * w {
            return Some((w, weight.apply(w, x)));
        }
        w = next;
    }
    None
}

/// The unit static response |X̂_j(0)| of every mass.
fn static_response(chain: &Chain) -> [f64; MAX_DOFS] {
    let mut x = [c64::new(0.0, 0.0); MAX_DOFS];
    unit_rhs(chain, 0.0, &mut x);
    Lu::new(chain, 0.0).solve(&mut x[..chain.n]);
    x.map(magnitude)
}

/// Up to N values of f64 (or pairs), without allocation.
#[derive(Clone, Copy)]
pub(crate) struct List<T: Copy, const N: usize> {
    items: [T; N],
    len: usize,
}

impl<T: Copy, const N: usize> List<T, N> {
    pub(crate) fn new(fill: T) -> Self {
        List {
            items: [fill; N],
            len: 0,
        }
    }

    fn push(&mut self, x: T) {
        if self.len < N {
            self.items[self.len] = x;
            self.len += 1;
        }
    }

    fn as_slice(&self) -> &[T] {
        &self.items[..self.len]
    }
}

/// The positive, (nearly) real roots of `ws.poly.p`, in s = w², to `out`.
/// `None` when no eigensolver converged on the companion matrix.
fn positive_roots(ws: &mut ChainWorkspace, mut out: impl FnMut(f64)) -> Option<()> {
    let roots = poly::roots(ws)?;
    each_positive(ws, roots, &mut out);
    Some(())
}

/// The positive, (nearly) real ones of the first `roots` roots in `ws.poly`,
/// in s = w², to `out`.
fn each_positive(ws: &ChainWorkspace, roots: usize, out: &mut impl FnMut(f64)) {
    for r in 0..roots {
        let (re, im) = (ws.poly.roots_re[r], ws.poly.roots_im[r]);
        if re > 0.0 && im.abs() <= NEAR_REAL * re {
            out(re * ws.poly.w2);
        }
    }
}

/// The brackets of maxima of every mass in the window of each underdamped
/// mode (module doc, source 2).
fn mode_windows(
    chain: &Chain,
    modes: &Modes,
    probe: &mut impl Evaluate,
    weight: Weight,
    masses: &[usize],
    brackets: &mut [List<(f64, f64), BRACKETS>; MAX_DOFS],
) {
    let theta = WINDOW_WIDTHS.atan();
    for mode in modes.modes() {
        let Some(wd) = mode.wd else { continue };
        let width = mode.zeta * mode.magnitude;
        if !(width > 0.0 && wd > 0.0) {
            continue;
        }
        let mut prev = [(0.0, 0.0); MAX_DOFS];
        let mut have_prev = false;
        for k in 0..WINDOW_POINTS {
            let t = -theta + 2.0 * theta * k as f64 / (WINDOW_POINTS - 1) as f64;
            let w = wd + width * t.tan();
            // The slope needs no X̂''.
            if w <= 0.0 || !probe.eval(chain, w, false) {
                have_prev = false;
                continue;
            }
            for &j in masses {
                let (x, dx, _) = probe.values(j);
                // Only the sign of g̃ matters, and it needs no g'.
                let (g, _) = weight.slopes(w, x.norm_sqr(), slope(x, dx), 0.0);
                if have_prev && prev[j].1 > 0.0 && g <= 0.0 {
                    brackets[j].push((prev[j].0, w));
                }
                prev[j] = (w, g);
            }
            have_prev = true;
        }
    }
}

/// Distinct maxima (ascending in w) of the `found` (w, value) ones: points
/// within [`SAME_ROOT`] of the first of their group are one, and it keeps the
/// largest value (and its w) of the group, which is the better converged
/// start on a peak narrower than that.
fn distinct(found: &mut [(f64, f64)]) -> usize {
    found.sort_by(|a, b| a.0.total_cmp(&b.0));
    let mut count = 0;
    let mut first = 0.0;
    for i in 0..found.len() {
        if count > 0 && found[i].0 - first <= SAME_ROOT * found[i].0 {
            if found[i].1 > found[count - 1].1 {
                found[count - 1] = found[i];
            }
            continue;
        }
        first = found[i].0;
        found[count] = found[i];
        count += 1;
    }
    count
}

fn damped(
    chain: &Chain,
    modes: &Modes,
    ws: &mut ChainWorkspace,
    (weight, method): (Weight, Method),
    masses: std::ops::Range<usize>,
    out: &mut [Peak; MAX_DOFS],
) {
    let mut probe = Probe::new(chain);
    // Taken out of the workspace for the search (which lends the rest of it
    // to the root finder), and put back at the end.
    let mut found = ws.found.take().unwrap_or_else(found_scratch);
    for list in &mut found[masses.clone()] {
        list.len = 0;
    }
    // The masses whose stationary points are not proven all found.
    let mut open = List::<usize, MAX_DOFS>::new(0);
    let mut failed = [false; MAX_DOFS];
    ws.poly.build(chain, false);
    for j in masses.clone() {
        if method == Method::Proven
            && chain.n >= ISOLATE_FROM
            && isolated(chain, modes, ws, &mut probe, weight, j, &mut found[j])
        {
            continue;
        }
        ws.poly.peak_polynomial(chain, j, weight.0);
        // Every stationary point Newton reaches, maxima or not, for the proof.
        let mut stationary = List::<(f64, f64), MAX_FOUND>::new((0.0, 0.0));
        let found = &mut found[j];
        // The closed forms first where they apply, then the QR roots should
        // those prove nothing.
        let mut proven = false;
        for fast in [true, false] {
            let roots = if fast {
                poly::fast_roots(ws)
            } else {
                poly::roots(ws).map(|r| (r, false))
            };
            let Some((roots, closed)) = roots else {
                failed[j] = true; // NaN: no eigensolver converged
                break;
            };
            each_positive(ws, roots, &mut |s: f64| {
                if let Some((w, value, is_max)) = newton(chain, &mut probe, weight, j, s)
                    && value.is_finite()
                {
                    stationary.push((w, value));
                    if is_max {
                        found.push((w, value));
                    }
                }
            });
            let reached = distinct(&mut stationary.items[..stationary.len]);
            stationary.len = reached;
            proven = method == Method::Proven
                && poly::certified_positive_roots(&ws.poly, chain.n) == Some(reached);
            if proven || !closed {
                break;
            }
        }
        if !proven && !failed[j] {
            open.push(j);
        }
    }
    if open.len > 0 {
        // Sources 2 and 3 for the masses left open.
        ws.poly.build(chain, true);
        for &j in open.as_slice() {
            ws.poly.peak_polynomial(chain, j, weight.0);
            let mut seeds = List::<f64, SEEDS>::new(0.0);
            // A failed eigensolver only costs these seeds.
            let _ = positive_roots(ws, |s| seeds.push(s));
            for &s in seeds.as_slice() {
                if let Some((w, value, true)) = newton(chain, &mut probe, weight, j, s)
                    && value.is_finite()
                {
                    found[j].push((w, value));
                }
            }
        }
        let mut brackets = [List::<(f64, f64), BRACKETS>::new((0.0, 0.0)); MAX_DOFS];
        mode_windows(
            chain,
            modes,
            &mut probe,
            weight,
            open.as_slice(),
            &mut brackets,
        );
        for &j in open.as_slice() {
            for &(lo, hi) in brackets[j].as_slice() {
                if let Some(max) = bracketed(chain, &mut probe, weight, j, lo, hi) {
                    found[j].push(max);
                }
            }
        }
    }
    let x0 = static_response(chain);
    for j in masses {
        if failed[j] {
            found[j].len = 0;
            continue;
        }
        let found = &mut found[j];
        let count = distinct(&mut found.items[..found.len]);
        // Kept for [`local_maxima`]: the distinct maxima, ascending in w.
        found.len = count;
        // The weighted amplitude is 0 at w = 0.
        let mut peak = Peak {
            amplitude: weight.apply(0.0, x0[j]),
            frequency: None,
            count: count as u32,
        };
        for &(w, value) in &found.items[..count] {
            if value > peak.amplitude {
                peak.amplitude = value;
                peak.frequency = Some(w);
            }
        }
        if weight != Weight::NONE {
            let limit = high_frequency_limit(chain, j, weight.0);
            if limit > peak.amplitude {
                peak.amplitude = limit;
                peak.frequency = Some(f64::INFINITY);
            }
        }
        out[j] = peak;
    }
    ws.found = Some(found);
}

/// The peaks of every mass of a chain whose response only `probe` evaluates
/// (classical damping, `super::classical`): Newton from each of `starts`
/// (in s = w²) for every mass, and a bracketed search wherever the
/// slope of |X̂_j|² turns from positive to not between two consecutive
/// frequencies of the ascending `grid`. `x0` is the unit static response;
/// a maximum (j, w, |X̂_j|) counts only where `resolved` says the
/// evaluation resolves it from its rounding. The distinct maxima are kept
/// for [`local_maxima`]. Allocates nothing.
pub(super) fn peaks_from(
    chain: &Chain,
    probe: &mut impl Evaluate,
    ws: &mut ChainWorkspace,
    grid: &[f64],
    starts: &[f64],
    (x0, resolved): (&[f64], impl Fn(usize, f64, f64) -> bool),
) -> Peaks {
    let n = chain.n;
    let weight = Weight::NONE;
    let mut found = ws.found.take().unwrap_or_else(found_scratch);
    for list in &mut found[..n] {
        list.len = 0;
    }
    let mut brackets = [List::<(f64, f64), BRACKETS>::new((0.0, 0.0)); MAX_DOFS];
    let mut prev = [0.0; MAX_DOFS];
    let (mut have_prev, mut prev_w) = (false, 0.0);
    for &w in grid {
        if w <= 0.0 || !probe.eval(chain, w, false) {
            have_prev = false;
            continue;
        }
        for j in 0..n {
            let (x, dx, _) = probe.values(j);
            let g = slope(x, dx);
            if have_prev && prev[j] > 0.0 && g <= 0.0 {
                brackets[j].push((prev_w, w));
            }
            prev[j] = g;
        }
        (have_prev, prev_w) = (true, w);
    }
    let mut out = Peaks {
        n,
        peaks: [NO_PEAK; MAX_DOFS],
    };
    for j in 0..n {
        for &s in starts {
            if let Some((w, value, true)) = newton(chain, probe, weight, j, s)
                && value.is_finite()
                && resolved(j, w, value)
            {
                found[j].push((w, value));
            }
        }
        for &(lo, hi) in brackets[j].as_slice() {
            if let Some((w, value)) = bracketed(chain, probe, weight, j, lo, hi)
                && resolved(j, w, value)
            {
                found[j].push((w, value));
            }
        }
        let list = &mut found[j];
        let count = distinct(&mut list.items[..list.len]);
        list.len = count;
        let mut peak = Peak {
            amplitude: x0[j],
            frequency: None,
            count: count as u32,
        };
        for &(w, value) in &list.items[..count] {
            if value > peak.amplitude {
                peak.amplitude = value;
                peak.frequency = Some(w);
            }
        }
        peak.amplitude = driven(chain, peak.amplitude);
        out.peaks[j] = peak;
    }
    ws.found = Some(found);
    out
}

/// The maxima of mass `j` from the factored form of |X_j|² ([`super::isolate`]),
/// after [`poly::Scratch::build`] (whose minors give the zeros),
/// each polished by Newton on the exact response from the model's root and
/// kept only if it stays in its interval and is a maximum there, into
/// `found`. False, and `found` as it was, when the model declines or a polish
/// fails: the search then takes its other sources.
fn isolated(
    chain: &Chain,
    modes: &Modes,
    ws: &mut ChainWorkspace,
    probe: &mut Probe,
    weight: Weight,
    j: usize,
    found: &mut List<(f64, f64), MAX_FOUND>,
) -> bool {
    let n = chain.n;
    if modes.poles != 2 * n {
        return false;
    }
    let mut model = Model::new(weight.0);
    for r in 0..modes.poles {
        if !model.pole(modes.poles_re[r], modes.poles_im[r]) {
            return false;
        }
    }
    // The zeros of N_j (super::poly): its leading and trailing minors' roots
    // and the links' −k_i/c_i between mass j and the drive.
    let (f, base) = (chain.driven(), chain.excitation == Excitation::Base);
    let (a, b) = (j.min(f), j.max(f));
    // An empty block's minor is 1, without roots.
    for (leading, len) in [(true, a), (false, b + 1)] {
        let Some(d) = poly::minor_roots(ws, leading, len) else {
            return false;
        };
        for r in 0..d {
            if !model.zero(ws.poly.roots_re[r], ws.poly.roots_im[r]) {
                return false;
            }
        }
    }
    let links = (a + 1..=b).chain(base.then_some(0));
    for i in links {
        if chain.c[i] > 0.0 && !model.zero(-chain.k[i] / chain.c[i], 0.0) {
            return false;
        }
    }
    let start = found.len;
    let mut polished = true;
    let isolated = model.maxima(|max: Maximum| {
        let slack = 1e-12;
        match newton(chain, probe, weight, j, max.s) {
            Some((w, value, true))
                if value.is_finite()
                    && w * w >= max.s0 * (1.0 - slack)
                    && w * w <= max.s1 * (1.0 + slack) =>
            {
                found.push((w, value))
            }
            _ => polished = false,
        }
    });
    if isolated.is_none() || !polished {
        found.len = start;
        return false;
    }
    true
}

/// The number of maxima of mass `j` when the factored form settles it
/// ([`isolated`]), for the tests' statistics.
#[cfg(test)]
pub(super) fn isolated_count(
    chain: &Chain,
    modes: &Modes,
    ws: &mut ChainWorkspace,
    j: usize,
    q: u32,
) -> Option<usize> {
    let mut probe = Probe::new(chain);
    let mut found = List::new((0.0, 0.0));
    ws.poly.build(chain, false);
    isolated(chain, modes, ws, &mut probe, Weight(q), j, &mut found).then_some(found.len)
}

/// lim w^q |X̂_j(w)| as w → ∞ (+inf when it grows without bound). Between
/// the driven point and mass j every link i transmits k_i + i w c_i, which
/// grows like w c_i (or stays k_i without a damper), and every mass from
/// there to j resists with w² m_i, so X̂_j ~ Π_links (w c_i or k_i) /
/// Π_masses (w² m_i): the exponent of w decides, and its coefficient is the
/// limit when the exponent is 0.
fn high_frequency_limit(chain: &Chain, j: usize, q: u32) -> f64 {
    let (first_link, lo, hi) = match chain.excitation {
        // The ground's link 0 carries the drive to mass 0.
        Excitation::Base => (0, 0, j),
        Excitation::Force { mass } => {
            let (a, b) = (j.min(mass - 1), j.max(mass - 1));
            (a + 1, a, b)
        }
    };
    let mut exponent = q as i64;
    let mut coefficient = 1.0;
    for i in first_link..=hi {
        if chain.c[i] > 0.0 {
            exponent += 1;
            coefficient *= chain.c[i];
        } else {
            coefficient *= chain.k[i];
        }
    }
    for i in lo..=hi {
        exponent -= 2;
        coefficient /= chain.m[i];
    }
    match exponent {
        e if e > 0 => f64::INFINITY,
        0 => coefficient,
        _ => 0.0,
    }
}

fn undamped(
    chain: &Chain,
    ws: &mut ChainWorkspace,
    weight: Weight,
    masses: std::ops::Range<usize>,
    out: &mut [Peak; MAX_DOFS],
) {
    let n = chain.n;
    let mut wn = [0.0; MAX_DOFS];
    if !natural_frequencies(chain, ws, true, &mut wn) {
        return;
    }
    let f = chain.driven();
    // Whether mode r has a node at mass i.
    let mut node = [[false; MAX_DOFS]; MAX_DOFS];
    for (r, node) in node[..n].iter_mut().enumerate() {
        let v = ws.vectors.col(r);
        let largest = (0..n).map(|i| v[i].abs()).fold(0.0, f64::max);
        for (i, node) in node[..n].iter_mut().enumerate() {
            *node = v[i].abs() <= 1e-10 * largest;
        }
    }
    ws.poly.build(chain, false);
    let mut probe = Probe::new(chain);
    let near_pole = |w: f64| wn[..n].iter().any(|&p| (w - p).abs() <= 1e-9 * p);
    for j in masses {
        let poles = (0..n)
            .filter(|&r| r == 0 || !(node[r][j] || node[r][f]))
            .count();
        let mut found = List::<(f64, f64), MAX_FOUND>::new((0.0, 0.0));
        ws.poly.peak_polynomial(chain, j, weight.0);
        let roots = positive_roots(ws, |s| {
            if let Some((w, value, true)) = newton(chain, &mut probe, weight, j, s)
                && !near_pole(w)
                && value.is_finite()
            {
                found.push((w, value));
            }
        });
        if roots.is_none() {
            continue;
        }
        let finite = distinct(&mut found.items[..found.len]);
        out[j] = Peak {
            amplitude: f64::INFINITY,
            frequency: Some(wn[0]),
            count: (poles + finite) as u32,
        };
    }
}
