//! The model clock of the FMUs: every communication point is snapped to a whole number of
//! nanoseconds before it reaches a model, so that the solver sees the same times whatever way a
//! master computes them.
//!
//! Masters differ in the last bits of their times: fmpy computes t_k = t0 + k·h (0.35 for k·0.01 is
//! 0.35000000000000003), libcosim counts integer nanoseconds, the FMI Compliance Checker adds h each
//! time. A model whose last sub-step takes whatever time is left then starts that sub-step from a
//! different number, and a chaotic flow (SPH) amplifies the difference (10⁻⁴–10⁻³ N in the wall force
//! after 2 s). Snapped, k·0.01, k/100 and 0.01 + … + 0.01 are one time, 0.35 (a running sum drifts
//! by itself too: past half a nanosecond after some 70,000 steps of 0.01 s, which no snapping
//! undoes). A time already on the
//! grid (the f64 nearest to a whole number of nanoseconds, as any time written with nine decimals or
//! fewer is) is kept as it is; beyond 2⁵³ ns (104 days), where an f64 no longer resolves a nanosecond,
//! times are kept as they are too.

/// The grid the clock snaps to [s].
pub const RESOLUTION: f64 = 1e-9;

/// The nanoseconds in a second, as the snapping divides by them (exactly: 10⁹ is an f64).
const PER_SECOND: f64 = 1e9;

/// The most nanoseconds an f64 counts exactly.
const EXACT: f64 = 9_007_199_254_740_992.0;

/// `t` [s] on the clock: the f64 nearest to the whole number of nanoseconds nearest to `t`.
pub fn snap(t: f64) -> f64 {
    let ns = t * PER_SECOND;
    if ns.abs() < EXACT { ns.round() / PER_SECOND } else { t }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// k·h, k/n and the running sum h + h + … are one time on the clock, and that time is k/n (the
    /// sum for 20,000 steps of 0.01 s; by 70,933 its own drift passes half a nanosecond).
    #[test]
    fn masters_times_snap_to_one() {
        let mut sum = 0.0;
        for k in 1..=20_000u32 {
            sum += 0.01;
            let exact = f64::from(k) / 100.0;
            assert_eq!((snap(f64::from(k) * 0.01), snap(sum)), (exact, exact), "k = {k}");
        }
        assert_ne!(35.0 * 0.01, 0.35, "the product is off the grid");
    }

    /// Times on the grid are kept bit for bit (a master on the grid sees the model it saw), and so
    /// are times the grid cannot hold.
    #[test]
    fn times_on_the_grid_and_beyond_it_are_kept() {
        for t in [0.0, 0.35, 1e-9, 2.5e-7, 3.0, 86_400.123_456_789, -0.01, 1e6 + 0.5] {
            assert_eq!(snap(t).to_bits(), t.to_bits(), "{t}");
        }
        for t in [1e10, 1e300, f64::INFINITY] {
            assert_eq!(snap(t), t);
        }
        assert!(snap(f64::NAN).is_nan());
        assert_eq!(snap(0.1 + 0.2), 0.3);
        assert_eq!(snap(4e-10), 0.0, "below half a nanosecond");
    }
}
