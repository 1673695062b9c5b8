//! Damping given as engineers give it, the ratio `zeta` instead of c (or
//! R): a zeta grid equals, row for row, the grid of the c values it
//! implies; its `c` column is that damping; its `zeta` column is the input,
//! and the c grid's computed zeta is within two ulps of it; giving both is
//! refused.

use msd_sweep::grid::{Grid, Limits, parse};
use msd_sweep::internals::engine::kernel::Kernel;

use arrow_array::cast::AsArray;
use arrow_array::types::Float64Type;
use parquet::arrow::arrow_reader::ParquetRecordBatchReaderBuilder;

use crate::common::{Rng, msd, write};

fn grid(text: &str) -> Grid {
    parse(text, "g", Limits::default()).unwrap_or_else(|e| panic!("{e}\n{text}"))
}

fn column(g: &Grid, name: &str) -> Vec<f64> {
    Kernel::new(g).rows(0, g.rows).column(g, name).to_vec()
}

/// The values of input parameter `name` at every row.
fn param(g: &Grid, name: &str) -> Vec<f64> {
    let at = g
        .def()
        .parameters
        .iter()
        .position(|p| p.name == name)
        .unwrap();
    Kernel::new(g).rows(0, g.rows).params[at].to_vec()
}

fn list(v: &[f64]) -> String {
    let items: Vec<String> = v.iter().map(|x| format!("{x:e}")).collect();
    format!("[{}]", items.join(", "))
}

#[test]
fn a_zeta_grid_is_the_grid_of_its_c_values() {
    let mut rng = Rng(0x5eed38);
    let groups =
        "[metrics]\ngroups = [\"system\", \"response\", \"transient\", \"step\", \"random\"]\n";
    for _ in 0..6 {
        let (m, k) = (rng.log_uniform(0.2, 5.0), rng.log_uniform(0.2, 50.0));
        let zetas: Vec<f64> = (0..4).map(|_| rng.log_uniform(0.01, 2.0)).collect();
        let cs: Vec<f64> = zetas.iter().map(|z| 2.0 * z * (k * m).sqrt()).collect();
        let tail = "f0 = 0.3\ny0 = 0.1\npsd = 0.02\nwf = [0.3, 1.0, 2.5]\n";
        let by_zeta = grid(&format!(
            "{groups}[parameters]\nm = {m:e}\nk = {k:e}\nzeta = {}\n{tail}",
            list(&zetas)
        ));
        let by_c = grid(&format!(
            "{groups}[parameters]\nm = {m:e}\nk = {k:e}\nc = {}\n{tail}",
            list(&cs)
        ));
        for spec in by_c.selected_metrics() {
            if spec.name == "zeta" {
                continue;
            }
            let bits = |g: &Grid| {
                column(g, spec.name)
                    .iter()
                    .map(|x| x.to_bits())
                    .collect::<Vec<_>>()
            };
            assert_eq!(bits(&by_zeta), bits(&by_c), "{}", spec.name);
        }
        // The c column is the damping the zeta gives, the zeta column the input.
        let rows = by_zeta.rows as usize;
        let c_col = column(&by_zeta, "c");
        let per_zeta = rows / 4;
        for (i, &c) in c_col.iter().enumerate() {
            assert_eq!(c, cs[i / per_zeta]);
        }
        // The c grid's zeta, c/(2 sqrt(k m)), is the input to two ulps.
        for (i, &z) in column(&by_c, "zeta").iter().enumerate() {
            let want = zetas[i / per_zeta];
            assert!(
                (z - want).abs() <= 2.0 * f64::EPSILON * want,
                "{z} vs {want}"
            );
        }
    }
}

