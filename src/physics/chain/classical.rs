//! Chains whose damping is given per mode (classical damping): the same
//! damping ratio in every mode (`damping = "modal"`), or Rayleigh's
//! C = αM + βK, whose mode r has ζ_r = α/(2ω_r) + βω_r/2.
//!
//! Classical damping keeps the undamped mode shapes φ_r (mass-normalised,
//! φ_rᵀ M φ_r = 1), so the chain falls apart into n oscillators
//! d_r(w) = ω_r² − w² + 2iζ_r ω_r w, and the unit-drive steady state is the
//! modal sum
//!
//! ```text
//! force on mass f:  X̂_j(w) = Σ_r φ_jr φ_fr / d_r(w)
//! moving ground:    X̂_j(w) = Σ_r φ_jr Γ̂_r (ω_r² + 2iζ_r ω_r w) / d_r(w),   Γ̂_r = φ_rᵀ M ι
//! ```
//!
//! For the ground the damping acts on the motion relative to the ground, as
//! structural engineers write it (M ÿ + C ẏ + K y = −M ι ü_g, y = x − ι u),
//! and Σ_r φ_jr Γ̂_r = 1 turns X̂ = 1 + w² Σ φ_jr Γ̂_r / d_r into the form
//! above, which does not cancel at high frequency. Rayleigh damping with
//! α = 0 is the dashpot chain c_i = β k_i, which the tests use.
//!
//! The peaks are the local maxima of |X̂_j|: bracketed searches wherever the
//! slope changes sign on a grid that resolves every mode and every
//! antiresonance, and Newton from each damped frequency, each evaluated by
//! the modal sum. (The roots of the peak polynomial N'D − ND' built from
//! the modal factors are no help: the numerator's coefficients cancel to
//! rounding between distant masses, and their companion matrix cost two
//! thirds of the search.)
//!
//! One mass, or a chain without damping, is a dashpot chain
//! ([`Classical::as_dashpots`]) and takes its exact paths.

use faer::c64;

use super::modes::{block_frequencies, classical_modes, natural_frequencies};
use super::peaks::{Evaluate, peaks_from};
use super::solve::polar;
use super::{Chain, ChainWorkspace, Excitation, MAX_DOFS, Modes, Peaks, ResponseRows};

/// Damping given per mode instead of by dashpots.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum ModalDamping {
    /// Every mode has the damping ratio `zeta`: C = M Φ diag(2ζω_r) Φᵀ M.
    Modal {
        /// The damping ratio of every mode, ≥ 0.
        zeta: f64,
    },
    /// C = αM + βK.
    Rayleigh {
        /// The mass-proportional coefficient α, 1/s, ≥ 0.
        alpha: f64,
        /// The stiffness-proportional coefficient β, s, ≥ 0.
        beta: f64,
    },
}

impl ModalDamping {
    /// The damping ratio of a mode of natural frequency `wn` (rad/s).
    pub fn zeta(&self, wn: f64) -> f64 {
        match *self {
            ModalDamping::Modal { zeta } => zeta,
            ModalDamping::Rayleigh { alpha, beta } => alpha / (2.0 * wn) + beta * wn / 2.0,
        }
    }
}

/// The smallest |X̂_j| of a local maximum, relative to the magnitudes of
/// the modal sum's terms: below it the sum's rounding (~1e-16 of them) is
/// within 1e-5 of the value, and a maximum there may be one of rounding
/// (far above every mode, where the terms cancel).
const RESOLVED: f64 = 1e-11;

/// Points of a window around a mode or an antiresonance, and its half-width
/// in units of its decay rate.
const WINDOW_POINTS: usize = 25;
const ZERO_POINTS: usize = 9;
const WINDOW_WIDTHS: f64 = 10.0;
/// Points per decade of the logarithmic grid, and how far it reaches beyond
/// the first and last modes (a factor).
const PER_DECADE: f64 = 48.0;
/// Points between two consecutive frequencies of the windows.
const GAP_POINTS: usize = 8;
const REACH: f64 = 10.0;

/// A classically damped chain, its undamped modes solved.
#[derive(Clone, Copy, Debug)]
pub struct Classical {
    /// The undamped chain: masses, springs, excitation and drive.
    chain: Chain,
    damping: ModalDamping,
    wn: [f64; MAX_DOFS],
    zeta: [f64; MAX_DOFS],
    /// a[j][r] = φ_jr φ_fr (force on f) or φ_jr Γ̂_r (moving ground).
    a: [[f64; MAX_DOFS]; MAX_DOFS],
    /// phi[r][j]: mode r at mass j, mass-normalised.
    phi: [[f64; MAX_DOFS]; MAX_DOFS],
    /// Whether faer's eigensolver converged (else every figure is NaN).
    ok: bool,
}

