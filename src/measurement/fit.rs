//! Calibration (`cannula fit`): least-squares fit of chosen robot and input parameters to the
//! measured tips of a training subset (Levenberg–Marquardt, MINPACK-derived), with a report on
//! a disjoint test subset, parameter uncertainty from the Jacobian, and optional rigid
//! registration fitted inside the loop (variable projection: Kabsch at every evaluation).

use super::error::MeasurementError;
use super::errors::{errors, ErrorStats, Prediction, RowError};
use super::input_model::{motion_signs, InputModel, MotionSigns};
use super::markers::Marker;
use super::registration::{kabsch, Rigid};
use crate::units::{to_mm, wrap_deg};
use cannula_core::models::bending_torsion::{Problem, SearchRange, ShootingSolver, TipSolution};
use cannula_core::{Configuration, Robot, Tube};
use rayon::prelude::*;

type Result<T> = std::result::Result<T, MeasurementError>;
use levenberg_marquardt::{LeastSquaresProblem, LevenbergMarquardt};
use nalgebra::{DMatrix, DVector, Dyn, Owned};
use std::cell::RefCell;
use std::f64::consts::FRAC_PI_4;

/// A fittable parameter.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Param {
    /// Precurvature κ of tube i [1/m].
    Curvature(usize),
    /// Bending stiffness EI of tube i (GJ follows with the tube's EI/GJ ratio) [N·m²].
    Stiffness(usize),
    /// Curved length of tube i at a fixed total length (the straight part gives what the curve
    /// takes: where the shape-set curve starts) [m], kept in (0, total length).
    CurvedLength(usize),
    /// Poisson's ratio ν of every tube (EI/GJ = 1 + ν), kept in its physical range (0, 0.5).
    Poisson,
    /// The *effective* ratio EI/GJ of every tube, any positive value (asked for explicitly:
    /// `ratio`; a value below 1 or above 1.5 is no Poisson's ratio of an isotropic tube).
    EffectiveRatio,
    /// Zero offset of α_i [rad].
    AlphaOffset(usize),
    /// Direction-dependent lag of α_i [rad].
    AlphaLag(usize),
    /// Direction-dependent lag of β_i [m].
    BetaLag(usize),
    /// Play (backlash half-width) of α_i [rad], kept in [0, 45°).
    AlphaPlay(usize),
    /// Play of β_i [m], kept in [0, 5 mm).
    BetaPlay(usize),
    /// Drag limit of tube i by its inner neighbour's relative rotation [rad], kept in [0, 45°)
    /// (not the innermost tube).
    AlphaDrag(usize),
}

impl Param {
    /// Parses `kappa:<tube>`, `stiffness:<tube>`, `nu`, `offset:<tube>`, `lag:<tube>`,
    /// `beta_lag:<tube>`.
    pub fn parse(s: &str, robot: &Robot) -> Result<Param> {
        let bad = |r: String| MeasurementError::Parameter { param: s.to_string(), reason: r };
        if s == "nu" {
            return Ok(Param::Poisson);
        }
        if s == "ratio" {
            return Ok(Param::EffectiveRatio);
        }
        let (kind, tube) = s.split_once(':').ok_or_else(|| bad(format!("{s:?}: expected nu or kind:tube")))?;
        let i = robot
            .tubes()
            .iter()
            .position(|t| t.name == tube)
            .ok_or_else(|| bad(format!("{s:?}: no tube named {tube:?}")))?;
        Ok(match kind {
            "kappa" => Param::Curvature(i),
            "stiffness" => Param::Stiffness(i),
            "curved_length" => Param::CurvedLength(i),
            "offset" => Param::AlphaOffset(i),
            "lag" => Param::AlphaLag(i),
            "beta_lag" => Param::BetaLag(i),
            "play" => Param::AlphaPlay(i),
            "beta_play" => Param::BetaPlay(i),
            "drag" if i + 1 == robot.len() => {
                return Err(bad(format!("{s:?}: the innermost tube has no inner neighbour to drag it")))
            }
            "drag" => Param::AlphaDrag(i),
            k => {
                return Err(bad(format!(
                    "{s:?}: unknown kind {k:?} (kappa, stiffness, curved_length, offset, lag, beta_lag, play, beta_play, drag, or nu, ratio)"
                )))
            }
        })
    }

