//! Weakly-compressible SPH of the liquid in the tank. The `seed` scheme is the paper's
//! (Güray & Yazıcı 2015, section 2.1): Spiky kernel with h = 4Δx, continuity and momentum with
//! laminar viscosity, Tait equation of state, mirror ghosts on all four walls plus plastic wall
//! collisions, Adams–Bashforth 4 for density and velocity and Heun for positions.
//!
//! One step, in order ([`SphModel::step`]): pressures from densities → ghosts → cell list →
//! rates at tₙ → time step → AB update of ρ and u → Heun update of x → wall collisions → checks →
//! commit. A step that fails its checks is not committed: the model stays at its last good state.
//!
//! Only the pair loops ([`rates`]) run in parallel, shared by the [`Team`] of one `advance`. The
//! per-particle updates are serial: over a few thousand particles, waking the pool's threads costs
//! more than the loop (measured with rayon: the element-wise loops in parallel made one step no
//! faster on one thread and slower on two).

mod cell_list;
mod eos;
mod integrator;
mod kernel;
mod neighbourhood;
mod particles;
mod rates;
mod surface;
mod team;
mod wall_pressure;
mod walls;

use crate::error::{FailureCause, SolverError};
use crate::loads::{Wall, wall_loads};
use crate::model::{Acceleration, Outputs, TankModel, sample, span, step_or_collapse};
use crate::scene::{GhostPressure, Integrator, Method, Scene, StepRule};
use cell_list::CellList;
use eos::{Hydrostatic, Tait};
use integrator::History;
use kernel::{Kernel, SmoothingKernel, Spiky, Wendland};
use neighbourhood::Neighbourhood;
pub use particles::Particles;
use rates::{Dissipation, PairList, RateInputs, Terms};
use serde::{Deserialize, Serialize};
use surface::SurfaceProbe;
use team::Team;
use wall_pressure::PressureProbe;
use walls::Ghosts;

/// Safety distance of the delta scheme's walls [in Δx]: a particle that comes closer while moving
/// towards a wall is stopped there. Particles at rest sit Δx/2 from the walls, so this leaves no
/// gap; it stops the thin jets of roof impacts, whose low pressure the ghosts cannot push back.
const DELTA_COLLISION: f64 = 0.25;

/// Densities outside this band around ρ0 mean the weakly-compressible model has broken down.
const DENSITY_BAND: (f64, f64) = (0.5, 1.5);

/// The scheme-dependent parts of the solver, fixed at construction from the scene.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
enum Scheme {
    /// The paper's: Spiky kernel, AB4 + Heun, plastic collisions at a distance from the walls.
    Seed { collision_distance: f64, hydrostatic_ghosts: bool },
    /// δ-SPH: Wendland kernel, symplectic, walls without a gap.
    Delta(Integrator),
}

/// What a model derives from its scene, fixed at construction.
#[derive(Debug, PartialEq)]
struct Physics {
    scheme: Scheme,
    kernel: Kernel,
    eos: Tait,
    dissipation: Dissipation,
}

impl Physics {
    fn of(scene: &Scene) -> Physics {
        let dx = scene.dx();
        let eos = Tait::new(scene.fluid.density, scene.gravity, scene.fill_height, scene.sph.stiffness);
        match scene.method {
            Method::Delta => {
                let k = Wendland::new(scene.delta.smoothing_ratio * dx);
                let hc = k.h() * eos.sound_speed();
                Physics {
                    scheme: Scheme::Delta(scene.delta.integrator),
                    kernel: Kernel::Wendland(k),
                    eos,
                    dissipation: Dissipation {
                        diffusion: scene.delta.diffusion * hc,
                        artificial_viscosity: scene.delta.artificial_viscosity * hc,
                    },
                }
            }
            _ => Physics {
                scheme: Scheme::Seed {
                    collision_distance: scene.seed.collision_distance * scene.seed.smoothing_ratio * dx,
                    hydrostatic_ghosts: scene.seed.ghost_pressure == GhostPressure::Hydrostatic,
                },
                kernel: Kernel::Spiky(Spiky::new(scene.seed.smoothing_ratio * dx)),
                eos,
                dissipation: Dissipation::default(),
            },
        }
    }
}

