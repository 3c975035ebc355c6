//! The shooting state: one flat array, its offsets for n tubes.

use crate::robot::MAX_TUBES;

/// Largest state: 2n + 4n² + 13 for n = MAX_TUBES.
pub const STATE_MAX: usize = 2 * MAX_TUBES + 4 * MAX_TUBES * MAX_TUBES + 13;

/// Offsets into the shooting state for n tubes: ψ (n, from 0), q = ψ' − u*_z (n), V = ∂ψ/∂ψ(ℓ)
/// (n×n, row-major), V' = ∂q/∂ψ(ℓ) (n×n), stored energy (1), R (9, column-major), p (3),
/// W = ∂ψ/∂β (n×n), W' = ∂q/∂β (n×n) at fixed tip angles. The Newton passes carry only V, V';
/// W, W' only when ∂α/∂β is wanted.
#[derive(Clone, Copy)]
pub struct StateLayout {
    /// q = ψ' − u*_z, the torsional strain.
    pub dpsi: usize,
    /// V.
    pub v: usize,
    /// V'.
    pub dv: usize,
    /// Energy.
    pub energy: usize,
    /// W = ∂ψ/∂β.
    pub w: usize,
    /// W' = ∂q/∂β.
    pub dw: usize,
    /// R.
    pub r: usize,
    /// p.
    pub p: usize,
}

impl StateLayout {
    /// Offsets for `n` tubes.
    pub const fn new(n: usize) -> StateLayout {
        let nv = n * n;
        StateLayout {
            dpsi: n,
            v: 2 * n,
            dv: 2 * n + nv,
            energy: 2 * n + 2 * nv,
            r: 2 * n + 2 * nv + 1,
            p: 2 * n + 2 * nv + 10,
            w: 2 * n + 2 * nv + 13,
            dw: 2 * n + 3 * nv + 13,
        }
    }

    /// Entries integrated: through the energy; through p with the frame; through W' with ∂α/∂β.
    pub const fn dim(&self, with_frame: bool, with_beta: bool) -> usize {
        match (with_frame, with_beta) {
            (false, _) => self.energy + 1,
            (true, false) => self.p + 3,
            (true, true) => self.dw + (self.dw - self.w),
        }
    }
}
