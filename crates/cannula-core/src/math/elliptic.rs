//! Jacobi elliptic functions sn, cn, dn and the amplitude am for every parameter m ≥ 0.
//!
//! Conventions follow DLMF §22 with the *parameter* m = k². For 0 ≤ m < 1 the functions come
//! from the arithmetic–geometric mean (A&S 16.4); m = 1 uses the hyperbolic limits; m > 1 uses
//! the reciprocal-modulus transformation (DLMF 22.17.4):
//! sn(u|m) = sn(√m u | 1/m)/√m, cn(u|m) = dn(√m u | 1/m), dn(u|m) = cn(√m u | 1/m).
//! For m > 1 the amplitude am(u|m) = atan2(sn, cn) stays in (−π/2, π/2) (cn > 0 there) and is
//! the continuous solution of am' = dn, am(0) = 0. The incomplete integral F(φ|m) and K(m)
//! come from the `ellip` crate (Boost-Math port), valid for m sin²φ ≤ 1.

/// Values of the three Jacobi functions and the amplitude at one point.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Jacobi {
    /// sn(u|m)
    pub sn: f64,
    /// cn(u|m)
    pub cn: f64,
    /// dn(u|m)
    pub dn: f64,
    /// am(u|m), continuous in u
    pub am: f64,
}

/// Jacobi elliptic functions at argument `u` and parameter `m` (m ≥ 0, finite).
///
/// Returns NaNs for a negative or non-finite `m`.
pub fn jacobi(u: f64, m: f64) -> Jacobi {
    if m.is_nan() || m < 0.0 || !m.is_finite() || !u.is_finite() {
        return Jacobi { sn: f64::NAN, cn: f64::NAN, dn: f64::NAN, am: f64::NAN };
    }
    if m > 1.0 {
        // Reciprocal modulus (DLMF 22.17.2–4): am stays in (−π/2, π/2), so the inner functions
        // need no amplitude and come from the trigonometry-light [`sncndn`].
        let r = m.sqrt();
        let (isn, icn, idn) = sncndn(r * u, 1.0 / m);
        let sn = isn / r;
        Jacobi { sn, cn: idn, dn: icn, am: sn.atan2(idn) }
    } else {
        jacobi_unit(u, m)
    }
}

/// sn, cn, dn for 0 ≤ m ≤ 1 by Bulirsch's algorithm (R. Bulirsch, *Numerical calculation of
/// elliptic integrals and elliptic functions*, Numer. Math. 7, 1965): the AGM sequence, one sine
/// and cosine, and a backward recurrence of rational steps (no inverse trigonometry).
pub fn sncndn(u: f64, m: f64) -> (f64, f64, f64) {
    let mc = 1.0 - m;
    if mc < 1e-16 {
        let sech = 1.0 / u.cosh();
        return (u.tanh(), sech, sech);
    }
    if m == 0.0 {
        let (s, c) = libm::sincos(u);
        return (s, c, 1.0);
    }
    Agm::new(mc).sncndn(u)
}

/// Levels of the AGM sequence at most.
const AGM_LEVELS: usize = 16;

/// The arithmetic–geometric mean sequence of (1, √m_c), m_c = 1 − m: what Bulirsch's sn, cn, dn
/// and the complete integral K(m) = π / (2 AGM(1, √m_c)) share, so one sequence serves both.
#[derive(Debug, Clone, Copy)]
pub struct Agm {
    em: [f64; AGM_LEVELS],
    en: [f64; AGM_LEVELS],
    levels: usize,
    mean: f64,
}

impl Agm {
    /// The sequence for the complementary parameter m_c ∈ (0, 1] (stopped where the two means
    /// agree to 1e-9: the next mean is then exact to rounding).
    pub fn new(mc: f64) -> Agm {
        let mut em = [0.0f64; AGM_LEVELS];
        let mut en = [0.0f64; AGM_LEVELS];
        let (mut a, mut emc) = (1.0f64, mc);
        let mut mean = 1.0;
        let mut levels = 0;
        for i in 0..AGM_LEVELS {
            levels = i + 1;
            em[i] = a;
            emc = emc.sqrt();
            en[i] = emc;
            mean = 0.5 * (a + emc);
            if (a - emc).abs() <= 1e-9 * a {
                break;
            }
            emc *= a;
            a = mean;
        }
        Agm { em, en, levels, mean }
    }

    /// K(m) = π / (2 AGM).
    pub fn complete_k(&self) -> f64 {
        std::f64::consts::FRAC_PI_2 / self.mean
    }

    /// sn, cn, dn at `u` (Bulirsch's backward recurrence).
    pub fn sncndn(&self, u: f64) -> (f64, f64, f64) {
        let (sn0, cn0) = libm::sincos(u * self.mean);
        if sn0 == 0.0 {
            return (sn0, cn0, 1.0);
        }
        let mut a = cn0 / sn0;
        let mut c = self.mean * a;
        let mut dn = 1.0;
        for i in (0..self.levels).rev() {
            let b = self.em[i];
            a *= c;
            c *= dn;
            dn = (self.en[i] + a) / (b + a);
            a = c / b;
        }
        let a = 1.0 / (c * c + 1.0).sqrt();
        let sn = if sn0 >= 0.0 { a } else { -a };
        (sn, c * sn, dn)
    }
}