/// The SPH model's full state: cloning and (de)serialising it capture everything, so a restored
/// copy continues bit for bit as the original would.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct SphModel {
    scene: Scene,
    scheme: Scheme,
    kernel: Kernel,
    eos: Tait,
    dissipation: Dissipation,
    particles: Particles,
    /// Past rates of the multistep (AB4) integrator; unused by the symplectic one.
    history: History,
    /// Simulated time [s].
    time: f64,
    /// The last step [s] (None before the first step).
    last_dt: Option<f64>,
    /// Base acceleration at the start of the last step, or as sampled by an `advance` to the current
    /// time [m/s²], for the outputs' body force.
    last_ax: f64,
    /// Particles that crossed a wall and were put back, since the start.
    escaped: usize,
    /// The pair loops' buffers (not state: a clone or a restored model starts with empty ones).
    #[serde(skip)]
    work: PairList,
    /// Interacting pairs summed over all rate evaluations, and steps taken (for benchmarks).
    pairs: u64,
    steps: u64,
}

impl SphModel {
    /// The liquid at rest with a flat surface.
    pub fn new(scene: &Scene) -> SphModel {
        Self::with_initial_surface(scene, |_| 0.0)
    }

    /// The liquid at rest with the surface at H + η(x) and hydrostatic pressure under it.
    /// The scene's method must be an SPH one (`seed` or `delta`).
    pub fn with_initial_surface(scene: &Scene, eta: impl Fn(f64) -> f64) -> SphModel {
        Self::with_particles(scene, |rho_of_p, consistent| Particles::lattice(scene, eta, rho_of_p, consistent))
    }

    /// A block of liquid `width` × `height` [m] at rest in the bottom-left corner, hydrostatic
    /// under its free top, the rest of the tank empty: the dam-break column. The scene's
    /// `fill_height` still sets the equation of state (c0 = √(k g H)); give it the block's height.
    pub fn with_initial_block(scene: &Scene, width: f64, height: f64) -> SphModel {
        Self::with_particles(scene, |rho_of_p, consistent| Particles::block(scene, width, height, rho_of_p, consistent))
    }

    /// The model with the particles `build(ρ(p), consistent_mass)` makes, from the inverse of the
    /// equation of state and whether the scheme wants masses consistent with the densities.
    fn with_particles(scene: &Scene, build: impl FnOnce(&dyn Fn(f64) -> f64, bool) -> Particles) -> SphModel {
        let Physics { scheme, kernel, eos, dissipation } = Physics::of(scene);
        SphModel {
            scene: scene.clone(),
            scheme,
            kernel,
            eos,
            dissipation,
            particles: build(&|p| eos.density(p), matches!(scheme, Scheme::Delta(_))),
            history: History::default(),
            time: 0.0,
            last_dt: None,
            last_ax: 0.0,
            escaped: 0,
            work: PairList::default(),
            pairs: 0,
            steps: 0,
        }
    }

