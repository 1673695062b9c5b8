//! The layers stay one-way. Every `crate::…` path in the code of `src/` (doc
//! comments aside) is checked against the table of what each layer may use:
//!
//! ```text
//!          write (the pipeline: engine → output → commit, and the estimate)
//!         ╱     ╲
//! grid ◄─ engine   output ──► output/parquet
//!   │      │   ╲   ╱
//!   │      │   table (Chunk, Layout, TableBatch: the contract between them)
//!   │      └──► models ──► physics
//!   └───────────────┴────► columns (the registry: a leaf)
//! ```
//!
//! `design` (design points, distributions; used by the grid and the
//! engine) and `sensitivity` (the estimators) are pure math, leaves like
//! `physics`; `view` uses both for the `sensitivity` command's reading.
//!
//! The engine and the writer never import each other: both import `table`.
//! `shard` (shard specs, a part's footer, a dataset directory as a whole)
//! sits beside the pipeline, for sharded runs: it reads parts with the
//! parquet crate and knows the grid, not the writer.
//!
//! No module names the crate root (`crate::Error`, `crate::run`, …): only
//! `lib.rs`, `main.rs`, `internals.rs` and the command (`cli/`) sit above
//! the layers; `batches` (Arrow record batches from the engine's chunks) is
//! beside `write`, with the engine below it.

use std::collections::BTreeSet;
use std::path::{Path, PathBuf};

/// What each layer may import from the crate, besides itself.
fn allowed(layer: &str) -> &'static [&'static str] {
    match layer {
        "columns" | "physics" | "design" | "sensitivity" | "verify" => &[],
        "shard" => &["error", "grid", "table", "verify"],
        "table" => &["columns"],
        "models" => &["columns", "physics"],
        "output/parquet" => &["columns", "table"],
        "output" => &["columns", "output/parquet", "table"],
        "grid" => &["columns", "design", "models", "table"],
        "engine" => &["columns", "design", "models", "physics", "grid", "table"],
        "error" => &["columns", "grid", "output", "output/parquet"],
        "view" => &[
            "columns",
            "design",
            "grid",
            "sensitivity",
            "table",
            "verify",
        ],
        "batches" => &["columns", "engine", "grid", "table"],
        "write" => &[
            "columns",
            "engine",
            "error",
            "grid",
            "output",
            "output/parquet",
            "shard",
            "table",
        ],
        other => panic!("{other} is not a layer: add it to this table"),
    }
}

/// The layer of a file under `src/`: its first path component, except that
/// `output/parquet` is a layer of its own below `output`.
fn layer_of(rel: &Path) -> String {
    let parts: Vec<String> = rel
        .iter()
        .map(|p| p.to_string_lossy().trim_end_matches(".rs").to_owned())
        .collect();
    if parts.len() > 2 && parts[0] == "output" && parts[1] == "parquet" {
        "output/parquet".into()
    } else {
        parts[0].clone()
    }
}

/// The layer a `crate::a::b` path reaches.
fn target_of(path: &[&str]) -> String {
    match path {
        ["output", "parquet", ..] => "output/parquet".into(),
        [first, ..] => (*first).to_owned(),
        [] => String::new(),
    }
}

fn rust_files(dir: &Path, out: &mut Vec<PathBuf>) {
    for entry in std::fs::read_dir(dir).unwrap() {
        let path = entry.unwrap().path();
        if path.is_dir() {
            rust_files(&path, out);
        } else if path.extension().is_some_and(|e| e == "rs") {
            out.push(path);
        }
    }
}

