//! The tank as an FMU: scene parameters in, [`Outputs::channels`] out, one base acceleration input.
//!
//! Parameter names are the scene's dotted field paths (`tank.length`, `sph.nx`, …), so that a
//! [`crate::scene::SceneError`] names the FMU variable to fix. Start values are [`Scene::default`]'s.

use super::model::{Experiment, FmuModel, Inputs, ModelError, ModelInfo, SetupNote, StepFailure};
use super::variables::{Enumeration, Kind, Value, ValueRef, Values, Variable};
use crate::bounds::Interval;
use crate::model::{Model, Outputs, TankModel};
use crate::output::vtk::VtkSeries;
use crate::scene::limits;
use crate::scene::{MAX_LATTICE_SITES, MIN_ROWS, Method, Scene, TimeStepPolicy};
use clap::ValueEnum;
use serde::{Deserialize, Serialize};
use std::ops::Bound::{Excluded, Included, Unbounded};
use std::ops::{RangeBounds, RangeInclusive};

/// Number of probe positions the FMU declares; `probe_count` of them are used.
pub const MAX_PROBES: usize = 4;

/// `vtk.interval` [s], checked when a folder is given (it is not a scene value).
const VTK_INTERVAL: Interval = (Excluded(0.0), Unbounded);
/// The `sph.cfl` that stands for an unset one, the method's working CFL (a parameter has a value).
const METHOD_CFL: f64 = 0.0;

/// Value references (Real, Integer and Enumeration variables all have distinct numbers).
pub mod vr {
    use super::ValueRef;
    pub const A_X: ValueRef = 0;
    pub const TANK_LENGTH: ValueRef = 1;
    pub const TANK_HEIGHT: ValueRef = 2;
    pub const TANK_WIDTH: ValueRef = 3;
    pub const FILL_HEIGHT: ValueRef = 4;
    pub const DENSITY: ValueRef = 5;
    pub const VISCOSITY: ValueRef = 6;
    pub const GRAVITY: ValueRef = 7;
    pub const METHOD: ValueRef = 8;
    pub const SPH_NX: ValueRef = 9;
    pub const SPH_TIME_STEP: ValueRef = 10;
    pub const SPH_DT: ValueRef = 11;
    pub const SPH_CFL: ValueRef = 12;
    pub const LINEAR_MODES: ValueRef = 13;
    pub const LINEAR_DAMPING_RATIO: ValueRef = 14;
    pub const PROBE_COUNT: ValueRef = 15;
    /// `probes[i]` is `PROBES + i`.
    pub const PROBES: ValueRef = 16;
    pub const AUTO_TOLERANCE: ValueRef = 30;
    pub const AUTO_EXPECTED_AMPLITUDE: ValueRef = 31;
    pub const VTK_FOLDER: ValueRef = 32;
    pub const VTK_INTERVAL: ValueRef = 33;
    pub const NONLINEAR_MODES: ValueRef = 34;
    pub const NONLINEAR_TOLERANCE: ValueRef = 35;
    pub const NONLINEAR_DAMPING: ValueRef = 36;
    /// The k-th channel of [`crate::model::Outputs::channels`] is `OUTPUTS + k`.
    pub const OUTPUTS: ValueRef = 100;
}

/// The enumeration of a clap value enum: its names and help texts (the doc comments), in order.
fn enumeration<E: ValueEnum>(name: &'static str) -> Enumeration {
    let items = E::value_variants()
        .iter()
        .filter_map(|v| v.to_possible_value())
        .map(|p| (p.get_name().to_string(), p.get_help().map(|h| h.to_string()).unwrap_or_default()))
        .collect();
    Enumeration { name, items }
}

/// 1-based item number of `value` among the variants.
pub fn item<E: ValueEnum + PartialEq>(value: &E) -> i32 {
    E::value_variants().iter().position(|v| v == value).map_or(1, |i| i as i32 + 1)
}

fn variant<E: ValueEnum + Copy>(field: &str, n: i32) -> Result<E, ModelError> {
    usize::try_from(n - 1)
        .ok()
        .and_then(|i| E::value_variants().get(i).copied())
        .ok_or_else(|| ModelError(format!("{field} = {n}: not an item of the enumeration")))
}

fn count(field: &str, n: i32) -> Result<usize, ModelError> {
    usize::try_from(n).map_err(|_| ModelError(format!("{field} = {n}: must be ≥ 0")))
}

fn integer(name: &str, vr: ValueRef, range: RangeInclusive<usize>, start: usize, description: &str) -> Variable {
    let kind = Kind::Integer { min: Some(*range.start() as i32), max: Some(*range.end() as i32) };
    Variable::parameter(name, vr, kind, Value::Integer(start as i32), description)
}

