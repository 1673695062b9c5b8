//! `[output] float_encoding = "plain"` and `--float-encoding plain`: files
//! that use no encoding beyond PLAIN, RLE, RLE_DICTIONARY and
//! DELTA_BINARY_PACKED (what fastparquet and older readers read; the interop
//! test reads them with fastparquet), holding the same values as the default
//! BYTE_STREAM_SPLIT file, for every model, the trajectory table and a
//! shard's part; a bad value is an invalid grid (65) naming key and line.

use std::fs::File;
use std::path::Path;

use parquet::basic::Encoding;
use parquet::file::reader::{FileReader, SerializedFileReader};

use crate::common::columns;

use crate::common::msd as bin;

fn read(path: &Path) -> Vec<arrow_array::RecordBatch> {
    let b = parquet::arrow::arrow_reader::ParquetRecordBatchReaderBuilder::try_new(
        File::open(path).unwrap(),
    )
    .unwrap();
    b.build().unwrap().map(|b| b.unwrap()).collect()
}

/// Every encoding any column chunk of the file uses.
fn encodings(path: &Path) -> Vec<Encoding> {
    let r = SerializedFileReader::new(File::open(path).unwrap()).unwrap();
    let mut all: Vec<Encoding> = Vec::new();
    for rg in r.metadata().row_groups() {
        for c in rg.columns() {
            for e in c.encodings() {
                if !all.contains(&e) {
                    all.push(e);
                }
            }
        }
    }
    all
}

const PORTABLE: [Encoding; 4] = [
    Encoding::PLAIN,
    Encoding::RLE,
    Encoding::RLE_DICTIONARY,
    Encoding::DELTA_BINARY_PACKED,
];

const GRIDS: [(&str, &str); 5] = [
    (
        "mechanical",
        "[parameters]\nm = [1.0, 2.0]\nk = 4.0\nc = [0.0, 1.0, 4.0, 10.0]\n\
         wf = { start = 0.0, stop = 4.0, num = 41 }\n\
         [metrics]\ngroups = [\"system\", \"response\", \"transient\", \"step\"]\n\
         [output]\nrow_group_rows = 100\n",
    ),
    (
        "electrical",
        "model = \"electrical\"\n[parameters]\nL = [0.5, 1.0]\nC = 1.0\nR = [0.0, 0.5, 3.0]\n\
         V0 = 0.1\nwf = { start = 0.0, stop = 3.0, num = 31 }\n",
    ),
    (
        "chain",
        "model = \"chain\"\ndofs = 3\nexcitation = \"base\"\n[parameters]\nm1 = 1.0\n\
         m2 = [0.5, 1.0]\nm3 = 1.0\nk1 = 1.0\nk2 = 2.0\nk3 = [1.0, 3.0]\nc1 = 0.05\n\
         c2 = [0.0, 0.1]\nc3 = 0.1\nu0 = 0.01\nwf = { start = 0.0, stop = 3.0, num = 41 }\n",
    ),
    (
        "absorber",
        "model = \"absorber\"\n[parameters]\nm = 1.0\nk = 1.0\nc = 0.0\nmu = 0.05\n\
         tuning = [0.9, 0.95]\nzeta_a = [0.0, 0.1]\nf0 = 1.0\n\
         wf = { start = 0.0, stop = 2.0, num = 41 }\n",
    ),
    (
        "quarter_car",
        "model = \"quarter_car\"\n[parameters]\nms = [250.0, 400.0]\nmu_s = 40.0\nks = 20000.0\n\
         cs = [0.0, 1500.0]\nkt = 200000.0\nct = 0.0\nz0 = 0.01\n\
         f_hz = { start = 0.5, stop = 25.0, num = 30, scale = \"log\" }\n",
    ),
];

