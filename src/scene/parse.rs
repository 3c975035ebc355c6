//! Scene text → a validated [`Scene`]. Every error names the key as written in the file, its
//! value in the key's unit, and the reason ([`SceneError`]).

use super::curvature_table::{self, FileReader};
use super::error::SceneError;
use super::file::{ActuationFile, LimitsFile, LoadsFile, MarkersFile, SceneFile, SweepFile, TubeFile};
use super::{Actuation, Limits, MarkerSource, Scene};
use crate::measurement::input_model::InputModel;
use crate::measurement::markers::RowSelection;
use crate::units::{from_deg, from_gpa, from_mm, from_per_mm, number, show, Unit, DEG, MM};
use cannula_core::models::loaded::{LoadedInput, Loads, NITINOL_DENSITY};
use cannula_core::sweep::{ramp, ramp_len};
use cannula_core::{Configuration, Curve, Geometry, Material, Robot, SolveOptions, StiffnessStep, Tube};

type Result<T> = std::result::Result<T, SceneError>;

/// `v` if it is finite and positive; else an error naming `key` (value shown in `unit`).
fn positive(key: &str, v: f64, unit: Unit) -> Result<f64> {
    if !v.is_finite() || v <= 0.0 {
        return Err(SceneError::field(key, Some(show(unit.to_si(v), unit)), "must be a positive number"));
    }
    Ok(v)
}

/// Parses and validates a scene from TOML text that names no files (an embedded scene).
pub fn parse(text: &str) -> Result<Scene> {
    parse_with(text, &|_| Err("an embedded scene cannot name files".to_string()))
}

/// Parses and validates a scene from TOML text; `read` reads the files it names (curvature
/// tables), relative to the scene.
pub fn parse_with(text: &str, read: &FileReader) -> Result<Scene> {
    let f: SceneFile =
        toml::from_str(text).map_err(|e| SceneError::Format { reason: e.to_string().trim_end().to_string() })?;
    let parameters = toml::from_str::<toml::Table>(text).map(|t| super::parameters::flatten(&t)).unwrap_or_default();
    let limits = limits(&f.limits)?;
    let robot = robot(&f.tubes, &limits, read)?;
    let loads = f.loads.as_ref().map(|l| loads(l, &robot, &limits)).transpose()?;
    let actuation = actuation(&f.actuation, &robot, &limits, loads.is_some())?;
    // A load sweep reaches its largest scale: the loads are bounded there, not only at scale 1.
    if let (Some(l), Actuation::Sweep { input: LoadedInput::LoadScale, values, .. }) = (&loads, &actuation) {
        let (at, key) = match (values.first(), values.iter().copied().fold(0.0_f64, |a, v| a.max(v.abs()))) {
            (Some(first), top) if first.abs() == top => (top * first.signum(), "actuation.sweep.from"),
            (_, top) => (top, "actuation.sweep.to"),
        };
        check_load_number(l, &robot, &limits, (at, Some(key)))?;
    }
    let loads = loads.map(|l| l.loads);
    if f.models.run.is_empty() {
        return Err(SceneError::field("models.run", None, "lists no model"));
    }
    let step = from_mm(positive("models.max_step_mm", f.models.max_step_mm, Unit::Mm)?);
    let longest = robot.tubes().iter().map(|t| t.length()).fold(0.0, f64::max);
    let nodes = longest / step;
    if nodes.is_nan() || nodes > limits.max_nodes_per_shape as f64 {
        return Err(SceneError::field(
            "models.max_step_mm",
            Some(show(step, Unit::Mm)),
            format!(
                "gives up to {nodes:.3e} nodes per backbone ({} long), more than limits.max_nodes_per_shape = {}; use a larger step or raise the limit in [limits]",
                show(longest, Unit::Mm),
                limits.max_nodes_per_shape
            ),
        ));
    }
    let options = SolveOptions { max_step: step, closed_form: f.models.closed_form, ..SolveOptions::default() };
    let markers = f.markers.as_ref().map(|m| markers(m, robot.len())).transpose()?;
    let frame_spacing = from_mm(positive("recording.frame_spacing_mm", f.recording.frame_spacing_mm, Unit::Mm)?);
    let targets =
        f.targets.as_ref().map(|t| super::targets::targets(t, limits.max_configurations, read)).transpose()?;
    Ok(Scene {
        name: f.name,
        description: f.description,
        arc_length_origin: f.arc_length_origin,
        robot,
        models: f.models.run,
        options,
        actuation,
        markers,
        loads,
        frame_spacing,
        recording_id: f.recording.recording_id,
        targets,
        limits,
        parameters,
    })
}