impl Classical {
    /// The chain of masses `m` and springs `k` with `damping`, driven as
    /// `excitation` with amplitude `drive` (f0 or u0); its undamped modes
    /// are solved in `ws`.
    ///
    /// # Panics
    /// As [`Chain::new`].
    pub fn new(
        m: &[f64],
        k: &[f64],
        damping: ModalDamping,
        excitation: Excitation,
        drive: f64,
        ws: &mut ChainWorkspace,
    ) -> Classical {
        let n = m.len();
        let chain = Chain::new(m, k, &[0.0; MAX_DOFS][..n], excitation, drive);
        let mut out = Classical {
            chain,
            damping,
            wn: [f64::NAN; MAX_DOFS],
            zeta: [f64::NAN; MAX_DOFS],
            a: [[f64::NAN; MAX_DOFS]; MAX_DOFS],
            phi: [[f64::NAN; MAX_DOFS]; MAX_DOFS],
            ok: false,
        };
        out.ok = natural_frequencies(&chain, ws, true, &mut out.wn);
        if !out.ok {
            return out;
        }
        let mut phi = [[0.0; MAX_DOFS]; MAX_DOFS];
        for r in 0..n {
            for j in 0..n {
                phi[r][j] = ws.vectors[(j, r)] / m[j].sqrt();
            }
            out.zeta[r] = damping.zeta(out.wn[r]);
        }
        out.phi = phi;
        for r in 0..n {
            let b = match excitation {
                Excitation::Force { mass } => phi[r][mass - 1],
                Excitation::Base => (0..n).map(|i| m[i] * phi[r][i]).sum(),
            };
            for j in 0..n {
                out.a[j][r] = phi[r][j] * b;
            }
        }
        out
    }

    /// The undamped chain (its dampers zero): masses, springs, excitation,
    /// drive; its mode shapes are this chain's.
    pub fn undamped(&self) -> &Chain {
        &self.chain
    }

    /// The damping.
    pub fn damping(&self) -> ModalDamping {
        self.damping
    }

    /// Mode r's damping ratio ζ_r (r 0-based, by ascending natural frequency).
    pub fn zeta(&self) -> &[f64] {
        &self.zeta[..self.chain.n]
    }

    /// The dashpot chain this one is, when it is one: one mass (its damper
    /// 2ζ√(km) for modal damping, αm + βk for Rayleigh's, both tied to the
    /// ground), or no damping at all. `None` otherwise.
    pub fn as_dashpots(&self) -> Option<Chain> {
        let ch = &self.chain;
        let undamped = match self.damping {
            ModalDamping::Modal { zeta } => zeta == 0.0,
            ModalDamping::Rayleigh { alpha, beta } => alpha == 0.0 && beta == 0.0,
        };
        if undamped {
            return Some(*ch);
        }
        if ch.n != 1 {
            return None;
        }
        let (m, k) = (ch.m[0], ch.k[0]);
        let c = match self.damping {
            ModalDamping::Modal { zeta } => 2.0 * zeta * (k * m).sqrt(),
            ModalDamping::Rayleigh { alpha, beta } => alpha * m + beta * k,
        };
        Some(Chain::new(&[m], &[k], &[c], ch.excitation, ch.drive))
    }

    /// The damping matrix C into `out` (n × n, row-major): αM + βK for
    /// Rayleigh's damping, M Φ diag(2ζω_r) Φᵀ M for the modal one.
    pub fn damping_matrix(&self, out: &mut [f64]) {
        let ch = &self.chain;
        let n = ch.n;
        out[..n * n].fill(0.0);
        match self.damping {
            ModalDamping::Rayleigh { alpha, beta } => {
                for j in 0..n {
                    out[j * n + j] = alpha * ch.m[j] + beta * ch.k_diag(j);
                    if j + 1 < n {
                        out[j * n + j + 1] = -beta * ch.k[j + 1];
                        out[(j + 1) * n + j] = -beta * ch.k[j + 1];
                    }
                }
            }
            ModalDamping::Modal { .. } => {
                for j in 0..n {
                    for l in 0..n {
                        let sum: f64 = (0..n)
                            .map(|r| {
                                self.phi[r][j] * self.phi[r][l] * 2.0 * self.zeta[r] * self.wn[r]
                            })
                            .sum();
                        out[j * n + l] = ch.m[j] * ch.m[l] * sum;
                    }
                }
            }
        }
    }

    /// The natural frequencies and the damped modes (ζ_r, wd_r, class);
    /// `tol` is the critical-damping tolerance on |ζ − 1|.
    pub fn modes(&self, tol: f64) -> Modes {
        let n = self.chain.n;
        classical_modes(&self.wn[..n], &self.zeta[..n], tol)
    }

