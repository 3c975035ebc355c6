//! Jacobi elliptic functions against mpmath 1.3 (30 digits) for m from 0 to 25, identities and
//! the round trip F(am(u|m)|m) = u.
// Reference values are quoted with all the digits mpmath printed.
#![allow(clippy::excessive_precision)]

use cannula_core::math::elliptic::{complete_k, incomplete_f, jacobi, sncndn, Agm};

/// (m, u, sn, cn, dn) from mpmath.ellipfun at 30 digits.
const MPMATH: &[(f64, f64, f64, f64, f64)] = &[
    (0.0, 0.05, 0.049979169270678329, 0.99875026039496625, 1.0),
    (0.0, 0.2, 0.19866933079506122, 0.98006657784124163, 1.0),
    (0.0, 0.7, 0.64421768723769105, 0.76484218728448843, 1.0),
    (0.0, 1.3, 0.96355818541719296, 0.26749882862458741, 1.0),
    (0.3, 0.05, 0.049972930434392683, 0.99875057257745757, 0.99962533574691863),
    (0.3, 0.2, 0.19828063826280755, 0.98014528948013297, 0.99408522599776529),
    (0.3, 0.7, 0.63230477631086455, 0.77471973632692974, 0.93811363968143021),
    (0.3, 1.3, 0.93965113130832248, 0.34213411322314777, 0.85738948292435738),
    (0.9, 0.05, 0.049960454156690906, 0.9987511967554568, 0.99887614733680144),
    (0.9, 0.2, 0.19750451160420859, 0.98030197791087978, 0.98228955563336045),
    (0.9, 0.7, 0.60836788218237937, 0.79365516436858557, 0.81663925201770329),
    (0.9, 1.3, 0.87462620904282037, 0.48479789031655727, 0.55814522752581718),
    (0.999, 0.05, 0.04995839574961238, 0.998751299720869, 0.99875254920096749),
    (0.999, 0.2, 0.19737661190814068, 0.98032773758150045, 0.98034760702446332),
    (0.999, 0.7, 0.60440778952372124, 0.79667510565038311, 0.79690434353132123),
    (0.999, 1.3, 0.8618548973206238, 0.50715494275857848, 0.5078867293289839),
    (1.0, 0.05, 0.049958374957879972, 0.99875130076088906, 0.99875130076088906),
    (1.0, 0.2, 0.197375320224904, 0.98032799764472533, 0.98032799764472533),
    (1.0, 0.7, 0.6043677771171635, 0.79670545999287503, 0.79670545999287503),
    (1.0, 1.3, 0.86172315931330636, 0.50737875074060208, 0.50737875074060208),
    (1.5, 0.05, 0.049947979738654863, 0.99875182068421128, 0.99812714569840269),
    (1.5, 0.2, 0.19673006184777264, 0.9804576904514399, 0.97053898641324931),
    (1.5, 0.7, 0.58434062595945258, 0.81150849216340006, 0.69844044075352102),
    (1.5, 1.3, 0.78957820233721025, 0.61364995102577779, 0.2546554409214718),
    (4.0, 0.05, 0.049896023009818172, 0.99875441770627663, 0.99500831531762325),
    (4.0, 0.2, 0.19352121161697938, 0.98109609144787458, 0.92206190823457464),
    (4.0, 0.7, 0.48466585851464464, 0.87469938012454454, 0.24575602202397776),
    (4.0, 1.3, 0.34249425127115244, 0.93951992413477464, -0.72855387678939077),
    (10.0, 0.05, 0.049771458490079794, 0.99876063294453605, 0.98753633816569132),
    (10.0, 0.2, 0.18593813848304668, 0.98256145286565123, 0.80886963509245021),
    (10.0, 0.7, 0.26562903492506041, 0.96407531645861623, -0.54259760232405228),
    (10.0, 1.3, -0.24295949911898286, 0.9700364332270479, -0.64008344602757043),
    (25.0, 0.05, 0.049460859098808378, 0.9987760626973435, 0.96893786458688651),
    (25.0, 0.2, 0.16770269737622788, 0.98583761608732365, 0.54488084231181522),
    (25.0, 0.7, -0.06405839690941188, 0.99794615174637366, -0.94731887167674764),
    (25.0, 1.3, 0.030382919150850686, 0.99953833254351625, 0.98839362381432923),
];

#[test]
fn matches_mpmath_for_m_0_to_25() {
    for &(m, u, sn, cn, dn) in MPMATH {
        let j = jacobi(u, m);
        for (got, want, name) in [(j.sn, sn, "sn"), (j.cn, cn, "cn"), (j.dn, dn, "dn")] {
            assert!((got - want).abs() < 5e-15, "{name}({u}|{m}) = {got}, mpmath {want}");
        }
    }
}

#[test]
fn stack_notes_reference_values() {
    let j = jacobi(0.7, 0.5);
    assert!((j.sn - 0.6243400909662173).abs() < 1e-15);
    assert!((j.cn - 0.7811526424536344).abs() < 1e-15);
    assert!((j.dn - 0.8972734953213249).abs() < 1e-15);
    assert!((j.am - 0.6742864586034127).abs() < 1e-15);
    assert!((incomplete_f(0.7, 0.5) - 0.7287703057181902).abs() < 1e-15);
    assert!((incomplete_f(0.7, 1.5) - 0.8156308282228181).abs() < 1e-15);
    assert!((incomplete_f(0.3, 10.0) - 0.3888876040535318).abs() < 1e-15);
}

