//! The forcing frequency given in Hz (`f_hz`) instead of rad/s (`wf`): the
//! grid converts it, the output carries both columns, and the rows are those
//! of the same sweep given in rad/s. Every circular-frequency column then has
//! an Hz twin (`resonance_frequency_hz`), and the command shows the axis as
//! given.

use std::f64::consts::TAU;

use arrow_array::RecordBatch;
use arrow_array::cast::AsArray;
use arrow_array::types::Float64Type;
use assert_cmd::Command;
use bytes::Bytes;
use msd_sweep::grid::{Grid, Limits, parse};
use msd_sweep::internals::columns::{ColumnInfo, Metric};
use msd_sweep::internals::engine::kernel::Kernel;
use msd_sweep::internals::engine::{layout, trajectory};
use msd_sweep::{WriteOptions, write};
use parquet::arrow::arrow_reader::ParquetRecordBatchReaderBuilder;

fn grid(text: &str) -> Grid {
    parse(text, "g", Limits::default()).unwrap()
}

fn read(path: &std::path::Path) -> Vec<RecordBatch> {
    let bytes = Bytes::from(std::fs::read(path).unwrap());
    ParquetRecordBatchReaderBuilder::try_new(bytes)
        .unwrap()
        .build()
        .unwrap()
        .collect::<Result<_, _>>()
        .unwrap()
}

fn col(batches: &[RecordBatch], name: &str) -> Vec<f64> {
    batches
        .iter()
        .flat_map(|b| {
            b.column_by_name(name)
                .unwrap_or_else(|| panic!("no column {name}"))
                .as_primitive::<Float64Type>()
                .values()
                .to_vec()
        })
        .collect()
}

const HZ: &str = "[parameters]\nm = 2.0\nk = 50.0\nc = [0.0, 1.5]\n\
                  f_hz = { start = 0.1, stop = 2.0, num = 40 }\n";

#[test]
fn f_hz_is_converted_to_wf_and_kept_as_given() {
    let g = grid(HZ);
    let f = g.fast_alias.clone().expect("the axis as given");
    assert_eq!(f.len(), 40);
    assert_eq!((f[0], f[39]), (0.1, 2.0));
    for (w, hz) in g.fast_axis().iter().zip(&f) {
        assert_eq!(*w, hz * TAU);
    }
    let names: Vec<_> = g.output_columns().iter().map(|c| c.name).collect();
    let at = names.iter().position(|&n| n == "wf").unwrap();
    assert_eq!(names[at + 1], "f_hz");
    // A grid in rad/s has no f_hz column.
    let rad = grid("[parameters]\nm = 1\nk = 1\nc = 0\nwf = [1.0, 2.0]\n");
    assert!(rad.fast_alias.is_none());
    assert!(!rad.output_columns().iter().any(|c| c.name == "f_hz"));
}

#[test]
fn rows_equal_the_same_sweep_given_in_rad_per_second() {
    let g = grid(HZ);
    let wf: Vec<String> = g.fast_axis().iter().map(|w| format!("{w:?}")).collect();
    let rad = grid(&format!(
        "[parameters]\nm = 2.0\nk = 50.0\nc = [0.0, 1.5]\nwf = [{}]\n",
        wf.join(", ")
    ));
    let (a, b) = (
        Kernel::new(&g).rows(0, g.rows),
        Kernel::new(&rad).rows(0, rad.rows),
    );
    assert_eq!(a.params, b.params);
    for m in [Metric::Amplitude, Metric::Phase, Metric::Wn, Metric::Zeta] {
        let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
        assert_eq!(bits(a.metric(m)), bits(b.metric(m)), "{m:?}");
    }
}

