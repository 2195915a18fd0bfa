//! A small harmonic base acceleration a_x = A r(t) sin(ωt) at ω = r·ω1 below, near (0.9) and above
//! the first sloshing mode of the 3 m tank at H = 2 m, from rest. The figure is the steady (forced)
//! amplitude at the wall against linear theory's frequency response.
//!
//! The forcing is ramped in, r(t) = (1 − cos(πt/T_ramp))/2 over `ramp` seconds, and the amplitude is
//! fitted over the following `window` seconds by [`forced_amplitude`] (forced sine plus free
//! oscillation in the first three modes). Without the ramp, the start-up transient is as large as the
//! forced response and never dies out (no damping to speak of); near resonance the two are 0.1 ω1
//! apart, less than half a beat within an affordable run, and splitting them was measured to be
//! ill-conditioned (delta nx = 30 at 0.9 ω1: +8.8 % from rest, −9.4 % ramped, the latter as linear
//! theory predicts from the scheme's period error).
//!
//! What is fitted is the antisymmetric part (η(x) − η(L − x))/2, the part a horizontal forcing
//! drives: linear theory has nothing else, and the fit's free modes (n = 1, 3, 5) are antisymmetric.
//! The raw elevation of an SPH run also holds symmetric modes (n = 2, 4: its particle noise and the
//! second-order response), and mode 2 lies 0.43 rad/s from the 1.3 ω1 forcing: left in, 10 s
//! windows of η_left scattered over 2.0–7.9 % (delta nx = 30), of the antisymmetric part 4.5–5.7 %.
//!
//! A is chosen per frequency so that linear theory's steady wall amplitude is [`RESPONSE`]: large
//! against the particles' noise at the wall (≈1 mm at nx = 60), small enough for linear theory
//! (k a ≈ 0.02). The second figure is the same error at [`INTERIOR`], two kernel radii and more from
//! the wall at every resolution run: it shows the bulk's error apart from the wall's.

use super::{Case, Config, Measurement, simulate};
use crate::analysis::forced_amplitude;
use crate::linear::LinearModel;
use crate::model::Model;
use crate::scene::Method;

/// Linear theory's steady wall amplitude [m] at the chosen forcing.
pub const RESPONSE: f64 = 0.02;
/// Where the second figure is taken [m from the left wall].
pub const INTERIOR: f64 = 0.75;
/// Still-water depth [m].
const FILL: f64 = 2.0;
/// How far (relative) a scheme's mode frequencies may be off linear theory's, for the fit's scan.
const SPREAD: f64 = 0.03;

pub fn measure(config: Config, ratio: f64, ramp: f64, window: f64) -> Result<Measurement, crate::Error> {
    let case = Case {
        name: format!("harmonic ω={ratio}ω1"),
        error: "|η_steady/η_steady,linear − 1|".into(),
        second: format!("same at x = {INTERIOR} m"),
    };
    let mut scene = config.scene(FILL);
    scene.probes = vec![INTERIOR, scene.tank.length - INTERIOR];
    let linear_scene = crate::Scene { method: Method::Linear, ..scene.clone() };
    let periods = LinearModel::periods(&linear_scene);
    let free = [0, 1, 2].map(|k| std::f64::consts::TAU / periods[k]);
    let omega = ratio * free[0];
    let forcing = |amplitude: f64| {
        move |t: f64| {
            let r = if t < ramp { 0.5 * (1.0 - (std::f64::consts::PI * t / ramp).cos()) } else { 1.0 };
            amplitude * r * (omega * t).sin()
        }
    };
    // Steady amplitudes of the antisymmetric parts at the wall and at the interior probe.
    let steady = |run: &super::Timed| {
        let after: Vec<_> = run.outputs.iter().filter(|o| o.time > ramp).collect();
        let t: Vec<f64> = after.iter().map(|o| o.time).collect();
        let fit = |eta: Vec<f64>| forced_amplitude(&t, &eta, omega, free, SPREAD).unwrap_or(f64::NAN);
        let (wall, interior): (Vec<f64>, Vec<f64>) =
            after.iter().map(|o| (0.5 * (o.eta_left - o.eta_right), 0.5 * (o.eta_probes[0] - o.eta_probes[1]))).unzip();
        (fit(wall), fit(interior))
    };
    let linear = |amplitude| -> Result<super::Timed, crate::Error> {
        Ok(simulate(Model::new(&linear_scene)?, ramp + window, 0.01, &forcing(amplitude), &mut |_| ()))
    };
    // Linear theory is linear: one run at unit amplitude gives the amplitude of the wanted response.
    let amplitude = RESPONSE / steady(&linear(1.0)?).0;
    let (wall, interior) = steady(&linear(amplitude)?);
    let run = simulate(Model::new(&scene)?, ramp + window, 0.01, &forcing(amplitude), &mut |_| ());
    let (sph_wall, sph_interior) = steady(&run);
    Ok(Measurement::new(&case, config, ((sph_wall / wall - 1.0).abs(), (sph_interior / interior - 1.0).abs()), &run))
}
