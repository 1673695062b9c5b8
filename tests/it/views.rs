//! The named views of the 2-mass chain: the tuned mass damper against Den
//! Hartog's theory, the quarter car against its closed form, its stiff-tyre
//! limit and its invariant point, and both views against the chain grid they
//! map onto.

use msd_sweep::grid::{Grid, Limits, parse};
use msd_sweep::internals::engine::kernel::{Kernel, Rows};
use msd_sweep::models::{absorber, quarter_car};
use msd_sweep::physics::chain::{self, Chain, ChainWorkspace, Excitation};

fn grid(text: &str) -> Grid {
    parse(text, "g", Limits::default()).unwrap_or_else(|e| panic!("{e}\n{text}"))
}

fn rows(g: &Grid) -> Rows {
    Kernel::new(g).rows(0, g.rows)
}

use crate::common::{Rng, close, rel};

/// A small complex number type for the closed forms written out here.
#[derive(Clone, Copy, Debug)]
struct C(f64, f64);

impl C {
    fn add(self, o: C) -> C {
        C(self.0 + o.0, self.1 + o.1)
    }
    fn sub(self, o: C) -> C {
        C(self.0 - o.0, self.1 - o.1)
    }
    fn mul(self, o: C) -> C {
        C(self.0 * o.0 - self.1 * o.1, self.0 * o.1 + self.1 * o.0)
    }
    fn div(self, o: C) -> C {
        let d = o.0 * o.0 + o.1 * o.1;
        C(
            (self.0 * o.0 + self.1 * o.1) / d,
            (self.1 * o.0 - self.0 * o.1) / d,
        )
    }
    fn abs(self) -> f64 {
        self.0.hypot(self.1)
    }
}

/// The 2×2 solve of (K − w²M + i w C) X = F written out by Cramer's rule:
/// (X1, X2) for m1, m2, k1, k2, c1, c2 and the right-hand side (F1, F2).
#[allow(clippy::too_many_arguments)]
fn two_mass(m1: f64, m2: f64, k1: f64, k2: f64, c1: f64, c2: f64, w: f64, f: (C, C)) -> (C, C) {
    let s1 = C(k1, w * c1);
    let s2 = C(k2, w * c2);
    let z11 = s1.add(s2).sub(C(w * w * m1, 0.0));
    let z22 = s2.sub(C(w * w * m2, 0.0));
    let z12 = C(-s2.0, -s2.1);
    let det = z11.mul(z22).sub(z12.mul(z12));
    let x1 = f.0.mul(z22).sub(z12.mul(f.1)).div(det);
    let x2 = z11.mul(f.1).sub(z12.mul(f.0)).div(det);
    (x1, x2)
}

fn list(v: &[f64]) -> String {
    let items: Vec<String> = v.iter().map(|x| format!("{x:?}")).collect();
    format!("[{}]", items.join(", "))
}

// ---------------------------------------------------------------- absorber

/// Den Hartog's fixed points: with tuning 1/(1+mu) every absorber damping
/// gives the primary the amplification sqrt(1 + 2/mu) at
/// wf/ωn = sqrt((1 ± sqrt(mu/(2+mu)))/(1+mu)).
#[test]
fn every_absorber_damping_passes_through_den_hartogs_fixed_points() {
    let (m, k) = (2.0f64, 8.0f64);
    let wn = (k / m).sqrt();
    for mu in [0.01f64, 0.05, 0.2, 0.5, 1.0] {
        let r = (mu / (2.0 + mu)).sqrt();
        let points = [
            wn * ((1.0 - r) / (1.0 + mu)).sqrt(),
            wn * ((1.0 + r) / (1.0 + mu)).sqrt(),
        ];
        let g = grid(&format!(
            "model = \"absorber\"\n[parameters]\nm = {m:?}\nk = {k:?}\nmu = {mu:?}\n\
             tuning = {:?}\nzeta_a = [0.0, 0.01, 0.1, 0.3, 1.0, 10.0]\nf0 = 3.0\nwf = {}\n",
            1.0 / (1.0 + mu),
            list(&points)
        ));
        let all = rows(&g);
        let expected = (1.0 + 2.0 / mu).sqrt();
        let amplification = all.column(&g, "primary_amplification");
        let amplitude = all.column(&g, "primary_amplitude");
        assert_eq!(amplification.len(), 12);
        for (i, (&a, &x)) in amplification.iter().zip(amplitude).enumerate() {
            close(a, expected, 1e-11, &format!("mu {mu} row {i}"));
            // The amplification is the amplitude over the static deflection f0/k.
            close(x, a * 3.0 / k, 1e-13, &format!("mu {mu} row {i} amplitude"));
        }
    }
}