    /// The fluid particles, for snapshots.
    pub fn particles(&self) -> ParticleView<'_> {
        ParticleView {
            x: &self.particles.x,
            y: &self.particles.y,
            u: &self.particles.u,
            v: &self.particles.v,
            rho: &self.particles.rho,
            m: &self.particles.m,
            p: pressures(&self.eos, &self.particles),
        }
    }

    /// The scene the model was built from (for `auto`, the resolved one).
    pub fn scene(&self) -> &Scene {
        &self.scene
    }

    /// Whether a restored state (an FMU state read back from bytes) is one a step can run from: a
    /// valid scene, particle arrays of one length, finite values, a rate history of that length,
    /// and the physics its scene gives.
    pub fn check_restored(&self) -> Result<(), String> {
        self.scene.validate().map_err(|e| e.to_string())?;
        let p = &self.particles;
        let n = p.len();
        let arrays = [&p.x, &p.y, &p.u, &p.v, &p.rho, &p.m];
        if n == 0 || arrays.iter().any(|a| a.len() != n) {
            return Err("particle arrays of different lengths, or none".into());
        }
        if arrays.iter().any(|a| a.iter().any(|x| !x.is_finite())) || !self.time.is_finite() {
            return Err("a particle value or the time is not finite".into());
        }
        if self.history.rates.iter().any(|r| r.len() != 3 * n) {
            return Err(format!("a rate history not of the {n} particles"));
        }
        let held = Physics { scheme: self.scheme, kernel: self.kernel, eos: self.eos, dissipation: self.dissipation };
        if held != Physics::of(&self.scene) {
            return Err("a scheme, kernel, equation of state or dissipation other than its scene's".into());
        }
        Ok(())
    }

    /// Interactions (as counted by the rate evaluations: two per fluid pair, one per fluid–ghost
    /// pair) summed over all steps, and the steps taken so far.
    pub fn work(&self) -> (u64, u64) {
        (self.pairs, self.steps)
    }

    /// Threads worth a team for this scene's pair loops: one per two of their tasks (blocks of cell
    /// rows, each a kernel radius tall) that hold the liquid at rest, ghosts below the bottom
    /// included. Dynamic claiming gains little beyond that, and on a machine of many cores the
    /// rest would only spin (at nx = 60, H = 2 m: 6 threads).
    fn team_size(&self) -> usize {
        let r = self.kernel.radius();
        let tasks = ((self.scene.fill_height + r) / r).ceil() as usize;
        tasks.div_ceil(2)
    }

    /// Fluid and ghosts of the state `p` under the base acceleration `a_x`.
    fn neighbourhood(&self, p: &Particles, pressure: &[f64], a_x: f64) -> Neighbourhood {
        let (l, ht) = (self.scene.tank.length, self.scene.tank.height);
        let r = self.kernel.radius();
        let state = self.hydrostatic(a_x);
        let carried = !matches!(self.scheme, Scheme::Seed { hydrostatic_ghosts: false, .. });
        let mut ghosts = Ghosts::default();
        ghosts.build(p, pressure, l, ht, r, carried.then_some(&state));
        let mut nb = Neighbourhood::default();
        let diffused = self.dissipation.diffusion > 0.0;
        nb.build(CellList::new(-r, l + r, -r, ht + r, r), p, pressure, &ghosts, diffused.then_some(&state));
        nb
    }

    /// The hydrostatic state under the base acceleration `a_x`, about the middle of the still surface.
    fn hydrostatic(&self, a_x: f64) -> Hydrostatic {
        let s = &self.scene;
        Hydrostatic { eos: self.eos, body: (-a_x, -s.gravity), still: (0.5 * s.tank.length, s.fill_height) }
    }

    /// The `terms` of the rates of the state `p` at base acceleration `a_x`, the interacting pairs,
    /// and the neighbourhood; for [`Terms::Momentum`] its pairs are kept in `work`.
    fn rates(
        &self,
        team: &Team,
        p: &Particles,
        a_x: f64,
        terms: Terms,
        work: &mut PairList,
    ) -> (Vec<f64>, u64, Neighbourhood) {
        let pressure = pressures(&self.eos, p);
        let nb = self.neighbourhood(p, &pressure, a_x);
        let (rates, pairs) = rates::rates(team, &nb, p, &self.rate_inputs(a_x), terms, work);
        (rates, pairs, nb)
    }

    fn rate_inputs(&self, a_x: f64) -> RateInputs {
        RateInputs {
            kernel: self.kernel,
            viscosity: self.scene.fluid.viscosity,
            body: (-a_x, -self.scene.gravity),
            dissipation: self.dissipation,
            kernel_sum: !self.scene.delta.surface_diffusion
                && self.dissipation.diffusion > 0.0
                && self.scheme == Scheme::Delta(Integrator::SymplecticEuler),
        }
    }

    fn time_step(&self, rates: &[f64]) -> f64 {
        match self.scene.step_rule() {
            StepRule::Fixed(dt) => dt,
            StepRule::Adaptive { cfl } => {
                let n = self.particles.len();
                let length = self.scene.step_length();
                // The largest squared norms, one square root each (hypot per particle cost 3 % of a step).
                let max_norm =
                    |x: &[f64], y: &[f64]| x.iter().zip(y).map(|(x, y)| x * x + y * y).fold(0.0, f64::max).sqrt();
                let speed = max_norm(&self.particles.u, &self.particles.v);
                let accel = max_norm(&rates[n..2 * n], &rates[2 * n..]);
                let nu = self.scene.fluid.viscosity / self.scene.fluid.density;
                let acoustic = length / (self.eos.sound_speed() + speed);
                let force = if accel > 0.0 { (length / accel).sqrt() } else { f64::INFINITY };
                let viscous = if nu > 0.0 { length * length / nu } else { f64::INFINITY };
                cfl * acoustic.min(force).min(viscous)
            }
        }
    }

    /// One step towards a target `remaining` [s] ahead; returns the step taken. A step that would
    /// leave less than a millionth of itself before the target goes all the way instead; an adaptive
    /// step is shortened so that equal steps reach the target.
    fn step(&mut self, team: &Team, remaining: f64, a_x: Acceleration<'_>) -> Result<f64, SolverError> {
        let fail = |cause| SolverError { time: self.time, cause };
        let a_now = a_x(self.time);
        // The symplectic-Euler step starts with the accelerations only, and keeps the neighbourhood
        // and the pairs for its continuity pass at the same positions.
        let terms =
            if self.scheme == Scheme::Delta(Integrator::SymplecticEuler) { Terms::Momentum } else { Terms::All };
        // The pair loops' buffers, kept from step to step (not if the step fails).
        let mut work = std::mem::take(&mut self.work);
        let (rates, pairs, nb) = self.rates(team, &self.particles, a_now, terms, &mut work);
        let mut dt = step_or_collapse(self.time_step(&rates)).map_err(fail)?;
        if dt >= remaining - 1e-6 * dt {
            dt = remaining;
        } else if matches!(self.scene.step_rule(), StepRule::Adaptive { .. }) {
            // Equal steps to the target rather than full ones and a sliver: fewer steps, each within the limit.
            dt = remaining / (remaining / dt).ceil();
        }
        let (mut new, more_pairs, collision) = match self.scheme {
            Scheme::Seed { collision_distance, .. } => {
                let inc = self.history.increments(&rates, self.last_dt, dt);
                (ab4_heun(&self.particles, &inc, dt), 0, collision_distance)
            }
            Scheme::Delta(Integrator::Midpoint) => {
                let (new, pairs) = self.midpoint(team, &rates, dt, a_x(self.time + 0.5 * dt), &mut work);
                (new, pairs, DELTA_COLLISION * self.scene.dx())
            }
            Scheme::Delta(Integrator::SymplecticEuler) => {
                (self.symplectic_euler(team, &rates, dt, a_now, nb, &work), 0, DELTA_COLLISION * self.scene.dx())
            }
        };
        check(&new, &self.eos).map_err(fail)?;
        let (l, ht) = (self.scene.tank.length, self.scene.tank.height);
        self.escaped += walls::collide(&mut new, &self.particles.x, &self.particles.y, l, ht, collision);
        self.particles = new;
        self.work = work;
        if let Scheme::Seed { .. } = self.scheme {
            self.history.push(rates, self.last_dt);
        }
        self.last_dt = Some(dt);
        self.last_ax = a_now;
        self.pairs += pairs + more_pairs;
        self.steps += 1;
        Ok(dt)
    }

    /// Steps until `t_end`, landing on it exactly.
    fn steps_to(&mut self, team: &Team, t_end: f64, a_x: Acceleration<'_>) -> Result<(), SolverError> {
        while self.time < t_end {
            let remaining = t_end - self.time;
            let dt = self.step(team, remaining, a_x)?;
            self.time = if dt == remaining { t_end } else { self.time + dt };
        }
        Ok(())
    }

    /// The symplectic position-Verlet step (as in DualSPHysics): half a step with the rates now,
    /// rates at the midpoint, then the full step from them. The density update
    /// ρⁿ⁺¹ = ρⁿ (2 − ε)/(2 + ε), ε = −(ρ̇/ρ)^½ Δt, is the exact one for a constant divergence.
    fn midpoint(&self, team: &Team, rates: &[f64], dt: f64, a_mid: f64, work: &mut PairList) -> (Particles, u64) {
        let p = &self.particles;
        let n = p.len();
        let h = 0.5 * dt;
        let half = Particles {
            x: (0..n).map(|i| p.x[i] + h * p.u[i]).collect(),
            y: (0..n).map(|i| p.y[i] + h * p.v[i]).collect(),
            u: (0..n).map(|i| p.u[i] + h * rates[n + i]).collect(),
            v: (0..n).map(|i| p.v[i] + h * rates[2 * n + i]).collect(),
            rho: (0..n).map(|i| p.rho[i] + h * rates[i]).collect(),
            m: p.m.clone(),
        };
        let (mid, pairs, _) = self.rates(team, &half, a_mid, Terms::All, work);
        let u: Vec<f64> = (0..n).map(|i| p.u[i] + dt * mid[n + i]).collect();
        let v: Vec<f64> = (0..n).map(|i| p.v[i] + dt * mid[2 * n + i]).collect();
        let new = Particles {
            x: (0..n).map(|i| half.x[i] + h * u[i]).collect(),
            y: (0..n).map(|i| half.y[i] + h * v[i]).collect(),
            rho: (0..n)
                .map(|i| {
                    let eps = -mid[i] / half.rho[i] * dt;
                    p.rho[i] * (2.0 - eps) / (2.0 + eps)
                })
                .collect(),
            u,
            v,
            m: half.m,
        };
        (new, pairs)
    }

    /// The symplectic Euler step: u ← u + Δt u̇(xⁿ, ρⁿ, uⁿ) with the momentum `rates` of the start,
    /// then ρ̇ from the continuity equation with the new velocities over the start's pairs `list` of
    /// the neighbourhood `nb` (the positions have not moved), ρ advanced with the same exact form as
    /// [`SphModel::midpoint`], and x ← x + Δt u.
    fn symplectic_euler(
        &self,
        team: &Team,
        rates: &[f64],
        dt: f64,
        a_now: f64,
        mut nb: Neighbourhood,
        list: &PairList,
    ) -> Particles {
        let p = &self.particles;
        let n = p.len();
        let kicked = Particles {
            u: (0..n).map(|i| p.u[i] + dt * rates[n + i]).collect(),
            v: (0..n).map(|i| p.v[i] + dt * rates[2 * n + i]).collect(),
            ..p.clone()
        };
        nb.set_velocities(&kicked.u, &kicked.v);
        let inputs = self.rate_inputs(a_now);
        if inputs.kernel_sum {
            let weights: Vec<f64> = rates[..n].iter().map(|&sum| rates::surface_weight(sum)).collect();
            nb.set_diffusion_weights(&weights);
        }
        let drho = rates::continuity_over(team, list, &nb, &kicked, &inputs);
        Particles {
            x: (0..n).map(|i| p.x[i] + dt * kicked.u[i]).collect(),
            y: (0..n).map(|i| p.y[i] + dt * kicked.v[i]).collect(),
            rho: (0..n)
                .map(|i| {
                    let eps = -drho[i] / p.rho[i] * dt;
                    p.rho[i] * (2.0 - eps) / (2.0 + eps)
                })
                .collect(),
            ..kicked
        }
    }
}

