//! The kernel of chain models and of the named views of a chain (the
//! absorber, the quarter car): a run of the wf axis is one chain, whose
//! modes and exact peaks are computed once ([`crate::physics::chain`]), and
//! whose steady state is solved at each forcing frequency of the run.
//!
//! Every column is found by its metric and its mode or mass
//! ([`MetricView::index`]), so a view shows any subset of the chain's
//! columns under its own names, plus the ones derived from the complex
//! amplitudes (amplification, accelerations, link travel and load).
//!
//! The faer workspace and the response scratch are per thread, allocated on
//! a thread's first chunk and reused, so the per-system work allocates
//! nothing.

use std::cell::RefCell;
use std::f64::consts::TAU;

use super::random::RandomKernel;
use crate::columns::{Group, METRICS, Metric, MetricView, ToChain};
use crate::grid::Grid;
use crate::models::chain::{ChainSpec, Damping, Excitation};
use crate::physics::random::Damped;
use crate::table::{Buffer, Chunk};
use faer::c64;

use crate::physics::chain::{
    self, Chain, ChainWorkspace, Classical, MAX_DOFS, ModalDamping, ResponseRows,
};

/// The buffer of each (metric, index) the model shows, at
/// `[metric as usize][index]`: an index is a mode or a mass, (r, j) as
/// r·MAX_DOFS + j for a mode shape, (j, p) as j·2·MAX_DOFS + p for a local
/// peak.
type Slots = Vec<Vec<Option<usize>>>;

/// Evaluates the runs of one chain grid.
#[derive(Clone, Debug)]
pub(crate) struct ChainKernel {
    n: usize,
    excitation: chain::Excitation,
    /// How a row's parameters give the damping.
    damping: Damping,
    system: bool,
    response: bool,
    /// A view's mapping of a row's slow parameters onto the chain's.
    to_chain: Option<ToChain>,
    /// Where each column goes, if shown (see [`Slots`]).
    slots: Slots,
    /// Whether any column needs the exact peaks, the complex amplitudes.
    peaks: bool,
    unit_rows: bool,
    /// Whether the `peaks` group is selected (its columns come with the
    /// system group's peak search).
    local_peaks: bool,
    /// Whether the `modes` group is selected, and the input's influence
    /// vector ι (ones for the ground, the forced mass's unit vector).
    modes: Option<Vec<f64>>,
    /// The `random` group's input, when it is selected.
    random: Option<RandomKernel>,
    /// What each buffer holds.
    pub(crate) buffers: Vec<Buffer>,
}

/// The chain of one run, as its damping is given. A stack value per run:
/// boxing the larger variant would allocate per system.
#[allow(clippy::large_enum_variant)]
enum Solved {
    /// Dashpots beside the springs (and any chain that is one).
    Dashpots(Chain),
    /// Damping given per mode.
    Classical(Classical),
}

impl Solved {
    /// The chain's masses, springs, excitation and drive (its dampers zero
    /// for classical damping).
    fn chain(&self) -> &Chain {
        match self {
            Solved::Dashpots(chain) => chain,
            Solved::Classical(classical) => classical.undamped(),
        }
    }
}

thread_local! {
    /// This thread's faer workspace and response scratch.
    static SCRATCH: RefCell<(ChainWorkspace, Vec<f64>)> =
        RefCell::new((ChainWorkspace::new(), Vec::new()));
}