/// The `[limits]` section, each limit positive.
fn limits(l: &LimitsFile) -> Result<Limits> {
    let count = |key: &str, v: u64| -> Result<usize> {
        if v == 0 {
            return Err(SceneError::field(format!("limits.{key}"), Some("0".into()), "must be at least 1"));
        }
        Ok(usize::try_from(v).unwrap_or(usize::MAX))
    };
    Ok(Limits {
        max_configurations: count("max_configurations", l.max_configurations)?,
        max_nodes_per_shape: count("max_nodes_per_shape", l.max_nodes_per_shape)?,
        max_bending_turns: positive("limits.max_bending_turns", l.max_bending_turns, Unit::One)?,
        max_load_number: positive("limits.max_load_number", l.max_load_number, Unit::One)?,
        max_table_knots: count("max_table_knots", l.max_table_knots)?,
    })
}

/// The tubes, outermost first, with stiffnesses from the material or given directly.
fn robot(tubes: &[TubeFile], limits: &Limits, read: &FileReader) -> Result<Robot> {
    let mut out = Vec::new();
    for (i, t) in tubes.iter().enumerate() {
        let key = |k: &str| format!("tubes[{i}] ({}).{k}", t.name);
        let material = match (t.youngs_modulus_gpa, t.poisson_ratio) {
            (Some(e), Some(nu)) => Material {
                youngs_modulus: from_gpa(positive(&key("youngs_modulus_gpa"), e, Unit::Gpa)?),
                poisson_ratio: nu,
                shear_modulus: t
                    .shear_modulus_gpa
                    .map(|g| positive(&key("shear_modulus_gpa"), g, Unit::Gpa).map(from_gpa))
                    .transpose()?,
            },
            (None, _) if t.bending_stiffness_nm2.is_some() => {
                Material { youngs_modulus: 1.0, poisson_ratio: t.poisson_ratio.unwrap_or(0.3), shear_modulus: None }
            }
            _ => {
                return Err(SceneError::field(
                    key("youngs_modulus_gpa"),
                    None,
                    "give youngs_modulus_gpa and poisson_ratio, or bending_stiffness_nm2",
                ))
            }
        };
        if !(material.poisson_ratio > -1.0 && material.poisson_ratio < 0.5) {
            return Err(SceneError::field(
                key("poisson_ratio"),
                Some(material.poisson_ratio.to_string()),
                "must lie in (−1, 0.5)",
            ));
        }
        let mut tube = Tube::new(
            t.name.clone(),
            Geometry {
                outer_diameter: from_mm(t.outer_diameter_mm),
                inner_diameter: from_mm(t.inner_diameter_mm),
                straight_length: from_mm(t.straight_length_mm),
                curved_length: from_mm(t.curved_length_mm),
                precurvature: from_per_mm(t.curvature_per_mm.unwrap_or(0.0)),
            },
            material,
        );
        tube.precurvature_angle = from_deg(t.precurvature_angle_deg);
        tube.precurvature_torsion = from_per_mm(t.torsion_per_mm);
        tube.onset_width = from_mm(t.onset_width_mm);
        match (t.curvature_per_mm, &t.curvature_table) {
            (Some(_), None) => {}
            (None, None) => {
                return Err(SceneError::field(key("curvature_per_mm"), None, "missing (or give a curvature_table)"))
            }
            (Some(k), Some(_)) => {
                return Err(SceneError::field(
                    key("curvature_per_mm"),
                    Some(show(from_per_mm(k), Unit::PerMm)),
                    "give curvature_per_mm or curvature_table, not both",
                ))
            }
            (None, Some(table)) => {
                if t.torsion_per_mm != 0.0 {
                    return Err(SceneError::field(
                        key("torsion_per_mm"),
                        Some(show(from_per_mm(t.torsion_per_mm), Unit::PerMm)),
                        "belongs to an arc; a table gives u*_z in its z_per_mm column",
                    ));
                }
                let table = curvature_table::table(table, &key("curvature_table"), limits.max_table_knots, read)?;
                tube.curve = Curve::Table(std::sync::Arc::new(table));
                // The largest bending precurvature stands for the table in bounds and reports.
                tube.precurvature = tube.max_precurvature();
            }
        }
        if let Some(ei) = t.bending_stiffness_nm2 {
            tube.bending_stiffness = positive(&key("bending_stiffness_nm2"), ei, Unit::Nm2)?;
            tube.torsional_stiffness = ei / (1.0 + material.poisson_ratio);
        }
        if let Some(gj) = t.torsional_stiffness_nm2 {
            tube.torsional_stiffness = positive(&key("torsional_stiffness_nm2"), gj, Unit::Nm2)?;
        }
        tube.stiffness_steps = stiffness_steps(t, &material, &key)?;
        if t.bending_stiffness_nm2.is_none()
            && !(tube.bending_stiffness.is_finite() && tube.torsional_stiffness.is_finite())
        {
            return Err(SceneError::field(
                key("youngs_modulus_gpa"),
                t.youngs_modulus_gpa.map(|e| show(from_gpa(e), Unit::Gpa)),
                "gives a bending or torsional stiffness that is not a finite number",
            ));
        }
        let turns = (tube.precurvature * tube.curved_length).abs() / std::f64::consts::TAU;
        if turns > limits.max_bending_turns {
            return Err(SceneError::field(
                key("curvature_per_mm"),
                Some(show(tube.precurvature, Unit::PerMm)),
                format!(
                    "bends the {} curve through {turns:.3e} turns, more than limits.max_bending_turns = {}; raise the limit in [limits] if this is meant",
                    show(tube.curved_length, Unit::Mm),
                    limits.max_bending_turns
                ),
            ));
        }
        out.push(tube);
    }
    Robot::new(out).map_err(|e| SceneError::from_core(e, "actuation"))
}

