//! The kernel: a range of points → a [`Chunk`] of column buffers.
//!
//! Rows come in runs that share every axis but the fastest (wf). What is
//! constant along wf (the slow parameters and the `system` and `step`
//! metrics) is computed and stored once per run; only what depends on wf
//! (the `response` and `transient` metrics) is computed and stored per row.
//! `point` and `wf` are implied by the chunk's first point. [`Rows::of`]
//! gives the plain one-value-per-row form when it is wanted.

use std::ops::Range;

use super::chain::ChainKernel;
use super::random::RandomKernel;
use crate::columns::{Group, METRICS, Metric, Twin};
use crate::grid::Grid;
use crate::physics::random::Damped;
use crate::physics::sdof::System;
use crate::physics::time;
pub use crate::table::{Buffer, Chunk};
use rayon::prelude::*;

/// A chunk with every column at one value per row (see [`Rows::of`]): the
/// integration tests' view of a chunk.
#[cfg(feature = "internals")]
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Rows {
    /// `point` column.
    pub point: Vec<u64>,
    /// Parameter columns, in row order (slowest to fastest axis).
    pub params: Vec<Vec<f64>>,
    /// Float metric columns indexed by `Metric as usize`; empty when not selected.
    pub metrics: Vec<Vec<f64>>,
    /// `damping_class` codes.
    pub class: Vec<i8>,
}

#[cfg(feature = "internals")]
impl Rows {
    /// `chunk`'s rows with every column at one value per row.
    pub fn of(chunk: &Chunk, grid: &Grid) -> Rows {
        let repeat = |per_run: &[f64]| -> Vec<f64> {
            per_run
                .iter()
                .zip(&chunk.run_len)
                .flat_map(|(&v, &n)| std::iter::repeat_n(v, n as usize))
                .collect()
        };
        let wf_axis = grid.fast_axis();
        let nw = wf_axis.len() as u64;
        let mut params: Vec<Vec<f64>> = chunk.run_params.iter().map(|p| repeat(p)).collect();
        params.push(chunk.points().map(|p| wf_axis[(p % nw) as usize]).collect());
        // A per-run buffer has a value per run; one per row as many as the
        // chunk has rows (when the two counts are equal every run has one
        // row, and repeating is the identity).
        let metrics = chunk
            .metrics
            .iter()
            .map(|buf| {
                if buf.len() == chunk.len {
                    buf.clone()
                } else {
                    repeat(buf)
                }
            })
            .collect();
        let class = chunk
            .class
            .iter()
            .zip(&chunk.run_len)
            .flat_map(|(&c, &n)| std::iter::repeat_n(c, n as usize))
            .collect();
        Rows {
            point: chunk.points().collect(),
            params,
            metrics,
            class,
        }
    }

    /// Number of rows.
    pub fn len(&self) -> usize {
        self.point.len()
    }

    /// Whether there are no rows.
    pub fn is_empty(&self) -> bool {
        self.point.is_empty()
    }

    /// The float buffer of `metric` (empty when its group is not selected),
    /// for the single-oscillator models, whose buffers are their metrics.
    pub fn metric(&self, metric: Metric) -> &[f64] {
        &self.metrics[metric as usize]
    }

    /// The values of metric column `name` of `grid`'s model (a damping
    /// class as its code).
    ///
    /// # Panics
    ///
    /// If the model has no such column among the selected ones.
    pub fn column(&self, grid: &Grid, name: &str) -> &[f64] {
        let spec = grid.selected_metrics().into_iter().find(|s| s.name == name);
        let spec = spec.unwrap_or_else(|| panic!("no selected column {name}"));
        &self.metrics[spec.slot]
    }
}

/// How the kernel evaluates a run of a grid's model.
#[derive(Clone, Debug)]
enum ModelKernel {
    /// A single oscillator: the function that gives the oscillator a run's
    /// slow parameters describe.
    Oscillator(fn(&[f64]) -> Twin),
    /// A chain of masses, with its own kernel.
    Chain(ChainKernel),
}