    /// Display name with unit.
    pub fn name(&self, robot: &Robot) -> String {
        let t = |i: usize| robot.tubes()[i].name.clone();
        match *self {
            Param::Curvature(i) => format!("kappa:{} [1/m]", t(i)),
            Param::Stiffness(i) => format!("stiffness:{} [N m^2]", t(i)),
            Param::CurvedLength(i) => format!("curved_length:{} [m]", t(i)),
            Param::Poisson => "nu [-]".into(),
            Param::EffectiveRatio => "ratio EI/GJ (effective) [-]".into(),
            Param::AlphaOffset(i) => format!("offset:{} [rad]", t(i)),
            Param::AlphaLag(i) => format!("lag:{} [rad]", t(i)),
            Param::BetaLag(i) => format!("beta_lag:{} [m]", t(i)),
            Param::AlphaPlay(i) => format!("play:{} [rad]", t(i)),
            Param::BetaPlay(i) => format!("beta_play:{} [m]", t(i)),
            Param::AlphaDrag(i) => format!("drag:{} [rad]", t(i)),
        }
    }

    fn get(&self, robot: &Robot, input: &InputModel) -> f64 {
        let t = robot.tubes();
        match *self {
            Param::Curvature(i) => t[i].precurvature,
            Param::Stiffness(i) => t[i].bending_stiffness,
            Param::CurvedLength(i) => t[i].curved_length,
            Param::Poisson => t[0].bending_stiffness / t[0].torsional_stiffness - 1.0,
            Param::EffectiveRatio => t[0].bending_stiffness / t[0].torsional_stiffness,
            Param::AlphaOffset(i) => input.alpha_offset[i],
            Param::AlphaLag(i) => input.alpha_lag[i],
            Param::BetaLag(i) => input.beta_lag[i],
            Param::AlphaPlay(i) => input.alpha_play[i],
            Param::BetaPlay(i) => input.beta_play[i],
            Param::AlphaDrag(i) => input.alpha_drag[i],
        }
    }

    /// The admissible range as a map from the free LM variable u (u = 0 at `nominal`):
    /// positive quantities as nominal·e^u, ν as 0.5/(1 + e^−u) ∈ (0, 0.5), input offsets and lags
    /// linearly on their typical scale. Returns (value, dvalue/du).
    fn value(&self, u: f64, nominal: f64) -> (f64, f64) {
        match *self {
            Param::Curvature(_) | Param::Stiffness(_) | Param::EffectiveRatio | Param::CurvedLength(_) => {
                let v = nominal * u.exp();
                (v, v)
            }
            Param::Poisson => {
                let z = u + (2.0 * nominal / (1.0 - 2.0 * nominal)).ln();
                let v = 0.5 / (1.0 + (-z).exp());
                (v, 2.0 * v * (0.5 - v))
            }
            Param::AlphaOffset(_) | Param::AlphaLag(_) => (nominal + 0.1 * u, 0.1),
            Param::BetaLag(_) => (nominal + 1e-3 * u, 1e-3),
            // A play or drag limit h = h_max·w²/(1 + w²), w = w_0 + u, stays in [0, h_max) for
            // any step and is smooth at 0 (started at a small positive value when the nominal is
            // 0, so the derivative does not vanish there). h_max: 45° of rotation, 5 mm of
            // translation, far beyond any backlash or friction a transmission of a working robot
            // has (an unbounded play let the fit reach 263 rad, where no row moves at all).
            Param::AlphaPlay(_) | Param::BetaPlay(_) | Param::AlphaDrag(_) => {
                let (h_max, small) = if matches!(self, Param::BetaPlay(_)) { (5e-3, 1e-7) } else { (FRAC_PI_4, 1e-5) };
                let h0 = nominal.clamp(small, 0.5 * h_max);
                let w = (h0 / (h_max - h0)).sqrt() + u;
                let q = w * w;
                (h_max * q / (1.0 + q), h_max * 2.0 * w / ((1.0 + q) * (1.0 + q)))
            }
        }
    }

    /// Why `nominal` cannot start a fit of this parameter in its admissible form, if it cannot.
    fn inadmissible(&self, nominal: f64) -> Option<String> {
        match *self {
            Param::Curvature(_) | Param::Stiffness(_) | Param::EffectiveRatio | Param::CurvedLength(_)
                if nominal.is_nan() || nominal <= 0.0 =>
            {
                Some(format!("starts at {nominal}: only a positive value can be fitted (it stays positive)"))
            }
            Param::Poisson if nominal.is_nan() || nominal <= 0.0 || nominal >= 0.5 => Some(format!(
                "the scene's stiffnesses give ν = EI/GJ − 1 = {nominal:.4}, outside (0, 0.5); fit `ratio` (the effective EI/GJ) instead"
            )),
            _ => None,
        }
    }
}

