//! A catalogue of problems with known answers, and the solvers they are run against.
//!
//! Every [`Case`] carries what is known about its answer independently of the code: a
//! closed-form tip (the circular arc, a straight line), a published number (`model.md`'s
//! cross-check), a limit (torsionally rigid tubes behave like the bending-only model), a
//! conservation law (the total torque Σ GJ_i ψ_i' vanishes with free tips), and counts of
//! equilibria. The test harness (`tests/catalogue.rs`) runs every case against every
//! [`Solver`] that applies, so a new model or solver gets the whole suite by adding one entry to
//! [`solvers`]. Tests, benchmarks and examples draw their robots from here.

use crate::equilibrium::Equilibrium;
use crate::models::bending_torsion::{ClosedForm, Problem, SearchRange, ShootingSolver};
use crate::models::loaded::{LoadedSolver, LoadedSweeper, Loads};
use crate::models::{bending_only, transmission, ModelKind, TRANSMISSION_STARTS};
use crate::robot::{
    Configuration, CurvatureTable, Curve, Geometry, Interpolation, Material, Robot, StiffnessStep, Tube,
};
use nalgebra::Vector3;

/// Nitinol with Young's modulus `e_gpa` [GPa] and Poisson's ratio `nu`.
pub fn nitinol(e_gpa: f64, nu: f64) -> Material {
    Material { youngs_modulus: e_gpa * 1e9, poisson_ratio: nu, shear_modulus: None }
}

fn robot(tubes: Vec<Tube>) -> Robot {
    Robot::new(tubes).unwrap_or_else(|e| unreachable!("catalogue robots are valid: {e}"))
}

/// `model.md`'s cross-check robot and configuration (outer first; α = (2, 0) rad).
pub fn cross_check() -> (Robot, Configuration) {
    let m = nitinol(60.0, 0.3);
    let outer = Tube::new(
        "outer",
        Geometry {
            outer_diameter: 1.6e-3,
            inner_diameter: 1.2e-3,
            straight_length: 0.020,
            curved_length: 0.125,
            precurvature: 5.0,
        },
        m,
    );
    let inner = Tube::new(
        "inner",
        Geometry {
            outer_diameter: 1.1e-3,
            inner_diameter: 0.8e-3,
            straight_length: 0.050,
            curved_length: 0.150,
            precurvature: 5.0,
        },
        m,
    );
    (robot(vec![outer, inner]), Configuration { alpha: vec![2.0, 0.0], beta: vec![-0.020, -0.050] })
}

/// `model.md`'s cross-check tip \[m\] (independent solver, 8 digits).
pub const CROSS_CHECK_TIP: [f64; 3] = [0.04309428, 0.00505343, 0.14131428];

/// The seed paper's Table I tubes (E = 58 GPa, ν = 0.33), outer curve starting at the plate and
/// the inner curve starting `inner_curve_start_mm` in front of it (10 mm: full overlap).
pub fn paper(inner_curve_start_mm: f64) -> (Robot, Configuration) {
    let m = nitinol(58.0, 0.33);
    let outer = Tube::new(
        "outer",
        Geometry {
            outer_diameter: 2.39e-3,
            inner_diameter: 2.01e-3,
            straight_length: 0.0935,
            curved_length: 0.0923,
            precurvature: 9.9,
        },
        m,
    );
    let inner = Tube::new(
        "inner",
        Geometry {
            outer_diameter: 1.60e-3,
            inner_diameter: 0.0,
            straight_length: 0.2185,
            curved_length: 0.085,
            precurvature: 13.8,
        },
        m,
    );
    let b2 = inner_curve_start_mm * 1e-3 - 0.2185;
    (robot(vec![outer, inner]), Configuration { alpha: vec![0.0, 0.0], beta: vec![-0.0935, b2] })
}

/// Two equal-material tubes curved over `len` \[m\] with transmissions `transmission` \[m\],
/// precurvature `kappa` [1/m].
pub fn pair(kappa: f64, len: f64, transmission: f64) -> (Robot, Configuration) {
    let m = nitinol(50.0, 0.33);
    let outer = Tube::new(
        "outer",
        Geometry {
            outer_diameter: 2.0e-3,
            inner_diameter: 1.6e-3,
            straight_length: transmission,
            curved_length: len,
            precurvature: kappa,
        },
        m,
    );
    let inner = Tube::new(
        "inner",
        Geometry {
            outer_diameter: 1.4e-3,
            inner_diameter: 1.0e-3,
            straight_length: transmission,
            curved_length: len,
            precurvature: kappa,
        },
        m,
    );
    (robot(vec![outer, inner]), Configuration { alpha: vec![0.0, 0.0], beta: vec![-transmission, -transmission] })
}