/// Evaluates ranges of points of one grid.
#[derive(Clone, Debug)]
pub struct Kernel<'g> {
    grid: &'g Grid,
    system: bool,
    response: bool,
    /// The settling band and its table of exits, when the `transient` group
    /// is selected.
    transient: Option<time::SettlingGuide>,
    /// The step metrics' limits and tables of crossing times, when the
    /// `step` group is selected.
    step: Option<time::StepGuide>,
    /// Whether the model shows the circuit voltages (computed from the
    /// response columns).
    circuit: bool,
    /// How a run of the model is evaluated.
    model: ModelKernel,
    /// The `random` group's input, when it is selected.
    random: Option<RandomKernel>,
    /// The model's own slow parameters; the random input's follow them.
    base_slow: usize,
    /// What each metric buffer holds: every metric of a selected group is
    /// computed (per run when constant along wf), whether or not the model
    /// shows it.
    buffers: Vec<Buffer>,
    /// The Hz twins of a grid given in Hz: (twin's buffer, its rad/s
    /// column's buffer), and the factor between them (2π).
    hz: (Vec<(usize, usize)>, f64),
}

impl<'g> Kernel<'g> {
    /// A kernel for `grid`'s axes and selected groups.
    pub fn new(grid: &'g Grid) -> Self {
        let model = match (grid.model.solved_chain(), grid.def().twin) {
            (Some(spec), _) => ModelKernel::Chain(ChainKernel::new(grid, spec)),
            (None, Some(twin)) => ModelKernel::Oscillator(twin),
            (None, None) => unreachable!("a model is an oscillator or a chain"),
        };
        let mut buffers = match &model {
            ModelKernel::Chain(c) => c.buffers.clone(),
            ModelKernel::Oscillator(_) => METRICS
                .iter()
                .map(
                    |d| match (grid.groups.contains(&d.group), d.constant_along_wf()) {
                        (false, _) => Buffer::Unused,
                        (true, true) => Buffer::PerRun,
                        (true, false) => Buffer::PerRow,
                    },
                )
                .collect(),
        };
        // The Hz twins' buffers follow the model's own.
        let def = grid.def();
        buffers.resize(def.slots + def.hz_twins(), Buffer::Unused);
        let twins: Vec<(usize, usize)> = grid
            .selected_metrics()
            .iter()
            .filter_map(|s| s.hz_of.map(|of| (s.slot, of)))
            .collect();
        for &(twin, of) in &twins {
            buffers[twin] = buffers[of];
        }
        let factor = def.fast().alias.map_or(1.0, |a| a.factor);
        let (band, pool) = (grid.settling_threshold, &ThreadPool);
        let step = grid
            .groups
            .contains(&Group::Step)
            .then(|| time::StepGuide::new_with(grid.rise_limits, band, pool));
        // The transient's band is the step's: one table serves both.
        let transient = grid
            .groups
            .contains(&Group::Transient)
            .then(|| match &step {
                Some(guide) => guide.settling().clone(),
                None => time::SettlingGuide::new_with(band, pool),
            });
        Kernel {
            grid,
            system: grid.groups.contains(&Group::System),
            response: grid.groups.contains(&Group::Response),
            transient,
            step,
            circuit: grid.def().shows(Metric::VoutAmplitude),
            model,
            random: RandomKernel::new(grid),
            base_slow: grid.model.def().slow_len(),
            buffers,
            hz: (twins, factor),
        }
    }

    /// Points `start..end` with every column at one value per row.
    #[cfg(feature = "internals")]
    pub fn rows(&self, start: u64, end: u64) -> Rows {
        Rows::of(&self.evaluate(start, end), self.grid)
    }

    /// Evaluates points `start..end` into fresh buffers.
    pub fn evaluate(&self, start: u64, end: u64) -> Chunk {
        let mut out = Chunk::default();
        self.evaluate_into(start, end, &mut out);
        out
    }

