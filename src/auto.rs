//! Method `auto`: model no more than the scene needs. The cheap linear model is chosen when its
//! predicted error is below the tolerance; otherwise the `delta` SPH scheme, at the coarsest
//! resolution whose measured error is below it.
//!
//! The error is the one `slosh bench accuracy`'s record case measures — the normalised RMS error of
//! the left-wall elevation and the net horizontal force over the whole KOBE/SHI000 record (H = 2 m),
//! the larger of the two — so that both sides of the choice are on one scale.
//!
//! The rule:
//! 1. The wave amplitude A at the walls comes from the linear model itself (the CLI runs it over the
//!    record: microseconds per step) or, in the FMU, from the parameter `auto.expected_amplitude`.
//! 2. If A reaches the roof (A ≥ tank height − H), linear theory does not apply (roof impacts): SPH.
//! 3. Linear theory's relative error is predicted from the Stokes second-order correction of a wave
//!    of the first mode's wavenumber k = π/L, ε = (kA/4) coth(kH) (1 + 3/(2 sinh²kH))
//!    (Dean & Dalrymple, *Water Wave Mechanics*, §11.5), which sets how the error scales with the
//!    steepness, times [`LINEAR_RECORD_FACTOR`], which puts it on the record's scale. If the
//!    prediction is ≤ tolerance: `linear`.
//! 4. Else `delta` with adaptive Δt (at [`Method::working_cfl`]) at the smallest nx of [`DELTA_ERRORS`]
//!    whose error is ≤ tolerance (the finest if none is), and at least nx = 60 when the roof is hit.

use crate::scene::{Method, Scene, TimeStepPolicy};

/// Linear theory's record error over its Stokes ε: on the KOBE record at H = 2 m, A = 0.479 m gives
/// ε = 0.141, and linear theory's measured error there is 0.475 (η_left; F_x 0.443). One record, one
/// fill: the factor holds for records of that length and kind, and the rule says so in the README.
pub const LINEAR_RECORD_FACTOR: f64 = 3.4;

/// Error of the `delta` scheme (CFL 1) by resolution, e_n = C/n with C = 8.06: the record case
/// measures nx = 30 and 60 against nx = 120 at 27.5 % and 15.4 % (η_left; F_x 19.7 % and 10.5 %),
/// which is first-order convergence once the reference's own error C/120 is added in quadrature
/// (√((C/n)² + (C/120)²) gives 27.7 % and 15.0 %); nx = 120's entry is that own error. A model of
/// one parameter fitted to two figures, assuming the run's and the reference's errors uncorrelated
/// (errors of one sign would give a ratio of 3, not the measured 1.79): nx = 120's is extrapolated.
///
/// Known to be optimistic: that reference is an h = 1.5Δx run and shares the scheme's period error
/// (−0.8 to −0.93 % at nx = 30 to 120); against nx = 120 at h = 2.5Δx, nx = 60 and 120 measure 37 % and 31 %
/// (README, *Accuracy*). To be rebuilt on that reference, with h/Δx among the choices.
pub const DELTA_ERRORS: [(usize, f64); 3] = [(30, 0.269), (60, 0.134), (120, 0.067)];

/// Coarsest resolution used when the liquid hits the roof.
const ROOF_NX: usize = 60;

/// What `auto` chose, and why.
#[derive(Clone, Debug, PartialEq)]
pub struct Choice {
    pub method: Method,
    /// SPH particles along the length (unused for `linear`).
    pub nx: usize,
    /// Predicted relative error of linear theory.
    pub linear_error: f64,
    pub reason: String,
}

/// Predicted relative error of linear theory for waves of amplitude `amplitude` [m] (rule 3).
pub fn linear_error(scene: &Scene, amplitude: f64) -> f64 {
    LINEAR_RECORD_FACTOR * stokes_correction(scene, amplitude)
}

/// The Stokes second-order correction ε of a first-mode wave of amplitude `amplitude` [m].
fn stokes_correction(scene: &Scene, amplitude: f64) -> f64 {
    let k = std::f64::consts::PI / scene.tank.length;
    let kh = k * scene.fill_height;
    0.25 * k * amplitude.abs() / kh.tanh() * (1.0 + 1.5 / kh.sinh().powi(2))
}

/// Applies the rule to an expected wall amplitude [m] and a relative tolerance.
pub fn choose(scene: &Scene, amplitude: f64, tolerance: f64) -> Choice {
    let linear_error = linear_error(scene, amplitude);
    let freeboard = scene.tank.height - scene.fill_height;
    let roof = amplitude.abs() >= freeboard;
    if !roof && linear_error <= tolerance {
        return Choice {
            method: Method::Linear,
            nx: scene.sph.nx,
            linear_error,
            reason: format!("amplitude {amplitude:.3} m: linear error {linear_error:.2e} ≤ tolerance {tolerance:.2e}"),
        };
    }
    let min_nx = if roof { ROOF_NX } else { 0 };
    let (nx, err) = DELTA_ERRORS
        .iter()
        .copied()
        .find(|&(nx, e)| nx >= min_nx && e <= tolerance)
        .unwrap_or(DELTA_ERRORS[DELTA_ERRORS.len() - 1]);
    let why = if roof {
        format!("amplitude {amplitude:.3} m reaches the roof (freeboard {freeboard:.3} m)")
    } else {
        format!("amplitude {amplitude:.3} m: linear error {linear_error:.2e} > tolerance {tolerance:.2e}")
    };
    Choice {
        method: Method::Delta,
        nx,
        linear_error,
        reason: format!("{why}; delta at nx = {nx} (measured error {err:.1e})"),
    }
}

