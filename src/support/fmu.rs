//! The support as an FMU (`slosh_support`): parameters m, k, ζ, u0, v0; inputs a_g and F_fluid;
//! outputs a_tank (→ the tank FMU's `a_x`), u, v and the base shear.

use super::{Support, SupportParameters, limits};
use crate::bounds::ANY;
use crate::fmi::model::{Experiment, FmuModel, Inputs, ModelError, ModelInfo, StepFailure};
use crate::fmi::variables::{ValueRef, Values, Variable};
use serde::{Deserialize, Serialize};

/// Value references.
pub mod vr {
    use super::ValueRef;
    pub const A_G: ValueRef = 0;
    pub const F_FLUID: ValueRef = 1;
    pub const MASS: ValueRef = 2;
    pub const STIFFNESS: ValueRef = 3;
    pub const DAMPING_RATIO: ValueRef = 4;
    pub const U0: ValueRef = 5;
    pub const V0: ValueRef = 6;
    pub const A_TANK: ValueRef = 10;
    pub const U: ValueRef = 11;
    pub const V: ValueRef = 12;
    pub const BASE_SHEAR: ValueRef = 13;
}

fn variables() -> Vec<Variable> {
    let p = SupportParameters::default();
    let real = |name, vr, unit, start, description| Variable::real_parameter(name, vr, unit, start, ANY, description);
    vec![
        Variable::input(
            "a_g",
            vr::A_G,
            "m/s2",
            0.0,
            "Absolute horizontal ground acceleration, +x to the right; held over a step, or ramped with the \
             derivative from fmi2SetRealInputDerivatives",
        ),
        Variable::input(
            "F_fluid",
            vr::F_FLUID,
            "N",
            0.0,
            "Horizontal force of the liquid on the tank, +x to the right (the tank FMU's force_net_x); held or ramped",
        ),
        Variable::real_parameter(
            "mass",
            vr::MASS,
            "kg",
            p.mass,
            limits::MASS,
            "Mass moving with the tank base, without the liquid (> 0)",
        ),
        Variable::real_parameter(
            "stiffness",
            vr::STIFFNESS,
            "N/m",
            p.stiffness,
            limits::STIFFNESS,
            "Lateral stiffness of the support (> 0)",
        ),
        Variable::real_parameter(
            "damping_ratio",
            vr::DAMPING_RATIO,
            "1",
            p.damping_ratio,
            limits::DAMPING_RATIO,
            "Viscous damping ratio, 0 <= zeta < 1",
        ),
        real("u0", vr::U0, "m", p.u0, "Initial displacement of the tank base relative to the ground"),
        real("v0", vr::V0, "m/s", p.v0, "Initial velocity of the tank base relative to the ground"),
        Variable::output(
            "a_tank",
            vr::A_TANK,
            "m/s2",
            "Absolute horizontal acceleration of the tank base a_g + u'' = (F_fluid - c u' - k u)/m (the tank FMU's a_x)",
        )
        .depending_on(&[vr::F_FLUID]),
        Variable::output("u", vr::U, "m", "Displacement of the tank base relative to the ground, +x to the right"),
        Variable::output("v", vr::V, "m/s", "Velocity of the tank base relative to the ground"),
        Variable::output("base_shear", vr::BASE_SHEAR, "N", "Shear force k u + c u' the support carries to the ground"),
    ]
}

