//! `cannula reach`: the actuator values that put the scene's robot's tip at targets, on a stable
//! equilibrium with a stability margin, within the actuator limits, under the scene's loads
//! (`cannula_core::reach`). Targets and limits are given in mm and degrees; the answers are
//! printed as a table or JSON.

use super::loaded::Loaded;
use super::Format;
use crate::recording;
use crate::recording::reach::{Answer, ReachRun};
use anyhow::{bail, Context, Result};
use cannula_core::models::bending_torsion::StepChoice;
use cannula_core::models::loaded::{Loads, Sensitivities};
use cannula_core::reach::{Limits, PathStep, Reach, Reached, Target, Unreached};
use cannula_core::Configuration;
use nalgebra::Vector3;

/// Flags of `cannula reach`.
#[derive(clap::Args)]
pub struct ReachArgs {
    /// Scene file or embedded scene name.
    pub scene: String,
    /// A target tip position x,y,z [mm] in the plate frame (repeatable; default: the scene's
    /// `[targets]`).
    #[arg(long = "target-mm", value_name = "X,Y,Z", allow_hyphen_values = true)]
    pub target_mm: Vec<String>,
    /// A CSV of targets: header x_mm,y_mm,z_mm[,dir_x,dir_y,dir_z], one target per row [mm]
    /// (after any --target-mm).
    #[arg(long, value_name = "FILE")]
    pub targets: Option<std::path::PathBuf>,
    /// Follow the targets as a path on one stable branch from the scene's configuration (the
    /// robot's present state): stop at the first target that cannot be followed without
    /// leaving the branch or the margin
    /// (default for the scene's `[targets]`: its `path`, true for a polyline).
    #[arg(long)]
    pub path: bool,
    /// The tip direction x,y,z wanted at every target (normalised; default: position only).
    #[arg(long, value_name = "X,Y,Z", allow_hyphen_values = true)]
    pub direction: Option<String>,
    /// Weight of the direction: a 1° direction error costs as much as this many mm of position.
    #[arg(long, default_value_t = 1.0, allow_hyphen_values = true)]
    pub weight_mm_per_deg: f64,
    /// Smallest accepted stability margin (the smallest det of the Jacobi field matrix along the
    /// backbone: 1 at the tip, 0 at a fold), in [0, 1) (default: the scene's `targets.margin`,
    /// else 0.05).
    #[arg(long, allow_hyphen_values = true)]
    pub margin: Option<f64>,
    /// A tube's β stroke [mm] as TUBE=LO..HI (repeatable; default: from 1 mm short of pulling
    /// the tip behind the plate to the plate).
    #[arg(long = "stroke-mm", value_name = "TUBE=LO..HI")]
    pub stroke_mm: Vec<String>,
    /// With --path: at most K Levenberg–Marquardt steps per target (resolved-rate control: 1 is
    /// one Jacobian step per control tick; the tracking error is reported); default: converge at
    /// every target to 1e-10 m.
    #[arg(long, value_name = "K")]
    pub steps_per_target: Option<usize>,
    /// Tip accuracy of each solve [m]: the integrator (RK4, RK6 or RK8, the one with less work per
    /// pass) and its step are chosen for it at the scene's configurations (under its loads).
    #[arg(long, default_value_t = 1e-10, allow_hyphen_values = true)]
    pub accuracy_m: f64,
    /// Output format (table or json).
    #[arg(long, value_enum, default_value_t = Format::Table)]
    pub format: Format,
    /// Also write a recording of the answers (.rrd): the robot at each, the targets, the tip →
    /// target segments, the tracking error and the margin on the `target` timeline.
    #[arg(short, long, value_name = "FILE.rrd")]
    pub output: Option<std::path::PathBuf>,
}

/// Default smallest margin.
const MARGIN: f64 = 0.05;

/// Three finite numbers "x,y,z" of flag `flag` in `unit`.
fn vector(text: &str, flag: &str, unit: &str) -> Result<Vector3<f64>> {
    let parts: Vec<&str> = text.split(',').map(str::trim).collect();
    if parts.len() != 3 {
        bail!("{flag} = {text:?}: expected three numbers x,y,z [{unit}]");
    }
    let mut v = Vector3::zeros();
    for (k, p) in parts.iter().enumerate() {
        let x: f64 = p.parse().with_context(|| format!("{flag} = {text:?}: {p:?} is not a number [{unit}]"))?;
        if !x.is_finite() {
            bail!("{flag} = {text:?}: {} = {x} {unit}: must be finite", ["x", "y", "z"][k]);
        }
        v[k] = x;
    }
    Ok(v)
}

