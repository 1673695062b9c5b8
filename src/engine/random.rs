//! The `random` group of a run: the chain of a row's slow parameters (the
//! single oscillator is the chain of one) under the grid's `[random]`
//! input, solved once per run by [`crate::physics::random`] in a per-thread
//! workspace, its figures pushed to the run's buffers.

use std::cell::RefCell;

use crate::columns::Metric;
use crate::grid::Grid;
use crate::models::random::{RandomInput, road_velocity_psd};
use crate::physics::random::{Damped, Input, KanaiTajimi, Stationary};
use crate::table::Chunk;

/// Standard gravity, m/s², for the dynamic load over the static one.
const G: f64 = 9.806_65;

thread_local! {
    /// This thread's Lyapunov workspace.
    static WORKSPACE: RefCell<Stationary> = RefCell::new(Stationary::new());
}

/// The grid's random input, ready to solve runs with.
#[derive(Clone, Debug)]
pub(crate) struct RandomKernel {
    input: RandomInput,
    kanai_tajimi: bool,
    road_class: usize,
    duration: f64,
    /// The forced mass (0-based) under a force.
    forced: usize,
    /// Masses of the chain (1 for an oscillator).
    n: usize,
}

impl RandomKernel {
    /// The kernel of `grid`'s `[random]` input, when the group is selected.
    pub(crate) fn new(grid: &Grid) -> Option<RandomKernel> {
        let random = grid.random?;
        let chain = grid.model.solved_chain();
        Some(RandomKernel {
            input: random.input,
            kanai_tajimi: random.kanai_tajimi,
            road_class: random.road_class.unwrap_or(0),
            duration: random.duration,
            forced: chain.map_or(0, |s| s.forced_mass - 1),
            n: chain.map_or(1, |s| s.dofs),
        })
    }

    /// Solves the chain (m, k, its damping) under the input whose
    /// parameters are `inputs` (in [`crate::models::random::def`]'s order)
    /// and hands the workspace to `push`; the figures are NaN without a
    /// stationary state.
    fn with_solved(
        &self,
        (m, k, damping): (&[f64], &[f64], Damped<'_>),
        inputs: &[f64],
        push: impl FnOnce(&Stationary),
    ) {
        let (input, filter, s0) = match self.input {
            RandomInput::Force => (Input::Force { mass: self.forced }, None, inputs[0]),
            RandomInput::BaseAcceleration => {
                let filter = self.kanai_tajimi.then(|| KanaiTajimi {
                    wg: inputs[1],
                    zeta_g: inputs[2],
                });
                (Input::BaseAcceleration, filter, inputs[0])
            }
            RandomInput::Road => (
                Input::BaseVelocity,
                None,
                road_velocity_psd(self.road_class, inputs[0]),
            ),
        };
        WORKSPACE.with_borrow_mut(|ws| {
            match damping {
                Damped::Dashpots(c) => ws.solve((m, k, c), input, filter, s0),
                Damped::Matrix(c) => ws.solve_with_matrix((m, k, c), input, filter, s0),
            };
            push(ws);
        });
    }

    /// Pushes the run's figures of the chain (m, k, its damping) to the
    /// buffers `slot(metric, index)` gives (mass or link `index`, 0-based).
    pub(crate) fn push_run(
        &self,
        out: &mut Chunk,
        (m, k, c): (&[f64], &[f64], Damped<'_>),
        inputs: &[f64],
        slot: impl Fn(Metric, usize) -> Option<usize>,
    ) {
        self.with_solved((m, k, c), inputs, |ws| {
            let mut push = |metric, index, x: f64| {
                if let Some(s) = slot(metric, index) {
                    // An infinite figure is null, as is a missing one.
                    out.metrics[s].push(if x.is_finite() { x } else { f64::NAN });
                }
            };
            for j in 0..self.n {
                let f = ws.mass(j, self.duration);
                push(Metric::RmsDisplacement, j, f.rms_displacement);
                push(Metric::RmsVelocity, j, f.rms_velocity);
                push(Metric::RmsAcceleration, j, f.rms_acceleration);
                push(Metric::ZeroUpcrossingRate, j, f.zero_upcrossing_rate);
                push(Metric::ExpectedPeak, j, f.expected_peak);
                let link = ws.link(j, self.duration);
                push(Metric::RmsLinkTravel, j, link.rms);
                push(Metric::LinkExpectedPeak, j, link.expected_peak);
            }
            let weight = G * m.iter().sum::<f64>();
            push(Metric::RmsGroundLoadRatio, 0, ws.rms_ground_load() / weight);
        });
    }
}