/// The scene with `auto` replaced by the choice for `amplitude` and `tolerance`; other methods pass through.
pub fn resolve(scene: &Scene, amplitude: f64, tolerance: f64) -> (Scene, Option<Choice>) {
    if scene.method != Method::Auto {
        return (scene.clone(), None);
    }
    let choice = choose(scene, amplitude, tolerance);
    let mut s = scene.clone();
    s.method = choice.method;
    if choice.method == Method::Delta {
        s.sph.nx = choice.nx;
        s.sph.time_step = TimeStepPolicy::Adaptive;
        s.sph.cfl = Method::Delta.working_cfl();
    }
    (s, Some(choice))
}

/// The largest |η| at the walls and probes [m] that the linear model predicts for `a_x` over
/// [0, duration] [s], sampled every 0.01 s: the amplitude of rule 1.
pub fn linear_peak(scene: &Scene, a_x: crate::model::Acceleration<'_>, duration: f64) -> Result<f64, crate::Error> {
    use crate::model::TankModel;
    let mut model = crate::linear::LinearModel::new(&Scene { method: Method::Linear, ..scene.clone() });
    let mut peak: f64 = 0.0;
    let n = (duration / 0.01).ceil() as usize;
    for k in 1..=n {
        model.advance((k as f64 * 0.01).min(duration), a_x)?;
        let o = model.outputs();
        peak = o.eta_probes.iter().fold(peak.max(o.eta_left.abs()).max(o.eta_right.abs()), |m, &e| m.max(e.abs()));
    }
    Ok(peak)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::records::Record;

    fn scene(fill: f64) -> Scene {
        Scene { method: Method::Auto, fill_height: fill, ..Scene::default() }
    }

    #[test]
    fn small_waves_pick_linear_large_ones_sph() {
        let s = scene(2.0);
        assert_eq!(choose(&s, 0.01, 0.05).method, Method::Linear);
        let c = choose(&s, 0.5, 0.05);
        assert_eq!(c.method, Method::Delta, "{c:?}");
        // A wave up to the roof needs SPH whatever the tolerance, at least nx = 60.
        let c = choose(&s, 1.2, 0.9);
        assert_eq!((c.method, c.nx), (Method::Delta, 60), "{c:?}");
        // A tight tolerance asks for the finest resolution.
        assert_eq!(choose(&s, 0.5, 1e-4).nx, 120);
    }

    /// The predicted error grows linearly with amplitude and more in shallow liquid.
    #[test]
    fn linear_error_scales_with_steepness() {
        let e = linear_error(&scene(2.0), 0.1);
        assert!((linear_error(&scene(2.0), 0.2) / e - 2.0).abs() < 1e-12);
        assert!(linear_error(&scene(0.5), 0.1) > 2.0 * e);
        // kH = 2.09: (k a / 4) coth(kH) (1 + 3/(2 sinh²kH)) ≈ 0.295 a.
        let stokes = stokes_correction(&scene(2.0), 0.1);
        assert!((stokes / 0.1 - 0.295).abs() < 0.005, "{stokes}");
    }

    /// A weak record picks linear, a violent one SPH (the bundled records, scaled).
    #[test]
    fn weak_record_linear_violent_record_sph() {
        let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("records/KOBE_SHI000.csv");
        let kobe: Record = crate::records::read(&path, None).unwrap();
        let s = scene(2.0);
        let weak = kobe.scaled(0.05);
        let a = linear_peak(&s, &|t| weak.at(t), weak.duration()).unwrap();
        let (resolved, choice) = resolve(&s, a, 0.05);
        assert_eq!(resolved.method, Method::Linear, "{choice:?}");
        // The record itself: linear theory's predicted error (0.48) is its measured one, above 0.2;
        // delta at nx = 60 (0.134) is the coarsest within it.
        let a = linear_peak(&s, &|t| kobe.at(t), kobe.duration()).unwrap();
        let (resolved, choice) = resolve(&s, a, 0.2);
        assert_eq!((resolved.method, resolved.sph.nx), (Method::Delta, 60), "{choice:?}");
        let choice = choice.unwrap();
        assert!((0.45..0.50).contains(&choice.linear_error) && !choice.reason.contains("roof"), "{choice:?}");
        let violent = kobe.scaled(3.0);
        let a = linear_peak(&s, &|t| violent.at(t), violent.duration()).unwrap();
        let (resolved, choice) = resolve(&s, a, 0.05);
        assert_eq!(resolved.method, Method::Delta, "{choice:?}");
        assert_eq!(resolved.sph.time_step, TimeStepPolicy::Adaptive);
    }
}