/// Gauge pressures of all particles from their densities.
fn pressures(eos: &Tait, p: &Particles) -> Vec<f64> {
    p.rho.iter().map(|&r| eos.pressure(r)).collect()
}

/// The seed scheme's update: AB increments of ρ and u (from [`History::increments`]), Heun for x.
fn ab4_heun(old: &Particles, inc: &[f64], dt: f64) -> Particles {
    let n = old.len();
    let rho = (0..n).map(|i| old.rho[i] + inc[i]).collect();
    let u: Vec<f64> = (0..n).map(|i| old.u[i] + inc[n + i]).collect();
    let v: Vec<f64> = (0..n).map(|i| old.v[i] + inc[2 * n + i]).collect();
    Particles {
        x: (0..n).map(|i| old.x[i] + 0.5 * dt * (old.u[i] + u[i])).collect(),
        y: (0..n).map(|i| old.y[i] + 0.5 * dt * (old.v[i] + v[i])).collect(),
        rho,
        u,
        v,
        m: old.m.clone(),
    }
}

/// The stability checks of a new state: finite values and densities within [`DENSITY_BAND`].
fn check(new: &Particles, eos: &Tait) -> Result<(), FailureCause> {
    for (name, a) in
        [("density", &new.rho), ("velocity", &new.u), ("velocity", &new.v), ("position", &new.x), ("position", &new.y)]
    {
        if a.iter().any(|v| !v.is_finite()) {
            return Err(FailureCause::NonFinite(name));
        }
    }
    let (lo, hi) = (DENSITY_BAND.0 * eos.rho0, DENSITY_BAND.1 * eos.rho0);
    match new.rho.iter().find(|&&r| !(lo..=hi).contains(&r)) {
        Some(&r) => Err(FailureCause::DensityBlowUp(r / eos.rho0)),
        None => Ok(()),
    }
}