/// Every `crate::` path in the code of `text` (comments skipped), as its
/// segments, with braces of `use crate::{a, b}` expanded to each name.
fn crate_paths(text: &str) -> Vec<Vec<String>> {
    let mut out = Vec::new();
    for line in text.lines() {
        let code = line.split("//").next().unwrap_or("");
        let mut rest = code;
        while let Some(i) = rest.find("crate::") {
            let after = &rest[i + "crate::".len()..];
            if let Some(group) = after.strip_prefix('{') {
                for name in group.split('}').next().unwrap_or("").split(',') {
                    let name = name.trim();
                    if !name.is_empty() {
                        out.push(name.split("::").map(|s| s.trim().to_owned()).collect());
                    }
                }
            } else {
                let end = after
                    .find(|c: char| !(c.is_alphanumeric() || c == '_' || c == ':'))
                    .unwrap_or(after.len());
                out.push(
                    after[..end]
                        .split("::")
                        .filter(|s| !s.is_empty())
                        .map(str::to_owned)
                        .collect(),
                );
            }
            rest = after;
        }
    }
    out
}

#[test]
fn every_import_goes_down_a_layer() {
    let src = Path::new(env!("CARGO_MANIFEST_DIR")).join("src");
    let mut files = Vec::new();
    rust_files(&src, &mut files);
    let modules: BTreeSet<&str> = [
        "columns",
        "design",
        "engine",
        "error",
        "grid",
        "models",
        "output",
        "physics",
        "sensitivity",
        "shard",
        "table",
        "verify",
        "view",
        "write",
    ]
    .into();
    let mut problems = Vec::new();
    let mut checked = 0;
    for file in &files {
        let rel = file.strip_prefix(&src).unwrap();
        // The facade and the command sit above the layers.
        if rel == Path::new("lib.rs")
            || rel == Path::new("main.rs")
            || rel == Path::new("internals.rs")
            || rel.starts_with("cli")
        {
            continue;
        }
        let layer = layer_of(rel);
        let text = std::fs::read_to_string(file).unwrap();
        for path in crate_paths(&text) {
            let segments: Vec<&str> = path.iter().map(String::as_str).collect();
            checked += 1;
            let Some(first) = segments.first() else {
                continue;
            };
            if !modules.contains(first) {
                problems.push(format!(
                    "{}: crate::{} reaches into the crate root",
                    rel.display(),
                    segments.join("::")
                ));
                continue;
            }
            let target = target_of(&segments);
            let same = target == layer || (layer == "output/parquet" && target == "output/parquet");
            if !same && !allowed(&layer).contains(&target.as_str()) {
                problems.push(format!(
                    "{}: crate::{} goes from {layer} up or across to {target}",
                    rel.display(),
                    segments.join("::")
                ));
            }
        }
        // `super::super` out of output/parquet would reach the output layer.
        if layer == "output/parquet" && text.contains("super::super") {
            problems.push(format!(
                "{}: super::super leaves output/parquet",
                rel.display()
            ));
        }
    }
    assert!(
        checked > 30,
        "only {checked} paths found: is the scan broken?"
    );
    assert!(problems.is_empty(), "{}", problems.join("\n"));
}

#[test]
fn the_scan_sees_what_it_must_refuse() {
    // The checker itself: each of these would be refused.
    let paths = crate_paths(
        "use crate::{Error, grid::Grid};\nlet x = crate::engine::kernel::Kernel::new(g); // crate::run\n",
    );
    let flat: Vec<String> = paths.iter().map(|p| p.join("::")).collect();
    assert_eq!(flat, ["Error", "grid::Grid", "engine::kernel::Kernel::new"]);
    assert!(!allowed("output").contains(&"grid"));
    // The engine and the writer meet only in `table`, which imports neither.
    for layer in ["engine", "grid", "physics", "models", "table"] {
        for writer in ["output", "output/parquet", "write"] {
            assert!(!allowed(layer).contains(&writer), "{layer} → {writer}");
        }
    }
    for layer in ["output", "output/parquet", "table"] {
        for engine in ["engine", "grid", "physics", "models", "write"] {
            assert!(!allowed(layer).contains(&engine), "{layer} → {engine}");
        }
    }
    assert!(!allowed("output/parquet").contains(&"output"));
    assert!(!allowed("physics").contains(&"columns"));
    assert_eq!(
        layer_of(Path::new("output/parquet/pages.rs")),
        "output/parquet"
    );
    assert_eq!(layer_of(Path::new("output/sink.rs")), "output");
    assert_eq!(target_of(&["output", "parquet", "file"]), "output/parquet");
}
