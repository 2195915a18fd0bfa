//! The SPH method through the FMU binary: bitwise the library, a saved particle state restores
//! bitwise, and a solver failure is fmi2Discard at the last good state.

mod common;

use common::*;
use slosh::fmi::tank::{MAX_PROBES, item, vr};
use slosh::scene::{Method, TimeStepPolicy};
use slosh::{Model, Scene, TankModel};

const H: f64 = 0.02;

fn scene() -> Scene {
    let mut s = Scene { method: Method::Seed, fill_height: 1.5, ..Scene::default() };
    s.sph.nx = 20;
    s.sph.time_step = TimeStepPolicy::Adaptive;
    s.sph.cfl = Some(0.1);
    s
}

/// `scene()` as FMU parameters (method seed), at time-step policy `time_step`.
fn start(lib: &std::sync::Arc<libloading::Library>, extra: &[(u32, f64)], time_step: TimeStepPolicy) -> Instance {
    let fmu = Instance::new(lib);
    let mut reals = vec![(vr::FILL_HEIGHT, 1.5), (vr::SPH_CFL, 0.1)];
    reals.extend_from_slice(extra);
    fmu.initialise(
        &reals,
        &[(vr::METHOD, item(&Method::Seed)), (vr::SPH_NX, 20), (vr::SPH_TIME_STEP, item(&time_step))],
    );
    fmu
}

fn library_outputs(m: &Model) -> Vec<u64> {
    let mut o = m.outputs();
    o.eta_probes.resize(MAX_PROBES, 0.0);
    o.values().iter().map(|v| v.to_bits()).collect()
}

fn bits(v: &[f64]) -> Vec<u64> {
    v.iter().map(|x| x.to_bits()).collect()
}

fn a_x(t: f64) -> f64 {
    2.0 * (std::f64::consts::TAU * 0.8 * t).sin()
}