    /// Evaluates points `start..end` into `out`, reusing its allocations.
    pub fn evaluate_into(&self, start: u64, end: u64, out: &mut Chunk) {
        let len = (end - start) as usize;
        let nw = self.grid.inner_len() as u64;
        // A run that starts before the chunk, whole ones, one that ends after.
        let runs = len.div_ceil(nw as usize) + 1;
        out.reset((start, len), runs, self.grid.slow_len(), &self.buffers);
        // The peak searches' drive rotations, one cache per wf of the chunk
        // (slot `(j - first) mod nw` for wf index `j`), shared by its runs;
        // a chunk shorter than the wf axis holds each wf once, and then one
        // cache serves every row (see `DriveCaches`).
        let mut drives = Vec::new();
        if self.transient.is_some() && matches!(self.model, ModelKernel::Oscillator(_)) {
            let slots = if nw <= len as u64 { nw as usize } else { 1 };
            drives.resize(slots, time::DriveShifts::new());
        }
        let first = (start % nw) as usize;
        let mut point = start;
        // Counted on run by run, without a division (see `Runs`): only the
        // chunk's first run can start inside the wf axis.
        let (mut run, mut j0) = (start / nw, first);
        let mut runs = self.grid.runs_from(run);
        while point < end {
            let len = (nw - j0 as u64).min(end - point) as usize;
            let scratch = DriveCaches {
                drives: &mut drives,
                first,
                nw: nw as usize,
            };
            let this = Run {
                index: run,
                slow: runs.values(),
                wf: j0..j0 + len,
                at: (point - start) as usize,
            };
            self.push_run(out, this, scratch);
            runs.advance();
            (run, j0) = (run + 1, 0);
            point += len as u64;
        }
        let (twins, factor) = &self.hz;
        for &(twin, of) in twins {
            let [twin, of] = out
                .metrics
                .get_disjoint_mut([twin, of])
                .expect("a twin has its own buffer");
            twin.clear();
            // The inverse of `wf = f_hz · 2π` (see `ModelDef::metric_columns`).
            twin.extend(of.iter().map(|&x| x / factor));
        }
    }

    /// Appends `run` to `out`.
    fn push_run(&self, out: &mut Chunk, run: Run, scratch: DriveCaches) {
        let Run {
            index: run,
            slow,
            wf,
            at,
        } = run;
        let wf_axis = self.grid.fast_axis();
        out.run_index.push(run);
        out.run_len.push(wf.len() as u64);
        for (buf, &x) in out.run_params.iter_mut().zip(slow) {
            buf.push(x);
        }
        let tol = self.grid.critical_tolerance;
        // The model's own slow parameters, then the random input's.
        let (slow, inputs) = slow.split_at(self.base_slow);
        let twin = match &self.model {
            ModelKernel::Chain(chain) => {
                chain.push_run(out, (slow, inputs), &wf_axis[wf], at, tol);
                return;
            }
            ModelKernel::Oscillator(twin) => twin,
        };
        let Twin {
            m,
            k,
            c,
            f0,
            y0,
            v0,
        } = twin(slow);
        if let Some(guide) = &self.step {
            push_step(out, &guide.metrics(m, k, c, f0, tol));
        }
        // The frequency-domain quantities, only for the groups that show them.
        if self.system || self.response {
            let sys = System::new(m, k, c, f0, tol);
            if self.system {
                push_system(out, &sys, c);
            }
            if self.response {
                push_response(out, &sys, &wf_axis[wf.clone()], at);
                if self.circuit {
                    push_circuit_voltages(out, &sys, &wf_axis[wf.clone()], at);
                }
            }
        }
        if let Some(random) = &self.random {
            // Every metric of the group has its buffer, at its own index.
            random.push_run(
                out,
                (&[m], &[k], Damped::Dashpots(&[c])),
                inputs,
                |metric, index| (index == 0).then_some(metric as usize),
            );
        }
        if let Some(guide) = &self.transient {
            let osc = time::Oscillator {
                m,
                k,
                c,
                f0,
                wf: 0.0,
                y0,
                v0,
            };
            self.fill_transient(out, osc, guide, wf, at, scratch);
        }
    }

