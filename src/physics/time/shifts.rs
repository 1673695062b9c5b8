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

use std::mem::MaybeUninit;

use super::*;

/// Depths whose shifts are kept: every depth the search can halve at (it
/// stops halving at `MAX_DEPTH`, at most this).
const CACHED_DEPTHS: usize = 64;
const _: () = assert!(MAX_DEPTH as usize <= CACHED_DEPTHS);

/// Values at the depths `0..CACHED_DEPTHS` of the subdivision, each made by
/// [`Table::ensure`] when a search first needs it.
#[derive(Clone, Copy)]
struct Table<T: Copy> {
    /// Bit `d` is set once `values[d]` is written.
    known: u64,
    values: [MaybeUninit<T>; CACHED_DEPTHS],
}

impl<T: Copy> Table<T> {
    fn new() -> Self {
        Self {
            known: 0,
            // Uninitialised: only entries marked in `known` are read.
            values: [const { MaybeUninit::uninit() }; CACHED_DEPTHS],
        }
    }

    /// Makes the value at `depth` (below `CACHED_DEPTHS`) from `make` unless
    /// it is known.
    fn ensure(&mut self, depth: u32, make: impl FnOnce() -> T) {
        let d = depth as usize;
        if self.known & (1 << d) == 0 {
            self.values[d].write(make());
            self.known |= 1 << d;
        }
    }

    /// The value at `depth`, which [`Table::ensure`] made.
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
/// the searches of every wf of a run (see [`Response::peak_with`]).
///
/// A search over other modes or another horizon clears it first, so a
/// cache can be passed to any search; it only saves time when consecutive
/// searches share them.
#[derive(Clone, Copy)]
pub struct BasisShifts {
    key: Option<(Modes, f64)>,
    table: Table<BasisShift>,
    /// The basis at the horizon, once made.
    end: Option<[f64; 2]>,
}

/// A basis shift and its decay factors (see [`Modes::shift`]).
pub(super) type BasisShift = ([[f64; 2]; 2], [f64; 2]);

impl BasisShifts {
    /// An empty cache.
    #[must_use]
    pub fn new() -> Self {
        Self {
            key: None,
            table: Table::new(),
            end: None,
        }
    }

    /// Keys the cache to a search of `modes` over `horizon`.
    pub(super) fn prepare(&mut self, modes: &Modes, horizon: f64) {
        if self.key != Some((*modes, horizon)) {
            self.key = Some((*modes, horizon));
            self.table.known = 0;
            self.end = None;
        }
    }

    /// The basis at the horizon of the last [`BasisShifts::prepare`]
    /// (see [`Modes::basis`]).
    pub(super) fn at_horizon(&mut self) -> [f64; 2] {
        let key = &self.key;
        *self.end.get_or_insert_with(|| {
            let (modes, horizon) = key.as_ref().expect("prepared before use");
            modes.basis(*horizon)
        })
    }

    /// Makes the basis shift at `depth`, by `horizon / 2^(depth+1)`, for
    /// the modes and horizon of the last [`BasisShifts::prepare`], unless it
    /// is known.
    pub(super) fn ensure(&mut self, depth: u32) {
        let key = &self.key;
        self.table.ensure(depth, || {
            let (modes, horizon) = key.as_ref().expect("prepared before use");
            modes.shift(half_width(*horizon, depth))
        });
    }

    /// The basis shift at `depth`, which [`BasisShifts::ensure`] made.
    pub(super) fn at(&self, depth: u32) -> &BasisShift {
        self.table.at(depth)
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
    key: Option<(f64, f64)>,
    table: Table<[f64; 2]>,
    /// `[sin wf T, cos wf T]` at the horizon `T`, once made.
    end: Option<[f64; 2]>,
}

impl DriveShifts {
    /// An empty cache.
    #[must_use]
    pub fn new() -> Self {
        Self {
            key: None,
            table: Table::new(),
            end: None,
        }
    }

    /// Keys the cache to a search at `wf` over `horizon`.
    pub(super) fn prepare(&mut self, wf: f64, horizon: f64) {
        if self.key != Some((wf, horizon)) {
            self.key = Some((wf, horizon));
            self.table.known = 0;
            self.end = None;
        }
    }

    /// `[sin wf T, cos wf T]` at the horizon `T` of the last
    /// [`DriveShifts::prepare`].
    pub(super) fn at_horizon(&mut self) -> [f64; 2] {
        let key = &self.key;
        *self.end.get_or_insert_with(|| {
            let (wf, horizon) = key.expect("prepared before use");
            sin_cos(wf * horizon).into()
        })
    }

    /// Makes `[sin wf r, cos wf r]` at `depth`, `r = horizon / 2^(depth+1)`,
    /// for the wf and horizon of the last [`DriveShifts::prepare`], unless it
    /// is known.
    pub(super) fn ensure(&mut self, depth: u32) {
        let key = &self.key;
        self.table.ensure(depth, || {
            let (wf, horizon) = key.expect("prepared before use");
            sin_cos(wf * half_width(horizon, depth)).into()
        });
    }

    /// The rotation at `depth`, which [`DriveShifts::ensure`] made.
    pub(super) fn at(&self, depth: u32) -> &[f64; 2] {
        self.table.at(depth)
    }
}

impl Default for DriveShifts {
    fn default() -> Self {
        Self::new()
    }
}
