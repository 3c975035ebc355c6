//! Marker CSV parsing, rigid registration and motion signs on small synthetic data.

use cannula::core::{Configuration, Geometry, Material, Robot, Tube};
use cannula::measurement::input_model::{motion_signs, InputModel};
use cannula::measurement::markers::{parse, ColumnMap};
use cannula::measurement::registration::kabsch;
use nalgebra::{Rotation3, Vector3};

fn robot() -> Robot {
    let m = Material { youngs_modulus: 50e9, poisson_ratio: 0.3, shear_modulus: None };
    Robot::new(vec![
        Tube::new(
            "a",
            Geometry {
                outer_diameter: 2e-3,
                inner_diameter: 1.6e-3,
                straight_length: 0.05,
                curved_length: 0.05,
                precurvature: 10.0,
            },
            m,
        ),
        Tube::new(
            "b",
            Geometry {
                outer_diameter: 1.4e-3,
                inner_diameter: 1.0e-3,
                straight_length: 0.10,
                curved_length: 0.05,
                precurvature: 10.0,
            },
            m,
        ),
    ])
    .unwrap()
}

const NATIVE: &str = "alpha_deg_a,alpha_deg_b,beta_mm_a,beta_mm_b,tip_x_mm,tip_y_mm,tip_z_mm
0,10,-50,-80,1,2,90
0,20,-50,-80,1.5,2.5,91
0,30,-50,-79,2,3,92
";

#[test]
fn native_columns_load_in_si_units() {
    let m = parse(NATIVE, "m.csv", &ColumnMap::default(), &robot(), None, 100_000).unwrap();
    assert_eq!(m.len(), 3);
    assert!((m[1].config.alpha[1] - 20f64.to_radians()).abs() < 1e-15);
    assert!((m[2].config.beta[1] + 0.079).abs() < 1e-15);
    assert!((m[0].tip - Vector3::new(1e-3, 2e-3, 0.09)).norm() < 1e-15);
    let sel = parse(NATIVE, "m.csv", &ColumnMap::default(), &robot(), Some("1..3"), 100_000).unwrap();
    assert_eq!(sel.iter().map(|x| x.row).collect::<Vec<_>>(), vec![1, 2]);
}

#[test]
fn malformed_marker_files_name_file_row_and_column() {
    let bad = NATIVE.replace("1.5,2.5", "1.5,oops");
    let e = parse(&bad, "m.csv", &ColumnMap::default(), &robot(), None, 100_000).unwrap_err().to_string();
    assert!(e.contains("m.csv") && e.contains("row 1") && e.contains("tip_y_mm"), "{e}");
    let missing = NATIVE.replace("tip_z_mm", "z");
    let e = parse(&missing, "m.csv", &ColumnMap::default(), &robot(), None, 100_000).unwrap_err().to_string();
    assert!(e.contains("no column \"tip_z_mm\""), "{e}");
    let behind = NATIVE.replace("-50,-80,1,2", "-50,-160,1,2");
    let e = parse(&behind, "m.csv", &ColumnMap::default(), &robot(), None, 100_000).unwrap_err().to_string();
    assert!(e.contains("row 0") && e.contains("behind"), "{e}");
}

#[test]
fn kabsch_recovers_a_known_rigid_transform() {
    let r = Rotation3::from_euler_angles(0.03, -0.02, 0.05);
    let t = Vector3::new(-0.007, 0.002, 0.003);
    let pts: Vec<Vector3<f64>> = (0..20)
        .map(|k| Vector3::new((k as f64).sin() * 0.05, (k as f64 * 0.7).cos() * 0.04, 0.1 + 0.005 * k as f64))
        .collect();
    let moved: Vec<Vector3<f64>> = pts.iter().map(|p| r * p + t).collect();
    let fit = kabsch(&pts, &moved);
    assert!((fit.rotation - r.matrix()).amax() < 1e-12);
    assert!((fit.translation - t).amax() < 1e-12);
}

