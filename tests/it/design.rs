//! Sampled designs and sensitivity indices: rows in the design's order with
//! its values, the same bytes for any thread count and shard count, the
//! estimators against analytic indices (Ishigami, ln ωn), the
//! `sensitivity` command, and the grid's errors for bad designs.

use std::collections::HashMap;
use std::fs::File;
use std::path::{Path, PathBuf};

use arrow_array::cast::AsArray;
use arrow_array::types::{Float64Type, UInt64Type};
use arrow_array::{Array, RecordBatch};
use msd_sweep::{Bootstrap, Design, DesignKind, Grid, sobol};
use parquet::arrow::arrow_reader::ParquetRecordBatchReaderBuilder;

use crate::common::{columns, msd, write};

fn read(path: &Path) -> Vec<RecordBatch> {
    let b = ParquetRecordBatchReaderBuilder::try_new(File::open(path).unwrap()).unwrap();
    b.build().unwrap().map(|b| b.unwrap()).collect()
}

/// Column `name` of `batches` as f64 (uint64 columns converted).
fn column(batches: &[RecordBatch], name: &str) -> Vec<f64> {
    let mut out = Vec::new();
    for b in batches {
        let c = b
            .column_by_name(name)
            .unwrap_or_else(|| panic!("no {name}"));
        if let Some(p) = c.as_primitive_opt::<UInt64Type>() {
            out.extend(p.values().iter().map(|&v| v as f64));
        } else {
            let p = c.as_primitive::<Float64Type>();
            out.extend((0..p.len()).map(|i| if p.is_null(i) { f64::NAN } else { p.value(i) }));
        }
    }
    out
}

fn run(dir: &Path, name: &str, text: &str, extra: &[&str]) -> PathBuf {
    let grid = write(dir, &format!("{name}.toml"), text);
    let out = dir.join(format!("{name}.parquet"));
    msd()
        .arg(&grid)
        .arg("-o")
        .arg(&out)
        .args(extra)
        .assert()
        .success();
    out
}

const LHS: &str = "[parameters]\nm = { dist = \"uniform\", min = 0.5, max = 2.0 }\n\
    k = { dist = \"loguniform\", min = 0.5, max = 8.0 }\nc = [0.1, 0.5]\nwf = [0.5, 1.0, 1.5]\n\
    [design]\nkind = \"lhs\"\nsamples = 50\nseed = 3\n[output]\nrow_group_rows = 64\n";

#[test]
fn rows_carry_the_design_point_and_its_values_in_the_grid_order() {
    let tmp = tempfile::tempdir().unwrap();
    let out = run(tmp.path(), "lhs", LHS, &[]);
    let b = read(&out);
    let (point, sample) = (column(&b, "point"), column(&b, "sample"));
    let (m, k, c, wf) = (
        column(&b, "m"),
        column(&b, "k"),
        column(&b, "c"),
        column(&b, "wf"),
    );
    assert_eq!(point.len(), 2 * 50 * 3);
    let g = Grid::from_toml_str(LHS).unwrap();
    for (i, &p) in point.iter().enumerate() {
        let p = p as u64;
        // c slowest, then the design point, then wf.
        assert_eq!(sample[i] as u64, (p / 3) % 50, "sample of point {p}");
        assert_eq!(c[i], [0.1, 0.5][(p / 150) as usize]);
        assert_eq!(wf[i], [0.5, 1.0, 1.5][(p % 3) as usize]);
        let v = g.parameters_at(p);
        assert_eq!((m[i], k[i]), (v[0], v[1]), "point {p}");
        assert!((0.5..=2.0).contains(&m[i]) && (0.5..=8.0).contains(&k[i]));
    }
    // Both values of c see the same 50 systems.
    assert_eq!(m[..150], m[150..]);
    // Latin hypercube: each of the 50 strata of m and of ln k holds one point.
    let strata = |x: &dyn Fn(usize) -> f64| {
        let mut s: Vec<usize> = (0..50)
            .map(|i| (x(i * 3) * 50.0).floor() as usize)
            .collect();
        s.sort_unstable();
        s
    };
    let all: Vec<usize> = (0..50).collect();
    assert_eq!(strata(&|i| (m[i] - 0.5) / 1.5), all);
    assert_eq!(strata(&|i| (k[i] / 0.5).ln() / 16f64.ln()), all);
}