#[test]
fn sph_through_the_fmu_is_the_library_and_restores_bitwise() {
    let lib = load();
    let fmu = start(&lib, &[], TimeStepPolicy::Adaptive);
    let mut model = Model::new(&scene()).unwrap();
    assert_eq!(bits(&fmu.outputs()), library_outputs(&model));
    let step = |fmu: &Instance, k: usize| {
        let t = k as f64 * H;
        assert_eq!(fmu.set_real(&[vr::A_X], &[a_x(t)]), OK);
        assert_eq!(fmu.do_step(t, H), OK, "{:?}", fmu.log());
        bits(&fmu.outputs())
    };
    for k in 0..5 {
        let got = step(&fmu, k);
        let (t, a) = (k as f64 * H, a_x(k as f64 * H));
        model.advance(t + H, &|_| a).unwrap();
        assert_eq!(got, library_outputs(&model), "step {k}");
    }
    assert!(fmu.outputs()[0] != 0.0, "the surface moves");

    let mut state = std::ptr::null_mut();
    assert_eq!(fmu.get_state(&mut state), OK);
    let bytes = fmu.serialize(state);
    let uninterrupted: Vec<_> = (5..10).map(|k| step(&fmu, k)).collect();
    let mut restored = std::ptr::null_mut();
    assert_eq!(fmu.deserialize(&bytes, &mut restored), OK, "{:?}", fmu.log());
    assert_eq!(fmu.set_state(restored), OK);
    let again: Vec<_> = (5..10).map(|k| step(&fmu, k)).collect();
    assert_eq!(again, uninterrupted);
    // A state whose particle arrays disagree (one x fewer) is refused when it is read, not at the
    // next step.
    fmu.assert_refuses(&crafted(&bytes, r#""particles":{"x":["#, ""), "particle arrays of different lengths");
    // So is one whose scene gives other physics than the state holds (a stiffer equation of state).
    fmu.assert_refuses(&crafted(&bytes, r#""stiffness":"#, "400.0,"), "equation of state");
    assert_eq!(fmu.free_state(&mut state), OK);
    assert_eq!(fmu.free_state(&mut restored), OK);
}

#[test]
fn a_solver_failure_is_a_discard_at_the_last_good_state() {
    let lib = load();
    // A fixed step far above the acoustic limit (~5·10⁻⁴ s here) blows up.
    let fmu = start(&lib, &[(vr::SPH_DT, 0.005)], TimeStepPolicy::Fixed);
    let mut s = scene();
    s.sph.time_step = TimeStepPolicy::Fixed;
    s.sph.dt = 0.005;
    let mut model = Model::new(&s).unwrap();
    let h = 0.05;
    let failed_at = (0..200)
        .find(|&k| {
            let t = k as f64 * h;
            let status = fmu.do_step(t, h);
            let lib = model.advance(t + h, &|_| 0.0);
            assert_eq!(status == DISCARD, lib.is_err(), "step {k}: {:?}", fmu.log());
            status == DISCARD
        })
        .expect("the run fails");
    let message = fmu.last_message();
    assert!(message.contains("fmi2DoStep: step from t = ") && message.contains("last good state"), "{message}");
    assert_eq!(fmu.log().last().unwrap().category, "logStatusDiscard");
    let (status, last) = fmu.real_status(2);
    assert_eq!((status, last), (OK, model.time()), "fmi2LastSuccessfulTime");
    assert!(last < (failed_at + 1) as f64 * h);
    assert_eq!(bits(&fmu.outputs()), library_outputs(&model), "outputs of the last good state");
    let terminated = {
        let f: libloading::Symbol<unsafe extern "C" fn(*mut std::ffi::c_void, i32, *mut i32) -> i32> =
            unsafe { fmu.lib.get(b"fmi2GetBooleanStatus") }.unwrap();
        let mut v = 0;
        assert_eq!(unsafe { f(fmu.c, 3, &mut v) }, OK);
        v
    };
    assert_eq!(terminated, 0, "a failed step is not the model ending the simulation");
    assert_eq!(fmu.do_step(last, h), ERROR, "no step after a failed one");
    assert_eq!(fmu.call0("fmi2Reset"), OK);
}

/// An absurd but finite base acceleration under the delta scheme fails the step with fmi2Discard
/// like any blow-up (review: a_x = 1e100 aborted the host process on a 8·10¹⁷-byte allocation for
/// the kept pair list, sized from a ghost's overflowed density; a_x = 1e300 panicked on a capacity
/// overflow, fmi2Error).
#[test]
fn an_absurd_acceleration_under_delta_is_a_discard_not_an_abort() {
    let lib = load();
    for a in [1e100, 1e300, -1e200] {
        let fmu = Instance::new(&lib);
        fmu.initialise(&[(vr::FILL_HEIGHT, 1.5)], &[(vr::METHOD, item(&Method::Delta)), (vr::SPH_NX, 12)]);
        assert_eq!(fmu.set_real(&[vr::A_X], &[a]), OK);
        assert_eq!(fmu.do_step(0.0, H), DISCARD, "a_x = {a}: {:?}", fmu.log());
        let message = fmu.last_message();
        assert!(message.contains("last good state at t = 0 s") && !message.contains("panic"), "{message}");
        assert_eq!(fmu.real_status(2), (OK, 0.0), "fmi2LastSuccessfulTime");
        assert!(fmu.outputs().iter().all(|v| v.is_finite()), "the outputs of the start");
    }
}

/// The model clock (slosh::clock): a master's rounding of its communication points does not reach
/// the solver. Stepped with t_k = k·h and h_k = t_{k+1} − t_k (fmpy), with a running sum t += h (the
/// FMI Compliance Checker), with whole nanoseconds converted to seconds (libcosim) and with
/// t_k = k/100, the seed and delta schemes give bitwise the same outputs, and those of the library
/// model advanced to k/100. They did not: the last sub-step took
/// whatever time the master's rounding left (t_35 = 0.35000000000000003 against 0.35), and the flow
/// carried the difference on.
#[test]
fn a_masters_rounding_of_its_times_does_not_reach_the_model() {
    const STEPS: usize = 45;
    let h = 0.01;
    let lib = load();
    let product: Vec<(f64, f64)> = (0..STEPS).map(|k| (k as f64 * h, (k + 1) as f64 * h - k as f64 * h)).collect();
    let sum: Vec<(f64, f64)> = (0..STEPS).scan(0.0, |t, _| Some((std::mem::replace(t, *t + h), h))).collect();
    let quotient: Vec<(f64, f64)> = (0..STEPS).map(|k| (k as f64 / 100.0, h)).collect();
    let seconds = |ns: u64| ns as f64 / 1e9;
    let nanoseconds: Vec<(f64, f64)> =
        (0..STEPS as u64).map(|k| (seconds(k * 10_000_000), seconds(10_000_000))).collect();
    assert!(product.iter().zip(&quotient).any(|(a, b)| a.0 + a.1 != b.0 + b.1), "the masters' times differ");
    assert!(sum.iter().zip(&quotient).any(|(a, b)| a.0 != b.0));
    for policy in [TimeStepPolicy::Fixed, TimeStepPolicy::Adaptive] {
        let run = |points: &[(f64, f64)]| -> Vec<Vec<u64>> {
            let fmu = start(&lib, &[], policy);
            points
                .iter()
                .enumerate()
                .map(|(k, &(t, step))| {
                    // The same input at every point: the clock is under test, not the input.
                    assert_eq!(fmu.set_real(&[vr::A_X], &[a_x(k as f64 / 100.0)]), OK);
                    assert_eq!(fmu.do_step(t, step), OK, "{:?}", fmu.log());
                    bits(&fmu.outputs())
                })
                .collect()
        };
        let reference = run(&quotient);
        assert_eq!(run(&product), reference, "{policy:?}: t_k = k·h");
        assert_eq!(run(&sum), reference, "{policy:?}: t += h");
        assert_eq!(run(&nanoseconds), reference, "{policy:?}: whole nanoseconds");
        let mut s = scene();
        s.sph.time_step = policy;
        let mut model = Model::new(&s).unwrap();
        for (k, row) in reference.iter().enumerate() {
            let a = a_x(k as f64 / 100.0);
            model.advance((k + 1) as f64 / 100.0, &|_| a).unwrap();
            assert_eq!(row, &library_outputs(&model), "{policy:?}, step {k}: the library on the grid");
        }
    }
}
