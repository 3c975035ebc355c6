//! How a study draws its rows: unit coordinates per axis for each row index.

use cannula_core::math::random::unit;

/// Random or grid sampling of the unit cube of a study's axes.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Sampling {
    /// `count` independent uniform rows.
    Random {
        /// Rows.
        count: u64,
    },
    /// A full grid with `per_axis` points on every axis (cell centres), the last axis fastest.
    Grid {
        /// Points per axis.
        per_axis: usize,
    },
}

impl Sampling {
    /// Rows for `axes` axes.
    pub fn count(&self, axes: usize) -> u64 {
        match *self {
            Sampling::Random { count } => count,
            Sampling::Grid { per_axis } => (per_axis as u64).saturating_pow(axes as u32),
        }
    }

    /// Unit coordinates of row `index` on `axes` axes, each in [0, 1).
    pub fn unit(&self, seed: u64, index: u64, axes: usize) -> Vec<f64> {
        match *self {
            Sampling::Random { .. } => (0..axes).map(|a| unit(seed, index * axes as u64 + a as u64)).collect(),
            Sampling::Grid { per_axis } => {
                let p = per_axis as u64;
                let mut rest = index;
                let mut u = vec![0.0; axes];
                for a in (0..axes).rev() {
                    u[a] = ((rest % p) as f64 + 0.5) / p as f64;
                    rest /= p;
                }
                u
            }
        }
    }
}