impl ChainKernel {
    /// The kernel of `grid`, a chain described by `spec`.
    pub(crate) fn new(grid: &Grid, spec: ChainSpec) -> Self {
        let def = grid.def();
        let selected = |g| grid.groups.contains(&g);
        let shown: Vec<&MetricView> = def
            .metrics
            .iter()
            .filter(|v| selected(crate::columns::metric_def(v.metric).group))
            .collect();
        let mut slots: Slots = vec![Vec::new(); METRICS.len()];
        for v in &shown {
            let of = &mut slots[v.metric as usize];
            if of.len() <= v.index {
                of.resize(v.index + 1, None);
            }
            of[v.index] = Some(v.slot);
        }
        let any = |metrics: &[Metric]| shown.iter().any(|v| metrics.contains(&v.metric));
        let buffers = def
            .metrics
            .iter()
            .map(|v| {
                let d = crate::columns::metric_def(v.metric);
                match (selected(d.group), d.constant_along_wf()) {
                    (false, _) => Buffer::Unused,
                    (true, true) => Buffer::PerRun,
                    (true, false) => Buffer::PerRow,
                }
            })
            .collect();
        ChainKernel {
            n: spec.dofs,
            excitation: match spec.excitation {
                Excitation::Force => chain::Excitation::Force {
                    mass: spec.forced_mass,
                },
                Excitation::Base => chain::Excitation::Base,
            },
            damping: spec.damping,
            system: selected(Group::System),
            response: selected(Group::Response),
            to_chain: def.to_chain,
            peaks: any(&[
                Metric::MassPeakAmplitude,
                Metric::MassResonanceFrequency,
                Metric::MassResonanceCount,
                Metric::PeakAmplification,
                Metric::LocalPeakFrequency,
            ]),
            unit_rows: any(&[
                Metric::Amplification,
                Metric::RelativeTravel,
                Metric::GroundDeflection,
                Metric::GroundLoad,
            ]),
            modes: selected(Group::Modes).then(|| {
                let mut influence = vec![0.0; spec.dofs];
                match spec.excitation {
                    Excitation::Base => influence.fill(1.0),
                    Excitation::Force => influence[spec.forced_mass - 1] = 1.0,
                }
                influence
            }),
            local_peaks: selected(Group::Peaks),
            random: RandomKernel::new(grid),
            slots,
            buffers,
        }
    }

    /// The buffer of `metric` of mode or mass `index`, if shown.
    fn slot(&self, metric: Metric, index: usize) -> Option<usize> {
        self.slots[metric as usize].get(index).copied().flatten()
    }

    /// The system columns of the chain of slow parameters `slow`, its
    /// response at the forcing frequencies `wf`, at row `at` of `out`, and
    /// its random figures under the random input's parameters `inputs`.
    pub(crate) fn push_run(
        &self,
        out: &mut Chunk,
        (slow, inputs): (&[f64], &[f64]),
        wf: &[f64],
        at: usize,
        tol: f64,
    ) {
        let n = self.n;
        let mut mapped = [0.0; 3 * MAX_DOFS + 1];
        let slow = match self.to_chain {
            Some(map) => {
                map(slow, &mut mapped[..3 * n + 1]);
                &mapped[..3 * n + 1]
            }
            None => slow,
        };
        let (m, rest) = slow.split_at(n);
        let (k, rest) = rest.split_at(n);
        let (damping, drive) = rest.split_at(rest.len() - 1);
        SCRATCH.with_borrow_mut(|(ws, scratch)| {
            let modal = match self.damping {
                Damping::Dashpots => None,
                Damping::Modal => Some(ModalDamping::Modal { zeta: damping[0] }),
                Damping::Rayleigh => Some(ModalDamping::Rayleigh {
                    alpha: damping[0],
                    beta: damping[1],
                }),
            };
            let solved = match modal {
                None => Solved::Dashpots(Chain::new(m, k, damping, self.excitation, drive[0])),
                Some(modal) => {
                    let classical = Classical::new(m, k, modal, self.excitation, drive[0], ws);
                    match classical.as_dashpots() {
                        Some(chain) => Solved::Dashpots(chain),
                        None => Solved::Classical(classical),
                    }
                }
            };
            let chain = solved.chain();
            if self.system || self.local_peaks {
                self.push_system(out, &solved, tol, ws);
            }
            if self.response {
                self.fill_response(out, &solved, wf, at, scratch);
            }
            if let Some(influence) = &self.modes {
                self.push_modes(out, chain, influence, ws);
            }
            if let Some(random) = &self.random {
                let mut dense = [0.0; MAX_DOFS * MAX_DOFS];
                let damping = match &solved {
                    Solved::Dashpots(chain) => Damped::Dashpots(chain.dampers()),
                    Solved::Classical(classical) => {
                        classical.damping_matrix(&mut dense[..n * n]);
                        Damped::Matrix(&dense[..n * n])
                    }
                };
                random.push_run(out, (m, k, damping), inputs, |metric, j| {
                    self.slot(metric, j)
                });
            }
        });
    }

