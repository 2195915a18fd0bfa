//! The scene: tank geometry, fluid, gravity and the chosen method with its settings.
//!
//! Units are SI throughout: metres, kilograms, seconds, pascals. The scene is read from TOML or JSON
//! (every field has a documented default, so an empty file is the paper's tank at H = 2 m) and
//! validated once by [`Scene::validate`], whose errors name the field, the value and what is allowed.

use crate::bounds;
use serde::{Deserialize, Serialize};
use std::ops::RangeBounds;

/// The rigid rectangular tank. The model is 2-D in the x–y plane; `width` is the out-of-plane
/// thickness that turns forces per metre into forces [N].
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Tank {
    /// Inner length along x [m] (the paper: 3 m).
    pub length: f64,
    /// Inner height from the bottom to the roof [m] (the paper: 3 m).
    pub height: f64,
    /// Out-of-plane width [m]: forces are reported for this width (default 1 m).
    pub width: f64,
}

impl Default for Tank {
    fn default() -> Self {
        Tank { length: 3.0, height: 3.0, width: 1.0 }
    }
}

/// The stored liquid.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Fluid {
    /// Rest density ρ0 [kg/m³].
    pub density: f64,
    /// Dynamic viscosity μ [Pa·s].
    pub viscosity: f64,
}

impl Default for Fluid {
    fn default() -> Self {
        Fluid { density: 1000.0, viscosity: 0.001 }
    }
}

/// Which model of the liquid to run.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize, clap::ValueEnum)]
#[serde(rename_all = "lowercase")]
pub enum Method {
    /// Potential-flow modal superposition: exact for small waves, microseconds per step.
    Linear,
    /// The paper's weakly-compressible SPH scheme (Güray & Yazıcı 2015, section 2.1).
    Seed,
    /// δ-SPH: Wendland C2 kernel, density diffusion of the departure from hydrostatic, mirror walls with
    /// hydrostatic ghost pressure and no gap, symplectic time integration.
    Delta,
    /// The cheapest model whose measured error is within the tolerance (see `slosh::auto`): `linear`
    /// for small waves, else `nonlinear` if it follows the whole excitation (slosh run; the FMU,
    /// which cannot run its input ahead, skips it), else `delta` at a sufficient resolution.
    Auto,
    /// Fully nonlinear potential flow (a conformal map of the liquid, see `slosh::nonlinear`):
    /// steep waves that neither break nor reach the roof; says so when a scene is beyond it.
    // Listed last: the FMU's enumeration items are numbered in this order.
    Nonlinear,
}

impl Method {
    pub fn name(self) -> &'static str {
        match self {
            Method::Linear => "linear",
            Method::Nonlinear => "nonlinear",
            Method::Seed => "seed",
            Method::Delta => "delta",
            Method::Auto => "auto",
        }
    }

    /// Whether the method is an SPH scheme (`seed`, `delta`): particles, an SPH time step.
    pub fn is_sph(self) -> bool {
        matches!(self, Method::Seed | Method::Delta)
    }

    /// The CFL number of an SPH scheme's adaptive step when `sph.cfl` is unset (delta's default
    /// step, `auto`'s choices): half its measured blow-up limit or less (docs/stability.svg) —
    /// seed 0.3 (stable to 0.5, fails at 0.8), delta 1.5 (symplectic Euler, stable to 2 at every
    /// h/Δx, fails at 3; at h = 2Δx the record, decay and harmonic errors at 1.5 are those at 1
    /// within about a point, docs/accuracy.md).
    pub fn working_cfl(self) -> f64 {
        if self == Method::Delta { 1.5 } else { 0.3 }
    }
}

/// How the SPH time step is chosen.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize, clap::ValueEnum)]
#[serde(rename_all = "lowercase")]
pub enum TimeStepPolicy {
    /// The method's own (default): seed fixed at the paper's Δt, delta adaptive at its working CFL.
    Auto,
    /// A constant Δt = `sph.dt` (the paper: 1.25·10⁻⁴ s).
    Fixed,
    /// Δt from the acoustic, force and viscous limits, times `sph.cfl`.
    Adaptive,
}

/// The SPH time step a scene runs at: its policy and CFL number resolved for its method
/// ([`Scene::step_rule`]).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum StepRule {
    /// A constant Δt [s].
    Fixed(f64),
    /// Δt = cfl · the acoustic, force and viscous limits.
    Adaptive { cfl: f64 },
}

impl StepRule {
    /// The rule for people: `fixed` or e.g. `cfl=0.3` (benchmark tables, CSV).
    pub fn label(self) -> String {
        match self {
            StepRule::Fixed(_) => "fixed".into(),
            StepRule::Adaptive { cfl } => format!("cfl={cfl}"),
        }
    }
}

/// How the free-surface elevation is found from the particles.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize, clap::ValueEnum)]
#[serde(rename_all = "lowercase")]
pub enum SurfaceDetection {
    /// Where the kernel-summed density along a vertical line falls to half of ρ0 (default: monotone,
    /// no tuned threshold, independent of resolution).
    Density,
    /// The paper's method: zero crossing of ∇²ρ below the first node where |∇²ρ| exceeds a threshold.
    Laplacian,
}