fn variables() -> Vec<Variable> {
    let s = Scene::default();
    let mut v = vec![
        Variable::input(
            "a_x",
            vr::A_X,
            "m/s2",
            0.0,
            "Absolute horizontal acceleration of the tank base, +x to the right (the liquid feels -a_x); \
             held over a step, or ramped with the derivative from fmi2SetRealInputDerivatives",
        ),
        Variable::real_parameter(
            "tank.length",
            vr::TANK_LENGTH,
            "m",
            s.tank.length,
            limits::TANK_SIZE,
            "Inner length of the tank along x",
        ),
        Variable::real_parameter(
            "tank.height",
            vr::TANK_HEIGHT,
            "m",
            s.tank.height,
            limits::TANK_SIZE,
            "Inner height from the bottom to the roof",
        ),
        Variable::real_parameter(
            "tank.width",
            vr::TANK_WIDTH,
            "m",
            s.tank.width,
            limits::TANK_SIZE,
            "Out-of-plane width: forces are for this width",
        ),
        Variable::real_parameter(
            "fill_height",
            vr::FILL_HEIGHT,
            "m",
            s.fill_height,
            limits::FILL_HEIGHT,
            format!("Still-liquid depth H, {} and < tank.height", crate::bounds::describe(&limits::FILL_HEIGHT)),
        ),
        Variable::real_parameter(
            "fluid.density",
            vr::DENSITY,
            "kg/m3",
            s.fluid.density,
            limits::DENSITY,
            "Rest density of the liquid",
        ),
        Variable::real_parameter(
            "fluid.viscosity",
            vr::VISCOSITY,
            "Pa.s",
            s.fluid.viscosity,
            limits::VISCOSITY,
            "Dynamic viscosity of the liquid",
        ),
        Variable::real_parameter(
            "gravity",
            vr::GRAVITY,
            "m/s2",
            s.gravity,
            limits::GRAVITY,
            "Magnitude of gravity, acting in -y",
        ),
        Variable::parameter(
            "method",
            vr::METHOD,
            Kind::Enumeration(enumeration::<Method>("Method")),
            Value::Integer(item(&s.method)),
            "Model of the liquid",
        ),
        integer(
            "sph.nx",
            vr::SPH_NX,
            limits::SPH_NX,
            s.sph.nx,
            &format!(
                "SPH particles along the tank length (dx = L / nx), enough for {MIN_ROWS} rows in the fill depth \
                 and at most {MAX_LATTICE_SITES} (4096²) lattice sites over the tank (nx × tank.height / dx)"
            ),
        ),
        Variable::parameter(
            "sph.time_step",
            vr::SPH_TIME_STEP,
            Kind::Enumeration(enumeration::<TimeStepPolicy>("TimeStepPolicy")),
            Value::Integer(item(&s.sph.time_step)),
            "SPH time-step policy",
        ),
        Variable::real_parameter(
            "sph.dt",
            vr::SPH_DT,
            "s",
            s.sph.dt,
            limits::SPH_DT,
            "SPH fixed time step (time_step = fixed)",
        ),
        Variable::real_parameter(
            "sph.cfl",
            vr::SPH_CFL,
            "1",
            s.sph.cfl.unwrap_or(METHOD_CFL),
            (Included(METHOD_CFL), limits::SPH_CFL.1),
            "Courant number of the adaptive SPH time step; 0: the method's own (seed 0.3, delta 1.5)",
        ),
        integer(
            "linear.modes",
            vr::LINEAR_MODES,
            limits::LINEAR_MODES,
            s.linear.modes,
            "Sloshing modes kept by the linear model",
        ),
        Variable::real_parameter(
            "linear.damping_ratio",
            vr::LINEAR_DAMPING_RATIO,
            "1",
            s.linear.damping_ratio,
            limits::LINEAR_DAMPING_RATIO,
            "Viscous damping ratio of every linear mode",
        ),
        integer(
            "nonlinear.modes",
            vr::NONLINEAR_MODES,
            limits::NONLINEAR_MODES,
            s.nonlinear.modes,
            "Resolution of the nonlinear model: cosine modes of the surface (grid intervals along the tank)",
        ),
        Variable::real_parameter(
            "nonlinear.tolerance",
            vr::NONLINEAR_TOLERANCE,
            "1",
            s.nonlinear.tolerance,
            limits::NONLINEAR_TOLERANCE,
            "Error allowed per time step of the nonlinear model, relative to the depth",
        ),
        integer(
            "nonlinear.boundary_layer_damping",
            vr::NONLINEAR_DAMPING,
            0..=1,
            usize::from(s.nonlinear.boundary_layer_damping),
            "1: laminar boundary-layer damping of every mode of the nonlinear model; 0: ideal flow",
        ),
        integer(
            "probe_count",
            vr::PROBE_COUNT,
            0..=MAX_PROBES,
            0,
            "How many of probes[0..] are used (outputs eta_probe1.. of unused probes are 0)",
        ),
    ];
    v.push(Variable::real_parameter(
        "auto.tolerance",
        vr::AUTO_TOLERANCE,
        "1",
        s.auto.tolerance,
        limits::AUTO_TOLERANCE,
        "Relative error allowed to method auto's choice, unless fmi2SetupExperiment defines a tolerance",
    ));
    v.push(Variable::real_parameter(
        "auto.expected_amplitude",
        vr::AUTO_EXPECTED_AMPLITUDE,
        "m",
        s.auto.expected_amplitude,
        limits::AUTO_EXPECTED_AMPLITUDE,
        "Wave amplitude at the walls that method auto plans for",
    ));
    v.push(Variable::parameter(
        "vtk.folder",
        vr::VTK_FOLDER,
        Kind::String,
        Value::String(String::new()),
        "Folder for ParaView particle snapshots (SPH methods; empty: none)",
    ));
    v.push(Variable::real_parameter(
        "vtk.interval",
        vr::VTK_INTERVAL,
        "s",
        0.1,
        VTK_INTERVAL,
        format!("Simulated time between particle snapshots, {}", crate::bounds::describe(&VTK_INTERVAL)),
    ));
    for i in 0..MAX_PROBES {
        v.push(Variable::real_parameter(
            format!("probes[{i}]"),
            vr::PROBES + i as ValueRef,
            "m",
            s.tank.length * (i + 1) as f64 / (MAX_PROBES + 1) as f64,
            limits::PROBE,
            format!(
                "x position of probe {} (output eta_probe{}), {} and ≤ tank.length",
                i + 1,
                i + 1,
                crate::bounds::describe(&limits::PROBE)
            ),
        ));
    }
    for (k, c) in Outputs::channels(MAX_PROBES).into_iter().enumerate() {
        let feedthrough = if follows_a_x(&c.name) { &[vr::A_X][..] } else { &[] };
        v.push(Variable::output(c.name, vr::OUTPUTS + k as ValueRef, c.unit, c.description).depending_on(feedthrough));
    }
    v
}

