//! The one integrator of the core: classical fourth-order Runge–Kutta with equal steps on a
//! fixed-size state, kept apart from the physics (the right-hand side is a closure).

/// A first-order system y' = f(s, y) on a fixed-size state, with a hook after every step.
pub trait System<const D: usize> {
    /// Writes f(s, y) into `dy` (entries beyond the integrated dimension are ignored).
    fn rhs(&mut self, s: f64, y: &[f64; D], dy: &mut [f64; D]);
    /// Called after step `step` with the state `y` at its end `s`.
    fn node(&mut self, _step: usize, _s: f64, _y: &[f64; D]) {}
}

/// Scratch space of [`Rk4::integrate`] for a state of `D` entries.
pub struct Rk4<const D: usize> {
    k1: [f64; D],
    k2: [f64; D],
    k3: [f64; D],
    k4: [f64; D],
    tmp: [f64; D],
}

impl<const D: usize> Default for Rk4<D> {
    fn default() -> Self {
        Rk4 { k1: [0.0; D], k2: [0.0; D], k3: [0.0; D], k4: [0.0; D], tmp: [0.0; D] }
    }
}

impl<const D: usize> Rk4<D> {
    /// Integrates y' = f(s, y) on the first `dim` entries of `y` from `s0` to `s1` (either
    /// direction) in `steps` equal steps. Stage times are `s0 + j h` and `s0 + (j + ½) h`, the
    /// last end exactly `s1`, so a right-hand side may cache its evaluation at a repeated time
    /// (stages 2 and 3, and the end of one step as the start of the next).
    #[inline]
    pub fn integrate(
        &mut self,
        y: &mut [f64; D],
        dim: usize,
        (s0, s1): (f64, f64),
        steps: usize,
        sys: &mut impl System<D>,
    ) {
        let h = (s1 - s0) / steps as f64;
        let Rk4 { k1, k2, k3, k4, tmp } = self;
        for j in 0..steps {
            let s = s0 + j as f64 * h;
            let mid = s + 0.5 * h;
            let end = if j + 1 == steps { s1 } else { s0 + (j + 1) as f64 * h };
            sys.rhs(s, y, k1);
            for q in 0..dim {
                tmp[q] = y[q] + 0.5 * h * k1[q];
            }
            sys.rhs(mid, tmp, k2);
            for q in 0..dim {
                tmp[q] = y[q] + 0.5 * h * k2[q];
            }
            sys.rhs(mid, tmp, k3);
            for q in 0..dim {
                tmp[q] = y[q] + h * k3[q];
            }
            sys.rhs(end, tmp, k4);
            for q in 0..dim {
                y[q] += h / 6.0 * (k1[q] + 2.0 * k2[q] + 2.0 * k3[q] + k4[q]);
            }
            sys.node(j, end, y);
        }
    }
}

/// Number of equal steps on [s0, s1] so that no step exceeds `max_step`.
pub fn steps_for(s0: f64, s1: f64, max_step: f64) -> usize {
    (((s1 - s0).abs() / max_step).ceil() as usize).max(1)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// y' = g(s, y) from a closure, remembering the last node's arc length.
    struct Closure<F>(F, f64);
    impl<F: FnMut(f64, f64) -> f64> System<1> for Closure<F> {
        fn rhs(&mut self, s: f64, y: &[f64; 1], dy: &mut [f64; 1]) {
            dy[0] = (self.0)(s, y[0]);
        }
        fn node(&mut self, _: usize, s: f64, _: &[f64; 1]) {
            self.1 = s;
        }
    }

    /// y' = y from 0 to 1: fourth order, the error falls 16× when the step halves.
    #[test]
    fn fourth_order_on_the_exponential() {
        let err = |steps| {
            let mut y = [1.0];
            Rk4::<1>::default().integrate(&mut y, 1, (0.0, 1.0), steps, &mut Closure(|_, y| y, 0.0));
            (y[0] - 1f64.exp()).abs()
        };
        let ratio = err(10) / err(20);
        assert!((ratio - 16.0).abs() < 1.0, "ratio {ratio}");
    }

    /// Backwards with a time-dependent right-hand side: y' = cos s from π/2 to 0 gives sin.
    #[test]
    fn backwards_non_autonomous() {
        let mut y = [1.0];
        let mut sys = Closure(|s: f64, _| s.cos(), f64::NAN);
        Rk4::<1>::default().integrate(&mut y, 1, (std::f64::consts::FRAC_PI_2, 0.0), 64, &mut sys);
        assert!(y[0].abs() < 1e-9 && sys.1 == 0.0, "y = {}, last node at {}", y[0], sys.1);
    }
}