/// Three tubes with distinct curvatures and twists.
pub fn three_tube() -> (Robot, Configuration) {
    let m = nitinol(50.0, 0.33);
    let t1 = Tube::new(
        "outer",
        Geometry {
            outer_diameter: 2.0e-3,
            inner_diameter: 1.6e-3,
            straight_length: 0.100,
            curved_length: 0.050,
            precurvature: 10.0,
        },
        m,
    );
    let t2 = Tube::new(
        "middle",
        Geometry {
            outer_diameter: 1.4e-3,
            inner_diameter: 1.1e-3,
            straight_length: 0.150,
            curved_length: 0.060,
            precurvature: 12.5,
        },
        m,
    );
    let t3 = Tube::new(
        "inner",
        Geometry {
            outer_diameter: 0.9e-3,
            inner_diameter: 0.6e-3,
            straight_length: 0.200,
            curved_length: 0.070,
            precurvature: 16.7,
        },
        m,
    );
    (robot(vec![t1, t2, t3]), Configuration { alpha: vec![0.0, 1.5, 3.0], beta: vec![-0.100, -0.130, -0.150] })
}

/// [`three_tube`] with tubes none of which is a plain arc: a helical outer tube (u*_z = 6 /m)
/// whose transmission is 30 % softer beyond 60 mm (behind the plate), a middle tube with 8 mm
/// smoothed ends, laser-cut to 60 % EI and 50 % GJ from 170 mm on (in front of the plate), an
/// inner tube whose curvature follows a cubic table (growing and turning in the plane, u*_z
/// falling from 2 /m); actuators where no two section ends coincide (so every β derivative is
/// two-sided).
pub fn real_tubes() -> (Robot, Configuration) {
    let (r, cfg) = three_tube();
    let mut t = r.tubes().to_vec();
    t[0].precurvature_torsion = 6.0;
    let (ei, gj) = (t[0].bending_stiffness, t[0].torsional_stiffness);
    t[0].stiffness_steps = vec![StiffnessStep { from: 0.06, bending: 0.7 * ei, torsional: 0.7 * gj }];
    t[1].onset_width = 0.008;
    let (ei, gj) = (t[1].bending_stiffness, t[1].torsional_stiffness);
    t[1].stiffness_steps = vec![StiffnessStep { from: 0.17, bending: 0.6 * ei, torsional: 0.5 * gj }];
    let l = t[2].curved_length;
    let knots: Vec<f64> = (0..6).map(|k| l * k as f64 / 5.0).collect();
    let u = knots.iter().map(|&s| Vector3::new(8.0 + 120.0 * s + 900.0 * s * s, 30.0 * s, 2.0 - 20.0 * s)).collect();
    let table = CurvatureTable::new(knots, u, Interpolation::Cubic).expect("a valid table");
    t[2].curve = Curve::Table(std::sync::Arc::new(table));
    (robot(t), Configuration { beta: vec![-0.095, -0.128, -0.153], ..cfg })
}

/// `n` nested tubes (1 ≤ n ≤ 4), each 30 mm longer in its straight part than the one around
/// it, actuators at −100 mm, α_i = 0.9 i rad (the benchmarks' robots).
pub fn n_tubes(n: usize) -> (Robot, Configuration) {
    let m = nitinol(60.0, 0.3);
    let tubes = (0..n)
        .map(|i| {
            let od = 2.4e-3 - 0.5e-3 * i as f64;
            Tube::new(
                format!("t{i}"),
                Geometry {
                    outer_diameter: od,
                    inner_diameter: od - 0.3e-3,
                    straight_length: 0.10 + 0.03 * i as f64,
                    curved_length: 0.05,
                    precurvature: 8.0 + 3.0 * i as f64,
                },
                m,
            )
        })
        .collect();
    (robot(tubes), Configuration { alpha: (0..n).map(|i| 0.9 * i as f64).collect(), beta: vec![-0.10; n] })
}