/// 0 ≤ m ≤ 1 by the AGM (descending Landen) scheme, with m = 1 handled in closed form.
fn jacobi_unit(u: f64, m: f64) -> Jacobi {
    if m == 0.0 {
        return Jacobi { sn: u.sin(), cn: u.cos(), dn: 1.0, am: u };
    }
    let mc = 1.0 - m;
    if mc < 1e-16 {
        // m = 1: sn = tanh, cn = dn = sech, am = gd(u).
        let sech = 1.0 / u.cosh();
        return Jacobi { sn: u.tanh(), cn: sech, dn: sech, am: u.sinh().atan() };
    }
    const N: usize = 16;
    let mut a = [0.0_f64; N + 1];
    let mut c = [0.0_f64; N + 1];
    a[0] = 1.0;
    let mut b = mc.sqrt();
    c[0] = m.sqrt();
    let mut n = 0;
    while n < N && c[n].abs() > 1e-17 * a[n] {
        let an = a[n];
        a[n + 1] = 0.5 * (an + b);
        c[n + 1] = 0.5 * (an - b);
        b = (an * b).sqrt();
        n += 1;
    }
    let mut phi = (1u64 << n) as f64 * a[n] * u;
    let mut phi_prev = phi;
    for j in (1..=n).rev() {
        phi_prev = phi;
        phi = 0.5 * (phi + (c[j] / a[j] * phi.sin()).asin());
    }
    let (sn, cn) = phi.sin_cos();
    // dn > 0 for m < 1; 1 − m sn² = m_c + m cn² avoids cancellation near m = 1.
    let _ = phi_prev;
    let dn = (mc + m * cn * cn).sqrt();
    Jacobi { sn, cn, dn, am: phi }
}

/// Complete elliptic integral of the first kind K(m), 0 ≤ m < 1.
pub fn complete_k(m: f64) -> f64 {
    ellip::ellipk(m).unwrap_or(f64::NAN)
}

/// Incomplete elliptic integral of the first kind F(φ|m) for any m ≥ 0 with m sin²φ ≤ 1.
///
/// For m ≤ 1 any real φ is accepted (quasi-periodic continuation F(φ + jπ) = F(φ) + 2jK).
/// For m > 1 this is the principal branch |φ| ≤ asin(1/√m), the inverse of am on
/// |u| ≤ K(1/m)/√m. Returns NaN outside the domain.
pub fn incomplete_f(phi: f64, m: f64) -> f64 {
    if m.is_nan() || m < 0.0 || !phi.is_finite() {
        return f64::NAN;
    }
    if m < 1.0 && phi.abs() > std::f64::consts::FRAC_PI_2 {
        let j = (phi / std::f64::consts::PI).round();
        let r = phi - j * std::f64::consts::PI;
        return incomplete_f(r, m) + 2.0 * j * complete_k(m);
    }
    if m == 1.0 {
        return if phi.abs() < std::f64::consts::FRAC_PI_2 { phi.tan().asinh() } else { f64::NAN };
    }
    ellip::ellipf(phi, m).unwrap_or(f64::NAN)
}

/// sn, cn and dn (am only at the anchors, else 0) at equally spaced arguments u_0 + jδ, j = 0..=n, by the
/// addition theorems (DLMF 22.8.1–3, valid for every m), re-anchored with a direct evaluation
/// every `REANCHOR` points to keep the rounding error at the level of a direct evaluation.
pub struct JacobiSteps {
    u0: f64,
    delta: f64,
    m: f64,
    d: Jacobi,
    cur: Jacobi,
    j: usize,
}

const REANCHOR: usize = 32;

impl JacobiSteps {
    /// The sequence starting at u0 with step delta.
    pub fn new(u0: f64, delta: f64, m: f64) -> JacobiSteps {
        JacobiSteps { u0, delta, m, d: jacobi(delta, m), cur: jacobi(u0, m), j: 0 }
    }

    /// The current point (index j) and its am-free value; then advances.
    pub fn next_value(&mut self) -> Jacobi {
        let out = self.cur;
        self.j += 1;
        let (cur, d, m) = (self.cur, self.d, self.m);
        self.cur = if self.j.is_multiple_of(REANCHOR) {
            jacobi(self.u0 + self.j as f64 * self.delta, m)
        } else {
            add(&cur, &d, m)
        };
        out
    }
}

/// sn, cn and dn at u + v from their values at u and at v (the addition theorems, DLMF
/// 22.8.1–3, valid for every m; am is left 0).
pub fn add(a: &Jacobi, b: &Jacobi, m: f64) -> Jacobi {
    let den = 1.0 - m * a.sn * a.sn * b.sn * b.sn;
    Jacobi {
        sn: (a.sn * b.cn * b.dn + b.sn * a.cn * a.dn) / den,
        cn: (a.cn * b.cn - a.sn * b.sn * a.dn * b.dn) / den,
        dn: (a.dn * b.dn - m * a.sn * b.sn * a.cn * b.cn) / den,
        am: 0.0,
    }
}

/// sn, cn, dn and am at equally spaced arguments u_0 + jδ, j = 0..=n ([`JacobiSteps`]; am is
/// continued by the principal increment of the angle between points, exact at the anchors).
pub fn jacobi_sequence(u0: f64, delta: f64, n: usize, m: f64) -> Vec<Jacobi> {
    let mut steps = JacobiSteps::new(u0, delta, m);
    let mut out: Vec<Jacobi> = Vec::with_capacity(n + 1);
    for j in 0..=n {
        let mut v = steps.next_value();
        // At the anchors (and j = 0) the value is a direct evaluation, am included.
        v.am = if j.is_multiple_of(REANCHOR) {
            v.am
        } else {
            let prev = out[j - 1];
            prev.am + (v.sn * prev.cn - v.cn * prev.sn).atan2(v.cn * prev.cn + v.sn * prev.sn)
        };
        out.push(v);
    }
    out
}