impl TankModel for SphModel {
    fn time(&self) -> f64 {
        self.time
    }

    fn advance(&mut self, t_end: f64, a_x: Acceleration<'_>) -> Result<(), SolverError> {
        if span(self.time, t_end)? == 0.0 {
            self.last_ax = sample(a_x, t_end, self.time)?;
            return Ok(());
        }
        Team::assemble(self.team_size(), |team| self.steps_to(team, t_end, a_x))
    }

    fn outputs(&self) -> Outputs {
        let pressure = pressures(&self.eos, &self.particles);
        let nb = self.neighbourhood(&self.particles, &pressure, self.last_ax);
        let s = &self.scene;
        let body = (-self.last_ax, -s.gravity);
        let surface = SurfaceProbe {
            kernel: self.kernel,
            rho0: s.fluid.density,
            dx: s.dx(),
            tank_height: s.tank.height,
            method: s.sph.surface,
            laplacian_threshold: s.sph.laplacian_threshold,
            length: s.tank.length,
            wall_slope: -body.0 / body.1,
        };
        let eta = |x: f64| surface.surface_height(&nb, x) - s.fill_height;
        let probe = PressureProbe { kernel: self.kernel, body, method: s.sph.wall_pressure };
        let mut roof_wet = false;
        let loads = wall_loads(s, |wall, x, y| {
            let (p, wet) = probe.pressure(&nb, x, y);
            roof_wet |= wet && wall == Wall::Roof;
            p
        });
        let ke: f64 = (0..self.particles.len())
            .map(|i| 0.5 * self.particles.m[i] * (self.particles.u[i].powi(2) + self.particles.v[i].powi(2)))
            .sum();
        Outputs {
            time: self.time,
            eta_left: eta(0.0),
            eta_right: eta(s.tank.length),
            eta_probes: s.probes.iter().map(|&x| eta(x)).collect(),
            force_left: loads.left,
            force_right: loads.right,
            force_roof: loads.roof,
            force_bottom: loads.bottom,
            force_net_x: loads.net_x,
            force_impulsive: 0.0,
            force_convective: 0.0,
            moment_base: loads.moment,
            roof_pressure_max: loads.roof_pressure_max,
            roof_contact: roof_wet as u8 as f64,
            kinetic_energy: ke * s.tank.width,
            dt: self.last_dt.unwrap_or(0.0),
            particles: self.particles.len() as f64,
            escaped: self.escaped as f64,
        }
    }
}

