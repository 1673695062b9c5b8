//! The kernel of chain models: a run of the wf axis is one chain, whose
//! modes and exact peaks are computed once ([`crate::physics::chain`]), and
//! whose steady state is solved at each forcing frequency of the run.
//!
//! The faer workspace and the response scratch are per thread, allocated on
//! a thread's first chunk and reused, so the per-system work allocates
//! nothing.

use std::cell::RefCell;

use crate::columns::{Group, Metric, ModelDef};
use crate::grid::Grid;
use crate::models::chain::{ChainSpec, Excitation};
use crate::output::{Buffer, Chunk};
use crate::physics::chain::{self, Chain, ChainWorkspace, ResponseRows};

/// Evaluates the runs of one chain grid.
#[derive(Clone, Debug)]
pub(crate) struct ChainKernel {
    n: usize,
    excitation: chain::Excitation,
    system: bool,
    response: bool,
    /// The first buffer of each per-mode or per-mass column block.
    blocks: Blocks,
    /// What each buffer holds.
    pub(crate) buffers: Vec<Buffer>,
}

/// The first slot of each block of n columns (see [`crate::models::chain`]).
#[derive(Clone, Copy, Debug)]
struct Blocks {
    wn: usize,
    zeta: usize,
    wd: usize,
    class: usize,
    peak: usize,
    frequency: usize,
    count: usize,
    amplitude: usize,
    phase: usize,
    transmissibility: Option<usize>,
}

fn block(def: &ModelDef, metric: Metric) -> Option<usize> {
    def.metrics
        .iter()
        .find(|v| v.metric == metric)
        .map(|v| v.slot)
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
        let slot = |m| block(def, m).expect("every chain shows this block");
        let selected = |g| grid.groups.contains(&g);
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
            system: selected(Group::System),
            response: selected(Group::Response),
            blocks: Blocks {
                wn: slot(Metric::ModeWn),
                zeta: slot(Metric::ModeZeta),
                wd: slot(Metric::ModeWd),
                class: slot(Metric::ModeClass),
                peak: slot(Metric::MassPeakAmplitude),
                frequency: slot(Metric::MassResonanceFrequency),
                count: slot(Metric::MassResonanceCount),
                amplitude: slot(Metric::MassAmplitude),
                phase: slot(Metric::MassPhase),
                transmissibility: block(def, Metric::MassTransmissibility),
            },
            buffers,
        }
    }

    /// The system columns of the chain of slow parameters `slow`, and its
    /// response at the forcing frequencies `wf`, at row `at` of `out`.
    pub(crate) fn push_run(&self, out: &mut Chunk, slow: &[f64], wf: &[f64], at: usize, tol: f64) {
        let n = self.n;
        let (m, rest) = slow.split_at(n);
        let (k, rest) = rest.split_at(n);
        let (c, drive) = rest.split_at(n);
        let chain = Chain::new(m, k, c, self.excitation, drive[0]);
        SCRATCH.with_borrow_mut(|(ws, scratch)| {
            if self.system {
                self.push_system(out, &chain, tol, ws);
            }
            if self.response {
                self.fill_response(out, &chain, wf, at, scratch);
            }
        });
    }

    fn push_system(&self, out: &mut Chunk, chain: &Chain, tol: f64, ws: &mut ChainWorkspace) {
        let b = self.blocks;
        let modes = chain::modes(chain, tol, ws);
        for (r, (&wn, mode)) in modes.wn().iter().zip(modes.modes()).enumerate() {
            out.metrics[b.wn + r].push(wn);
            out.metrics[b.zeta + r].push(mode.zeta);
            out.metrics[b.wd + r].push(mode.wd.unwrap_or(f64::NAN));
            out.metrics[b.class + r].push(f64::from(mode.class as u8));
        }
        let peaks = chain::peaks(chain, &modes, ws);
        for (j, p) in peaks.peaks().iter().enumerate() {
            out.metrics[b.peak + j].push(p.amplitude);
            out.metrics[b.frequency + j].push(p.frequency.unwrap_or(f64::NAN));
            out.metrics[b.count + j].push(f64::from(p.count));
        }
    }

    /// The response rows of one run: solved into a mass-major scratch, then
    /// copied into each mass's columns.
    fn fill_response(
        &self,
        out: &mut Chunk,
        chain: &Chain,
        wf: &[f64],
        at: usize,
        scratch: &mut Vec<f64>,
    ) {
        let (n, len) = (self.n, wf.len());
        let b = self.blocks;
        scratch.resize(3 * n * len, 0.0);
        let (amplitude, rest) = scratch.split_at_mut(n * len);
        let (phase, transmissibility) = rest.split_at_mut(n * len);
        let mut rows = ResponseRows {
            stride: len,
            amplitude,
            phase,
            transmissibility: b.transmissibility.map(|_| transmissibility),
        };
        chain.response_rows(wf, &mut rows);
        let (amplitude, rest) = scratch.split_at(n * len);
        let (phase, transmissibility) = rest.split_at(n * len);
        let rows = at..at + len;
        for j in 0..n {
            let mass = j * len..(j + 1) * len;
            out.metrics[b.amplitude + j][rows.clone()].copy_from_slice(&amplitude[mass.clone()]);
            // A lag of −0 is a lag of 0 (the single oscillator's atan2 gives +0).
            let lag = out.metrics[b.phase + j][rows.clone()].iter_mut();
            for (out, &p) in lag.zip(&phase[mass.clone()]) {
                *out = p + 0.0;
            }
            if let Some(t) = b.transmissibility {
                out.metrics[t + j][rows.clone()].copy_from_slice(&transmissibility[mass]);
            }
        }
    }
}
