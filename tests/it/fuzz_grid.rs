//! Fuzzing the grid parser: arbitrary text and mutations of every shipped grid
//! file must give a grid or an error, never a panic, and every error must
//! point inside the text.

use msd_sweep::grid::{Limits, parse};
use proptest::prelude::*;
use proptest::test_runner::{Config, RngSeed};

fn shipped() -> Vec<String> {
    let mut texts: Vec<String> = std::fs::read_dir("sweeps")
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|x| x == "toml"))
        .map(|p| std::fs::read_to_string(p).unwrap())
        .collect();
    texts.sort();
    texts
}

/// Pieces of grid syntax and hostile values that mutations splice in.
const TOKENS: &[&str] = &[
    "=",
    "[",
    "]",
    "{",
    "}",
    ",",
    "\"",
    "\n",
    "#",
    ".",
    "-",
    "nan",
    "inf",
    "-inf",
    "-1",
    "0",
    "1e309",
    "1e-320",
    "9999999999",
    "num",
    "step",
    "start",
    "stop",
    "scale = \"log\"",
    "model",
    "electrical",
    "[metrics]",
    "groups = []",
    "[trajectory]",
    "t = 0",
    "[output]",
    "row_group_rows = 0",
    "wf",
    "m",
    "R",
    "é",
    "\u{0}",
    "chain",
    "dofs = 3",
    "dofs = 0",
    "dofs",
    "forced_mass = 9",
    "excitation = \"base\"",
    "m3",
    "k17",
    "u0",
    "absorber",
    "quarter_car",
    "mu = 0",
    "tuning",
    "zeta_a",
    "mu_s",
    "f_hz",
    "120 kg",
    "\"5 Hz\"",
    "kg",
    "np.float64(1.0)",
    "np.",
    "(",
    ")",
    "1_000",
    "1.5e3",
    "1e7",
];

/// Checks one parse: no panic, errors located within the text.
fn check(text: &str) -> Result<(), TestCaseError> {
    let limits = Limits {
        max_rows: 1_000_000,
    };
    match parse(text, "fuzz", limits) {
        Ok(g) => {
            prop_assert!(g.rows >= 1 && g.rows <= 1_000_000);
            let points = g.design.as_ref().map_or(1, |d| d.points);
            prop_assert_eq!(
                g.rows,
                g.axes.iter().map(|a| a.len() as u64).product::<u64>() * points
            );
        }
        Err(errors) => {
            let lines = text.split('\n').count();
            for e in &errors {
                prop_assert!(
                    e.line >= 1 && e.line <= lines,
                    "line {} of {}: {}",
                    e.line,
                    lines,
                    e
                );
                prop_assert!(e.column >= 1);
                prop_assert!(!e.message.is_empty());
            }
            // In file order.
            let at: Vec<_> = errors.errors().iter().map(|e| (e.line, e.column)).collect();
            prop_assert!(at.is_sorted(), "{}", errors);
        }
    }
    Ok(())
}

#[derive(Debug, Clone)]
enum Edit {
    Delete(usize, usize),
    Insert(usize, usize),
    Replace(usize, usize, usize),
}

fn edits() -> impl Strategy<Value = Vec<Edit>> {
    let edit = prop_oneof![
        (any::<usize>(), 0usize..20).prop_map(|(at, n)| Edit::Delete(at, n)),
        (any::<usize>(), 0..TOKENS.len()).prop_map(|(at, t)| Edit::Insert(at, t)),
        (any::<usize>(), 0usize..8, 0..TOKENS.len()).prop_map(|(at, n, t)| Edit::Replace(at, n, t)),
    ];
    prop::collection::vec(edit, 1..6)
}

fn apply(text: &str, edits: &[Edit]) -> String {
    let mut chars: Vec<char> = text.chars().collect();
    for e in edits {
        let len = chars.len().max(1);
        match *e {
            Edit::Delete(at, n) => {
                let at = at % len;
                let end = (at + n).min(chars.len());
                chars.drain(at.min(chars.len())..end);
            }
            Edit::Insert(at, t) => {
                let at = at % (chars.len() + 1);
                chars.splice(at..at, TOKENS[t].chars());
            }
            Edit::Replace(at, n, t) => {
                let at = (at % len).min(chars.len());
                let end = (at + n).min(chars.len());
                chars.splice(at..end, TOKENS[t].chars());
            }
        }
    }
    chars.into_iter().collect()
}

proptest! {
    #![proptest_config(Config { cases: 3000, rng_seed: RngSeed::Fixed(0xf022), failure_persistence: None, ..Config::default() })]

    #[test]
    fn arbitrary_text_never_panics(text in "\\PC{0,200}") {
        check(&text)?;
    }

    #[test]
    fn mutated_grids_never_panic(which in any::<usize>(), edits in edits()) {
        let texts = shipped();
        let text = apply(&texts[which % texts.len()], &edits);
        check(&text)?;
    }

    #[test]
    fn grid_shaped_noise_never_panics(pieces in prop::collection::vec(0..TOKENS.len(), 0..60)) {
        let text: String = pieces.iter().map(|&i| TOKENS[i]).collect::<Vec<_>>().join(" ");
        check(&format!("[parameters]\nm = 1\nk = 1\nc = {text}\n"))?;
        check(&text)?;
    }
}