/// Robot and input model with `values` of `params` applied (tube parameters first, then ν).
pub fn apply(params: &[Param], values: &[f64], robot: &Robot, input: &InputModel) -> Result<(Robot, InputModel)> {
    let mut tubes: Vec<Tube> = robot.tubes().to_vec();
    let mut inp = input.clone();
    for (p, &v) in params.iter().zip(values) {
        match *p {
            Param::Curvature(i) => tubes[i].precurvature = v,
            Param::Stiffness(i) => {
                let ratio = tubes[i].bending_stiffness / tubes[i].torsional_stiffness;
                tubes[i].bending_stiffness = v;
                tubes[i].torsional_stiffness = v / ratio;
            }
            Param::CurvedLength(i) => {
                let total = tubes[i].straight_length + tubes[i].curved_length;
                if v >= total {
                    return Err(MeasurementError::Parameter {
                        param: format!("curved_length:{}", tubes[i].name),
                        reason: format!("{v} m is not shorter than the tube ({total} m)"),
                    });
                }
                tubes[i].straight_length = total - v;
                tubes[i].curved_length = v;
            }
            Param::AlphaOffset(i) => inp.alpha_offset[i] = v,
            Param::AlphaLag(i) => inp.alpha_lag[i] = v,
            Param::BetaLag(i) => inp.beta_lag[i] = v,
            Param::AlphaPlay(i) => inp.alpha_play[i] = v,
            Param::BetaPlay(i) => inp.beta_play[i] = v,
            Param::AlphaDrag(i) => inp.alpha_drag[i] = v,
            Param::Poisson | Param::EffectiveRatio => {}
        }
    }
    let ratio = params.iter().zip(values).find_map(|(p, &v)| match p {
        Param::Poisson => Some(1.0 + v),
        Param::EffectiveRatio => Some(v),
        _ => None,
    });
    if let Some(r) = ratio {
        if r.is_nan() || r <= 0.0 {
            return Err(MeasurementError::Parameter {
                param: "ratio".into(),
                reason: format!("EI/GJ = {r} is not positive"),
            });
        }
        for t in tubes.iter_mut() {
            t.torsional_stiffness = t.bending_stiffness / r;
        }
    }
    Ok((Robot::new(tubes)?, inp))
}

/// Tip predictions of the bending-and-torsion model for marker rows, warm-started from the
/// last solution of each row (a cache shared across evaluations).
pub struct Predictor<'a> {
    markers: &'a [Marker],
    signs: Vec<MotionSigns>,
    solver: ShootingSolver,
    cache: RefCell<Vec<Option<Vec<f64>>>>,
}