/// A read-only view of the fluid particles (for VTK snapshots), SI units.
pub struct ParticleView<'a> {
    /// Positions [m] in the tank frame.
    pub x: &'a [f64],
    pub y: &'a [f64],
    /// Velocities [m/s] relative to the tank.
    pub u: &'a [f64],
    pub v: &'a [f64],
    /// Density [kg/m³], mass [kg per metre of width] and pressure [Pa].
    pub rho: &'a [f64],
    pub m: &'a [f64],
    pub p: Vec<f64>,
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The continuity pass over kept pairs gives bitwise the density rates of the full pair loop at
    /// the same state — it only skips the neighbour search and the kernel (with the diffusion at
    /// the surface too, as the full loop has no kernel sum to fade it with).
    #[test]
    fn kept_pairs_give_the_full_loops_density_rates() {
        let mut scene = Scene {
            method: Method::Delta,
            sph: crate::scene::SphSettings { nx: 20, ..Default::default() },
            ..Scene::default()
        };
        scene.delta.surface_diffusion = true;
        let mut model = SphModel::with_initial_surface(&scene, |x| 0.1 * (x - 1.5));
        model.advance(0.2, &|t| 0.5 * t).unwrap();
        let mut list = PairList::default();
        let (all, all_pairs, _) = model.rates(&Team::solo(), &model.particles, 0.1, Terms::All, &mut list);
        let (momentum, pairs, nb) = model.rates(&Team::solo(), &model.particles, 0.1, Terms::Momentum, &mut list);
        let drho = rates::continuity_over(&Team::solo(), &list, &nb, &model.particles, &model.rate_inputs(0.1));
        let n = model.particles.len();
        assert_eq!(drho, all[..n]);
        assert_eq!(momentum[n..], all[n..]);
        assert!(momentum[..n].iter().all(|&r| r == 0.0));
        assert_eq!(pairs, all_pairs);
    }

    /// delta at nx = 30 with `delta.surface_diffusion = false`, the default, set explicitly because
    /// the tests below are about it.
    fn faded_delta() -> Scene {
        let mut scene = Scene {
            method: Method::Delta,
            sph: crate::scene::SphSettings { nx: 30, ..Default::default() },
            ..Scene::default()
        };
        scene.delta.surface_diffusion = false;
        scene
    }

    /// With `delta.surface_diffusion = false` the momentum pass sums the kernel, Σ Vⱼ Wᵢⱼ: 1 in the
    /// bulk of a lattice (the ghosts complete it at the walls and the bottom), about a half on its
    /// surface, so that the diffusion's weight is 1 deep down and 0 on top; with the diffusion at the
    /// surface too the slot stays zero (`kept_pairs_give_the_full_loops_density_rates`).
    #[test]
    fn the_momentum_pass_sums_the_kernel_for_the_surface_weight() {
        let scene = faded_delta();
        let model = SphModel::with_initial_surface(&scene, |_| 0.0);
        let (rates, _, _) =
            model.rates(&Team::solo(), &model.particles, 0.0, Terms::Momentum, &mut PairList::default());
        let p = &model.particles;
        let (dx, top) = (scene.dx(), p.y.iter().fold(0.0, |m: f64, &y| m.max(y)));
        let (mut bulk, mut surface) = (0.0f64, 0.0f64);
        for (i, &sum) in rates[..p.len()].iter().enumerate() {
            let depth = top - p.y[i];
            if depth > model.kernel.radius() {
                bulk = bulk.max((sum - 1.0).abs());
                assert_eq!(rates::surface_weight(sum), 1.0, "depth {depth}: Σ V W = {sum}");
            } else if depth < 0.5 * dx {
                surface = surface.max(sum);
                assert_eq!(rates::surface_weight(sum), 0.0, "surface: Σ V W = {sum}");
            }
        }
        // Measured: 1.2·10⁻³ and 0.69.
        assert!(bulk < 5e-3 && surface < 0.75, "bulk |Σ V W − 1| ≤ {bulk}, surface Σ V W ≤ {surface}");
    }

    /// The weights reach the continuity pass: a ghost carries its particle's, and in a sloshing
    /// state the density rates change on the surface and nowhere two kernel radii below it.
    #[test]
    fn surface_weights_reach_the_diffusion_and_ghosts_carry_their_particles() {
        let scene = faded_delta();
        let mut model = SphModel::with_initial_surface(&scene, |x| 0.1 * (x - 1.5));
        model.advance(0.3, &|_| 0.0).unwrap();
        let mut list = PairList::default();
        let (rates, _, mut nb) = model.rates(&Team::solo(), &model.particles, 0.0, Terms::Momentum, &mut list);
        let inputs = model.rate_inputs(0.0);
        let plain = rates::continuity_over(&Team::solo(), &list, &nb, &model.particles, &inputs);
        let n = model.particles.len();
        let weights: Vec<f64> = rates[..n].iter().map(|&s| rates::surface_weight(s)).collect();
        nb.set_diffusion_weights(&weights);
        for (k, m) in nb.mirror.iter().enumerate() {
            assert_eq!(nb.diffusion_weight[k], weights[m.source as usize]);
        }
        let weighted = rates::continuity_over(&Team::solo(), &list, &nb, &model.particles, &inputs);
        let p = &model.particles;
        let deep = |i: usize| p.y[i] < 1.7 - 2.0 * model.kernel.radius();
        assert!((0..n).filter(|&i| deep(i)).all(|i| weighted[i] == plain[i]), "the bulk's rates changed");
        assert!((0..n).any(|i| weights[i] == 0.0 && weighted[i] != plain[i]), "no surface rate changed");
    }

    /// The team grows with the blocks of cell rows the liquid fills: 6 threads at the paper's
    /// nx = 60 (11 blocks of 0.2 m for 2 m of water and the ghosts below), 21 at nx = 240.
    #[test]
    fn the_team_has_a_thread_per_two_liquid_blocks() {
        let size = |nx| {
            let scene = Scene {
                method: Method::Delta,
                sph: crate::scene::SphSettings { nx, ..Default::default() },
                ..Scene::default()
            };
            SphModel::new(&scene).team_size()
        };
        assert_eq!((size(60), size(240)), (6, 21));
    }

    /// The pair loop (each pair once, in blocks of cell rows) gives the rates of the direct double
    /// sum of the module's equations over every fluid particle and every neighbour, for both
    /// schemes, with viscosity large enough to count and (delta) artificial viscosity on.
    #[test]
    fn pair_loop_matches_the_direct_double_sum() {
        for method in [Method::Seed, Method::Delta] {
            let mut scene =
                Scene { method, sph: crate::scene::SphSettings { nx: 20, ..Default::default() }, ..Scene::default() };
            scene.fluid.viscosity = 5.0;
            scene.delta.artificial_viscosity = 0.05;
            let mut model = SphModel::with_initial_surface(&scene, |x| 0.1 * (x - 1.5));
            model.advance(0.3, &|t| 2.0 * t).unwrap();
            let a_x = 0.7;
            let (rates, _, _) = model.rates(&Team::solo(), &model.particles, a_x, Terms::All, &mut PairList::default());
            let p = &model.particles;
            let nb = model.neighbourhood(p, &pressures(&model.eos, p), a_x);
            let c = model.rate_inputs(a_x);
            let (k, d) = (model.kernel, c.dissipation);
            let eta2 = 0.01 * (k.radius() / if method == Method::Delta { 2.0 } else { 1.0 }).powi(2);
            let n = p.len();
            let mut worst: f64 = 0.0;
            for i in 0..n {
                let q = nb.packed.iter().find(|q| q.x == p.x[i] && q.y == p.y[i]).unwrap();
                let (mut drho, mut ax, mut ay, mut scale) = (0.0, c.body.0, c.body.1, [0f64; 3]);
                for o in &nb.packed {
                    let (dx, dy, du, dv) = (q.x - o.x, q.y - o.y, q.u - o.u, q.v - o.v);
                    let r2 = dx * dx + dy * dy;
                    if r2 == 0.0 || r2 >= k.radius().powi(2) {
                        continue;
                    }
                    let f = k.grad_factor(r2.sqrt());
                    let ux = du * dx + dv * dy;
                    let (rq, ro) = (q.rho(), o.rho());
                    let dynamic = o.rho_dynamic - q.rho_dynamic;
                    let ddrho = o.m * f * ux - 2.0 * d.diffusion * o.m / ro * dynamic * f;
                    let pi =
                        if ux < 0.0 { -d.artificial_viscosity * ux / (0.5 * (rq + ro) * (r2 + eta2)) } else { 0.0 };
                    let pres = -o.m * (q.p_over_rho2 + o.p_over_rho2 + pi) * f;
                    let visc = o.m * 2.0 * c.viscosity / (rq * ro) * f * r2 / (r2 + eta2);
                    let (dax, day) = (pres * dx + visc * du, pres * dy + visc * dv);
                    (drho, ax, ay) = (drho + ddrho, ax + dax, ay + day);
                    scale = [scale[0] + ddrho.abs(), scale[1] + dax.abs(), scale[2] + day.abs()];
                }
                for (got, want, s) in
                    [(rates[i], drho, scale[0]), (rates[n + i], ax, scale[1]), (rates[2 * n + i], ay, scale[2])]
                {
                    worst = worst.max((got - want).abs() / s.max(1e-300));
                }
            }
            assert!(worst < 1e-12, "{method:?}: largest difference {worst:e} of the sum of |terms|");
        }
    }
}