/// A tube's `stiffness_steps` in SI: EI and GJ given, or from OD/ID with the tube's material
/// (only when the tube gives youngs_modulus_gpa). `key` names the tube's keys.
fn stiffness_steps(t: &TubeFile, material: &Material, key: &dyn Fn(&str) -> String) -> Result<Vec<StiffnessStep>> {
    let mut out = Vec::new();
    for (k, s) in t.stiffness_steps.iter().enumerate() {
        let key = |f: &str| key(&format!("stiffness_steps[{k}].{f}"));
        let (bending, torsional) = match (s.bending_stiffness_nm2, s.outer_diameter_mm) {
            (Some(ei), None) => {
                let ei = positive(&key("bending_stiffness_nm2"), ei, Unit::Nm2)?;
                let gj = match s.torsional_stiffness_nm2 {
                    Some(gj) => positive(&key("torsional_stiffness_nm2"), gj, Unit::Nm2)?,
                    None => ei / (1.0 + material.poisson_ratio),
                };
                (ei, gj)
            }
            (None, Some(od)) if t.youngs_modulus_gpa.is_some() => {
                let od = from_mm(positive(&key("outer_diameter_mm"), od, Unit::Mm)?);
                let id = from_mm(s.inner_diameter_mm.unwrap_or(0.0));
                if !(id >= 0.0 && id < od) || s.torsional_stiffness_nm2.is_some() {
                    return Err(SceneError::field(
                        key("inner_diameter_mm"),
                        s.inner_diameter_mm.map(|v| show(from_mm(v), Unit::Mm)),
                        "must be at least 0 and less than outer_diameter_mm (and GJ follows from them)",
                    ));
                }
                let g = Geometry { outer_diameter: od, inner_diameter: id, straight_length: 0.0, curved_length: 0.0, precurvature: 0.0 };
                let section = Tube::new("", g, *material);
                (section.bending_stiffness, section.torsional_stiffness)
            }
            _ => {
                return Err(SceneError::field(
                    key("from_mm"),
                    Some(show(from_mm(s.from_mm), Unit::Mm)),
                    "give bending_stiffness_nm2 (and optionally torsional_stiffness_nm2), or outer_diameter_mm and inner_diameter_mm with the tube's youngs_modulus_gpa",
                ))
            }
        };
        out.push(StiffnessStep { from: from_mm(s.from_mm), bending, torsional });
    }
    Ok(out)
}

