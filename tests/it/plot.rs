//! `msd-sweep plot` and `msd-sweep inspect` on real outputs: the points a
//! figure draws are the Parquet values (read here independently with the
//! arrow reader), the figures are valid PNG and SVG of the size asked for
//! and not blank, with one curve per legend entry; the errors name the
//! columns and the values there are; `inspect` agrees with the data.

use std::collections::HashMap;
use std::fs::File;
use std::path::{Path, PathBuf};

use arrow_array::cast::AsArray;
use arrow_array::types::Float64Type;
use arrow_array::{Array, RecordBatch};
use assert_cmd::Command;
use msd_sweep::internals::view::table::{Cond, Table};
use msd_sweep::internals::view::{Drawn, PlotRequest, plot as draw, select};

use parquet::arrow::arrow_reader::ParquetRecordBatchReaderBuilder;

use crate::common::msd as bin;

fn sweep(dir: &Path, name: &str) -> PathBuf {
    let grid = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("sweeps")
        .join(format!("{name}.toml"));
    let out = dir.join(format!("{name}.parquet"));
    bin().arg(&grid).arg("-o").arg(&out).assert().success();
    out
}

fn read(path: &Path) -> Vec<RecordBatch> {
    let b = ParquetRecordBatchReaderBuilder::try_new(File::open(path).unwrap()).unwrap();
    b.build().unwrap().map(|b| b.unwrap()).collect()
}

/// Float columns by name, nulls as NaN, read with the stock reader.
fn floats(path: &Path) -> HashMap<String, Vec<f64>> {
    let mut out: HashMap<String, Vec<f64>> = HashMap::new();
    for b in read(path) {
        for (f, c) in b.schema().fields().iter().zip(b.columns()) {
            if let Some(p) = c.as_primitive_opt::<Float64Type>() {
                out.entry(f.name().clone())
                    .or_default()
                    .extend((0..p.len()).map(|i| if p.is_null(i) { f64::NAN } else { p.value(i) }));
            }
        }
    }
    out
}

fn same(a: f64, b: f64) -> bool {
    a.to_bits() == b.to_bits() || (a.is_nan() && b.is_nan())
}

/// `msd-sweep plot OUT --x wf --y amplitude --by c --size SIZE`: the
/// resonance curves of the seed sweep, one per damping.
fn resonance_plot(out: &Path, size: &str) -> Command {
    let mut c = bin();
    c.arg("plot")
        .arg(out)
        .args(["--x", "wf", "--y", "amplitude", "--by", "c", "--size", size]);
    c
}

/// The (width, height) and the RGB bytes of a PNG (of an opaque RGBA one,
/// its alpha dropped after checking that it is opaque).
fn png_pixels(path: &Path) -> ((u32, u32), Vec<u8>) {
    let mut reader = png::Decoder::new(File::open(path).unwrap())
        .read_info()
        .unwrap();
    let mut buf = vec![0; reader.output_buffer_size()];
    let info = reader.next_frame(&mut buf).unwrap();
    buf.truncate(info.buffer_size());
    let rgb = match info.color_type {
        png::ColorType::Rgb => buf,
        png::ColorType::Rgba => {
            assert!(buf.chunks(4).all(|p| p[3] == 255), "a figure is opaque");
            buf.chunks(4).flat_map(|p| [p[0], p[1], p[2]]).collect()
        }
        other => panic!("{other:?}"),
    };
    ((info.width, info.height), rgb)
}

/// The variance of the pixel bytes: 0 for a blank figure.
fn variance(px: &[u8]) -> f64 {
    let mean = px.iter().map(|&b| f64::from(b)).sum::<f64>() / px.len() as f64;
    px.iter()
        .map(|&b| (f64::from(b) - mean).powi(2))
        .sum::<f64>()
        / px.len() as f64
}

fn frame() -> msd_sweep::internals::view::plot::Frame {
    msd_sweep::internals::view::plot::Frame {
        width: 640,
        height: 400,
        ..Default::default()
    }
}

/// The curves of `amplitude` against `wf` by `c` are, point for point, the
/// file's rows of each c (+inf at the undamped resonance included), in wf
/// order; a `--where` picks the c the file has.
#[test]
fn the_points_drawn_are_the_parquet_values() {
    let tmp = tempfile::tempdir().unwrap();
    let out = sweep(tmp.path(), "seed-resonance");
    let cols = floats(&out);
    let table = Table::open(&out).unwrap();
    let (curves, resolved) =
        select::curves(&table, "wf", &["amplitude".into()], Some("c"), &[], 2000).unwrap();
    assert!(resolved.is_empty());
    let cs = [0.0, 0.3, 0.5, 0.7, 1.0];
    assert_eq!(curves.len(), cs.len());
    for (curve, c) in curves.iter().zip(cs) {
        let want: Vec<(f64, f64)> = (0..cols["c"].len())
            .filter(|&r| cols["c"][r] == c)
            .map(|r| (cols["wf"][r], cols["amplitude"][r]))
            .collect();
        assert_eq!(want.len(), 301);
        assert_eq!(curve.points.len(), want.len(), "c = {c}");
        for (p, q) in curve.points.iter().zip(&want) {
            assert!(same(p.0, q.0) && same(p.1, q.1), "c = {c}: {p:?} vs {q:?}");
        }
        assert_eq!(curve.label, format!("amplitude, c={c}"));
    }
    // The undamped curve has its +inf at wf = 1: a gap, not a point.
    assert!(curves[0].points.iter().any(|p| p.1 == f64::INFINITY));
    let frame = frame();
    assert_eq!(
        msd_sweep::internals::view::plot::segments(&curves[0], &frame).len(),
        2
    );
    // c = 0.3 within the tolerance: written 0.30000000000000004 it is 0.3.
    let cond = [Cond {
        column: "c".into(),
        value: "0.30000000000000004".into(),
    }];
    let (one, resolved) =
        select::curves(&table, "wf", &["amplitude".into()], None, &cond, 2000).unwrap();
    assert_eq!(resolved[0].value, "0.3");
    assert_eq!(one.len(), 1);
    assert_eq!(one[0].points, curves[1].points);
}