/// How wall pressure is interpolated from the particles.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize, clap::ValueEnum)]
#[serde(rename_all = "lowercase")]
pub enum WallPressure {
    /// Shepard-normalised interpolation with the body-force correction of Adami et al. (2012):
    /// p_w = Σ (p_j + ρ_j b·(x_w − x_j)) W V_j / Σ W V_j. Default: exact for hydrostatics.
    Corrected,
    /// The paper's eq. (9): p_w = Σ p_j W m_j/ρ_j over fluid and ghost particles.
    Paper,
}

/// The pressure given to the ghost (mirror) particles behind the walls.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize, clap::ValueEnum)]
#[serde(rename_all = "lowercase")]
pub enum GhostPressure {
    /// The paper: the mirrored particle's own pressure. The pressure field is then even across the
    /// wall, which under gravity leaves the near-wall layer short of support: at rest the liquid
    /// settles with the pressure at the bottom some 5 % above ρ0 g H.
    Mirror,
    /// The particle's pressure carried hydrostatically to the ghost, p + ρ b·(x_ghost − x), b the
    /// body force per unit mass: the pressure gradient is continued through the wall.
    Hydrostatic,
}

/// Settings shared by the SPH schemes. Defaults are the paper's.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct SphSettings {
    /// Particles along the tank length; Δx = L / nx (the paper: 60).
    pub nx: usize,
    /// Time-step policy (default `auto`: seed fixed at `dt`, delta adaptive at its working CFL).
    pub time_step: TimeStepPolicy,
    /// Fixed time step [s] (the paper: 1.25·10⁻⁴ s).
    pub dt: f64,
    /// Courant number of the adaptive policy: Δt = cfl · min(ℓ / (c0 + |u|max), √(ℓ / |a|max), ℓ²/ν),
    /// ℓ = [`Scene::step_length`] (Δx, or for delta h / 1.5). Unset (default): the method's
    /// [`Method::working_cfl`], seed 0.3, delta 1.5. Measured limits (docs/stability.svg): seed
    /// stable to 0.5, delta (symplectic Euler) to 2.
    pub cfl: Option<f64>,
    /// Stiffness factor k of the equation of state, B = k ρ0 g H / γ, i.e. c0 = √(k g H)
    /// (the paper: 200).
    pub stiffness: f64,
    /// Free-surface detection method.
    pub surface: SurfaceDetection,
    /// Threshold on |∇²ρ| [kg/m⁵] of the `laplacian` surface detection (the paper: 350).
    pub laplacian_threshold: f64,
    /// Wall-pressure interpolation.
    pub wall_pressure: WallPressure,
}

impl Default for SphSettings {
    fn default() -> Self {
        SphSettings {
            nx: 60,
            time_step: TimeStepPolicy::Auto,
            dt: 1.25e-4,
            cfl: None,
            stiffness: 200.0,
            surface: SurfaceDetection::Density,
            laplacian_threshold: 350.0,
            wall_pressure: WallPressure::Corrected,
        }
    }
}

/// Settings of the paper's `seed` scheme. Defaults are the paper's.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct SeedSettings {
    /// Smoothing length over particle spacing, h/Δx (the paper: 4).
    pub smoothing_ratio: f64,
    /// Distance from a wall, in units of h, at which the plastic collision of eq. (8) puts a
    /// particle back (the paper: 0.25).
    pub collision_distance: f64,
    /// Pressure of the ghost particles (the paper: mirror).
    pub ghost_pressure: GhostPressure,
}

impl Default for SeedSettings {
    fn default() -> Self {
        SeedSettings { smoothing_ratio: 4.0, collision_distance: 0.25, ghost_pressure: GhostPressure::Mirror }
    }
}

/// The h/Δx at which delta's step length [`Scene::step_length`] is Δx.
const DELTA_STEP_RATIO: f64 = 1.5;

/// Settings of the `delta` scheme.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct DeltaSettings {
    /// Smoothing length over particle spacing, h/Δx; the Wendland support is 2h. Default 2: at
    /// nx = 60 and CFL 1 its record error is half of 1.5's in η and under half in F_x (22 / 12 %
    /// against 44 / 26 %) and its period error 0.38 % against 0.95 % (H = 2 m, docs/accuracy.csv);
    /// a step costs ≈ 1.8× (the pairs grow as h²) and is 4/3 as long, 1.19× the instructions per
    /// simulated second at the same CFL (docs/accuracy.md, *Why delta's defaults*).
    pub smoothing_ratio: f64,
    /// Density-diffusion coefficient δ of the δ-SPH term (Molteni & Colagrossi 2009), usually 0.1.
    pub diffusion: f64,
    /// Artificial-viscosity coefficient α (Monaghan 1992); 0 leaves only the laminar viscosity.
    pub artificial_viscosity: f64,
    /// Time integration.
    pub integrator: Integrator,
    /// Whether the density diffusion acts at the free surface too. `false` (default) fades it out
    /// where the kernel is truncated (by the kernel sum Σ Vⱼ Wᵢⱼ, 1 in the bulk: full weight from
    /// 0.95, none below 0.8): measured at nx = 30 and 60, it stops the detected level's rise at rest,
    /// halves the numerical damping and cuts the record's η error at nx = 60 by a fifth
    /// (docs/design-notes.md). `false` needs the symplectic integrator (its momentum pass sums the kernel); the
    /// midpoint integrator takes `true`.
    pub surface_diffusion: bool,
}