/// `count` configurations of [`n_tubes`] along a seeded random walk in which every actuator
/// moves at every step: α_i by up to ±3°, β_i by up to ±1 mm, β_i kept within ±10 mm of
/// −100 mm and behind the actuator around it (the speed benchmarks' and tests' walk).
pub fn random_walk(n: usize, count: usize, seed: u64) -> (Robot, Vec<Configuration>) {
    let (robot, mut cfg) = n_tubes(n);
    let mut out = Vec::with_capacity(count);
    let mut draw = 0u64;
    let mut next = || {
        draw += 1;
        2.0 * crate::math::random::unit(seed, draw) - 1.0
    };
    for _ in 0..count {
        out.push(cfg.clone());
        for i in 0..n {
            cfg.alpha[i] += 3f64.to_radians() * next();
            let b = (cfg.beta[i] + 1e-3 * next()).clamp(-0.110, -0.090);
            cfg.beta[i] = if i > 0 { b.min(cfg.beta[i - 1]) } else { b };
        }
    }
    (robot, out)
}

/// One tube, 20 mm straight in front of the plate then a 100 mm arc of κ = 8 /m, turned by α.
pub fn single_tube(alpha: f64) -> (Robot, Configuration) {
    let t = Tube::new(
        "only",
        Geometry {
            outer_diameter: 1.0e-3,
            inner_diameter: 0.6e-3,
            straight_length: 0.05,
            curved_length: 0.10,
            precurvature: 8.0,
        },
        nitinol(50.0, 0.3),
    );
    (robot(vec![t]), Configuration { alpha: vec![alpha], beta: vec![-0.03] })
}

/// The exact tip of [`single_tube`]: 20 mm along z, then an arc of radius 1/κ about the axis
/// (cos α, sin α, 0) — p = l₀ e_z + (1 − cos κl)/κ (sin α, −cos α, 0) + sin(κl)/κ e_z \[m\].
pub fn single_tube_tip(alpha: f64) -> Vector3<f64> {
    let (l0, l, k): (f64, f64, f64) = (0.02, 0.10, 8.0);
    let d = Vector3::new(alpha.sin(), -alpha.cos(), 0.0);
    Vector3::new(0.0, 0.0, l0) + d * ((1.0 - (k * l).cos()) / k) + Vector3::z() * ((k * l).sin() / k)
}

/// `robot` with every torsional stiffness multiplied by `factor` (the rigid-torsion limit).
pub fn stiffer_in_torsion(robot_: &Robot, factor: f64) -> Robot {
    robot(
        robot_
            .tubes()
            .iter()
            .map(|t| Tube { torsional_stiffness: t.torsional_stiffness * factor, ..t.clone() })
            .collect(),
    )
}

/// `robot` with every precurvature set to 0.
pub fn straightened(robot_: &Robot) -> Robot {
    robot(robot_.tubes().iter().map(|t| Tube { precurvature: 0.0, ..t.clone() }).collect())
}

/// What is known about a case's answer.
#[derive(Debug, Clone, PartialEq)]
pub enum Known {
    /// The selected (stable, lowest-energy) equilibrium's tip \[m\] is within `tol` \[m\] for
    /// every solver of the listed models.
    Tip {
        /// Models the value holds for.
        models: &'static [ModelKind],
        /// The tip \[m\].
        tip: Vector3<f64>,
        /// Tolerance \[m\].
        tol: f64,
    },
    /// Every node of the backbone lies on the z axis within `tol` \[m\] (all models).
    Straight {
        /// Tolerance \[m\].
        tol: f64,
    },
    /// The tip equals the bending-only model's within `tol` \[m\] (torsionally rigid tubes).
    BendingOnlyLimit {
        /// Tolerance \[m\].
        tol: f64,
    },
    /// Σ GJ_i ψ_i' = 0 at every node, relative to Σ GJ_i |ψ_i'| (bending + torsion, free tips).
    TorqueBalance {
        /// Relative tolerance.
        tol: f64,
    },
    /// The bending-and-torsion model has exactly this many stable and unstable equilibria.
    Equilibria {
        /// Stable ones.
        stable: usize,
        /// Unstable ones.
        unstable: usize,
    },
}

/// A problem with known answers.
#[derive(Debug, Clone)]
pub struct Case {
    /// Short name (used in failure messages).
    pub name: &'static str,
    /// The robot.
    pub robot: Robot,
    /// The configuration.
    pub config: Configuration,
    /// What is known.
    pub known: Vec<Known>,
}

