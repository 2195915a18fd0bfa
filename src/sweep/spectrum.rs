//! Elastic response spectrum of a ground-motion record: the peak relative displacement of a damped
//! single-degree-of-freedom oscillator, ü + 2ζωu̇ + ω²u = −a_g(t), stepped exactly for the
//! piecewise-linear record (the Nigam–Jennings step of the linear model's modal oscillator).

use crate::linear::oscillator::Propagator;
use crate::records::Record;

/// Spectral displacement S_d(T, ζ) [m] of `scale`·record over its first `duration` seconds (the
/// whole record if it is shorter: the ground is still after its end): max |u| over that motion, or
/// the free-vibration amplitude √(u² + (u̇/ω)²) left at its end if larger (a lightly damped
/// long-period oscillator can peak after the shaking stops). A duration between two samples ends
/// with a shorter step to the record's value there, the motion the simulation is driven by.
pub fn spectral_displacement(record: &Record, scale: f64, duration: f64, period: f64, zeta: f64) -> f64 {
    let omega = std::f64::consts::TAU / period;
    // q̈ + 2ζωq̇ + ω²q = ω²·u_static with u_static = −a_g/ω².
    let load = |a: f64| -scale * a / (omega * omega);
    let last = record.values.len().saturating_sub(1);
    // The whole sample intervals before the duration, and what is left of the next one.
    let (whole, rest) = if duration >= record.duration() {
        (last, 0.0)
    } else {
        let k = ((duration / record.dt).floor() as usize).min(last);
        (k, duration - k as f64 * record.dt)
    };
    let step = Propagator::new(omega, zeta, record.dt);
    let (mut u, mut v, mut peak) = (0.0f64, 0.0f64, 0.0f64);
    for w in record.values[..record.values.len().min(whole + 1)].windows(2) {
        (u, v) = step.step(u, v, load(w[0]), load(w[1]));
        peak = peak.max(u.abs());
    }
    if rest > 0.0 {
        let (u0, u1) = (load(record.values[whole]), load(record.at(duration)));
        (u, v) = Propagator::new(omega, zeta, rest).step(u, v, u0, u1);
        peak = peak.max(u.abs());
    }
    peak.max(u.hypot(v / omega))
}

/// Pseudo-spectral acceleration S_a = ω² S_d [m/s²] of `scale`·record over its first `duration`
/// seconds (as [`spectral_displacement`]).
pub fn spectral_acceleration(record: &Record, scale: f64, duration: f64, period: f64, zeta: f64) -> f64 {
    let omega = std::f64::consts::TAU / period;
    omega * omega * spectral_displacement(record, scale, duration, period, zeta)
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::TAU;

    fn harmonic(amplitude: f64, period: f64, cycles: f64, dt: f64) -> Record {
        let n = (cycles * period / dt).round() as usize;
        Record {
            name: "sine".into(),
            dt,
            values: (0..=n).map(|k| amplitude * (TAU * k as f64 * dt / period).sin()).collect(),
        }
    }

    #[test]
    fn resonance_of_an_undamped_oscillator_grows_linearly() {
        // ü + ω²u = −A sin ωt from rest: u = A/(2ω²)(ωt cos ωt − sin ωt); after N whole cycles
        // u = A·πN/ω² with u̇ = 0, the largest |u| so far to within the A/(2ω²) of the sine term.
        let (a, t, cycles) = (1.0, 2.0, 10.0);
        let omega = TAU / t;
        let sd = spectral_displacement(&harmonic(a, t, cycles, 0.001), 1.0, f64::INFINITY, t, 0.0);
        let expected = a * std::f64::consts::PI * cycles / (omega * omega);
        assert!((sd / expected - 1.0).abs() < 1e-3, "{sd} vs {expected}");
    }

    #[test]
    fn steady_state_of_a_damped_oscillator_and_scaling() {
        // Far below resonance (T_n = 0.1 s, forcing 2 s) the response is quasi-static: u ≈ −a/ω²,
        // S_a ≈ PGA, whatever the damping (to the dynamic amplification 1/(1 − (T_n/T)²) = 1.0025 and the
        // start-up transient of the sine).
        let r = harmonic(2.0, 2.0, 5.0, 0.005);
        let sa = spectral_acceleration(&r, 1.0, f64::INFINITY, 0.1, 0.05);
        assert!((sa / 2.0 - 1.0).abs() < 0.02, "{sa}");
        assert!((spectral_acceleration(&r, -3.0, f64::INFINITY, 0.1, 0.05) / sa - 3.0).abs() < 1e-12);
        // At resonance with damping the steady amplitude is A/(2ζω²).
        let (t, zeta) = (1.0, 0.05);
        let omega = TAU / t;
        let sd = spectral_displacement(&harmonic(1.0, t, 200.0, 0.001), 1.0, f64::INFINITY, t, zeta);
        assert!((sd * 2.0 * zeta * omega * omega - 1.0).abs() < 2e-3, "{sd}");
    }

    #[test]
    fn a_duration_keeps_the_motion_up_to_it() {
        // A sine of period 2 s (resonant with T = 2 s) over 10 cycles, sampled at 0.02 s, and the
        // same piecewise-linear motion sampled at 0.01 s (the midpoints interpolated).
        let coarse = harmonic(1.0, 2.0, 10.0, 0.02);
        let fine = Record {
            name: "fine".into(),
            dt: 0.01,
            values: (0..2 * coarse.values.len() - 1).map(|k| coarse.at(k as f64 * 0.01)).collect(),
        };
        let sd = |r: &Record, d: f64| spectral_displacement(r, 1.0, d, 2.0, 0.005);
        // Cut at 3.01 s: on a sample of the fine record, halfway through a step of the coarse one,
        // which then ends with a half step; both equal the fine record's first 3.01 s as a record.
        let cut = Record { name: "cut".into(), dt: 0.01, values: fine.values[..=301].to_vec() };
        let whole_cut = sd(&cut, f64::INFINITY);
        for s in [sd(&fine, 3.01), sd(&coarse, 3.01)] {
            assert!((s / whole_cut - 1.0).abs() < 1e-12, "{s} vs {whole_cut}");
        }
        // The resonant response grows: 3 s of it is well below the whole 20 s; a duration at or
        // past the record's end is the whole record.
        let whole = sd(&coarse, f64::INFINITY);
        assert!(whole_cut < 0.3 * whole, "{whole_cut} vs {whole}");
        assert_eq!(sd(&coarse, coarse.duration()), whole);
        assert_eq!(sd(&coarse, 1e3), whole);
    }
}