/// A trajectory table: y(t) by c, 1001 samples each, the file's values.
#[test]
fn trajectory_tables_plot_by_time() {
    let tmp = tempfile::tempdir().unwrap();
    sweep(tmp.path(), "seed-damping-cases");
    let traj = tmp.path().join("seed-damping-cases-trajectory.parquet");
    let cols = floats(&traj);
    let table = Table::open(&traj).unwrap();
    let (curves, _) = select::curves(&table, "t", &["y".into()], Some("c"), &[], 4000).unwrap();
    assert_eq!(curves.len(), 3);
    for (curve, c) in curves.iter().zip([1.0, 2.0, 3.0]) {
        let want: Vec<(f64, f64)> = (0..cols["c"].len())
            .filter(|&r| cols["c"][r] == c)
            .map(|r| (cols["t"][r], cols["y"][r]))
            .collect();
        assert_eq!(curve.points, want, "c = {c}");
        assert_eq!(curve.points.len(), 1001);
        // Released from 0.2 m.
        assert_eq!(curve.points[0].0, 0.0);
        assert!(
            (curve.points[0].1 - 0.2).abs() < 1e-15,
            "{:?}",
            curve.points[0]
        );
    }
}

/// Row groups whose statistics cannot hold the `--where` value are not
/// read, and the rows kept are the same as filtering everything.
#[test]
fn where_prunes_row_groups_by_their_statistics() {
    let tmp = tempfile::tempdir().unwrap();
    let grid = tmp.path().join("g.toml");
    std::fs::write(
        &grid,
        "[parameters]\nm = [1.0, 2.0, 3.0, 4.0]\nk = 1.0\nc = [0.1, 0.2]\n\
         wf = { start = 0.0, stop = 2.0, num = 1000 }\n[output]\nrow_group_rows = 1000\n",
    )
    .unwrap();
    let out = tmp.path().join("g.parquet");
    bin().arg(&grid).arg("-o").arg(&out).assert().success();
    let table = Table::open(&out).unwrap();
    assert_eq!(table.metadata[0].num_row_groups(), 8);
    // m = 3 is in row groups 4 and 5 only.
    let read = table
        .read(&["wf".into(), "m".into()], &[("m".into(), 3.0, 3.0)])
        .unwrap();
    assert_eq!(read[0].len(), 2000);
    let cond = [
        Cond {
            column: "m".into(),
            value: "3".into(),
        },
        Cond {
            column: "c".into(),
            value: "0.2".into(),
        },
    ];
    let (cols, _) = select::select(&table, &["wf".into(), "amplitude".into()], &cond).unwrap();
    let all = floats(&out);
    let want: Vec<f64> = (0..all["m"].len())
        .filter(|&r| all["m"][r] == 3.0 && all["c"][r] == 0.2)
        .map(|r| all["amplitude"][r])
        .collect();
    assert_eq!(cols[1].len(), 1000);
    assert!((0..1000).all(|i| same(cols[1].num(i), want[i])));
}