#[test]
fn identities_and_derivative() {
    for &m in &[0.0, 0.2, 0.7, 0.99, 0.999999, 1.0, 1.000001, 1.5, 3.0, 10.0, 25.0, 100.0] {
        for q in -40..=40 {
            let u = 0.137 * q as f64;
            let j = jacobi(u, m);
            assert!((j.sn * j.sn + j.cn * j.cn - 1.0).abs() < 1e-14, "sn²+cn² at u={u}, m={m}");
            assert!((j.dn * j.dn + m * j.sn * j.sn - 1.0).abs() < 1e-13, "dn²+m sn² at u={u}, m={m}");
            assert!((j.am.sin() - j.sn).abs() < 1e-14 && (j.am.cos() - j.cn).abs() < 1e-14, "am at u={u}, m={m}");
            // d am / du = dn, d sn/du = cn dn (central differences).
            let h = 1e-5;
            let (a, b) = (jacobi(u + h, m), jacobi(u - h, m));
            assert!(((a.am - b.am) / (2.0 * h) - j.dn).abs() < 1e-8, "am' at u={u}, m={m}");
            assert!(((a.sn - b.sn) / (2.0 * h) - j.cn * j.dn).abs() < 1e-8, "sn' at u={u}, m={m}");
        }
    }
}

#[test]
fn round_trip_f_of_am() {
    for &m in &[0.0, 0.3, 0.9, 0.999, 1.0, 1.5, 4.0, 10.0, 25.0] {
        // On the principal branch: |u| < K for m < 1, |u| < K(1/m)/√m for m > 1.
        let umax = if m < 1.0 {
            complete_k(m)
        } else if m == 1.0 {
            5.0
        } else {
            complete_k(1.0 / m) / m.sqrt()
        };
        for q in -9..=9 {
            let u = 0.999 * umax * q as f64 / 9.0;
            let back = incomplete_f(jacobi(u, m).am, m);
            assert!((back - u).abs() < 1e-12 * (1.0 + u.abs()), "F(am({u}|{m})) = {back}");
        }
    }
    // m < 1 beyond one quarter period: am is monotone, F continues quasi-periodically.
    for &u in &[2.5, 4.0, -6.0] {
        assert!((incomplete_f(jacobi(u, 0.6).am, 0.6) - u).abs() < 1e-12);
    }
}

#[test]
fn rejects_negative_parameter() {
    assert!(jacobi(0.3, -1.0).sn.is_nan());
    assert!(incomplete_f(1.0, 4.0).is_nan(), "outside m sin²φ ≤ 1");
}

#[test]
fn addition_theorem_sequence_matches_direct_evaluation() {
    use cannula_core::math::elliptic::jacobi_sequence;
    for &m in &[0.0, 0.5, 0.999, 1.0, 1.7, 9.0, 25.0] {
        let (u0, delta) = (-0.8, 0.0137);
        let seq = jacobi_sequence(u0, delta, 400, m);
        for (j, s) in seq.iter().enumerate() {
            let d = jacobi(u0 + j as f64 * delta, m);
            assert!(
                (s.sn - d.sn).abs() < 1e-13 && (s.cn - d.cn).abs() < 1e-13 && (s.dn - d.dn).abs() < 1e-13,
                "m = {m}, j = {j}"
            );
            assert!((s.am - d.am).abs() < 1e-12, "am: m = {m}, j = {j}: {} vs {}", s.am, d.am);
        }
    }
}

/// Bulirsch's sn, cn, dn agree with the Landen scheme's to 1e-14 over m ∈ [0, 1) and u over
/// several periods, and satisfy sn² + cn² = 1, dn² + m sn² = 1.
#[test]
fn bulirsch_matches_landen() {
    use cannula_core::math::elliptic::{jacobi, sncndn};
    for mi in 0..=40 {
        let m = (mi as f64 / 40.0).min(0.999_999);
        for ui in -60..=60 {
            let u = ui as f64 * 0.173;
            let (s, c, d) = sncndn(u, m);
            let j = jacobi(u, m);
            assert!(
                (s - j.sn).abs() < 1e-14 && (c - j.cn).abs() < 1e-14 && (d - j.dn).abs() < 1e-14,
                "m {m} u {u}: ({s}, {c}, {d}) vs {j:?}"
            );
            assert!((s * s + c * c - 1.0).abs() < 1e-14 && (d * d + m * s * s - 1.0).abs() < 1e-14);
        }
    }
}

/// One AGM sequence gives K(m) (against the `ellip` crate's Carlson integrals) and sn, cn, dn
/// at K(m) (1, 0, √(1 − m)) and anywhere else (against the direct evaluation), from m = 1e-12 to
/// 1 − 1e-12.
#[test]
fn agm_gives_k_and_the_functions_from_one_sequence() {
    for e in 1..=24 {
        for m in [10f64.powf(-(e as f64) / 2.0), 1.0 - 10f64.powf(-(e as f64) / 2.0)] {
            let agm = Agm::new(1.0 - m);
            let (k, kr) = (agm.complete_k(), complete_k(m));
            assert!((k - kr).abs() < 4e-15 * kr, "m {m:e}: K {k} against {kr}");
            let (sn, cn, dn) = agm.sncndn(k);
            assert!(
                (sn - 1.0).abs() < 1e-13
                    && cn.abs() < 1e-7
                    && (dn - (1.0 - m).sqrt()).abs() < 1e-13 * (1.0 - m).sqrt().max(1e-3),
                "m {m:e}: ({sn}, {cn}, {dn}) at K"
            );
            for u in [-3.1, -0.4, 0.05, 1.7, 9.0] {
                let (a, b) = (agm.sncndn(u), sncndn(u, m));
                let d = (a.0 - b.0).abs().max((a.1 - b.1).abs()).max((a.2 - b.2).abs());
                assert!(d < 1e-15, "m {m:e}, u {u}: {a:?} against {b:?}");
            }
        }
    }
}
