//! Page checksums: every page the tool writes carries the CRC-32 of its
//! bytes; `verify` finds every byte flipped inside a page and names its
//! column; `plot` and `inspect` stop on a damaged page they read; a foreign
//! file without checksums is "nothing to verify", never "damaged"; damage
//! in the footer is an unreadable file, not a panic; `status` without
//! `_SUCCESS` counts a damaged part as missing.

use std::path::{Path, PathBuf};

use msd_sweep::{FileReport, verify_file};
use parquet::file::reader::{FileReader, SerializedFileReader};

use crate::common::{Rng, msd, write};

/// A grid of several row groups, with per-row floats, dictionary columns
/// (`damping_class`) and run-structured ones, in `codec`.
fn grid(codec: &str) -> String {
    format!(
        "[parameters]\nm = [1.0, 2.0]\nk = [1.0, 4.0, 9.0]\nc = [0.0, 0.3, 2.5]\n\
         wf = {{ start = 0.0, stop = 3.0, num = 300 }}\n\
         [output]\nrow_group_rows = 2000\ncompression = \"{codec}\"\n"
    )
}

/// Runs `grid` into `dir/name.parquet`.
fn sweep(dir: &Path, name: &str, text: &str) -> PathBuf {
    let g = write(dir, &format!("{name}.toml"), text);
    let out = dir.join(format!("{name}.parquet"));
    msd().arg(&g).arg("-o").arg(&out).assert().success();
    out
}

/// Every page of `path` was read and carries a checksum, and none is damaged.
fn assert_all_checked(path: &Path) -> FileReport {
    let r = verify_file(path).unwrap();
    assert!(r.is_intact(), "{:?}", r.lines());
    assert!(r.pages > 0, "{}", path.display());
    assert_eq!(
        r.checked,
        r.pages,
        "{}: every page has a CRC-32",
        path.display()
    );
    r
}

/// The byte ranges of every page body of `path`, with the column's name,
/// from the footer and the page headers.
fn page_bodies(path: &Path) -> Vec<(String, u64, u64)> {
    let bytes = std::fs::read(path).unwrap();
    let reader = SerializedFileReader::new(std::fs::File::open(path).unwrap()).unwrap();
    let mut out = Vec::new();
    for g in reader.metadata().row_groups() {
        for c in g.columns() {
            let start = c
                .dictionary_page_offset()
                .unwrap_or(c.data_page_offset())
                .min(c.data_page_offset()) as usize;
            let end = start + c.compressed_size() as usize;
            let mut at = start;
            while at < end {
                let h = msd_sweep::page_header(&bytes[at..]).unwrap();
                let body = at + h.header_len;
                out.push((
                    c.column_path().string(),
                    body as u64,
                    (body + h.compressed_size) as u64,
                ));
                at = body + h.compressed_size;
            }
        }
    }
    out
}

#[test]
fn every_page_of_both_tables_carries_its_crc32_in_every_codec_and_encoding() {
    let tmp = tempfile::tempdir().unwrap();
    for codec in ["zstd", "snappy", "lz4", "none"] {
        let out = sweep(tmp.path(), codec, &grid(codec));
        assert_all_checked(&out);
        let plain = tmp.path().join(format!("{codec}-plain.parquet"));
        msd()
            .arg(tmp.path().join(format!("{codec}.toml")))
            .args(["--float-encoding", "plain", "-o"])
            .arg(&plain)
            .assert()
            .success();
        assert_all_checked(&plain);
    }
    // The examples, with their trajectory tables.
    let sweeps = Path::new(env!("CARGO_MANIFEST_DIR")).join("sweeps");
    for name in [
        "seed-damped-forced",
        "seed-damping-cases",
        "building-modes",
        "quarter-car-road",
        "seed-lc-circuit",
    ] {
        let out = tmp.path().join(format!("{name}.parquet"));
        msd()
            .arg(sweeps.join(format!("{name}.toml")))
            .arg("-o")
            .arg(&out)
            .assert()
            .success();
        assert_all_checked(&out);
        let trajectory = tmp.path().join(format!("{name}-trajectory.parquet"));
        if trajectory.exists() {
            assert_all_checked(&trajectory);
        }
    }
    assert!(
        tmp.path()
            .join("seed-damped-forced-trajectory.parquet")
            .exists()
    );
}