/// Whether the output channel `name` depends directly on a_x under some method: the elevations (the
/// linear model's quasi-static tilt, the SPH surface's slope at the walls), and the loads, through the
/// impulsive pressure −ρ a_x (x − L/2) (linear, nonlinear) or the ghosts' hydrostatic pressure under
/// the body force (SPH). The convective force and the diagnostics follow the state alone.
fn follows_a_x(name: &str) -> bool {
    name.starts_with("eta_")
        || matches!(
            name,
            "force_left"
                | "force_right"
                | "force_roof"
                | "force_bottom"
                | "force_net_x"
                | "force_impulsive"
                | "moment_base"
                | "roof_pressure_max"
        )
}

const DOCUMENTATION: &str = r#"
<h2>What it computes</h2>
<p>Liquid in a rigid rectangular tank (2-D in x–y, forces for the out-of-plane width <code>tank.width</code>)
under the horizontal base acceleration <code>a_x</code>, with the linear modal model (<code>method = linear</code>),
fully nonlinear potential flow (<code>method = nonlinear</code>: steep waves that neither break nor reach the roof),
the SPH scheme of Güray &amp; Yazıcı (2015) (<code>method = seed</code>), the δ-SPH scheme (<code>method = delta</code>),
or whichever of them the expected wave amplitude needs (<code>method = auto</code>, the start value).</p>
<h2>Conventions</h2>
<ul>
<li>Tank frame: x to the right from the left wall, y up from the bottom. <code>a_x</code> is the absolute
horizontal acceleration of the base, +x to the right; in the tank frame the liquid feels −a_x.</li>
<li>Elevations η are upward from the still level. Forces are the liquid's on the tank, as +x / +y
components, in N for the width <code>tank.width</code>. The moment is about the base centre (L/2, 0),
counter-clockwise positive.</li>
</ul>
<h2>Tank specifics</h2>
<ul>
<li>The scene is built and validated when initialisation mode is left (or when outputs are first read in
it): an invalid scene is fmi2Error, with the field, the value and the allowed range logged. Parameter names
are the scene file's field paths.</li>
<li>Parameters declare the fixed ranges of the scene validation as <code>min</code>/<code>max</code>, and a value
outside them is refused when it is set (fmi2Error), whatever the method. FMI 2.0 bounds are inclusive: where the
model needs a strict bound (<code>tank.length</code> &gt; 0, <code>linear.damping_ratio</code> &lt; 1, …), the
nearest number inside it is declared (min = 5e-324, max = 0.9999999999999999), so every value within the declared
bounds passes the parameter's own check. Ranges that depend on other
parameters (<code>fill_height</code> &lt; <code>tank.height</code>, probes within the tank, the particle rows
<code>sph.nx</code> gives in the fill depth and the lattice it gives over the tank, at most 4096² sites) are
checked there only.</li>
<li>Method <code>auto</code> chooses the linear model when its predicted error for waves of
<code>auto.expected_amplitude</code> is below the tolerance (the one of fmi2SetupExperiment if defined, else
<code>auto.tolerance</code>), else the delta SPH scheme at the cheapest measured resolution and h/Δx within it,
and the more accurate of the two when neither reaches the tolerance. It does not choose the nonlinear model: whether
a record stays within potential flow is known only by running it, and an FMU does not know its input ahead (set
<code>method = nonlinear</code> to run it). Its choice is logged when initialisation mode is
left (with debug logging on and logAll selected); when the tolerance was out of reach, fmi2ExitInitializationMode
returns fmi2Warning and logs why, whatever the logging settings (the model runs). The output
<code>particles</code> is 0 when it chose the linear model.</li>
<li>With <code>vtk.folder</code> set (SPH methods), particle snapshots for ParaView are written there at the
start and at the first communication point at or after every <code>vtk.interval</code>, with
<code>particles.pvd</code> listing them; restoring an FMU state rewinds the list.</li>
<li>The SPH time step is the method's own unless set: <code>sph.time_step = auto</code> runs seed at the
paper's fixed <code>sph.dt</code> and delta adaptive, and <code>sph.cfl = 0</code> stands for the method's working
CFL number (seed 0.3, delta 1.5).</li>
<li>Only <code>probe_count</code> of the four <code>probes[i]</code> are used; the outputs of unused probes are 0.</li>
<li>A solver failure (SPH blow-up, non-finite state, time-step collapse) ends the step with fmi2Discard at the
last good state; so does a step in which the nonlinear model's scene leaves potential flow (the crest at the roof,
a trough at the bottom, an overturning surface, a wave steeper than its resolution follows), with the cause and time
logged: the master keeps the results up to the last good communication point and may stop, or go on with
another FMU instance of method delta; a step whose outputs would not be finite is undone, with fmi2Discard. A communication step
longer than a day of simulated time (86400 s) is refused the same way, before any work.</li>
<li>The step in which the linear model's wave first reaches the roof, or a wall's surface the bottom, returns
fmi2Warning and logs it (once; the model runs on): from there on its outputs are not the liquid's.</li>
<li>The elevations and the loads depend directly on <code>a_x</code> (the impulsive pressure, the surface's slope
at the walls) and declare it: set <code>a_x</code> at a communication point and they follow it there, the state
unchanged. The convective force and the diagnostics follow the state alone.</li>
</ul>
"#;

