//! The dry run's size estimate against the files a run writes: every sweep
//! in sweeps/ with every codec, each table and both together.

use std::path::{Path, PathBuf};

use msd_sweep::grid::{Compression, Limits, load};
use msd_sweep::{Phase, WriteOptions};

const CODECS: [(&str, Compression); 4] = [
    ("zstd", Compression::Zstd),
    ("snappy", Compression::Snappy),
    ("lz4", Compression::Lz4),
    ("none", Compression::None),
];

/// The README's promise for `--dry-run`.
const TOLERANCE: f64 = 0.20;

fn sweeps() -> Vec<PathBuf> {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("sweeps");
    let mut paths: Vec<PathBuf> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "toml"))
        .collect();
    paths.sort();
    paths
}

fn size(path: &Path) -> u64 {
    std::fs::metadata(path).unwrap().len()
}

/// The estimate and the files written for `path` with `codec`, as a row of
/// ratios, and the tables outside the tolerance.
fn compare(path: &Path, codec_name: &str, codec: Compression, dir: &Path) -> (String, Vec<String>) {
    let name = path.file_stem().unwrap().to_string_lossy().into_owned();
    let mut grid = load(path, Limits::default()).unwrap();
    grid.compression = codec;
    // Beside the metrics table, in the temporary directory.
    if let Some(t) = grid.trajectory.as_mut() {
        t.output = None;
    }
    let estimate = msd_sweep::estimated_size(&grid);
    let options = WriteOptions {
        output: Some(dir.join(format!("{name}-{codec_name}.parquet"))),
        buffered_io: true,
        ..Default::default()
    };
    let summary = msd_sweep::write(&grid, &options, |_, _| {}).unwrap();
    let metrics = size(&summary.path);
    let trajectory = summary.trajectory.as_ref().map(|(p, _)| size(p));
    std::fs::remove_file(&summary.path).unwrap();
    if let Some((p, _)) = &summary.trajectory {
        std::fs::remove_file(p).unwrap();
    }
    assert_eq!(
        estimate.trajectory.is_some(),
        trajectory.is_some(),
        "{name} {codec_name}: a trajectory estimate exactly when there is a table"
    );
    let mut row = format!("{name:20} {codec_name:6}");
    let mut outside = Vec::new();
    let pairs = [
        ("metrics", Some(estimate.metrics), Some(metrics)),
        ("trajectory", estimate.trajectory, trajectory),
        (
            "total",
            Some(estimate.total()),
            Some(metrics + trajectory.unwrap_or(0)),
        ),
    ];
    for (table, estimated, real) in pairs {
        let (Some(estimated), Some(real)) = (estimated, real) else {
            row.push_str("      -");
            continue;
        };
        let ratio = estimated as f64 / real as f64;
        row.push_str(&format!(" {ratio:6.3}"));
        if (ratio - 1.0).abs() > TOLERANCE {
            outside.push(format!(
                "{name} {codec_name} {table}: estimated {estimated}, wrote {real} ({ratio:.3})"
            ));
        }
        if estimate.exact {
            assert_eq!(estimated, real, "{name} {codec_name} {table}: exact");
        }
    }
    (row, outside)
}

