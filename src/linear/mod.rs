//! Linear potential-flow modal model of the rectangular tank under horizontal base acceleration.
//!
//! The surface is η(x, t) = Σ q_n(t) cos(k_n x) over the antisymmetric modes n = 1, 3, 5, … plus the
//! quasi-static response of the modes not kept (see `pressure::elevation`; see
//! [`modes`]). In the tank frame the liquid feels the body force −a_x, and each mode obeys
//!
//! q̈_n + 2ζ ω_n q̇_n + ω_n² q_n = (ω_n²/g) · 4L/(n²π²) · a_x(t),
//!
//! so a constant a_x gives the tilted static surface η = −(a_x/g)(x − L/2) (the liquid piles up on the
//! left for a_x > 0). Each mode is stepped exactly for piecewise-linear a_x (module `oscillator`); the
//! pressure is hydrostatic + impulsive + convective (module `pressure`) and the wall loads come from the
//! shared midpoint rule of [`crate::loads`], like every other model's.

pub mod modes;
pub(crate) mod oscillator;
mod pressure;

use crate::error::{FailureCause, SolverError};
use crate::loads::wall_loads;
use crate::model::{Acceleration, Outputs, TankModel, sample, span, step_or_collapse};
use crate::scene::Scene;
use modes::Mode;
use oscillator::Propagator;
use pressure::{Pressure, elevation, pressure};
use serde::{Deserialize, Serialize};

/// Sub-steps per period of the shortest kept mode (the step is exact for piecewise-linear a_x; this
/// bounds the error of sampling a general a_x(t) at the sub-step ends).
const SUBSTEPS_PER_PERIOD: f64 = 20.0;

/// Points along the surface per kept mode for the roof-contact check (plus one, so both walls are on it).
const CONTACT_POINTS_PER_MODE: usize = 4;

/// The modal model's full state: the scene it was built for, the modal amplitudes and velocities.
/// Cloning it and (de)serialising it with serde capture everything, so a restored copy continues
/// exactly as the original would.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct LinearModel {
    /// Boxed: the scene is large and the model is moved around inside [`crate::Model`].
    scene: Box<Scene>,
    /// The kept modes (derived from `scene`, stored so that restoring needs no recomputation).
    modes: Vec<Mode>,
    /// Simulated time [s].
    time: f64,
    /// Modal amplitudes q_n [m] (η = Σ q_n cos(k_n x)).
    q: Vec<f64>,
    /// Their rates q̇_n [m/s].
    q_dot: Vec<f64>,
    /// Base acceleration a_x at `time` [m/s²]: the last value `advance` sampled (0 before any),
    /// used for the impulsive pressure in the outputs.
    a_x: f64,
    /// Last internal sub-step [s] (0 before any step).
    dt: f64,
    /// Set once η has reached the roof anywhere; never cleared.
    roof_contact: bool,
}

impl LinearModel {
    /// Whether a restored state (an FMU state read back from bytes) is one a step can run from: a
    /// valid scene, an amplitude and a rate per kept mode, finite values, the modes its scene gives.
    pub fn check_restored(&self) -> Result<(), String> {
        self.scene.validate().map_err(|e| e.to_string())?;
        let n = self.modes.len();
        if n == 0 || self.q.len() != n || self.q_dot.len() != n {
            return Err(format!("{} modes with {} amplitudes and {} rates", n, self.q.len(), self.q_dot.len()));
        }
        if self.q.iter().chain(&self.q_dot).chain([&self.time, &self.a_x]).any(|x| !x.is_finite()) {
            return Err("a modal amplitude, the time or a_x is not finite".into());
        }
        if self.modes != modes::modes(&self.scene) {
            return Err("modes other than its scene's".into());
        }
        Ok(())
    }

    /// The model at rest at t = 0 with a flat surface. The scene must be valid ([`Scene::validate`]).
    pub fn new(scene: &Scene) -> Self {
        let modes = modes::modes(scene);
        let n = modes.len();
        LinearModel {
            scene: Box::new(scene.clone()),
            modes,
            time: 0.0,
            q: vec![0.0; n],
            q_dot: vec![0.0; n],
            a_x: 0.0,
            dt: 0.0,
            roof_contact: false,
        }
    }

    /// The model at rest at t = 0 with the first mode displaced, η(x) = `amplitude`·cos(πx/L) [m]:
    /// the free-decay case.
    pub fn with_initial_mode(scene: &Scene, amplitude: f64) -> Self {
        let mut model = Self::new(scene);
        if let Some(q1) = model.q.first_mut() {
            *q1 = amplitude;
        }
        model.check_roof_contact();
        model
    }

    /// Natural periods T_n = 2π/ω_n [s] of the scene's kept modes n = 1, 3, 5, …, longest first.
    pub fn periods(scene: &Scene) -> Vec<f64> {
        modes::modes(scene).iter().map(Mode::period).collect()
    }

    /// The longest sub-step [s]: 1/20 of the shortest kept period.
    fn max_substep(&self) -> f64 {
        self.modes.last().map_or(f64::INFINITY, |m| m.period() / SUBSTEPS_PER_PERIOD)
    }

    /// Latches `roof_contact` once η ≥ roof clearance (tank height − H) at any of the 4N + 1 points.
    fn check_roof_contact(&mut self) {
        let clearance = self.scene.tank.height - self.scene.fill_height;
        // Cheap bound first: |η| ≤ Σ |q_n| + |a_x|/g · L (the quasi-static correction is below L|a_x|/g).
        let bound =
            self.q.iter().map(|q| q.abs()).sum::<f64>() + self.a_x.abs() / self.scene.gravity * self.scene.tank.length;
        if self.roof_contact || bound < clearance {
            return;
        }
        let points = CONTACT_POINTS_PER_MODE * self.modes.len();
        let l = self.scene.tank.length;
        self.roof_contact = (0..=points)
            .any(|j| elevation(&self.scene, &self.modes, &self.q, self.a_x, l * j as f64 / points as f64) >= clearance);
    }