#[test]
fn the_circuit_takes_zeta_instead_of_r() {
    let (l, cap, zeta): (f64, f64, f64) = (0.3, 2e-3, 0.15);
    let r = 2.0 * zeta * (l / cap).sqrt();
    let traj = "[trajectory]\nt = [0.0, 0.05, 0.4]\n";
    let g = |damping: &str| {
        grid(&format!(
            "model = \"electrical\"\n[metrics]\ngroups = [\"system\", \"response\"]\n[parameters]\nL = {l}\nC = {cap}\n{damping}\nV0 = 1.0\nwf = [10.0, 40.0]\n{traj}"
        ))
    };
    let (by_zeta, by_r) = (g(&format!("zeta = {zeta}")), g(&format!("R = {r:e}")));
    assert_eq!(column(&by_zeta, "R"), vec![r; 2]);
    for name in [
        "charge_amplitude",
        "current_amplitude",
        "vout_amplitude",
        "q_factor",
    ] {
        assert_eq!(column(&by_zeta, name), column(&by_r, name), "{name}");
    }
    // The trajectory's vout = R·i with R from zeta, value for value.
    let dir = tempfile::tempdir().unwrap();
    let vout = |name: &str, damping: &str| -> Vec<u64> {
        let text = format!(
            "model = \"electrical\"\n[parameters]\nL = {l}\nC = {cap}\n{damping}\nV0 = 1.0\nwf = 10.0\n{traj}"
        );
        let path = write(dir.path(), &format!("{name}.toml"), &text);
        let out = dir.path().join(format!("{name}.parquet"));
        msd().arg(&path).arg("-o").arg(&out).assert().success();
        let file =
            std::fs::File::open(dir.path().join(format!("{name}-trajectory.parquet"))).unwrap();
        let reader = ParquetRecordBatchReaderBuilder::try_new(file)
            .unwrap()
            .build()
            .unwrap();
        reader
            .flat_map(|b| {
                let b = b.unwrap();
                let col = b
                    .column_by_name("vout")
                    .unwrap()
                    .as_primitive::<Float64Type>()
                    .clone();
                col.values().iter().map(|x| x.to_bits()).collect::<Vec<_>>()
            })
            .collect()
    };
    let (z, r) = (
        vout("z", &format!("zeta = {zeta}")),
        vout("r", &format!("R = {r:e}")),
    );
    assert_eq!(z.len(), 3);
    assert_eq!(z, r);
}

#[test]
fn both_dampings_or_a_negative_ratio_are_refused() {
    let refused = |text: &str| parse(text, "g", Limits::default()).unwrap_err().to_string();
    let e = refused("[parameters]\nm = 1.0\nk = 4.0\nc = 0.2\nzeta = 0.05\n");
    assert!(
        e.contains("line 5") && e.contains("`zeta`") && e.contains("`c`"),
        "{e}"
    );
    let e =
        refused("model = \"electrical\"\n[parameters]\nL = 1.0\nC = 1.0\nzeta = 0.1\nR = 2.0\n");
    assert!(e.contains("line 5") && e.contains("`R`"), "{e}");
    let e = refused("[parameters]\nm = 1.0\nk = 4.0\nzeta = -0.1\n");
    assert!(
        e.contains("line 4") && e.contains("zeta") && e.contains(">= 0"),
        "{e}"
    );
    let dir = tempfile::tempdir().unwrap();
    let path = write(
        dir.path(),
        "g.toml",
        "[parameters]\nm = 1.0\nk = 4.0\nc = 0.2\nzeta = 0.05\n",
    );
    let out = msd().arg(&path).current_dir(dir.path()).output().unwrap();
    assert_eq!(out.status.code(), Some(65));
}

/// A chain grid of masses `m` and springs `k` whose damping the top-level
/// `top` and the parameter lines `damping` give, on moving ground or forced
/// at its last mass, with `groups`.
fn chain_grid(
    m: &[f64],
    k: &[f64],
    (top, damping): (&str, &str),
    base: bool,
    groups: &str,
) -> Grid {
    let n = m.len();
    let mut t = format!("model = \"chain\"\ndofs = {n}\n{top}");
    let random = groups.contains("random");
    t += &match (base, random) {
        (true, true) => {
            "excitation = \"base\"\n[random]\ninput = \"base_acceleration\"\n".to_owned()
        }
        (true, false) => "excitation = \"base\"\n".to_owned(),
        (false, true) => format!("forced_mass = {n}\n[random]\ninput = \"force\"\n"),
        (false, false) => format!("forced_mass = {n}\n"),
    };
    t += &format!("[metrics]\ngroups = {groups}\n[parameters]\n");
    for (name, v) in [("m", m), ("k", k)] {
        for (i, x) in v.iter().enumerate() {
            t += &format!("{name}{} = {x:e}\n", i + 1);
        }
    }
    t += damping;
    if random {
        t += "psd = 0.3\n";
    }
    t += "wf = { start = 0.05, stop = 8.0, num = 40, scale = \"log\" }\n";
    grid(&t)
}

