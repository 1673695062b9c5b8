//! Caches of the peak search's shifts, shared by the searches of many rows.
//!
//! The peak search (see [`Response::peak`]) evaluates its midpoints by
//! shifts by the half-widths `r_d = horizon / 2^(d+1)` of its intervals at
//! depth `d`: the basis's shift depends on the modes and `r_d` only, and the
//! drive's rotation `[sin wf r_d, cos wf r_d]` on `wf` and `r_d` only. A sweep
//! searches every wf of a run with the same modes, and every run with the same
//! wf axis, so [`BasisShifts`] (one per run) and [`DriveShifts`] (one per wf)
//! compute each shift once instead of once per row. So do the values at the
//! horizon, the basis's (per run) and the drive's `(sin wf T, cos wf T)` (per
//! wf). Each value is a function of its key and depth alone, so results do
//! not depend on what was cached. (The undamped drive's shifts depend on wn
//! and wf together, so each search makes its own; see `SearchShifts`.)

use super::MAX_DEPTH;
use super::basis::Modes;
use super::response::half_width;
use crate::physics::sincos::sin_cos;

use std::mem::MaybeUninit;

/// Depths whose shifts are kept: every depth the search can halve at (it
/// stops halving at `MAX_DEPTH`, at most this).
const CACHED_DEPTHS: usize = 64;
const _: () = assert!(MAX_DEPTH as usize <= CACHED_DEPTHS);

/// The depths whose bits are set in `mask`, lowest first.
pub(super) fn depths_of(mut mask: u64) -> impl Iterator<Item = u32> {
    std::iter::from_fn(move || {
        (mask != 0).then(|| {
            let d = mask.trailing_zeros();
            mask &= mask - 1;
            d
        })
    })
}

/// One key's values at the depths `0..CACHED_DEPTHS` of the subdivision,
/// each made by [`Keyed::ensure`] when a search first needs it, and its
/// value at the horizon, made by [`Keyed::at_horizon`]; a new key (see
/// [`Keyed::prepare`]) forgets them all.
#[derive(Clone, Copy)]
struct Keyed<K: Copy + PartialEq, T: Copy> {
    key: Option<K>,
    /// Bit `d` is set once `values[d]` is written.
    known: u64,
    values: [MaybeUninit<T>; CACHED_DEPTHS],
    end: Option<[f64; 2]>,
}

impl<K: Copy + PartialEq, T: Copy> Keyed<K, T> {
    fn new() -> Self {
        Self {
            key: None,
            known: 0,
            // Uninitialised: only entries marked in `known` are read.
            values: [const { MaybeUninit::uninit() }; CACHED_DEPTHS],
            end: None,
        }
    }

    /// Keys the cache to `key`, forgetting every value unless it already is.
    fn prepare(&mut self, key: K) {
        if self.key != Some(key) {
            self.key = Some(key);
            self.known = 0;
            self.end = None;
        }
    }

    /// The value at the horizon, from `make(key)` unless it is known.
    fn at_horizon(&mut self, make: impl FnOnce(&K) -> [f64; 2]) -> [f64; 2] {
        let key = &self.key;
        *self
            .end
            .get_or_insert_with(|| make(key.as_ref().expect("prepared before use")))
    }

    /// Makes the value at each depth `d` whose bit is set in `depths` from
    /// `make(key, d)` unless it is known: one test when all are.
    fn ensure(&mut self, depths: u64, mut make: impl FnMut(&K, u32) -> T) {
        let missing = depths & !self.known;
        if missing == 0 {
            return;
        }
        let key = self.key.as_ref().expect("prepared before use");
        for d in depths_of(missing) {
            self.values[d as usize].write(make(key, d));
        }
        self.known |= depths;
    }

    /// The value at `depth`, which [`Keyed::ensure`] made.
    ///
    /// # Panics
    /// When it did not.
    fn at(&self, depth: u32) -> &T {
        let d = depth as usize;
        assert!(self.known & (1 << d) != 0, "shift at depth {d} made first");
        // SAFETY: bit `d` of `known` is set only just after `values[d]` is
        // written, and cleared for every entry when the key changes.
        unsafe { self.values[d].assume_init_ref() }
    }
}

