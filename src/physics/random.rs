//! Stationary random vibration: the exact RMS response of a chain of masses
//! (the single oscillator is the chain of one) to white noise, from the
//! Lyapunov equation of its state.
//!
//! Conventions (docs/random-vibration.md gives the conversions): the input
//! w(t) is white noise of *two-sided* power spectral density S0 per rad/s,
//! so that E[w(t) w(t + τ)] = 2π S0 δ(τ) and a response of frequency
//! response H has the variance σ² = ∫ |H(iω)|² S0 dω over −∞ < ω < ∞.
//!
//! The chain's state s = [y_1..y_n, v_1..v_n] (and the Kanai–Tajimi
//! filter's x_f, v_f) obeys s' = A s + b w. When A is asymptotically stable
//! its stationary covariance P solves A P + P Aᵀ + 2π S0 b bᵀ = 0. Every
//! figure is the variance of an output y = c·s + d w: infinite when d ≠ 0
//! (white noise reaches it directly), and its derivative is the output
//! (Aᵀ c, c·b). Two exact routes (no iteration, no frequency grid) give the
//! finite ones: for short chains cᵀ P c, with P from a dense linear system
//! in its entries; from [`RATIONAL_FROM_DOFS`] masses on, Åström's integral
//! of each output's rational transfer function ([`rational`]), which is
//! O(n²) per output where the dense solve is O(n⁶), and more accurate.
//!
//! The coordinates per input:
//! - a force w on one mass: y absolute displacements, v absolute velocities;
//! - a ground acceleration (white, or shaped by Kanai–Tajimi): y and v
//!   relative to the ground, M ÿ + C ẏ + K y = −M ι a_g;
//! - a ground velocity (a road of waviness 2, ISO 8608): y relative to the
//!   ground, v absolute; ẏ = v − ι w and M v' = −K y − C v + c_1 e_1 w.

use super::chain::MAX_DOFS;

mod rational;

use rational::Rational;

/// The most states: two per mass and the Kanai–Tajimi filter's two.
pub const MAX_STATES: usize = 2 * MAX_DOFS + 2;

/// From this many masses on, the figures come from the chain's rational
/// transfer functions ([`rational`]) instead of the covariance matrix: the
/// dense solve of n² unknowns grows as n⁶, the rational route as n². For
/// the quarter car (n = 2) the covariance route is the faster, about twice
/// (docs/random-vibration.md).
const RATIONAL_FROM_DOFS: usize = 4;

/// How [`Stationary::solve`] finds the variances.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) enum Route {
    /// The covariance P of the Lyapunov equation: variances are cᵀ P c.
    Covariance,
    /// Åström's integral of each output's transfer N(s)/D(s).
    Rational,
}

/// The Euler–Mascheroni constant of Davenport's expected peak.
const EULER_GAMMA: f64 = 0.577_215_664_901_532_9;

/// A chain's damping: dashpots c_1..c_n beside its springs, or the full
/// matrix C (n × n, row-major) for damping given per mode.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Damped<'a> {
    /// The dashpots c_1..c_n (c_i joins masses i − 1 and i).
    Dashpots(&'a [f64]),
    /// C itself, acting on the motion relative to the ground.
    Matrix(&'a [f64]),
}

/// Where the white noise enters the chain.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Input {
    /// A force on mass `mass` (0-based), of PSD S0 in N²/(rad/s).
    Force {
        /// The forced mass, 0-based.
        mass: usize,
    },
    /// The ground's acceleration, of PSD S0 in (m/s²)²/(rad/s) (the white
    /// noise that drives the filter, with [`KanaiTajimi`]).
    BaseAcceleration,
    /// The ground's velocity, of PSD S0 in (m/s)²/(rad/s): the road of
    /// waviness 2 (ISO 8608), whose displacement PSD falls as 1/ω².
    BaseVelocity,
}

/// The Kanai–Tajimi filter of ground acceleration: the ground is the
/// absolute acceleration of a soil oscillator x_f'' + 2ζ_g ω_g x_f' + ω_g²
/// x_f = −w on white bedrock acceleration w, so a_g = −(2ζ_g ω_g x_f' +
/// ω_g² x_f), of PSD S0 (ω_g⁴ + 4ζ_g²ω_g²ω²) / ((ω_g² − ω²)² + 4ζ_g²ω_g²ω²).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct KanaiTajimi {
    /// The soil's frequency ω_g, rad/s.
    pub wg: f64,
    /// The soil's damping ratio ζ_g.
    pub zeta_g: f64,
}

