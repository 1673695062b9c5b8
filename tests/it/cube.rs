//! The results in memory: `evaluate` holds what the Parquet file of the same
//! grid holds, value for value, for every model; its shape, axes, limit and
//! errors; the chain's matrices against its own solve.

use std::fs::File;

use arrow_array::cast::AsArray;
use arrow_array::types::{Float64Type, Int8Type};
use arrow_array::{Array, RecordBatch};
use msd_sweep::grid::{Limits, parse};
use msd_sweep::models::{absorber, chain as chain_model, quarter_car};
use msd_sweep::physics::chain::{Chain, Excitation};
use msd_sweep::{
    CubeError, DampingClass, Grid, WriteOptions, evaluate, evaluate_with_limit, write,
};
use ndarray::s;
use parquet::arrow::arrow_reader::ParquetRecordBatchReaderBuilder;

fn read(path: &std::path::Path) -> Vec<RecordBatch> {
    let builder = ParquetRecordBatchReaderBuilder::try_new(File::open(path).unwrap()).unwrap();
    builder.build().unwrap().map(|b| b.unwrap()).collect()
}

/// The grids of every model, with axes of length 1 among them.
const GRIDS: &[&str] = &[
    "[parameters]\nm = [1.0, 2.0]\nk = 4.0\nc = [0.0, 0.5, 4.0, 9.0]\ny0 = 0.1\n\
     wf = { start = 0.0, stop = 3.0, num = 7 }\n[metrics]\ngroups = [\"system\", \"response\", \"transient\", \"step\"]\n",
    "model = \"electrical\"\n[parameters]\nL = 0.1\nC = [1e-3, 2e-3]\nR = [0.0, 5.0, 40.0]\n\
     f_hz = { start = 0.0, stop = 60.0, num = 5 }\n",
    "model = \"chain\"\ndofs = 3\nexcitation = \"base\"\n[parameters]\nm1 = 1.0\nm2 = [1.0, 2.0]\nm3 = 1.0\n\
     k1 = 10.0\nk2 = 20.0\nk3 = [5.0, 8.0, 9.0]\nc1 = 0.1\nc2 = 0.0\nc3 = 0.3\nu0 = 0.01\n\
     wf = { start = 0.0, stop = 8.0, num = 9 }\n",
    "model = \"absorber\"\n[parameters]\nm = 1.0\nk = 1.0\nmu = 0.05\ntuning = [0.9, 0.95]\n\
     zeta_a = [0.0, 0.1, 0.2]\nwf = { start = 0.0, stop = 2.0, num = 11 }\n",
    "model = \"quarter_car\"\n[parameters]\nms = 300.0\nmu_s = 40.0\nks = [1e4, 2e4]\ncs = [500.0, 1500.0]\n\
     kt = 2e5\nct = [0.0, 50.0]\nz0 = 0.01\nf_hz = { start = 0.5, stop = 25.0, num = 13 }\n",
];

fn grid(text: &str) -> Grid {
    parse(text, "g", Limits::default()).unwrap_or_else(|e| panic!("{e}"))
}

#[test]
fn evaluate_holds_what_the_file_holds_for_every_model() {
    let dir = tempfile::tempdir().unwrap();
    for (case, text) in GRIDS.iter().enumerate() {
        let g = grid(text);
        let cube = evaluate(&g).unwrap();
        let path = dir.path().join(format!("{case}.parquet"));
        let options = WriteOptions {
            output: Some(path.clone()),
            ..WriteOptions::default()
        };
        write(&g, &options, |_, _| {}).unwrap();
        let batches = read(&path);
        let schema = batches[0].schema();
        let rows = g.rows as usize;
        // The shape is the axes of length > 1, in the grid's order.
        let shape: Vec<usize> = cube.axes().iter().map(|a| a.values.len()).collect();
        assert_eq!(shape.iter().product::<usize>(), rows, "case {case}");
        let mut metrics = 0;
        for field in schema.fields() {
            let name = field.name().as_str();
            let concat: Vec<&dyn Array> = batches
                .iter()
                .map(|b| b.column_by_name(name).unwrap().as_ref())
                .collect();
            let column = arrow_select::concat::concat(&concat).unwrap();
            if let Some(axis) = cube.axes().iter().position(|a| a.name == name) {
                // A swept parameter: its value in each row is the axis value
                // at that row's index along the axis.
                let inner: usize = shape[axis + 1..].iter().product();
                let values = column.as_primitive::<Float64Type>();
                for r in 0..rows {
                    let i = (r / inner) % shape[axis];
                    assert_eq!(
                        values.value(r),
                        cube.axes()[axis].values[i],
                        "case {case} {name}"
                    );
                }
                continue;
            }
            if !cube.names().contains(&name) {
                continue; // point, fixed parameters, wf beside f_hz
            }
            metrics += 1;
            if let Ok(classes) = cube.classes(name) {
                let dict = column.as_dictionary::<Int8Type>();
                let names = dict.values().as_string::<i32>();
                let flat: Vec<DampingClass> = classes.iter().copied().collect();
                for (r, class) in flat.iter().enumerate() {
                    let key = dict.keys().value(r) as usize;
                    assert_eq!(names.value(key), class.name(), "case {case} {name} row {r}");
                }
                continue;
            }
            let array = cube.column(name).unwrap();
            assert_eq!(array.shape(), &shape[..], "case {case} {name}");
            let values = column.as_primitive::<Float64Type>();
            for (r, &x) in array.iter().enumerate() {
                if values.is_null(r) {
                    assert!(x.is_nan(), "case {case} {name} row {r}: null vs {x}");
                } else {
                    let y = values.value(r);
                    assert_eq!(
                        x.to_bits(),
                        y.to_bits(),
                        "case {case} {name} row {r}: {x} vs {y}"
                    );
                }
            }
        }
        assert_eq!(
            metrics,
            cube.names().len(),
            "case {case}: every column compared"
        );
    }
}