/// The two local maxima of |X1| of an absorber, from a fine scan refined by
/// golden sections (independent of the peak search), as amplifications.
fn two_peaks(mu: f64, tuning: f64, zeta_a: f64) -> (f64, f64) {
    let p = absorber::chain_parameters(1.0, 1.0, 0.0, mu, tuning, zeta_a, 1.0);
    let c = Chain::new(
        &p[0..2],
        &p[2..4],
        &p[4..6],
        Excitation::Force { mass: 1 },
        1.0,
    );
    let amp = |w: f64| {
        let (mut a, mut ph) = ([0.0; 2], [0.0; 2]);
        c.response(w, &mut a, &mut ph, None);
        a[0]
    };
    let n = 20000;
    let ws: Vec<f64> = (0..=n).map(|i| 2.0 * i as f64 / n as f64).collect();
    let vals: Vec<f64> = ws.iter().map(|&w| amp(w)).collect();
    let mut maxima = Vec::new();
    for i in 1..n {
        if vals[i] > vals[i - 1] && vals[i] >= vals[i + 1] {
            let (mut lo, mut hi) = (ws[i - 1], ws[i + 1]);
            let g = 0.5 * (5f64.sqrt() - 1.0);
            for _ in 0..80 {
                let (a, b) = (hi - g * (hi - lo), lo + g * (hi - lo));
                if amp(a) < amp(b) {
                    lo = a;
                } else {
                    hi = b;
                }
            }
            maxima.push(amp(0.5 * (lo + hi)));
        }
    }
    assert_eq!(maxima.len(), 2, "mu {mu}: {maxima:?}");
    (maxima[0], maxima[1])
}

/// Den Hartog's optimum: tuning 1/(1+mu), zeta_a = sqrt(3 mu/(8 (1+mu))).
///
/// With zeta_a = ca/(2·ma·ωa), the absorber's own critical damping, the
/// optimum is sqrt(3 mu/(8 (1+mu))); sqrt(3 mu/(8 (1+mu)³)) is the same
/// optimum written for c/(2·ma·ωn), and it is not the optimum here.
fn optimum(mu: f64) -> (f64, f64) {
    (1.0 / (1.0 + mu), (3.0 * mu / (8.0 * (1.0 + mu))).sqrt())
}