/// A configuration from file values (degrees, mm), validated against the robot; `key` names it.
fn configuration(robot: &Robot, alpha_deg: &[f64], beta_mm: &[f64], key: &str) -> Result<Configuration> {
    let c = Configuration {
        alpha: alpha_deg.iter().map(|&a| from_deg(a)).collect(),
        beta: beta_mm.iter().map(|&b| from_mm(b)).collect(),
    };
    c.validate(robot).map_err(|e| SceneError::from_core(e, key))?;
    Ok(c)
}

/// The base configuration and the single / list / sweep actuation.
fn actuation(a: &ActuationFile, robot: &Robot, limits: &Limits, has_loads: bool) -> Result<Actuation> {
    let base = configuration(robot, &a.alpha_deg, &a.beta_mm, "actuation")?;
    match (&a.configurations, &a.sweep) {
        (Some(_), Some(_)) => {
            Err(SceneError::field("actuation", None, "give either configurations or sweep, not both"))
        }
        (Some(list), None) => {
            if list.is_empty() {
                return Err(SceneError::field("actuation.configurations", None, "is empty"));
            }
            if list.len() > limits.max_configurations {
                return Err(SceneError::field(
                    "actuation.configurations",
                    Some(format!("{} entries", list.len())),
                    format!(
                        "more than limits.max_configurations = {}; raise the limit in [limits]",
                        limits.max_configurations
                    ),
                ));
            }
            let mut out = Vec::new();
            for (k, c) in list.iter().enumerate() {
                let alpha = c.alpha_deg.as_deref().unwrap_or(&a.alpha_deg);
                let beta = c.beta_mm.as_deref().unwrap_or(&a.beta_mm);
                out.push(configuration(robot, alpha, beta, &format!("actuation.configurations[{k}]"))?);
            }
            Ok(Actuation::List(out))
        }
        (None, Some(s)) => sweep(s, base, robot, limits, has_loads),
        (None, None) => Ok(Actuation::Single(base)),
    }
}