/// The limits of the robot with the strokes of `--stroke-mm`.
fn limits(l: &Loaded, strokes: &[String]) -> Result<Limits> {
    let robot = &l.scene.robot;
    let mut lim = Limits::of(robot);
    for s in strokes {
        let (name, range) = s.split_once('=').with_context(|| format!("--stroke-mm = {s:?}: expected TUBE=LO..HI"))?;
        let i = robot
            .tubes()
            .iter()
            .position(|t| t.name == name.trim())
            .with_context(|| format!("--stroke-mm = {s:?}: no tube {name:?} in {}", l.origin))?;
        let (lo, hi) = range.split_once("..").with_context(|| format!("--stroke-mm = {s:?}: expected LO..HI [mm]"))?;
        let num = |t: &str| -> Result<f64> {
            let v: f64 =
                t.trim().parse().with_context(|| format!("--stroke-mm = {s:?}: {t:?} is not a number [mm]"))?;
            if !v.is_finite() {
                bail!("--stroke-mm = {s:?}: {v} mm must be finite");
            }
            Ok(v * 1e-3)
        };
        lim.beta[i] = (num(lo)?, num(hi)?);
    }
    lim.validate(robot)
        .map_err(|e| anyhow::anyhow!("{}: {}", l.origin, crate::scene::SceneError::from_core(e, "--stroke-mm")))?;
    Ok(lim)
}

