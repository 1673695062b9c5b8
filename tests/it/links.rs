//! The documentation points only at what exists: every relative markdown
//! link (and its `#anchor`, when it names a heading of a markdown file), and
//! every `src/…` or `docs/…` path named in README.md, ARCHITECTURE.md,
//! CONTRIBUTING.md and docs/*.md.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

/// The documentation files, relative to the repository's root.
fn documents() -> Vec<PathBuf> {
    let mut files: Vec<PathBuf> = ["README.md", "ARCHITECTURE.md", "CONTRIBUTING.md"]
        .iter()
        .map(PathBuf::from)
        .collect();
    let mut docs: Vec<PathBuf> = std::fs::read_dir("docs")
        .expect("docs/ exists")
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "md"))
        .collect();
    docs.sort();
    files.extend(docs);
    files
}

/// The lines of `text` outside fenced code blocks, with their numbers.
fn prose(text: &str) -> Vec<(usize, &str)> {
    let mut fenced = false;
    let mut lines = Vec::new();
    for (i, line) in text.lines().enumerate() {
        if line.trim_start().starts_with("```") {
            fenced = !fenced;
        } else if !fenced {
            lines.push((i + 1, line));
        }
    }
    lines
}

/// GitHub's anchor of a heading: lower case, punctuation dropped, spaces as
/// hyphens; a repeated heading gets `-1`, `-2`, ….
fn anchors(text: &str) -> Vec<String> {
    let mut seen: BTreeMap<String, usize> = BTreeMap::new();
    let mut out = Vec::new();
    for (_, line) in prose(text) {
        let Some(title) = line.strip_prefix('#') else {
            continue;
        };
        let title = title.trim_start_matches('#');
        if !title.starts_with(' ') {
            continue;
        }
        let slug: String = title
            .trim()
            .to_lowercase()
            .chars()
            .filter(|c| c.is_alphanumeric() || matches!(c, ' ' | '-' | '_'))
            .map(|c| if c == ' ' { '-' } else { c })
            .collect();
        let n = seen.entry(slug.clone()).or_insert(0);
        out.push(if *n == 0 {
            slug.clone()
        } else {
            format!("{slug}-{n}")
        });
        *n += 1;
    }
    out
}

/// The targets of the inline links and images of `line`: `[text](target)`.
fn link_targets(line: &str) -> Vec<String> {
    let mut targets = Vec::new();
    let mut rest = line;
    while let Some(at) = rest.find("](") {
        let after = &rest[at + 2..];
        let Some(end) = after.find(')') else { break };
        let target = after[..end].split_whitespace().next().unwrap_or("");
        targets.push(target.trim_matches(['<', '>']).to_string());
        rest = &after[end..];
    }
    targets
}

/// The `src/…` and `docs/…` paths named in `line`, wherever they stand.
fn named_paths(line: &str) -> Vec<String> {
    let path_char = |c: char| c.is_ascii_alphanumeric() || matches!(c, '_' | '.' | '/' | '-');
    let mut paths = Vec::new();
    for (i, _) in line.char_indices() {
        let tail = &line[i..];
        if !(tail.starts_with("src/") || tail.starts_with("docs/")) {
            continue;
        }
        if line[..i].chars().next_back().is_some_and(path_char) {
            continue; // part of a longer path or word: `benches/src/`, `x.docs/`
        }
        let end = tail.find(|c: char| !path_char(c)).unwrap_or(tail.len());
        let path = tail[..end].trim_end_matches(['.', ',']);
        paths.push(path.to_string());
    }
    paths
}