/// The tank model as an FMU: the running model and the FMU start time it counts from.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct TankFmu {
    model: Model,
    /// FMU time [s] at which the model's clock is 0.
    start_time: f64,
    snapshots: Option<Snapshots>,
    /// What method `auto` chose and why (None for the other methods).
    auto: Option<SetupNote>,
    /// Whether the master has been told that the linear model's wave left the tank (once).
    #[serde(default)]
    told_beyond_linear: bool,
}

/// Particle snapshots at the first communication point at or after each multiple of `interval`.
#[derive(Clone, Debug, Serialize, Deserialize)]
struct Snapshots {
    series: VtkSeries,
    /// [s] of model time.
    interval: f64,
    next: f64,
}

impl Snapshots {
    /// Writes a snapshot if the model has reached the next snapshot time.
    fn take(&mut self, model: &Model) -> Result<(), String> {
        let Model::Sph(sph) = model else { return Ok(()) };
        let t = model.time();
        if t + 1e-9 * self.interval < self.next {
            return Ok(());
        }
        self.series.write(t, &sph.particles()).map_err(|e| format!("vtk.folder: {e}"))?;
        self.next = ((t / self.interval + 1e-9).floor() + 1.0) * self.interval;
        Ok(())
    }
}

impl TankFmu {
    /// The scene the parameters describe (not yet validated).
    pub fn scene(values: Values<'_>) -> Result<Scene, ModelError> {
        let mut s = Scene::default();
        s.tank.length = values.real(vr::TANK_LENGTH)?;
        s.tank.height = values.real(vr::TANK_HEIGHT)?;
        s.tank.width = values.real(vr::TANK_WIDTH)?;
        s.fill_height = values.real(vr::FILL_HEIGHT)?;
        s.fluid.density = values.real(vr::DENSITY)?;
        s.fluid.viscosity = values.real(vr::VISCOSITY)?;
        s.gravity = values.real(vr::GRAVITY)?;
        s.method = variant("method", values.integer(vr::METHOD)?)?;
        s.sph.nx = count("sph.nx", values.integer(vr::SPH_NX)?)?;
        s.sph.time_step = variant("sph.time_step", values.integer(vr::SPH_TIME_STEP)?)?;
        s.sph.dt = values.real(vr::SPH_DT)?;
        s.sph.cfl = Some(values.real(vr::SPH_CFL)?).filter(|&cfl| cfl != METHOD_CFL);
        s.linear.modes = count("linear.modes", values.integer(vr::LINEAR_MODES)?)?;
        s.linear.damping_ratio = values.real(vr::LINEAR_DAMPING_RATIO)?;
        s.nonlinear.modes = count("nonlinear.modes", values.integer(vr::NONLINEAR_MODES)?)?;
        s.nonlinear.tolerance = values.real(vr::NONLINEAR_TOLERANCE)?;
        s.nonlinear.boundary_layer_damping = values.integer(vr::NONLINEAR_DAMPING)? == 1;
        s.auto.tolerance = values.real(vr::AUTO_TOLERANCE)?;
        s.auto.expected_amplitude = values.real(vr::AUTO_EXPECTED_AMPLITUDE)?;
        let probes = count("probe_count", values.integer(vr::PROBE_COUNT)?)?.min(MAX_PROBES);
        s.probes = (0..probes).map(|i| values.real(vr::PROBES + i as ValueRef)).collect::<Result<_, _>>()?;
        Ok(s)
    }
}

