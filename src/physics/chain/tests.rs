//! Tests of the chain.

use super::*;

#[test]
fn explore() {
    let mut ws = ChainWorkspace::new();
    let ch = Chain::new(
        &[1.0, 0.05],
        &[1.0, 0.045],
        &[0.002, 0.001],
        Excitation::Force { mass: 1 },
        1.0,
    );
    let md = modes(&ch, 1e-9, &mut ws);
    println!("{:?}", md.wn());
    println!("{:?}", md.modes());
    let pk = peaks(&ch, &mut ws);
    println!("{:?}", pk.peaks());
    // scan
    let nw = 200001;
    let ws_: Vec<f64> = (0..nw).map(|i| 2.0 * i as f64 / (nw - 1) as f64).collect();
    let mut amp = vec![0.0; 2 * nw];
    let mut ph = vec![0.0; 2 * nw];
    ch.response_rows(
        &ws_,
        &mut ResponseRows {
            stride: nw,
            amplitude: &mut amp,
            phase: &mut ph,
            transmissibility: None,
        },
    );
    for j in 0..2 {
        let a = &amp[j * nw..(j + 1) * nw];
        let (i, m) = a
            .iter()
            .enumerate()
            .fold((0, 0.0), |b, (i, &x)| if x > b.1 { (i, x) } else { b });
        let lm = (1..nw - 1)
            .filter(|&i| a[i] > a[i - 1] && a[i] >= a[i + 1])
            .count();
        println!("mass {j}: scan max {m} at {} count {lm}", ws_[i]);
    }
}