/// Each figure is a valid PNG or SVG of the size asked for; the PNG is not
/// blank; the SVG parses and has one coloured curve per legend entry.
#[test]
fn figures_are_valid_png_and_svg_with_one_curve_per_entry() {
    let tmp = tempfile::tempdir().unwrap();
    let out = sweep(tmp.path(), "seed-resonance");
    let png = tmp.path().join("r.png");
    resonance_plot(&out, "640x400")
        .arg("-o")
        .arg(&png)
        .assert()
        .success();
    let (size, px) = png_pixels(&png);
    assert_eq!(size, (640, 400));
    let var = variance(&px);
    assert!(var > 100.0, "a blank figure: variance {var}");
    // Non-white pixels of each curve's colour: all five curves are drawn.
    let rgb: Vec<[u8; 3]> = px.chunks(3).map(|c| [c[0], c[1], c[2]]).collect();
    for (i, col) in msd_sweep::internals::view::plot::PALETTE[..5]
        .iter()
        .enumerate()
    {
        let n = rgb.iter().filter(|p| **p == [col.0, col.1, col.2]).count();
        assert!(n > 50, "curve {i}: {n} pixels of its colour");
    }

    let svg = tmp.path().join("r.svg");
    resonance_plot(&out, "700x450")
        .arg("-o")
        .arg(&svg)
        .assert()
        .success();
    let text = std::fs::read_to_string(&svg).unwrap();
    let doc = roxmltree::Document::parse(&text).unwrap();
    let root = doc.root_element();
    assert_eq!(root.attribute("width"), Some("700"));
    assert_eq!(root.attribute("height"), Some("450"));
    let strokes: Vec<&str> = doc
        .descendants()
        .filter(|n| n.has_tag_name("polyline"))
        .filter_map(|n| n.attribute("stroke"))
        .filter(|s| *s != "#000000")
        .collect();
    let mut colours = strokes.clone();
    colours.sort_unstable();
    colours.dedup();
    assert_eq!(colours.len(), 5, "{colours:?}");
    // Six runs: the undamped curve is cut at its +inf.
    assert_eq!(strokes.len(), 6);
    assert!(text.contains("wf [rad/s]") && text.contains("amplitude [m]"));

    // A heat map of the damping class over (c, m).
    let heat = tmp.path().join("h.png");
    bin()
        .arg("plot")
        .arg(&out)
        .args([
            "--heat",
            "damping_class",
            "--x",
            "c",
            "--y",
            "m",
            "--where",
            "wf=0",
            "-o",
        ])
        .arg(&heat)
        .assert()
        .success();
    assert!(
        png::Decoder::new(File::open(&heat).unwrap())
            .read_info()
            .is_ok()
    );
}

/// The heat map's cells are the file's values, one per (x, y).
#[test]
fn heat_map_cells_are_the_parquet_values() {
    let tmp = tempfile::tempdir().unwrap();
    let out = sweep(tmp.path(), "tuned-mass-damper");
    let table = Table::open(&out).unwrap();
    let cond = [Cond {
        column: "wf".into(),
        value: "0".into(),
    }];
    let (heat, _) = msd_sweep::internals::view::heat_cells(
        &table,
        "tuning",
        "zeta_a",
        "peak_primary_amplification",
        &cond,
    )
    .unwrap();
    assert_eq!((heat.xs.len(), heat.ys.len()), (101, 61));
    let all = floats(&out);
    let mut checked = 0;
    for r in (0..all["wf"].len()).filter(|&r| all["wf"][r] == 0.0) {
        let ix = heat.xs.iter().position(|&x| x == all["tuning"][r]).unwrap();
        let iy = heat.ys.iter().position(|&y| y == all["zeta_a"][r]).unwrap();
        let v = all["peak_primary_amplification"][r];
        assert_eq!(heat.cells[iy * 101 + ix], v.is_finite().then_some(v));
        checked += 1;
    }
    assert_eq!(checked, 101 * 61);
    // Without the pin, a cell has 401 rows: the message says what to pin.
    let err = msd_sweep::internals::view::heat_cells(
        &table,
        "tuning",
        "zeta_a",
        "peak_primary_amplification",
        &[],
    )
    .unwrap_err()
    .to_string();
    assert!(err.contains("pin wf with --where"), "{err}");
}

/// Errors: an unknown column lists the columns (64); a `--where` that
/// matches nothing lists the values (64); an existing figure is kept (73).
#[test]
fn errors_name_the_columns_and_the_values() {
    let tmp = tempfile::tempdir().unwrap();
    let out = sweep(tmp.path(), "seed-resonance");
    let fig = tmp.path().join("f.svg");
    let run = |args: &[&str]| {
        let mut c = bin();
        c.arg("plot").arg(&out).args(args).arg("-o").arg(&fig);
        c
    };
    let o = run(&["--x", "wf", "--y", "amplitud"]).assert().code(64);
    let err = String::from_utf8_lossy(&o.get_output().stderr).into_owned();
    assert!(
        err.contains("no column \"amplitud\"") && err.contains("amplitude, phase"),
        "{err}"
    );
    let o = run(&[
        "--x",
        "wf",
        "--y",
        "amplitude",
        "--where",
        "damping_class=overdamped",
    ])
    .assert()
    .code(64);
    let err = String::from_utf8_lossy(&o.get_output().stderr).into_owned();
    assert!(
        err.contains("matches no row") && err.contains("underdamped"),
        "{err}"
    );
    run(&["--x", "wf", "--y", "amplitude", "--where", "c"])
        .assert()
        .code(64);
    assert!(!fig.exists(), "a failed plot left a figure");
    run(&["--x", "wf", "--y", "amplitude"]).assert().success();
    let before = std::fs::read(&fig).unwrap();
    run(&["--x", "wf", "--y", "phase"]).assert().code(73);
    assert_eq!(std::fs::read(&fig).unwrap(), before);
    run(&["--x", "wf", "--y", "phase", "--overwrite"])
        .assert()
        .success();
    assert_ne!(std::fs::read(&fig).unwrap(), before);
    let none: Vec<String> = std::fs::read_dir(tmp.path())
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .filter(|n| n.starts_with('.'))
        .collect();
    assert!(none.is_empty(), "temporary files left: {none:?}");
    bin()
        .arg("plot")
        .arg(tmp.path().join("nope.parquet"))
        .args(["--x", "wf", "--y", "amplitude", "-o"])
        .arg(tmp.path().join("g.svg"))
        .assert()
        .code(66);
}

