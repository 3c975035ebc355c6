//! Units at the edges: scene files, marker files, reports and recordings speak mm, degrees and
//! GPa; everything inside is SI. Every conversion goes through here, both ways.

use std::f64::consts::PI;

/// One millimetre \[m\].
pub const MM: f64 = 1e-3;
/// One degree \[rad\].
pub const DEG: f64 = PI / 180.0;
/// One gigapascal \[Pa\].
pub const GPA: f64 = 1e9;

/// mm → m.
pub fn from_mm(v: f64) -> f64 {
    v * MM
}
/// m → mm.
pub fn to_mm(v: f64) -> f64 {
    v * 1e3
}
/// degrees → rad.
pub fn from_deg(v: f64) -> f64 {
    v * DEG
}
/// rad → degrees.
pub fn to_deg(v: f64) -> f64 {
    v.to_degrees()
}
/// An angle in degrees wrapped to (−180°, 180°].
pub fn wrap_deg(d: f64) -> f64 {
    d - 360.0 * ((d - 180.0) / 360.0).ceil()
}
/// 1/mm → 1/m.
pub fn from_per_mm(v: f64) -> f64 {
    v / MM
}
/// 1/m → 1/mm.
pub fn to_per_mm(v: f64) -> f64 {
    v * MM
}
/// GPa → Pa.
pub fn from_gpa(v: f64) -> f64 {
    v * GPA
}

/// A unit a file key is written in, with its conversion to SI.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Unit {
    /// Millimetres.
    Mm,
    /// Metres.
    M,
    /// Degrees.
    Deg,
    /// Radians.
    Rad,
    /// Per millimetre.
    PerMm,
    /// Gigapascal.
    Gpa,
    /// N·m².
    Nm2,
    /// Newton.
    N,
    /// N·m.
    Nm,
    /// m/s².
    MPerS2,
    /// kg/m³.
    KgPerM3,
    /// A dimensionless scale factor (the load scale of a load sweep).
    Scale,
    /// No unit.
    One,
}

impl Unit {
    /// SI value of `v` written in this unit (m, rad, N·m², N, N·m, m/s², kg/m³ and plain numbers
    /// are SI already).
    pub fn to_si(self, v: f64) -> f64 {
        match self {
            Unit::Mm => from_mm(v),
            Unit::Deg => from_deg(v),
            Unit::PerMm => from_per_mm(v),
            Unit::Gpa => from_gpa(v),
            _ => v,
        }
    }

    /// `v` \[SI\] written in this unit.
    pub fn from_si(self, v: f64) -> f64 {
        match self {
            Unit::Mm => to_mm(v),
            Unit::Deg => to_deg(v),
            Unit::PerMm => to_per_mm(v),
            Unit::Gpa => v / GPA,
            _ => v,
        }
    }

    /// The unit as it is spelt in file keys and entity names (`mm`, `deg`, `per_mm`, …).
    pub fn key(self) -> &'static str {
        match self {
            Unit::Mm => "mm",
            Unit::M => "m",
            Unit::Deg => "deg",
            Unit::Rad => "rad",
            Unit::PerMm => "per_mm",
            Unit::Gpa => "gpa",
            Unit::Nm2 => "nm2",
            Unit::N => "n",
            Unit::Nm => "nm",
            Unit::MPerS2 => "m_per_s2",
            Unit::KgPerM3 => "kg_per_m3",
            Unit::Scale => "scale",
            Unit::One => "",
        }
    }

    /// The unit spelt `key` (as in [`Self::key`]).
    pub fn from_key(key: &str) -> Option<Unit> {
        [Unit::Mm, Unit::M, Unit::Deg, Unit::Rad, Unit::PerMm, Unit::Gpa, Unit::Nm2, Unit::Scale]
            .into_iter()
            .find(|u| u.key() == key)
    }

    /// The unit's symbol.
    pub fn symbol(self) -> &'static str {
        match self {
            Unit::Mm => "mm",
            Unit::M => "m",
            Unit::Deg => "°",
            Unit::Rad => "rad",
            Unit::PerMm => "1/mm",
            Unit::Gpa => "GPa",
            Unit::Nm2 => "N·m²",
            Unit::N => "N",
            Unit::Nm => "N·m",
            Unit::MPerS2 => "m/s²",
            Unit::KgPerM3 => "kg/m³",
            Unit::Scale => "",
            Unit::One => "",
        }
    }
}

/// `v` \[SI\] shown in `unit`, rounded to 12 significant digits (no float noise such as
/// 0.0020099999999999996).
pub fn show(v: f64, unit: Unit) -> String {
    let x = number(unit.from_si(v));
    match unit.symbol() {
        "" => x,
        "°" => format!("{x}°"),
        sym => format!("{x} {sym}"),
    }
}

/// A number as a person writes it: at most 12 significant digits, in exponent form when very
/// small or very large (1e-9, 1e300, not 0.000000001 or three hundred digits).
pub fn number(x: f64) -> String {
    if !x.is_finite() || x == 0.0 {
        return format!("{x}");
    }
    let r: f64 = format!("{x:.11e}").parse().unwrap_or(x);
    if r.abs() < 1e-4 || r.abs() >= 1e12 {
        format!("{r:e}")
    } else {
        format!("{r}")
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn wraps_angles_to_one_turn() {
        for (d, want) in [(180.0, 180.0), (-180.0, 180.0), (190.0, -170.0), (-190.0, 170.0), (725.0, 5.0), (0.0, 0.0)] {
            assert!((super::wrap_deg(d) - want).abs() < 1e-12, "{d} → {}", super::wrap_deg(d));
        }
    }

    #[test]
    fn round_trips_and_shows_without_float_noise() {
        for u in [Unit::Mm, Unit::Deg, Unit::PerMm, Unit::Gpa, Unit::M] {
            assert!((u.from_si(u.to_si(2.01)) - 2.01).abs() < 1e-12);
        }
        assert_eq!(show(from_mm(2.01), Unit::Mm), "2.01 mm");
        assert_eq!(show(from_deg(30.0), Unit::Deg), "30°");
        assert_eq!(show(from_per_mm(0.0099), Unit::PerMm), "0.0099 1/mm");
        assert_eq!(show(from_mm(1e-9), Unit::Mm), "1e-9 mm");
        assert_eq!(number(1e300), "1e300");
        assert_eq!(number(-2.5), "-2.5");
    }
}