/// Every case of the catalogue.
pub fn cases() -> Vec<Case> {
    use Known::*;
    use ModelKind::*;
    let mut out = Vec::new();
    let (r, c) = cross_check();
    out.push(Case {
        name: "model.md cross-check",
        robot: r,
        config: c,
        known: vec![
            Tip { models: &[BendingTorsion], tip: Vector3::from(CROSS_CHECK_TIP), tol: 1e-7 },
            TorqueBalance { tol: 1e-9 },
            Equilibria { stable: 1, unstable: 0 },
        ],
    });
    for alpha in [0.0, 1.0, -2.5] {
        let (r, c) = single_tube(alpha);
        out.push(Case {
            name: "one tube: circular arc",
            robot: r,
            config: c,
            known: vec![
                Tip {
                    models: &[BendingOnly, TransmissionTorsion, BendingTorsion],
                    tip: single_tube_tip(alpha),
                    tol: 1e-10,
                },
                Equilibria { stable: 1, unstable: 0 },
            ],
        });
    }
    let (r, _) = three_tube();
    out.push(Case {
        name: "three straight tubes",
        robot: straightened(&r),
        config: Configuration { alpha: vec![0.3, 2.0, -1.0], beta: vec![-0.100, -0.130, -0.150] },
        known: vec![Straight { tol: 1e-12 }],
    });
    let (r, c) = paper(10.0);
    for da in [0.5, 2.0, 3.0] {
        out.push(Case {
            name: "paper robot, GJ × 1e9",
            robot: stiffer_in_torsion(&r, 1e9),
            config: Configuration { alpha: vec![0.0, da], ..c.clone() },
            known: vec![BendingOnlyLimit { tol: 1e-9 }],
        });
    }
    out.push(Case {
        name: "paper full overlap at Δα = π",
        robot: r,
        config: Configuration { alpha: vec![0.0, std::f64::consts::PI], ..c },
        known: vec![TorqueBalance { tol: 1e-9 }, Equilibria { stable: 2, unstable: 1 }],
    });
    let (r, c) = three_tube();
    out.push(Case { name: "three tubes", robot: r, config: c, known: vec![TorqueBalance { tol: 1e-9 }] });
    out
}

/// A model solved by one method: every equilibrium it finds for a configuration, shapes at
/// `step` \[m\].
pub struct Solver {
    /// Name (used in failure messages).
    pub name: &'static str,
    /// The model it solves.
    pub model: ModelKind,
    /// Whether it applies to a robot.
    pub applies: fn(&Robot) -> bool,
    /// Every equilibrium found.
    pub solve: fn(&Robot, &Configuration, f64) -> Vec<Equilibrium>,
}

/// Every solver of the core, one line each.
pub fn solvers() -> Vec<Solver> {
    fn any(_: &Robot) -> bool {
        true
    }
    vec![
        Solver {
            name: "bending-only (explicit)",
            model: ModelKind::BendingOnly,
            applies: any,
            solve: |r, c, h| bending_only::solve(r, c, h).into_iter().collect(),
        },
        Solver {
            name: "transmission torsion (minimisation)",
            model: ModelKind::TransmissionTorsion,
            applies: any,
            solve: |r, c, h| transmission::solve(r, c, h, TRANSMISSION_STARTS).unwrap_or_default(),
        },
        Solver {
            name: "bending + torsion (shooting, full search)",
            model: ModelKind::BendingTorsion,
            applies: any,
            solve: |r, c, h| match Problem::new(r, c) {
                Ok(p) => {
                    ShootingSolver { max_step: h, ..Default::default() }
                        .equilibria(&p, &SearchRange { per_turn: 24, ..Default::default() })
                        .0
                }
                Err(_) => Vec::new(),
            },
        },
        Solver {
            name: "bending + torsion (loaded model, no load)",
            model: ModelKind::BendingTorsion,
            applies: any,
            solve: |r, c, h| {
                let sweeper = LoadedSweeper {
                    solver: LoadedSolver::of(ShootingSolver { max_step: h, ..Default::default() }),
                    search: SearchRange { per_turn: 24, ..Default::default() },
                    ..LoadedSweeper::default()
                };
                let found = sweeper.equilibria(r, c, &Loads::none(r.len()), None).unwrap_or_default();
                found.into_iter().map(|l| l.equilibrium).collect()
            },
        },
        Solver {
            name: "bending + torsion (two-tube closed form)",
            model: ModelKind::BendingTorsion,
            applies: |r| r.len() == 2,
            solve: |r, c, h| ClosedForm::new(r, c).map(|t| t.equilibria(h)).unwrap_or_default(),
        },
    ]
}