/// A sweep of one input, every value validated. `input = "load"` (unit `scale`) multiplies every
/// load of `[loads]` by the swept value; it needs a `[loads]` section and no `tube`.
fn sweep(s: &SweepFile, base: Configuration, robot: &Robot, limits: &Limits, has_loads: bool) -> Result<Actuation> {
    let names: Vec<&str> = robot.tubes().iter().map(|t| t.name.as_str()).collect();
    let tube = || -> Result<usize> {
        let t = s.tube.as_deref().ok_or_else(|| {
            SceneError::field("actuation.sweep.tube", None, format!("is missing (tubes: {})", names.join(", ")))
        })?;
        names.iter().position(|&x| x == t).ok_or_else(|| {
            SceneError::field(
                "actuation.sweep.tube",
                Some(format!("{t:?}")),
                format!("no such tube (tubes: {})", names.join(", ")),
            )
        })
    };
    let (input, scale, unit) = match (s.input.as_str(), s.unit.as_str()) {
        ("alpha", "deg") => (LoadedInput::Alpha(tube()?), DEG, Unit::Deg),
        ("alpha", "rad") => (LoadedInput::Alpha(tube()?), 1.0, Unit::Rad),
        ("beta", "mm") => (LoadedInput::Beta(tube()?), MM, Unit::Mm),
        ("beta", "m") => (LoadedInput::Beta(tube()?), 1.0, Unit::M),
        ("load", "scale") => {
            if !has_loads {
                return Err(SceneError::field(
                    "actuation.sweep.input",
                    Some("\"load\"".into()),
                    "needs a [loads] section",
                ));
            }
            if let Some(t) = &s.tube {
                return Err(SceneError::field(
                    "actuation.sweep.tube",
                    Some(format!("{t:?}")),
                    "does not apply to a load sweep (it scales every load)",
                ));
            }
            (LoadedInput::LoadScale, 1.0, Unit::Scale)
        }
        ("alpha", u) | ("beta", u) | ("load", u) => {
            return Err(SceneError::field(
                "actuation.sweep.unit",
                Some(format!("{u:?}")),
                format!("does not fit input {:?} (alpha: deg|rad, beta: mm|m, load: scale)", s.input),
            ))
        }
        (i, _) => {
            return Err(SceneError::field(
                "actuation.sweep.input",
                Some(format!("{i:?}")),
                "is not alpha, beta or load",
            ))
        }
    };
    if !(s.step.is_finite() && s.step > 0.0 && s.from.is_finite() && s.to.is_finite()) {
        return Err(SceneError::field(
            "actuation.sweep.step",
            Some(s.step.to_string()),
            "from/to must be finite and step positive",
        ));
    }
    let (from, to, step) = (s.from * scale, s.to * scale, s.step * scale);
    let count = ramp_len(from, to, step, s.back);
    if count.is_nan() || count > limits.max_configurations as f64 {
        return Err(SceneError::field(
            "actuation.sweep.step",
            Some(format!("{} {}", number(s.step), s.unit)),
            format!(
                "gives {count:.3e} sweep values from {} to {} {}{}, more than limits.max_configurations = {}; use a larger step or raise the limit in [limits]",
                number(s.from),
                number(s.to),
                s.unit,
                if s.back { " and back" } else { "" },
                limits.max_configurations
            ),
        ));
    }
    let values: Vec<f64> = ramp(from, to, step, s.back);
    for &v in &values {
        input.configuration(&base, v).validate(robot).map_err(|e| {
            let why = SceneError::from_core(e, "actuation");
            SceneError::field(
                format!("actuation.sweep (value {} {})", number(v / scale), s.unit),
                None,
                why.to_string(),
            )
        })?;
    }
    let name = match &s.tube {
        Some(t) => format!("{}_{t}", s.input),
        None => s.input.clone(),
    };
    Ok(Actuation::Sweep { base, input, values, name, unit })
}