#[test]
fn motion_signs_follow_unwrapped_rotation() {
    // α_b goes 170°, 179°, −172° (wrapped), −160°: increasing throughout.
    let text = "alpha_deg_a,alpha_deg_b,beta_mm_a,beta_mm_b,tip_x_mm,tip_y_mm,tip_z_mm
0,170,-50,-80,0,0,90
0,179,-50,-81,0,0,90
0,-172,-50,-82,0,0,90
0,-160,-50,-82,0,0,90
";
    let m = parse(text, "m.csv", &ColumnMap::default(), &robot(), None, 100_000).unwrap();
    let s = motion_signs(&m);
    assert!(s.iter().all(|x| x.alpha[1] == 1.0 && x.alpha[0] == 0.0));
    assert_eq!(s[1].beta[1], -1.0);
    assert_eq!(s[3].beta[1], 0.0);
    let model = InputModel {
        alpha_offset: vec![0.0, 0.1],
        alpha_lag: vec![0.0, 0.05],
        beta_lag: vec![0.0, 0.001],
        ..InputModel::none(2)
    };
    let c: Configuration = model.apply(&m[1].config, &s[1]);
    assert!((c.alpha[1] - (179f64.to_radians() + 0.1 - 0.05)).abs() < 1e-15);
    assert!((c.beta[1] - (-0.081 + 0.001)).abs() < 1e-15);
}

/// Markers made from the bending-only model's own predictions: that model must match them
/// (tip exactly, backbone points to the interpolation error), the torsion model must not.
#[test]
fn markers_from_a_model_are_matched_by_that_model() {
    use cannula::core::models::bending_only;
    use cannula::core::ModelKind;
    let scene_text = r#"
name = "synthetic"
[[tubes]]
name = "a"
outer_diameter_mm = 2.0
inner_diameter_mm = 1.6
straight_length_mm = 50.0
curved_length_mm = 50.0
curvature_per_mm = 0.01
youngs_modulus_gpa = 50.0
poisson_ratio = 0.3
[[tubes]]
name = "b"
outer_diameter_mm = 1.4
inner_diameter_mm = 1.0
straight_length_mm = 100.0
curved_length_mm = 50.0
curvature_per_mm = 0.01
youngs_modulus_gpa = 50.0
poisson_ratio = 0.3
[models]
run = ["bending_only", "bending_torsion"]
[actuation]
alpha_deg = [0.0, 0.0]
beta_mm = [-50.0, -80.0]
"#;
    let sc = cannula::scene::parse(scene_text).unwrap();
    let mut csv =
        String::from("alpha_deg_a,alpha_deg_b,beta_mm_a,beta_mm_b,tip_x_mm,tip_y_mm,tip_z_mm,s1,p1x,p1y,p1z\n");
    for (k, da) in [30.0f64, 90.0, 150.0].iter().enumerate() {
        let cfg = Configuration { alpha: vec![0.0, da.to_radians()], beta: vec![-0.05, -0.08] };
        let e = bending_only::solve(&sc.robot, &cfg, sc.options.max_step).unwrap();
        let t = e.shape.tip_position() * 1e3;
        let s1 = 20.0 + 10.0 * k as f64;
        let p = e.shape.position_at(s1 * 1e-3) * 1e3;
        csv.push_str(&format!(
            "0,{da},-50,-80,{:.12},{:.12},{:.12},{s1},{:.12},{:.12},{:.12}\n",
            t.x, t.y, t.z, p.x, p.y, p.z
        ));
    }
    let map = ColumnMap {
        points: Some(vec![cannula::measurement::markers::PointColumns {
            s_mm: None,
            s_column: Some("s1".into()),
            xyz_mm: vec!["p1x".into(), "p1y".into(), "p1z".into()],
        }]),
        ..Default::default()
    };
    let markers = parse(&csv, "synthetic.csv", &map, &sc.robot, None, 100_000).unwrap();
    assert_eq!(markers[2].points.len(), 1);
    let run = cannula::scene::run(&sc, Some(markers), &|_, _| {}).unwrap();
    let rep = cannula::report::report(&sc, &run, false);
    let by = |m: ModelKind| rep.marker_summary.iter().find(|s| s.model == m).unwrap();
    let bo = by(ModelKind::BendingOnly);
    assert!(bo.tip_error_mm.max < 1e-8, "{:?}", bo.tip_error_mm);
    assert!(bo.point_error_mm.unwrap().max < 1e-8, "{:?}", bo.point_error_mm);
    let bt = by(ModelKind::BendingTorsion);
    assert!(
        bt.tip_error_mm.mean > 0.05 && bt.point_error_mm.unwrap().mean > 1e-3,
        "{:?} {:?}",
        bt.tip_error_mm,
        bt.point_error_mm
    );
    // A point beyond the tip is rejected with the row named.
    let far = csv.replacen(",20,", ",500,", 1);
    let e = parse(&far, "synthetic.csv", &map, &sc.robot, None, 100_000).unwrap_err().to_string();
    assert!(e.contains("row 0") && e.contains("beyond the tip"), "{e}");
}