const SALTELLI: &str = "[parameters]\nm = { dist = \"loguniform\", min = 0.5, max = 2.0 }\n\
    k = { dist = \"loguniform\", min = 0.5, max = 2.0 }\nc = { dist = \"uniform\", min = 0.05, max = 3.0 }\n\
    wf = { start = 0.5, stop = 1.5, num = 5 }\n[metrics]\ngroups = [\"system\", \"response\"]\n\
    [design]\nkind = \"saltelli\"\nsamples = 64\nseed = 11\n[output]\nrow_group_rows = 1000\n";

#[test]
fn saltelli_rows_are_in_salib_order() {
    let tmp = tempfile::tempdir().unwrap();
    let b = read(&run(tmp.path(), "s", SALTELLI, &[]));
    let names = ["m", "k", "c"];
    let x: Vec<Vec<f64>> = names.iter().map(|n| column(&b, n)).collect();
    // One row per design point at the first wf.
    let at = |s: usize, d: usize| x[d][s * 5];
    let step = 2 * 3 + 2;
    assert_eq!(x[0].len(), 64 * step * 5);
    for j in 0..64 {
        let (a, bb) = (j * step, j * step + step - 1);
        for i in 0..3 {
            for (d, name) in names.iter().enumerate() {
                // AB_i: A with column i from B; BA_i: B with column i from A.
                let (ab, ba) = (at(a + 1 + i, d), at(a + 4 + i, d));
                let (want_ab, want_ba) = if d == i {
                    (at(bb, d), at(a, d))
                } else {
                    (at(a, d), at(bb, d))
                };
                assert_eq!(
                    (ab, ba),
                    (want_ab, want_ba),
                    "sample {j}, AB/BA {i}, {name}"
                );
            }
        }
        assert!((0..3).all(|d| at(a, d) != at(bb, d)), "A and B differ");
    }
}

#[test]
fn a_design_is_the_same_bytes_for_any_thread_count_and_its_shards_are_the_single_run() {
    let tmp = tempfile::tempdir().unwrap();
    let one = run(tmp.path(), "one", SALTELLI, &["--threads", "1"]);
    let two = run(tmp.path(), "two", SALTELLI, &["--threads", "2"]);
    assert_eq!(std::fs::read(&one).unwrap(), std::fs::read(&two).unwrap());
    let whole = columns(&read(&one));
    let grid = write(tmp.path(), "sharded.toml", SALTELLI);
    let dir = tmp.path().join("ds");
    for i in 0..3 {
        msd()
            .arg(&grid)
            .args(["--shard", &format!("{i}/3"), "-o"])
            .arg(&dir)
            .assert()
            .success();
    }
    let mut parts: Vec<PathBuf> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "parquet"))
        .collect();
    parts.sort();
    let batches: Vec<RecordBatch> = parts.iter().flat_map(|p| read(p)).collect();
    assert_eq!(columns(&batches), whole);
    // The sensitivity of the dataset is that of the single file.
    let json = |input: &Path| {
        let out = msd()
            .arg("sensitivity")
            .arg(input)
            .args(["--y", "peak_amplitude", "--json"])
            .assert()
            .success();
        String::from_utf8(out.get_output().stdout.clone()).unwrap()
    };
    assert_eq!(json(&dir), json(&one));
}

