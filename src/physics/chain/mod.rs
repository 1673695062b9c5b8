//! A chain of n masses (1 ≤ n ≤ [`MAX_DOFS`]) in the frequency domain.
//!
//! Mass i (1-based) is tied to mass i − 1 by a spring k_i and a damper c_i;
//! "mass 0" is the ground. With x the displacements,
//!
//! ```text
//! M x'' + C x' + K x = F(t),   M = diag(m_1 … m_n),
//! K = tridiag(−k_i, k_i + k_{i+1}, −k_{i+1}),   C = tridiag(−c_i, c_i + c_{i+1}, −c_{i+1}),
//! ```
//!
//! with k_{n+1} = c_{n+1} = 0 (the last mass is free). Two excitations
//! ([`Excitation`]):
//!
//! - a force f0 sin(wf t) on one mass f: F = f0 e_f;
//! - the ground moving as u(t) = u0 sin(wf t): the first spring and damper
//!   pull on mass 1 with k_1 u + c_1 u', so in phasors F = (k_1 + i wf c_1) u0 e_1.
//!
//! What the module computes, each in its own file:
//!
//! - `modes`: the undamped natural frequencies (faer's self-adjoint
//!   eigensolver) and, from the 2n poles of the state matrix (faer's general
//!   eigensolver), each mode's damping ratio, damped frequency and class.
//! - [`Chain::response_rows`]: the steady state X = Z(wf)⁻¹ F of the dynamic
//!   stiffness Z(w) = K − w² M + i w C, an O(n) tridiagonal solve per row.
//! - `classical`: the same for damping given per mode ([`ModalDamping`]:
//!   one ratio for every mode, or Rayleigh's αM + βK), by modal sums.
//! - `peaks`: for each mass the exact maximum over wf ≥ 0 of |X_j(wf)|, where
//!   it is, and how many local maxima there are, from the real roots of a
//!   polynomial (faer's eigensolver on its companion matrix), polished by Newton.
//!
//! Everything here is a plain function of f64 values: no Arrow, no threads,
//! no files. The per-system functions take a [`ChainWorkspace`] that holds the
//! faer matrices and scratch memory, allocated once per thread, so that the
//! per-system work allocates nothing.

// Index loops over the masses read as the equations they implement; a
// negated comparison is how a NaN is turned away with the values it guards.
#![allow(clippy::needless_range_loop, clippy::neg_cmp_op_on_partial_ord)]

mod classical;
mod isolate;
mod modes;
mod peaks;
mod poly;
mod quartic;
mod solve;
#[cfg(test)]
mod tests;

pub use classical::{Classical, ModalDamping};
pub use modes::{Mode, ModeShapes, Modes, mode_shapes, modes};
pub use peaks::{MAX_MAXIMA, Peak, Peaks, local_maxima, peaks, weighted_peak};
pub use solve::ResponseRows;

use faer::dyn_stack::{MemBuffer, StackReq};
use faer::linalg::evd::{self, ComputeEigenvectors};
use faer::{Mat, Par};

/// The largest number of masses in a chain.
pub const MAX_DOFS: usize = 16;

/// The largest degree of the peak polynomial of [`peaks`]: 4n − 1 for n = [`MAX_DOFS`]
/// (4n − 3 for a force; the ground motion's k_1 + i w c_1 adds one, and the
/// weight of [`weighted_peak`] one more).
pub(crate) const MAX_PEAK_DEGREE: usize = 4 * MAX_DOFS - 1;

/// The most scan frequencies a classically damped chain's peak search uses:
/// a window per mode, one per antiresonance of each mass, the log grid.
const GRID_CAPACITY: usize = 8 * (MAX_DOFS * 25 + MAX_DOFS * MAX_DOFS * 9) + 1024;

/// Where the chain is driven.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Excitation {
    /// A force f0 sin(wf t) on mass `mass` (1-based: 1..=n).
    Force {
        /// The forced mass, 1-based.
        mass: usize,
    },
    /// The ground moves as u0 sin(wf t).
    Base,
}

/// One chain: masses, springs, dampers, how it is driven and how hard.
///
/// `drive` is f0 (N) for a force, u0 (m) for the ground motion. Every result
/// scales with |drive|; phases and peak locations do not depend on it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Chain {
    n: usize,
    m: [f64; MAX_DOFS],
    k: [f64; MAX_DOFS],
    c: [f64; MAX_DOFS],
    excitation: Excitation,
    drive: f64,
}

impl Chain {
    /// A chain of `m.len()` masses: mass i (0-based here) is tied to mass i − 1
    /// (the ground for i = 0) by `k[i]` and `c[i]`.
    ///
    /// The grid validates the values (m, k > 0, c ≥ 0, finite); here they are
    /// only checked in debug builds.
    ///
    /// # Panics
    /// When the lengths differ, n is not in 1..=[`MAX_DOFS`], or a forced mass
    /// is not in 1..=n.
    pub fn new(m: &[f64], k: &[f64], c: &[f64], excitation: Excitation, drive: f64) -> Chain {
        let n = m.len();
        assert!(
            (1..=MAX_DOFS).contains(&n) && k.len() == n && c.len() == n,
            "a chain has 1..={MAX_DOFS} masses and as many springs and dampers"
        );
        if let Excitation::Force { mass } = excitation {
            assert!((1..=n).contains(&mass), "forced mass {mass} not in 1..={n}");
        }
        debug_assert!(
            m.iter().chain(k).all(|&x| x > 0.0 && x.is_finite())
                && c.iter().all(|&x| x >= 0.0 && x.is_finite()),
            "m, k > 0 and c >= 0, finite"
        );
        let mut chain = Chain {
            n,
            m: [0.0; MAX_DOFS],
            k: [0.0; MAX_DOFS],
            c: [0.0; MAX_DOFS],
            excitation,
            drive,
        };
        chain.m[..n].copy_from_slice(m);
        chain.k[..n].copy_from_slice(k);
        chain.c[..n].copy_from_slice(c);
        chain
    }