#[test]
fn den_hartogs_optimum_damping_gives_equal_peaks() {
    let mut ws = ChainWorkspace::new();
    for mu in [0.01, 0.02, 0.05, 0.1, 0.2, 0.3, 0.5] {
        let (tuning, zeta_a) = optimum(mu);
        let g = grid(&format!(
            "model = \"absorber\"\n[parameters]\nm = 1.0\nk = 1.0\nmu = {mu:?}\n\
             tuning = {tuning:?}\nzeta_a = {zeta_a:?}\nwf = 1.0\n"
        ));
        let all = rows(&g);
        let peak = all.column(&g, "peak_primary_amplification")[0];
        let count = all.column(&g, "primary_resonance_count")[0];
        let (lower, upper) = two_peaks(mu, tuning, zeta_a);
        let theory = (1.0 + 2.0 / mu).sqrt();
        // The exact peak is the larger of the two, and there are two.
        assert_eq!(count, 2.0, "mu {mu}");
        close(peak, lower.max(upper), 1e-9, &format!("mu {mu} peak"));
        // The two peaks are equal, within 0.5 %, for every mass ratio, and
        // at the fixed points' height sqrt(1 + 2/mu) within 1 %.
        assert!(
            rel(lower, upper) <= 0.005,
            "mu {mu}: peaks {lower} and {upper}"
        );
        assert!(rel(peak, theory) <= 0.01, "mu {mu}: {peak} vs {theory}");
        if mu == 0.05 {
            assert!((lower - 6.4075).abs() < 1e-4, "{lower}");
            assert!((upper - 6.4084).abs() < 1e-4, "{upper}");
        }
        if mu == 0.5 {
            assert!((lower - 2.245).abs() < 1e-3, "{lower}");
            assert!((upper - 2.253).abs() < 1e-3, "{upper}");
        }
        // The peak search itself agrees, whatever the drive.
        let p = absorber::chain_parameters(1.0, 1.0, 0.0, mu, tuning, zeta_a, -4.0);
        let c = Chain::new(
            &p[0..2],
            &p[2..4],
            &p[4..6],
            Excitation::Force { mass: 1 },
            p[6],
        );
        let modes = chain::modes(&c, 1e-9, &mut ws);
        close(
            chain::peaks(&c, &modes, &mut ws).peaks()[0].amplitude,
            4.0 * peak,
            1e-12,
            "drive",
        );
        eprintln!(
            "mu {mu}: zeta_a {zeta_a:.4}, peaks {lower:.4} and {upper:.4}, exact maximum {peak:.4}, Den Hartog {theory:.4}"
        );
    }
}

#[test]
fn an_absorber_locked_by_heavy_damping_is_one_mass_and_an_undamped_one_cancels_the_primary() {
    // zeta_a → ∞: the absorber moves with the primary, one mass (1+mu)m on k.
    let (m, k, mu) = (2.0, 8.0, 0.1);
    let wf = [0.0, 0.5, 1.0, 1.5, 2.5, 3.0, 4.0];
    let g = grid(&format!(
        "model = \"absorber\"\n[parameters]\nm = {m:?}\nk = {k:?}\nmu = {mu:?}\n\
         tuning = 1.0\nzeta_a = 1e7\nf0 = 2.0\nwf = {}\n",
        list(&wf)
    ));
    let all = rows(&g);
    let amp = all.column(&g, "primary_amplitude");
    let stroke = all.column(&g, "absorber_stroke");
    for (i, &w) in wf.iter().enumerate() {
        let one = 2.0 / (k - w * w * (1.0 + mu) * m).abs();
        close(amp[i], one, 1e-6, &format!("wf {w}"));
        // The stroke is tiny, and exact: the closed form of the 2×2 solve.
        let p = absorber::chain_parameters(m, k, 0.0, mu, 1.0, 1e7, 2.0);
        let (x1, x2) = two_mass(
            p[0],
            p[1],
            p[2],
            p[3],
            p[4],
            p[5],
            w,
            (C(1.0, 0.0), C(0.0, 0.0)),
        );
        // X2 − X1 = w² m2 / det, without the cancellation of the difference.
        let det = x2.div(C(p[3], w * p[5]));
        let exact = C(w * w * p[1], 0.0).mul(det).abs() * 2.0;
        assert!(stroke[i] <= 1e-5 * amp[i].max(1e-300) || w == 0.0);
        close(stroke[i], exact, 1e-12, &format!("stroke at wf {w}"));
        let _ = x1;
    }
    // zeta_a = 0: two undamped resonances and an antiresonance at ωa.
    let (tuning, wn) = (0.9, (k / m).sqrt());
    let wa = tuning * wn;
    let g = grid(&format!(
        "model = \"absorber\"\n[parameters]\nm = {m:?}\nk = {k:?}\nmu = {mu:?}\n\
         tuning = {tuning:?}\nzeta_a = 0.0\nwf = {}\n",
        list(&[wa, 0.5 * wa])
    ));
    let all = rows(&g);
    assert_eq!(all.column(&g, "peak_primary_amplitude")[0], f64::INFINITY);
    assert_eq!(all.column(&g, "primary_resonance_count")[0], 2.0);
    let amp = all.column(&g, "primary_amplitude");
    assert!(amp[0] <= 1e-12, "X1 at the antiresonance: {}", amp[0]);
    assert!(amp[1] > 0.1);
    // There the absorber holds the force alone: |X2| = f0/ka.
    let ka = mu * m * wa * wa;
    close(
        all.column(&g, "absorber_amplitude")[0],
        1.0 / ka,
        1e-12,
        "absorber at ωa",
    );
}