impl Default for DeltaSettings {
    fn default() -> Self {
        DeltaSettings {
            smoothing_ratio: 2.0,
            diffusion: 0.1,
            artificial_viscosity: 0.0,
            integrator: Integrator::SymplecticEuler,
            surface_diffusion: false,
        }
    }
}

/// Time integration of the `delta` scheme.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Integrator {
    /// Position Verlet as in DualSPHysics' "symplectic": positions drift half a step, velocity and
    /// density are advanced with the rates at the midpoint, predicted with the rates at the start —
    /// two rate evaluations per step, second order.
    Midpoint,
    /// Symplectic (semi-implicit) Euler: the velocity is kicked with the momentum rates at the start,
    /// then the density (continuity with the new velocities, same positions) and the positions follow
    /// from the new velocity — one neighbour search per step, the continuity pass over its kept pairs;
    /// symplectic, and for the acoustic (ρ, u) pair the staggered leapfrog, stable to ωΔt = 2
    /// (measured: CFL 2). 1.5× cheaper per step than `midpoint`, at the same accuracy.
    SymplecticEuler,
}

/// Settings of method `auto`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct AutoSettings {
    /// Relative error the chosen model may have, on the scale of the record case's NRMS error (an FMU
    /// uses the experiment's tolerance if given). 0.2 by default: a round figure just above the most
    /// accurate measured SPH configuration's record error (nx = 120, 0.174), so that it is met.
    pub tolerance: f64,
    /// Expected wave amplitude at the walls [m], when no record is at hand to predict it (FMU).
    pub expected_amplitude: f64,
}

impl Default for AutoSettings {
    fn default() -> Self {
        AutoSettings { tolerance: 0.2, expected_amplitude: 0.1 }
    }
}

/// Settings of the nonlinear potential-flow model.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct NonlinearSettings {
    /// Resolution N: grid intervals along the tank and cosine modes of the surface. The error
    /// falls spectrally in free oscillation and algebraically under a base acceleration (the
    /// surface meets the walls at an angle); the cost grows as N log N per step.
    pub modes: usize,
    /// Error allowed per time step, relative to the depth (surface) and to H√(gH) (potential).
    pub tolerance: f64,
    /// Laminar boundary-layer damping of every mode (`slosh::nonlinear::damping`), off by
    /// default: ideal potential flow does not decay.
    pub boundary_layer_damping: bool,
}

impl Default for NonlinearSettings {
    fn default() -> Self {
        NonlinearSettings { modes: 128, tolerance: 1e-7, boundary_layer_damping: false }
    }
}

/// Settings of the linear modal model.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct LinearSettings {
    /// Number of antisymmetric sloshing modes (n = 1, 3, 5, …) kept in the superposition.
    pub modes: usize,
    /// Viscous damping ratio ζ of every mode (0 = ideal potential flow).
    pub damping_ratio: f64,
}

impl Default for LinearSettings {
    fn default() -> Self {
        LinearSettings { modes: 16, damping_ratio: 0.0 }
    }
}

/// Everything that defines one tank simulation, independent of the excitation.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Scene {
    pub tank: Tank,
    /// Still-water depth H [m], 0 < H < tank height.
    pub fill_height: f64,
    pub fluid: Fluid,
    /// Magnitude of gravity g [m/s²], acting in −y.
    pub gravity: f64,
    /// x positions [m] of extra elevation probes, 0 ≤ x ≤ L (the walls are always observed).
    pub probes: Vec<f64>,
    /// Number of uniformly spaced pressure points on each wall used for forces.
    pub wall_points: usize,
    /// Model of the liquid; `auto` by default: the cheapest model whose measured error is within
    /// `auto.tolerance` (`seed`, the paper's scheme, only when named).
    pub method: Method,
    pub sph: SphSettings,
    pub seed: SeedSettings,
    pub delta: DeltaSettings,
    pub linear: LinearSettings,
    pub nonlinear: NonlinearSettings,
    pub auto: AutoSettings,
}

impl Default for Scene {
    fn default() -> Self {
        Scene {
            tank: Tank::default(),
            fill_height: 2.0,
            fluid: Fluid::default(),
            gravity: 9.81,
            probes: Vec::new(),
            wall_points: 120,
            method: Method::Auto,
            sph: SphSettings::default(),
            seed: SeedSettings::default(),
            delta: DeltaSettings::default(),
            auto: AutoSettings::default(),
            linear: LinearSettings::default(),
            nonlinear: NonlinearSettings::default(),
        }
    }
}