    /// The number of masses n.
    pub fn dofs(&self) -> usize {
        self.n
    }

    /// The masses m_1..m_n, kg.
    pub fn masses(&self) -> &[f64] {
        &self.m[..self.n]
    }

    /// The springs k_1..k_n, N/m (k_i ties mass i to mass i − 1).
    pub fn springs(&self) -> &[f64] {
        &self.k[..self.n]
    }

    /// The dampers c_1..c_n, N·s/m (c_i ties mass i to mass i − 1).
    pub fn dampers(&self) -> &[f64] {
        &self.c[..self.n]
    }

    /// How the chain is driven.
    pub fn excitation(&self) -> Excitation {
        self.excitation
    }

    /// f0 (force) or u0 (ground motion).
    pub fn drive(&self) -> f64 {
        self.drive
    }

    /// The same chain with another drive amplitude.
    pub fn with_drive(&self, drive: f64) -> Chain {
        Chain { drive, ..*self }
    }

    /// Whether every damper is zero: every mode is then undamped.
    pub fn is_undamped(&self) -> bool {
        self.dampers().iter().all(|&c| c == 0.0)
    }

    /// The 0-based index of the mass the excitation acts on (mass 1 for the
    /// ground motion, through k_1 and c_1).
    pub(crate) fn driven(&self) -> usize {
        match self.excitation {
            Excitation::Force { mass } => mass - 1,
            Excitation::Base => 0,
        }
    }

    /// k_i + k_{i+1} (0-based i, k_n = 0): the diagonal of K.
    #[inline(always)]
    pub(crate) fn k_diag(&self, i: usize) -> f64 {
        if i + 1 < self.n {
            self.k[i] + self.k[i + 1]
        } else {
            self.k[i]
        }
    }

    /// c_i + c_{i+1} (0-based i, c_n = 0): the diagonal of C.
    #[inline(always)]
    pub(crate) fn c_diag(&self, i: usize) -> f64 {
        if i + 1 < self.n {
            self.c[i] + self.c[i + 1]
        } else {
            self.c[i]
        }
    }
}

/// Per-thread memory for `modes` and `peaks`: the faer matrices and the
/// scratch stack their eigensolvers need, sized once for [`MAX_DOFS`] masses.
///
/// Create one per thread and pass it to every call: after construction the
/// per-system calls allocate nothing (the faer routines take their temporaries
/// from the [`MemBuffer`], the rest lives in fixed-size arrays).
pub struct ChainWorkspace {
    /// Scratch for the faer eigensolvers.
    pub(crate) buffer: MemBuffer,
    /// The state matrix (2n × 2n) or the companion matrix (d × d), top-left block.
    pub(crate) square: Mat<f64>,
    /// Eigenvectors of the undamped problem (n × n), top-left block.
    pub(crate) vectors: Mat<f64>,
    /// Polynomial scratch of [`peaks`].
    pub(crate) poly: Box<poly::Scratch>,
    /// The maxima [`peaks`] collects per mass (taken while it runs).
    pub(crate) found: Option<Box<peaks::Found>>,
    /// The scan frequencies of a classically damped chain's peak search.
    pub(crate) grid: Vec<f64>,
}

impl std::fmt::Debug for ChainWorkspace {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("ChainWorkspace").finish_non_exhaustive()
    }
}

impl Default for ChainWorkspace {
    fn default() -> Self {
        Self::new()
    }
}

impl ChainWorkspace {
    /// A workspace for chains of up to [`MAX_DOFS`] masses.
    pub fn new() -> ChainWorkspace {
        // The scratch of every size that can be asked for: faer's requirement
        // is not promised to grow with the size, so take the largest of all.
        let mut req = StackReq::EMPTY;
        for dim in 1..=MAX_PEAK_DEGREE.max(2 * MAX_DOFS) {
            req = req.or(evd::evd_scratch::<f64>(
                dim,
                ComputeEigenvectors::No,
                ComputeEigenvectors::No,
                Par::Seq,
                Default::default(),
            ));
        }
        for dim in 1..=MAX_DOFS {
            req = req.or(evd::self_adjoint_evd_scratch::<f64>(
                dim,
                ComputeEigenvectors::Yes,
                Par::Seq,
                Default::default(),
            ));
        }
        let side = MAX_PEAK_DEGREE.max(2 * MAX_DOFS);
        ChainWorkspace {
            buffer: MemBuffer::new(req),
            square: Mat::zeros(side, side),
            vectors: Mat::zeros(MAX_DOFS, MAX_DOFS),
            poly: Box::default(),
            found: Some(peaks::found_scratch()),
            grid: Vec::with_capacity(GRID_CAPACITY),
        }
    }
}
