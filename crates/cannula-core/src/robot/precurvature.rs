//! A tube's precurvature along its length: u*(σ) = (u*_x, u*_y, u*_z) in the tube's material
//! frame [1/m], σ the arc length from the tube's proximal end. Zero on the straight part
//! (σ ≤ straight length); on the curved part an arc (a helix when u*_z ≠ 0) or a table along
//! the curve, optionally multiplied by a smoothed indicator of the curve (the Vanderbilt
//! reference's mollifier: the cubic smooth step 3t² − 2t³ rising over the first `width` of the
//! curve and falling over the last `width` before the distal end).

use nalgebra::Vector3;
use std::sync::Arc;

/// What the curved part of a tube is.
#[derive(Debug, Clone, PartialEq, Default)]
pub enum Curve {
    /// A circular arc, u* = κ (cos δ, sin δ, 0) + τ e_z with κ = `Tube::precurvature`,
    /// δ = `Tube::precurvature_angle` and τ = `Tube::precurvature_torsion` (a helix when τ ≠ 0).
    #[default]
    Arc,
    /// u* from a table along the curved part (κ, δ and τ of the tube are then unused).
    Table(Arc<CurvatureTable>),
}

/// How a table is read between its knots.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Interpolation {
    /// Straight lines between knots (each knot a kink, so each an integration breakpoint).
    #[default]
    Linear,
    /// The natural cubic spline through the knots (second derivative 0 at both ends; C² at the
    /// knots, which are therefore not integration breakpoints).
    Cubic,
}

/// Why a table was refused.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("knot {knot}: {reason}")]
pub struct TableError {
    /// 0-based index of the offending knot.
    pub knot: usize,
    /// The reason, in words.
    pub reason: String,
}

/// A precurvature table along a tube's curved part: knots at arc length t from the start of
/// the curve \[m\] with u* in the material frame [1/m]; beyond the first and last knot the end
/// values hold.
#[derive(Debug, Clone, PartialEq)]
pub struct CurvatureTable {
    t: Vec<f64>,
    u: Vec<Vector3<f64>>,
    /// Second derivatives of the natural spline at the knots (zeros for linear tables).
    m: Vec<Vector3<f64>>,
    /// Per interval k: 1/h, h²/6 and h/6 (h = t_{k+1} − t_k), so that an evaluation divides
    /// nothing.
    per_interval: Vec<(f64, f64, f64)>,
    interpolation: Interpolation,
}

impl CurvatureTable {
    /// A table from knots `t` \[m\] (at least 2, strictly increasing, finite, ≥ 0) and values `u`
    /// [1/m] (finite, one per knot).
    pub fn new(t: Vec<f64>, u: Vec<Vector3<f64>>, interpolation: Interpolation) -> Result<Self, TableError> {
        let err = |knot, reason: &str| Err(TableError { knot, reason: reason.into() });
        if t.len() < 2 {
            return err(t.len(), "a table needs at least 2 knots");
        }
        if u.len() != t.len() {
            return err(u.len().min(t.len()), "every knot needs one value");
        }
        for k in 0..t.len() {
            if !t[k].is_finite() || !u[k].iter().all(|v| v.is_finite()) {
                return err(k, "must be a finite number");
            }
            if t[k] < 0.0 {
                return err(k, "lies before the start of the curve");
            }
            if k > 0 && t[k] <= t[k - 1] {
                return err(k, "arc lengths must increase strictly");
            }
        }
        let m = match interpolation {
            Interpolation::Linear => vec![Vector3::zeros(); t.len()],
            Interpolation::Cubic => natural_spline(&t, &u),
        };
        let per_interval =
            t.windows(2).map(|w| (w[1] - w[0], 1.0 / (w[1] - w[0]))).map(|(h, r)| (r, h * h / 6.0, h / 6.0)).collect();
        Ok(CurvatureTable { t, u, m, per_interval, interpolation })
    }

    /// Knot arc lengths from the start of the curve \[m\].
    pub fn knots(&self) -> &[f64] {
        &self.t
    }

    /// Values at the knots [1/m].
    pub fn values(&self) -> &[Vector3<f64>] {
        &self.u
    }

    /// The interpolation.
    pub fn interpolation(&self) -> Interpolation {
        self.interpolation
    }