/// The `[markers]` section: file, columns, rows and the input model.
fn markers(m: &MarkersFile, n: usize) -> Result<MarkerSource> {
    let per_tube = |v: &Option<Vec<f64>>, key: &str, unit: Unit| -> Result<Vec<f64>> {
        match v {
            None => Ok(vec![0.0; n]),
            Some(v) if v.len() == n && v.iter().all(|x| x.is_finite()) => {
                Ok(v.iter().map(|&x| unit.to_si(x)).collect())
            }
            Some(v) => Err(SceneError::field(
                format!("markers.{key}"),
                Some(format!("{v:?}")),
                format!("needs {n} finite values"),
            )),
        }
    };
    let input = InputModel {
        alpha_offset: per_tube(&m.alpha_offset_deg, "alpha_offset_deg", Unit::Deg)?,
        alpha_lag: per_tube(&m.alpha_lag_deg, "alpha_lag_deg", Unit::Deg)?,
        beta_lag: per_tube(&m.beta_lag_mm, "beta_lag_mm", Unit::Mm)?,
        alpha_play: per_tube(&m.alpha_play_deg, "alpha_play_deg", Unit::Deg)?,
        beta_play: per_tube(&m.beta_play_mm, "beta_play_mm", Unit::Mm)?,
        alpha_drag: per_tube(&m.alpha_drag_deg, "alpha_drag_deg", Unit::Deg)?,
        beta_drag: per_tube(&m.beta_drag_mm, "beta_drag_mm", Unit::Mm)?,
        latency: match m.latency_s {
            None => 0.0,
            Some(t) if t > 0.0 && m.columns.time_s.is_none() => {
                return Err(SceneError::field(
                    "markers.latency_s",
                    Some(format!("{t} s")),
                    "needs the rows' times: map a time column ([markers.columns] time_s)",
                ))
            }
            Some(t) if t.is_finite() && t >= 0.0 => t,
            Some(t) => {
                return Err(SceneError::field(
                    "markers.latency_s",
                    Some(format!("{t} s")),
                    "must be a finite number ≥ 0",
                ))
            }
        },
    };
    for (key, written, v) in
        [("alpha_drag_deg", &m.alpha_drag_deg, &input.alpha_drag), ("beta_drag_mm", &m.beta_drag_mm, &input.beta_drag)]
    {
        if v.last().is_some_and(|d| *d != 0.0) {
            return Err(SceneError::field(
                format!("markers.{key}"),
                written.as_ref().map(|v| format!("{v:?}")),
                "the innermost tube has no inner neighbour to drag it: its entry must be 0",
            ));
        }
    }
    for (key, v, unit) in [
        ("alpha_play_deg", &input.alpha_play, Unit::Deg),
        ("beta_play_mm", &input.beta_play, Unit::Mm),
        ("alpha_drag_deg", &input.alpha_drag, Unit::Deg),
        ("beta_drag_mm", &input.beta_drag, Unit::Mm),
    ] {
        if let Some(x) = v.iter().find(|x| **x < 0.0) {
            return Err(SceneError::field(
                format!("markers.{key}"),
                Some(show(*x, unit)),
                "a play (backlash half-width) or drag limit cannot be negative",
            ));
        }
    }
    let selection = |key: &str, text: &Option<String>| -> Result<Option<RowSelection>> {
        text.as_deref()
            .map(RowSelection::parse)
            .transpose()
            .map_err(|r| SceneError::field(format!("markers.{key}"), text.clone(), r))
    };
    let registration_rows = selection("registration_rows", &m.registration_rows)?;
    let train_rows = selection("train_rows", &m.train_rows)?;
    let test_rows = selection("test_rows", &m.test_rows)?;
    selection("rows", &m.rows)?;
    let registration = m
        .registration
        .as_ref()
        .map(|r| -> Result<crate::measurement::registration::Rigid> {
            let three = |key: &str, v: &[f64], unit: Unit| -> Result<nalgebra::Vector3<f64>> {
                if v.len() == 3 && v.iter().all(|x| x.is_finite()) {
                    Ok(nalgebra::Vector3::new(unit.to_si(v[0]), unit.to_si(v[1]), unit.to_si(v[2])))
                } else {
                    Err(SceneError::field(
                        format!("markers.registration.{key}"),
                        Some(format!("{v:?}")),
                        "needs 3 finite values",
                    ))
                }
            };
            let rv = three("rotation_vector_deg", &r.rotation_vector_deg, Unit::One)?;
            let t = three("translation_mm", &r.translation_mm, Unit::Mm)?;
            Ok(crate::measurement::registration::Rigid::from_rotation_vector_deg(rv, t))
        })
        .transpose()?;
    Ok(MarkerSource {
        file: m.file.clone(),
        columns: m.columns.clone(),
        rows: m.rows.clone(),
        registration_rows,
        train_rows,
        test_rows,
        registration,
        input,
    })
}