#[test]
fn plain_files_use_only_portable_encodings_and_hold_the_same_values() {
    let tmp = tempfile::tempdir().unwrap();
    for (name, text) in GRIDS {
        let grid = tmp.path().join(format!("{name}.toml"));
        std::fs::write(&grid, text).unwrap();
        let default = tmp.path().join(format!("{name}.parquet"));
        let flag = tmp.path().join(format!("{name}-flag.parquet"));
        let key = tmp.path().join(format!("{name}-key.parquet"));
        bin().arg(&grid).arg("-o").arg(&default).assert().success();
        bin()
            .arg(&grid)
            .args(["--float-encoding", "plain", "-o"])
            .arg(&flag)
            .assert()
            .success();
        // The grid's own key, in an [output] table.
        let keyed = tmp.path().join(format!("{name}-key.toml"));
        let with_key = if text.contains("[output]") {
            text.replace("[output]\n", "[output]\nfloat_encoding = \"plain\"\n")
        } else {
            format!("{text}[output]\nfloat_encoding = \"plain\"\n")
        };
        std::fs::write(&keyed, with_key).unwrap();
        bin().arg(&keyed).arg("-o").arg(&key).assert().success();

        assert!(
            encodings(&default).contains(&Encoding::BYTE_STREAM_SPLIT),
            "{name}: the default is BYTE_STREAM_SPLIT"
        );
        for plain in [&flag, &key] {
            let used = encodings(plain);
            assert!(
                used.iter().all(|e| PORTABLE.contains(e)),
                "{name}: {used:?} in {}",
                plain.display()
            );
            assert!(used.contains(&Encoding::PLAIN));
            assert_eq!(columns(&read(plain)), columns(&read(&default)), "{name}");
        }
        // The key (a grid file's text) and the flag give the same pages.
        let (a, b) = (
            SerializedFileReader::new(File::open(&flag).unwrap()).unwrap(),
            SerializedFileReader::new(File::open(&key).unwrap()).unwrap(),
        );
        assert_eq!(
            a.metadata().file_metadata().num_rows(),
            b.metadata().file_metadata().num_rows()
        );
    }
}

#[test]
fn the_trajectory_table_and_shard_parts_follow_the_setting() {
    let tmp = tempfile::tempdir().unwrap();
    let grid = tmp.path().join("t.toml");
    std::fs::write(
        &grid,
        "[parameters]\nm = 1.0\nk = [1.0, 4.0]\nc = [0.0, 0.5, 3.0]\nf0 = 0.1\nwf = [0.0, 1.0]\n\
         y0 = 0.1\n[trajectory]\nt = { start = 0.0, stop = 10.0, num = 101 }\n",
    )
    .unwrap();
    bin()
        .arg(&grid)
        .arg("-o")
        .arg(tmp.path().join("d.parquet"))
        .assert()
        .success();
    bin()
        .arg(&grid)
        .args(["--float-encoding", "plain", "-o"])
        .arg(tmp.path().join("p.parquet"))
        .assert()
        .success();
    let (d, p) = (
        tmp.path().join("d-trajectory.parquet"),
        tmp.path().join("p-trajectory.parquet"),
    );
    assert!(encodings(&d).contains(&Encoding::BYTE_STREAM_SPLIT));
    assert!(
        encodings(&p).iter().all(|e| PORTABLE.contains(e)),
        "{:?}",
        encodings(&p)
    );
    assert_eq!(columns(&read(&p)), columns(&read(&d)));
    // A shard's parts, metrics and trajectory.
    bin()
        .arg(&grid)
        .args(["--float-encoding", "plain", "--shard", "1/3", "-o"])
        .arg(tmp.path().join("ds"))
        .assert()
        .success();
    for part in [
        tmp.path().join("ds/part-00001-of-00003.parquet"),
        tmp.path().join("ds-trajectory/part-00001-of-00003.parquet"),
    ] {
        let used = encodings(&part);
        assert!(used.iter().all(|e| PORTABLE.contains(e)), "{used:?}");
    }
    // The same shard in the default encoding is another sweep's part (other
    // bytes): refused (73) rather than passed for complete.
    bin()
        .arg(&grid)
        .args(["--shard", "1/3", "-o"])
        .arg(tmp.path().join("ds"))
        .assert()
        .code(73);
}

#[test]
fn a_bad_float_encoding_is_an_invalid_grid_or_a_usage_error() {
    let tmp = tempfile::tempdir().unwrap();
    let grid = tmp.path().join("g.toml");
    std::fs::write(
        &grid,
        "[parameters]\nm = 1.0\nk = 1.0\nc = 0.1\n[output]\nfloat_encoding = \"byte_split\"\n",
    )
    .unwrap();
    let out = bin().arg(&grid).assert().code(65);
    let err = String::from_utf8_lossy(&out.get_output().stderr).into_owned();
    assert!(
        err.contains("output.float_encoding")
            && err.contains("line 6")
            && err.contains("byte_split")
            && err.contains("byte_stream_split"),
        "{err}"
    );
    bin()
        .arg(&grid)
        .args(["--float-encoding", "split"])
        .assert()
        .code(64);
}