    /// Mode r's damped frequency ω_r √(1 − ζ_r²), when it is underdamped.
    fn damped_frequency(&self, r: usize) -> Option<f64> {
        let z = self.zeta[r];
        (z < 1.0).then(|| self.wn[r] * ((1.0 - z) * (1.0 + z)).sqrt())
    }

    /// The modal factor of mode r at w: n_r(w)/d_r(w) (see the module doc),
    /// with n_r = 1 under a force.
    #[inline(always)]
    fn factor(&self, r: usize, w: f64) -> c64 {
        let (wn, z) = (self.wn[r], self.zeta[r]);
        let d = c64::new(wn * wn - w * w, 2.0 * z * wn * w);
        let num = match self.chain.excitation {
            Excitation::Force { .. } => c64::new(1.0, 0.0),
            Excitation::Base => c64::new(wn * wn, 2.0 * z * wn * w),
        };
        num / d
    }

    /// Σ_r |a_jr n_r(w) / d_r(w)|: the magnitudes of the modal sum's terms
    /// of X̂_j(w), which bound its rounding.
    fn term_bound(&self, j: usize, w: f64) -> f64 {
        (0..self.chain.n)
            .map(|r| self.a[j][r].abs() * self.factor(r, w).norm())
            .sum()
    }

    /// X̂_j(w) of every mass for the unit drive, into `x[..n]`.
    pub fn unit_response(&self, w: f64, x: &mut [c64]) {
        let n = self.chain.n;
        let mut t = [c64::new(0.0, 0.0); MAX_DOFS];
        for r in 0..n {
            t[r] = if self.ok {
                self.factor(r, w)
            } else {
                c64::new(f64::NAN, f64::NAN)
            };
        }
        for j in 0..n {
            let mut s = c64::new(0.0, 0.0);
            for r in 0..n {
                s += t[r] * self.a[j][r];
            }
            x[j] = s;
        }
    }

    /// The steady state at every forcing frequency of `wf`, into `out`
    /// (mass-major, as [`Chain::response_rows`]). O(n²) per row.
    ///
    /// # Panics
    /// As [`Chain::response_rows`].
    pub fn response_rows(&self, wf: &[f64], out: &mut ResponseRows<'_>) {
        let n = self.chain.n;
        let rows = wf.len();
        assert!(out.stride >= rows, "stride {} < {rows} rows", out.stride);
        let need = (n - 1) * out.stride + rows;
        assert!(out.amplitude.len() >= need && out.phase.len() >= need);
        let base = self.chain.excitation == Excitation::Base;
        let drive = self.chain.drive.abs();
        let mut x = [c64::new(0.0, 0.0); MAX_DOFS];
        for (row, &w) in wf.iter().enumerate() {
            self.unit_response(w, &mut x);
            for j in 0..n {
                let at = j * out.stride + row;
                let (amplitude, phase, unit) = polar(x[j].re, x[j].im, drive);
                out.amplitude[at] = amplitude;
                out.phase[at] = phase;
                if base && let Some(t) = out.transmissibility.as_deref_mut() {
                    t[at] = unit;
                }
                if let Some((re, im)) = out.unit.as_mut() {
                    re[at] = x[j].re;
                    im[at] = x[j].im;
                }
            }
        }
    }

    /// The exact peaks of every mass (see the module doc); every local
    /// maximum is then in `ws` for [`super::local_maxima`].
    pub fn peaks(&self, ws: &mut ChainWorkspace) -> Peaks {
        let n = self.chain.n;
        let mut probe = ModalProbe {
            of: self,
            t: [[c64::new(0.0, 0.0); 3]; MAX_DOFS],
        };
        let mut x0 = [c64::new(0.0, 0.0); MAX_DOFS];
        self.unit_response(0.0, &mut x0);
        let x0 = x0.map(|x| x.norm());
        let mut grid = std::mem::take(&mut ws.grid);
        grid.clear();
        self.grid(ws, &mut grid);
        // Newton from each damped frequency (ω_r for an overdamped mode).
        let mut starts = [0.0; MAX_DOFS];
        for (r, s) in starts[..n].iter_mut().enumerate() {
            *s = self.damped_frequency(r).unwrap_or(self.wn[r]).powi(2);
        }
        let peaks = peaks_from(
            &self.chain,
            &mut probe,
            ws,
            &grid,
            &starts[..n],
            (&x0[..n], |j: usize, w: f64, value: f64| {
                value >= RESOLVED * self.term_bound(j, w)
            }),
        );
        ws.grid = grid;
        peaks
    }