#[test]
fn a_sweep_of_tuning_and_damping_finds_den_hartogs_optimum() {
    let mu = 0.05;
    let g = grid(&format!(
        "model = \"absorber\"\n[parameters]\nm = 1.0\nk = 1.0\nmu = {mu:?}\n\
         tuning = {{ start = 0.90, stop = 1.00, num = 51 }}\n\
         zeta_a = {{ start = 0.05, stop = 0.25, num = 41 }}\nwf = 1.0\n"
    ));
    let all = rows(&g);
    let peak = all.column(&g, "peak_primary_amplification");
    let best = (0..peak.len())
        .min_by(|&a, &b| peak[a].total_cmp(&peak[b]))
        .unwrap();
    let (tuning, zeta_a) = (all.params[4][best], all.params[5][best]);
    let (t_opt, z_opt) = optimum(mu);
    assert!(rel(tuning, t_opt) <= 0.01, "tuning {tuning} vs {t_opt}");
    assert!(rel(zeta_a, z_opt) <= 0.15, "zeta_a {zeta_a} vs {z_opt}");
    let theory = (1.0 + 2.0 / mu).sqrt();
    assert!(
        rel(peak[best], theory) <= 0.01,
        "{} vs {theory}",
        peak[best]
    );
    // And the optimum beats the corners of the sweep by far.
    assert!(peak[0] > 1.5 * peak[best]);
}