/// A linear output y = c·s + d w of the state s and the input w.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Output {
    c: [f64; MAX_STATES],
    d: f64,
}

impl Output {
    const ZERO: Output = Output {
        c: [0.0; MAX_STATES],
        d: 0.0,
    };

    /// State `i` itself.
    fn state(i: usize) -> Output {
        let mut o = Output::ZERO;
        o.c[i] = 1.0;
        o
    }

    /// `self + f · other`.
    fn plus(mut self, f: f64, other: &Output) -> Output {
        for (a, b) in self.c.iter_mut().zip(&other.c) {
            *a += f * b;
        }
        self.d += f * other.d;
        self
    }
}

/// A chain driven by white noise: its state-space form and, once
/// [`Stationary::solve`]d, its stationary covariance. The matrices live in
/// the value and are overwritten per system, so a thread allocates once.
#[derive(Clone, Debug)]
pub struct Stationary {
    /// Masses.
    n: usize,
    /// States: 2n, and 2 more with the filter.
    states: usize,
    input: Input,
    filter: Option<KanaiTajimi>,
    /// A, row-major, `states × states` within `MAX_STATES × MAX_STATES`.
    a: Vec<f64>,
    b: [f64; MAX_STATES],
    /// The covariance P, row-major like `a`; NaN when there is none.
    p: Vec<f64>,
    /// The dense system of P's upper triangle, and its right-hand side.
    lu: Vec<f64>,
    rhs: Vec<f64>,
    /// The blocks and residuals of the second-order solve.
    scratch: Vec<f64>,
    /// The ground link's stiffness and damping (k_1, c_1).
    ground: (f64, f64),
    /// The route of the last solve, whether it found a stationary state,
    /// and the input's intensity 2π S0.
    route: Route,
    solved: bool,
    q: f64,
    /// The rational route's numerators and reduction.
    rational: Box<Rational>,
}

impl Default for Stationary {
    fn default() -> Self {
        Stationary::new()
    }
}

impl Stationary {
    /// Empty workspaces for chains of up to [`MAX_DOFS`] masses.
    pub fn new() -> Stationary {
        Stationary {
            n: 0,
            states: 0,
            input: Input::BaseAcceleration,
            filter: None,
            a: vec![0.0; MAX_STATES * MAX_STATES],
            b: [0.0; MAX_STATES],
            p: vec![f64::NAN; MAX_STATES * MAX_STATES],
            lu: Vec::new(),
            rhs: Vec::new(),
            scratch: Vec::new(),
            ground: (0.0, 0.0),
            route: Route::Covariance,
            solved: false,
            q: 0.0,
            rational: Rational::new(),
        }
    }

    /// Sets up the chain of masses `m`, link stiffnesses `k` and dampings
    /// `c` (link 1 joins the ground and mass 1, link i masses i − 1 and i),
    /// driven through `input` (and `filter`, for a ground acceleration), and
    /// solves for its stationary covariance under white noise of two-sided
    /// PSD `s0`. Returns whether there is one: false when the system is not
    /// asymptotically stable (an undamped mode, such as c = 0, has no
    /// stationary response), and every figure is then NaN.
    pub fn solve(
        &mut self,
        mkc: (&[f64], &[f64], &[f64]),
        input: Input,
        filter: Option<KanaiTajimi>,
        s0: f64,
    ) -> bool {
        let route = if mkc.0.len() >= RATIONAL_FROM_DOFS {
            Route::Rational
        } else {
            Route::Covariance
        };
        self.solve_by(route, mkc, input, filter, s0)
    }