#[test]
fn the_file_has_f_hz_beside_wf_with_its_unit() {
    let dir = tempfile::tempdir().unwrap();
    let g = grid(&format!(
        "{HZ}[trajectory]\nt = [0.0, 0.5]\n[output]\nrow_group_rows = 30\n"
    ));
    let options = WriteOptions {
        output: Some(dir.path().join("hz.parquet")),
        ..WriteOptions::default()
    };
    let summary = write(&g, &options, |_, _| {}).unwrap();
    let batches = read(&summary.path);
    let schema = batches[0].schema();
    let names: Vec<_> = schema.fields().iter().map(|f| f.name().as_str()).collect();
    assert_eq!(
        &names[..9],
        ["point", "m", "k", "c", "f0", "y0", "v0", "wf", "f_hz"]
    );
    assert_eq!(
        schema.field_with_name("f_hz").unwrap().metadata()["unit"],
        "Hz"
    );
    let (wf, hz) = (col(&batches, "wf"), col(&batches, "f_hz"));
    let given = g.fast_alias.as_ref().unwrap();
    assert_eq!(hz.len(), 80);
    for (i, (w, f)) in wf.iter().zip(&hz).enumerate() {
        assert_eq!(*f, given[i % 40], "row {i}");
        assert_eq!(*w, f * TAU, "row {i}");
    }
    // The trajectory table has it too, per sample.
    let (tp, rows) = summary.trajectory.unwrap();
    assert_eq!(rows, 160);
    let tb = read(&tp);
    let thz = col(&tb, "f_hz");
    assert_eq!(thz.len(), 160);
    assert_eq!((thz[0], thz[1], thz[2]), (given[0], given[0], given[1]));
    // As the engine hands it over.
    let t = g.trajectory.as_ref().unwrap();
    let batch =
        trajectory::evaluate(&g, t, 0..2).into_record_batch(&layout::trajectory(&g).schema());
    assert_eq!(
        col(&[batch], "f_hz"),
        [given[0], given[0], given[1], given[1]]
    );
}

#[test]
fn the_electrical_model_takes_f_hz_too() {
    let g = grid(
        "model = \"electrical\"\n[parameters]\nL = 1e-3\nC = 1e-6\nR = 10.0\nf_hz = [50.0, 5000.0]\n",
    );
    assert_eq!(g.fast_axis(), [50.0 * TAU, 5000.0 * TAU]);
    let c = g.output_columns();
    let f = c.iter().find(|c| c.name == "f_hz").unwrap();
    assert_eq!(f.unit, "Hz");
    assert!(f.doc.contains("source"), "{}", f.doc);
}

#[test]
fn wf_and_f_hz_together_are_refused_naming_both() {
    let e = parse(
        "[parameters]\nm = 1\nk = 1\nc = 0\nwf = 1.0\nf_hz = 2.0\n",
        "g",
        Limits::default(),
    )
    .unwrap_err();
    assert_eq!(e.errors().len(), 1, "{e}");
    let e = e.first();
    assert_eq!(
        (e.key.as_str(), e.line, e.column),
        ("parameters.f_hz", 6, 8)
    );
    assert!(
        e.message.contains("`wf`") && e.message.contains("`f_hz`"),
        "{}",
        e.message
    );
    // The rule is checked in the unit given.
    let e = parse(
        "[parameters]\nm = 1\nk = 1\nc = 0\nf_hz = [1.0, -3.0]\n",
        "g",
        Limits::default(),
    )
    .unwrap_err();
    assert_eq!(e.errors().len(), 1, "{e}");
    let e = e.first();
    assert_eq!(
        (e.key.as_str(), e.line, e.column),
        ("parameters.f_hz", 5, 14)
    );
    assert!(
        e.message.contains("f_hz = -3") && e.hint.contains("Hz"),
        "{e}"
    );
}

#[test]
fn the_command_exits_65_on_both_keys() {
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path().join("g.toml");
    std::fs::write(
        &p,
        "[parameters]\nm = 1\nk = 1\nc = 0\nwf = 1.0\nf_hz = 2.0\n",
    )
    .unwrap();
    Command::cargo_bin("msd-sweep")
        .unwrap()
        .arg(&p)
        .assert()
        .code(65)
        .stderr(predicates::str::contains("parameters.f_hz"))
        .stderr(predicates::str::contains("line 6"));
    assert!(!dir.path().join("g.parquet").exists());
}

/// Model grids, each given in rad/s and in Hz.
const MODELS: [&str; 6] = [
    "[parameters]\nm = 2.0\nk = 50.0\nc = [0.0, 1.5, 30.0]\n",
    "model = \"electrical\"\n[parameters]\nL = 1e-3\nC = 1e-6\nR = [0.0, 10.0, 100.0]\n",
    "model = \"chain\"\ndofs = 2\n[parameters]\nm1 = 1.0\nm2 = 0.5\nk1 = 100.0\nk2 = 40.0\nc1 = [0.0, 0.8]\nc2 = 0.3\n",
    "model = \"chain\"\ndofs = 3\nexcitation = \"base\"\n[parameters]\nm1 = 1.0\nm2 = 0.5\nm3 = 0.2\nk1 = 100.0\nk2 = 40.0\nk3 = 10.0\nc1 = 0.5\nc2 = 0.3\nc3 = 0.1\n",
    "model = \"absorber\"\n[parameters]\nm = 1.0\nk = 1.0\nmu = 0.05\ntuning = [0.95, 1.0]\nzeta_a = [0.0, 0.13]\n",
    "model = \"quarter_car\"\n[parameters]\nms = 300.0\nmu_s = 40.0\nks = 20000.0\ncs = [0.0, 1500.0]\nkt = 200000.0\n",
];