/// `inspect`: the rows, the grid text, the axes, the class counts and each
/// column's range agree with the data; a file msd-sweep did not write gets
/// its schema and statistics and a note that the grid is unknown.
#[test]
fn inspect_agrees_with_the_data() {
    let tmp = tempfile::tempdir().unwrap();
    let out = sweep(tmp.path(), "seed-resonance");
    let o = bin()
        .arg("inspect")
        .arg(&out)
        .arg("--json")
        .assert()
        .success();
    let r: serde_json::Value = serde_json::from_slice(&o.get_output().stdout).unwrap();
    assert_eq!(r["rows"], 1505);
    let grid_text = std::fs::read_to_string(
        Path::new(env!("CARGO_MANIFEST_DIR")).join("sweeps/seed-resonance.toml"),
    )
    .unwrap();
    assert_eq!(r["grid"], grid_text);
    let axes: HashMap<String, u64> = r["axes"]
        .as_array()
        .unwrap()
        .iter()
        .map(|a| {
            (
                a["name"].as_str().unwrap().to_owned(),
                a["len"].as_u64().unwrap(),
            )
        })
        .collect();
    assert_eq!(axes["c"], 5);
    assert_eq!(axes["wf"], 301);
    let classes: HashMap<String, u64> = r["damping_classes"]
        .as_array()
        .unwrap()
        .iter()
        .map(|p| (p[0].as_str().unwrap().to_owned(), p[1].as_u64().unwrap()))
        .collect();
    assert_eq!(classes["undamped"], 301);
    assert_eq!(classes["underdamped"], 4 * 301);
    let all = floats(&out);
    for c in r["columns"].as_array().unwrap() {
        let name = c["name"].as_str().unwrap();
        let Some(v) = all.get(name) else { continue };
        let finite_or_inf: Vec<f64> = v.iter().copied().filter(|x| !x.is_nan()).collect();
        let lo = finite_or_inf.iter().copied().fold(f64::INFINITY, f64::min);
        let hi = finite_or_inf
            .iter()
            .copied()
            .fold(f64::NEG_INFINITY, f64::max);
        let num = |j: &serde_json::Value| {
            j.as_f64()
                .unwrap_or_else(|| j.as_str().unwrap().parse().unwrap())
        };
        assert_eq!(num(&c["min"]), lo, "{name} min");
        assert_eq!(num(&c["max"]), hi, "{name} max");
        assert!(c["bytes"].as_u64().unwrap() > 0);
    }
    let text = bin().arg("inspect").arg(&out).assert().success();
    let text = String::from_utf8_lossy(&text.get_output().stdout).into_owned();
    assert!(text.contains("1505 rows") && text.contains("wf") && text.contains("301 values"));

    // A file of the stock writer, without our metadata.
    let foreign = tmp.path().join("foreign.parquet");
    let batch = RecordBatch::try_from_iter([(
        "x",
        std::sync::Arc::new(arrow_array::Float64Array::from(vec![1.5, -2.0, 4.0])) as _,
    )])
    .unwrap();
    let mut w =
        parquet::arrow::ArrowWriter::try_new(File::create(&foreign).unwrap(), batch.schema(), None)
            .unwrap();
    w.write(&batch).unwrap();
    w.close().unwrap();
    let o = bin().arg("inspect").arg(&foreign).assert().success();
    let text = String::from_utf8_lossy(&o.get_output().stdout).into_owned();
    assert!(
        text.contains("grid: unknown") && text.contains("3 rows"),
        "{text}"
    );
    assert!(text.contains("-2") && text.contains("4"), "{text}");
}

/// The gallery: `scripts/figures` plots every figure from `sweeps/`; its
/// points, regenerated here, are those committed beside the PNGs.
#[test]
fn the_gallery_regenerates_the_same_points() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let tmp = tempfile::tempdir().unwrap();
    let status = std::process::Command::new(root.join("scripts/figures"))
        .arg(tmp.path())
        .env("MSD_SWEEP", assert_cmd::cargo::cargo_bin("msd-sweep"))
        .status()
        .unwrap();
    assert!(status.success());
    let mut n = 0;
    for e in std::fs::read_dir(root.join("docs/figures")).unwrap() {
        let p = e.unwrap().path();
        if p.extension().is_some_and(|x| x == "csv") {
            let name = p.file_name().unwrap();
            let fresh = tmp.path().join(name);
            assert_eq!(
                std::fs::read_to_string(&fresh).unwrap(),
                std::fs::read_to_string(&p).unwrap(),
                "{}",
                name.to_string_lossy()
            );
            // Each figure: a PNG of the script's 800 x 480, not blank.
            let png = tmp.path().join(name).with_extension("png");
            let (size, px) = png_pixels(&png);
            assert_eq!(size, (800, 480), "{}", png.display());
            let var = variance(&px);
            assert!(var > 100.0, "{}: variance {var}", png.display());
            n += 1;
        }
    }
    assert!(n >= 7, "{n} figures");
}

