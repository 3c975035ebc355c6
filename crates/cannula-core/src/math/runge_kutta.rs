//! The integrators of the core: explicit Runge–Kutta methods with equal steps on a fixed-size
//! state, kept apart from the physics (the right-hand side is a trait object of the caller).
//!
//! Two tableaux: the classical fourth-order method ([`Rk4`], 4 stages) and Butcher's
//! sixth-order method with 7 stages ([`Rk6`]; J. C. Butcher, *On Runge–Kutta processes of high
//! order*, J. Austral. Math. Soc. 4, 1964). On the smooth sections of a concentric-tube robot the
//! sixth-order method reaches a given tip accuracy with 2–4× fewer right-hand-side evaluations.

/// A first-order system y' = f(s, y) on a fixed-size state, with a hook after every step.
pub trait System<const D: usize> {
    /// Writes f(s, y) into `dy` (entries beyond the integrated dimension are ignored).
    fn rhs(&mut self, s: f64, y: &[f64; D], dy: &mut [f64; D]);
    /// Called after step `step` with the state `y` at its end `s`.
    fn node(&mut self, _step: usize, _s: f64, _y: &[f64; D]) {}
}

/// An explicit Runge–Kutta tableau with `S` stages (strictly lower-triangular `A`).
pub trait Tableau<const S: usize> {
    /// Coupling coefficients a_ij (j < i).
    const A: [[f64; S]; S];
    /// Weights b_i.
    const B: [f64; S];
    /// Nodes c_i = Σ_j a_ij.
    const C: [f64; S];
    /// Order of accuracy.
    const ORDER: i32;
}

/// The classical fourth-order Runge–Kutta tableau.
pub struct Classical4;

impl Tableau<4> for Classical4 {
    const A: [[f64; 4]; 4] = [[0.0; 4], [0.5, 0.0, 0.0, 0.0], [0.0, 0.5, 0.0, 0.0], [0.0, 0.0, 1.0, 0.0]];
    const B: [f64; 4] = [1.0 / 6.0, 1.0 / 3.0, 1.0 / 3.0, 1.0 / 6.0];
    const C: [f64; 4] = [0.0, 0.5, 0.5, 1.0];
    const ORDER: i32 = 4;
}

/// Butcher's sixth-order, seven-stage tableau (1964), rational coefficients.
pub struct Butcher6;

impl Tableau<7> for Butcher6 {
    const A: [[f64; 7]; 7] = [
        [0.0; 7],
        [1.0 / 3.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0],
        [0.0, 2.0 / 3.0, 0.0, 0.0, 0.0, 0.0, 0.0],
        [1.0 / 12.0, 1.0 / 3.0, -1.0 / 12.0, 0.0, 0.0, 0.0, 0.0],
        [-1.0 / 16.0, 9.0 / 8.0, -3.0 / 16.0, -3.0 / 8.0, 0.0, 0.0, 0.0],
        [0.0, 9.0 / 8.0, -3.0 / 8.0, -3.0 / 4.0, 1.0 / 2.0, 0.0, 0.0],
        [9.0 / 44.0, -9.0 / 11.0, 63.0 / 44.0, 18.0 / 11.0, 0.0, -16.0 / 11.0, 0.0],
    ];
    const B: [f64; 7] = [11.0 / 120.0, 0.0, 27.0 / 40.0, 27.0 / 40.0, -4.0 / 15.0, -4.0 / 15.0, 11.0 / 120.0];
    const C: [f64; 7] = [0.0, 1.0 / 3.0, 2.0 / 3.0, 1.0 / 3.0, 0.5, 0.5, 1.0];
    const ORDER: i32 = 6;
}

/// Scratch space of an explicit Runge–Kutta method with tableau `T` for a state of `D` entries.
pub struct Explicit<const D: usize, const S: usize, T: Tableau<S>> {
    k: [[f64; D]; S],
    tmp: [f64; D],
    _tableau: std::marker::PhantomData<T>,
}

/// Classical RK4 on a state of `D` entries.
pub type Rk4<const D: usize> = Explicit<D, 4, Classical4>;

/// Butcher's RK6 on a state of `D` entries.
pub type Rk6<const D: usize> = Explicit<D, 7, Butcher6>;

impl<const D: usize, const S: usize, T: Tableau<S>> Default for Explicit<D, S, T> {
    fn default() -> Self {
        Explicit { k: [[0.0; D]; S], tmp: [0.0; D], _tableau: std::marker::PhantomData }
    }
}

impl<const D: usize, const S: usize, T: Tableau<S>> Explicit<D, S, T> {
    /// Integrates y' = f(s, y) on the first `dim` entries of `y` from `s0` to `s1` (either
    /// direction) in `steps` equal steps. Stage times are `s0 + (j + c_i) h`, the last step's
    /// end exactly `s1`, so a right-hand side may cache its evaluation at a repeated time.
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
        let Explicit { k, tmp, .. } = self;
        for j in 0..steps {
            let s = s0 + j as f64 * h;
            let end = if j + 1 == steps { s1 } else { s0 + (j + 1) as f64 * h };
            sys.rhs(s, y, &mut k[0]);
            for i in 1..S {
                let (done, rest) = k.split_at_mut(i);
                tmp[..dim].copy_from_slice(&y[..dim]);
                for (m, km) in done.iter().enumerate() {
                    let a = T::A[i][m];
                    if a != 0.0 {
                        let ha = h * a;
                        for (t, kq) in tmp[..dim].iter_mut().zip(&km[..dim]) {
                            *t += ha * kq;
                        }
                    }
                }
                let at = if T::C[i] == 1.0 { end } else { s + T::C[i] * h };
                sys.rhs(at, tmp, &mut rest[0]);
            }
            for (i, ki) in k.iter().enumerate() {
                let b = T::B[i];
                if b != 0.0 {
                    let hb = h * b;
                    for (yq, kq) in y[..dim].iter_mut().zip(&ki[..dim]) {
                        *yq += hb * kq;
                    }
                }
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

    /// The forced pendulum with a coupled third component: nonlinear, non-autonomous.
    struct Pendulum;
    impl System<3> for Pendulum {
        fn rhs(&mut self, s: f64, y: &[f64; 3], dy: &mut [f64; 3]) {
            *dy = [y[1], -y[0].sin() + 0.3 * (2.0 * s).cos(), y[0] * y[1]];
        }
    }

    /// Observed order on the pendulum: the error ratio when the step halves tends to 2^p.
    fn observed_order<const S: usize, T: Tableau<S>>() -> f64 {
        let run = |steps| {
            let mut y = [1.0, 0.2, 0.5];
            Explicit::<3, S, T>::default().integrate(&mut y, 3, (0.0, 2.0), steps, &mut Pendulum);
            y
        };
        let reference = run(4000);
        let err = |steps| run(steps).iter().zip(&reference).map(|(a, b)| (a - b).abs()).fold(0.0, f64::max);
        (err(20) / err(40)).log2()
    }

    #[test]
    fn rk4_is_fourth_order() {
        let p = observed_order::<4, Classical4>();
        assert!((p - 4.0).abs() < 0.1, "observed order {p}");
    }

    #[test]
    fn rk6_is_sixth_order() {
        let p = observed_order::<7, Butcher6>();
        assert!((p - 6.0).abs() < 0.15, "observed order {p}");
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
        Rk6::<1>::default().integrate(&mut y, 1, (std::f64::consts::FRAC_PI_2, 0.0), 16, &mut sys);
        assert!(y[0].abs() < 1e-11 && sys.1 == 0.0, "y = {}, last node at {}", y[0], sys.1);
    }
}