/// Runs `cannula reach`.
pub fn exec(l: &Loaded, a: &ReachArgs, max_file_mib: u64) -> Result<()> {
    let from_scene = a.target_mm.is_empty() && a.targets.is_none();
    let scene_targets = l.scene.targets.as_ref().filter(|_| from_scene);
    if from_scene && scene_targets.is_none() {
        bail!("{}: no targets: give --target-mm X,Y,Z, --targets FILE.csv or a [targets] section", l.origin);
    }
    let margin = a.margin.or(scene_targets.and_then(|t| t.margin)).unwrap_or(MARGIN);
    if !(margin.is_finite() && (0.0..1.0).contains(&margin)) {
        bail!("--margin = {margin}: must lie in [0, 1)");
    }
    if !(a.weight_mm_per_deg.is_finite() && a.weight_mm_per_deg >= 0.0) {
        bail!("--weight-mm-per-deg = {}: must be finite and ≥ 0", a.weight_mm_per_deg);
    }
    let direction = a.direction.as_deref().map(|d| vector(d, "--direction", "1")).transpose()?;
    if direction.is_some_and(|d| d.norm() < 1e-12) {
        bail!("--direction = {:?}: must not be zero", a.direction.as_deref().unwrap_or_default());
    }
    let weight = a.weight_mm_per_deg * 1e-3 / 1f64.to_radians();
    let mut targets: Vec<Target> = a
        .target_mm
        .iter()
        .map(|t| Ok(Target { position: vector(t, "--target-mm", "mm")? * 1e-3, direction, weight }))
        .collect::<Result<_>>()?;
    let mut names: Vec<String> = a.target_mm.clone();
    if let Some(file) = &a.targets {
        for (k, (p, d)) in super::targets::read(file, max_file_mib)?.into_iter().enumerate() {
            targets.push(Target { position: p, direction: d.or(direction), weight });
            names.push(format!("{} target {}", file.display(), k + 1));
        }
    }
    if let Some(t) = scene_targets {
        for (k, target) in t.targets.iter().enumerate() {
            // The scene's direction and weight where it gives one, else --direction's.
            let own = target.direction.is_some();
            targets.push(if own { target.clone() } else { Target { direction, weight, ..target.clone() } });
            names.push(format!("[targets] target {k}"));
        }
    }
    let times = scene_targets.and_then(|t| t.times.clone());
    let followed = a.path || scene_targets.is_some_and(|t| t.path);
    let lim = limits(l, &a.stroke_mm)?;
    let robot = &l.scene.robot;
    let loads = l.scene.loads.clone().unwrap_or_else(|| Loads::none(robot.len()));
    let finest = crate::study::min_accuracy(robot);
    if !(a.accuracy_m.is_finite() && a.accuracy_m >= finest) {
        bail!("--accuracy-m = {}: must be a finite number ≥ {finest:.1e} m for this robot", a.accuracy_m);
    }
    let output = match &a.output {
        Some(p) => {
            l.check_outputs(&[("--output", Some(p))])?;
            let mut inputs = Vec::new();
            if let Some(f) = &a.targets {
                inputs.push(super::files::Named { what: "the target file (--targets)", path: f });
            }
            super::files::distinct(&inputs, &[super::files::Named { what: "--output", path: p }])?;
            Some(super::files::Output::new(p)?)
        }
        None => None,
    };
    let cfgs = l.scene.actuation.configurations();
    let choice = Reach::step_for(l.scene.options.shooting(), robot, &cfgs, &loads, a.accuracy_m)?;
    if !choice.reached {
        bail!(
            "--accuracy-m = {}: not reached with steps ≥ 10 µm (estimated {:.1e} m)",
            a.accuracy_m,
            choice.estimated_error
        );
    }
    if a.steps_per_target == Some(0) {
        bail!("--steps-per-target = 0: must be at least 1");
    }
    let mut reach = Reach { margin, path_steps: a.steps_per_target, ..Reach::default() }.with_solver(choice.solver);
    if !loads.is_zero() {
        // The recording draws the reached tip's compliance under the scene's loads.
        reach.solver = reach.solver.returning(Sensitivities::Full);
    }
    let time = |k: usize| times.as_ref().and_then(|t| t.get(k).copied());
    let (answers, failure, fold) = if followed {
        path(l, (&reach, &choice), (&lim, &loads), &targets, a.format)?
    } else {
        let mut answers = Vec::with_capacity(targets.len());
        for (k, t) in targets.iter().enumerate() {
            let r = reach.solve(robot, &lim, &loads, t).with_context(|| format!("target {k} ({})", names[k]))?;
            answers.push(r);
        }
        let unreached = answers.iter().filter(|r| r.unreached.is_some()).count();
        let text = match a.format {
            Format::Json => json(l, &choice, &targets, &answers)?,
            _ => table(l, &targets, &answers),
        };
        super::stdout::emit(&text)?;
        if unreached > 0 {
            eprintln!("{unreached} of {} targets not reached (the closest stable tips are reported)", answers.len());
        }
        let answers = targets.iter().zip(answers).map(|(t, reached)| Answer {
            target: t.position,
            reached,
            time: None,
            unloaded: None,
        });
        (answers.collect(), None, None)
    };
    let Some(out) = output else { return Ok(()) };
    // Under loads, the unloaded shape at the same actuator values (Newton from the loaded tip
    // angles), drawn faded beside the loaded one as in a scene's recording.
    let unloaded = |a: &Answer| -> Option<cannula_core::Equilibrium> {
        l.scene.loads.as_ref()?;
        let prob = cannula_core::Problem::new(robot, &a.reached.configuration).ok()?;
        let e = reach.solver.shooting.solve_from(&prob, &a.reached.equilibrium.equilibrium.tip_angles);
        e.convergence.converged.then_some(e)
    };
    let finish = |k: usize, a: Answer| Answer { time: time(k), unloaded: unloaded(&a), ..a };
    let run = ReachRun {
        targets: targets.iter().map(|t| t.position).collect(),
        loads: l.scene.loads.clone(),
        answers: answers.into_iter().enumerate().map(|(k, a)| finish(k, a)).collect(),
        failure: failure.map(|(k, why, a)| (k, why, finish(k, a))),
        fold,
        path: followed,
    };
    let id = format!("cannula-{}-reach", l.scene.name);
    super::render::write_recording(out, id, |rec| recording::reach::build(rec, &l.scene, &run))?;
    Ok(())
}

/// A followed path for the recording: the answers, where it stopped, and the fold it met.
type Followed = (Vec<Answer>, Option<(usize, Unreached, Answer)>, Option<Reached>);

