//! Property-based fuzzing of everything a user feeds in: scene files (the shipped scenes with
//! random edits: numbers replaced by extreme values, lines dropped or repeated, bytes flipped)
//! and marker files (random tables). Parsing and validation must return a value or an error,
//! never panic; a scene that validates must be solvable within its limits without panicking.
//!
//! A short run is part of `cargo test --release`; a long one:
//! `PROPTEST_CASES=20000 cargo test --release --test fuzz`.

use cannula::core::{solve, ModelKind, SolveOptions};
use cannula::measurement::markers::{parse as parse_markers, ColumnMap};
use cannula::scene;
use proptest::prelude::*;

/// Cases per property: `PROPTEST_CASES`, else `default`.
fn cases(default: u32) -> ProptestConfig {
    let n = std::env::var("PROPTEST_CASES").ok().and_then(|v| v.parse().ok()).unwrap_or(default);
    ProptestConfig { cases: n, failure_persistence: None, ..ProptestConfig::default() }
}

/// Values that break naive code.
fn nasty_number() -> impl Strategy<Value = String> {
    prop_oneof![
        Just("0".to_string()),
        Just("-0.0".to_string()),
        Just("-1".to_string()),
        Just("1e-300".to_string()),
        Just("1e300".to_string()),
        Just("1.7976931348623157e308".to_string()),
        Just("nan".to_string()),
        Just("inf".to_string()),
        Just("-inf".to_string()),
        Just("1e9".to_string()),
        Just("-1e9".to_string()),
        Just("99999999999999999999".to_string()),
        (-1e4f64..1e4).prop_map(|v| format!("{v}")),
        (1e-12f64..1e-3).prop_map(|v| format!("{v:e}")),
    ]
}

/// One edit of a scene text.
#[derive(Debug, Clone)]
enum Edit {
    /// Replace the k-th number with a value.
    Number(usize, String),
    /// Drop line k.
    Drop(usize),
    /// Repeat line k.
    Repeat(usize),
    /// Replace byte k with a printable character.
    Byte(usize, char),
}

fn edit() -> impl Strategy<Value = Edit> {
    prop_oneof![
        4 => (any::<usize>(), nasty_number()).prop_map(|(k, v)| Edit::Number(k, v)),
        1 => any::<usize>().prop_map(Edit::Drop),
        1 => any::<usize>().prop_map(Edit::Repeat),
        1 => (any::<usize>(), proptest::char::range(' ', '~')).prop_map(|(k, c)| Edit::Byte(k, c)),
    ]
}

/// Applies an edit (indices are taken modulo what the text has).
fn apply(text: &str, e: &Edit) -> String {
    match e {
        Edit::Number(k, v) => {
            let spans: Vec<(usize, usize)> = number_spans(text);
            if spans.is_empty() {
                return text.to_string();
            }
            let (a, b) = spans[k % spans.len()];
            format!("{}{}{}", &text[..a], v, &text[b..])
        }
        Edit::Drop(k) | Edit::Repeat(k) => {
            let lines: Vec<&str> = text.lines().collect();
            let k = k % lines.len().max(1);
            let mut out: Vec<&str> = Vec::new();
            for (i, l) in lines.iter().enumerate() {
                if i == k {
                    if let Edit::Repeat(_) = e {
                        out.push(l);
                        out.push(l);
                    }
                } else {
                    out.push(l);
                }
            }
            out.join("\n")
        }
        Edit::Byte(k, c) => {
            let mut chars: Vec<char> = text.chars().collect();
            if !chars.is_empty() {
                let k = k % chars.len();
                chars[k] = *c;
            }
            chars.into_iter().collect()
        }
    }
}

/// Byte spans of the numbers in a text (digits, sign, point, exponent).
fn number_spans(text: &str) -> Vec<(usize, usize)> {
    let b = text.as_bytes();
    let mut out = Vec::new();
    let mut i = 0;
    while i < b.len() {
        if b[i].is_ascii_digit() && (i == 0 || !(b[i - 1].is_ascii_alphanumeric() || b[i - 1] == b'_')) {
            let start = if i > 0 && b[i - 1] == b'-' { i - 1 } else { i };
            let mut j = i;
            while j < b.len() && (b[j].is_ascii_digit() || b"._eE+-".contains(&b[j])) {
                j += 1;
            }
            out.push((start, j));
            i = j;
        } else {
            i += 1;
        }
    }
    out
}

proptest! {
    #![proptest_config(cases(256))]

    /// Edited scenes parse or fail with an error; the ones that parse solve their first
    /// configuration with every model without panicking.
    #[test]
    fn edited_scenes_never_panic(which in 0..scene::EMBEDDED.len(), edits in proptest::collection::vec(edit(), 1..4)) {
        let mut text = scene::EMBEDDED[which].1.to_string();
        for e in &edits {
            text = apply(&text, e);
        }
        if let Ok(sc) = scene::parse(&text) {
            let cfg = sc.actuation.configurations().into_iter().next().expect("a scene has a configuration");
            for model in [ModelKind::BendingOnly, ModelKind::TransmissionTorsion] {
                let _ = solve(&sc.robot, &cfg, model, None, &SolveOptions { max_step: sc.options.max_step, ..SolveOptions::default() }, None);
            }
        }
    }

    /// Arbitrary text is never a panic.
    #[test]
    fn arbitrary_text_is_an_error_not_a_panic(text in "\\PC{0,400}") {
        let _ = scene::parse(&text);
    }

    /// Random marker tables (numbers, blanks, junk, zero tangents) parse or fail cleanly.
    #[test]
    fn marker_tables_never_panic(rows in proptest::collection::vec(proptest::collection::vec(nasty_number(), 9), 0..20), junk in any::<bool>()) {
        let robot = scene::parse(scene::embedded(scene::DEFAULT).expect("embedded")).expect("valid").robot;
        let mut csv = String::from("alpha_deg_outer,alpha_deg_inner,beta_mm_outer,beta_mm_inner,tip_x_mm,tip_y_mm,tip_z_mm,tangent_x,tangent_y\n");
        for r in &rows {
            csv.push_str(&r.join(","));
            csv.push('\n');
        }
        if junk {
            csv.push_str("a,b\n");
        }
        let map = ColumnMap { tangent: Some(vec!["tangent_x".into(), "tangent_y".into(), "tangent_x".into()]), ..ColumnMap::default() };
        let _ = parse_markers(&csv, "fuzz.csv", &map, &robot, None, 100);
        let _ = parse_markers(&csv, "fuzz.csv", &ColumnMap::default(), &robot, Some("0..5"), 100);
    }
}

/// The mutation helpers do what they say (a fuzzer whose edits never land tests nothing).
#[test]
fn edits_change_the_text() {
    let text = "a = 1.5\nb_mm = -2e3\n";
    assert_eq!(number_spans(text), vec![(4, 7), (15, 19)]);
    assert_eq!(apply(text, &Edit::Number(1, "nan".into())), "a = 1.5\nb_mm = nan\n");
    assert_eq!(apply(text, &Edit::Drop(0)), "b_mm = -2e3");
}
