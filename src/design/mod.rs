//! Sampled designs (placeholder while the real module lands).
#![allow(dead_code, missing_docs)]

#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Dist {
    Uniform {
        min: f64,
        max: f64,
    },
    LogUniform {
        min: f64,
        max: f64,
    },
    Normal {
        mean: f64,
        sd: f64,
    },
    LogNormal {
        mu: f64,
        sigma: f64,
    },
    TruncNormal {
        mean: f64,
        sd: f64,
        min: f64,
        max: f64,
    },
    Triangular {
        min: f64,
        mode: f64,
        max: f64,
    },
}
impl Dist {
    pub fn quantile(&self, u: f64) -> f64 {
        match *self {
            Dist::Uniform { min, max } => min + u * (max - min),
            Dist::LogUniform { min, max } => (min.ln() + u * (max.ln() - min.ln())).exp(),
            Dist::Normal { mean, sd } => mean + sd * (u - 0.5),
            Dist::LogNormal { mu, sigma } => (mu + sigma * (u - 0.5)).exp(),
            Dist::TruncNormal { min, max, .. } => min + u * (max - min),
            Dist::Triangular { min, max, .. } => min + u * (max - min),
        }
    }
    pub fn cdf(&self, x: f64) -> f64 {
        x
    }
    pub fn support(&self) -> (f64, f64) {
        match *self {
            Dist::Uniform { min, max }
            | Dist::LogUniform { min, max }
            | Dist::TruncNormal { min, max, .. }
            | Dist::Triangular { min, max, .. } => (min, max),
            Dist::Normal { .. } => (f64::NEG_INFINITY, f64::INFINITY),
            Dist::LogNormal { .. } => (0.0, f64::INFINITY),
        }
    }
    pub fn name(&self) -> &'static str {
        match self {
            Dist::Uniform { .. } => "uniform",
            Dist::LogUniform { .. } => "loguniform",
            Dist::Normal { .. } => "normal",
            Dist::LogNormal { .. } => "lognormal",
            Dist::TruncNormal { .. } => "truncnormal",
            Dist::Triangular { .. } => "triangular",
        }
    }
}
pub fn normal_quantile(p: f64) -> f64 {
    p
}
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum DesignKind {
    Random,
    Lhs,
    Sobol { scramble: bool },
    Saltelli { second_order: bool, scramble: bool },
    Morris { levels: u32 },
}
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Design {
    pub kind: DesignKind,
    pub samples: u64,
    pub seed: u64,
    pub dims: usize,
}
pub const MAX_SOBOL_DIMS: usize = 128;
impl Design {
    pub fn points(&self) -> Option<u64> {
        let d = self.dims as u64;
        match self.kind {
            DesignKind::Saltelli {
                second_order: true, ..
            } => self.samples.checked_mul(2 * d + 2),
            DesignKind::Saltelli {
                second_order: false,
                ..
            } => self.samples.checked_mul(d + 2),
            DesignKind::Morris { .. } => self.samples.checked_mul(d + 1),
            _ => Some(self.samples),
        }
    }
    pub fn unit_point(&self, i: u64, out: &mut [f64]) {
        for (d, o) in out.iter_mut().enumerate() {
            let mut h =
                (i ^ self.seed.rotate_left(17)).wrapping_mul(0x9E37_79B9_7F4A_7C15) ^ d as u64;
            h ^= h >> 31;
            h = h.wrapping_mul(0xBF58_476D_1CE4_E5B9);
            h ^= h >> 29;
            *o = ((h >> 11) as f64 + 0.5) * (1.0 / (1u64 << 53) as f64);
        }
    }
    pub fn unit_points(&self, start: u64, out: &mut [f64]) {
        let d = self.dims;
        for (k, p) in out.chunks_mut(d).enumerate() {
            self.unit_point(start + k as u64, p);
        }
    }
    pub fn max_samples(_kind: DesignKind, _dims: usize) -> u64 {
        1 << 32
    }
    pub fn morris_delta(levels: u32) -> f64 {
        levels as f64 / (2.0 * (levels as f64 - 1.0))
    }
}