impl Scene {
    /// The scene as JSON without the sections its method never reads (e.g. `delta` for a seed run), so
    /// that a key derived from it — a sweep case's file name — survives changes to other methods' settings.
    pub fn settings_read(&self) -> serde_json::Value {
        let mut json = serde_json::to_value(self).expect("a scene always serialises");
        let unread: &[&str] = match self.method {
            Method::Linear => &["sph", "seed", "delta", "nonlinear", "auto"],
            Method::Nonlinear => &["sph", "seed", "delta", "linear", "auto"],
            Method::Seed => &["delta", "linear", "nonlinear", "auto"],
            Method::Delta => &["seed", "linear", "nonlinear", "auto"],
            Method::Auto => &[],
        };
        let map = json.as_object_mut().expect("a scene serialises to an object");
        for key in unread {
            map.remove(*key);
        }
        json
    }
}

/// A scene value outside what the models accept.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{field} = {value}: {allowed}")]
pub struct SceneError {
    /// Dotted path of the field, as written in a scene file (e.g. `tank.length`).
    pub field: String,
    /// The offending value, as text.
    pub value: String,
    /// What is allowed.
    pub allowed: String,
}

/// The fewest particle rows in the fill depth that still give a meaningful SPH column.
pub const MIN_ROWS: usize = 4;

/// The most lattice sites an SPH scene may span, nx × tank.height/Δx (4096², a little more than a
/// square tank at the largest nx): the particles and the neighbour search's grid of cells grow
/// with it, and a tall, narrow tank at a fine nx would otherwise not fit in memory (the process
/// aborted on the allocation, an FMU's host with it).
pub const MAX_LATTICE_SITES: f64 = 4096.0 * 4096.0;

/// The fixed ranges of the scene values the tank FMU exposes, in one table: [`Scene::validate`] checks
/// them and the FMU declares them as `min`/`max` ([`crate::fmi::tank`]), so that a tool can check values before
/// the scene is built. Ranges that depend on other values (fill_height < tank.height, probes ≤
/// tank.length, the fewest particle rows sph.nx gives in the fill depth, the most lattice sites it
/// gives over the tank) are the validation's alone.
pub mod limits {
    use super::MIN_ROWS;
    use crate::bounds::{Interval, NON_NEGATIVE, POSITIVE};
    use std::ops::Bound::{Excluded, Included};
    use std::ops::RangeInclusive;

    /// `tank.length`, `tank.height` and `tank.width` [m].
    pub const TANK_SIZE: Interval = POSITIVE;
    /// `fill_height` [m], also < tank.height.
    pub const FILL_HEIGHT: Interval = POSITIVE;
    /// `fluid.density` [kg/m³]: liquids, from liquid hydrogen (71) to mercury (13,534), with room.
    pub const DENSITY: Interval = (Included(1.0), Included(25_000.0));
    /// `fluid.viscosity` [Pa·s]: from none through water (10⁻³) and honey (10) to bitumen-like 10⁴.
    pub const VISCOSITY: Interval = (Included(0.0), Included(1e4));
    /// `gravity` [m/s²]: from 10⁻³ g to a centrifuge's 100 g.
    pub const GRAVITY: Interval = (Included(0.01), Included(1000.0));
    /// `sph.stiffness` (c0² = stiffness · g H): from the weakest that keeps the liquid nearly
    /// incompressible to some ten times water's own sound speed squared (≈ 10⁵ at H = 2 m).
    pub const SPH_STIFFNESS: Interval = (Included(10.0), Included(1e6));
    /// `probes[i]` [m], also ≤ tank.length.
    pub const PROBE: Interval = NON_NEGATIVE;
    /// `sph.nx`, which must also give [`MIN_ROWS`] rows in the fill depth and at most
    /// [`MAX_LATTICE_SITES`](super::MAX_LATTICE_SITES) lattice sites over the tank.
    pub const SPH_NX: RangeInclusive<usize> = MIN_ROWS..=4000;
    /// `sph.dt` [s].
    pub const SPH_DT: Interval = (Excluded(0.0), Included(0.01));
    pub const SPH_CFL: Interval = (Excluded(0.0), Included(2.0));
    pub const LINEAR_MODES: RangeInclusive<usize> = 1..=500;
    pub const NONLINEAR_MODES: RangeInclusive<usize> = 16..=4096;
    pub const NONLINEAR_TOLERANCE: Interval = (Included(1e-12), Included(1e-3));
    /// `linear.damping_ratio`: underdamped modes.
    pub const LINEAR_DAMPING_RATIO: Interval = (Included(0.0), Excluded(1.0));
    pub const AUTO_TOLERANCE: Interval = (Excluded(0.0), Excluded(1.0));
    /// `auto.expected_amplitude` [m].
    pub const AUTO_EXPECTED_AMPLITUDE: Interval = NON_NEGATIVE;
}

fn check(field: &str, value: f64, ok: bool, allowed: impl Into<String>) -> Result<(), SceneError> {
    if ok && value.is_finite() {
        Ok(())
    } else {
        Err(SceneError { field: field.into(), value: bounds::number(value), allowed: allowed.into() })
    }
}