/// The shifts of one set of modes' basis (the matrices `M` with
/// `b(t + r) = M b(t)`) at the peak search's depths over one horizon, for
/// the searches of every wf of a run (see [`Response::peak_with`](super::Response::peak_with)).
///
/// A search over other modes or another horizon clears it first, so a
/// cache can be passed to any search; it only saves time when consecutive
/// searches share them.
#[derive(Clone, Copy)]
pub struct BasisShifts {
    /// Keyed by the modes and the horizon; the value at the horizon is the
    /// basis there.
    cache: Keyed<(Modes, f64), BasisShift>,
}

/// A basis shift and its decay factors (see [`Modes::shift`]).
pub(super) type BasisShift = ([[f64; 2]; 2], [f64; 2]);

impl BasisShifts {
    /// An empty cache.
    #[must_use]
    pub fn new() -> Self {
        Self {
            cache: Keyed::new(),
        }
    }

    /// Keys the cache to a search of `modes` over `horizon`.
    pub(super) fn prepare(&mut self, modes: &Modes, horizon: f64) {
        self.cache.prepare((*modes, horizon));
    }

    /// The basis at the horizon of the last [`BasisShifts::prepare`]
    /// (see [`Modes::basis`]).
    pub(super) fn at_horizon(&mut self) -> [f64; 2] {
        self.cache
            .at_horizon(|(modes, horizon)| modes.basis(*horizon))
    }

    /// Makes the basis shift at each depth `d` whose bit is set in
    /// `depths`, by `horizon / 2^(d+1)`, for the modes and horizon of the
    /// last [`BasisShifts::prepare`], unless it is known.
    pub(super) fn ensure(&mut self, depths: u64) {
        self.cache.ensure(depths, |(modes, horizon), d| {
            modes.shift(half_width(*horizon, d))
        });
    }

    /// The basis shift at `depth`, which [`BasisShifts::ensure`] made.
    pub(super) fn at(&self, depth: u32) -> &BasisShift {
        self.cache.at(depth)
    }
}

impl Default for BasisShifts {
    fn default() -> Self {
        Self::new()
    }
}

/// The drive's rotations `[sin wf r, cos wf r]` at the peak search's depths
/// over one horizon, for the searches of every run at one wf.
///
/// A search at another wf or over another horizon clears it first (see
/// [`BasisShifts`]).
#[derive(Clone, Copy)]
pub struct DriveShifts {
    /// Keyed by wf and the horizon `T`; the value at the horizon is
    /// `[sin wf T, cos wf T]`.
    cache: Keyed<(f64, f64), [f64; 2]>,
}

impl DriveShifts {
    /// An empty cache.
    #[must_use]
    pub fn new() -> Self {
        Self {
            cache: Keyed::new(),
        }
    }

    /// Keys the cache to a search at `wf` over `horizon`.
    pub(super) fn prepare(&mut self, wf: f64, horizon: f64) {
        self.cache.prepare((wf, horizon));
    }

    /// `[sin wf T, cos wf T]` at the horizon `T` of the last
    /// [`DriveShifts::prepare`].
    pub(super) fn at_horizon(&mut self) -> [f64; 2] {
        self.cache
            .at_horizon(|&(wf, horizon)| sin_cos(wf * horizon).into())
    }

    /// Makes `[sin wf r, cos wf r]` at each depth `d` whose bit is set in
    /// `depths`, `r = horizon / 2^(d+1)`, for the wf and horizon of the last
    /// [`DriveShifts::prepare`], unless it is known.
    pub(super) fn ensure(&mut self, depths: u64) {
        self.cache.ensure(depths, |&(wf, horizon), d| {
            sin_cos(wf * half_width(horizon, d)).into()
        });
    }

    /// The rotation at `depth`, which [`DriveShifts::ensure`] made.
    pub(super) fn at(&self, depth: u32) -> &[f64; 2] {
        self.cache.at(depth)
    }
}

impl Default for DriveShifts {
    fn default() -> Self {
        Self::new()
    }
}
