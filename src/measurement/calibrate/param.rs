//! The parameters a calibration can fit, their admissible ranges (as maps from the free
//! Levenberg–Marquardt variable), and how a set of values is applied to a robot and its input
//! model.

use crate::measurement::input_model::InputModel;
use crate::measurement::MeasurementError;
use cannula_core::{Robot, Tube};
use std::f64::consts::FRAC_PI_4;

type Result<T> = std::result::Result<T, MeasurementError>;

/// A fittable parameter.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Param {
    /// Precurvature κ of tube i [1/m].
    Curvature(usize),
    /// Bending stiffness EI of tube i (GJ follows with the tube's EI/GJ ratio) [N·m²].
    Stiffness(usize),
    /// Curved length of tube i at a fixed total length (the straight part gives what the curve
    /// takes: where the shape-set curve starts) \[m\], kept in (0, total length).
    CurvedLength(usize),
    /// Poisson's ratio ν of every tube (EI/GJ = 1 + ν), kept in its physical range (0, 0.5).
    Poisson,
    /// The *effective* ratio EI/GJ of every tube, any positive value (asked for explicitly:
    /// `ratio`; a value below 1 or above 1.5 is no Poisson's ratio of an isotropic tube).
    EffectiveRatio,
    /// Zero offset of α_i \[rad\].
    AlphaOffset(usize),
    /// Direction-dependent lag of α_i \[rad\].
    AlphaLag(usize),
    /// Direction-dependent lag of β_i \[m\].
    BetaLag(usize),
    /// Play (backlash half-width) of α_i \[rad\], kept in [0, 45°).
    AlphaPlay(usize),
    /// Play of β_i \[m\], kept in [0, 5 mm).
    BetaPlay(usize),
    /// Drag limit of tube i by its inner neighbour's relative rotation \[rad\], kept in [0, 45°)
    /// (not the innermost tube).
    AlphaDrag(usize),
    /// Axial drag limit of tube i by its inner neighbour's relative translation \[m\], kept in
    /// [0, 5 mm) (not the innermost tube).
    BetaDrag(usize),
    /// Bending precurvature |(u*_x, u*_y)| at knot k of tube i's curvature table [1/m] (its
    /// direction and u*_z kept).
    KnotCurvature(usize, usize),
    /// Latency of the measured tips behind the commands \[s\], kept in [0, 1 s) (needs the
    /// rows' times).
    Latency,
    /// Onset width of tube i's curve (the smoothed ends of its precurvature) \[m\], kept in
    /// [0, 20 mm) (and at most half the curve: the robot refuses more).
    OnsetWidth(usize),
}

/// Largest onset width a fit may reach \[m\].
const MAX_ONSET_WIDTH: f64 = 20e-3;