/// Backlash: after a reversal the output stays put until the command has travelled twice the
/// play, then follows it at a distance h behind (the play operator's known answer); the wrap of
/// the rotation at ±180° does not disturb it.
#[test]
fn play_holds_the_output_through_a_reversal() {
    // α_b (deg): 170 → 190 (wrapped to −170) in steps of 5, then back down to 160.
    let up = [170.0, 175.0, 180.0, -175.0, -170.0];
    let down = [-175.0, 180.0, 175.0, 170.0, 165.0, 160.0];
    let mut text = String::from("alpha_deg_a,alpha_deg_b,beta_mm_a,beta_mm_b,tip_x_mm,tip_y_mm,tip_z_mm\n");
    for a in up.iter().chain(&down) {
        text.push_str(&format!("0,{a},-50,-80,0,0,90\n"));
    }
    let m = parse(&text, "m.csv", &ColumnMap::default(), &robot(), None, 100_000).unwrap();
    let h = 7.5f64.to_radians();
    let model = InputModel { alpha_play: vec![0.0, h], ..InputModel::none(2) };
    let eff = model.effective(&m, &motion_signs(&m));
    let deg = |k: usize| {
        let d = (eff[k].alpha[1] - m[k].config.alpha[1]).to_degrees();
        (d + 180.0).rem_euclid(360.0) - 180.0
    };
    // Going up the output trails by h; at the top (190°) the command turns: the output stays at
    // 182.5° while the command comes down through 185°, 180° (offset −2.5°, +2.5°), and follows
    // h above the command from 175° on.
    for (k, want) in [(0, -7.5), (4, -7.5), (5, -2.5), (6, 2.5), (7, 7.5), (10, 7.5)] {
        assert!((deg(k) - want).abs() < 1e-9, "row {k}: offset {} deg, want {want}", deg(k));
    }
    // Without play the model is the per-row one.
    let none = InputModel::none(2).effective(&m, &motion_signs(&m));
    assert!(none.iter().zip(&m).all(|(e, r)| e.alpha == r.config.alpha));
}

/// Drag: a friction element with memory on the outer tube. Its inner neighbour turns up, so the
/// outer tube (held at 0) turns with it by the sliding limit d; after the inner tube reverses the
/// outer one sticks to it (moves back with it) until it has turned through 2d, then slides at −d;
/// when the motion stops it stays where it was. The innermost tube's entry is ignored.
#[test]
fn drag_turns_the_outer_tube_with_the_inner_one_and_holds_at_rest() {
    // α_b (deg): 0 → 30 in steps of 5, back to 10, then at rest.
    let path = [0.0, 5.0, 10.0, 15.0, 20.0, 25.0, 30.0, 27.0, 24.0, 21.0, 15.0, 10.0, 10.0, 10.0];
    let mut text = String::from("alpha_deg_a,alpha_deg_b,beta_mm_a,beta_mm_b,tip_x_mm,tip_y_mm,tip_z_mm\n");
    for a in path {
        text.push_str(&format!("0,{a},-50,-80,0,0,90\n"));
    }
    let m = parse(&text, "m.csv", &ColumnMap::default(), &robot(), None, 100_000).unwrap();
    let d = 4.0f64.to_radians();
    let model = InputModel { alpha_drag: vec![d, 1.0], ..InputModel::none(2) };
    let eff = model.effective(&m, &motion_signs(&m));
    let outer = |k: usize| eff[k].alpha[0].to_degrees();
    // Up: +4°. Reversal at 30°: 27° (stuck, 4 − 3 = 1°), 24° (−2°), 21° (−4°, sliding), then −4°
    // through the rest rows.
    for (k, want) in [(0, 4.0), (6, 4.0), (7, 1.0), (8, -2.0), (9, -4.0), (11, -4.0), (12, -4.0), (13, -4.0)] {
        assert!((outer(k) - want).abs() < 1e-9, "row {k}: outer tube at {} deg, want {want}", outer(k));
    }
    // The inner tube is not moved by its own (meaningless) entry.
    assert!(eff.iter().zip(&m).all(|(e, r)| e.alpha[1] == r.config.alpha[1] && e.beta == r.config.beta));
}