/// The Ishigami function's indices (Ishigami & Homma 1990; a = 7, b = 0.1):
/// the estimators on a saltelli design of 2^14 base samples, through the
/// library.
#[test]
fn the_estimators_give_the_ishigami_functions_indices() {
    let d = Design {
        kind: DesignKind::Saltelli {
            second_order: true,
            scramble: true,
        },
        samples: 1 << 14,
        seed: 5,
        dims: 3,
    };
    let n = d.points().unwrap() as usize;
    let mut u = vec![0.0; n * 3];
    d.unit_points(0, &mut u);
    let pi = std::f64::consts::PI;
    let y: Vec<f64> = u
        .chunks(3)
        .map(|p| {
            let x: Vec<f64> = p.iter().map(|&v| -pi + 2.0 * pi * v).collect();
            x[0].sin() + 7.0 * x[1].sin().powi(2) + 0.1 * x[2].powi(4) * x[0].sin()
        })
        .collect();
    let boot = Bootstrap {
        resamples: 100,
        z: 1.959963984540054,
        seed: 1,
    };
    let s = sobol(&y, 3, true, &boot).unwrap();
    let (s1, st) = ([0.3139, 0.4424, 0.0], [0.5576, 0.4424, 0.2437]);
    for i in 0..3 {
        assert!((s.s1[i] - s1[i]).abs() < 0.02, "S1[{i}] = {}", s.s1[i]);
        assert!((s.st[i] - st[i]).abs() < 0.02, "ST[{i}] = {}", s.st[i]);
        assert!(s.s1_conf[i] > 0.0 && s.s1_conf[i] < 0.05);
    }
    // S2: only x1 and x3 interact, S13 = ST1 − S1 = 0.2437.
    let s2 = s.s2.unwrap();
    assert!((s2[2] - 0.2437).abs() < 0.03, "S13 = {}", s2[2]);
    assert!(
        s2[1].abs() < 0.03 && s2[5].abs() < 0.03,
        "S12 {}, S23 {}",
        s2[1],
        s2[5]
    );
}

/// ln ωn = ½ ln k − ½ ln m: with k and m log-uniform over equal log
/// ranges, ln ωn is additive with equal variances, so S1 = ST = ½ for each
/// and 0 for c, which ωn does not depend on.
#[test]
fn ln_wn_has_half_its_variance_from_k_and_half_from_m() {
    let text = "[parameters]\nm = { dist = \"loguniform\", min = 0.1, max = 10.0 }\n\
        k = { dist = \"loguniform\", min = 1.0, max = 100.0 }\nc = { dist = \"uniform\", min = 0.0, max = 1.0 }\n\
        wf = 1.0\n[metrics]\ngroups = [\"system\"]\n[design]\nkind = \"saltelli\"\nsamples = 4096\nseed = 2\n";
    let g = Grid::from_toml_str(text).unwrap();
    let cube = msd_sweep::evaluate(&g).unwrap();
    assert_eq!(cube.axes()[0].name, "sample");
    let wn = cube.column("wn").unwrap();
    let y: Vec<f64> = wn.iter().map(|w| w.ln()).collect();
    assert_eq!(y.len(), 4096 * 8);
    let boot = Bootstrap {
        resamples: 50,
        z: 1.96,
        seed: 0,
    };
    let s = sobol(&y, 3, true, &boot).unwrap();
    for (i, want) in [0.5, 0.5, 0.0].into_iter().enumerate() {
        assert!((s.s1[i] - want).abs() < 0.03, "S1[{i}] = {}", s.s1[i]);
        assert!((s.st[i] - want).abs() < 0.03, "ST[{i}] = {}", s.st[i]);
    }
}

