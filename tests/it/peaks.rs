//! The `peaks` group: every local maximum of every mass's amplitude, found
//! by a dense scan of the steady state over wf, is among the columns, and
//! every column's maximum is one the scan sees; their number is
//! `resonance_count_j`, within the bound 2n − 1.

use msd_sweep::grid::{Limits, parse};
use msd_sweep::internals::engine::kernel::Kernel;

use crate::common::Rng;

#[test]
fn every_local_maximum_of_a_dense_scan_is_a_peak_column_and_back() {
    check_against_scans(0x9ea5, |rng, m, k| {
        let c: Vec<String> = (0..m.len())
            .map(|j| {
                let c = rng.log_uniform(0.03, 0.4) * (k[j] * m[j]).sqrt();
                format!("c{} = {c:e}\n", j + 1)
            })
            .collect();
        (String::new(), c.concat())
    });
}

#[test]
fn so_they_are_with_modal_and_rayleigh_damping() {
    check_against_scans(0x9ea6, |rng, _, _| {
        if rng.next() < 0.5 {
            let zeta = rng.log_uniform(0.005, 0.3);
            (
                "damping = \"modal\"\n".into(),
                format!("modal_zeta = {zeta:e}\n"),
            )
        } else {
            let (alpha, beta) = (rng.log_uniform(1e-3, 0.2), rng.log_uniform(1e-3, 0.2));
            (
                "damping = \"rayleigh\"\n".into(),
                format!("alpha = {alpha:e}\nbeta = {beta:e}\n"),
            )
        }
    });
}

/// The dense-scan check on 24 seeded chains of 2 to 6 masses, forced and on
/// moving ground, whose damping `damping(rng, m, k)` gives as (top-level
/// keys, parameters).
fn check_against_scans(
    seed: u64,
    mut damping: impl FnMut(&mut Rng, &[f64], &[f64]) -> (String, String),
) {
    let mut rng = Rng(seed);
    for case in 0..24 {
        let n = 2 + case % 5;
        let base = case % 2 == 1;
        let m: Vec<f64> = (0..n).map(|_| rng.log_uniform(0.3, 3.0)).collect();
        let k: Vec<f64> = (0..n).map(|_| rng.log_uniform(0.3, 3.0)).collect();
        let (top_keys, damping) = damping(&mut rng, &m, &k);
        let top = (0..n)
            .map(|j| (4.0 * k[j] / m[j]).sqrt())
            .fold(0.0f64, f64::max);
        let mut t = format!("model = \"chain\"\ndofs = {n}\n{top_keys}");
        t += if base {
            "excitation = \"base\"\n"
        } else {
            "forced_mass = 1\n"
        };
        t += "[metrics]\ngroups = [\"system\", \"response\", \"peaks\"]\n[parameters]\n";
        for (name, v) in [("m", &m), ("k", &k)] {
            for (i, x) in v.iter().enumerate() {
                t += &format!("{name}{} = {x:e}\n", i + 1);
            }
        }
        t += &damping;
        t += &format!(
            "wf = {{ start = 0.01, stop = {:e}, num = 20000, scale = \"log\" }}\n",
            4.0 * top
        );
        let g = parse(&t, "g", Limits::default()).unwrap();
        let rows = Kernel::new(&g).rows(0, g.rows);
        let wf = rows.params.last().unwrap().clone();
        for j in 1..=n {
            let amp = rows.column(&g, &format!("amplitude_{j}"));
            let count = rows.column(&g, &format!("resonance_count_{j}"))[0] as usize;
            assert!(count < 2 * n, "case {case}: {count} maxima, above 2n − 1");
            let listed: Vec<f64> = (1..=2 * n - 1)
                .map(|p| rows.column(&g, &format!("resonance_frequency_{j}_{p}"))[0])
                .collect();
            assert!(listed[..count].iter().all(|w| w.is_finite()));
            assert!(
                listed[count..].iter().all(|w| w.is_nan()),
                "null beyond the count"
            );
            assert!(listed[..count].windows(2).all(|w| w[0] < w[1]), "ascending");
            let scanned: Vec<usize> = (1..amp.len() - 1)
                .filter(|&i| amp[i] > amp[i - 1] && amp[i] > amp[i + 1])
                .collect();
            let near = |w: f64, i: usize| wf[i - 1] <= w && w <= wf[i + 1];
            for &i in &scanned {
                assert!(
                    listed[..count].iter().any(|&w| near(w, i)),
                    "case {case}, mass {j}: the scan's maximum at wf = {} is not listed {listed:?}",
                    wf[i]
                );
            }
            for &w in &listed[..count] {
                assert!(
                    scanned.iter().any(|&i| near(w, i)),
                    "case {case}, mass {j}: listed maximum at {w} not seen by the scan"
                );
            }
            // Each listed amplitude is the amplitude there, a local maximum.
            for p in 1..=count {
                let a = rows.column(&g, &format!("peak_amplitude_{j}_{p}"))[0];
                let i = scanned
                    .iter()
                    .copied()
                    .find(|&i| near(listed[p - 1], i))
                    .unwrap();
                assert!(
                    a >= amp[i] * (1.0 - 1e-12) && a <= amp[i] * 1.01,
                    "case {case}: {a} vs {}",
                    amp[i]
                );
            }
        }
    }
}

#[test]
fn the_peaks_group_is_the_chains_own() {
    let e = parse(
        "model = \"quarter_car\"\n[metrics]\ngroups = [\"peaks\"]\n[parameters]\nms = 400.0\nmu_s = 40.0\nks = 2e4\ncs = 1500.0\nkt = 2e5\n",
        "g",
        Limits::default(),
    )
    .unwrap_err()
    .to_string();
    assert!(
        e.contains("line 3") && e.contains("\"peaks\"") && e.contains("chain"),
        "{e}"
    );
}