/// Checks `value` against a range of [`limits`] ([`bounds::check`]); `note` follows the range in the
/// message (a unit, a reason).
fn within(field: &str, value: f64, range: bounds::Interval, note: &str) -> Result<(), SceneError> {
    bounds::check(value, &range).map_err(|allowed| SceneError {
        field: field.into(),
        value: bounds::number(value),
        allowed: allowed + note,
    })
}

impl Scene {
    /// Reads a scene from TOML (`.toml`, any case) or JSON (any other extension). Not validated:
    /// the caller validates once it has applied its own settings (a command line's flags override
    /// the file's values, and a value the flags replace need not be valid).
    pub fn from_file(path: &std::path::Path) -> Result<Scene, crate::Error> {
        let text = std::fs::read_to_string(path).map_err(|e| crate::Error::Io(format!("{}: {e}", path.display())))?;
        let scene: Scene = if path.extension().is_some_and(|e| e.eq_ignore_ascii_case("toml")) {
            toml::from_str(&text).map_err(|e| crate::Error::Parse(format!("{}: {e}", path.display())))?
        } else {
            serde_json::from_str(&text).map_err(|e| crate::Error::Parse(format!("{}: {e}", path.display())))?
        };
        Ok(scene)
    }

    /// Checks every value; the first one out of range is reported.
    pub fn validate(&self) -> Result<(), SceneError> {
        within("tank.length", self.tank.length, limits::TANK_SIZE, "")?;
        within("tank.height", self.tank.height, limits::TANK_SIZE, "")?;
        within("tank.width", self.tank.width, limits::TANK_SIZE, "")?;
        check(
            "fill_height",
            self.fill_height,
            limits::FILL_HEIGHT.contains(&self.fill_height) && self.fill_height < self.tank.height,
            format!("must be {} and < tank.height = {}", bounds::describe(&limits::FILL_HEIGHT), self.tank.height),
        )?;
        within("fluid.density", self.fluid.density, limits::DENSITY, "")?;
        within("fluid.viscosity", self.fluid.viscosity, limits::VISCOSITY, "")?;
        within("gravity", self.gravity, limits::GRAVITY, "")?;
        for (i, &x) in self.probes.iter().enumerate() {
            check(
                &format!("probes[{i}]"),
                x,
                limits::PROBE.contains(&x) && x <= self.tank.length,
                format!(
                    "must lie in the tank, {} and ≤ tank.length = {}",
                    bounds::describe(&limits::PROBE),
                    self.tank.length
                ),
            )?;
        }
        if !(4..=100_000).contains(&self.wall_points) {
            return Err(SceneError {
                field: "wall_points".into(),
                value: self.wall_points.to_string(),
                allowed: "must be between 4 and 100000".into(),
            });
        }
        match self.method {
            Method::Linear => self.validate_linear(),
            Method::Nonlinear => self.validate_nonlinear(),
            Method::Seed => {
                self.validate_sph()?;
                let s = &self.seed;
                check(
                    "seed.smoothing_ratio",
                    s.smoothing_ratio,
                    (1.0..=6.0).contains(&s.smoothing_ratio),
                    "must be between 1 and 6",
                )?;
                check(
                    "seed.collision_distance",
                    s.collision_distance,
                    (0.0..=0.5).contains(&s.collision_distance),
                    "must be between 0 and 0.5 (in units of h)",
                )
            }
            // Auto may choose any model but seed: each one's settings must be valid.
            Method::Auto => {
                self.validate_linear()?;
                self.validate_nonlinear()?;
                self.validate_delta()?;
                within("auto.tolerance", self.auto.tolerance, limits::AUTO_TOLERANCE, "")?;
                within("auto.expected_amplitude", self.auto.expected_amplitude, limits::AUTO_EXPECTED_AMPLITUDE, " [m]")
            }
            Method::Delta => self.validate_delta(),
        }
    }

    fn validate_delta(&self) -> Result<(), SceneError> {
        self.validate_sph()?;
        let d = &self.delta;
        check(
            "delta.smoothing_ratio",
            d.smoothing_ratio,
            (1.0..=3.0).contains(&d.smoothing_ratio),
            "must be between 1 and 3",
        )?;
        check("delta.diffusion", d.diffusion, (0.0..=1.0).contains(&d.diffusion), "must be between 0 and 1")?;
        check(
            "delta.artificial_viscosity",
            d.artificial_viscosity,
            (0.0..=1.0).contains(&d.artificial_viscosity),
            "must be between 0 and 1",
        )?;
        if !d.surface_diffusion && d.integrator == Integrator::Midpoint {
            return Err(SceneError {
                field: "delta.surface_diffusion".into(),
                value: "false".into(),
                allowed:
                    "needs delta.integrator = \"symplectic-euler\"; with the midpoint integrator (it has no kernel sum) set delta.surface_diffusion = true"
                        .into(),
            });
        }
        Ok(())
    }