#[cfg(test)]
mod pass_timing {
    use super::*;

    /// Times the passes of one step on a sloshing state (nx from `MB_NX`, default 60), the fastest of
    /// 300 runs of each, for side-by-side comparisons of two builds (docs/speed.md):
    /// `MB_NX=120 cargo test --release --lib time_pair_loops -- --ignored --nocapture`.
    #[test]
    #[ignore]
    fn time_pair_loops() {
        let nx: usize = std::env::var("MB_NX").ok().and_then(|s| s.parse().ok()).unwrap_or(60);
        let scene = Scene {
            method: Method::Delta,
            sph: crate::scene::SphSettings { nx, ..Default::default() },
            ..Scene::default()
        };
        let mut model = SphModel::with_initial_surface(&scene, |x| 0.1 * (x - 1.5));
        model.advance(0.05, &|t| 0.5 * t).unwrap();
        let team = Team::solo();
        let mut best = [f64::INFINITY; 4];
        let time = |best: &mut f64, f: &mut dyn FnMut()| {
            let t0 = std::time::Instant::now();
            f();
            *best = best.min(t0.elapsed().as_secs_f64() * 1e3);
        };
        let p = &model.particles;
        let pressure = pressures(&model.eos, p);
        let nb = model.neighbourhood(p, &pressure, 0.1);
        let mut list = PairList::default();
        let (_, pairs) =
            rates::rates(&team, &nb, &model.particles, &model.rate_inputs(0.1), Terms::Momentum, &mut list);
        for _ in 0..300 {
            time(&mut best[0], &mut || {
                std::hint::black_box(model.neighbourhood(p, &pressure, 0.1));
            });
            time(&mut best[1], &mut || {
                std::hint::black_box(rates::rates(
                    &team,
                    &nb,
                    &model.particles,
                    &model.rate_inputs(0.1),
                    Terms::Momentum,
                    &mut list,
                ));
            });
            time(&mut best[2], &mut || {
                std::hint::black_box(rates::continuity_over(
                    &team,
                    &list,
                    &nb,
                    &model.particles,
                    &model.rate_inputs(0.1),
                ));
            });
            time(&mut best[3], &mut || {
                std::hint::black_box(rates::rates(
                    &team,
                    &nb,
                    &model.particles,
                    &model.rate_inputs(0.1),
                    Terms::All,
                    &mut list,
                ));
            });
        }
        eprintln!(
            "MB nx={nx} ({pairs} interactions): neighbourhood {:.3} ms, momentum {:.3} ms, continuity {:.3} ms, all {:.3} ms",
            best[0], best[1], best[2], best[3]
        );
    }
}