    /// The ratio of a response to its drive's natural scale: k_1/|f0| for a
    /// force (the amplitude over the static deflection of the first mass
    /// alone, Den Hartog's amplification for an absorber), 1/|u0| for the
    /// ground motion (the transmissibility). Applied to unit-drive values.
    fn ratio_scale(&self, chain: &Chain) -> f64 {
        match self.excitation {
            chain::Excitation::Force { .. } => chain.springs()[0],
            chain::Excitation::Base => 1.0,
        }
    }

    /// The `modes` columns of `chain` under the influence vector `influence`.
    fn push_modes(
        &self,
        out: &mut Chunk,
        chain: &Chain,
        influence: &[f64],
        ws: &mut ChainWorkspace,
    ) {
        let shapes = chain::mode_shapes(chain, influence, ws);
        let mut push = |metric, index, x: f64| {
            if let Some(slot) = self.slot(metric, index) {
                out.metrics[slot].push(x);
            }
        };
        for r in 0..self.n {
            for (j, &x) in shapes.shape(r).iter().enumerate() {
                push(Metric::ModeShape, r * MAX_DOFS + j, x);
            }
            push(Metric::ModalMass, r, shapes.modal_mass()[r]);
            push(Metric::ParticipationFactor, r, shapes.participation()[r]);
            push(Metric::EffectiveMass, r, shapes.effective_mass()[r]);
        }
    }

    fn push_system(&self, out: &mut Chunk, solved: &Solved, tol: f64, ws: &mut ChainWorkspace) {
        let chain = solved.chain();
        let modes = match solved {
            Solved::Dashpots(chain) => chain::modes(chain, tol, ws),
            Solved::Classical(classical) => classical.modes(tol),
        };
        let mut push = |metric, index, x: f64| {
            if let Some(slot) = self.slot(metric, index) {
                out.metrics[slot].push(x);
            }
        };
        for (r, (&wn, mode)) in modes.wn().iter().zip(modes.modes()).enumerate() {
            push(Metric::ModeWn, r, wn);
            push(Metric::ModeFnHz, r, wn / TAU);
            push(Metric::ModeZeta, r, mode.zeta);
            push(Metric::ModeWd, r, mode.wd.unwrap_or(f64::NAN));
            push(Metric::ModeClass, r, f64::from(mode.class as u8));
        }
        if self.peaks {
            let peaks = match solved {
                Solved::Dashpots(chain) => chain::peaks(chain, &modes, ws),
                Solved::Classical(classical) => classical.peaks(ws),
            };
            if self.local_peaks {
                // Every local maximum, null beyond its count: read right
                // after the search, whose workspace holds them.
                let mut maxima = [(f64::NAN, f64::NAN); chain::MAX_MAXIMA];
                for j in 0..self.n {
                    let count = chain::local_maxima(chain, &peaks, ws, j, &mut maxima);
                    for (p, &found) in maxima[..2 * self.n - 1].iter().enumerate() {
                        let (w, value) = if p < count {
                            found
                        } else {
                            (f64::NAN, f64::NAN)
                        };
                        push(Metric::LocalPeakFrequency, j * 2 * MAX_DOFS + p, w);
                        push(Metric::LocalPeakAmplitude, j * 2 * MAX_DOFS + p, value);
                    }
                }
            }
            let drive = chain.drive().abs();
            for (j, p) in peaks.peaks().iter().enumerate() {
                push(Metric::MassPeakAmplitude, j, p.amplitude);
                push(
                    Metric::MassResonanceFrequency,
                    j,
                    p.frequency.unwrap_or(f64::NAN),
                );
                push(Metric::MassResonanceCount, j, f64::from(p.count));
                if self.slot(Metric::PeakAmplification, j).is_some() {
                    // The unit-drive peak: the amplitude's own divided by the
                    // drive where product and quotient are exact to an ulp;
                    // else (no drive, or one so small or large that
                    // |drive|·peak under- or overflows) the unit chain's own.
                    let unit = if (1e-150..=1e150).contains(&drive) {
                        p.amplitude / drive
                    } else {
                        let unit = chain.with_drive(1.0);
                        chain::peaks(&unit, &modes, ws).peaks()[j].amplitude
                    };
                    push(Metric::PeakAmplification, j, self.ratio_scale(chain) * unit);
                }
            }
        }
        // The views' columns (the amplification's fallback above, the peak
        // acceleration, the links') are of dashpot chains: a view keeps its
        // own inputs, so `chain` is the solved one there.
        for j in 0..self.n {
            if let Some(slot) = self.slot(Metric::PeakAcceleration, j) {
                let p = chain::weighted_peak(chain, &modes, ws, j, 2);
                out.metrics[slot].push(p.amplitude);
                if let Some(f) = self.slot(Metric::PeakAccelerationFrequency, j) {
                    out.metrics[f].push(p.frequency.unwrap_or(f64::NAN));
                }
            }
        }
    }