fn in_hz(model: &str) -> Grid {
    grid(&format!(
        "{model}f_hz = {{ start = 0.0, stop = 30.0, num = 31 }}\n"
    ))
}

fn in_rad(model: &str) -> Grid {
    grid(&format!(
        "{model}wf = {{ start = 0.0, stop = 30.0, num = 31 }}\n"
    ))
}

/// The metric columns after the parameters.
fn metric_columns(g: &Grid) -> Vec<ColumnInfo> {
    let params = g.parameters().len() + usize::from(g.fast_alias.is_some());
    g.output_columns()[1 + params..].to_vec()
}

#[test]
fn every_circular_frequency_has_an_hz_twin_beside_it_when_the_grid_is_in_hz() {
    for model in MODELS {
        let (hz, rad) = (in_hz(model), in_rad(model));
        let (with, without) = (metric_columns(&hz), metric_columns(&rad));
        // In rad/s: no twin, and every rad/s column is one the model shows.
        assert!(
            !without
                .iter()
                .any(|c| without.iter().any(|d| d.name == format!("{}_hz", c.name)))
        );
        let circular: Vec<&str> = without
            .iter()
            .filter(|c| c.unit == "rad/s")
            .map(|c| c.name)
            .collect();
        assert!(!circular.is_empty(), "{model}");
        // In Hz: the same columns, each rad/s one followed by its twin.
        let mut expected = Vec::new();
        for c in &without {
            expected.push((c.name.to_owned(), c.unit));
            if c.unit == "rad/s" {
                expected.push((format!("{}_hz", c.name), "Hz"));
            }
        }
        let got: Vec<(String, &str)> = with.iter().map(|c| (c.name.to_owned(), c.unit)).collect();
        assert_eq!(got, expected, "{model}");
        for c in with
            .iter()
            .filter(|c| with.iter().any(|d| format!("{}_hz", d.name) == c.name))
        {
            assert!(
                c.doc.contains("in Hz") && c.doc.contains("(2π)"),
                "{}",
                c.doc
            );
        }
    }
    let names = |g: &Grid| -> Vec<&str> { g.output_columns().iter().map(|c| c.name).collect() };
    let mech = names(&in_hz(MODELS[0]));
    for twin in ["wn_hz", "wd_hz", "resonance_frequency_hz", "bandwidth_hz"] {
        assert!(mech.contains(&twin), "{twin}: {mech:?}");
    }
    let rlc = names(&in_hz(MODELS[1]));
    assert!(rlc.contains(&"current_resonance_frequency_hz"), "{rlc:?}");
    let chain = names(&in_hz(MODELS[2]));
    for twin in [
        "wn_1_hz",
        "wn_2_hz",
        "wd_1_hz",
        "wd_2_hz",
        "resonance_frequency_2_hz",
    ] {
        assert!(chain.contains(&twin), "{twin}: {chain:?}");
    }
    let car = names(&in_hz(MODELS[5]));
    for twin in [
        "body_bounce_frequency_hz",
        "peak_body_acceleration_frequency_hz",
    ] {
        assert!(car.contains(&twin), "{twin}: {car:?}");
    }
}

/// The bits of `x`, NaN (a null) as one value.
fn bits(x: f64) -> u64 {
    if x.is_nan() { u64::MAX } else { x.to_bits() }
}

