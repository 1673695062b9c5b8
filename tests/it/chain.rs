//! Chains of masses through the whole program: the grid's keys, the one-mass
//! chain against the single-oscillator model, the columns in the file, and
//! the messages for what a chain grid gets wrong.

use arrow_array::RecordBatch;
use arrow_array::cast::AsArray;
use arrow_array::types::{Float64Type, Int8Type};
use assert_cmd::Command;
use bytes::Bytes;
use msd_sweep::grid::{Grid, Limits, parse};
use msd_sweep::internals::columns::Metric;
use msd_sweep::internals::engine::kernel::Kernel;
use msd_sweep::{WriteOptions, write};
use parquet::arrow::arrow_reader::ParquetRecordBatchReaderBuilder;

fn grid(text: &str) -> Grid {
    parse(text, "g", Limits::default()).unwrap_or_else(|e| panic!("{e}"))
}

/// `a` and `b` to 1e-12, relative.
fn close(a: f64, b: f64, what: &str) {
    crate::common::close(a, b, 1e-12, what);
}

/// One mass on a spring and damper, swept over every damping class
/// (undamped, light, near critical both sides, critical, heavy), as a chain
/// and as the mechanical model.
#[test]
fn a_one_mass_chain_is_the_mechanical_model() {
    let axes = "c1 = [0.0, 0.05, 0.5, 1.9999999999, 2.0, 2.0000000001, 7.0]\n\
                m1 = [0.5, 1.0]\nk1 = [1.0, 4.0]\nf0 = [0.3, -2.0]\n\
                wf = { start = 0.0, stop = 4.0, num = 81 }\n";
    let chain = grid(&format!(
        "model = \"chain\"\ndofs = 1\n[parameters]\n{axes}"
    ));
    let mech = grid(&format!(
        "[parameters]\n{}",
        axes.replace("c1", "c")
            .replace("m1", "m")
            .replace("k1", "k")
    ));
    assert_eq!(chain.rows, mech.rows);
    let (a, b) = (
        Kernel::new(&chain).rows(0, chain.rows),
        Kernel::new(&mech).rows(0, mech.rows),
    );
    let pairs = [
        ("wn_1", Metric::Wn),
        ("zeta_1", Metric::Zeta),
        ("wd_1", Metric::Wd),
        ("peak_amplitude_1", Metric::PeakAmplitude),
        ("resonance_frequency_1", Metric::ResonanceFrequency),
        ("amplitude_1", Metric::Amplitude),
    ];
    // Both grids list m, k, c, f0 in the same order, so rows correspond.
    for (name, metric) in pairs {
        let (x, y) = (a.column(&chain, name), b.metric(metric));
        assert_eq!(x.len(), y.len(), "{name}");
        for (i, (&x, &y)) in x.iter().zip(y).enumerate() {
            close(x, y, &format!("{name} row {i}"));
        }
    }
    // The class, by its code, identical (the same tolerance on ζ).
    let class = a.column(&chain, "damping_class_1");
    for (i, (&x, &y)) in class.iter().zip(&b.class).enumerate() {
        assert_eq!(x, f64::from(y), "damping class row {i}");
    }
    let classes: std::collections::BTreeSet<i8> = b.class.iter().copied().collect();
    assert_eq!(classes.len(), 4, "every class is covered");
    // The phase: the mechanical lag in [0, π] is the chain's in (−π, π];
    // at wf = 0 it is +0, as atan2 gives it, not −0.
    let (p, q) = (a.column(&chain, "phase_1"), b.metric(Metric::Phase));
    assert_eq!(
        p[0].to_bits(),
        0.0f64.to_bits(),
        "phase at wf = 0: {}",
        p[0]
    );
    for (i, (&x, &y)) in p.iter().zip(q).enumerate() {
        let y = if y > std::f64::consts::PI {
            y - std::f64::consts::TAU
        } else {
            y
        };
        assert!(
            (x - y).abs() <= 1e-12 * y.abs().max(1.0),
            "phase row {i}: {x} vs {y}"
        );
    }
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

#[test]
fn a_base_excited_chain_writes_every_column_with_its_unit() {
    let dir = tempfile::tempdir().unwrap();
    let g = grid(
        "model = \"chain\"\ndofs = 3\nexcitation = \"base\"\n[parameters]\n\
         m1 = 1.0\nm2 = 1.0\nm3 = [1.0, 2.0]\nk1 = 100.0\nk2 = 100.0\nk3 = 100.0\n\
         c1 = 0.5\nc2 = 0.5\nc3 = 0.5\nu0 = 0.01\nf_hz = { start = 0.0, stop = 5.0, num = 501 }\n\
         [output]\nrow_group_rows = 300\n",
    );
    let options = WriteOptions {
        output: Some(dir.path().join("c.parquet")),
        ..WriteOptions::default()
    };
    let summary = write(&g, &options, |_, _| {}).unwrap();
    assert_eq!(summary.rows, 1002);
    let batches = read(&summary.path);
    let schema = batches[0].schema();
    let names: Vec<&str> = schema.fields().iter().map(|f| f.name().as_str()).collect();
    assert_eq!(
        &names[..13],
        [
            "point", "m1", "m2", "m3", "k1", "k2", "k3", "c1", "c2", "c3", "u0", "wf", "f_hz"
        ]
    );
    for (name, unit) in [
        ("wn_3", "rad/s"),
        ("zeta_1", ""),
        ("peak_amplitude_2", "m"),
        ("amplitude_3", "m"),
        ("phase_1", "rad"),
        ("transmissibility_3", ""),
        ("resonance_count_1", ""),
    ] {
        assert_eq!(
            schema.field_with_name(name).unwrap().metadata()["unit"],
            unit,
            "{name}"
        );
    }
    // Against the kernel's rows, value for value; the class as its name.
    let rows = Kernel::new(&g).rows(0, g.rows);
    let col = |name: &str| -> Vec<f64> {
        batches
            .iter()
            .flat_map(|b| {
                b.column_by_name(name)
                    .unwrap()
                    .as_primitive::<Float64Type>()
                    .values()
                    .to_vec()
            })
            .collect()
    };
    for name in [
        "wn_2",
        "peak_amplitude_3",
        "amplitude_2",
        "transmissibility_1",
    ] {
        let want = rows.column(&g, name);
        let got = col(name);
        assert_eq!(got.len(), want.len());
        assert!(
            got.iter()
                .zip(want)
                .all(|(a, b)| a.to_bits() == b.to_bits()),
            "{name}"
        );
    }
    let t = col("transmissibility_1");
    let a = col("amplitude_1");
    assert!(
        t.iter()
            .zip(&a)
            .all(|(t, a)| (t - a / 0.01).abs() <= 1e-12 * t.abs())
    );
    // At wf = 0 the masses follow the ground: transmissibility 1.
    assert!((t[0] - 1.0).abs() < 1e-12, "{}", t[0]);
    let class = batches[0].column_by_name("damping_class_2").unwrap();
    let dict = class.as_dictionary::<Int8Type>();
    let names = dict.values().as_string::<i32>();
    let first = names.value(dict.keys().value(0) as usize);
    assert_eq!(first, "underdamped");
}

fn refused(text: &str) -> String {
    parse(text, "g", Limits::default()).unwrap_err().to_string()
}

#[test]
fn chain_grids_are_checked_in_their_own_words() {
    let two = "model = \"chain\"\ndofs = 2\n[parameters]\nm1 = 1\nm2 = 1\nk1 = 1\nk2 = 1\n";
    assert!(parse(two, "g", Limits::default()).is_ok());
    // A third mass's key with dofs = 2.
    let e = refused(&format!("{two}m3 = 1\n"));
    assert!(e.contains("parameters.m3") && e.contains("dofs = 3"), "{e}");
    // dofs = 3 with two masses given: m3 and k3 are missing.
    let e = refused(&two.replace("dofs = 2", "dofs = 3"));
    assert!(e.contains("m3") && e.contains("k3"), "{e}");
    // forced_mass out of 1..=n, and with a moving ground.
    let e = refused(&two.replace("dofs = 2", "dofs = 2\nforced_mass = 3"));
    assert!(
        e.contains("forced_mass is 3") && e.contains("line 3"),
        "{e}"
    );
    let e = refused(&two.replace(
        "dofs = 2",
        "dofs = 2\nexcitation = \"base\"\nforced_mass = 1",
    ));
    assert!(e.contains("forced_mass") && e.contains("ground"), "{e}");
    let e = refused(&two.replace("dofs = 2", "dofs = 2\nexcitation = \"bass\""));
    assert!(e.contains("did you mean \"base\""), "{e}");
    // f0 belongs to a force, u0 to a moving ground.
    let e = refused(
        &two.replace("dofs = 2", "dofs = 2\nexcitation = \"base\"")
            .replace("m1 = 1", "m1 = 1\nf0 = 2"),
    );
    assert!(e.contains("parameters.f0"), "{e}");
    // No dofs, too many, and dofs for another model.
    let e = refused(&two.replace("dofs = 2\n", ""));
    assert!(e.contains("`dofs`"), "{e}");
    let e = refused(&two.replace("dofs = 2", "dofs = 17"));
    assert!(e.contains("1 to 16"), "{e}");
    let e = refused("dofs = 2\n[parameters]\nm = 1\nk = 1\nc = 0\n");
    assert!(e.contains("chain grids") && e.contains("line 1"), "{e}");
    // No time domain for chains.
    let e = refused(&format!(
        "{two}[metrics]\ngroups = [\"system\", \"transient\"]\n"
    ));
    assert!(
        e.contains("\"transient\" group is not available for the chain model"),
        "{e}"
    );
    let e = refused(&format!("{two}[trajectory]\nt = [0.0, 1.0]\n"));
    assert!(e.contains("[trajectory] table is not available"), "{e}");
}

#[test]
fn the_command_refuses_a_bad_chain_with_65_and_writes_nothing() {
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path().join("c.toml");
    std::fs::write(
        &p,
        "model = \"chain\"\ndofs = 2\n[parameters]\nm1 = 1\nm2 = 1\nk1 = 1\nk2 = -1\nm3 = 2\n",
    )
    .unwrap();
    Command::cargo_bin("msd-sweep")
        .unwrap()
        .arg(&p)
        .assert()
        .code(65)
        .stderr(predicates::str::contains("parameters.k2"))
        .stderr(predicates::str::contains("parameters.m3"));
    assert!(!dir.path().join("c.parquet").exists());
}
