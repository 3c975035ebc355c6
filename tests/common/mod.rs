//! Shared test fixtures (robots and configurations from `model.md` and the seed paper).
#![allow(dead_code)]

use cannula::mechanics::{Configuration, Material, Robot, Tube};

pub fn nitinol(e_gpa: f64, nu: f64) -> Material {
    Material { youngs_modulus: e_gpa * 1e9, poisson_ratio: nu, shear_modulus: None }
}

/// The cross-check robot of `model.md` (outer first).
pub fn cross_check() -> (Robot, Configuration) {
    let m = nitinol(60.0, 0.3);
    let outer = Tube::from_material("outer", 1.6e-3, 1.2e-3, 0.020, 0.125, 5.0, m);
    let inner = Tube::from_material("inner", 1.1e-3, 0.8e-3, 0.050, 0.150, 5.0, m);
    (Robot::new(vec![outer, inner]).unwrap(), Configuration { alpha: vec![2.0, 0.0], beta: vec![-0.020, -0.050] })
}

/// The seed paper's Table I tubes (E = 58 GPa, ν = 0.33), full-overlap placement.
pub fn paper(inner_curve_start_mm: f64) -> (Robot, Configuration) {
    let m = nitinol(58.0, 0.33);
    let outer = Tube::from_material("outer", 2.39e-3, 2.01e-3, 0.0935, 0.0923, 9.9, m);
    let inner = Tube::from_material("inner", 1.60e-3, 0.0, 0.2185, 0.085, 13.8, m);
    let b2 = inner_curve_start_mm * 1e-3 - 0.2185;
    (Robot::new(vec![outer, inner]).unwrap(), Configuration { alpha: vec![0.0, 0.0], beta: vec![-0.0935, b2] })
}

/// Two equal-material tubes curved over `len` with transmissions, tuned by curvature.
pub fn pair(kappa: f64, len: f64, transmission: f64) -> (Robot, Configuration) {
    let m = nitinol(50.0, 0.33);
    let outer = Tube::from_material("outer", 2.0e-3, 1.6e-3, transmission, len, kappa, m);
    let inner = Tube::from_material("inner", 1.4e-3, 1.0e-3, transmission, len, kappa, m);
    (Robot::new(vec![outer, inner]).unwrap(), Configuration { alpha: vec![0.0, 0.0], beta: vec![-transmission, -transmission] })
}

pub fn three_tube() -> (Robot, Configuration) {
    let m = nitinol(50.0, 0.33);
    let t1 = Tube::from_material("outer", 2.0e-3, 1.6e-3, 0.100, 0.050, 10.0, m);
    let t2 = Tube::from_material("middle", 1.4e-3, 1.1e-3, 0.150, 0.060, 12.5, m);
    let t3 = Tube::from_material("inner", 0.9e-3, 0.6e-3, 0.200, 0.070, 16.7, m);
    (Robot::new(vec![t1, t2, t3]).unwrap(), Configuration { alpha: vec![0.0, 1.5, 3.0], beta: vec![-0.100, -0.130, -0.150] })
}