/// Every broken link or path of the document `doc` (its path relative to
/// `root`, its text), as `doc:line: what`.
fn broken(root: &Path, doc: &Path, text: &str) -> Vec<String> {
    let dir = doc.parent().unwrap_or(Path::new(""));
    let mut problems = Vec::new();
    for (n, line) in prose(text) {
        for target in link_targets(line) {
            if target.contains("://") || target.starts_with("mailto:") || target.is_empty() {
                continue;
            }
            let (file, anchor) = match target.split_once('#') {
                Some((f, a)) => (f, Some(a)),
                None => (target.as_str(), None),
            };
            if file.is_empty() {
                // An anchor of this document itself.
                if let Some(anchor) = anchor
                    && !anchors(text).iter().any(|a| a == anchor)
                {
                    problems.push(format!(
                        "{}:{n}: link to {target}: no heading #{anchor} here",
                        doc.display()
                    ));
                }
                continue;
            }
            let path = dir.join(file);
            if !root.join(&path).exists() {
                problems.push(format!(
                    "{}:{n}: link to {target}: {} does not exist",
                    doc.display(),
                    path.display()
                ));
                continue;
            }
            if let Some(anchor) = anchor.filter(|_| path.extension().is_some_and(|e| e == "md")) {
                let target_text = std::fs::read_to_string(root.join(&path)).unwrap();
                if !anchors(&target_text).iter().any(|a| a == anchor) {
                    problems.push(format!(
                        "{}:{n}: link to {target}: {} has no heading #{anchor}",
                        doc.display(),
                        path.display()
                    ));
                }
            }
        }
    }
    for (i, line) in text.lines().enumerate() {
        for path in named_paths(line) {
            if !root.join(&path).exists() {
                problems.push(format!(
                    "{}:{}: {path} does not exist",
                    doc.display(),
                    i + 1
                ));
            }
        }
    }
    problems
}

#[test]
fn every_link_and_named_path_of_the_docs_exists() {
    let root = Path::new(".");
    let mut problems = Vec::new();
    let docs = documents();
    assert!(docs.len() >= 10, "the docs: {docs:?}");
    for doc in &docs {
        let text =
            std::fs::read_to_string(doc).unwrap_or_else(|e| panic!("{}: {e}", doc.display()));
        problems.extend(broken(root, doc, &text));
    }
    assert!(problems.is_empty(), "broken:\n{}", problems.join("\n"));
}

#[test]
fn the_check_finds_broken_links_anchors_and_paths() {
    let root = Path::new(".");
    let doc = Path::new("docs/example.md");
    let text = "\
# A title

[fine](grid.md) [fine too](../README.md#quick-start) [here](#a-title) ![img](figures/resonance-curves.png)
[gone](grid-keys.md) [not here](#b-title) and [bad anchor](grid.md#no-such-heading), [web](https://example.com/x)
`src/lib.rs` is there, `src/sink.rs` is not; neither is docs/nothing.md.

```sh
[in code](not-checked.md) but src/direct.rs is a path even here
```
";
    let problems = broken(root, doc, text);
    let expect = [
        "docs/example.md:4: link to grid-keys.md",
        "docs/example.md:4: link to #b-title: no heading",
        "docs/example.md:4: link to grid.md#no-such-heading",
        "docs/example.md:5: src/sink.rs does not exist",
        "docs/example.md:5: docs/nothing.md does not exist",
        "docs/example.md:8: src/direct.rs does not exist",
    ];
    assert_eq!(problems.len(), expect.len(), "{problems:#?}");
    for (p, e) in problems.iter().zip(expect) {
        assert!(p.starts_with(e), "{p} should start with {e}");
    }
}

#[test]
fn anchors_follow_githubs_rules() {
    let text = "# Commands\n## `plot`: draw columns into SVG or PNG\n## Sizing a big sweep: 10^11 rows\n\
                ### `model = \"absorber\"`: the dynamic vibration absorber\n## Commands\n";
    assert_eq!(
        anchors(text),
        [
            "commands",
            "plot-draw-columns-into-svg-or-png",
            "sizing-a-big-sweep-1011-rows",
            "model--absorber-the-dynamic-vibration-absorber",
            "commands-1",
        ]
    );
}