impl FmuModel for TankFmu {
    fn info() -> ModelInfo {
        ModelInfo {
            identifier: "slosh_tank",
            description: "Seismic sloshing of liquid in a rigid rectangular tank under horizontal base acceleration \
                          (linear modal model or SPH)"
                .into(),
            version: env!("CARGO_PKG_VERSION"),
            variables: variables(),
            default_experiment: (0.0, 10.0, 0.01),
            documentation: DOCUMENTATION.into(),
        }
    }

    fn initialize(values: Values<'_>, experiment: Experiment) -> Result<Self, ModelError> {
        let scene = Self::scene(values)?;
        scene.validate().map_err(|e| ModelError(crate::Error::from(e).to_string()))?;
        // Method auto plans for the expected amplitude, within the master's tolerance if it gave one.
        let tolerance = experiment.tolerance.unwrap_or(scene.auto.tolerance);
        let (scene, choice) = crate::auto::resolve(&scene, scene.auto.expected_amplitude, tolerance, None);
        let source = if experiment.tolerance.is_some() { "fmi2SetupExperiment's" } else { "auto.tolerance's" };
        let auto = choice.map(|c| SetupNote {
            warning: !c.within_tolerance,
            message: format!("method auto → {} ({source} tolerance): {}", scene.method.name(), c.reason),
        });
        let mut model = Model::new(&scene).map_err(|e| ModelError(e.to_string()))?;
        // The outputs at the start time hold the input set before it (the impulsive force of a_x).
        let a = values.real(vr::A_X)?;
        model.advance(0.0, &|_| a).map_err(|e| ModelError(format!("a_x = {a}: {e}")))?;
        let (folder, interval) = (values.string(vr::VTK_FOLDER)?, values.real(vr::VTK_INTERVAL)?);
        let snapshots = if folder.is_empty() {
            None
        } else if !VTK_INTERVAL.contains(&interval) {
            return Err(ModelError(format!(
                "vtk.interval = {interval}: must be {} s",
                crate::bounds::describe(&VTK_INTERVAL)
            )));
        } else if let Model::Linear(_) | Model::Nonlinear(_) = model {
            return Err(ModelError(format!("vtk.folder = {folder}: particle snapshots need an SPH method")));
        } else {
            let series = VtkSeries::create(std::path::Path::new(folder), "particles")
                .map_err(|e| ModelError(format!("vtk.folder = {folder}: {e}")))?;
            let mut s = Snapshots { series, interval, next: 0.0 };
            s.take(&model).map_err(ModelError)?;
            Some(s)
        };
        Ok(TankFmu { model, start_time: experiment.start_time, snapshots, auto, told_beyond_linear: false })
    }

    fn do_step(&mut self, inputs: Inputs<'_>, t: f64, t_end: f64) -> Result<(), StepFailure> {
        let (a, slope) = inputs.ramp(vr::A_X).map_err(|e| StepFailure { last_good_time: t, message: e.0 })?;
        let start = self.start_time;
        // Model time τ is FMU time τ + start: the ramp is a_x(t) + a_x'(t)·(τ + start − t).
        self.model
            .advance(t_end - start, &|tau| a + slope * (tau + start - t))
            .map_err(|e| StepFailure { last_good_time: e.time + start, message: e.to_string() })?;
        match &mut self.snapshots {
            Some(s) => s.take(&self.model).map_err(|message| StepFailure { last_good_time: t_end, message }),
            None => Ok(()),
        }
    }

    fn outputs(&self) -> Vec<f64> {
        let mut o = self.model.outputs();
        o.eta_probes.resize(MAX_PROBES, 0.0);
        o.values()
    }

    fn feed_through(&mut self, inputs: Inputs<'_>) -> Result<(), ModelError> {
        let a = inputs.ramp(vr::A_X)?.0;
        let now = self.model.time();
        self.model.advance(now, &|_| a).map_err(|e| ModelError(format!("a_x = {a}: {e}")))
    }

    fn setup_note(&self) -> Option<SetupNote> {
        self.auto.clone()
    }

    fn check_restored(&self) -> Result<(), String> {
        self.model.check_restored()
    }