#[test]
fn axes_of_one_value_are_dropped_and_slices_are_resonance_curves() {
    let g = Grid::from_toml_str(GRIDS[0]).unwrap();
    let cube = evaluate(&g).unwrap();
    let names: Vec<&str> = cube.axes().iter().map(|a| a.name).collect();
    assert_eq!(names, ["m", "c", "wf"]);
    let amp = cube.column("amplitude").unwrap();
    assert_eq!(amp.shape(), [2, 4, 7]);
    // m = 2, c = 0.5: |X| = 1 / sqrt((k − m w²)² + (c w)²).
    let curve = amp.slice(s![1, 1, ..]);
    for (i, &x) in curve.iter().enumerate() {
        let w = 0.5 * i as f64;
        let exact = 1.0 / ((4.0 - 2.0 * w * w).powi(2) + (0.5 * w).powi(2)).sqrt();
        assert!((x - exact).abs() <= 1e-15 * exact, "{x} vs {exact}");
    }
    let class = cube.classes("damping_class").unwrap();
    assert_eq!(class[[0, 0, 3]], DampingClass::Undamped);
    assert_eq!(class[[0, 3, 0]], DampingClass::Overdamped);
    // The f_hz grid names its axis f_hz, in Hz.
    let e = evaluate(&grid(GRIDS[1])).unwrap();
    let last = e.axes().last().unwrap();
    assert_eq!((last.name, last.values[1]), ("f_hz", 15.0));
    // wd is null when overdamped: NaN here.
    assert!(cube.column("wd").unwrap()[[0, 3, 0]].is_nan());
}

#[test]
fn evaluate_refuses_what_does_not_fit_and_names_the_columns_it_has() {
    let g = grid(GRIDS[0]);
    let limit = g.rows * 8; // one column's worth
    match evaluate_with_limit(&g, limit) {
        Err(e @ CubeError::TooLarge { .. }) => {
            let text = e.to_string();
            assert!(text.contains("g.parquet"), "{text}");
            assert!(text.contains(&format!("{} rows", g.rows)), "{text}");
        }
        other => panic!("{other:?}"),
    }
    // The default limit: a billion rows of the chain do not fit.
    let big = parse(
        "model = \"absorber\"\n[parameters]\nm = 1.0\nk = 1.0\nmu = { start = 0.01, stop = 0.5, num = 1000 }\n\
         tuning = { start = 0.8, stop = 1.0, num = 1000 }\nwf = { start = 0.0, stop = 2.0, num = 1000 }\n",
        "big",
        Limits {
            max_rows: u64::MAX,
        },
    )
    .unwrap();
    assert!(matches!(evaluate(&big), Err(CubeError::TooLarge { .. })));
    let cube = evaluate(&g).unwrap();
    let e = cube.column("amplitud").unwrap_err().to_string();
    assert!(
        e.contains("`amplitud`") && e.contains("amplitude, phase"),
        "{e}"
    );
    assert!(matches!(
        cube.column("damping_class"),
        Err(CubeError::WrongKind { .. })
    ));
}

/// (K − w²M + i w C) X = F with the matrices, X from the chain's own solve:
/// the residual of a dense complex product is at rounding level.
#[test]
fn the_matrices_are_those_the_solve_inverts() {
    use faer::c64;
    let params = [1.0, 2.0, 0.5, 10.0, 20.0, 5.0, 0.1, 0.0, 0.3, 1.0];
    let mats = chain_model::matrices(&params);
    assert_eq!(mats.k[[1, 1]], 25.0);
    assert_eq!(mats.c[[0, 1]], 0.0);
    assert_eq!(mats.c[[2, 1]], -0.3);
    assert_eq!(mats.m[[2, 2]], 0.5);
    let chain = Chain::new(
        &params[0..3],
        &params[3..6],
        &params[6..9],
        Excitation::Force { mass: 2 },
        1.0,
    );
    let wf = [0.0, 0.7, 2.0, 3.3, 9.0];
    chain.unit_rows(&wf, |row, x| {
        let x = x.unwrap();
        let w = wf[row];
        for i in 0..3 {
            let mut r = c64::new(if i == 1 { -1.0 } else { 0.0 }, 0.0);
            for (j, &xj) in x.iter().enumerate() {
                let z = c64::new(mats.k[[i, j]] - w * w * mats.m[[i, j]], w * mats.c[[i, j]]);
                r += z * xj;
            }
            assert!(r.norm() <= 1e-13, "row {row} equation {i}: {r}");
        }
    });
    // The views map their parameters onto the same matrices.
    let a = absorber::matrices(&[2.0, 8.0, 0.0, 0.05, 1.0, 0.1]);
    let ma = 0.05 * 2.0;
    assert_eq!(a.m, ndarray::array![[2.0, 0.0], [0.0, ma]]);
    let ka = ma * 4.0; // ma (tuning·ωn)², ωn = 2
    assert!((a.k[[1, 1]] - ka).abs() <= 1e-15 && (a.k[[0, 0]] - 8.0 - ka).abs() <= 1e-14);
    let q = quarter_car::matrices(&[300.0, 40.0, 2e4, 1500.0, 2e5, 0.0, 0.01]);
    assert_eq!(q.m, ndarray::array![[40.0, 0.0], [0.0, 300.0]]);
    assert_eq!(q.k, ndarray::array![[2.2e5, -2e4], [-2e4, 2e4]]);
    assert_eq!(q.c, ndarray::array![[1500.0, -1500.0], [-1500.0, 1500.0]]);
}