    /// The `transient` columns of one run (wf indices `wf`, from row `at`): an exact peak
    /// search and settling time per forcing frequency.
    fn fill_transient(
        &self,
        out: &mut Chunk,
        osc: time::Oscillator,
        guide: &time::SettlingGuide,
        wf: Range<usize>,
        at: usize,
        scratch: DriveCaches,
    ) {
        let [peak, peak_time, settling] =
            &mut out.metrics[Metric::PeakDisplacement as usize..=Metric::SettlingTime as usize]
        else {
            unreachable!("the transient group is three contiguous columns")
        };
        // Every wf of the run has the same modes, so the same basis shifts.
        let mut basis = time::BasisShifts::new();
        let wf_axis = self.grid.fast_axis();
        // The drive cache of wf index `j` is slot `(j - first) mod nw` (mod 1
        // when there is one), counted on along the run.
        let slots = scratch.drives.len();
        let mut slot = (wf.start + scratch.nw - scratch.first) % scratch.nw % slots;
        // Classified once: every wf of the run has the same m, k and c.
        let run = time::Response::new(&osc, self.grid.critical_tolerance);
        for (j, index) in wf.enumerate() {
            let resp = run.at_frequency(wf_axis[index]);
            let t = time::transient_metrics_guided(
                &resp,
                self.grid.horizon,
                guide,
                &mut basis,
                &mut scratch.drives[slot],
            );
            peak[at + j] = t.peak_displacement;
            peak_time[at + j] = t.peak_time;
            settling[at + j] = t.settling_time.unwrap_or(f64::NAN);
            slot = if slot + 1 == slots { 0 } else { slot + 1 };
        }
    }
}

/// The time-domain guides' tables (see [`time::Pieces`]) built on the
/// current rayon pool: they are a sweep's only serial work before its rows,
/// 1.35 M instructions for the step group's, about a fifth of the time of a
/// sweep of 8 000 systems on two threads.
struct ThreadPool;

impl time::Pieces for ThreadPool {
    fn map(
        &self,
        n: usize,
        piece: &(dyn Fn(usize) -> Option<Vec<f64>> + Sync),
    ) -> Vec<Option<Vec<f64>>> {
        (0..n).into_par_iter().map(piece).collect()
    }
}

/// One run of a chunk: the rows of one set of slow parameters.
struct Run<'r> {
    /// The run's index (the point divided by the wf axis length).
    index: u64,
    /// Its slow parameters (all but wf).
    slow: &'r [f64],
    /// Its wf indices.
    wf: Range<usize>,
    /// Its first row in the chunk.
    at: usize,
}

/// What the runs of one chunk share while it is evaluated: the peak
/// searches' drive rotations (see [`time::DriveShifts`]), one cache per wf
/// index at slot `(j - first) mod nw` for index `j` when the chunk spans the
/// wf axis, else a single one (no wf repeats within such a chunk, and the
/// cache rekeys itself for each).
struct DriveCaches<'s> {
    drives: &'s mut [time::DriveShifts],
    first: usize,
    nw: usize,
}

/// The `system` columns of `sys`, whose damping coefficient is `c`.
fn push_system(out: &mut Chunk, sys: &System, c: f64) {
    let nan = f64::NAN;
    let values = [
        (Metric::Wn, sys.wn),
        (Metric::FnHz, sys.fn_hz),
        (Metric::Period, sys.period),
        (Metric::StaticDeflection, sys.static_deflection),
        (Metric::Zeta, sys.zeta),
        (Metric::Wd, sys.wd.unwrap_or(nan)),
        (
            Metric::ResonanceFrequency,
            sys.resonance_frequency.unwrap_or(nan),
        ),
        (Metric::PeakAmplitude, sys.peak_amplitude),
        (Metric::CurrentResonanceFrequency, sys.wn),
        (Metric::PeakCurrentAmplitude, sys.peak_velocity_amplitude()),
        (Metric::QFactor, sys.q_factor),
        (Metric::Bandwidth, sys.bandwidth),
        (Metric::DampingCoefficient, c),
    ];
    for (metric, x) in values {
        out.metrics[metric as usize].push(x);
    }
    out.class.push(sys.class as i8);
}

/// The voltages across R, C and L of a series RLC run, from the mechanical
/// twin's columns: vout = R·i, vc = q/C = k·q, vl = L·wf·i (= m·wf·v).
fn push_circuit_voltages(out: &mut Chunk, sys: &System, wf: &[f64], at: usize) {
    let columns = [
        Metric::Amplitude,
        Metric::VelocityAmplitude,
        Metric::VoutAmplitude,
        Metric::VcAmplitude,
        Metric::VlAmplitude,
    ]
    .map(|m| m as usize);
    let [charge, current, vout, vc, vl] = out
        .metrics
        .get_disjoint_mut(columns)
        .expect("five distinct circuit columns");
    let rows = at..at + wf.len();
    let (r, inv_c, l) = (sys.c, sys.k, sys.m);
    let rows = charge[rows.clone()]
        .iter()
        .zip(&current[rows.clone()])
        .zip(&mut vout[rows.clone()])
        .zip(&mut vc[rows.clone()])
        .zip(&mut vl[rows])
        .zip(wf);
    for (((((&q, &i), vout), vc), vl), &w) in rows {
        // R = 0 has no voltage across the resistor, even where the current is infinite.
        *vout = if r == 0.0 { 0.0 } else { r * i };
        *vc = inv_c * q;
        *vl = l * w * i;
    }
}