    /// u*(t) and du*/dt at arc length t from the start of the curve ([1/m], [1/m²]); at the
    /// first and last knot the one-sided derivative of the table (an integrator's stage lands
    /// exactly there), beyond them the end values with derivative 0.
    #[inline]
    pub fn at(&self, t: f64) -> (Vector3<f64>, Vector3<f64>) {
        let last = self.t.len() - 1;
        if t < self.t[0] {
            return (self.u[0], Vector3::zeros());
        }
        if t > self.t[last] {
            return (self.u[last], Vector3::zeros());
        }
        let k = (self.t.partition_point(|&x| x <= t).max(1) - 1).min(last - 1);
        let (inv_h, h2_6, h_6) = self.per_interval[k];
        let (a, b) = ((self.t[k + 1] - t) * inv_h, (t - self.t[k]) * inv_h);
        let (u0, u1, m0, m1) = (self.u[k], self.u[k + 1], self.m[k], self.m[k + 1]);
        let value = a * u0 + b * u1 + ((a * a * a - a) * m0 + (b * b * b - b) * m1) * h2_6;
        let rate = (u1 - u0) * inv_h + ((1.0 - 3.0 * a * a) * m0 + (3.0 * b * b - 1.0) * m1) * h_6;
        (value, rate)
    }
}

/// Second derivatives of the natural cubic spline through (t, u), per component (the
/// tridiagonal system solved by the Thomas algorithm).
fn natural_spline(t: &[f64], u: &[Vector3<f64>]) -> Vec<Vector3<f64>> {
    let n = t.len();
    let mut m = vec![Vector3::zeros(); n];
    if n < 3 {
        return m;
    }
    // Rows 1..n-1: h_{k-1} m_{k-1} + 2 (h_{k-1} + h_k) m_k + h_k m_{k+1} = 6 (slope_k − slope_{k-1}).
    let h: Vec<f64> = t.windows(2).map(|w| w[1] - w[0]).collect();
    let mut diag = vec![0.0; n];
    let mut rhs = vec![Vector3::zeros(); n];
    for k in 1..n - 1 {
        diag[k] = 2.0 * (h[k - 1] + h[k]);
        rhs[k] = 6.0 * ((u[k + 1] - u[k]) / h[k] - (u[k] - u[k - 1]) / h[k - 1]);
    }
    for k in 2..n - 1 {
        let f = h[k - 1] / diag[k - 1];
        diag[k] -= f * h[k - 1];
        rhs[k] = rhs[k] - f * rhs[k - 1];
    }
    for k in (1..n - 1).rev() {
        let next = if k + 1 < n - 1 { m[k + 1] } else { Vector3::zeros() };
        m[k] = (rhs[k] - h[k] * next) / diag[k];
    }
    m
}

/// The cubic smooth step S(t) = 3t² − 2t³ on [0, 1] (0 below, 1 above) and S'(t).
fn smooth_step(t: f64) -> (f64, f64) {
    if t <= 0.0 {
        (0.0, 0.0)
    } else if t >= 1.0 {
        (1.0, 0.0)
    } else {
        (t * t * (3.0 - 2.0 * t), 6.0 * t * (1.0 - t))
    }
}

/// One tube's u*(σ) as the integrators evaluate it: cheap to clone (the table is shared).
#[derive(Debug, Clone, PartialEq)]
pub struct Profile {
    /// Where the curve starts, from the proximal end \[m\].
    pub(crate) start: f64,
    /// The tube's length \[m\].
    pub(crate) end: f64,
    /// u* of an arc [1/m].
    pub(crate) arc: Vector3<f64>,
    /// The table, if the curve is one.
    pub(crate) table: Option<Arc<CurvatureTable>>,
    /// Width of the smoothed ends \[m\] (0: a sharp indicator).
    pub(crate) width: f64,
    /// u*_z is not 0 somewhere (the tube has a free twist).
    pub(crate) twisted: bool,
}

/// Gauss–Legendre nodes and weights on [−1, 1], 4 points (exact for degree 7).
pub(crate) const GAUSS4: [(f64, f64); 4] = [
    (-0.861_136_311_594_052_6, 0.347_854_845_137_453_9),
    (-0.339_981_043_584_856_3, 0.652_145_154_862_546_1),
    (0.339_981_043_584_856_3, 0.652_145_154_862_546_1),
    (0.861_136_311_594_052_6, 0.347_854_845_137_453_9),
];