impl<'a> Predictor<'a> {
    /// A predictor for `markers` (time-ordered, for the motion signs) with the scene's shooting
    /// solver (the one `solve` uses, so that both give the same tips).
    pub fn new(markers: &'a [Marker], solver: ShootingSolver) -> Predictor<'a> {
        Predictor { markers, signs: motion_signs(markers), solver, cache: RefCell::new(vec![None; markers.len()]) }
    }

    /// Predictions for `rows`; fails if a row has no converged stable equilibrium near its guess.
    /// Rows are solved in parallel; each depends only on its own warm start, so the result does
    /// not depend on the thread count (the first failing row, in the order given, is reported).
    pub fn predict(&self, robot: &Robot, input: &InputModel, rows: &[usize]) -> Result<Vec<Prediction>> {
        let effective = input.effective(self.markers, &self.signs);
        let guard = self.cache.borrow();
        let (solver, markers, cache): (_, _, &[Option<Vec<f64>>]) = (&self.solver, self.markers, &guard);
        let solved: Vec<Result<(Prediction, Vec<f64>)>> = rows
            .par_iter()
            .map(|&r| row_tip(solver, robot, &effective[r], cache[r].as_deref(), markers[r].row))
            .collect();
        drop(guard);
        let mut cache = self.cache.borrow_mut();
        let mut out = Vec::with_capacity(rows.len());
        for (&r, solution) in rows.iter().zip(solved) {
            let (prediction, tip_angles) = solution?;
            out.push(prediction);
            cache[r] = Some(tip_angles);
        }
        Ok(out)
    }
}

/// The prediction and tip angles of the marker row labelled `row` at configuration `cfg`: Newton
/// from the warm start, else from the rigid guess, else the full search's stable equilibrium
/// nearest the warm start.
fn row_tip(
    solver: &ShootingSolver,
    robot: &Robot,
    cfg: &Configuration,
    warm: Option<&[f64]>,
    row: usize,
) -> Result<(Prediction, Vec<f64>)> {
    let prob = Problem::new(robot, cfg)?;
    let guesses = warm.into_iter().chain(std::iter::once(cfg.alpha.as_slice()));
    // Tip only: the tip pass gives the shape pass's tip and frame (tested to 1e-14 m).
    let accept = |e: &TipSolution| e.convergence.converged && e.stability.stable;
    // The search's equilibrium carries the tip at this solver's step: no new solve.
    let searched = || solver.nearest_stable(&prob, &SearchRange::default(), warm).map(|e| TipSolution::from(&e));
    let e = guesses.map(|g| solver.solve_tip_only(&prob, g)).find(accept).or_else(searched);
    let e = e.ok_or_else(|| MeasurementError::Fit {
        reason: format!("row {row}: no converged stable equilibrium (warm start, rigid guess and the full search)"),
    })?;
    Ok((Prediction::of_tip(&e, &prob.layout), e.tip_angles))
}

/// Which rows to train and test on, and how.
#[derive(Debug, Clone, PartialEq)]
pub struct FitSpec {
    /// Parameters to fit.
    pub params: Vec<Param>,
    /// Training rows (indices into the marker list).
    pub train: Vec<usize>,
    /// Test rows, disjoint from `train`.
    pub test: Vec<usize>,
    /// Fit a rigid registration inside the loop.
    pub register: bool,
    /// RK4 step of the solver [m].
    pub solver: ShootingSolver,
    /// Weight of the tip orientation in the residual [mm per degree]: each training row with a
    /// measured tangent adds its tangent error, and with a roll axis its roll error (mounting
    /// roll removed), times this weight. 0: tip positions only.
    pub orientation_weight: f64,
}

/// The training/test split of the data set's README (section 8) scaled to `n` rows: every
/// ~10th row (round(linspace(0, n−1, n/10))) for training, the row 5 samples later for testing.
pub fn default_split(n: usize) -> (Vec<usize>, Vec<usize>) {
    let k = (n / 10).max(3);
    let train: Vec<usize> = (0..k).map(|j| ((n - 1) as f64 * j as f64 / (k - 1) as f64).round() as usize).collect();
    let test: Vec<usize> = train.iter().map(|t| t + 5).filter(|t| *t < n && !train.contains(t)).collect();
    (train, test)
}

/// The training and test rows among `n` marker rows: as selected (each defaulting to the rows
/// the other leaves), or the default split when neither is given. Overlap is an error.
pub fn split(
    n: usize,
    train: Option<&super::markers::RowSelection>,
    test: Option<&super::markers::RowSelection>,
) -> Result<(Vec<usize>, Vec<usize>)> {
    let (train, test) = match (train, test) {
        (None, None) => default_split(n),
        (Some(a), None) => (a.indices(n), (0..n).filter(|&i| !a.contains(i)).collect()),
        (None, Some(b)) => ((0..n).filter(|&i| !b.contains(i)).collect(), b.indices(n)),
        (Some(a), Some(b)) => (a.indices(n), b.indices(n)),
    };
    if let Some(r) = train.iter().find(|r| test.contains(r)) {
        return Err(MeasurementError::Fit { reason: format!("training and test rows overlap (row {r} is in both)") });
    }
    if train.len() < 3 {
        return Err(MeasurementError::Fit { reason: format!("{} training rows: need at least 3", train.len()) });
    }
    Ok((train, test))
}

/// Errors of a parameter set on both subsets.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct SubsetErrors {
    /// Training rows, no registration.
    pub train_raw: ErrorStats,
    /// Training rows after the registration fitted on them.
    pub train_registered: ErrorStats,
    /// Test rows, no registration.
    pub test_raw: ErrorStats,
    /// Test rows after the *training* registration.
    pub test_registered: ErrorStats,
    /// Rotation angle of the training registration [deg].
    pub registration_angle_deg: f64,
    /// Translation of the training registration [mm].
    pub registration_translation_mm: [f64; 3],
    /// The training registration (model frame → the markers' frame).
    #[serde(skip)]
    pub registration: Rigid,
}

/// Outcome of a fit.
#[derive(Debug, Clone)]
pub struct FitOutcome {
    /// Parameter names.
    pub names: Vec<String>,
    /// Starting values.
    pub nominal: Vec<f64>,
    /// Fitted values.
    pub fitted: Vec<f64>,
    /// Standard errors from s²(JᵀJ)⁻¹ at the solution.
    pub std_error: Vec<f64>,
    /// Calibrated robot.
    pub robot: Robot,
    /// Calibrated input model.
    pub input: InputModel,
    /// Errors before.
    pub before: SubsetErrors,
    /// Errors after.
    pub after: SubsetErrors,
    /// LM termination reason.
    pub termination: String,
    /// Residual evaluations.
    pub evaluations: usize,
    /// Parameters the rows do not determine: a standard error above the value, or a pair
    /// correlated beyond [`MAX_CORRELATION`].
    pub warnings: Vec<String>,
}