    /// [`Stationary::solve`] for damping given as the full matrix C
    /// (`damping`, n × n row-major, symmetric), such as classical damping
    /// (C = M Φ diag(2ζ_r ω_r) Φᵀ M, or αM + βK), acting on the motion
    /// relative to the ground: by the covariance route, whatever n.
    pub fn solve_with_matrix(
        &mut self,
        (m, k, damping): (&[f64], &[f64], &[f64]),
        input: Input,
        filter: Option<KanaiTajimi>,
        s0: f64,
    ) -> bool {
        let n = m.len();
        assert!(damping.len() == n * n, "C is n × n");
        let none = [0.0; MAX_DOFS];
        self.assemble((m, k, &none[..n]), input, filter);
        let at = |i: usize, j: usize| i * MAX_STATES + j;
        let mut ground = 0.0;
        for j in 0..n {
            // −M⁻¹ C in the velocity rows; C ι is what a road's velocity
            // drives through the dampers.
            let row = &damping[j * n..(j + 1) * n];
            for (l, &c) in row.iter().enumerate() {
                self.a[at(n + j, n + l)] = -c / m[j];
            }
            let pull: f64 = row.iter().sum();
            if input == Input::BaseVelocity {
                self.b[n + j] = pull / m[j];
            }
            if j == 0 {
                ground = pull;
            }
        }
        self.ground = (k[0], ground);
        self.finish(Route::Covariance, (m, k, &none[..n]), input, filter, s0)
    }

    /// [`Stationary::solve`] by the given route.
    pub(crate) fn solve_by(
        &mut self,
        route: Route,
        mkc: (&[f64], &[f64], &[f64]),
        input: Input,
        filter: Option<KanaiTajimi>,
        s0: f64,
    ) -> bool {
        self.assemble(mkc, input, filter);
        self.finish(route, mkc, input, filter, s0)
    }

    /// The state-space form (A, b) of the chain (m, k, c) under `input`.
    fn assemble(
        &mut self,
        (m, k, c): (&[f64], &[f64], &[f64]),
        input: Input,
        filter: Option<KanaiTajimi>,
    ) {
        let n = m.len();
        assert!(n <= MAX_DOFS && k.len() == n && c.len() == n);
        let states = 2 * n + if filter.is_some() { 2 } else { 0 };
        self.n = n;
        self.states = states;
        self.input = input;
        self.filter = filter;
        self.ground = (k[0], c[0]);
        let (a, b) = (&mut self.a, &mut self.b);
        a[..states * MAX_STATES].fill(0.0);
        b.fill(0.0);
        let at = |i: usize, j: usize| i * MAX_STATES + j;
        for j in 0..n {
            a[at(j, n + j)] = 1.0;
            // Link j below mass j (to mass j − 1, or the ground), link j + 1 above.
            let (kb, cb) = (k[j], c[j]);
            let (ka, ca) = if j + 1 < n {
                (k[j + 1], c[j + 1])
            } else {
                (0.0, 0.0)
            };
            let row = n + j;
            a[at(row, j)] = -(kb + ka) / m[j];
            a[at(row, n + j)] = -(cb + ca) / m[j];
            if j > 0 {
                a[at(row, j - 1)] = kb / m[j];
                a[at(row, n + j - 1)] = cb / m[j];
            }
            if j + 1 < n {
                a[at(row, j + 1)] = ka / m[j];
                a[at(row, n + j + 1)] = ca / m[j];
            }
        }
        match (input, filter) {
            (Input::Force { mass }, _) => b[n + mass] = 1.0 / m[mass],
            (Input::BaseAcceleration, None) => b[n..2 * n].fill(-1.0),
            (Input::BaseAcceleration, Some(kt)) => {
                let (xf, vf) = (2 * n, 2 * n + 1);
                a[at(xf, vf)] = 1.0;
                a[at(vf, xf)] = -kt.wg * kt.wg;
                a[at(vf, vf)] = -2.0 * kt.zeta_g * kt.wg;
                b[vf] = -1.0;
                // −a_g = 2ζ_g ω_g v_f + ω_g² x_f on every mass.
                for j in 0..n {
                    a[at(n + j, xf)] = kt.wg * kt.wg;
                    a[at(n + j, vf)] = 2.0 * kt.zeta_g * kt.wg;
                }
            }
            (Input::BaseVelocity, _) => {
                b[..n].fill(-1.0);
                b[n] = c[0] / m[0];
            }
        }
    }

    /// Solves the assembled chain (m, k, c) by `route`.
    fn finish(
        &mut self,
        route: Route,
        mkc: (&[f64], &[f64], &[f64]),
        input: Input,
        filter: Option<KanaiTajimi>,
        s0: f64,
    ) -> bool {
        let (n, states) = (self.n, self.states);
        let q = std::f64::consts::TAU * s0;
        self.route = route;
        self.q = q;
        if route == Route::Rational {
            self.solved = self.rational.solve(mkc, input, filter);
            return self.solved;
        }
        let solved = if filter.is_none() {
            let (lu, rhs, scratch) = (&mut self.lu, &mut self.rhs, &mut self.scratch);
            second_order(n, &self.a, &self.b, q, lu, rhs, scratch, &mut self.p)
        } else {
            lyapunov(
                states,
                &self.a,
                &self.b,
                q,
                &mut self.lu,
                &mut self.rhs,
                &mut self.p,
            )
        };
        if !solved {
            self.p[..states * MAX_STATES].fill(f64::NAN);
        }
        self.solved = solved;
        solved
    }