/// The library call behind `plot`: what it drew is what `--points` writes.
#[test]
fn the_points_file_is_what_was_drawn() {
    let tmp = tempfile::tempdir().unwrap();
    let out = sweep(tmp.path(), "seed-resonance");
    let req = PlotRequest {
        x: "wf".into(),
        ys: vec!["amplitude".into()],
        by: Some("c".into()),
        heat: None,
        heat_y: None,
        conds: vec![],
        frame: frame(),
    };
    let (drawn, _) =
        msd_sweep::internals::view::plot(&out, &req, &tmp.path().join("a.svg")).unwrap();
    let Drawn::Lines(curves) = &drawn else {
        panic!("lines")
    };
    let csv = tmp.path().join("a.csv");
    resonance_plot(&out, "640x400")
        .arg("--points")
        .arg(&csv)
        .arg("-o")
        .arg(tmp.path().join("b.svg"))
        .assert()
        .success();
    let text = std::fs::read_to_string(&csv).unwrap();
    assert_eq!(text, msd_sweep::internals::view::points_csv(&drawn));
    assert_eq!(
        text.lines().count(),
        1 + curves.iter().map(|c| c.points.len()).sum::<usize>()
    );
    assert!(text.lines().any(|l| l == "\"amplitude, c=0\",1.0,inf"));
}

/// `msd-sweep plot ARGS... -o FIG` on the table `table`.
fn plot_cmd(table: &Path, args: &[&str], fig: &Path) -> Command {
    let mut c = bin();
    c.arg("plot").arg(table).args(args).arg("-o").arg(fig);
    c
}

fn stderr(o: &assert_cmd::assert::Assert) -> String {
    String::from_utf8_lossy(&o.get_output().stderr).into_owned()
}

/// The texts of an SVG's `<text>` elements, with their attributes.
fn svg_texts(svg: &str) -> Vec<(String, HashMap<String, String>)> {
    let doc = roxmltree::Document::parse(svg).unwrap();
    doc.descendants()
        .filter(|n| n.has_tag_name("text"))
        .map(|n| {
            let attrs = n
                .attributes()
                .map(|a| (a.name().to_owned(), a.value().to_owned()))
                .collect();
            (n.text().unwrap_or("").trim().to_owned(), attrs)
        })
        .collect()
}

/// `--where` matches within a relative 1e-9: `k=K,zeta=0.05` finds the
/// rows of a computed column whose 0.05 is off by an ulp (and differs in
/// its bits from k to k), a value that matches nothing is refused (64)
/// with the nearest values, and one column may take several values, by
/// commas or by repeated `--where`.
#[test]
fn where_matches_within_a_tolerance_and_takes_several_values() {
    let tmp = tempfile::tempdir().unwrap();
    // c for zeta = 0.05 at each k (m = 3): zeta, computed, lands on either
    // side of 0.05 by an ulp or so.
    let ks = [1e6, 2e6, 3e6, 5e6, 7e6, 11e6, 13e6];
    let cs: Vec<String> = ks
        .iter()
        .map(|k: &f64| format!("{:?}", 0.05 * 2.0 * (k * 3.0).sqrt()))
        .collect();
    let grid = tmp.path().join("z.toml");
    std::fs::write(
        &grid,
        format!(
            "[parameters]\nm = 3.0\nk = {ks:?}\nc = [{}]\nwf = [0.5, 1.0, 2.0]\n",
            cs.join(", ")
        ),
    )
    .unwrap();
    let out = tmp.path().join("z.parquet");
    bin().arg(&grid).arg("-o").arg(&out).assert().success();
    let all = floats(&out);
    let table = Table::open(&out).unwrap();
    let zeta_of = |k: f64| -> Vec<f64> {
        (0..all["k"].len())
            .filter(|&r| all["k"][r] == k && (all["zeta"][r] - 0.05).abs() < 1e-12)
            .map(|r| all["zeta"][r])
            .collect()
    };
    // The premise: the rows near 0.05 do not all hold the same bits.
    let mut bits: Vec<u64> = ks
        .iter()
        .flat_map(|&k| zeta_of(k))
        .map(f64::to_bits)
        .collect();
    bits.sort_unstable();
    bits.dedup();
    assert!(
        bits.len() > 1,
        "every zeta near 0.05 is one double: {bits:?}"
    );
    for &k in &ks {
        let cond =
            msd_sweep::internals::view::table::parse_where(&format!("k={k:e},zeta=0.05")).unwrap();
        let (cols, _) = select::select(&table, &["wf".into(), "zeta".into()], &cond).unwrap();
        assert_eq!(cols[0].len(), 3, "k = {k}");
        assert_eq!(zeta_of(k).len(), 3);
        for i in 0..3 {
            assert!(zeta_of(k).contains(&cols[1].num(i)));
        }
    }

    // Nothing within the tolerance: 64, and the nearest values.
    let resonance = sweep(tmp.path(), "seed-resonance");
    let fig = tmp.path().join("w.svg");
    let o = plot_cmd(
        &resonance,
        &["--x", "wf", "--y", "amplitude", "--where", "c=0.33"],
        &fig,
    )
    .assert()
    .code(64);
    let err = stderr(&o);
    assert!(
        err.contains("c=0.33 matches no row")
            && err.contains("within 1e-9")
            && err.contains("the nearest are 0.3 and 0.5"),
        "{err}"
    );
    let o = plot_cmd(
        &resonance,
        &["--x", "wf", "--y", "amplitude", "--where", "wf=99999"],
        &fig,
    )
    .assert()
    .code(64);
    assert!(stderr(&o).contains("the largest is 3"), "{}", stderr(&o));
    assert!(!fig.exists());

    // Several values of one column: by commas, or by repeating --where.
    let table = Table::open(&resonance).unwrap();
    for args in [
        vec!["--where", "c=0.3,0.7"],
        vec!["--where", "c=0.3", "--where", "c=0.7"],
    ] {
        let mut a = vec!["--x", "wf", "--y", "amplitude", "--by", "c", "--overwrite"];
        a.extend(args);
        let o = plot_cmd(&resonance, &a, &fig).assert().success();
        assert!(stderr(&o).contains("where c=0.3,0.7"), "{}", stderr(&o));
    }
    let cond = msd_sweep::internals::view::table::parse_where("c=0.3,0.7,wf=1").unwrap();
    let (curves, _) =
        select::curves(&table, "wf", &["amplitude".into()], Some("c"), &cond, 100).unwrap();
    let labels: Vec<&str> = curves.iter().map(|c| c.label.as_str()).collect();
    assert_eq!(labels, ["amplitude, c=0.3", "amplitude, c=0.7"]);
    assert!(
        curves
            .iter()
            .all(|c| c.points.len() == 1 && c.points[0].0 == 1.0)
    );
}