#[test]
fn sensitivity_reports_the_indices_of_each_wf_and_refuses_what_it_cannot_use() {
    let tmp = tempfile::tempdir().unwrap();
    let out = run(tmp.path(), "s", SALTELLI, &[]);
    let ix = tmp.path().join("ix.parquet");
    msd()
        .arg("sensitivity")
        .arg(&out)
        .args(["--y", "amplitude", "-o"])
        .arg(&ix)
        .assert()
        .success();
    let b = read(&ix);
    // 5 wf values × 3 parameters.
    assert_eq!(column(&b, "wf").len(), 15);
    // Its pages carry their CRC-32, as every file the tool writes.
    let report = msd_sweep::verify_file(&ix).unwrap();
    assert!(
        report.is_intact() && report.pages > 0,
        "{:?}",
        report.lines()
    );
    assert_eq!(report.checked, report.pages);
    // The dictionary columns read back as dictionaries.
    let schema = b[0].schema();
    assert!(matches!(
        schema.field_with_name("parameter").unwrap().data_type(),
        arrow_schema::DataType::Dictionary(..)
    ));
    // Against the library on the column's block at each wf.
    let amp = column(&read(&out), "amplitude");
    let s1 = column(&b, "S1");
    let boot = Bootstrap {
        resamples: 100,
        z: msd_sweep::Dist::Normal { mean: 0.0, sd: 1.0 }.quantile(0.975),
        seed: 0,
    };
    for j in 0..5 {
        let y: Vec<f64> = amp.iter().skip(j).step_by(5).copied().collect();
        let s = sobol(&y, 3, true, &boot).unwrap();
        for d in 0..3 {
            assert_eq!(s1[j * 3 + d], s.s1[d], "wf {j}, parameter {d}");
        }
    }
    // resonance_frequency is null where ζ² ≥ ½: an error, unless filled.
    let fail = msd()
        .arg("sensitivity")
        .arg(&out)
        .args(["--y", "resonance_frequency"])
        .assert()
        .code(65);
    let err = String::from_utf8_lossy(&fail.get_output().stderr).into_owned();
    assert!(err.contains("null rows") && err.contains("--fill"), "{err}");
    msd()
        .arg("sensitivity")
        .arg(&out)
        .args(["--y", "resonance_frequency", "--fill", "0"])
        .assert()
        .success();
    // An lhs design has no indices.
    let lhs = run(tmp.path(), "lhs", LHS, &[]);
    let fail = msd().arg("sensitivity").arg(&lhs).assert().code(65);
    let err = String::from_utf8_lossy(&fail.get_output().stderr).into_owned();
    assert!(
        err.contains("lhs design") && err.contains("saltelli or morris"),
        "{err}"
    );
}

#[test]
fn morris_finds_no_effect_of_a_parameter_the_output_does_not_depend_on() {
    let text = "[parameters]\nm = { dist = \"uniform\", min = 0.5, max = 2.0 }\n\
        k = { dist = \"uniform\", min = 0.5, max = 2.0 }\nf0 = { dist = \"uniform\", min = 0.1, max = 1.0 }\n\
        c = 0.2\nwf = 1.0\n[metrics]\ngroups = [\"system\"]\n[design]\nkind = \"morris\"\nsamples = 40\nlevels = 4\nseed = 9\n";
    let tmp = tempfile::tempdir().unwrap();
    let out = run(tmp.path(), "morris", text, &[]);
    let json = msd()
        .arg("sensitivity")
        .arg(&out)
        .args(["--y", "wn", "--json"])
        .assert()
        .success();
    let v: serde_json::Value = serde_json::from_slice(&json.get_output().stdout).unwrap();
    assert_eq!(v["method"], "morris");
    let rows = v["rows"].as_array().unwrap();
    let by: HashMap<&str, &serde_json::Value> = rows
        .iter()
        .map(|r| (r["parameter"].as_str().unwrap(), r))
        .collect();
    // wn = sqrt(k/m): f0 has no effect; k raises it, m lowers it.
    assert_eq!(by["f0"]["mu_star"], 0.0);
    assert!(by["k"]["mu"].as_f64().unwrap() > 0.1);
    assert!(by["m"]["mu"].as_f64().unwrap() < -0.1);
    assert!(by["m"]["mu_star"].as_f64().unwrap() > 0.1);
}