    /// The response rows of one run: solved into a mass-major scratch, then
    /// copied into each shown column; the accelerations w²·amplitude_j
    /// follow from the amplitudes.
    fn fill_response(
        &self,
        out: &mut Chunk,
        solved: &Solved,
        wf: &[f64],
        at: usize,
        scratch: &mut Vec<f64>,
    ) {
        let (n, len) = (self.n, wf.len());
        let chain = solved.chain();
        let base = self.excitation == chain::Excitation::Base;
        let blocks = if self.unit_rows { 5 } else { 3 };
        scratch.resize(blocks * n * len, 0.0);
        let (amplitude, rest) = scratch.split_at_mut(n * len);
        let (phase, rest) = rest.split_at_mut(n * len);
        let (transmissibility, rest) = rest.split_at_mut(n * len);
        let (re, im) = rest.split_at_mut(rest.len() / 2);
        let mut rows = ResponseRows {
            stride: len,
            amplitude,
            phase,
            transmissibility: base.then_some(transmissibility),
            unit: self.unit_rows.then_some((re, im)),
        };
        match solved {
            Solved::Dashpots(chain) => chain.response_rows(wf, &mut rows),
            Solved::Classical(classical) => classical.response_rows(wf, &mut rows),
        }
        let (amplitude, rest) = scratch.split_at(n * len);
        let (phase, rest) = rest.split_at(n * len);
        let (transmissibility, rest) = rest.split_at(n * len);
        if self.unit_rows {
            let (re, im) = rest.split_at(rest.len() / 2);
            self.fill_links(out, chain, wf, at, (re, im));
        }
        let rows = at..at + len;
        for j in 0..n {
            let mass = j * len..(j + 1) * len;
            if let Some(slot) = self.slot(Metric::MassAmplitude, j) {
                out.metrics[slot][rows.clone()].copy_from_slice(&amplitude[mass.clone()]);
            }
            if let Some(slot) = self.slot(Metric::MassPhase, j) {
                // A lag of −0 is a lag of 0 (the single oscillator's atan2 gives +0).
                let lag = out.metrics[slot][rows.clone()].iter_mut();
                for (out, &p) in lag.zip(&phase[mass.clone()]) {
                    *out = p + 0.0;
                }
            }
            if base && let Some(slot) = self.slot(Metric::MassTransmissibility, j) {
                out.metrics[slot][rows.clone()].copy_from_slice(&transmissibility[mass.clone()]);
            }
            if let Some(slot) = self.slot(Metric::AccelerationAmplitude, j) {
                let acc = out.metrics[slot][rows.clone()].iter_mut();
                for ((out, &a), &w) in acc.zip(&amplitude[mass.clone()]).zip(wf) {
                    *out = w * w * a;
                }
            }
        }
    }