    fn validate_linear(&self) -> Result<(), SceneError> {
        let l = &self.linear;
        if !limits::LINEAR_MODES.contains(&l.modes) {
            return Err(SceneError {
                field: "linear.modes".into(),
                value: l.modes.to_string(),
                allowed: format!("must be between {} and {}", limits::LINEAR_MODES.start(), limits::LINEAR_MODES.end()),
            });
        }
        within("linear.damping_ratio", l.damping_ratio, limits::LINEAR_DAMPING_RATIO, " (underdamped modes)")
    }

    fn validate_nonlinear(&self) -> Result<(), SceneError> {
        let n = &self.nonlinear;
        if !limits::NONLINEAR_MODES.contains(&n.modes) {
            return Err(SceneError {
                field: "nonlinear.modes".into(),
                value: n.modes.to_string(),
                allowed: format!(
                    "must be between {} and {}",
                    limits::NONLINEAR_MODES.start(),
                    limits::NONLINEAR_MODES.end()
                ),
            });
        }
        within("nonlinear.tolerance", n.tolerance, limits::NONLINEAR_TOLERANCE, "")
    }

    fn validate_sph(&self) -> Result<(), SceneError> {
        let s = &self.sph;
        let rows = self.fill_rows();
        if !limits::SPH_NX.contains(&s.nx) || rows < MIN_ROWS {
            let dx_needed = self.fill_height / MIN_ROWS as f64;
            let nx_min = (self.tank.length / dx_needed).ceil().max(*limits::SPH_NX.start() as f64);
            return Err(SceneError {
                field: "sph.nx".into(),
                value: s.nx.to_string(),
                allowed: format!(
                    "gives {rows} particle rows in the fill depth {} m; at least {MIN_ROWS} rows are needed \
                     (nx ≥ {nx_min}), and nx ≤ {}",
                    self.fill_height,
                    limits::SPH_NX.end()
                ),
            });
        }
        let sites = s.nx as f64 * (self.tank.height / self.dx());
        if sites.is_nan() || sites > MAX_LATTICE_SITES {
            let nx_max = (MAX_LATTICE_SITES * self.tank.length / self.tank.height).sqrt().floor();
            return Err(SceneError {
                field: "sph.nx".into(),
                value: s.nx.to_string(),
                allowed: format!(
                    "gives a lattice of {sites:.3e} sites over the tank (nx × tank.height / Δx); at most \
                     {MAX_LATTICE_SITES} (4096²) fit in memory: nx ≤ {nx_max} for this tank"
                ),
            });
        }
        within("sph.dt", s.dt, limits::SPH_DT, " s")?;
        if let Some(cfl) = s.cfl {
            within("sph.cfl", cfl, limits::SPH_CFL, "")?;
        }
        within("sph.stiffness", s.stiffness, limits::SPH_STIFFNESS, " (c0² = stiffness · g H)")?;
        check("sph.laplacian_threshold", s.laplacian_threshold, s.laplacian_threshold > 0.0, "must be > 0")
    }

    /// The time step the SPH scheme runs at: `sph.time_step` with `auto` resolved for the method
    /// (delta adaptive, the others fixed), an adaptive step at `sph.cfl` or the method's working CFL.
    pub fn step_rule(&self) -> StepRule {
        let adaptive = match self.sph.time_step {
            TimeStepPolicy::Auto => self.method == Method::Delta,
            TimeStepPolicy::Fixed => false,
            TimeStepPolicy::Adaptive => true,
        };
        if adaptive {
            StepRule::Adaptive { cfl: self.sph.cfl.unwrap_or(self.method.working_cfl()) }
        } else {
            StepRule::Fixed(self.sph.dt)
        }
    }

    /// The resolution in a file name: `nx60` (SPH), `N128` (nonlinear), none for linear.
    pub fn resolution_tag(&self) -> Option<String> {
        match self.method {
            Method::Seed | Method::Delta => Some(format!("nx{}", self.sph.nx)),
            Method::Nonlinear => Some(format!("N{}", self.nonlinear.modes)),
            Method::Linear | Method::Auto => None,
        }
    }

    /// Particle spacing Δx = L / nx [m].
    pub fn dx(&self) -> f64 {
        self.tank.length / self.sph.nx as f64
    }

    /// The length ℓ [m] the adaptive time step is measured against. For delta, h / 1.5 (Δx at
    /// h = 1.5Δx, the kernel its CFL limits were first measured with, so CFL numbers keep their
    /// meaning): the stable step of SPH scales with the smoothing length h (Monaghan 1992, the CFL
    /// and force conditions); measured at h = 2.5Δx, nx = 30, the step 1.67× longer leaves the
    /// decay period (0.519 % error either way) and the harmonic amplitudes (within 0.1 percentage
    /// point) as they were, in half the CPU time, and the map's limit is CFL 2 at every h/Δx. The
    /// other methods keep Δx: seed's limits were measured at its h = 4Δx only.
    pub fn step_length(&self) -> f64 {
        match self.method {
            Method::Delta => self.dx() * (self.delta.smoothing_ratio / DELTA_STEP_RATIO),
            Method::Seed | Method::Linear | Method::Nonlinear | Method::Auto => self.dx(),
        }
    }