#[test]
fn bad_designs_are_invalid_grids_that_name_the_key() {
    let base = |params: &str, design: &str| {
        format!("[parameters]\nm = 1.0\nk = 1.0\nwf = 1.0\n{params}\n{design}")
    };
    let lhs = "[design]\nkind = \"lhs\"\nsamples = 10\n";
    let cases: Vec<(String, &[&str])> = vec![
        (
            "[parameters]\nm = { dist = \"normal\", mean = 1.0, sd = 0.5 }\nk = 1.0\nc = 0.1\n[design]\nkind = \"lhs\"\nsamples = 10\n".into(),
            &["parameters.m", "normal", "must be > 0", "truncnormal", "lognormal"],
        ),
        (
            base("c = { dist = \"uniform\", min = 0.5, max = 0.1 }", lhs),
            &["parameters.c.min", "not below `max`"],
        ),
        (
            base("c = { dist = \"truncnormal\", mean = 0.5, sd = 0.0, min = 0.0, max = 1.0 }", lhs),
            &["parameters.c.sd", "must be > 0"],
        ),
        (
            base("c = { dist = \"triangular\", min = 0.1, mode = 0.9, max = 0.5 }", lhs),
            &["parameters.c.mode", "outside [min, max]"],
        ),
        (
            base("c = [0.1, 0.2]", lhs),
            &["design.kind", "none is", "distribution"],
        ),
        (
            base("c = { dist = \"uniform\", min = 0.1, max = 0.5 }", ""),
            &["parameters.c", "full grid", "[design]"],
        ),
        (
            base(
                "c = { dist = \"uniform\", min = 0.1, max = 0.5 }",
                "[design]\nkind = \"saltelli\"\nsamples = 8\n",
            ),
            &["parameters.c", "saltelli design needs two or more"],
        ),
        (
            base("c = { dist = \"gauss\", mean = 0.1, sd = 0.5 }", lhs),
            &["parameters.c.dist", "unknown distribution", "normal"],
        ),
        (
            base("c = { dist = \"uniform\", min = 0.1, max = 0.5, sd = 1.0 }", lhs),
            &["parameters.c.sd", "not a key of a uniform"],
        ),
        (
            base(
                "c = { dist = \"uniform\", min = 0.1, max = 0.5 }",
                "[design]\nkind = \"lhs\"\n",
            ),
            &["design", "no `samples`"],
        ),
        (
            base(
                "c = { dist = \"uniform\", min = 0.1, max = 0.5 }",
                "[design]\nkind = \"sobl\"\nsamples = 8\n",
            ),
            &["design.kind", "unknown design kind", "sobol"],
        ),
        (
            base(
                "c = { dist = \"uniform\", min = 0.1, max = 0.5 }",
                "[design]\nkind = \"lhs\"\nsamples = 8\nlevels = 4\n",
            ),
            &["design.levels", "morris"],
        ),
        (
            "[parameters]\nm = 1.0\nk = 1.0\nc = 0.1\nwf = { dist = \"uniform\", min = 0.5, max = 1.5 }\n[design]\nkind = \"lhs\"\nsamples = 10\n".into(),
            &["parameters.wf", "frequency axis"],
        ),
    ];
    let tmp = tempfile::tempdir().unwrap();
    for (i, (text, wants)) in cases.iter().enumerate() {
        let grid = write(tmp.path(), &format!("bad{i}.toml"), text);
        let out = msd().arg(&grid).arg("--dry-run").assert().code(65);
        let err = String::from_utf8_lossy(&out.get_output().stderr).into_owned();
        for w in *wants {
            assert!(err.contains(w), "case {i}: {w:?} not in\n{err}");
        }
        assert!(err.contains("line "), "case {i}: no line in {err}");
    }
}