/// Correlations beyond this are reported: the two parameters trade off against each other.
pub const MAX_CORRELATION: f64 = 0.95;

/// The identifiability warnings of a fit.
fn identifiability(
    names: &[String],
    values: &[f64],
    se: &[f64],
    cov: Option<&DMatrix<f64>>,
    pinned: &[bool],
) -> Vec<String> {
    let mut w = Vec::new();
    if cov.is_none() {
        w.push(
            "JᵀJ is singular at the solution: some combination of the parameters is not determined by these rows (no standard errors); drop one of the parameters that trade off".into(),
        );
        return w;
    }
    for k in (0..names.len()).filter(|&k| !pinned[k]) {
        if se[k].is_nan() || se[k] > values[k].abs() {
            w.push(format!(
                "{}: standard error {:.3e} exceeds the value {:.3e}: not determined by these rows (drop it or add rows that excite it)",
                names[k], se[k], values[k]
            ));
        }
    }
    if let Some(c) = cov {
        for a in (0..names.len()).filter(|&k| !pinned[k]) {
            for b in (a + 1..names.len()).filter(|&k| !pinned[k]) {
                let rho = c[(a, b)] / (c[(a, a)] * c[(b, b)]).sqrt();
                if rho.abs() > MAX_CORRELATION {
                    w.push(format!(
                        "{} and {} correlate at {rho:.3}: the rows do not tell them apart",
                        names[a], names[b]
                    ));
                }
            }
        }
    }
    w
}

/// Evaluates a parameter set on both subsets.
pub fn evaluate(pred: &Predictor, robot: &Robot, input: &InputModel, spec: &FitSpec) -> Result<SubsetErrors> {
    let tr = pred.predict(robot, input, &spec.train)?;
    let te = pred.predict(robot, input, &spec.test)?;
    let mtr: Vec<&Marker> = spec.train.iter().map(|&r| &pred.markers[r]).collect();
    let mte: Vec<&Marker> = spec.test.iter().map(|&r| &pred.markers[r]).collect();
    let reg = kabsch(&tr.iter().map(|p| p.tip).collect::<Vec<_>>(), &mtr.iter().map(|m| m.tip).collect::<Vec<_>>());
    let id = Rigid::identity();
    // The test rows are judged with the training rows' mounting roll (not one of their own).
    let (train_raw, train_registered) = (errors(&tr, &mtr, &id, None), errors(&tr, &mtr, &reg, None));
    Ok(SubsetErrors {
        test_raw: errors(&te, &mte, &id, train_raw.roll_mount_deg),
        test_registered: errors(&te, &mte, &reg, train_registered.roll_mount_deg),
        train_raw,
        train_registered,
        registration_angle_deg: reg.angle_deg(),
        registration_translation_mm: reg.translation.map(to_mm).into(),
        registration: reg,
    })
}

/// The least-squares problem of a calibration: training residuals in mm for scaled parameters.
struct Calibration<'p, 'a> {
    pred: &'p Predictor<'a>,
    spec: &'p FitSpec,
    robot: &'p Robot,
    input: &'p InputModel,
    nominal: Vec<f64>,
    x: DVector<f64>,
    evaluations: RefCell<usize>,
    /// Why the last failed evaluation failed, and at which values (reported if the solution's
    /// does).
    failure: RefCell<Option<String>>,
}

impl Calibration<'_, '_> {
    fn residuals_at(&self, x: &DVector<f64>) -> Option<DVector<f64>> {
        *self.evaluations.borrow_mut() += 1;
        let values: Vec<f64> =
            self.spec.params.iter().zip(x.iter()).zip(&self.nominal).map(|((p, u), v0)| p.value(*u, *v0).0).collect();
        let keep = |e: MeasurementError| {
            let at: Vec<String> = self
                .spec
                .params
                .iter()
                .zip(&values)
                .map(|(p, v)| format!("{} = {v:.4e}", p.name(self.robot)))
                .collect();
            let why = match e {
                MeasurementError::Fit { reason } => reason,
                other => other.to_string(),
            };
            *self.failure.borrow_mut() = Some(format!("{why} (at {})", at.join(", ")));
        };
        let (robot, input) = apply(&self.spec.params, &values, self.robot, self.input).map_err(keep).ok()?;
        let p = self.pred.predict(&robot, &input, &self.spec.train).map_err(keep).ok()?;
        let meas: Vec<_> = self.spec.train.iter().map(|&r| self.pred.markers[r].tip).collect();
        let reg = if self.spec.register {
            kabsch(&p.iter().map(|q| q.tip).collect::<Vec<_>>(), &meas)
        } else {
            Rigid::identity()
        };
        let mut r: Vec<f64> = Vec::with_capacity(5 * p.len());
        for (q, m) in p.iter().zip(&meas) {
            let d = (reg.apply(&q.tip) - m).map(to_mm);
            r.extend([d.x, d.y, d.z]);
        }
        let w = self.spec.orientation_weight;
        if w > 0.0 {
            let rows: Vec<RowError> =
                p.iter().zip(&self.spec.train).map(|(q, &k)| q.error(&self.pred.markers[k], &reg)).collect();
            let mount = super::errors::summarize(&rows, None).roll_mount_deg;
            for e in &rows {
                if let Some(t) = e.tangent_deg {
                    r.push(w * t);
                }
                if let (Some(roll), Some(mu)) = (e.roll_deg, mount) {
                    r.push(w * wrap_deg(roll - mu));
                }
            }
        }
        let r = DVector::from_vec(r);
        Some(r)
    }
}