    /// The variance of `o`: cᵀ P c, +∞ when white noise reaches it (d ≠ 0),
    /// NaN without a stationary state.
    fn variance(&self, o: &Output) -> f64 {
        let s = self.states;
        if !self.solved {
            return f64::NAN;
        }
        if o.d != 0.0 {
            return f64::INFINITY;
        }
        if self.route == Route::Rational {
            return self.rational_variance(o);
        }
        let mut v = 0.0;
        for i in 0..s {
            if o.c[i] == 0.0 {
                continue;
            }
            let row = &self.p[i * MAX_STATES..i * MAX_STATES + s];
            let dot: f64 = row.iter().zip(&o.c[..s]).map(|(p, c)| p * c).sum();
            v += o.c[i] * dot;
        }
        v.max(0.0)
    }

    /// [`Stationary::variance`] on the rational route, out of the short
    /// chains' hot path.
    #[inline(never)]
    fn rational_variance(&self, o: &Output) -> f64 {
        (self.q * self.rational.variance(&o.c[..self.states])).max(0.0)
    }

    /// The derivative of `o`: (Aᵀ c, c·b); `None` when it is infinite
    /// (white noise reaches `o` itself).
    fn derivative(&self, o: &Output) -> Option<Output> {
        if o.d != 0.0 {
            return None;
        }
        let s = self.states;
        let mut d = Output::ZERO;
        for i in 0..s {
            if o.c[i] == 0.0 {
                continue;
            }
            let row = &self.a[i * MAX_STATES..i * MAX_STATES + s];
            for (dk, aik) in d.c[..s].iter_mut().zip(row) {
                *dk += o.c[i] * aik;
            }
            d.d += o.c[i] * self.b[i];
        }
        Some(d)
    }

    /// The figures of `o` over `duration` (see [`Figures`]).
    fn figures(&self, o: &Output, duration: f64) -> Figures {
        let sigma = self.variance(o).sqrt();
        let rate_sigma = self
            .derivative(o)
            .map_or(f64::INFINITY, |d| self.variance(&d).sqrt());
        Figures::new(sigma, rate_sigma, duration)
    }

    /// Mass `j`'s displacement (relative to the ground under ground input).
    fn displacement(&self, j: usize) -> Output {
        Output::state(j)
    }

    /// Mass `j`'s velocity (relative under a ground acceleration, absolute
    /// otherwise: the one of the two that is stationary).
    fn velocity(&self, j: usize) -> Output {
        Output::state(self.n + j)
    }

    /// Mass `j`'s absolute acceleration.
    fn acceleration(&self, j: usize) -> Output {
        // The derivative of the velocity, a state: row n + j of A, and b's.
        let row = self.n + j;
        let mut o = Output::ZERO;
        o.c[..self.states]
            .copy_from_slice(&self.a[row * MAX_STATES..row * MAX_STATES + self.states]);
        o.d = self.b[row];
        if self.input == Input::BaseAcceleration {
            // The relative acceleration plus the ground's.
            o = o.plus(1.0, &self.ground_acceleration());
        }
        o
    }

    /// The ground's acceleration under [`Input::BaseAcceleration`].
    fn ground_acceleration(&self) -> Output {
        match self.filter {
            None => Output {
                d: 1.0,
                ..Output::ZERO
            },
            Some(kt) => {
                let mut o = Output::ZERO;
                o.c[2 * self.n] = -kt.wg * kt.wg;
                o.c[2 * self.n + 1] = -2.0 * kt.zeta_g * kt.wg;
                o
            }
        }
    }

    /// The travel of link `j` (0-based): y_j − y_{j−1}, or y_1 for the
    /// ground link.
    fn link_travel(&self, j: usize) -> Output {
        let o = Output::state(j);
        if j == 0 {
            o
        } else {
            o.plus(-1.0, &Output::state(j - 1))
        }
    }

