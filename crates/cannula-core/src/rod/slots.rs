//! The rod state: one flat array and its offsets for n tubes.
//!
//! ψ (n), q = ψ' − u*_z (n), the stored energy (1); then the tangent columns, each the
//! derivative of the state's differentiable part along one direction: (∂ψ, ∂q) without loads,
//! (∂ψ, ∂q, ∂R, ∂p, ∂n, ∂m) with loads; then the frame R (9, column-major) and p (3), and with
//! loads the internal force n (3) and moment m (3). The columns come before the frame so that a
//! pass without the frame integrates a prefix of the state.

/// Offsets into the rod state.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Slots {
    /// Tube count.
    pub(crate) n: usize,
    /// The state carries n and m, and the columns their derivatives and the frame's.
    pub(crate) loaded: bool,
    /// Tangent columns carried.
    pub(crate) cols: usize,
    /// Entries of one column: 2n, or 2n + 18 with loads.
    pub(crate) col_len: usize,
    /// R; p, n and m follow at +9, +12, +15 (the same order as inside a column).
    pub(crate) r: usize,
}

/// Offsets inside the differentiable part (a tangent column): ψ at 0, q at n, then with loads
/// R at 2n, p at 2n + 9, n at 2n + 12, m at 2n + 15.
pub(crate) mod within {
    /// R.
    pub(crate) const fn r(n: usize) -> usize {
        2 * n
    }
    /// p.
    pub(crate) const fn p(n: usize) -> usize {
        2 * n + 9
    }
    /// The internal force n.
    pub(crate) const fn nf(n: usize) -> usize {
        2 * n + 12
    }
    /// The internal moment m.
    pub(crate) const fn m(n: usize) -> usize {
        2 * n + 15
    }
}

impl Slots {
    /// Offsets for `n` tubes, with or without loads, carrying `cols` tangent columns.
    pub(crate) const fn new(n: usize, loaded: bool, cols: usize) -> Slots {
        let col_len = if loaded { 2 * n + 18 } else { 2 * n };
        Slots { n, loaded, cols, col_len, r: 2 * n + 1 + cols * col_len }
    }

    /// ψ.
    pub(crate) const PSI: usize = 0;

    /// q.
    pub(crate) const fn q(&self) -> usize {
        self.n
    }

    /// The stored energy.
    pub(crate) const fn energy(&self) -> usize {
        2 * self.n
    }

    /// p.
    pub(crate) const fn p(&self) -> usize {
        self.r + 9
    }

    /// n (with loads).
    pub(crate) const fn nf(&self) -> usize {
        self.r + 12
    }

    /// m (with loads).
    pub(crate) const fn m(&self) -> usize {
        self.r + 15
    }

    /// First entry of tangent column `k`.
    pub(crate) const fn col(&self, k: usize) -> usize {
        2 * self.n + 1 + k * self.col_len
    }

    /// Entries integrated: up to the frame, or everything with it.
    pub(crate) const fn dim(&self, frame: bool) -> usize {
        match (frame, self.loaded) {
            (false, _) => self.r,
            (true, false) => self.r + 12,
            (true, true) => self.r + 18,
        }
    }

    /// The state entry that entry `c` of a column differentiates.
    pub(crate) const fn base_of(&self, c: usize) -> usize {
        if c < 2 * self.n {
            c
        } else {
            self.r + c - 2 * self.n
        }
    }
}