/// `--path`: the targets followed in order from the scene's configuration.
fn path(
    l: &Loaded,
    (reach, choice): (&Reach, &StepChoice),
    (lim, loads): (&Limits, &Loads),
    targets: &[Target],
    format: Format,
) -> Result<Followed> {
    let robot = &l.scene.robot;
    // The path begins where the robot is: the scene's (first) configuration.
    let here = l.scene.actuation.configurations().swap_remove(0);
    let first = reach.from_state(robot, lim, loads, &here, &targets[0]).context("the path's first target")?;
    let Some(first) = first else {
        bail!(
            "{}: the path starts at the scene's configuration (α = {:?} deg, β = {:?} mm), whose equilibrium is not stable with margin ≥ {} within the strokes",
            l.origin,
            actuators(&here).0,
            actuators(&here).1,
            reach.margin
        );
    };
    if first.unreached.is_some() && first.error > reach.path_tolerance {
        bail!(
            "the path's first target is not reached from the scene's configuration ({}: {:.3e} mm away)",
            status(&first),
            first.error * 1e3
        );
    }
    let rest: Vec<Vector3<f64>> = targets[1..].iter().map(|t| t.position).collect();
    let p = reach.follow(robot, lim, loads, &first, &rest)?;
    let mut rows: Vec<(Vector3<f64>, &Configuration, f64, f64)> =
        vec![(targets[0].position, &first.configuration, first.error, first.margin)];
    rows.extend(p.steps.iter().map(|s| (s.target, &s.configuration, s.error, s.margin)));
    let failure = p.failure.as_ref().map(|f| (f.step + 1, f.reason, f.closest.error, f.closest.margin));
    // The fold the path meets (with `margin`): its actuators, tip and margin.
    let fold = p.failure.as_ref().and_then(|f| f.fold.as_ref());
    let text = if format == Format::Json {
        let steps: Vec<serde_json::Value> = rows
            .iter()
            .map(|(t, c, e, m)| {
                let (alpha, beta) = actuators(c);
                serde_json::json!({
                    "target_mm": mm(t), "error_mm": e * 1e3, "margin": m, "alpha_deg": alpha, "beta_mm": beta,
                })
            })
            .collect();
        let fold_json = fold.map(|f| {
            let (alpha, beta) = actuators(&f.configuration);
            let tip = f.equilibrium.equilibrium.shape.tip_position();
            serde_json::json!({ "alpha_deg": alpha, "beta_mm": beta, "tip_mm": mm(&tip), "margin": f.margin })
        });
        let fail = failure.map(|(k, why, e, m)| {
            serde_json::json!({
                "target": k, "reason": why.name(), "closest_error_mm": e * 1e3, "closest_margin": m, "fold": fold_json,
            })
        });
        let doc = serde_json::json!({
            "scene": l.scene.name, "command": "reach --path", "solver": solver_json(choice), "followed": steps,
            "stopped": fail,
        });
        serde_json::to_string_pretty(&doc)? + "\n"
    } else {
        let mut s =
            format!("{:>5} {:>26} {:>11} {:>7}  α [deg] / β [mm]\n", "#", "target [mm]", "error [mm]", "margin");
        for (k, (t, c, e, m)) in rows.iter().enumerate() {
            s.push_str(&format!("{k:>5} {:>26} {:>11.3e} {m:>7.3}  {}\n", point_cell(t), e * 1e3, actuator_cell(c)));
        }
        if let Some((k, why, e, m)) = failure {
            s.push_str(&format!("stopped at target {k}: {} (closest {:.3e} mm, margin {m:.3})\n", why.name(), e * 1e3));
        }
        if let Some(f) = fold {
            let tip = f.equilibrium.equilibrium.shape.tip_position();
            s.push_str(&format!(
                "the fold ahead: {} at tip {} mm (margin {:.1e})\n",
                actuator_cell(&f.configuration),
                point_cell(&tip),
                f.margin
            ));
        }
        s
    };
    super::stdout::emit(&text)?;
    if let Some((k, why, ..)) = failure {
        eprintln!("the path stops at target {k} of {} ({}): {}", targets.len(), why.name(), why.meaning());
    }
    let answer = |target: Vector3<f64>, s: &PathStep| Answer {
        target,
        reached: Reached {
            configuration: s.configuration.clone(),
            equilibrium: s.equilibrium.clone(),
            error: s.error,
            direction_error: 0.0,
            margin: s.margin,
            unreached: None,
            iterations: 0,
            solves: 0,
            stalled: false,
        },
        time: None,
        unloaded: None,
    };
    let mut answers = vec![Answer { target: targets[0].position, reached: first.clone(), time: None, unloaded: None }];
    answers.extend(p.steps.iter().map(|s| answer(s.target, s)));
    let fold = p.failure.as_ref().and_then(|f| f.fold.clone());
    let failure = p.failure.map(|f| {
        let k = f.step + 1;
        (k, f.reason, Answer { target: targets[k].position, reached: f.closest, time: None, unloaded: None })
    });
    Ok((answers, failure, fold))
}