/// Small values read as numbers: the tick labels of an axis near 1e-5 are
/// distinct numbers, none of them "0.0" or "-0.0".
#[test]
fn tick_labels_of_small_values_are_distinct_numbers() {
    let tmp = tempfile::tempdir().unwrap();
    let grid = tmp.path().join("s.toml");
    std::fs::write(
        &grid,
        "[parameters]\nm = 1.0\nk = 1.0\nc = 1.0\nf0 = 1e-5\nwf = { start = 0.0, stop = 3.0, num = 61 }\n",
    )
    .unwrap();
    let out = tmp.path().join("s.parquet");
    bin().arg(&grid).arg("-o").arg(&out).assert().success();
    let fig = tmp.path().join("s.svg");
    plot_cmd(
        &out,
        &["--x", "wf", "--y", "amplitude", "--ylim", "-1e-5,1.2e-5"],
        &fig,
    )
    .assert()
    .success();
    let svg = std::fs::read_to_string(&fig).unwrap();
    let texts = svg_texts(&svg);
    // The y ticks: right-anchored numbers left of the plot.
    let ticks: Vec<&str> = texts
        .iter()
        .filter(|(_, a)| a.get("text-anchor").is_some_and(|v| v == "end"))
        .map(|(t, _)| t.as_str())
        .collect();
    assert!(ticks.len() >= 4, "{ticks:?}");
    assert!(
        !ticks.iter().any(|t| *t == "0.0" || *t == "-0.0"),
        "{ticks:?}"
    );
    let mut values: Vec<f64> = ticks.iter().map(|t| t.parse::<f64>().unwrap()).collect();
    assert!(
        values.iter().all(|v| (-1e-5..=1.2e-5).contains(v)),
        "{ticks:?}"
    );
    values.sort_by(f64::total_cmp);
    values.dedup();
    assert_eq!(values.len(), ticks.len(), "{ticks:?}");
    assert!(
        ticks.iter().any(|t| t.contains("e-5") || t.contains("e-6")),
        "{ticks:?}"
    );
}

/// Legend labels are the shortest that tell the curves apart, without the
/// float noise of a linspace (`0.06000000000000001` reads `0.06`); with
/// more curves than fit, the legend says how many it left out, and stays
/// inside the figure.
#[test]
fn legends_are_short_and_say_what_they_cut() {
    let tmp = tempfile::tempdir().unwrap();
    let grid = tmp.path().join("l.toml");
    std::fs::write(
        &grid,
        "[parameters]\nm = 1.0\nk = 1.0\nc = { start = 0.02, stop = 0.6, num = 30 }\n\
         wf = { start = 0.0, stop = 2.0, num = 41 }\n",
    )
    .unwrap();
    let out = tmp.path().join("l.parquet");
    bin().arg(&grid).arg("-o").arg(&out).assert().success();
    let table = Table::open(&out).unwrap();
    let (curves, _) =
        select::curves(&table, "wf", &["amplitude".into()], Some("c"), &[], 100).unwrap();
    assert_eq!(curves.len(), 30);
    // The premise: the file's c values carry float noise.
    let cs = &floats(&out)["c"];
    assert!(
        cs.iter()
            .any(|c| msd_sweep::internals::view::table::format_number(*c).len() > 10),
        "no noisy value"
    );
    for (i, c) in curves.iter().enumerate() {
        let want = format!("{:.2}", 0.02 * (i + 1) as f64);
        let want = want.trim_end_matches('0');
        assert_eq!(c.by.as_deref(), Some(want), "{}", c.label);
    }
    let fig = tmp.path().join("l.svg");
    plot_cmd(&out, &["--x", "wf", "--y", "amplitude", "--by", "c"], &fig)
        .assert()
        .success();
    let svg = std::fs::read_to_string(&fig).unwrap();
    let texts = svg_texts(&svg);
    let more: Vec<&String> = texts
        .iter()
        .map(|(t, _)| t)
        .filter(|t| t.contains("more"))
        .collect();
    assert_eq!(more.len(), 1, "{more:?}");
    let shown = texts
        .iter()
        .filter(|(t, _)| t.starts_with("amplitude, c="))
        .count();
    assert_eq!(*more[0], format!("… and {} more", 30 - shown));
    assert!(shown >= 10, "{shown}");
    for (t, a) in &texts {
        let y: f64 = a["y"].parse().unwrap();
        assert!((0.0..500.0).contains(&y), "{t} at y = {y}");
    }
}