#[test]
fn every_flip_inside_a_page_is_found_with_its_column_and_stops_plot_and_inspect() {
    let tmp = tempfile::tempdir().unwrap();
    let mut rng = Rng(0x5eed_1234_abcd);
    for codec in ["zstd", "snappy", "none"] {
        let file = sweep(tmp.path(), codec, &grid(codec));
        let original = std::fs::read(&file).unwrap();
        let bodies = page_bodies(&file);
        let total: u64 = bodies.iter().map(|b| b.2 - b.1).sum();
        let damaged = tmp.path().join(format!("{codec}-damaged.parquet"));
        for flip in 0..200 {
            // A byte uniformly among the page bodies' bytes.
            let mut pick = rng.bits() % total;
            let (column, offset) = bodies
                .iter()
                .find_map(|(name, start, end)| {
                    if pick < end - start {
                        Some((name.clone(), start + pick))
                    } else {
                        pick -= end - start;
                        None
                    }
                })
                .unwrap();
            let mut bytes = original.clone();
            bytes[offset as usize] ^= 1 << (rng.bits() % 8);
            std::fs::write(&damaged, &bytes).unwrap();
            let r = verify_file(&damaged).unwrap();
            assert!(
                r.damage.iter().any(|d| d.column == column
                    && d.page.is_some()
                    && d.offset <= offset
                    && d.what.contains("CRC-32")),
                "{codec} flip {flip} at {offset} in {column}: {:?}",
                r.lines()
            );
            if flip % 20 == 0 {
                let v = msd().arg("verify").arg(&damaged).assert().code(1);
                let text = String::from_utf8_lossy(&v.get_output().stdout).into_owned();
                assert!(text.contains(&format!("column {column},")), "{text}");
                msd().arg("inspect").arg(&damaged).assert().code(65);
                // plot reads the column: the flipped page stops it.
                if !["point", "damping_class"].contains(&column.as_str()) {
                    let svg = tmp.path().join("f.svg");
                    let x = if column == "wf" { "m" } else { "wf" };
                    let a = msd()
                        .arg("plot")
                        .arg(&damaged)
                        .args(["--x", x, "--y", &column, "--overwrite", "-o"])
                        .arg(&svg)
                        .assert()
                        .code(65);
                    let err = String::from_utf8_lossy(&a.get_output().stderr).into_owned();
                    assert!(err.contains("damaged") && err.contains("verify"), "{err}");
                }
            }
        }
        msd().arg("verify").arg(&file).assert().code(0);
    }
}

#[test]
fn a_file_without_checksums_is_nothing_to_verify_not_damage() {
    let g = msd_sweep::Grid::from_toml_str(&grid("zstd")).unwrap();
    let stock = crate::common::stock_file(&g);
    let tmp = tempfile::tempdir().unwrap();
    let path = tmp.path().join("stock.parquet");
    std::fs::write(&path, &stock).unwrap();
    let r = verify_file(&path).unwrap();
    assert!(r.is_intact() && r.has_no_checksums(), "{:?}", r.lines());
    let a = msd().arg("verify").arg(&path).assert().code(0);
    let text = String::from_utf8_lossy(&a.get_output().stdout).into_owned();
    assert!(text.contains("no checksums to verify"), "{text}");
    // inspect reads it as it is.
    msd().arg("inspect").arg(&path).assert().success();
}