fn mm(v: &Vector3<f64>) -> [f64; 3] {
    [v.x * 1e3, v.y * 1e3, v.z * 1e3]
}

/// A point as a table cell "x, y, z" [mm].
fn point_cell(p: &Vector3<f64>) -> String {
    let [x, y, z] = mm(p);
    format!("{x:.3}, {y:.3}, {z:.3}")
}

/// A configuration as a table cell "[α… deg] / [β… mm]".
fn actuator_cell(c: &Configuration) -> String {
    let (alpha, beta) = actuators(c);
    let list = |v: Vec<f64>| v.iter().map(|x| format!("{x:.4}")).collect::<Vec<_>>().join(", ");
    format!("[{}] / [{}]", list(alpha), list(beta))
}

/// α [deg] and β [mm] of a configuration.
fn actuators(c: &Configuration) -> (Vec<f64>, Vec<f64>) {
    (c.alpha.iter().map(|a| a.to_degrees()).collect(), c.beta.iter().map(|b| b * 1e3).collect())
}

fn status(r: &Reached) -> &'static str {
    r.unreached.map_or("reached", |u| u.name())
}

fn table(l: &Loaded, targets: &[Target], answers: &[Reached]) -> String {
    let names: Vec<&str> = l.scene.robot.tubes().iter().map(|t| t.name.as_str()).collect();
    let mut s = format!(
        "{:>4} {:>26} {:>10} {:>11} {:>9} {:>7}  α [deg] / β [mm] ({})\n",
        "#",
        "target [mm]",
        "status",
        "error [mm]",
        "dir [deg]",
        "margin",
        names.join(", ")
    );
    for (k, (t, r)) in targets.iter().zip(answers).enumerate() {
        s.push_str(&format!(
            "{k:>4} {:>26} {:>10} {:>11.3e} {:>9.2e} {:>7.3}  {}\n",
            point_cell(&t.position),
            status(r),
            r.error * 1e3,
            r.direction_error.to_degrees(),
            r.margin,
            actuator_cell(&r.configuration)
        ));
    }
    s
}

/// The integrator and step every solve used, and the tip error estimated for that step.
fn solver_json(choice: &StepChoice) -> serde_json::Value {
    let s = &choice.solver;
    serde_json::json!({
        "integrator": s.integrator.name(), "step_mm": s.max_step * 1e3, "estimated_tip_error_m": choice.estimated_error,
    })
}

fn json(l: &Loaded, choice: &StepChoice, targets: &[Target], answers: &[Reached]) -> Result<String> {
    let rows: Vec<serde_json::Value> = targets
        .iter()
        .zip(answers)
        .map(|(t, r)| {
            let e = &r.equilibrium.equilibrium;
            let (alpha, beta) = actuators(&r.configuration);
            serde_json::json!({
                "target_mm": mm(&t.position),
                "direction": t.direction.map(|d| [d.x, d.y, d.z]),
                "status": status(r),
                "error_mm": r.error * 1e3,
                "direction_error_deg": r.direction_error.to_degrees(),
                "alpha_deg": alpha,
                "beta_mm": beta,
                "tip_mm": mm(&e.shape.tip_position()),
                "stable": e.stability.stable,
                "margin": r.margin,
                "converged": e.convergence.converged,
                "residual_rad": e.convergence.residual,
                "iterations": r.iterations,
                "solves": r.solves,
            })
        })
        .collect();
    let doc = serde_json::json!({ "scene": l.scene.name, "command": "reach", "solver": solver_json(choice), "targets": rows });
    Ok(serde_json::to_string_pretty(&doc)? + "\n")
}