/// Log axes and limits: `--log-y` (and the old `--logy`) draw a log axis,
/// `--ylim` cuts what lies beyond it at the frame, `--log-z` colours a heat
/// map by the logarithm, and the colour bar's label stands upright beside
/// the bar, whole, within the figure.
#[test]
fn log_axes_limits_and_the_colour_bar() {
    let tmp = tempfile::tempdir().unwrap();
    let out = sweep(tmp.path(), "seed-resonance");
    let fig = tmp.path().join("a.svg");
    let texts = |args: &[&str]| {
        let mut a = vec!["--x", "wf", "--y", "amplitude", "--by", "c", "--overwrite"];
        a.extend(args);
        plot_cmd(&out, &a, &fig).assert().success();
        svg_texts(&std::fs::read_to_string(&fig).unwrap())
    };
    let lin = texts(&[]);
    for flag in ["--log-y", "--logy"] {
        let log = texts(&[flag]);
        // Powers of ten among the y ticks, which the linear axis has not.
        let has = |t: &[(String, HashMap<String, String>)], s: &str| t.iter().any(|(x, _)| x == s);
        assert!(has(&log, "0.01") && has(&log, "1"), "{flag}: {log:?}");
        assert!(!has(&lin, "0.01"));
    }
    // --ylim 0,0.5: the undamped spike (to +inf, 5 nearby) is cut at 0.5.
    plot_cmd(
        &out,
        &[
            "--x",
            "wf",
            "--y",
            "amplitude",
            "--by",
            "c",
            "--ylim",
            "0,0.5",
            "--overwrite",
        ],
        &fig,
    )
    .assert()
    .success();
    let svg = std::fs::read_to_string(&fig).unwrap();
    let doc = roxmltree::Document::parse(&svg).unwrap();
    let ys: Vec<i64> = doc
        .descendants()
        .filter(|n| n.has_tag_name("polyline"))
        .filter(|n| n.attribute("stroke") == Some("#1F77B4"))
        .flat_map(|n| {
            n.attribute("points")
                .unwrap()
                .split_whitespace()
                .map(|p| p.split(',').nth(1).unwrap().parse::<i64>().unwrap())
                .collect::<Vec<_>>()
        })
        .collect();
    assert!(!ys.is_empty());
    let top = *ys.iter().min().unwrap();
    assert!(top >= 12, "the undamped curve leaves the frame: y = {top}");
    assert!(
        ys.iter().filter(|&&y| y == top).count() >= 2,
        "cut at the frame's top"
    );
    let fresh = tmp.path().join("fresh.svg");
    let o = plot_cmd(
        &out,
        &["--x", "wf", "--y", "amplitude", "--ylim", "0,1", "--log-y"],
        &fresh,
    )
    .assert()
    .code(64);
    assert!(stderr(&o).contains("above 0"), "{}", stderr(&o));
    plot_cmd(
        &out,
        &["--x", "wf", "--y", "amplitude", "--ylim", "1,0"],
        &fresh,
    )
    .assert()
    .code(64);

    // The heat map's colour bar, on a log scale.
    let tmd = sweep(tmp.path(), "tuned-mass-damper");
    let map = tmp.path().join("m.svg");
    let args = [
        "--heat",
        "peak_primary_amplification",
        "--x",
        "tuning",
        "--y",
        "zeta_a",
        "--where",
        "wf=0",
        "--log-z",
    ];
    plot_cmd(&tmd, &args, &map).assert().success();
    let texts = svg_texts(&std::fs::read_to_string(&map).unwrap());
    let (_, a) = texts
        .iter()
        .find(|(t, _)| t == "peak_primary_amplification")
        .expect("the whole label");
    assert!(
        a.get("transform")
            .is_some_and(|t| t.starts_with("rotate(270")),
        "{a:?}"
    );
    let x: f64 = a["x"].parse().unwrap();
    assert!(x > 640.0 && x < 795.0, "label at x = {x}");
    // Log ticks on the bar (the values run from 6.4 to 174).
    for t in ["10", "20", "50", "100"] {
        assert!(texts.iter().any(|(s, _)| s == t), "tick {t}: {texts:?}");
    }
    // The colours are those of the logarithm.
    let table = Table::open(&tmd).unwrap();
    let cond = msd_sweep::internals::view::table::parse_where("wf=0").unwrap();
    let (heat, _) = msd_sweep::internals::view::heat_cells(
        &table,
        "tuning",
        "zeta_a",
        "peak_primary_amplification",
        &cond,
    )
    .unwrap();
    let scale = draw::Scale::of(heat.cells.iter().flatten().copied(), true);
    let colours = draw::cell_colours(&heat, &scale);
    let (lo, hi) = (scale.lo.ln(), scale.hi.ln());
    let mut coloured = 0;
    for (c, v) in colours.iter().zip(&heat.cells) {
        match v {
            Some(v) => {
                assert_eq!(*c, Some(draw::viridis((v.ln() - lo) / (hi - lo))));
                coloured += 1;
            }
            None => assert_eq!(*c, None),
        }
    }
    assert!(coloured > 6000, "{coloured} cells");
    let o = plot_cmd(&out, &["--x", "wf", "--y", "amplitude", "--log-z"], &fresh)
        .assert()
        .code(64);
    assert!(
        stderr(&o).contains("--log-z is for heat maps"),
        "{}",
        stderr(&o)
    );
    assert!(!fresh.exists());
}

