//! Allowed ranges of real parameters, each end included, excluded or open: one table per model
//! (`scene::limits`, `support::limits`) that its validation checks and its FMU declares as
//! `min`/`max`, so that a tool can check a value before the model is built. FMI 2.0's min/max are
//! inclusive: an excluded end is declared as the nearest value inside it ([`ends`]: > 0 as
//! 5·10⁻³²⁴, < 1 as 1 − 2⁻⁵³), which the validation accepts.

use std::ops::Bound::{self, Excluded, Included, Unbounded};

/// A range of reals (it is a `RangeBounds<f64>`).
pub type Interval = (Bound<f64>, Bound<f64>);

pub const POSITIVE: Interval = (Excluded(0.0), Unbounded);
pub const NON_NEGATIVE: Interval = (Included(0.0), Unbounded);
/// Any (finite) value.
pub const ANY: Interval = (Unbounded, Unbounded);

/// The smallest and the largest value in the range (`None` where it is open): an included end
/// itself, an excluded one's nearest f64 inside it (what FMI 2.0's inclusive min/max can say of it).
pub fn ends(range: &Interval) -> (Option<f64>, Option<f64>) {
    let value = |b: &Bound<f64>, inward: fn(f64) -> f64| match b {
        Included(v) => Some(*v),
        Excluded(v) => Some(inward(*v)),
        Unbounded => None,
    };
    (value(&range.0, f64::next_up), value(&range.1, f64::next_down))
}

/// Whether `value` is finite and in `range`; if not, what is allowed, for the message: `must be a
/// finite number > 0` (a range open at one end refuses infinity too), `must be ≥ 0 and < 1`.
pub fn check(value: f64, range: &Interval) -> Result<(), String> {
    use std::ops::RangeBounds;
    if value.is_finite() && range.contains(&value) {
        return Ok(());
    }
    let finite = if range.0 == Unbounded || range.1 == Unbounded { "a finite number" } else { "" };
    let ends = describe(range);
    let gap = if finite.is_empty() || ends.is_empty() { "" } else { " " };
    Err(format!("must be {finite}{gap}{ends}"))
}

/// A value for a message: as written (`0.25`, `3`) between 10⁻⁵ and 10¹⁶ in magnitude, in exponent
/// form beyond (`1e300`, not a 301-digit number; `1e-300`).
pub fn number(value: f64) -> String {
    if value == 0.0 || !value.is_finite() || (1e-5..1e16).contains(&value.abs()) {
        value.to_string()
    } else {
        format!("{value:e}")
    }
}

/// The range for people: `> 0`, `≥ 0 and < 1`, ….
pub fn describe(range: &Interval) -> String {
    let end = |b: &Bound<f64>, included: &str, excluded: &str| match b {
        Included(v) => Some(format!("{included} {v}")),
        Excluded(v) => Some(format!("{excluded} {v}")),
        Unbounded => None,
    };
    let ends: Vec<String> = [end(&range.0, "≥", ">"), end(&range.1, "≤", "<")].into_iter().flatten().collect();
    ends.join(" and ")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn messages_say_the_range_as_checked() {
        assert_eq!(check(f64::NAN, &ANY).unwrap_err(), "must be a finite number");
        assert_eq!(check(0.0, &POSITIVE).unwrap_err(), "must be a finite number > 0");
        assert_eq!(check(2.0, &(Excluded(0.0), Included(1.0))).unwrap_err(), "must be > 0 and ≤ 1");
        assert!(check(-3.0, &ANY).is_ok() && check(f64::INFINITY, &NON_NEGATIVE).is_err());
    }

    /// FMI 2.0 bounds are inclusive: an excluded end is declared as the nearest value the range
    /// holds (it was declared at its value, which the validation refuses: tank.length min = 0).
    #[test]
    fn ends_are_values_in_the_range() {
        let unit = (Included(0.0), Excluded(1.0));
        assert_eq!(ends(&POSITIVE), (Some(5e-324), None));
        assert_eq!(ends(&unit), (Some(0.0), Some(1.0 - f64::EPSILON / 2.0)));
        for range in [POSITIVE, NON_NEGATIVE, unit, (Excluded(-2.0), Excluded(3.0))] {
            let (min, max) = ends(&range);
            assert!(min.into_iter().chain(max).all(|v| check(v, &range).is_ok()), "{range:?}");
        }
        assert_eq!(ends(&ANY), (None, None));
    }

    /// 1e300 was printed with its 301 digits.
    #[test]
    fn numbers_in_messages_are_short() {
        assert_eq!(number(1e300), "1e300");
        assert_eq!(number(-1e-300), "-1e-300");
        assert_eq!((number(0.25), number(3.0), number(f64::INFINITY)), ("0.25".into(), "3".into(), "inf".into()));
        assert_eq!(number(0.1 + 0.2), "0.30000000000000004");
    }
}