/// Bounded work: a load that would fold the softest tube many times over is refused. The loads
/// are checked at `scale` times their value (a load sweep's largest scale, named by `via`).
fn check_load_number(
    ParsedLoads { loads, gravity: g }: &ParsedLoads,
    robot: &Robot,
    limits: &Limits,
    (scale, via): (f64, Option<&str>),
) -> Result<()> {
    let (ei, len) = robot
        .tubes()
        .iter()
        .map(|t| (t.bending_stiffness, t.length()))
        .fold((f64::INFINITY, 0.0_f64), |(e, l), (te, tl)| (e.min(te), l.max(tl)));
    let weight: f64 = loads.distributed.iter().map(|w| w.norm()).sum();
    for (key, unit, v, load_number) in [
        ("tip_force_n", Unit::N, loads.tip_force.norm(), loads.tip_force.norm() * len * len / ei),
        ("tip_moment_nm", Unit::Nm, loads.tip_moment.norm(), loads.tip_moment.norm() * len / ei),
        ("gravity_m_per_s2", Unit::MPerS2, *g, weight * len.powi(3) / ei),
    ] {
        let load_number = load_number * scale.abs();
        if load_number > limits.max_load_number {
            let scaled = via.map(|v| format!(" × {} ({v})", number(scale))).unwrap_or_default();
            return Err(SceneError::field(
                format!("loads.{key}"),
                Some(format!("|{}| = {}{scaled}", key, show(v, unit))),
                format!(
                    "is {load_number:.3e} in units of the softest tube's stiffness (F L²/EI, M L/EI or w L³/EI with L = {}), more than limits.max_load_number = {}; raise the limit in [limits] if this is meant",
                    show(len, Unit::Mm),
                    limits.max_load_number
                ),
            ));
        }
    }
    Ok(())
}

/// The loads of `[loads]` with the gravity they came from (its magnitude [m/s²], for messages).
struct ParsedLoads {
    loads: Loads,
    gravity: f64,
}

/// The `[loads]` section: three components per vector, finite; densities positive.
fn loads(l: &LoadsFile, robot: &Robot, limits: &Limits) -> Result<ParsedLoads> {
    let n = robot.len();
    let vector = |key: &str, v: &Option<Vec<f64>>, unit: Unit| -> Result<nalgebra::Vector3<f64>> {
        match v {
            None => Ok(nalgebra::Vector3::zeros()),
            Some(v) if v.len() == 3 && v.iter().all(|x| x.is_finite()) => {
                Ok(nalgebra::Vector3::new(unit.to_si(v[0]), unit.to_si(v[1]), unit.to_si(v[2])))
            }
            Some(v) => Err(SceneError::field(
                format!("loads.{key}"),
                Some(format!("{v:?}")),
                format!("needs 3 finite components x, y, z in {} (plate frame)", unit.symbol()),
            )),
        }
    };
    let density = match &l.density_kg_per_m3 {
        None => vec![NITINOL_DENSITY; n],
        Some(d) if d.len() == n && d.iter().all(|x| x.is_finite() && *x > 0.0) => d.clone(),
        Some(d) => {
            return Err(SceneError::field(
                "loads.density_kg_per_m3",
                Some(format!("{d:?}")),
                format!("needs {n} positive values (one per tube, kg/m³)"),
            ))
        }
    };
    let g = vector("gravity_m_per_s2", &l.gravity_m_per_s2, Unit::MPerS2)?;
    let loads = Loads {
        tip_force: vector("tip_force_n", &l.tip_force_n, Unit::N)?,
        tip_moment: vector("tip_moment_nm", &l.tip_moment_nm, Unit::Nm)?,
        distributed: Loads::weights(robot, &density, g),
    };
    let parsed = ParsedLoads { loads, gravity: g.norm() };
    check_load_number(&parsed, robot, limits, (1.0, None))?;
    Ok(parsed)
}