#[test]
fn estimates_are_within_20_percent_for_every_sweep_and_codec() {
    let sweeps = sweeps();
    assert!(sweeps.len() >= 10, "the sweeps are there: {sweeps:?}");
    let dir = tempfile::tempdir().unwrap();
    let cases: Vec<(usize, &Path, &str, Compression)> = sweeps
        .iter()
        .flat_map(|p| CODECS.iter().map(move |&(n, c)| (p.as_path(), n, c)))
        .enumerate()
        .map(|(i, (p, n, c))| (i, p, n, c))
        .collect();
    // Two at a time: a run alone leaves a core idle much of the time (the
    // trajectory's writer and the row groups' assembly run on one thread).
    let queue = std::sync::Mutex::new(cases.clone());
    let results = std::sync::Mutex::new(Vec::new());
    std::thread::scope(|s| {
        for _ in 0..2 {
            s.spawn(|| {
                loop {
                    // The queue's lock is released before the case runs.
                    let next = queue.lock().unwrap().pop();
                    let Some((i, path, codec_name, codec)) = next else {
                        break;
                    };
                    let result = compare(path, codec_name, codec, dir.path());
                    results.lock().unwrap().push((i, result));
                }
            });
        }
    });
    let mut results = results.into_inner().unwrap();
    assert_eq!(results.len(), cases.len());
    results.sort_by_key(|(i, _)| *i);
    let mut report = String::from("estimate / real: metrics, trajectory, total\n");
    let mut outside = Vec::new();
    for (_, (row, out)) in results {
        report.push_str(&row);
        report.push('\n');
        outside.extend(out);
    }
    eprintln!("{report}");
    assert!(outside.is_empty(), "outside ±20 %:\n{}", outside.join("\n"));
}

#[test]
fn run_reports_the_metrics_phase_then_the_trajectory_phase() {
    // 3 row groups of 1000 rows (a chunk each), then 3000 points of 50
    // times in batches of 1310 points (65 500 rows).
    let grid = msd_sweep::grid::parse(
        "[parameters]\nm = [1.0, 2.0, 3.0]\nk = 1.0\nc = 0.5\n\
         wf = { start = 0.0, stop = 2.0, num = 1000 }\n\
         [trajectory]\nt = { start = 0.0, stop = 5.0, num = 50 }\n\
         [output]\nrow_group_rows = 1000\n",
        "p",
        Limits::default(),
    )
    .unwrap();
    let dir = tempfile::tempdir().unwrap();
    let options = WriteOptions {
        output: Some(dir.path().join("p.parquet")),
        ..Default::default()
    };
    let mut reports = Vec::new();
    msd_sweep::write(&grid, &options, |phase, done| reports.push((phase, done))).unwrap();
    use Phase::{Metrics, Trajectory};
    assert_eq!(
        reports,
        [
            (Metrics, 1000),
            (Metrics, 2000),
            (Metrics, 3000),
            (Trajectory, 0),
            (Trajectory, 65_500),
            (Trajectory, 131_000),
            (Trajectory, 150_000),
        ]
    );
}

#[test]
fn estimates_hold_for_small_row_groups_and_points_of_many_times() {
    // Sampled, not exact: a metrics table in 56 row groups of 5000 rows
    // (pieces of a row group each), and a trajectory table of two points of
    // 150 001 times each (pieces are slices of a point's times), in row
    // groups that end inside a point.
    let dir = tempfile::tempdir().unwrap();
    let grids = [
        "[parameters]\nm = [1.0, 2.0]\nk = 1.0\nc = [0.2, 0.5]\n\
         wf = { start = 0.0, stop = 3.0, num = 70000 }\n\
         [metrics]\ngroups = [\"system\", \"response\", \"step\"]\n\
         [output]\nrow_group_rows = 5000\n",
        "[parameters]\nm = 1.0\nk = 1.0\nc = [0.1, 0.7]\nwf = 0.9\n\
         [trajectory]\nt = { start = 0.0, stop = 60.0, num = 150001 }\n\
         [output]\nrow_group_rows = 100000\n",
    ];
    for (i, text) in grids.iter().enumerate() {
        let path = dir.path().join(format!("g{i}.toml"));
        std::fs::write(&path, text).unwrap();
        for (codec_name, codec) in [CODECS[0], CODECS[1]] {
            let grid = {
                let mut g = load(&path, Limits::default()).unwrap();
                g.compression = codec;
                g
            };
            assert!(!msd_sweep::estimated_size(&grid).exact);
            let (row, outside) = compare(&path, codec_name, codec, dir.path());
            eprintln!("{row}");
            assert!(outside.is_empty(), "outside ±20 %:\n{}", outside.join("\n"));
        }
    }
}
