//! The integrators of the core: explicit Runge–Kutta methods with equal steps on a fixed-size
//! state, kept apart from the physics (the right-hand side is a trait object of the caller).
//!
//! Two tableaux: the classical fourth-order method ([`Rk4`], 4 stages) and Butcher's
//! sixth-order method with 7 stages ([`Butcher6`]; J. C. Butcher, *On Runge–Kutta processes of high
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
    /// Work of one step: its right-hand sides plus the nonzero a_ij and b_i (each an update of
    /// the whole state); the measure integrators are compared by.
    const WORK: usize = step_work(&Self::A, &Self::B);
}

/// [`Tableau::WORK`] of a tableau: stages plus nonzero coefficients.
const fn step_work<const S: usize>(a: &[[f64; S]; S], b: &[f64; S]) -> usize {
    let mut work = S;
    let mut i = 0;
    while i < S {
        if b[i] != 0.0 {
            work += 1;
        }
        let mut j = 0;
        while j < S {
            if a[i][j] != 0.0 {
                work += 1;
            }
            j += 1;
        }
        i += 1;
    }
    work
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

/// Dormand and Prince's eighth-order, twelve-stage method without its error estimators (the
/// order-8 weights of DOP853: E. Hairer, S. P. Nørsett and G. Wanner, *Solving Ordinary
/// Differential Equations I*, 2nd ed., Springer 1993, §II.10; coefficients of its `dop853.f`).
/// On long smooth sections it reaches a tip accuracy of 1e-12 m and finer with fewer
/// right-hand sides than [`Butcher6`].
pub struct DormandPrince8;

// (The coefficients as published, to 30 digits.)
#[allow(clippy::excessive_precision)]
impl Tableau<12> for DormandPrince8 {
    const A: [[f64; 12]; 12] = {
        let mut a = [[0.0; 12]; 12];
        a[1][0] = 5.26001519587677318785587544488e-2;
        a[2][0] = 1.97250569845378994544595329183e-2;
        a[2][1] = 5.91751709536136983633785987549e-2;
        a[3][0] = 2.95875854768068491816892993775e-2;
        a[3][2] = 8.87627564304205475450678981324e-2;
        a[4][0] = 2.41365134159266685502369798665e-1;
        a[4][2] = -8.84549479328286085344864962717e-1;
        a[4][3] = 9.24834003261792003115737966543e-1;
        a[5][0] = 3.7037037037037037037037037037e-2;
        a[5][3] = 1.70828608729473871279604482173e-1;
        a[5][4] = 1.25467687566822425016691814123e-1;
        a[6][0] = 3.7109375e-2;
        a[6][3] = 1.70252211019544039314978060272e-1;
        a[6][4] = 6.02165389804559606850219397283e-2;
        a[6][5] = -1.7578125e-2;
        a[7][0] = 3.70920001185047927108779319836e-2;
        a[7][3] = 1.70383925712239993810214054705e-1;
        a[7][4] = 1.07262030446373284651809199168e-1;
        a[7][5] = -1.53194377486244017527936158236e-2;
        a[7][6] = 8.27378916381402288758473766002e-3;
        a[8][0] = 6.24110958716075717114429577812e-1;
        a[8][3] = -3.36089262944694129406857109825e0;
        a[8][4] = -8.68219346841726006818189891453e-1;
        a[8][5] = 2.75920996994467083049415600797e1;
        a[8][6] = 2.01540675504778934086186788979e1;
        a[8][7] = -4.34898841810699588477366255144e1;
        a[9][0] = 4.77662536438264365890433908527e-1;
        a[9][3] = -2.48811461997166764192642586468e0;
        a[9][4] = -5.90290826836842996371446475743e-1;
        a[9][5] = 2.12300514481811942347288949897e1;
        a[9][6] = 1.52792336328824235832596922938e1;
        a[9][7] = -3.32882109689848629194453265587e1;
        a[9][8] = -2.03312017085086261358222928593e-2;
        a[10][0] = -9.3714243008598732571704021658e-1;
        a[10][3] = 5.18637242884406370830023853209e0;
        a[10][4] = 1.09143734899672957818500254654e0;
        a[10][5] = -8.14978701074692612513997267357e0;
        a[10][6] = -1.85200656599969598641566180701e1;
        a[10][7] = 2.27394870993505042818970056734e1;
        a[10][8] = 2.49360555267965238987089396762e0;
        a[10][9] = -3.0467644718982195003823669022e0;
        a[11][0] = 2.27331014751653820792359768449e0;
        a[11][3] = -1.05344954667372501984066689879e1;
        a[11][4] = -2.00087205822486249909675718444e0;
        a[11][5] = -1.79589318631187989172765950534e1;
        a[11][6] = 2.79488845294199600508499808837e1;
        a[11][7] = -2.85899827713502369474065508674e0;
        a[11][8] = -8.87285693353062954433549289258e0;
        a[11][9] = 1.23605671757943030647266201528e1;
        a[11][10] = 6.43392746015763530355970484046e-1;
        a
    };
    const B: [f64; 12] = [
        5.42937341165687622380535766363e-2,
        0.0,
        0.0,
        0.0,
        0.0,
        4.45031289275240888144113950566e0,
        1.89151789931450038304281599044e0,
        -5.8012039600105847814672114227e0,
        3.1116436695781989440891606237e-1,
        -1.52160949662516078556178806805e-1,
        2.01365400804030348374776537501e-1,
        4.47106157277725905176885569043e-2,
    ];
    const C: [f64; 12] = [
        0.0,
        0.526001519587677318785587544488e-01,
        0.789002279381515978178381316732e-01,
        0.118350341907227396726757197510e+00,
        0.281649658092772603273242802490e+00,
        0.333333333333333333333333333333e+00,
        0.25e+00,
        0.307692307692307692307692307692e+00,
        0.651282051282051282051282051282e+00,
        0.6e+00,
        0.857142857142857142857142857142e+00,
        1.0,
    ];
    const ORDER: i32 = 8;
}

/// Scratch space of an explicit Runge–Kutta method with tableau `T` for a state of `D` entries.
pub struct Explicit<const D: usize, const S: usize, T: Tableau<S>> {
    k: [[f64; D]; S],
    tmp: [f64; D],
    _tableau: std::marker::PhantomData<T>,
}

/// Classical RK4 on a state of `D` entries.
pub type Rk4<const D: usize> = Explicit<D, 4, Classical4>;

/// Butcher's RK6 on a state of `D` entries (the tests' reference integrator).
#[cfg(test)]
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
    fn observed_order<const S: usize, T: Tableau<S>>(steps: usize) -> f64 {
        let run = |steps| {
            let mut y = [1.0, 0.2, 0.5];
            Explicit::<3, S, T>::default().integrate(&mut y, 3, (0.0, 2.0), steps, &mut Pendulum);
            y
        };
        let reference = run(4000);
        let err = |steps| run(steps).iter().zip(&reference).map(|(a, b)| (a - b).abs()).fold(0.0, f64::max);
        (err(steps) / err(2 * steps)).log2()
    }

    /// The tableau's consistency: each row of A sums to its node c_i, the weights to 1.
    #[test]
    fn rk8_rows_sum_to_their_nodes() {
        for i in 0..12 {
            let row: f64 = DormandPrince8::A[i].iter().sum();
            assert!((row - DormandPrince8::C[i]).abs() < 1e-14, "row {i}: {row} against {}", DormandPrince8::C[i]);
        }
        assert!((DormandPrince8::B.iter().sum::<f64>() - 1.0).abs() < 1e-14);
    }

    #[test]
    fn rk8_is_eighth_order() {
        // (At 20 steps its error is already at rounding.)
        let p = observed_order::<12, DormandPrince8>(4);
        assert!((p - 8.0).abs() < 0.3, "observed order {p}");
    }

    #[test]
    fn rk4_is_fourth_order() {
        let p = observed_order::<4, Classical4>(20);
        assert!((p - 4.0).abs() < 0.1, "observed order {p}");
    }

    #[test]
    fn rk6_is_sixth_order() {
        let p = observed_order::<7, Butcher6>(20);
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