    /// The columns that need the complex amplitudes `unit` (mass-major, for
    /// the unit drive): each mass's amplification, and each link's travel
    /// and load ([`Chain::link`]). Where Z(w) is singular (an undamped
    /// resonance) a column whose masses have no finite X̂ there is +inf
    /// (0 without a drive, as the amplitudes).
    fn fill_links(
        &self,
        out: &mut Chunk,
        chain: &Chain,
        wf: &[f64],
        at: usize,
        (re, im): (&[f64], &[f64]),
    ) {
        let (n, len) = (self.n, wf.len());
        let drive = chain.drive().abs();
        let scale = self.ratio_scale(chain);
        let mut amplification = [(0, 0); MAX_DOFS];
        let mut travel = [(0, 0); MAX_DOFS];
        let (mut na, mut nt) = (0, 0);
        for j in 0..n {
            if let Some(s) = self.slot(Metric::Amplification, j) {
                amplification[na] = (j, s);
                na += 1;
            }
            let metric = if j == 0 {
                Metric::GroundDeflection
            } else {
                Metric::RelativeTravel
            };
            if let Some(s) = self.slot(metric, j) {
                travel[nt] = (j, s);
                nt += 1;
            }
        }
        let (amplification, travel) = (&amplification[..na], &travel[..nt]);
        let load = self.slot(Metric::GroundLoad, 0);
        let scaled = |x: f64| if drive == 0.0 { 0.0 } else { drive * x };
        let mut x = [c64::new(0.0, 0.0); MAX_DOFS];
        // beyond[i]: whether X̂_j is finite for every j ≥ i.
        let mut beyond = [true; MAX_DOFS + 1];
        let finite = |z: &c64| z.re.is_finite() && z.im.is_finite();
        let inf = scaled(f64::INFINITY);
        for (row, &w) in wf.iter().enumerate() {
            let r = at + row;
            for (j, x) in x[..n].iter_mut().enumerate() {
                *x = c64::new(re[j * len + row], im[j * len + row]);
            }
            for j in (0..n).rev() {
                beyond[j] = beyond[j + 1] && finite(&x[j]);
            }
            // Link i needs X̂_{i−1} and every X̂ beyond it.
            let link_ok = |i: usize| beyond[i.saturating_sub(1)];
            for &(j, s) in amplification {
                out.metrics[s][r] = if finite(&x[j]) {
                    scale * x[j].norm_sqr().sqrt()
                } else {
                    f64::INFINITY
                };
            }
            for &(i, s) in travel {
                let (travel, force) = if link_ok(i) {
                    let (t, f) = chain.link(w, &x[..n], i);
                    (scaled(t.norm_sqr().sqrt()), scaled(f.norm_sqr().sqrt()))
                } else {
                    (inf, inf)
                };
                out.metrics[s][r] = travel;
                if i == 0
                    && let Some(s) = load
                {
                    out.metrics[s][r] = force;
                }
            }
            if let Some(s) = load.filter(|_| travel.first().is_none_or(|t| t.0 != 0)) {
                out.metrics[s][r] = if link_ok(0) {
                    scaled(chain.link(w, &x[..n], 0).1.norm_sqr().sqrt())
                } else {
                    inf
                };
            }
        }
    }
}