impl LeastSquaresProblem<f64, Dyn, Dyn> for Calibration<'_, '_> {
    type ResidualStorage = Owned<f64, Dyn>;
    type JacobianStorage = Owned<f64, Dyn, Dyn>;
    type ParameterStorage = Owned<f64, Dyn>;

    fn set_params(&mut self, x: &DVector<f64>) {
        self.x = x.clone();
    }

    fn params(&self) -> DVector<f64> {
        self.x.clone()
    }

    fn residuals(&self) -> Option<DVector<f64>> {
        self.residuals_at(&self.x)
    }

    fn jacobian(&self) -> Option<DMatrix<f64>> {
        // Central differences in the free variables.
        let h = 1e-5;
        let r0 = self.residuals_at(&self.x)?;
        let mut j = DMatrix::zeros(r0.len(), self.x.len());
        for c in 0..self.x.len() {
            let (mut xp, mut xm) = (self.x.clone(), self.x.clone());
            xp[c] += h;
            xm[c] -= h;
            let d = (self.residuals_at(&xp)? - self.residuals_at(&xm)?) / (2.0 * h);
            j.set_column(c, &d);
        }
        Some(j)
    }
}

/// Levenberg–Marquardt's termination in words.
fn termination_text(t: &levenberg_marquardt::TerminationReason) -> String {
    use levenberg_marquardt::TerminationReason::*;
    match t {
        Converged { ftol: true, xtol: true } => {
            "converged (relative reduction of the residual and of the step below tolerance)".into()
        }
        Converged { ftol: true, .. } => "converged (relative reduction of the residual below tolerance)".into(),
        Converged { .. } => "converged (relative change of the parameters below tolerance)".into(),
        ResidualsZero => "converged (residuals are zero)".into(),
        Orthogonal => "converged (residuals orthogonal to the Jacobian's columns)".into(),
        LostPatience => "stopped: evaluation budget used up before convergence".into(),
        NoImprovementPossible(why) => format!("stopped: no further improvement possible ({why})"),
        Numerical(why) => format!("stopped: numerical problem ({why})"),
        User(why) => format!("stopped: a residual evaluation failed ({why})"),
        NoParameters => "nothing to fit".into(),
        NoResiduals => "no residuals".into(),
        WrongDimensions(why) => format!("wrong dimensions ({why})"),
    }
}

/// Refuses a fit with more unknowns (parameters, the registration's 6, the roll mount's 1) than
/// residuals (3 per training row, and with an orientation weight one per measured tangent and
/// roll): its parameters would not be determined by the data.
fn underdetermined(robot: &Robot, markers: &[Marker], spec: &FitSpec) -> Result<()> {
    let rows = spec.train.iter().filter_map(|&r| markers.get(r));
    let (mut tangents, mut rolls) = (0, 0);
    for m in rows {
        tangents += usize::from(m.tangent.is_some());
        rolls += usize::from(m.roll_axis.is_some());
    }
    let weighted = spec.orientation_weight > 0.0;
    let residuals = 3 * spec.train.len() + if weighted { tangents + rolls } else { 0 };
    let registration = if spec.register { 6 } else { 0 };
    let mount = usize::from(weighted && rolls > 0);
    let unknowns = spec.params.len() + registration + mount;
    if unknowns > residuals {
        let mut parts = vec![format!("{} parameters ({})", spec.params.len(), {
            let names: Vec<String> = spec.params.iter().map(|p| p.name(robot)).collect();
            names.join(", ")
        })];
        if registration > 0 {
            parts.push("6 of the registration (--register)".into());
        }
        if mount > 0 {
            parts.push("1 roll mount".into());
        }
        let mut res = format!("{} training rows × 3 tip coordinates", spec.train.len());
        if weighted {
            res.push_str(&format!(" + {tangents} tangents + {rolls} rolls"));
        }
        return Err(MeasurementError::Fit {
            reason: format!(
                "underdetermined: {unknowns} unknowns ({}) but only {residuals} residuals ({res}); add training rows \
                 (--train) or fit fewer parameters",
                parts.join(" + ")
            ),
        });
    }
    Ok(())
}