/// Both views compute what the chain grid they map onto computes.
#[test]
fn the_views_are_their_chains() {
    let mut rng = Rng(7);
    for case in 0..8 {
        let x: Vec<f64> = (0..7).map(|_| rng.log_uniform(0.05, 20.0)).collect();
        let wf = "wf = { start = 0.0, stop = 6.0, num = 61 }";
        let (view, chain_params, base, names) = if case % 2 == 0 {
            let p = absorber::chain_parameters(x[0], x[1], x[2], x[3], x[4], x[5], x[6]);
            (
                format!(
                    "model = \"absorber\"\n[parameters]\nm = {:?}\nk = {:?}\nc = {:?}\nmu = {:?}\n\
                     tuning = {:?}\nzeta_a = {:?}\nf0 = {:?}\n{wf}\n",
                    x[0], x[1], x[2], x[3], x[4], x[5], x[6]
                ),
                p,
                false,
                [
                    ("wn_2", "wn_2"),
                    ("zeta_1", "zeta_1"),
                    ("peak_primary_amplitude", "peak_amplitude_1"),
                    ("primary_resonance_frequency", "resonance_frequency_1"),
                    ("primary_amplitude", "amplitude_1"),
                    ("absorber_phase", "phase_2"),
                ],
            )
        } else {
            let p = quarter_car::chain_parameters(x[0], x[1], x[2], x[3], x[4], x[5], x[6]);
            (
                format!(
                    "model = \"quarter_car\"\n[parameters]\nms = {:?}\nmu_s = {:?}\nks = {:?}\n\
                     cs = {:?}\nkt = {:?}\nct = {:?}\nz0 = {:?}\n{wf}\n",
                    x[0], x[1], x[2], x[3], x[4], x[5], x[6]
                ),
                p,
                true,
                [
                    ("body_bounce_frequency", "wn_1"),
                    ("wheel_hop_frequency", "wn_2"),
                    ("peak_body_amplitude", "peak_amplitude_2"),
                    ("body_resonance_frequency", "resonance_frequency_2"),
                    ("body_transmissibility", "transmissibility_2"),
                    ("zeta_2", "zeta_2"),
                ],
            )
        };
        let p = chain_params;
        let chain_grid = format!(
            "model = \"chain\"\ndofs = 2\nexcitation = \"{}\"\n[parameters]\nm1 = {:?}\nm2 = {:?}\n\
             k1 = {:?}\nk2 = {:?}\nc1 = {:?}\nc2 = {:?}\n{} = {:?}\n{wf}\n",
            if base { "base" } else { "force" },
            p[0],
            p[1],
            p[2],
            p[3],
            p[4],
            p[5],
            if base { "u0" } else { "f0" },
            p[6]
        );
        let (gv, gc) = (grid(&view), grid(&chain_grid));
        let (a, b) = (rows(&gv), rows(&gc));
        for (v, c) in names {
            let (x, y) = (a.column(&gv, v), b.column(&gc, c));
            assert_eq!(x.len(), y.len());
            for (i, (&x, &y)) in x.iter().zip(y).enumerate() {
                assert!(
                    x.to_bits() == y.to_bits() || (x.is_nan() && y.is_nan()),
                    "case {case} {v} row {i}: {x} vs {c} {y}"
                );
            }
        }
    }
}

// ------------------------------------------------------------- quarter car

/// Every response column of the quarter car against the 2×2 closed form.
#[test]
fn the_quarter_car_matches_its_closed_form() {
    let mut rng = Rng(11);
    for case in 0..20 {
        let ms = rng.log_uniform(100.0, 600.0);
        let mu_s = rng.log_uniform(20.0, 80.0);
        let ks = rng.log_uniform(1e4, 1e5);
        let cs = if case == 0 {
            0.0
        } else {
            rng.log_uniform(100.0, 1e4)
        };
        let kt = rng.log_uniform(1e5, 5e5);
        let ct = if case % 3 == 0 {
            0.0
        } else {
            rng.log_uniform(10.0, 500.0)
        };
        let z0 = rng.log_uniform(1e-3, 0.1);
        let g = grid(&format!(
            "model = \"quarter_car\"\n[parameters]\nms = {ms:?}\nmu_s = {mu_s:?}\nks = {ks:?}\n\
             cs = {cs:?}\nkt = {kt:?}\nct = {ct:?}\nz0 = {z0:?}\n\
             f_hz = {{ start = 0.3, stop = 25.0, num = 97 }}\n"
        ));
        let all = rows(&g);
        let wf = &all.params[7];
        let col = |name| all.column(&g, name);
        for (i, &w) in wf.iter().enumerate() {
            let s1 = C(kt, w * ct);
            let (xu, xs) = two_mass(mu_s, ms, kt, ks, ct, cs, w, (s1, C(0.0, 0.0)));
            let what = |name: &str| format!("case {case} {name} at wf {w}");
            close(col("body_transmissibility")[i], xs.abs(), 1e-11, &what("T"));
            close(
                col("body_acceleration")[i],
                z0 * w * w * xs.abs(),
                1e-11,
                &what("acc"),
            );
            let travel = xs.sub(xu).abs() * z0;
            let tyre = xu.sub(C(1.0, 0.0)).abs() * z0;
            close(col("suspension_travel")[i], travel, 1e-9, &what("travel"));
            close(col("tyre_deflection")[i], tyre, 1e-9, &what("tyre"));
            close(
                col("dynamic_tyre_load")[i],
                s1.abs() * tyre,
                1e-9,
                &what("load"),
            );
        }
    }
}