const DOCUMENTATION: &str = r#"
<h2>What it computes</h2>
<p>A linear elastic single-degree-of-freedom support of the tank: m ü + c u̇ + k u = −m a_g + F_fluid, with u the
displacement of the tank base relative to the ground, c = 2ζ√(km), a_g the ground acceleration and F_fluid the
liquid's horizontal force on the tank (connect the tank FMU's <code>force_net_x</code>). The output
<code>a_tank</code> = a_g + ü = (F_fluid − c u̇ − k u)/m is the tank base's absolute acceleration (connect it to the
tank FMU's <code>a_x</code>); <code>base_shear</code> = k u + c u̇.</p>
<h2>Integration</h2>
<p>Each step is integrated exactly for loads varying linearly over the step (Nigam–Jennings recurrence), for any
step length: with held inputs the loads are constant over the step, with input derivatives
(fmi2SetRealInputDerivatives) they are the ramps u(t) + u'(t)(τ − t). Outputs at a communication point use the
input values at its end (the ramp's end value, or the held value), and those set at it: the support has direct
feedthrough from F_fluid to a_tank (declared in ModelStructure), which a master resolves by iterating (or accepts a
one-step lag with explicit coupling; see the master's documentation for when that is stable).</p>
"#;

/// The support model as an FMU.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct SupportFmu {
    support: Support,
}

fn failure(t: f64, e: ModelError) -> StepFailure {
    StepFailure { last_good_time: t, message: e.0 }
}

impl FmuModel for SupportFmu {
    fn info() -> ModelInfo {
        ModelInfo {
            identifier: "slosh_support",
            description:
                "Linear elastic SDOF support of a tank, driven by the ground acceleration and the liquid's force".into(),
            version: env!("CARGO_PKG_VERSION"),
            variables: variables(),
            default_experiment: (0.0, 10.0, 0.01),
            documentation: DOCUMENTATION.into(),
        }
    }

    fn initialize(values: Values<'_>, _experiment: Experiment) -> Result<Self, ModelError> {
        let p = SupportParameters {
            mass: values.real(vr::MASS)?,
            stiffness: values.real(vr::STIFFNESS)?,
            damping_ratio: values.real(vr::DAMPING_RATIO)?,
            u0: values.real(vr::U0)?,
            v0: values.real(vr::V0)?,
        };
        let support =
            Support::new(p, values.real(vr::A_G)?, values.real(vr::F_FLUID)?).map_err(|e| ModelError(e.to_string()))?;
        Ok(SupportFmu { support })
    }

    fn do_step(&mut self, inputs: Inputs<'_>, t: f64, t_end: f64) -> Result<(), StepFailure> {
        let h = t_end - t;
        let (a, a_slope) = inputs.ramp(vr::A_G).map_err(|e| failure(t, e))?;
        let (f, f_slope) = inputs.ramp(vr::F_FLUID).map_err(|e| failure(t, e))?;
        // The loads at t are the values set now (a master may change a held input between steps).
        self.support.a_g = a;
        self.support.force = f;
        // A response that is not finite is the shim's to catch: it undoes the step (fmi2Discard).
        self.support.step(h, a + a_slope * h, f + f_slope * h);
        Ok(())
    }

    fn outputs(&self) -> Vec<f64> {
        let o = self.support.outputs();
        vec![o.a_tank, o.u, o.v, o.base_shear]
    }

    fn feed_through(&mut self, inputs: Inputs<'_>) -> Result<(), ModelError> {
        (self.support.a_g, self.support.force) = (inputs.ramp(vr::A_G)?.0, inputs.ramp(vr::F_FLUID)?.0);
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::fmi::variables::{BaseType, Table, Value};

    #[test]
    fn table_is_valid_and_the_start_values_build_the_default_support() {
        let t = Table::new(variables()).unwrap();
        crate::fmi::description::model_description_xml(&SupportFmu::info()).unwrap();
        let v = t.start_values();
        let m = SupportFmu::initialize(Values { table: &t, slots: &v }, Experiment::default()).unwrap();
        assert_eq!(m.support.parameters, SupportParameters::default());
        assert_eq!(m.outputs().len(), t.real_outputs().count());
    }

    /// An instance stepped once, from t = 0 to 0.01 s under a_g = 1 m/s².
    fn stepped_once() -> crate::fmi::instance::Instance<SupportFmu> {
        use crate::fmi::instance::Instance;
        use crate::fmi::logger::Logger;
        let guid = crate::fmi::description::guid(&SupportFmu::info()).unwrap();
        let mut i = Instance::<SupportFmu>::new(Logger::new(None, std::ptr::null_mut(), "s", false), &guid)
            .unwrap_or_else(|(_, e)| panic!("{e}"));
        i.enter_initialization().unwrap();
        i.exit_initialization().unwrap();
        i.set(BaseType::Real, &[vr::A_G], vec![Value::Real(1.0)]).unwrap();
        i.do_step(0.0, 0.01).unwrap();
        i
    }

    /// a_tank = (F_fluid − c u̇ − k u)/m follows F_fluid set at a communication point (direct
    /// feedthrough, declared), u and v do not; the step after is the one taken without the read.
    #[test]
    fn a_tank_follows_the_force_set_at_a_communication_point() {
        let (mut reader, mut other) = (stepped_once(), stepped_once());
        let read = |i: &mut crate::fmi::instance::Instance<SupportFmu>| {
            i.get(BaseType::Real, &[vr::A_TANK, vr::U, vr::V]).unwrap()
        };
        let before = read(&mut reader);
        let force = Value::Real(5000.0);
        reader.set(BaseType::Real, &[vr::F_FLUID], vec![force.clone()]).unwrap();
        let after = read(&mut reader);
        let real = |v: &Value| if let Value::Real(x) = v { *x } else { unreachable!() };
        let mass = SupportParameters::default().mass;
        assert_eq!(real(&after[0]), real(&before[0]) + 5000.0 / mass);
        assert_eq!(after[1..], before[1..]);
        other.set(BaseType::Real, &[vr::F_FLUID], vec![force]).unwrap();
        for i in [&mut reader, &mut other] {
            i.do_step(0.01, 0.01).unwrap();
        }
        assert_eq!(read(&mut reader), read(&mut other));
    }

    /// A ground acceleration that overflows the response is the shim's to catch: the step is undone
    /// (fmi2Discard) and the support stays where it was, its outputs finite.
    #[test]
    fn a_step_to_a_response_that_is_not_finite_is_undone() {
        let mut i = stepped_once();
        let u = i.get(BaseType::Real, &[vr::U]).unwrap();
        i.set(BaseType::Real, &[vr::A_G], vec![Value::Real(1e308)]).unwrap();
        let f = i.do_step(0.01, 1e3).unwrap_err();
        assert!(
            f.message.contains("undone, the model stays at t = 0.01 s") && f.message.contains("is not finite"),
            "{}",
            f.message
        );
        assert_eq!(i.last_successful_time().unwrap(), 0.01);
        assert_eq!(i.get(BaseType::Real, &[vr::U]).unwrap(), u, "the outputs before the step");
    }

    /// The parameters declare the ranges the validation checks (reviewer: none were declared), and
    /// each declared bound is a value the initialisation accepts (mass, stiffness: min = 0 was
    /// declared, which it refuses).
    #[test]
    fn parameters_declare_the_validated_ranges_and_their_bounds_initialise() {
        let xml = crate::fmi::description::model_description_xml(&SupportFmu::info()).unwrap();
        for (name, range) in
            [("mass", limits::MASS), ("stiffness", limits::STIFFNESS), ("damping_ratio", limits::DAMPING_RATIO)]
        {
            let at = xml.find(&format!("name=\"{name}\"")).unwrap();
            let element = &xml[at..at + xml[at..].find("</ScalarVariable>").unwrap()];
            let (min, max) = crate::bounds::ends(&range);
            assert!(element.contains(&format!("min=\"{:?}\"", min.unwrap())), "{name}: {element}");
            assert_eq!(max.is_some(), element.contains("max="), "{name}: {element}");
        }
        let table = Table::new(variables()).unwrap();
        for (i, v) in table.variables().iter().enumerate() {
            let crate::fmi::variables::Kind::Real { min, max, .. } = v.kind else { continue };
            for bound in min.into_iter().chain(max) {
                let mut slots = table.start_values();
                slots[i] = Value::Real(bound);
                let values = Values { table: &table, slots: &slots };
                let e = SupportFmu::initialize(values, Experiment::default()).err();
                assert_eq!(e, None, "{} = {bound:?}", v.name);
            }
        }
    }
}
