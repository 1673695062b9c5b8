//! The series RLC view: every electrical column against its mechanical twin
//! through the map L ↔ m, R ↔ c, 1/C ↔ k, V0 ↔ f0, q ↔ y, i ↔ v; the seed's
//! RLC trajectory against the mechanical one; the current peak at 1/sqrt(LC)
//! by a fine frequency scan; and validation in electrical terms.

use arrow_array::RecordBatch;
use arrow_array::cast::AsArray;
use arrow_array::types::Float64Type;
use msd_sweep::grid::{Grid, Limits, parse};
use msd_sweep::internals::columns::Metric;
use msd_sweep::internals::engine::kernel::{Kernel, Rows};
use msd_sweep::internals::engine::{layout, trajectory};

fn grid(text: &str) -> Grid {
    parse(text, "t", Limits::default()).unwrap()
}

fn rows(g: &Grid) -> Rows {
    Kernel::new(g).rows(0, g.rows)
}

/// An electrical grid and its mechanical twin, with k = 1/C exactly as the kernel maps it.
fn twins() -> (Grid, Grid) {
    let (ls, cs, rs) = ([0.5, 2.0], [0.25, 1.0, 3e-3], [0.0, 0.7, 2.0, 40.0]);
    let list = |v: &[f64]| {
        format!(
            "[{}]",
            v.iter()
                .map(|x| format!("{x:?}"))
                .collect::<Vec<_>>()
                .join(", ")
        )
    };
    let ks: Vec<f64> = cs.iter().map(|c| 1.0 / c).collect();
    let tail = "wf = { start = 0.0, stop = 30.0, num = 61 }\n[metrics]\ngroups = [\"system\", \"response\", \"transient\", \"step\"]\nhorizon = 5.0\n";
    let e = grid(&format!(
        "model = \"electrical\"\n[parameters]\nL = {}\nC = {}\nR = {}\nV0 = -0.3\nq0 = 0.01\ni0 = 0.2\n{tail}",
        list(&ls),
        list(&cs),
        list(&rs)
    ));
    let m = grid(&format!(
        "[parameters]\nm = {}\nk = {}\nc = {}\nf0 = -0.3\ny0 = 0.01\nv0 = 0.2\n{tail}",
        list(&ls),
        list(&ks),
        list(&rs)
    ));
    (e, m)
}

#[test]
fn every_electrical_column_equals_its_mechanical_twin() {
    let (e, m) = twins();
    assert_eq!(e.rows, m.rows);
    let (er, mr) = (rows(&e), rows(&m));
    let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
    // Shared quantities are the same numbers under the map.
    for metric in [
        Metric::Wn,
        Metric::FnHz,
        Metric::Period,
        Metric::Zeta,
        Metric::Wd,
        Metric::ResonanceFrequency,
        Metric::PeakAmplitude,
        Metric::QFactor,
        Metric::Bandwidth,
        Metric::Amplitude,
        Metric::Phase,
        Metric::VelocityAmplitude,
        Metric::PeakDisplacement,
        Metric::PeakTime,
        Metric::SettlingTime,
        Metric::StepRiseTime,
        Metric::StepPeak,
        Metric::StepPeakTime,
        Metric::StepOvershoot,
        Metric::StepSettlingTime,
    ] {
        assert_eq!(
            bits(er.metric(metric)),
            bits(mr.metric(metric)),
            "{metric:?}"
        );
    }
    assert_eq!(er.class, mr.class);
    // Circuit-only quantities from their definitions.
    for i in 0..er.len() {
        let (l, c, r) = (er.params[0][i], er.params[1][i], er.params[2][i]);
        let wf = er.params[6][i];
        let get = |metric: Metric| er.metric(metric)[i];
        let (q, cur) = (get(Metric::Amplitude), get(Metric::VelocityAmplitude));
        assert_eq!(get(Metric::CurrentResonanceFrequency), get(Metric::Wn));
        assert!(
            (get(Metric::CurrentResonanceFrequency) - 1.0 / (l * c).sqrt()).abs()
                < 1e-12 * get(Metric::Wn)
        );
        let peak_i = get(Metric::PeakCurrentAmplitude);
        if r == 0.0 {
            assert_eq!(peak_i, f64::INFINITY);
            assert_eq!(get(Metric::VoutAmplitude), 0.0);
        } else {
            assert!((peak_i - 0.3 / r).abs() < 1e-15 * peak_i);
            assert!((get(Metric::VoutAmplitude) - r * cur).abs() <= 1e-15 * r * cur);
            assert!((get(Metric::Bandwidth) - r / l).abs() < 1e-15 * r / l);
        }
        if q.is_finite() {
            assert!(
                (get(Metric::VcAmplitude) - q / c).abs() <= 1e-14 * q / c,
                "row {i}"
            );
            assert!((get(Metric::VlAmplitude) - l * wf * cur).abs() <= 1e-15 * l * wf * cur);
            // Mechanical amplification is the capacitor's voltage gain vc / V0.
            let gain = mr.metric(Metric::Amplification)[i];
            assert!(
                (get(Metric::VcAmplitude) / 0.3 - gain).abs() < 1e-12 * gain,
                "row {i}"
            );
        }
    }
    // Column names and units are electrical.
    let names: Vec<_> = e
        .output_columns()
        .iter()
        .map(|c| (c.name, c.unit))
        .collect();
    for pair in [
        ("R", "Ω"),
        ("charge_amplitude", "C"),
        ("current_amplitude", "A"),
        ("vout_amplitude", "V"),
        ("peak_charge", "C"),
    ] {
        assert!(names.contains(&pair), "{pair:?}");
    }
    assert!(
        !names
            .iter()
            .any(|(n, _)| *n == "static_deflection" || *n == "amplitude")
    );
}