#[test]
fn a_stiff_tyre_leaves_the_body_on_its_suspension() {
    // kt → ∞: the wheel follows the road, and the body is one mass on the
    // suspension with a moving base (the mechanical model's transmissibility).
    let (ms, ks, cs) = (300.0f64, 2e4f64, 1500.0f64);
    let wf = "wf = { start = 0.5, stop = 60.0, num = 120 }";
    let car = grid(&format!(
        "model = \"quarter_car\"\n[parameters]\nms = {ms:?}\nmu_s = 40.0\nks = {ks:?}\n\
         cs = {cs:?}\nkt = 1e13\n{wf}\n"
    ));
    let one = grid(&format!(
        "[parameters]\nm = {ms:?}\nk = {ks:?}\nc = {cs:?}\n{wf}\n"
    ));
    let (a, b) = (rows(&car), rows(&one));
    let t = a.column(&car, "body_transmissibility");
    let t1 = b.metric(msd_sweep::internals::columns::Metric::Transmissibility);
    for (i, (&x, &y)) in t.iter().zip(t1).enumerate() {
        close(x, y, 1e-6, &format!("row {i}"));
    }
    close(
        a.column(&car, "body_bounce_frequency")[0],
        (ks / ms).sqrt(),
        1e-6,
        "body bounce",
    );
}

#[test]
fn every_suspension_crosses_at_the_wheel_hop_invariant_point() {
    // ct = 0, wf = sqrt(kt/mu_s): body transmissibility mu_s/ms, whatever ks, cs.
    let (ms, mu_s, kt) = (350.0f64, 45.0f64, 2.2e5f64);
    let w = (kt / mu_s).sqrt();
    let g = grid(&format!(
        "model = \"quarter_car\"\n[parameters]\nms = {ms:?}\nmu_s = {mu_s:?}\n\
         ks = [1e4, 2e4, 4e4, 8e4]\ncs = [0.0, 300.0, 1000.0, 3000.0, 1e4]\nkt = {kt:?}\nwf = {w:?}\n"
    ));
    let all = rows(&g);
    let t = all.column(&g, "body_transmissibility");
    assert_eq!(t.len(), 20);
    for (i, &x) in t.iter().enumerate() {
        close(x, mu_s / ms, 1e-12, &format!("row {i}"));
    }
}

/// The exact peak of the body's acceleration against a dense scan: the scan
/// never exceeds it, a finite frequency attains it, and +inf is the limit.
#[test]
fn peak_body_acceleration_is_the_maximum_of_a_dense_scan() {
    let mut rng = Rng(5);
    let mut limits = 0;
    for case in 0..40 {
        let ms = rng.log_uniform(100.0, 600.0);
        let mu_s = rng.log_uniform(20.0, 80.0);
        let ks = rng.log_uniform(1e4, 1e5);
        let cs = rng.log_uniform(10.0, 3e4);
        let kt = rng.log_uniform(1e5, 5e5);
        let ct = if case % 2 == 0 {
            0.0
        } else {
            rng.log_uniform(10.0, 3e4)
        };
        let p = quarter_car::chain_parameters(ms, mu_s, ks, cs, kt, ct, 1.0);
        let c = Chain::new(&p[0..2], &p[2..4], &p[4..6], Excitation::Base, 1.0);
        let mut ws = ChainWorkspace::new();
        let modes = chain::modes(&c, 1e-9, &mut ws);
        let peak = chain::weighted_peak(&c, &modes, &mut ws, 1, 2);
        let acc = |w: f64| {
            let (mut a, mut ph) = ([0.0; 2], [0.0; 2]);
            c.response(w, &mut a, &mut ph, None);
            w * w * a[1]
        };
        let top = 50.0 * (kt / mu_s).sqrt();
        let scan = (1..=200_000)
            .map(|i| acc(top * i as f64 / 200_000.0))
            .fold(0.0, f64::max);
        let what = format!("case {case}: {peak:?}, scan {scan}");
        assert!(scan <= peak.amplitude * (1.0 + 1e-9), "{what}");
        match peak.frequency {
            Some(f) if f.is_finite() => close(acc(f), peak.amplitude, 1e-12, &what),
            Some(_) => {
                limits += 1;
                close(peak.amplitude, ct * cs / (mu_s * ms), 1e-12, &what);
                close(acc(1e9), peak.amplitude, 1e-6, &what);
            }
            None => panic!("{what}"),
        }
    }
    // Heavy tyre and suspension damping make the limit the supremum somewhere.
    assert!(limits > 0, "no case had its supremum at wf → ∞");
}