/// Fits `spec.params` to the training rows and reports both subsets before and after.
pub fn fit(robot: &Robot, input: &InputModel, markers: &[Marker], spec: &FitSpec) -> Result<FitOutcome> {
    if spec.params.is_empty() {
        return Err(MeasurementError::Fit { reason: "no parameter to fit".into() });
    }
    let w = spec.orientation_weight;
    if !(w.is_finite() && w >= 0.0) {
        return Err(MeasurementError::Fit {
            reason: format!(
                "orientation weight (--orientation-weight) {w}: must be a finite number ≥ 0 [mm per degree]"
            ),
        });
    }
    for (k, p) in spec.params.iter().enumerate() {
        if spec.params[..k].contains(p) {
            return Err(MeasurementError::Parameter {
                param: p.name(robot),
                reason: "is given twice (each parameter is fitted once)".into(),
            });
        }
    }
    if spec.train.iter().any(|r| spec.test.contains(r)) {
        return Err(MeasurementError::Fit { reason: "training and test rows overlap".into() });
    }
    underdetermined(robot, markers, spec)?;
    let pred = Predictor::new(markers, spec.solver);
    let nominal: Vec<f64> = spec.params.iter().map(|p| p.get(robot, input)).collect();
    for (p, v) in spec.params.iter().zip(&nominal) {
        if let Some(reason) = p.inadmissible(*v) {
            return Err(MeasurementError::Parameter { param: p.name(robot), reason });
        }
        if let Param::CurvedLength(i) = *p {
            if robot.tubes()[i].straight_length <= 0.0 {
                return Err(MeasurementError::Parameter {
                    param: p.name(robot),
                    reason: "the tube is curved over its whole length: at a fixed total length its curve has nowhere to move".into(),
                });
            }
        }
    }
    if spec.params.contains(&Param::Poisson) && spec.params.contains(&Param::EffectiveRatio) {
        return Err(MeasurementError::Parameter {
            param: "nu, ratio".into(),
            reason: "both set EI/GJ of every tube: fit one of them".into(),
        });
    }
    let before = evaluate(&pred, robot, input, spec)?;
    let x0 = DVector::zeros(nominal.len());
    let problem = Calibration {
        pred: &pred,
        spec,
        robot,
        input,
        nominal: nominal.clone(),
        x: x0,
        evaluations: RefCell::new(0),
        failure: RefCell::new(None),
    };
    let (problem, report) = LevenbergMarquardt::new().with_patience(30).minimize(problem);
    let xs = problem.x.clone();
    let mapped: Vec<(f64, f64)> =
        spec.params.iter().zip(xs.iter()).zip(&nominal).map(|((p, u), v0)| p.value(*u, *v0)).collect();
    let fitted: Vec<f64> = mapped.iter().map(|m| m.0).collect();
    // Uncertainty: covariance s² (JᵀJ)⁻¹ in the free variables, mapped to the values by the
    // derivative of the map (delta method).
    let failed = |what: &str| {
        let why = problem.failure.borrow().as_ref().map(|w| format!(": {w}")).unwrap_or_default();
        MeasurementError::Fit { reason: format!("{what} failed at the solution{why}") }
    };
    let r = problem.residuals().ok_or_else(|| failed("residuals"))?;
    let j = problem.jacobian().ok_or_else(|| failed("the Jacobian"))?;
    let dof = (r.len() as f64 - xs.len() as f64 - if spec.register { 6.0 } else { 0.0 }).max(1.0);
    let s2 = r.norm_squared() / dof;
    // A parameter pinned at the edge of its admissible range (ν → 0 or 0.5, a positive quantity
    // → 0) has no sensitivity left: it is reported as such and left out of the covariance.
    let pinned: Vec<bool> = spec
        .params
        .iter()
        .zip(&mapped)
        .zip(&nominal)
        .map(|((p, (v, _)), v0)| match p {
            Param::Poisson => *v < 1e-6 || *v > 0.5 - 1e-6,
            Param::Curvature(_) | Param::Stiffness(_) | Param::EffectiveRatio | Param::CurvedLength(_) => {
                *v < 1e-6 * v0
            }
            // A play or drag limit driven to 0 (below 1e-9 rad or 1 nm; its map's slope vanishes there).
            Param::AlphaPlay(_) | Param::AlphaDrag(_) | Param::BetaPlay(_) => *v < 1e-9,
            _ => false,
        })
        .collect();
    let free: Vec<usize> = (0..xs.len()).filter(|&c| !pinned[c]).collect();
    let jf = DMatrix::from_fn(j.nrows(), free.len(), |r, c| j[(r, free[c])]);
    let cov_free = (jf.transpose() * &jf).try_inverse().map(|m| m * s2);
    let cov = cov_free.map(|cf| {
        let mut c = DMatrix::from_element(xs.len(), xs.len(), f64::NAN);
        for (a, &fa) in free.iter().enumerate() {
            for (b, &fb) in free.iter().enumerate() {
                c[(fa, fb)] = cf[(a, b)];
            }
        }
        c
    });
    let std_error: Vec<f64> = (0..xs.len())
        .map(|c| match &cov {
            Some(m) if !pinned[c] => m[(c, c)].max(0.0).sqrt() * mapped[c].1.abs(),
            _ => f64::NAN,
        })
        .collect();
    let names: Vec<String> = spec.params.iter().map(|p| p.name(robot)).collect();
    let mut warnings: Vec<String> = (0..xs.len())
        .filter(|&c| pinned[c])
        .map(|c| {
            format!(
                "{} = {:.3e} is pinned at the edge of its admissible range: the rows push it beyond (for ν: fit the effective `ratio` to see where)",
                names[c], fitted[c]
            )
        })
        .collect();
    warnings.extend(identifiability(&names, &fitted, &std_error, cov.as_ref(), &pinned));
    let (robot_fit, input_fit) = apply(&spec.params, &fitted, robot, input)?;
    let after = evaluate(&pred, &robot_fit, &input_fit, spec)?;
    let evaluations = *problem.evaluations.borrow();
    Ok(FitOutcome {
        names,
        warnings,
        nominal,
        fitted,
        std_error,
        robot: robot_fit,
        input: input_fit,
        before,
        after,
        termination: termination_text(&report.termination),
        evaluations,
    })
}