fn col<'a>(b: &'a RecordBatch, name: &str) -> &'a [f64] {
    b.column_by_name(name)
        .unwrap()
        .as_primitive::<Float64Type>()
        .values()
}

#[test]
fn seed_rlc_trajectory_equals_the_mechanical_one() {
    let e = grid(&std::fs::read_to_string("sweeps/seed-rlc-filter.toml").unwrap());
    let m = grid(&std::fs::read_to_string("sweeps/seed-damped-forced.toml").unwrap());
    let (et, mt) = (
        e.trajectory.as_ref().unwrap(),
        m.trajectory.as_ref().unwrap(),
    );
    // wf = 0.5 is point 50 of the RLC sweep and point 0 of the mechanical one.
    let eb =
        trajectory::evaluate(&e, et, 50..51).into_record_batch(&layout::trajectory(&e).schema());
    let mb = trajectory::evaluate(&m, mt, 0..1).into_record_batch(&layout::trajectory(&m).schema());
    assert_eq!(col(&eb, "wf")[0], 0.5);
    assert_eq!(col(&mb, "wf")[0], 0.5);
    let (eq, ei, ev, te) = (
        col(&eb, "q"),
        col(&eb, "i"),
        col(&eb, "vout"),
        col(&eb, "t"),
    );
    let (my, mv, tm) = (col(&mb, "y"), col(&mb, "v"), col(&mb, "t"));
    let mut n = 0;
    for (j, &t) in tm.iter().enumerate() {
        // The RLC grid samples every 0.01 s up to 40 s, the mechanical one up to 30 s.
        let k = (t / 0.01).round() as usize;
        assert_eq!(te[k], t);
        assert_eq!(eq[k].to_bits(), my[j].to_bits(), "q vs y at t = {t}");
        assert_eq!(ei[k].to_bits(), mv[j].to_bits(), "i vs v at t = {t}");
        assert_eq!(ev[k], ei[k]); // R = 1
        n += 1;
    }
    assert_eq!(n, 3001);
    // The seed's closed form for q(t) = qp + qh at wf = 0.5.
    let wf: f64 = 0.5;
    let d = (1.0 - wf * wf).powi(2) + wf * wf;
    let w = 3f64.sqrt() / 2.0;
    for (k, &t) in te.iter().enumerate() {
        let qp = 0.1 / d * ((1.0 - wf * wf) * (wf * t).sin() - wf * (wf * t).cos());
        let qh = 0.1 * wf * (-t / 2.0).exp() / d
            * ((w * t).cos() - (1.0 - 2.0 * wf * wf) / 3f64.sqrt() * (w * t).sin());
        assert!((eq[k] - (qp + qh)).abs() < 1e-15, "t = {t}");
    }
}