/// Largest latency a fit may reach \[s\].
const MAX_LATENCY: f64 = 1.0;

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
        if s == "latency" {
            return Ok(Param::Latency);
        }
        let (kind, tube) = s.split_once(':').ok_or_else(|| bad(format!("{s:?}: expected nu or kind:tube")))?;
        // knot:<tube>:<k>: the tube name, then the knot's index.
        let (tube, knot) = match (kind, tube.rsplit_once(':')) {
            ("knot", Some((t, k))) => {
                (t, Some(k.parse::<usize>().map_err(|_| bad(format!("{s:?}: the knot index {k:?} is no number")))?))
            }
            ("knot", None) => return Err(bad(format!("{s:?}: expected knot:<tube>:<index>"))),
            _ => (tube, None),
        };
        let i = robot
            .tubes()
            .iter()
            .position(|t| t.name == tube)
            .ok_or_else(|| bad(format!("{s:?}: no tube named {tube:?}")))?;
        let curve = &robot.tubes()[i].curve;
        let arc = *curve == cannula_core::Curve::Arc;
        Ok(match kind {
            "kappa" if !arc => {
                return Err(bad(format!("{s:?}: tube {tube:?} has a curvature_table: fit its knots (knot:{tube}:<index>)")))
            }
            "knot" => {
                let k = knot.unwrap_or_default();
                let cannula_core::Curve::Table(t) = curve else {
                    return Err(bad(format!("{s:?}: tube {tube:?} has no curvature_table (fit kappa:{tube})")));
                };
                match t.values().get(k) {
                    None => return Err(bad(format!("{s:?}: the table has {} knots (0 … {})", t.knots().len(), t.knots().len() - 1))),
                    Some(v) if v.xy().norm() == 0.0 => {
                        return Err(bad(format!("{s:?}: knot {k} has no bending precurvature, so no direction to scale")))
                    }
                    Some(_) => Param::KnotCurvature(i, k),
                }
            }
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
            "beta_drag" if i + 1 == robot.len() => {
                return Err(bad(format!("{s:?}: the innermost tube has no inner neighbour to drag it")))
            }
            "beta_drag" => Param::BetaDrag(i),
            "onset" => Param::OnsetWidth(i),
            k => {
                return Err(bad(format!(
                    "{s:?}: unknown kind {k:?} (kappa, knot, stiffness, curved_length, onset, offset, lag, beta_lag, play, beta_play, drag, beta_drag, or nu, ratio)"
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
            Param::BetaDrag(i) => format!("beta_drag:{} [m]", t(i)),
            Param::OnsetWidth(i) => format!("onset:{} [m]", t(i)),
            Param::KnotCurvature(i, k) => format!("knot:{}:{k} [1/m]", t(i)),
            Param::Latency => "latency [s]".into(),
        }
    }

    pub(super) fn get(&self, robot: &Robot, input: &InputModel) -> f64 {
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
            Param::BetaDrag(i) => input.beta_drag[i],
            Param::OnsetWidth(i) => t[i].onset_width,
            Param::Latency => input.latency,
            Param::KnotCurvature(i, k) => match &t[i].curve {
                cannula_core::Curve::Table(table) => table.values()[k].xy().norm(),
                cannula_core::Curve::Arc => f64::NAN,
            },
        }
    }

    /// The admissible range as a map from the free LM variable u (u = 0 at `nominal`):
    /// positive quantities as nominal·e^u, ν as 0.5/(1 + e^−u) ∈ (0, 0.5), input offsets and lags
    /// linearly on their typical scale. Returns (value, dvalue/du).
    pub(super) fn value(&self, u: f64, nominal: f64) -> (f64, f64) {
        match *self {
            Param::Curvature(_)
            | Param::KnotCurvature(..)
            | Param::Stiffness(_)
            | Param::EffectiveRatio
            | Param::CurvedLength(_) => {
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
            Param::AlphaPlay(_)
            | Param::BetaPlay(_)
            | Param::AlphaDrag(_)
            | Param::BetaDrag(_)
            | Param::OnsetWidth(_)
            | Param::Latency => {
                let (h_max, small) = match self {
                    Param::BetaPlay(_) | Param::BetaDrag(_) => (5e-3, 1e-7),
                    Param::OnsetWidth(_) => (MAX_ONSET_WIDTH, 1e-5),
                    Param::Latency => (MAX_LATENCY, 1e-3),
                    _ => (FRAC_PI_4, 1e-5),
                };
                let h0 = nominal.clamp(small, 0.5 * h_max);
                let w = (h0 / (h_max - h0)).sqrt() + u;
                let q = w * w;
                (h_max * q / (1.0 + q), h_max * 2.0 * w / ((1.0 + q) * (1.0 + q)))
            }
        }
    }

    /// Why `nominal` cannot start a fit of this parameter in its admissible form, if it cannot.
    pub(super) fn inadmissible(&self, nominal: f64) -> Option<String> {
        match *self {
            Param::Curvature(_)
            | Param::KnotCurvature(..)
            | Param::Stiffness(_)
            | Param::EffectiveRatio
            | Param::CurvedLength(_)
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
            Param::BetaDrag(i) => inp.beta_drag[i] = v,
            Param::OnsetWidth(i) => tubes[i].onset_width = v,
            Param::Latency => inp.latency = v,
            Param::KnotCurvature(i, k) => {
                if let cannula_core::Curve::Table(t) = &tubes[i].curve {
                    let mut u = t.values().to_vec();
                    let xy = u[k].xy();
                    let scaled = xy * (v / xy.norm());
                    (u[k].x, u[k].y) = (scaled.x, scaled.y);
                    let table =
                        cannula_core::CurvatureTable::new(t.knots().to_vec(), u, t.interpolation()).map_err(|e| {
                            MeasurementError::Parameter {
                                param: format!("knot:{}:{k}", tubes[i].name),
                                reason: e.reason,
                            }
                        })?;
                    tubes[i].curve = cannula_core::Curve::Table(std::sync::Arc::new(table));
                }
            }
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
        for (p, h_max) in [
            (Param::AlphaPlay(0), FRAC_PI_4),
            (Param::AlphaDrag(0), FRAC_PI_4),
            (Param::BetaPlay(0), 5e-3),
            (Param::BetaDrag(0), 5e-3),
            (Param::OnsetWidth(0), 20e-3),
            (Param::Latency, 1.0),
        ] {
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