    /// Mass `j`'s figures: displacement, velocity, acceleration, and the
    /// displacement's up-crossing rate and expected peak over `duration`.
    pub fn mass(&self, j: usize, duration: f64) -> MassFigures {
        let y = self.figures(&self.displacement(j), duration);
        MassFigures {
            rms_displacement: y.rms,
            rms_velocity: self.variance(&self.velocity(j)).sqrt(),
            rms_acceleration: self.variance(&self.acceleration(j)).sqrt(),
            zero_upcrossing_rate: y.upcrossing_rate,
            expected_peak: y.expected_peak,
        }
    }

    /// Link `j`'s travel (0-based; link 0 joins the ground and mass 1).
    pub fn link(&self, j: usize, duration: f64) -> Figures {
        self.figures(&self.link_travel(j), duration)
    }

    /// The RMS of the ground link's load k_1 y_1 + c_1 ẏ_1: the dynamic
    /// load the chain puts on the ground (a tyre's on the road); +∞ when
    /// c_1 > 0 under a ground velocity, whose white noise it then carries.
    pub fn rms_ground_load(&self) -> f64 {
        let (k1, c1) = self.ground;
        let y = self.link_travel(0);
        let load = if c1 == 0.0 {
            Output::ZERO.plus(k1, &y)
        } else {
            match self.derivative(&y) {
                Some(rate) => Output::ZERO.plus(k1, &y).plus(c1, &rate),
                None => return f64::INFINITY,
            }
        };
        self.variance(&load).sqrt()
    }

    /// The covariance entry P[i][j] (states in the order of the module doc).
    #[cfg(test)]
    pub fn covariance(&self, i: usize, j: usize) -> f64 {
        self.p[i * MAX_STATES + j]
    }
}

/// The figures of one output y.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Figures {
    /// σ_y.
    pub rms: f64,
    /// ν₀⁺ = σ_ẏ / (2π σ_y), per second; +∞ when ẏ is white.
    pub upcrossing_rate: f64,
    /// Davenport's expected largest peak over the duration T:
    /// σ_y (η + γ/η), η = √(2 ln(ν₀⁺ T)); NaN when ν₀⁺ T ≤ 1 (the formula
    /// has no meaning) or ν₀⁺ is infinite.
    pub expected_peak: f64,
}

impl Figures {
    /// From σ_y, σ_ẏ and the duration T.
    pub fn new(sigma: f64, rate_sigma: f64, duration: f64) -> Figures {
        let rate = rate_sigma / (std::f64::consts::TAU * sigma);
        let nt = rate * duration;
        let expected_peak = if nt.is_finite() && nt > 1.0 {
            let eta = (2.0 * nt.ln()).sqrt();
            sigma * (eta + EULER_GAMMA / eta)
        } else {
            f64::NAN
        };
        Figures {
            rms: sigma,
            upcrossing_rate: rate,
            expected_peak,
        }
    }
}

/// A mass's figures (see [`Stationary::mass`]).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MassFigures {
    /// σ of the displacement (relative to the ground under ground input).
    pub rms_displacement: f64,
    /// σ of the velocity (relative under a ground acceleration).
    pub rms_velocity: f64,
    /// σ of the absolute acceleration; +∞ when the white noise acts on the
    /// mass directly.
    pub rms_acceleration: f64,
    /// The displacement's mean rate of up-crossings of zero, ν₀⁺.
    pub zero_upcrossing_rate: f64,
    /// Davenport's expected largest peak of the displacement.
    pub expected_peak: f64,
}

/// The index of P[i][j], i ≤ j, among the n(n + 1)/2 unknowns.
fn unknown(i: usize, j: usize, n: usize) -> usize {
    let (i, j) = if i <= j { (i, j) } else { (j, i) };
    i * n - i * (i + 1) / 2 + j
}