/// The axial drag: the same friction element on the translations. The outer tube slides with the
/// inner one up to the limit d, slides back after a reversal, and holds at rest.
#[test]
fn axial_drag_slides_the_outer_tube_with_the_inner_one_and_holds_at_rest() {
    // β_b (mm): −80 → −74 in steps of 1, back to −78, then at rest; β_a fixed at −50 mm.
    let path = [-80.0, -79.0, -78.0, -77.0, -76.0, -75.0, -74.0, -75.0, -76.0, -77.0, -78.0, -78.0, -78.0];
    let mut text = String::from("alpha_deg_a,alpha_deg_b,beta_mm_a,beta_mm_b,tip_x_mm,tip_y_mm,tip_z_mm\n");
    for b in path {
        text.push_str(&format!("0,0,-50,{b},0,0,90\n"));
    }
    let m = parse(&text, "m.csv", &ColumnMap::default(), &robot(), None, 100_000).unwrap();
    let model = InputModel { beta_drag: vec![1.5e-3, 0.0], ..InputModel::none(2) };
    let eff = model.effective(&m, &motion_signs(&m));
    let outer = |k: usize| eff[k].beta[0] * 1e3;
    // Up: +1.5 mm. Reversal at −74: −75 (stuck, 1.5 − 1 = 0.5), −76 (−0.5), −77 (−1.5, sliding),
    // then −1.5 through the rest rows.
    for (k, want) in [(0, 1.5), (6, 1.5), (7, 0.5), (8, -0.5), (9, -1.5), (10, -1.5), (12, -1.5)] {
        assert!(
            (outer(k) - (-50.0 + want)).abs() < 1e-9,
            "row {k}: outer tube at {} mm, want {}",
            outer(k),
            -50.0 + want
        );
    }
    assert!(eff.iter().zip(&m).all(|(e, r)| e.beta[1] == r.config.beta[1] && e.alpha == r.config.alpha));
}

/// A latency τ takes each row's commands at t − τ, linear between the rows (the first row's own
/// before the first time), before the plays and drags.
#[test]
fn latency_takes_the_commands_at_the_earlier_time() {
    // β_b (mm) −80, −79, … one mm per 0.1 s row; α_b 0, 10, 20, … deg.
    let mut text = String::from("t_s,alpha_deg_a,alpha_deg_b,beta_mm_a,beta_mm_b,tip_x_mm,tip_y_mm,tip_z_mm\n");
    for k in 0..6 {
        text.push_str(&format!("{},0,{},-50,{},0,0,90\n", 0.1 * k as f64, 10 * k, -80 + k));
    }
    let map = ColumnMap { time_s: Some("t_s".into()), ..ColumnMap::default() };
    let m = parse(&text, "m.csv", &map, &robot(), None, 100_000).unwrap();
    let model = InputModel { latency: 0.03, ..InputModel::none(2) };
    let eff = model.effective(&m, &motion_signs(&m));
    assert_eq!(eff[0], m[0].config, "before the first time: the first row's commands");
    for (k, e) in eff.iter().enumerate().skip(1) {
        let (beta, alpha) = (e.beta[1] * 1e3, e.alpha[1].to_degrees());
        let (want_b, want_a) = (-80.0 + k as f64 - 0.3, 10.0 * k as f64 - 3.0);
        assert!((beta - want_b).abs() < 1e-9 && (alpha - want_a).abs() < 1e-9, "row {k}: β {beta} α {alpha}");
    }
}