#[cfg(test)]
mod tests {
    use super::Param;
    use std::f64::consts::FRAC_PI_4;

    /// Every map starts at its nominal value, and ν, stiffness and curvature stay admissible for
    /// any free variable.
    #[test]
    fn admissible_maps_start_at_nominal_and_stay_in_range() {
        let all =
            [Param::Poisson, Param::Stiffness(0), Param::Curvature(0), Param::EffectiveRatio, Param::AlphaOffset(0)];
        for p in all {
            let v0 = if p == Param::Poisson { 0.3 } else { 2.5 };
            assert!((p.value(0.0, v0).0 - v0).abs() < 1e-15, "{p:?}");
            // The derivative is the map's slope.
            let (h, (_, d)) = (1e-6, p.value(0.3, v0));
            let fd = (p.value(0.3 + h, v0).0 - p.value(0.3 - h, v0).0) / (2.0 * h);
            assert!((fd - d).abs() < 1e-6 * d.abs().max(1.0), "{p:?}: {fd} vs {d}");
        }
        for u in [-30.0, -5.0, 0.0, 5.0, 30.0] {
            let nu = Param::Poisson.value(u, 0.3).0;
            assert!((0.0..0.5).contains(&nu), "ν = {nu} at u = {u}");
            assert!(Param::Stiffness(0).value(u, 0.2).0 > 0.0 && Param::Curvature(0).value(u, 4.0).0 > 0.0);
        }
        assert!(Param::Poisson.inadmissible(-0.3).is_some() && Param::Curvature(0).inadmissible(0.0).is_some());
        // Plays and drag limits stay in [0, h_max) for any step, start at their nominal (or at a
        // small positive value from 0), and the derivative is the map's slope.
        for (p, h_max) in
            [(Param::AlphaPlay(0), FRAC_PI_4), (Param::AlphaDrag(0), FRAC_PI_4), (Param::BetaPlay(0), 5e-3)]
        {
            assert!((p.value(0.0, 0.1 * h_max).0 - 0.1 * h_max).abs() < 1e-15 && p.value(0.0, 0.0).0 > 0.0);
            for u in [-1e6, -30.0, -1.0, 0.0, 0.7, 30.0, 1e6] {
                let (v, d) = p.value(u, 0.0);
                assert!((0.0..h_max).contains(&v), "{p:?}: {v} at u = {u}");
                let fd = (p.value(u + 1e-7, 0.0).0 - p.value(u - 1e-7, 0.0).0) / 2e-7;
                assert!((fd - d).abs() < 1e-6 * h_max, "{p:?} at {u}: {fd} vs {d}");
            }
        }
    }
}