/// Solves A P + P Aᵀ + q b bᵀ = 0 for the symmetric P (n states, `a`
/// row-major with stride [`MAX_STATES`]) into `p`, by Gaussian elimination
/// with partial pivoting on the n(n + 1)/2 entries of its upper triangle.
/// False when the system is singular to working precision (a pivot below
/// 1e-12 of the largest coefficient: A has eigenvalues λ_i + λ_j = 0, an
/// undamped mode) or the solution is not a covariance.
fn lyapunov(
    n: usize,
    a: &[f64],
    b: &[f64; MAX_STATES],
    q: f64,
    lu: &mut Vec<f64>,
    rhs: &mut Vec<f64>,
    p: &mut [f64],
) -> bool {
    let u = n * (n + 1) / 2;
    lu.clear();
    lu.resize(u * u, 0.0);
    rhs.clear();
    rhs.resize(u, 0.0);
    let at = |i: usize, j: usize| a[i * MAX_STATES + j];
    // Equation (i, j): Σ_k A_ik P_kj + Σ_k A_jk P_ik = −q b_i b_j.
    for i in 0..n {
        for j in i..n {
            let row = unknown(i, j, n) * u;
            for k in 0..n {
                let aik = at(i, k);
                if aik != 0.0 {
                    lu[row + unknown(k, j, n)] += aik;
                }
                let ajk = at(j, k);
                if ajk != 0.0 {
                    lu[row + unknown(i, k, n)] += ajk;
                }
            }
            rhs[unknown(i, j, n)] = -q * b[i] * b[j];
        }
    }
    if !eliminate(u, lu, rhs) {
        return false;
    }
    for i in 0..n {
        for j in 0..n {
            p[i * MAX_STATES + j] = rhs[unknown(i, j, n)];
        }
    }
    is_covariance(p, n)
}

/// Whether the `states` × `states` solution in `p` can be a covariance: a
/// finite, non-negative diagonal (a stable system's always is; a failed
/// solve's need not be).
fn is_covariance(p: &[f64], states: usize) -> bool {
    (0..states).all(|i| {
        let d = p[i * MAX_STATES + i];
        d.is_finite() && d >= -1e-12 * d.abs().max(1.0)
    })
}

/// Solves the dense `u × u` system `lu` x = `rhs` in place (x in `rhs`) by
/// Gaussian elimination with partial pivoting. False when it is singular to
/// working precision: a pivot below 1e-12 of the largest coefficient.
fn eliminate(u: usize, lu: &mut [f64], rhs: &mut [f64]) -> bool {
    let scale = lu.iter().fold(0.0f64, |s, x| s.max(x.abs()));
    if !(scale.is_finite() && scale > 0.0) {
        return false;
    }
    for col in 0..u {
        let (pivot, big) = (col..u)
            .map(|r| (r, lu[r * u + col].abs()))
            .fold((col, -1.0), |best, x| if x.1 > best.1 { x } else { best });
        if big <= 1e-12 * scale {
            return false;
        }
        if pivot != col {
            for x in 0..u {
                lu.swap(col * u + x, pivot * u + x);
            }
            rhs.swap(col, pivot);
        }
        let d = lu[col * u + col];
        for r in col + 1..u {
            let f = lu[r * u + col] / d;
            if f == 0.0 {
                continue;
            }
            for x in col + 1..u {
                lu[r * u + x] -= f * lu[col * u + x];
            }
            rhs[r] -= f * rhs[col];
        }
    }
    for col in (0..u).rev() {
        let mut s = rhs[col];
        for x in col + 1..u {
            s -= lu[col * u + x] * rhs[x];
        }
        rhs[col] = s / lu[col * u + col];
    }
    true
}