    /// Whether linear theory's wave has left the tank — its surface at the roof (ever: the flag
    /// latches) or at a wall down to the bottom now — and which: past it the results are not the
    /// liquid's.
    pub fn beyond_validity(&self) -> Option<&'static str> {
        let s = &self.scene;
        let lowest = [0.0, s.tank.length]
            .map(|x| elevation(s, &self.modes, &self.q, self.a_x, x))
            .into_iter()
            .fold(f64::INFINITY, f64::min);
        if self.roof_contact {
            Some("reached the roof")
        } else if lowest <= -s.fill_height {
            Some("fell to the bottom")
        } else {
            None
        }
    }

    /// Kinetic energy of the relative flow [J]: ½ρW ∮ φ ∂φ/∂n over the surface
    /// = ½ρW Σ q̇_n² L/(2 k_n tanh(k_n H)) = ρ W g L/4 · Σ q̇_n²/ω_n².
    fn kinetic_energy(&self) -> f64 {
        let s = &self.scene;
        let sum: f64 = self.modes.iter().zip(&self.q_dot).map(|(m, v)| (v / m.omega).powi(2)).sum();
        0.25 * s.fluid.density * s.tank.width * s.gravity * s.tank.length * sum
    }

    fn fail(&self, cause: FailureCause) -> SolverError {
        SolverError { time: self.time, cause }
    }
}

impl TankModel for LinearModel {
    fn time(&self) -> f64 {
        self.time
    }

    /// Sub-steps uniformly, each at most 1/20 of the shortest kept period, sampling `a_x` at
    /// `time()` and at every sub-step end (the last one exactly `t_end`); the result is exact when
    /// a_x is linear between the samples. `t_end == time()` only samples a_x there.
    fn advance(&mut self, t_end: f64, a_x: Acceleration<'_>) -> Result<(), SolverError> {
        let (t0, span) = (self.time, span(self.time, t_end)?);
        if span == 0.0 {
            self.a_x = sample(a_x, t_end, self.time)?;
            return Ok(());
        }
        // Parameters the scene accepts can give periods no sub-step resolves (gravity 10³⁰⁰ m/s²:
        // some 10¹⁴⁸ sub-steps to a hundredth of a second): fail at once, as a collapsed SPH step does.
        let substep = step_or_collapse(self.max_substep()).map_err(|cause| self.fail(cause))?;
        let steps = (span / substep).ceil().max(1.0);
        let h = span / steps;
        let (zeta, g) = (self.scene.linear.damping_ratio, self.scene.gravity);
        let propagators: Vec<Propagator> = self.modes.iter().map(|m| Propagator::new(m.omega, zeta, h)).collect();
        let mut a0 = sample(a_x, t0, self.time)?;
        let steps = steps as u64;
        for i in 1..=steps {
            let t1 = if i == steps { t_end } else { t0 + span * (i as f64 / steps as f64) };
            let a1 = sample(a_x, t1, self.time)?;
            // Quasi-static responses participation·a/g at both ends, stepped on copies so that a
            // failure leaves the last good state.
            let (s0, s1) = (a0 / g, a1 / g);
            let (mut q, mut q_dot) = (self.q.clone(), self.q_dot.clone());
            for (((p, m), q), v) in propagators.iter().zip(&self.modes).zip(&mut q).zip(&mut q_dot) {
                (*q, *v) = p.step(*q, *v, m.participation * s0, m.participation * s1);
            }
            if q.iter().chain(&q_dot).any(|x| !x.is_finite()) {
                return Err(self.fail(FailureCause::NonFinite("modal amplitudes")));
            }
            (self.q, self.q_dot) = (q, q_dot);
            (self.time, self.a_x, self.dt) = (t1, a1, h);
            self.check_roof_contact();
            a0 = a1;
        }
        Ok(())
    }

    fn outputs(&self) -> Outputs {
        let s = &self.scene;
        let at = |x, y| pressure(s, &self.modes, &self.q, self.a_x, x, y);
        // The parts are integrated by the same rule as the total; the pressures found for the total
        // are reused for them (falling back to evaluating any point that does not match).
        let mut found = Vec::with_capacity(4 * s.wall_points);
        let total = wall_loads(s, |_, x, y| {
            let p = at(x, y);
            found.push((x, y, p));
            p.total()
        });
        let part = |select: fn(&Pressure) -> f64| {
            let mut known = found.iter();
            wall_loads(s, |_, x, y| match known.next() {
                Some((kx, ky, p)) if (*kx, *ky) == (x, y) => select(p),
                _ => select(&at(x, y)),
            })
        };
        let impulsive = part(|p| p.impulsive);
        let convective = part(|p| p.convective);
        let eta = |x| elevation(s, &self.modes, &self.q, self.a_x, x);
        Outputs {
            time: self.time,
            eta_left: eta(0.0),
            eta_right: eta(s.tank.length),
            eta_probes: s.probes.iter().map(|&x| eta(x)).collect(),
            force_left: total.left,
            force_right: total.right,
            force_roof: 0.0,
            force_bottom: total.bottom,
            force_net_x: total.net_x,
            force_impulsive: impulsive.net_x,
            force_convective: convective.net_x,
            moment_base: total.moment,
            roof_pressure_max: 0.0,
            roof_contact: if self.roof_contact { 1.0 } else { 0.0 },
            kinetic_energy: self.kinetic_energy(),
            dt: self.dt,
            particles: 0.0,
            escaped: 0.0,
        }
    }
}