    fn step_note(&mut self) -> Option<String> {
        let Model::Linear(linear) = &self.model else { return None };
        let what = linear.beyond_validity().filter(|_| !self.told_beyond_linear)?;
        self.told_beyond_linear = true;
        Some(format!(
            "linear theory's surface {what}: the wave is beyond the linear model, whose outputs from here on \
             are not the liquid's (method delta, or auto with a larger auto.expected_amplitude, models it)"
        ))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::fmi::description::model_description_xml;
    use crate::fmi::variables::Table;
    use crate::scene::StepRule;

    fn start_values() -> (Table, Vec<Value>) {
        let t = Table::new(variables()).unwrap();
        let v = t.start_values();
        (t, v)
    }

    #[test]
    fn table_is_valid_and_outputs_are_the_channels() {
        let (t, _) = start_values();
        let outputs: Vec<&str> = t.real_outputs().map(|i| t.variables()[i].name.as_str()).collect();
        let channels: Vec<String> = Outputs::channels(MAX_PROBES).into_iter().map(|c| c.name).collect();
        assert_eq!(outputs, channels);
        model_description_xml(&TankFmu::info()).unwrap();
    }

    #[test]
    fn start_values_are_the_default_scene() {
        let (t, v) = start_values();
        let scene = TankFmu::scene(Values { table: &t, slots: &v }).unwrap();
        assert_eq!(scene, Scene::default());
    }

    fn set(t: &Table, v: &mut [Value], name: &str, x: Value) {
        v[t.variables().iter().position(|var| var.name == name).unwrap()] = x;
    }

    #[test]
    fn parameters_map_onto_scene_fields() {
        let (t, mut v) = start_values();
        set(&t, &mut v, "fill_height", Value::Real(1.5));
        set(&t, &mut v, "method", Value::Integer(1));
        set(&t, &mut v, "probe_count", Value::Integer(2));
        set(&t, &mut v, "probes[1]", Value::Real(2.5));
        let scene = TankFmu::scene(Values { table: &t, slots: &v }).unwrap();
        assert_eq!(scene.fill_height, 1.5);
        assert_eq!(scene.method, Method::Linear);
        assert_eq!(scene.probes, vec![0.6, 2.5]);
    }

    /// The scene validation's fixed ranges are declared; FMI 2.0 bounds are inclusive, so an
    /// excluded end is declared as the nearest value inside it, which the validation accepts.
    #[test]
    fn parameters_declare_the_validation_ranges() {
        let (t, _) = start_values();
        let kind = |name: &str| t.variables().iter().find(|var| var.name == name).unwrap().kind.clone();
        let real = |unit, min, max| Kind::Real { unit, min, max };
        let (above_0, below_1) = (Some(5e-324), Some(0.9999999999999999));
        assert_eq!(kind("sph.nx"), Kind::Integer { min: Some(4), max: Some(4000) });
        assert_eq!(kind("linear.modes"), Kind::Integer { min: Some(1), max: Some(500) });
        assert_eq!(kind("tank.length"), real("m", above_0, None));
        assert_eq!(kind("fluid.viscosity"), real("Pa.s", Some(0.0), Some(1e4)));
        assert_eq!(kind("fluid.density"), real("kg/m3", Some(1.0), Some(25_000.0)));
        assert_eq!(kind("gravity"), real("m/s2", Some(0.01), Some(1000.0)));
        assert_eq!(kind("sph.dt"), real("s", above_0, Some(0.01)));
        assert_eq!(kind("sph.cfl"), real("1", Some(0.0), Some(2.0)));
        assert_eq!(kind("linear.damping_ratio"), real("1", Some(0.0), below_1));
        assert_eq!(kind("auto.tolerance"), real("1", above_0, below_1));
        assert_eq!(kind("probes[3]"), real("m", Some(0.0), None));
        assert_eq!(kind("vtk.interval"), real("s", above_0, None));
        let xml = model_description_xml(&TankFmu::info()).unwrap();
        assert!(xml.contains(r#"<Integer min="4" max="4000" start="60"/>"#), "{xml}");
        assert!(xml.contains(r#"<Real unit="s" min="5e-324" max="0.01" start="0.000125"/>"#), "{xml}");
    }

    /// Every declared bound of every Real parameter passes the validation of that parameter,
    /// whatever the method (a scene may still refuse it for another field's sake: fill_height <
    /// tank.height). They did not: min = 0 was declared for tank.length, sph.dt, auto.tolerance, …,
    /// which the validation refuses, and max = 1 for linear.damping_ratio. (Integer ranges include
    /// their ends; how many rows sph.nx gives in the fill depth depends on the geometry.)
    #[test]
    fn every_declared_bound_is_accepted_by_its_validation() {
        let (t, start) = start_values();
        for (i, v) in t.variables().iter().enumerate() {
            let Kind::Real { min, max, .. } = v.kind else { continue };
            for (bound, method) in
                min.into_iter().chain(max).flat_map(|b| Method::value_variants().iter().map(move |m| (b, m)))
            {
                let mut values = start.clone();
                values[i] = Value::Real(bound);
                set(&t, &mut values, "method", Value::Integer(item(method)));
                let scene = TankFmu::scene(Values { table: &t, slots: &values }).unwrap();
                if let Err(e) = scene.validate() {
                    assert_ne!(e.field, v.name, "{} = {bound:?} ({}): {e}", v.name, method.name());
                }
            }
        }
    }

    /// The start values leave the time step to the method: seed at the paper's fixed Δt, delta
    /// adaptive at its working CFL; a CFL number set is used.
    #[test]
    fn the_time_step_is_the_methods_own_unless_set() {
        let (t, v) = start_values();
        let rule = |method: Method, cfl: Option<f64>| {
            let mut v = v.clone();
            set(&t, &mut v, "method", Value::Integer(item(&method)));
            if let Some(cfl) = cfl {
                set(&t, &mut v, "sph.cfl", Value::Real(cfl));
            }
            TankFmu::scene(Values { table: &t, slots: &v }).unwrap().step_rule()
        };
        assert_eq!(rule(Method::Seed, None), StepRule::Fixed(1.25e-4));
        assert_eq!(rule(Method::Delta, None), StepRule::Adaptive { cfl: 1.5 });
        assert_eq!(rule(Method::Delta, Some(0.8)), StepRule::Adaptive { cfl: 0.8 });
        assert_eq!(rule(Method::Seed, Some(0.8)), StepRule::Fixed(1.25e-4));
    }

    #[test]
    fn invalid_scene_names_the_variable() {
        let (t, mut v) = start_values();
        set(&t, &mut v, "fill_height", Value::Real(3.5));
        let e = TankFmu::initialize(Values { table: &t, slots: &v }, Experiment::default()).unwrap_err();
        assert!(e.0.contains("fill_height = 3.5") && e.0.contains("< tank.height = 3"), "{e}");
    }

    /// The outputs at the start time hold the input set before it: the linear model's impulsive
    /// force −m_i a_x at t0 is already there, the same as a nanosecond later (reviewer's report: it
    /// jumped from 0 at the first step).
    #[test]
    fn start_outputs_hold_the_start_input() {
        let (t, mut v) = start_values();
        set(&t, &mut v, "method", Value::Integer(item(&Method::Linear)));
        set(&t, &mut v, "a_x", Value::Real(1.0));
        let impulsive = |fmu: &TankFmu| {
            let o = fmu.outputs();
            let channels = Outputs::channels(MAX_PROBES);
            o[channels.iter().position(|c| c.name == "force_impulsive").unwrap()]
        };
        let mut fmu = TankFmu::initialize(Values { table: &t, slots: &v }, Experiment::default()).unwrap();
        let at_start = impulsive(&fmu);
        assert!(at_start < -3000.0, "−m_i a_x with m_i ≈ 3.6 t: {at_start}");
        let derivatives = Default::default();
        fmu.do_step(Inputs { values: Values { table: &t, slots: &v }, derivatives: &derivatives }, 0.0, 1e-9).unwrap();
        assert!((impulsive(&fmu) / at_start - 1.0).abs() < 1e-6, "{} against {at_start}", impulsive(&fmu));
    }

    /// Direct feedthrough, declared exactly: under each method, setting a_x after a few steps (the
    /// linear surface near the roof, the SPH liquid on it, the nonlinear model at its last good state)
    /// changes only outputs declared to depend on it, and each declared one changes under some
    /// method. (No output declared a dependency, while the impulsive force is −m_imp a_x.)
    #[test]
    fn outputs_that_follow_a_x_are_declared_and_follow_it() {
        let (t, mut v) = start_values();
        for (name, value) in [("probe_count", Value::Integer(4)), ("sph.nx", Value::Integer(20))] {
            set(&t, &mut v, name, value);
        }
        set(&t, &mut v, "tank.height", Value::Real(2.3));
        set(&t, &mut v, "a_x", Value::Real(6.0));
        let names: Vec<String> = Outputs::channels(MAX_PROBES).into_iter().map(|c| c.name).collect();
        let declared: Vec<&str> =
            t.variables().iter().filter(|var| var.depends_on == [vr::A_X]).map(|var| var.name.as_str()).collect();
        let mut followed = std::collections::BTreeSet::new();
        for method in [Method::Linear, Method::Nonlinear, Method::Seed, Method::Delta] {
            let mut v = v.clone();
            set(&t, &mut v, "method", Value::Integer(item(&method)));
            let mut fmu = TankFmu::initialize(Values { table: &t, slots: &v }, Experiment::default()).unwrap();
            let derivatives = Default::default();
            for k in 0..60 {
                let inputs = Inputs { values: Values { table: &t, slots: &v }, derivatives: &derivatives };
                if fmu.do_step(inputs, k as f64 / 100.0, (k + 1) as f64 / 100.0).is_err() {
                    break;
                }
            }
            let (before, mut stepped) = (fmu.outputs(), fmu.clone());
            set(&t, &mut v, "a_x", Value::Real(-3.0));
            fmu.feed_through(Inputs { values: Values { table: &t, slots: &v }, derivatives: &derivatives }).unwrap();
            let changed: Vec<&str> = names
                .iter()
                .zip(before.iter().zip(fmu.outputs()))
                .filter(|(_, (a, b))| **a != *b)
                .map(|(n, _)| n.as_str())
                .collect();
            assert!(
                changed.iter().all(|n| declared.contains(n)),
                "{}: {changed:?} against {declared:?}",
                method.name()
            );
            followed.extend(changed);
            // The state is not stepped: the next step is the one taken without the call.
            let inputs = Inputs { values: Values { table: &t, slots: &v }, derivatives: &derivatives };
            let (now, next) = (fmu.model.time(), fmu.model.time() + 0.01);
            if fmu.do_step(inputs, now, next).is_ok() {
                stepped.do_step(inputs, now, next).unwrap();
                let bits = |o: Vec<f64>| o.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
                assert_eq!(bits(fmu.outputs()), bits(stepped.outputs()), "{}", method.name());
            }
        }
        assert_eq!(followed.into_iter().collect::<Vec<_>>(), {
            let mut d = declared.clone();
            d.sort();
            d
        });
    }

    /// Particle snapshots: one at the start and one per interval, into the folder; refused for the
    /// linear model.
    #[test]
    fn vtk_snapshots_follow_the_interval() {
        let dir = std::env::temp_dir().join(format!("slosh-fmu-vtk-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        let (t, mut v) = start_values();
        set(&t, &mut v, "sph.nx", Value::Integer(12));
        set(&t, &mut v, "fill_height", Value::Real(1.0));
        set(&t, &mut v, "vtk.folder", Value::String(dir.display().to_string()));
        set(&t, &mut v, "vtk.interval", Value::Real(0.02));
        let mut fmu = TankFmu::initialize(Values { table: &t, slots: &v }, Experiment::default()).unwrap();
        let table = Table::new(variables()).unwrap();
        let derivatives = Default::default();
        let inputs = Inputs { values: Values { table: &table, slots: &v }, derivatives: &derivatives };
        for k in 0..5 {
            fmu.do_step(inputs, k as f64 * 0.01, (k + 1) as f64 * 0.01).unwrap();
        }
        // t = 0, 0.02, 0.04.
        assert_eq!(fmu.snapshots.as_ref().unwrap().series.len(), 3);
        assert!(dir.join("particles.pvd").is_file());
        std::fs::remove_dir_all(&dir).unwrap();
        set(&t, &mut v, "method", Value::Integer(item(&Method::Linear)));
        let e = TankFmu::initialize(Values { table: &t, slots: &v }, Experiment::default()).unwrap_err();
        assert!(e.0.contains("need an SPH method"), "{e}");
    }

    /// Method auto: a small expected amplitude gives the linear model, a large one SPH; the
    /// experiment's tolerance overrides `auto.tolerance`.
    #[test]
    fn auto_plans_for_the_expected_amplitude_and_tolerance() {
        let (t, mut v) = start_values();
        set(&t, &mut v, "method", Value::Integer(item(&Method::Auto)));
        set(&t, &mut v, "auto.expected_amplitude", Value::Real(0.02));
        let fmu = |v: &[Value], tolerance| {
            TankFmu::initialize(
                Values { table: &t, slots: v },
                Experiment { start_time: 0.0, tolerance, stop_time: None },
            )
            .unwrap()
        };
        let model = |v: &[Value], tolerance| fmu(v, tolerance).model;
        // The SPH model's resolution and h/Δx, as `auto` chose them (see `auto::DELTA_CANDIDATES`).
        let sph = |m: Model| match m {
            Model::Linear(_) | Model::Nonlinear(_) => None,
            Model::Sph(s) => Some((s.scene().sph.nx, s.scene().delta.smoothing_ratio)),
        };
        assert_eq!(sph(model(&v, None)), None, "linear");
        // A tolerance nothing reaches: linear theory, the most accurate at 2 cm (predicted 0.03),
        // and SPH's most accurate (nx = 120) at 0.5 m; both logged as warnings.
        let tight = fmu(&v, Some(1e-4));
        let note = tight.setup_note().unwrap();
        assert!(note.warning && note.message.starts_with("method auto → linear"), "{note:?}");
        assert_eq!(sph(tight.model), None);
        set(&t, &mut v, "auto.expected_amplitude", Value::Real(0.5));
        assert_eq!(sph(model(&v, Some(1e-4))), Some((120, 2.0)), "a tight experiment tolerance, large waves");
        let note = fmu(&v, None).setup_note().unwrap();
        assert!(!note.warning && note.message.contains("nx = 120"), "the default tolerance 0.2: {note:?}");
        set(&t, &mut v, "auto.expected_amplitude", Value::Real(1.5));
        assert_eq!(sph(model(&v, Some(0.5))), Some((60, 2.0)), "waves up to the roof need SPH at nx ≥ 60");
    }
}