#[test]
fn a_modal_chain_has_its_ratio_in_every_mode() {
    let (m, k) = ([2.0, 1.5, 1.0, 0.5], [40.0, 30.0, 20.0, 10.0]);
    let zetas = [0.0, 0.02, 0.3, 1.0, 1.7];
    let g = chain_grid(
        &m,
        &k,
        (
            "damping = \"modal\"\n",
            &format!("modal_zeta = {}\n", list(&zetas)),
        ),
        true,
        "[\"system\"]",
    );
    let given = param(&g, "modal_zeta");
    for r in 1..=4 {
        let (zeta, wn, wd) = (
            column(&g, &format!("zeta_{r}")),
            column(&g, &format!("wn_{r}")),
            column(&g, &format!("wd_{r}")),
        );
        let class = Kernel::new(&g).rows(0, g.rows);
        let class = class.column(&g, &format!("damping_class_{r}"));
        for row in 0..given.len() {
            assert_eq!(zeta[row], given[row], "zeta_{r} is modal_zeta");
            let z = given[row];
            if z < 1.0 {
                let expected = wn[row] * (1.0 - z * z).sqrt();
                assert!((wd[row] - expected).abs() <= 1e-14 * expected, "wd_{r}");
            } else {
                assert!(wd[row].is_nan(), "no wd_{r} at zeta {z}");
            }
            // 0 undamped, 1 underdamped, 2 critical, 3 overdamped.
            let expected = match z {
                0.0 => 0.0,
                1.0 => 2.0,
                z if z < 1.0 => 1.0,
                _ => 3.0,
            };
            assert_eq!(class[row], expected, "damping_class_{r} at zeta {z}");
        }
    }
}

#[test]
fn rayleigh_damping_gives_each_mode_its_formula() {
    let (m, k) = ([3.0, 2.0, 1.0], [90.0, 60.0, 30.0]);
    let (alphas, betas) = ([0.0, 0.3, 1.2], [0.0, 0.004, 0.03]);
    let g = chain_grid(
        &m,
        &k,
        (
            "damping = \"rayleigh\"\n",
            &format!("alpha = {}\nbeta = {}\n", list(&alphas), list(&betas)),
        ),
        false,
        "[\"system\"]",
    );
    let (alpha, beta) = (param(&g, "alpha"), param(&g, "beta"));
    for r in 1..=3 {
        let (zeta, wn) = (
            column(&g, &format!("zeta_{r}")),
            column(&g, &format!("wn_{r}")),
        );
        for row in 0..alpha.len() {
            let expected = alpha[row] / (2.0 * wn[row]) + beta[row] * wn[row] / 2.0;
            assert!(
                (zeta[row] - expected).abs() <= 1e-15 * expected.max(1e-300),
                "zeta_{r}"
            );
        }
    }
}

#[test]
fn rayleigh_damping_without_alpha_is_the_dashpot_grid() {
    // C = βK is the dashpots c_i = β k_i: every column of every chain group,
    // by modal sums and the full-matrix Lyapunov solve, against the dashpot
    // chain's tridiagonal solve, peak search and random routes.
    let mut rng = Rng(0x2a7e);
    let groups = "[\"system\", \"response\", \"peaks\", \"modes\", \"random\"]";
    for case in 0..6 {
        let n = [2, 3, 5][case % 3];
        let m: Vec<f64> = (0..n).map(|_| rng.log_uniform(0.3, 3.0)).collect();
        let k: Vec<f64> = (0..n).map(|_| rng.log_uniform(3.0, 30.0)).collect();
        let beta = rng.log_uniform(0.005, 0.1);
        let c: String = k
            .iter()
            .enumerate()
            .map(|(i, k)| format!("c{} = {:e}\n", i + 1, beta * k))
            .collect();
        let base = case % 2 == 0;
        let rayleigh = chain_grid(
            &m,
            &k,
            ("damping = \"rayleigh\"\n", &format!("beta = {beta:e}\n")),
            base,
            groups,
        );
        let dashpots = chain_grid(&m, &k, ("", &c), base, groups);
        let mut compared = 0;
        for spec in dashpots.selected_metrics() {
            let (a, b) = (column(&dashpots, spec.name), column(&rayleigh, spec.name));
            for (x, y) in a.iter().zip(&b) {
                let same = (x.is_nan() && y.is_nan()) || (x - y).abs() <= 1e-8 * x.abs().max(1e-12);
                assert!(same, "case {case}, {}: {x} vs {y}", spec.name);
            }
            compared += 1;
        }
        assert!(compared > 10 * n, "{compared} columns");
    }
}