    /// Particle rows in the fill depth, Ny = round(H / Δx) (the paper's rule).
    pub fn fill_rows(&self) -> usize {
        (self.fill_height / self.dx()).round() as usize
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn err(scene: &Scene) -> SceneError {
        scene.validate().unwrap_err()
    }

    /// Physically impossible fluids and gravities (1e±300) passed validation and failed at t = 0.
    #[test]
    fn physically_impossible_values_are_refused_with_short_numbers() {
        let msg = |edit: fn(&mut Scene)| {
            let mut s = Scene::default();
            edit(&mut s);
            s.validate().unwrap_err().to_string()
        };
        assert_eq!(msg(|s| s.fluid.density = 1e300), "fluid.density = 1e300: must be ≥ 1 and ≤ 25000");
        assert_eq!(msg(|s| s.fluid.viscosity = 1e300), "fluid.viscosity = 1e300: must be ≥ 0 and ≤ 10000");
        assert_eq!(msg(|s| s.gravity = 1e-300), "gravity = 1e-300: must be ≥ 0.01 and ≤ 1000");
        assert!(msg(|s| s.sph.stiffness = 1e300).starts_with("sph.stiffness = 1e300: must be ≥ 10 and ≤ 1000000"));
    }

    #[test]
    fn default_is_valid_and_is_the_paper_tank() {
        let s = Scene::default();
        s.validate().unwrap();
        assert_eq!((s.tank.length, s.tank.height, s.fill_height), (3.0, 3.0, 2.0));
        assert_eq!(s.fill_rows(), 40);
    }

    /// At h = 1.5Δx delta's step length is Δx bit for bit (so the runs measured with it before the
    /// default became 2Δx keep their steps), as seed's always is; a wider kernel scales it.
    #[test]
    fn step_length_is_dx_at_h_one_and_a_half_dx() {
        let mut s = Scene { method: Method::Seed, ..Scene::default() };
        s.sph.nx = 70;
        assert_eq!(s.step_length().to_bits(), s.dx().to_bits());
        s.method = Method::Delta;
        s.delta.smoothing_ratio = 1.5;
        assert_eq!(s.step_length().to_bits(), s.dx().to_bits());
        s.delta.smoothing_ratio = 2.5;
        assert!((s.step_length() / s.dx() - 2.5 / 1.5).abs() < 1e-15);
        s.seed.smoothing_ratio = 2.0; // seed's ratio does not touch delta's step, nor seed's
        assert!((s.step_length() / s.dx() - 2.5 / 1.5).abs() < 1e-15);
        s.method = Method::Seed;
        assert_eq!(s.step_length(), s.dx());
    }

    #[test]
    fn paper_rows_per_fill() {
        let rows: Vec<usize> = [1.0, 1.5, 2.0, 2.25, 2.55, 2.7, 2.85]
            .iter()
            .map(|&h| Scene { fill_height: h, ..Scene::default() }.fill_rows())
            .collect();
        assert_eq!(rows, vec![20, 30, 40, 45, 51, 54, 57]);
    }

    #[test]
    fn fill_out_of_range_names_field_value_and_range() {
        for h in [0.0, -1.0, 3.0, 3.5, f64::NAN] {
            let e = err(&Scene { fill_height: h, ..Scene::default() });
            assert_eq!(e.field, "fill_height");
            assert!(e.to_string().contains("< tank.height = 3"), "{e}");
        }
    }

    #[test]
    fn bad_sizes_are_rejected() {
        let mut s = Scene::default();
        s.tank.length = f64::INFINITY;
        assert_eq!(err(&s).field, "tank.length");
        let mut s = Scene::default();
        s.tank.width = 0.0;
        assert_eq!(err(&s).field, "tank.width");
        let s = Scene { gravity: -9.81, ..Scene::default() };
        assert_eq!(err(&s).field, "gravity");
        let s = Scene { probes: vec![1.0, 3.5], ..Scene::default() };
        assert_eq!(err(&s).field, "probes[1]");
    }

    /// Messages made from [`limits`] say the range as the checks apply it: included and excluded ends,
    /// a finite number where the range is open.
    #[test]
    fn ranges_read_as_checked() {
        let msg = |s: &Scene| err(s).to_string();
        let mut s = Scene { method: Method::Seed, ..Scene::default() };
        s.sph.dt = 0.0;
        assert_eq!(msg(&s), "sph.dt = 0: must be > 0 and ≤ 0.01 s");
        s.sph.dt = 0.01;
        s.validate().unwrap();
        let mut s = Scene { method: Method::Linear, ..Scene::default() };
        s.linear.damping_ratio = 1.0;
        assert_eq!(msg(&s), "linear.damping_ratio = 1: must be ≥ 0 and < 1 (underdamped modes)");
        s.linear.damping_ratio = 0.0;
        s.linear.modes = 501;
        assert_eq!(msg(&s), "linear.modes = 501: must be between 1 and 500");
        s.fluid.viscosity = f64::INFINITY;
        assert_eq!(msg(&s), "fluid.viscosity = inf: must be ≥ 0 and ≤ 10000");
        let s = Scene { probes: vec![-0.1], ..Scene::default() };
        assert_eq!(msg(&s), "probes[0] = -0.1: must lie in the tank, ≥ 0 and ≤ tank.length = 3");
    }

    /// Each scheme runs at its own time step unless the scene says otherwise: seed the paper's fixed
    /// Δt, delta adaptive at CFL 1.5; an adaptive step without a CFL number takes the method's.
    #[test]
    fn the_time_step_is_the_methods_own_unless_set() {
        let rule = |text: &str| toml::from_str::<Scene>(text).unwrap().step_rule();
        assert_eq!(rule(""), StepRule::Fixed(1.25e-4));
        assert_eq!(rule("method = \"delta\""), StepRule::Adaptive { cfl: 1.5 });
        assert_eq!(rule("method = \"delta\"\n[sph]\ncfl = 0.8"), StepRule::Adaptive { cfl: 0.8 });
        assert_eq!(rule("method = \"delta\"\n[sph]\ntime_step = \"fixed\"\ndt = 1e-3"), StepRule::Fixed(1e-3));
        assert_eq!(rule("[sph]\ntime_step = \"adaptive\""), StepRule::Adaptive { cfl: 0.3 });
        assert_eq!(rule("[sph]\ncfl = 0.4"), StepRule::Fixed(1.25e-4));
        let s: Scene = toml::from_str("method = \"delta\"\n[sph]\ncfl = 0").unwrap();
        assert_eq!(err(&s).to_string(), "sph.cfl = 0: must be > 0 and ≤ 2");
    }

    /// The surface-faded diffusion (the default) needs the symplectic integrator's kernel sum; a
    /// scene file that picks the midpoint integrator alone is told what to set.
    #[test]
    fn surface_diffusion_off_needs_the_symplectic_integrator() {
        let s: Scene = toml::from_str("method = \"delta\"").unwrap();
        assert!(!s.delta.surface_diffusion);
        s.validate().unwrap();
        let s: Scene = toml::from_str("method = \"delta\"\n[delta]\nintegrator = \"midpoint\"").unwrap();
        let e = err(&s);
        assert_eq!((e.field.as_str(), e.value.as_str()), ("delta.surface_diffusion", "false"));
        assert!(e.allowed.contains("symplectic-euler") && e.allowed.contains("surface_diffusion = true"), "{e}");
        let s: Scene =
            toml::from_str("method = \"delta\"\n[delta]\nintegrator = \"midpoint\"\nsurface_diffusion = true").unwrap();
        s.validate().unwrap();
    }

    #[test]
    fn too_coarse_nx_says_how_many_rows() {
        let mut s = Scene { fill_height: 0.3, ..Scene::default() };
        s.sph.nx = 10;
        let e = err(&s);
        assert_eq!(e.field, "sph.nx");
        assert!(e.allowed.contains("1 particle rows"), "{e}");
        assert!(e.allowed.contains("nx ≥ 40"), "{e}");
        // The linear model has no particles, so the same scene is fine with it.
        s.method = Method::Linear;
        s.validate().unwrap();
    }

    /// A tall, narrow tank at a fine resolution would need more particles and cells than memory
    /// holds (`slosh run` aborted on the allocation): the validation refuses it, naming the largest nx.
    #[test]
    fn a_lattice_too_large_for_memory_is_refused() {
        let mut s: Scene = toml::from_str(
            "method = \"delta\"\nfill_height = 0.001\n[tank]\nlength = 0.001\nheight = 1e6\n[sph]\nnx = 4",
        )
        .unwrap();
        let e = err(&s);
        assert_eq!((e.field.as_str(), e.value.as_str()), ("sph.nx", "4"), "{e}");
        assert!(e.allowed.contains("1.600e10 sites") && e.allowed.contains("nx ≤ 0 for this tank"), "{e}");
        s.tank.height = 3.0;
        s.tank.length = 3.0;
        s.fill_height = 2.9;
        s.sph.nx = 4000;
        s.validate().unwrap();
        s.tank.height = 6.0;
        let e = err(&s);
        assert!(e.allowed.contains("nx ≤ 2896 for this tank"), "{e}");
        s.sph.nx = 2896;
        s.validate().unwrap();
    }

    #[test]
    fn unknown_method_and_field_are_parse_errors_naming_them() {
        let e = toml::from_str::<Scene>("method = \"vof\"").unwrap_err().to_string();
        assert!(e.contains("vof") && e.contains("linear") && e.contains("seed") && e.contains("delta"), "{e}");
        let e = toml::from_str::<Scene>("[tank]\nlenght = 3.0").unwrap_err().to_string();
        assert!(e.contains("lenght") && e.contains("length"), "{e}");
    }

    #[test]
    fn toml_round_trip() {
        let s = Scene { probes: vec![1.5], ..Scene::default() };
        let text = toml::to_string(&s).unwrap();
        assert_eq!(toml::from_str::<Scene>(&text).unwrap(), s);
        assert_eq!(toml::from_str::<Scene>("").unwrap(), Scene::default());
    }
}
