//! The forcing frequency given in Hz (`f_hz`) instead of rad/s (`wf`): the
//! grid converts it, the output carries both columns, and the rows are those
//! of the same sweep given in rad/s.

use std::f64::consts::TAU;

use arrow_array::RecordBatch;
use arrow_array::cast::AsArray;
use arrow_array::types::Float64Type;
use assert_cmd::Command;
use bytes::Bytes;
use msd_sweep::columns::Metric;
use msd_sweep::engine::kernel::Kernel;
use msd_sweep::engine::{layout, trajectory};
use msd_sweep::grid::{Grid, Limits, parse};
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