    /// The scan's frequencies, ascending: a window around each underdamped
    /// mode and around each antiresonance, and a logarithmic grid from a
    /// tenth of the first mode to ten times the last. The antiresonances of
    /// mass j under a drive at mass f are, undamped, the natural frequencies
    /// of the masses before min(j, f) and of those after max(j, f), each
    /// block with the rest of the chain held still (the zeros of the minors
    /// X̂_j is made of): the windows of every such block, with the width the
    /// damping gives there.
    fn grid(&self, ws: &mut ChainWorkspace, grid: &mut Vec<f64>) {
        let n = self.chain.n;
        let window = |grid: &mut Vec<f64>, center: f64, width: f64, points: usize| {
            let theta = WINDOW_WIDTHS.atan();
            for p in 0..points {
                let t = -theta + 2.0 * theta * p as f64 / (points - 1) as f64;
                grid.push(center + width * t.tan());
            }
        };
        for r in 0..n {
            if let Some(wd) = self.damped_frequency(r) {
                window(grid, wd, self.zeta[r] * self.wn[r], WINDOW_POINTS);
            }
        }
        let mut zeros = [0.0; MAX_DOFS];
        let blocks = (1..n).map(|a| 0..a).chain((1..n).map(|b| b..n));
        for block in blocks {
            let len = block.len();
            if !block_frequencies(&self.chain, block, ws, false, &mut zeros) {
                continue;
            }
            for &w in &zeros[..len] {
                let z = self.damping.zeta(w);
                if z < 1.0 {
                    window(grid, w, z * w, ZERO_POINTS);
                }
            }
        }
        // Between consecutive modes and antiresonances, GAP_POINTS more:
        // the broad maxima and minima that distant poles and zeros make.
        let critical = grid.len();
        grid.sort_unstable_by(f64::total_cmp);
        for i in 1..critical {
            let (a, b) = (grid[i - 1], grid[i]);
            if a > 0.0 && b > a * (1.0 + 1e-3) {
                for p in 1..GAP_POINTS {
                    grid.push(a * (b / a).powf(p as f64 / GAP_POINTS as f64));
                }
            }
        }
        let (lo, hi) = (self.wn[0] / REACH, self.wn[n - 1] * REACH);
        let steps = ((hi / lo).log10() * PER_DECADE).ceil().max(1.0) as usize;
        for p in 0..=steps {
            grid.push(lo * (hi / lo).powf(p as f64 / steps as f64));
        }
        grid.retain(|w| *w > 0.0 && w.is_finite());
        grid.sort_unstable_by(f64::total_cmp);
        grid.dedup();
    }
}

/// X̂, X̂' and X̂'' by the modal sum, for the peak search: an evaluation
/// forms each mode's factor and its derivatives (O(n)), and the values of
/// one mass are its sum over the modes (O(n)), so that a Newton iteration on
/// one mass costs O(n) and a scan of every mass O(n²).
struct ModalProbe<'a> {
    of: &'a Classical,
    /// Mode r's factor n_r/d_r and its first two derivatives in w.
    t: [[c64; 3]; MAX_DOFS],
}

impl Evaluate for ModalProbe<'_> {
    fn eval(&mut self, _chain: &Chain, w: f64, _second: bool) -> bool {
        let of = self.of;
        let base = of.chain.excitation == Excitation::Base;
        for r in 0..of.chain.n {
            let (wn, z) = (of.wn[r], of.zeta[r]);
            // d = ω² − w² + 2iζωw, d' = −2w + 2iζω, d'' = −2.
            let d = c64::new(wn * wn - w * w, 2.0 * z * wn * w);
            if d.re == 0.0 && d.im == 0.0 {
                return false;
            }
            let dd = c64::new(-2.0 * w, 2.0 * z * wn);
            let h = c64::new(1.0, 0.0) / d;
            let h1 = -dd * h * h;
            let h2 = (dd * dd * 2.0 + d * 2.0) * h * h * h;
            self.t[r] = if base {
                // n = ω² + 2iζωw, n' = 2iζω, n'' = 0.
                let (num, num1) = (
                    c64::new(wn * wn, 2.0 * z * wn * w),
                    c64::new(0.0, 2.0 * z * wn),
                );
                [num * h, num1 * h + num * h1, num1 * h1 * 2.0 + num * h2]
            } else {
                [h, h1, h2]
            };
        }
        of.ok
    }

    fn values(&self, j: usize) -> (c64, c64, c64) {
        let of = self.of;
        let zero = c64::new(0.0, 0.0);
        let (mut x, mut dx, mut ddx) = (zero, zero, zero);
        for r in 0..of.chain.n {
            let a = of.a[j][r];
            x += self.t[r][0] * a;
            dx += self.t[r][1] * a;
            ddx += self.t[r][2] * a;
        }
        (x, dx, ddx)
    }
}

#[cfg(test)]
mod tests;