#[test]
fn damage_outside_the_pages_is_reported_or_left_unclaimed_never_a_panic() {
    let tmp = tempfile::tempdir().unwrap();
    let file = sweep(tmp.path(), "z", &grid("zstd"));
    let original = std::fs::read(&file).unwrap();
    let clean = verify_file(&file).unwrap();
    let bodies = page_bodies(&file);
    let in_body = |o: u64| bodies.iter().any(|b| (b.1..b.2).contains(&o));
    let damaged = tmp.path().join("d.parquet");
    let mut rng = Rng(77);
    let (mut seen, mut unclaimed) = (0, 0);
    for _ in 0..300 {
        let offset = rng.bits() % original.len() as u64;
        if in_body(offset) {
            continue;
        }
        let mut bytes = original.clone();
        bytes[offset as usize] ^= 0x10;
        std::fs::write(&damaged, &bytes).unwrap();
        // Never a panic, never more bytes claimed as checked than the pages'.
        let r = verify_file(&damaged).unwrap();
        if r.is_intact() {
            assert_eq!(r.checked_bytes, clean.checked_bytes);
            assert!(r.checked_bytes < r.bytes);
            unclaimed += 1;
        } else {
            seen += 1;
        }
    }
    assert!(
        seen > 0 && unclaimed > 0,
        "{seen} seen, {unclaimed} unclaimed"
    );
    // The footer's length, cut: an unreadable file, exit 1.
    let mut bytes = original.clone();
    let n = bytes.len();
    bytes[n - 6] ^= 0x40;
    std::fs::write(&damaged, &bytes).unwrap();
    let r = verify_file(&damaged).unwrap();
    assert!(r.unreadable.is_some(), "{:?}", r.lines());
    msd().arg("verify").arg(&damaged).assert().code(1);
    msd().arg("inspect").arg(&damaged).assert().code(66);
}

#[test]
fn a_dataset_is_verified_part_by_part_and_against_success() {
    let tmp = tempfile::tempdir().unwrap();
    let g = write(tmp.path(), "g.toml", &grid("zstd"));
    let dir = tmp.path().join("ds");
    for i in 0..3 {
        msd()
            .arg(&g)
            .args(["--shard", &format!("{i}/3"), "-o"])
            .arg(&dir)
            .assert()
            .success();
    }
    msd().arg("verify").arg(&dir).assert().code(0);
    // Damage before any _SUCCESS: status counts the part as missing.
    let part = dir.join("part-00001-of-00003.parquet");
    let original = std::fs::read(&part).unwrap();
    let body = page_bodies(&part)[3].clone();
    let mut bytes = original.clone();
    bytes[(body.1 + body.2) as usize / 2] ^= 0x01;
    std::fs::write(&part, &bytes).unwrap();
    let a = msd().arg("status").arg(&dir).assert().code(1);
    let text = String::from_utf8_lossy(&a.get_output().stdout).into_owned();
    assert!(
        text.contains("damaged") && text.contains("part-00001"),
        "{text}"
    );
    assert!(!dir.join("_SUCCESS").exists());
    // Repaired, the dataset completes and _SUCCESS is written.
    std::fs::write(&part, &original).unwrap();
    msd().arg("status").arg(&dir).assert().code(0);
    assert!(dir.join("_SUCCESS").exists());
    // Damaged again: verify names the page and the manifest's mismatch.
    std::fs::write(&part, &bytes).unwrap();
    let a = msd().args(["verify", "--json"]).arg(&dir).assert().code(1);
    let json: serde_json::Value = serde_json::from_slice(&a.get_output().stdout).unwrap();
    assert_eq!(json["intact"], false);
    assert_eq!(json["manifest"], true);
    let mismatches = json["manifest_mismatches"].as_array().unwrap();
    assert_eq!(mismatches.len(), 1, "{json}");
    assert!(mismatches[0].as_str().unwrap().contains("part-00001"));
    let files = json["files"].as_array().unwrap();
    let damaged: Vec<_> = files
        .iter()
        .filter(|f| !f["damage"].as_array().unwrap().is_empty())
        .collect();
    assert_eq!(damaged.len(), 1);
    assert_eq!(damaged[0]["damage"][0]["column"], body.0.as_str());
    // verify wrote nothing.
    assert_eq!(std::fs::read(&part).unwrap(), bytes);
}