#[test]
fn each_twin_is_its_rad_per_second_value_over_two_pi_in_every_row() {
    let dir = tempfile::tempdir().unwrap();
    for (i, model) in MODELS.iter().enumerate() {
        let g = in_hz(model);
        let options = WriteOptions {
            output: Some(dir.path().join(format!("{i}.parquet"))),
            ..WriteOptions::default()
        };
        let summary = write(&g, &options, |_, _| {}).unwrap();
        let batches = read(&summary.path);
        let schema = batches[0].schema();
        let mut twins = 0;
        for c in g
            .output_columns()
            .iter()
            .filter(|c| c.unit == "rad/s" && c.name != "wf")
        {
            let twin = format!("{}_hz", c.name);
            assert_eq!(
                schema.field_with_name(&twin).unwrap().metadata()["unit"],
                "Hz"
            );
            let nullable = schema.field_with_name(c.name).unwrap().is_nullable();
            assert_eq!(
                schema.field_with_name(&twin).unwrap().is_nullable(),
                nullable
            );
            let nulls = |name: &str| -> Vec<bool> {
                batches
                    .iter()
                    .flat_map(|b| {
                        let a = b.column_by_name(name).unwrap();
                        (0..a.len()).map(|r| a.is_null(r)).collect::<Vec<_>>()
                    })
                    .collect()
            };
            assert_eq!(nulls(&twin), nulls(c.name), "{twin}");
            let (rad, hz) = (col(&batches, c.name), col(&batches, &twin));
            assert_eq!(hz.len(), g.rows as usize);
            for (r, (&w, &f)) in rad.iter().zip(&hz).enumerate() {
                assert_eq!(bits(f), bits(w / TAU), "{twin} row {r}");
                // Back to rad/s: the value or one of its neighbours.
                let back = f * TAU;
                if w.is_finite() && !nulls(c.name)[r] {
                    let ulps = back.to_bits().abs_diff(w.to_bits());
                    assert!(ulps <= 1, "{twin} row {r}: {w} vs {back}");
                }
            }
            twins += 1;
        }
        assert!(twins >= 3, "{model}");
        // The rows are those of the same grid in rad/s, twins aside.
        let wf: Vec<String> = g.fast_axis().iter().map(|w| format!("{w:?}")).collect();
        let rad = grid(&format!("{model}wf = [{}]\n", wf.join(", ")));
        let other = write(
            &rad,
            &WriteOptions {
                output: Some(dir.path().join(format!("{i}-rad.parquet"))),
                ..WriteOptions::default()
            },
            |_, _| {},
        )
        .unwrap();
        let rb = read(&other.path);
        for f in rb[0].schema().fields() {
            let name = f.name();
            if f.data_type() == &arrow_schema::DataType::Float64 {
                let same = col(&rb, name).iter().map(|&x| bits(x)).collect::<Vec<_>>();
                let ours = col(&batches, name)
                    .iter()
                    .map(|&x| bits(x))
                    .collect::<Vec<_>>();
                assert_eq!(ours, same, "{model} {name}");
            }
        }
    }
}

#[test]
fn the_cube_has_the_twins_too() {
    let g = in_hz(MODELS[0]);
    let cube = msd_sweep::evaluate(&g).unwrap();
    let (w, f) = (
        cube.column("resonance_frequency").unwrap(),
        cube.column("resonance_frequency_hz").unwrap(),
    );
    assert_eq!(w.shape(), f.shape());
    for (w, f) in w.iter().zip(f) {
        assert_eq!(bits(*f), bits(w / TAU));
    }
    assert!(
        msd_sweep::evaluate(&in_rad(MODELS[0]))
            .unwrap()
            .column("resonance_frequency_hz")
            .is_err()
    );
}

#[test]
fn dry_run_and_inspect_show_the_axis_in_hz_as_given() {
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path().join("g.toml");
    std::fs::write(&p, HZ).unwrap();
    let out = Command::cargo_bin("msd-sweep")
        .unwrap()
        .arg(&p)
        .arg("--dry-run")
        .assert()
        .success();
    let stdout = String::from_utf8(out.get_output().stdout.clone()).unwrap();
    assert!(
        stdout.contains("axes: m=1 k=1 c=2 f0=1 y0=1 v0=1 f_hz=40\n"),
        "{stdout}"
    );
    assert!(stdout.contains("resonance_frequency_hz"), "{stdout}");
    Command::cargo_bin("msd-sweep")
        .unwrap()
        .current_dir(dir.path())
        .arg(&p)
        .assert()
        .success();
    let out = Command::cargo_bin("msd-sweep")
        .unwrap()
        .arg("inspect")
        .arg(dir.path().join("g.parquet"))
        .assert()
        .success();
    let stdout = String::from_utf8(out.get_output().stdout.clone()).unwrap();
    let line = stdout
        .lines()
        .find(|l| l.trim_start().starts_with("f_hz ") && l.contains(" values"))
        .unwrap_or_else(|| panic!("no f_hz axis: {stdout}"));
    assert!(
        line.contains("40 values") && line.ends_with(" Hz"),
        "{line}"
    );
    assert!(line.contains("0.1") && line.contains("… 2 "), "{line}");
    assert!(
        !stdout
            .lines()
            .any(|l| l.trim_start().starts_with("wf ") && l.contains("values")),
        "{stdout}"
    );
}

#[test]
fn the_unknown_parameter_hint_lists_f_hz() {
    let e = parse(
        "[parameters]\nm = 1\nk = 1\nc = 0\nfrequency = 2.0\n",
        "g",
        Limits::default(),
    )
    .unwrap_err();
    let e = e.first();
    assert_eq!(e.key, "parameters.frequency");
    assert!(
        e.hint.contains("m, k, c, f0, y0, v0, wf (or f_hz in Hz)"),
        "{}",
        e.hint
    );
}