#[test]
fn a_one_mass_modal_chain_is_the_oscillator_given_zeta() {
    let zetas = [0.01, 0.2, 0.7, 1.0, 2.5];
    let chain = grid(&format!(
        "model = \"chain\"\ndofs = 1\ndamping = \"modal\"\n[parameters]\nm1 = 2.5\nk1 = 40.0\nmodal_zeta = {}\nf0 = 0.3\nwf = [0.5, 3.9, 4.0, 12.0]\n",
        list(&zetas)
    ));
    let oscillator = grid(&format!(
        "[parameters]\nm = 2.5\nk = 40.0\nzeta = {}\nf0 = 0.3\nwf = [0.5, 3.9, 4.0, 12.0]\n",
        list(&zetas)
    ));
    for (ours, theirs) in [
        ("wn_1", "wn"),
        ("wd_1", "wd"),
        ("peak_amplitude_1", "peak_amplitude"),
        ("resonance_frequency_1", "resonance_frequency"),
        ("amplitude_1", "amplitude"),
        ("phase_1", "phase"),
    ] {
        // The chain of one mass, with the oscillator's damper 2ζ√(km): its
        // response rows are the tridiagonal solve's, within an ulp or two.
        let (a, b) = (column(&chain, ours), column(&oscillator, theirs));
        assert_eq!(a.len(), b.len());
        for (x, y) in a.iter().zip(&b) {
            let same = (x.is_nan() && y.is_nan()) || (x - y).abs() <= 5e-16 * y.abs();
            assert!(same, "{ours}: {x} vs {y}");
        }
    }
}

#[test]
fn chain_damping_is_refused_in_the_grids_words() {
    let refused = |text: &str| parse(text, "g", Limits::default()).unwrap_err().to_string();
    let chain = "model = \"chain\"\ndofs = 2\n";
    let springs = "m1 = 1.0\nm2 = 1.0\nk1 = 4.0\nk2 = 4.0\n";
    // A ratio given to a dashpot chain, a dashpot to a modal one.
    let e = refused(&format!(
        "{chain}[parameters]\n{springs}modal_zeta = 0.02\n"
    ));
    assert!(
        e.contains("line 8") && e.contains("`modal_zeta`") && e.contains("damping = \"modal\""),
        "{e}"
    );
    let e = refused(&format!(
        "{chain}damping = \"modal\"\n[parameters]\n{springs}modal_zeta = 0.02\nc1 = 0.5\n"
    ));
    assert!(
        e.contains("line 10") && e.contains("`c1`") && e.contains("\"dashpots\""),
        "{e}"
    );
    // Negative ratios and coefficients.
    let e = refused(&format!(
        "{chain}damping = \"modal\"\n[parameters]\n{springs}modal_zeta = -0.02\n"
    ));
    assert!(
        e.contains("line 9") && e.contains("modal_zeta") && e.contains(">= 0"),
        "{e}"
    );
    let e = refused(&format!(
        "{chain}damping = \"rayleigh\"\n[parameters]\n{springs}alpha = 0.1\nbeta = -1e-3\n"
    ));
    assert!(
        e.contains("line 10") && e.contains("beta") && e.contains(">= 0"),
        "{e}"
    );
    // A modal chain needs its ratio; an unknown way; a way for a non-chain.
    let e = refused(&format!(
        "{chain}damping = \"modal\"\n[parameters]\n{springs}"
    ));
    assert!(e.contains("modal_zeta"), "{e}");
    let e = refused(&format!(
        "{chain}damping = \"proportional\"\n[parameters]\n{springs}"
    ));
    assert!(
        e.contains("line 3") && e.contains("\"proportional\"") && e.contains("\"rayleigh\""),
        "{e}"
    );
    let e = refused("damping = \"modal\"\n[parameters]\nm = 1.0\nk = 4.0\n");
    assert!(
        e.contains("line 1") && e.contains("`damping`") && e.contains("chain"),
        "{e}"
    );
    let dir = tempfile::tempdir().unwrap();
    let path = write(
        dir.path(),
        "g.toml",
        &format!("{chain}[parameters]\n{springs}modal_zeta = 0.02\n"),
    );
    let out = msd().arg(&path).current_dir(dir.path()).output().unwrap();
    assert_eq!(out.status.code(), Some(65));
    assert!(!dir.path().join("g.parquet").exists());
}