/// The link travel and force from the momentum balance equal the plain
/// differences of the solved amplitudes (where those do not cancel), for
/// chains of several masses, driven by a force on any mass or by the ground.
#[test]
fn link_travel_and_force_are_the_differences_of_the_amplitudes() {
    let mut rng = Rng(3);
    for case in 0..30 {
        let n = 1 + case % 5;
        let m: Vec<f64> = (0..n).map(|_| rng.log_uniform(0.2, 5.0)).collect();
        let k: Vec<f64> = (0..n).map(|_| rng.log_uniform(0.2, 5.0)).collect();
        let c: Vec<f64> = (0..n).map(|_| rng.log_uniform(0.01, 1.0)).collect();
        let excitation = if case % 3 == 0 {
            Excitation::Base
        } else {
            Excitation::Force { mass: 1 + case % n }
        };
        let chain = Chain::new(&m, &k, &c, excitation, 1.0);
        let wf: Vec<f64> = (0..40).map(|i| 0.1 * i as f64).collect();
        let mut seen = 0;
        chain.unit_rows(&wf, |row, x| {
            let x = x.expect("a damped chain is never singular");
            let w = wf[row];
            for link in 0..n {
                let below = match (link, excitation) {
                    (0, Excitation::Base) => faer::c64::new(1.0, 0.0),
                    (0, _) => faer::c64::new(0.0, 0.0),
                    _ => x[link - 1],
                };
                let diff = x[link] - below;
                let (travel, force) = chain.link(w, x, link);
                let what = format!("case {case} link {link} wf {w}");
                let scale = x[link].norm().max(below.norm());
                assert!((travel - diff).norm() <= 1e-12 * scale, "{what}");
                let s = faer::c64::new(k[link], w * c[link]);
                assert!(
                    (force - s * diff).norm() <= 1e-12 * scale * s.norm(),
                    "{what}"
                );
            }
            seen += 1;
        });
        assert_eq!(seen, wf.len());
    }
}

/// A view's grid is checked in the view's own words: its parameters, their
/// rules, the chain keys it does not take and the groups it does not have.
#[test]
fn bad_view_grids_are_refused_in_their_own_words() {
    let refused = |text: &str| -> String {
        match parse(text, "g", Limits::default()) {
            Ok(_) => panic!("accepted:\n{text}"),
            Err(e) => e.to_string(),
        }
    };
    let e =
        refused("model = \"absorber\"\n[parameters]\nm = 1.0\nk = 1.0\nmu = 0.0\ntuning = 1.0\n");
    assert!(
        e.contains("line 5") && e.contains("mu") && e.contains("> 0"),
        "{e}"
    );
    let e = refused("model = \"absorber\"\n[parameters]\nm = 1.0\nk = 1.0\ntuning = 1.0\n");
    assert!(e.contains("mu"), "{e}");
    let e = refused(
        "model = \"absorber\"\ndofs = 2\n[parameters]\nm = 1.0\nk = 1.0\nmu = 0.1\ntuning = 1.0\n",
    );
    assert!(e.contains("line 2") && e.contains("dofs"), "{e}");
    let e = refused(
        "model = \"quarter_car\"\n[parameters]\nms = 300.0\nmu_s = 40.0\nks = 2e4\ncs = -1.0\nkt = 2e5\n",
    );
    assert!(
        e.contains("line 6") && e.contains("cs") && e.contains(">= 0"),
        "{e}"
    );
    let e = refused(
        "model = \"quarter_car\"\n[parameters]\nms = 300.0\nmu_s = 40.0\nks = 2e4\ncs = 1.0\nkt = 2e5\nm3 = 1.0\n",
    );
    assert!(e.contains("line 8") && e.contains("m3"), "{e}");
    let e = refused(
        "model = \"quarter_car\"\n[parameters]\nms = 300.0\nmu_s = 40.0\nks = 2e4\ncs = 1.0\nkt = 2e5\n\
         [metrics]\ngroups = [\"transient\"]\n",
    );
    assert!(e.contains("transient"), "{e}");
}