/// [`lyapunov`] for a chain without filter, in n² unknowns instead of
/// n(2n + 1): with P = [[X, Z], [Zᵀ, V]] and A = [[0, I], [F, G]], block
/// (1, 1) gives Z + Zᵀ = −q b_y b_yᵀ, so Z = S + W with S known and W
/// antisymmetric, and block (1, 2) gives V = −X Fᵀ − Z Gᵀ − q b_y b_vᵀ.
/// What is left is linear in X (symmetric) and W: V = Vᵀ (n(n − 1)/2
/// equations) and block (2, 2), F Z + G V + Zᵀ Fᵀ + V Gᵀ + q b_v b_vᵀ = 0
/// (n(n + 1)/2). Its matrix is found column by column from the residual at
/// each unit unknown (the residual is affine in them). `scratch` holds the
/// blocks and the residuals, reused.
#[allow(clippy::too_many_arguments)]
fn second_order(
    n: usize,
    a: &[f64],
    b: &[f64; MAX_STATES],
    q: f64,
    lu: &mut Vec<f64>,
    rhs: &mut Vec<f64>,
    scratch: &mut Vec<f64>,
    p: &mut [f64],
) -> bool {
    let u = n * n;
    let chain = SecondOrder { n, a, b, q };
    // X, Z and V, then the unknowns and two residuals.
    if scratch.len() < 6 * u {
        scratch.resize(6 * u, 0.0);
    }
    let (blocks, rest) = scratch.split_at_mut(3 * u);
    let (x, rest) = rest.split_at_mut(u);
    let (r0, rest) = rest.split_at_mut(u);
    let rk = &mut rest[..u];
    lu.clear();
    lu.resize(u * u, 0.0);
    x.fill(0.0);
    chain.residual(x, blocks, r0);
    for k in 0..u {
        x[k] = 1.0;
        chain.residual(x, blocks, rk);
        x[k] = 0.0;
        for r in 0..u {
            lu[r * u + k] = rk[r] - r0[r];
        }
    }
    rhs.clear();
    rhs.extend(r0.iter().map(|r| -r));
    if !eliminate(u, lu, rhs) {
        return false;
    }
    chain.blocks(rhs, blocks);
    let (xm, rest) = blocks.split_at(u);
    let (z, v) = rest.split_at(u);
    for i in 0..n {
        for j in 0..n {
            p[i * MAX_STATES + j] = xm[i * n + j];
            p[i * MAX_STATES + n + j] = z[i * n + j];
            p[(n + j) * MAX_STATES + i] = z[i * n + j];
            // V is symmetric to rounding; its upper triangle is kept.
            let vij = if i <= j { v[i * n + j] } else { v[j * n + i] };
            p[(n + i) * MAX_STATES + n + j] = vij;
        }
    }
    is_covariance(p, 2 * n)
}

/// The chain of [`second_order`]: A = [[0, I], [F, G]] and b = [b_y; b_v].
struct SecondOrder<'a> {
    n: usize,
    a: &'a [f64],
    b: &'a [f64; MAX_STATES],
    q: f64,
}

impl SecondOrder<'_> {
    fn f(&self, i: usize, j: usize) -> f64 {
        self.a[(self.n + i) * MAX_STATES + j]
    }

    fn g(&self, i: usize, j: usize) -> f64 {
        self.a[(self.n + i) * MAX_STATES + self.n + j]
    }

    /// X, Z and V (row-major n × n each, in `out`) of the unknowns `x`:
    /// X's upper triangle, then W's strict one.
    fn blocks(&self, x: &[f64], out: &mut [f64]) {
        let (n, q) = (self.n, self.q);
        let (by, bv) = (&self.b[..n], &self.b[n..2 * n]);
        let (xm, rest) = out.split_at_mut(n * n);
        let (z, v) = rest.split_at_mut(n * n);
        let mut k = 0;
        for i in 0..n {
            for j in i..n {
                xm[i * n + j] = x[k];
                xm[j * n + i] = x[k];
                k += 1;
            }
        }
        for i in 0..n {
            z[i * n + i] = -q * by[i] * by[i] / 2.0;
            for j in i + 1..n {
                let s = -q * by[i] * by[j] / 2.0;
                z[i * n + j] = s + x[k];
                z[j * n + i] = s - x[k];
                k += 1;
            }
        }
        for i in 0..n {
            for j in 0..n {
                let mut s = -q * by[i] * bv[j];
                for l in 0..n {
                    s -= xm[i * n + l] * self.f(j, l) + z[i * n + l] * self.g(j, l);
                }
                v[i * n + j] = s;
            }
        }
    }

    /// The residuals of the unknowns `x` into `out`: V − Vᵀ above the
    /// diagonal, then block (2, 2)'s upper triangle; `blocks` is scratch.
    fn residual(&self, x: &[f64], blocks: &mut [f64], out: &mut [f64]) {
        let (n, q) = (self.n, self.q);
        let bv = &self.b[n..2 * n];
        self.blocks(x, blocks);
        let (z, v) = blocks[n * n..].split_at(n * n);
        let mut k = 0;
        for i in 0..n {
            for j in i + 1..n {
                out[k] = v[i * n + j] - v[j * n + i];
                k += 1;
            }
        }
        for i in 0..n {
            for j in i..n {
                // (F Z + G V)_ij + (F Z + G V)_ji, and q b_v b_vᵀ.
                let mut s = q * bv[i] * bv[j];
                for l in 0..n {
                    s += self.f(i, l) * z[l * n + j] + self.g(i, l) * v[l * n + j];
                    s += self.f(j, l) * z[l * n + i] + self.g(j, l) * v[l * n + i];
                }
                out[k] = s;
                k += 1;
            }
        }
    }
}

#[cfg(test)]
mod tests;