fn push_step(out: &mut Chunk, step: &time::Step) {
    let values = [
        (Metric::StepRiseTime, step.rise_time),
        (Metric::StepPeak, step.peak),
        (Metric::StepPeakTime, step.peak_time),
        (Metric::StepOvershoot, step.overshoot),
        (Metric::StepSettlingTime, step.settling_time),
    ];
    for (metric, x) in values {
        out.metrics[metric as usize].push(x.unwrap_or(f64::NAN));
    }
}

fn push_response(out: &mut Chunk, sys: &System, wf: &[f64], at: usize) {
    let columns = [
        Metric::Amplitude,
        Metric::Phase,
        Metric::VelocityAmplitude,
        Metric::AccelerationAmplitude,
        Metric::Amplification,
        Metric::Transmissibility,
    ]
    .map(|m| m as usize);
    let [amp, phase, vel, acc, ampl, trans] = out
        .metrics
        .get_disjoint_mut(columns)
        .expect("six distinct response columns");
    let rows = at..at + wf.len();
    response_rows(
        sys,
        wf,
        [
            &mut amp[rows.clone()],
            &mut phase[rows.clone()],
            &mut vel[rows.clone()],
            &mut acc[rows.clone()],
            &mut ampl[rows.clone()],
            &mut trans[rows],
        ],
    );
}

/// The response columns of one run: a branch-free loop that the compiler
/// turns into SIMD code, compiled for AVX2 too and chosen at run time (the
/// same IEEE operations in either version, so the same bits).
#[multiversion::multiversion(targets("x86_64+avx512f+avx512dq+avx512vl", "x86_64+avx2"))]
fn response_rows(sys: &System, wf: &[f64], out: [&mut [f64]; 6]) {
    let [amp, phase, vel, acc, ampl, trans] = out;
    let rows = amp
        .iter_mut()
        .zip(phase)
        .zip(vel)
        .zip(acc)
        .zip(ampl)
        .zip(trans)
        .zip(wf);
    for ((((((a, p), v), ac), am), t), &w) in rows {
        let r = sys.response(w);
        *a = r.amplitude;
        *p = r.phase;
        *v = r.velocity_amplitude;
        *ac = r.acceleration_amplitude;
        *am = r.amplification;
        *t = r.transmissibility;
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::grid::{Limits, parse};

    #[test]
    fn rows_follow_the_mixed_radix_order() {
        let g = parse(
            "[parameters]\nm = [1.0, 2.0]\nk = [3.0, 4.0, 5.0]\nc = 0.5\nwf = [0.1, 0.2, 0.3, 0.4]\n",
            "t",
            Limits::default(),
        )
        .unwrap();
        let kern = Kernel::new(&g);
        let all = kern.rows(0, g.rows);
        assert_eq!(all.len(), 24);
        // Row 17 = m index 1, k index 1, wf index 1.
        assert_eq!(all.params[0][17], 2.0);
        assert_eq!(all.params[1][17], 4.0);
        assert_eq!(all.params[6][17], 0.2);
        // Any sub-range equals the same rows of the whole, also into reused buffers.
        let mut reused = kern.evaluate(0, 24);
        kern.evaluate_into(5, 19, &mut reused);
        assert_eq!(reused.run_len, [3, 4, 4, 3]);
        assert_eq!(reused.run_index, [1, 2, 3, 4]);
        let part = Rows::of(&reused, &g);
        assert_eq!(part.point, all.point[5..19]);
        for (a, b) in part.metrics.iter().zip(&all.metrics) {
            let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
            if !b.is_empty() {
                assert_eq!(bits(a), bits(&b[5..19]));
            }
        }
        assert_eq!(part.class, all.class[5..19]);
    }
}