/// Bad figure paths are refused before anything is drawn, with the path
/// as given: an extension that is no format (64, and the ones allowed), a
/// directory that does not exist or is a file (73).
#[test]
fn figure_paths_name_what_is_wrong() {
    let tmp = tempfile::tempdir().unwrap();
    let out = sweep(tmp.path(), "seed-resonance");
    let args = ["--x", "wf", "--y", "amplitude"];
    let o = plot_cmd(&out, &args, &tmp.path().join("x.jpg"))
        .assert()
        .code(64);
    let err = stderr(&o);
    assert!(
        err.contains(&format!("-o {}", tmp.path().join("x.jpg").display()))
            && err.contains(".svg or .png")
            && !err.contains("tmp.jpg"),
        "{err}"
    );
    let nodir = tmp.path().join("nodir");
    let o = plot_cmd(&out, &args, &nodir.join("x.png"))
        .assert()
        .code(73);
    let err = stderr(&o);
    assert!(
        err.contains(&format!(
            "cannot write {}: the directory {} does not exist",
            nodir.join("x.png").display(),
            nodir.display()
        )),
        "{err}"
    );
    let file = tmp.path().join("afile");
    std::fs::write(&file, "").unwrap();
    let o = plot_cmd(&out, &args, &file.join("x.png")).assert().code(73);
    assert!(
        stderr(&o).contains(&format!("{} is not a directory", file.display())),
        "{}",
        stderr(&o)
    );
    let mut c = plot_cmd(&out, &args, &tmp.path().join("ok.svg"));
    c.arg("--points").arg(nodir.join("p.csv"));
    let o = c.assert().code(73);
    assert!(stderr(&o).contains("does not exist"), "{}", stderr(&o));
    assert!(!tmp.path().join("ok.svg").exists());
    // Without write permission: refused (73) unless this user may write
    // there all the same (root), when the figure is drawn.
    use std::os::unix::fs::PermissionsExt;
    let ro = tmp.path().join("ro");
    std::fs::create_dir(&ro).unwrap();
    std::fs::set_permissions(&ro, std::fs::Permissions::from_mode(0o555)).unwrap();
    let may_write = std::fs::write(ro.join("probe"), "").is_ok();
    let _ = std::fs::remove_file(ro.join("probe"));
    let a = plot_cmd(&out, &args, &ro.join("x.png")).assert();
    if may_write {
        a.success();
        assert!(ro.join("x.png").exists());
    } else {
        let err = stderr(&a.code(73));
        assert!(
            err.contains(&format!("the directory {} is not writable", ro.display())),
            "{err}"
        );
    }
    std::fs::set_permissions(&ro, std::fs::Permissions::from_mode(0o755)).unwrap();
}

/// The PNG is anti-aliased: a curve's edges blend its colour into the
/// white behind it, in many pixels of shades between the two.
#[test]
fn png_figures_are_anti_aliased() {
    let tmp = tempfile::tempdir().unwrap();
    let out = sweep(tmp.path(), "seed-resonance");
    let png = tmp.path().join("r.png");
    resonance_plot(&out, "640x400")
        .arg("-o")
        .arg(&png)
        .assert()
        .success();
    let (_, px) = png_pixels(&png);
    let (r, g, b) = msd_sweep::internals::view::plot::PALETTE[0];
    let blends = px
        .chunks(3)
        .filter(|p| {
            // p = a * colour + (1 - a) * white, 0.15 < a < 0.85, within 3.
            let a = (255.0 - f64::from(p[0])) / (255.0 - f64::from(r));
            (0.15..0.85).contains(&a)
                && [(p[1], g), (p[2], b)].iter().all(|&(v, c)| {
                    let want = a * f64::from(c) + (1.0 - a) * 255.0;
                    (f64::from(v) - want).abs() <= 3.0
                })
        })
        .count();
    assert!(blends > 150, "{blends} blended pixels of the first curve");
}
