//! First-mode free decay: the surface starts at rest as η = a cos(πx/L), a = 5 cm, in the 3 m tank.
//! The antisymmetric part of the wall elevations, (η_left − η_right)/2, is fitted with a damped
//! cosine ([`crate::analysis::fit_decay`]); its period is compared with linear theory
//! ([`LinearModel::periods`]) and its damping ratio is the scheme's numerical damping (the physical
//! one of water in a 3 m tank, boundary layers included, is of order 10⁻⁴).
//!
//! The run must be long: ten periods (20 s) in [`Plan::full`](super::Plan::full). Over two periods
//! (4 s) the fit is thrown by the higher modes an SPH start excites and by the scheme's slow drift
//! of period: delta nx = 30 at h = 1.75Δx read −0.07 % at the wall and −0.62 % at 0.75 m (the
//! antisymmetric part of two probes, a check beside this case) from the same 4 s, −0.56 / −0.58 %
//! from 30 s; delta nx = 60 read −0.65 % (ζ = 0.0013) from 4 s and −0.93 % (ζ = 0.0020) from
//! 30 s, with 10 s windows scattering by ±0.25 %.

use super::{Case, Config, Measurement, simulate};
use crate::analysis::fit_decay;
use crate::linear::LinearModel;
use crate::model::Model;
use crate::scene::Method;

/// Initial amplitude a [m] of the first mode.
const AMPLITUDE: f64 = 0.05;

pub fn measure(config: Config, fill: f64, duration: f64) -> Result<Measurement, crate::Error> {
    let case = Case {
        name: format!("free decay H={fill} m"),
        error: "|T/T_linear − 1|".into(),
        second: "damping ratio ζ".into(),
    };
    let scene = config.scene(fill);
    let exact = LinearModel::periods(&crate::Scene { method: Method::Linear, ..scene.clone() })[0];
    let run = simulate(Model::with_initial_mode(&scene, AMPLITUDE)?, duration, 0.01, &|_| 0.0, &mut |_| ());
    let t: Vec<f64> = run.outputs.iter().map(|o| o.time).collect();
    let eta: Vec<f64> = run.outputs.iter().map(|o| 0.5 * (o.eta_left - o.eta_right)).collect();
    let figures =
        fit_decay(&t, &eta).map_or((f64::NAN, f64::NAN), |d| ((d.period / exact - 1.0).abs(), d.damping_ratio));
    Ok(Measurement::new(&case, config, figures, &run))
}