impl Profile {
    /// u*(σ) and du*/dσ at σ from the proximal end ([1/m], [1/m²]); 0 on the straight part.
    pub fn at(&self, sigma: f64) -> (Vector3<f64>, Vector3<f64>) {
        if sigma <= self.start || sigma > self.end {
            return (Vector3::zeros(), Vector3::zeros());
        }
        self.on_curve(sigma)
    }

    /// u*(σ) and du*/dσ of the curved part, σ clamped to it: what a section that lies on the
    /// curve evaluates, also at its ends (where rounding may put σ a hair outside the curve).
    #[inline]
    pub fn on_curve(&self, sigma: f64) -> (Vector3<f64>, Vector3<f64>) {
        let sigma = sigma.clamp(self.start, self.end);
        let (base, rate) = match &self.table {
            Some(t) => t.at(sigma - self.start),
            None => (self.arc, Vector3::zeros()),
        };
        if self.width <= 0.0 {
            return (base, rate);
        }
        let (rise, drise) = smooth_step((sigma - self.start) / self.width);
        let (fall, dfall) = smooth_step((self.end - sigma) / self.width);
        let m = rise * fall;
        let dm = (drise * fall - rise * dfall) / self.width;
        (base * m, rate * m + base * dm)
    }

    /// Arc lengths σ where u* or one of its first two derivatives may jump: the curve's start
    /// and end, the ends of the smoothed windows, a linear table's knots (ascending, within the
    /// curve).
    pub fn breakpoints(&self) -> Vec<f64> {
        let mut b = vec![self.start, self.end];
        if self.width > 0.0 {
            b.extend([self.start + self.width, self.end - self.width]);
        }
        // A linear table's knots are kinks; a cubic spline is C² there (its third derivative
        // jumps, which costs an RK6 step crossing a knot a little of its order, not a cut each).
        if let Some(t) = self.table.as_ref().filter(|t| t.interpolation() == Interpolation::Linear) {
            b.extend(t.knots().iter().map(|k| self.start + k).filter(|&s| s < self.end));
        }
        b.sort_by(f64::total_cmp);
        b.dedup();
        b
    }

    /// u* is the same constant on (σ0, σ1) (an arc away from its smoothed ends).
    pub fn uniform_on(&self, sigma0: f64, sigma1: f64) -> bool {
        if sigma1 <= self.start || sigma0 >= self.end {
            return true;
        }
        self.table.is_none()
            && (self.width <= 0.0 || (sigma0 >= self.start + self.width && sigma1 <= self.end - self.width))
    }

    /// The free twist in front of the plate, ∫ u*_z from the plate (σ = −β) to σ = s − β, for a
    /// tube whose actuator is at β \[m\] and backbone arc length `s` \[m\]: behind the plate the
    /// tube is a straight transmission, so a curve that starts there twists from the plate on.
    pub fn free_twist_in_front(&self, beta: f64, s: f64) -> f64 {
        self.free_twist(s - beta) - self.free_twist(-beta)
    }

    /// The free twist ∫_0^σ u*_z dσ' \[rad\]: how far a tube that is rigid in torsion turns about
    /// its own axis by σ (exact for arcs and tables: Gauss–Legendre between breakpoints).
    pub fn free_twist(&self, sigma: f64) -> f64 {
        if sigma <= self.start {
            return 0.0;
        }
        if !self.twisted {
            return 0.0;
        }
        let mut total = 0.0;
        let mut lo = self.start;
        for b in self.breakpoints().into_iter().chain([f64::INFINITY]) {
            if b <= lo {
                continue;
            }
            let hi = b.min(sigma).min(self.end);
            if hi > lo {
                let (mid, half) = (0.5 * (lo + hi), 0.5 * (hi - lo));
                total += GAUSS4.iter().map(|(x, w)| w * self.at(mid + half * x).0.z).sum::<f64>() * half;
            }
            if hi >= sigma.min(self.end) {
                break;
            }
            lo = hi;
        }
        total
    }
}