#[test]
fn seed_lc_circuit_oscillates_as_the_cosine() {
    let e = grid(&std::fs::read_to_string("sweeps/seed-lc-circuit.toml").unwrap());
    let b = trajectory::evaluate(&e, e.trajectory.as_ref().unwrap(), 0..1)
        .into_record_batch(&layout::trajectory(&e).schema());
    for (k, &t) in col(&b, "t").iter().enumerate() {
        assert!((col(&b, "q")[k] - 0.2 * t.cos()).abs() < 1e-15);
        assert!((col(&b, "i")[k] + 0.2 * t.sin()).abs() < 1e-15);
        assert_eq!(col(&b, "vout")[k], 0.0);
    }
}

#[test]
fn current_peaks_at_one_over_sqrt_lc_for_every_r() {
    for (l, c, r) in [
        (1.0, 1.0, 0.3),
        (1.0, 1.0, 1.9),
        (0.02, 5e-6, 15.0),
        (0.02, 5e-6, 300.0),
    ] {
        let wn = 1.0 / f64::sqrt(l * c);
        let g = grid(&format!(
            "model = \"electrical\"\n[parameters]\nL = {l:?}\nC = {c:?}\nR = {r:?}\nV0 = 2.0\n\
             wf = {{ start = {:?}, stop = {:?}, num = 200001 }}\n[metrics]\ngroups = [\"system\", \"response\"]\n",
            0.5 * wn,
            1.5 * wn
        ));
        let rw = rows(&g);
        let cur = rw.metric(Metric::VelocityAmplitude);
        let (imax, &peak) = cur
            .iter()
            .enumerate()
            .max_by(|a, b| a.1.total_cmp(b.1))
            .unwrap();
        let spacing = wn / 200_000.0;
        assert!(
            (rw.params[6][imax] - wn).abs() <= spacing,
            "L {l} C {c} R {r}: scan peak at {}",
            rw.params[6][imax]
        );
        assert!((peak - 2.0 / r).abs() < 1e-9 * peak);
        assert!(peak <= rw.metric(Metric::PeakCurrentAmplitude)[0] * (1.0 + 1e-12));
        // The charge peaks lower, at wn sqrt(1 - 2 zeta^2), when it peaks at all.
        if let Some(&wr) = rw
            .metric(Metric::ResonanceFrequency)
            .first()
            .filter(|x| !x.is_nan())
        {
            assert!(wr < wn);
        }
    }
}

#[test]
fn electrical_validation_names_electrical_keys() {
    let errors = |text: &str| parse(text, "t", Limits::default()).unwrap_err();
    // Each of these grids has exactly one problem.
    let bad = |text: &str| {
        let e = errors(text);
        assert_eq!(e.errors().len(), 1, "{e}");
        e.first().clone()
    };
    let e = bad("model = \"electrical\"\n[parameters]\nL = 1.0\nC = 1.0\nR = -5.0\n");
    assert_eq!((e.key.as_str(), e.line), ("parameters.R", 5));
    assert!(
        e.message.contains("-5") && e.message.contains(">= 0"),
        "{}",
        e.message
    );
    let e = bad("model = \"electrical\"\n[parameters]\nL = 1.0\nC = 0.0\nR = 1.0\n");
    assert_eq!((e.key.as_str(), e.line), ("parameters.C", 4));
    let e = bad("model = \"electrical\"\n[parameters]\nL = [1.0, -1.0]\nC = 1.0\nR = 1.0\n");
    assert_eq!((e.key.as_str(), e.line, e.column), ("parameters.L", 3, 11));
    // Mechanical keys, and wrong case, are not electrical parameters.
    // `m` is no electrical key, and not close to one: L is missing too.
    let e = errors("model = \"electrical\"\n[parameters]\nm = 1.0\nC = 1.0\nR = 1.0\n");
    let [missing, m] = e.errors() else {
        panic!("{e}")
    };
    assert!(
        m.message.contains("unknown parameter `m`") && m.hint.contains("L, C, R"),
        "{e}"
    );
    assert_eq!(m.key, "parameters.m");
    assert!(!m.hint.contains("did you mean"), "{e}");
    assert!(
        missing.message.contains("missing required parameter `L`"),
        "{e}"
    );
    // `l` is taken for `L`, which is then not reported missing as well.
    let e = bad("model = \"electrical\"\n[parameters]\nl = 1.0\nC = 1.0\nR = 1.0\n");
    assert_eq!(e.key, "parameters.l");
    assert!(e.hint.starts_with("did you mean `L`?"), "{e}");
    let e = bad("model = \"electrical\"\n[parameters]\nC = 1.0\nR = 1.0\n");
    assert!(e.message.contains("missing required parameter `L`"), "{e}");
}
