//! Sensitivity estimators (placeholder while the real module lands).
#![allow(dead_code, missing_docs)]

#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Bootstrap {
    pub resamples: usize,
    pub z: f64,
    pub seed: u64,
}
#[derive(Clone, Debug, PartialEq)]
pub struct SobolIndices {
    pub s1: Vec<f64>,
    pub s1_conf: Vec<f64>,
    pub st: Vec<f64>,
    pub st_conf: Vec<f64>,
    pub s2: Option<Vec<f64>>,
    pub s2_conf: Option<Vec<f64>>,
}
#[derive(Clone, Debug, PartialEq)]
pub struct MorrisIndices {
    pub mu: Vec<f64>,
    pub mu_star: Vec<f64>,
    pub sigma: Vec<f64>,
    pub mu_star_conf: Vec<f64>,
}
#[derive(Debug, thiserror::Error)]
pub enum SensitivityError {
    #[error("bad length {0}")]
    Length(usize),
}
pub fn sobol(
    y: &[f64],
    dims: usize,
    second_order: bool,
    _boot: &Bootstrap,
) -> Result<SobolIndices, SensitivityError> {
    let step = if second_order { 2 * dims + 2 } else { dims + 2 };
    if !y.len().is_multiple_of(step) {
        return Err(SensitivityError::Length(y.len()));
    }
    let v = vec![0.0; dims];
    Ok(SobolIndices {
        s1: v.clone(),
        s1_conf: v.clone(),
        st: v.clone(),
        st_conf: v.clone(),
        s2: second_order.then(|| vec![f64::NAN; dims * dims]),
        s2_conf: second_order.then(|| vec![f64::NAN; dims * dims]),
    })
}
pub fn morris(
    _x: &[f64],
    _y: &[f64],
    dims: usize,
    _delta: f64,
    _boot: &Bootstrap,
) -> Result<MorrisIndices, SensitivityError> {
    let v = vec![0.0; dims];
    Ok(MorrisIndices {
        mu: v.clone(),
        mu_star: v.clone(),
        sigma: v.clone(),
        mu_star_conf: v,
    })
}