/// Where the plain difference loses digits, the link columns do not: the
/// tyre of a car on a slow swell (the wheel follows the road, |Xu − 1| ≪ 1)
/// against the closed form of the 2×2 solve without the difference,
/// Xu − 1 = w² (mu_s·Xu + ms·Xs) / (kt + i w ct); and the peak ratios do not
/// depend on how small or large the drive is.
#[test]
fn link_columns_and_peak_ratios_keep_their_digits() {
    let (ms, mu_s, ks, cs, kt, ct) = (300.0f64, 40.0f64, 2e4f64, 1500.0f64, 2e5f64, 50.0f64);
    let wf = [1e-4, 1e-3, 0.01, 0.1, 1.0];
    let g = grid(&format!(
        "model = \"quarter_car\"\n[parameters]\nms = {ms:?}\nmu_s = {mu_s:?}\nks = {ks:?}\n\
         cs = {cs:?}\nkt = {kt:?}\nct = {ct:?}\nz0 = 1.0\nwf = {}\n",
        list(&wf)
    ));
    let all = rows(&g);
    let tyre = all.column(&g, "tyre_deflection");
    let travel = all.column(&g, "suspension_travel");
    for (i, &w) in wf.iter().enumerate() {
        let s1 = C(kt, w * ct);
        let (xu, xs) = two_mass(mu_s, ms, kt, ks, ct, cs, w, (s1, C(0.0, 0.0)));
        let exact = C(w * w * mu_s, 0.0)
            .mul(xu)
            .add(C(w * w * ms, 0.0).mul(xs))
            .div(s1)
            .abs();
        close(tyre[i], exact, 1e-12, &format!("tyre at wf {w}"));
        // Suspension travel: (ks + i w cs)(Xs − Xu) = w² ms Xs.
        let exact = C(w * w * ms, 0.0).mul(xs).div(C(ks, w * cs)).abs();
        close(travel[i], exact, 1e-12, &format!("travel at wf {w}"));
    }
    // The plain difference would have lost about half the digits at 1e-4.
    let (xu, _) = two_mass(
        mu_s,
        ms,
        kt,
        ks,
        ct,
        cs,
        1e-4,
        (C(kt, 1e-4 * ct), C(0.0, 0.0)),
    );
    assert!(tyre[0] < 1e-9 && xu.abs() > 0.999);
    // Den Hartog's peak ratio for tiny, unit and huge forces.
    let peak = |f0: f64| {
        let g = grid(&format!(
            "model = \"absorber\"\n[parameters]\nm = 1.0\nk = 1.0\nmu = 0.05\ntuning = 0.95\n\
             zeta_a = 0.1\nf0 = {f0:?}\nwf = 1.0\n"
        ));
        rows(&g).column(&g, "peak_primary_amplification")[0]
    };
    let unit = peak(1.0);
    for f0 in [1e-320, 1e-200, -3.0, 1e200, 1e307] {
        close(peak(f0), unit, 1e-13, &format!("f0 = {f0:e}"));
    }
}
