//! The tank FMU's binary, loaded as a master would: results against the library, misuse, FMU state.

mod common;

use common::*;
use slosh::clock::snap;
use slosh::fmi::tank::{MAX_PROBES, vr};
use slosh::scene::Method;
use slosh::{Model, Outputs, Scene, TankModel};

const H: f64 = 0.01;

/// The scene the parameters of `params` describe.
fn scene(fill: f64) -> Scene {
    Scene { fill_height: fill, method: Method::Linear, probes: vec![0.6, 2.0], ..Scene::default() }
}

/// Real and Integer parameters as (value reference, value).
type Params = (Vec<(u32, f64)>, Vec<(u32, i32)>);

fn params(fill: f64) -> Params {
    (
        vec![(vr::FILL_HEIGHT, fill), (vr::PROBES, 0.6), (vr::PROBES + 1, 2.0)],
        vec![(vr::METHOD, 1), (vr::PROBE_COUNT, 2)],
    )
}

fn start(lib: &std::sync::Arc<libloading::Library>, fill: f64) -> Instance {
    let i = Instance::new(lib);
    let (r, n) = params(fill);
    i.initialise(&r, &n);
    i
}

fn library_outputs(m: &Model) -> Vec<f64> {
    let mut o = m.outputs();
    o.eta_probes.resize(MAX_PROBES, 0.0);
    o.values()
}

fn excitation(t: f64) -> f64 {
    0.8 * (std::f64::consts::TAU * 0.6 * t).sin()
}

fn bits(v: &[f64]) -> Vec<u64> {
    v.iter().map(|x| x.to_bits()).collect()
}

/// Held input, then ramped input (with derivatives): every output bitwise the library's, stepped with
/// the same input semantics on the FMU's clock (the master here adds H up, off the nanosecond grid
/// by rounding from t = 0.3 on).
#[test]
fn outputs_are_the_library_results_bitwise() {
    let lib = load();
    let fmu = start(&lib, 1.5);
    let mut model = Model::new(&scene(1.5)).unwrap();
    assert_eq!(bits(&fmu.outputs()), bits(&library_outputs(&model)), "initial outputs");
    let mut t = 0.0;
    for k in 0..100 {
        let a = excitation(t);
        assert_eq!(fmu.set_real(&[vr::A_X], &[a]), OK);
        let slope = if k >= 50 { (excitation(t + H) - a) / H } else { 0.0 };
        if k >= 50 {
            assert_eq!(fmu.set_input_derivative(vr::A_X, slope), OK, "{:?}", fmu.log());
        }
        assert_eq!(fmu.do_step(t, H), OK, "{:?}", fmu.log());
        let t0 = snap(t);
        model.advance(snap(t + H), &|tau| a + slope * (tau - t0)).unwrap();
        t += H;
        assert_eq!(bits(&fmu.outputs()), bits(&library_outputs(&model)), "step {k}");
    }
    let (s, last) = fmu.real_status(2);
    assert_eq!((s, last), (OK, snap(t)), "fmi2LastSuccessfulTime");
}

#[test]
fn restoring_a_state_and_continuing_is_bitwise_the_uninterrupted_run() {
    let lib = load();
    let fmu = start(&lib, 2.0);
    let run = |fmu: &Instance, from: usize, to: usize| -> Vec<Vec<f64>> {
        (from..to)
            .map(|k| {
                let t = k as f64 * H;
                assert_eq!(fmu.set_real(&[vr::A_X], &[excitation(t)]), OK);
                assert_eq!(fmu.do_step(t, H), OK, "{:?}", fmu.log());
                fmu.outputs()
            })
            .collect()
    };
    run(&fmu, 0, 30);
    let mut state = std::ptr::null_mut();
    assert_eq!(fmu.get_state(&mut state), OK);
    let bytes = fmu.serialize(state);
    let uninterrupted = run(&fmu, 30, 60);

    // In memory: back to step 30 and again.
    assert_eq!(fmu.set_state(state), OK);
    assert_eq!(bits(&run(&fmu, 30, 60).concat()), bits(&uninterrupted.concat()));

    // Serialised, into a fresh instance of another fill: it becomes the saved one.
    let other = start(&lib, 1.0);
    let mut restored = std::ptr::null_mut();
    assert_eq!(other.deserialize(&bytes, &mut restored), OK, "{:?}", other.log());
    assert_eq!(other.set_state(restored), OK);
    assert_eq!(bits(&run(&other, 30, 60).concat()), bits(&uninterrupted.concat()));

    // A corrupted or foreign state is refused with a reason.
    let mut bad = std::ptr::null_mut();
    let foreign =
        String::from_utf8(bytes.clone()).unwrap().replacen(&guid(), "{00000000-0000-0000-0000-000000000000}", 1);
    other.assert_refuses(foreign.as_bytes(), "from GUID {00000000");
    assert_eq!(other.deserialize(&bytes[..bytes.len() / 2], &mut bad), ERROR);
    assert!(bad.is_null());
    // A state with one modal amplitude fewer than its modes is refused when it is read.
    other.assert_refuses(&crafted(&bytes, r#""q":["#, ""), "amplitudes");
    // So is one whose scene gives other modes than the state holds (another fill).
    other.assert_refuses(&crafted(&bytes, r#""fill_height":"#, "1.5,"), "modes other than");

    for (i, s) in [(&fmu, &mut state), (&other, &mut restored)] {
        assert_eq!(i.free_state(s), OK);
        assert!(s.is_null());
    }
}

#[test]
fn instances_in_threads_keep_their_own_results() {
    let lib = load();
    let handles: Vec<_> = [1.0, 2.5]
        .into_iter()
        .map(|fill| {
            let fmu = start(&lib, fill);
            std::thread::spawn(move || {
                let mut model = Model::new(&scene(fill)).unwrap();
                for k in 0..50 {
                    let (t, a) = (k as f64 * H, excitation(k as f64 * H));
                    assert_eq!(fmu.set_real(&[vr::A_X], &[a]), OK);
                    assert_eq!(fmu.do_step(t, H), OK);
                    model.advance(snap(t + H), &|_| a).unwrap();
                    assert_eq!(bits(&fmu.outputs()), bits(&library_outputs(&model)), "fill {fill}, step {k}");
                }
            })
        })
        .collect();
    for h in handles {
        h.join().unwrap();
    }
}

#[test]
fn a_wrong_guid_is_refused_and_logged() {
    let lib = load();
    let log = Instance::try_new(&lib, "{not-this-one}").err().expect("refused");
    let m = &log.last().unwrap();
    assert_eq!((m.status, m.category.as_str()), (ERROR, "logStatusError"));
    assert!(m.text.contains("GUID \"{not-this-one}\" does not match"), "{}", m.text);
}

#[test]
fn calls_in_the_wrong_state_fail_and_reset_recovers() {
    let lib = load();
    let fmu = Instance::new(&lib);
    assert_eq!(fmu.do_step(0.0, H), ERROR);
    assert!(fmu.last_message().contains("fmi2DoStep: not allowed in state instantiated"), "{}", fmu.last_message());
    // After an error only recovery calls are allowed.
    assert_eq!(fmu.call0("fmi2EnterInitializationMode"), ERROR);
    assert!(fmu.last_message().contains("in state error"), "{}", fmu.last_message());
    assert_eq!(fmu.call0("fmi2Reset"), OK);
    assert_eq!(fmu.call0("fmi2ExitInitializationMode"), ERROR, "exit before enter");
    assert_eq!(fmu.call0("fmi2Reset"), OK);
    let (r, n) = params(1.5);
    fmu.initialise(&r, &n);
    assert_eq!(fmu.call0("fmi2EnterInitializationMode"), ERROR, "initialised twice");
    assert_eq!(fmu.call0("fmi2Reset"), OK);
    fmu.initialise(&r, &n);
    assert_eq!(fmu.call0("fmi2CancelStep"), ERROR);
    assert_eq!(fmu.call0("fmi2Reset"), OK);
    fmu.initialise(&r, &n);
    assert_eq!(fmu.call0("fmi2Terminate"), OK);
    assert_eq!(fmu.do_step(0.0, H), ERROR, "step after terminate");
    assert_eq!(fmu.call0("fmi2Reset"), OK);
    fmu.initialise(&r, &n);
    assert_eq!(fmu.do_step(0.0, H), OK, "{:?}", fmu.log());
}

#[test]
fn bad_values_references_and_pointers_fail_with_a_reason() {
    let lib = load();
    let fmu = start(&lib, 1.5);
    let expect = |status: i32, text: &str| {
        assert_eq!(status, ERROR, "{text}");
        assert!(fmu.last_message().contains(text), "{:?} should contain {text:?}", fmu.last_message());
        assert_eq!(fmu.call0("fmi2Reset"), OK);
        let (r, n) = params(1.5);
        fmu.initialise(&r, &n);
    };
    expect(fmu.get_real(&[9999]).0, "no Real variable has value reference 9999");
    expect(fmu.set_real(&[vr::A_X], &[f64::NAN]), "a_x = NaN: NaN is not a finite number");
    expect(fmu.set_real(&[vr::A_X], &[f64::INFINITY]), "a_x = inf");
    expect(fmu.set_real(&[vr::FILL_HEIGHT], &[1.0]), "fill_height is a fixed parameter");
    expect(fmu.set_real(&[vr::OUTPUTS], &[1.0]), "eta_left is an output and cannot be set");
    expect(fmu.do_step(0.5, H), "currentCommunicationPoint = 0.5 s, but the instance is at t = 0 s");
    expect(fmu.do_step(0.0, 0.0), "communicationStepSize = 0: must be a finite number > 0");
    expect(fmu.do_step(0.0, -H), "communicationStepSize = -0.01");
    expect(fmu.do_step(0.0, f64::NAN), "communicationStepSize = NaN");
    expect(fmu.set_input_derivative(vr::OUTPUTS + 2, 1.0), "eta_probe1 is not an input");
    expect(fmu.set_input_derivative(vr::A_X, f64::NAN), "derivative of a_x = NaN");
    // Null arrays with a nonzero count.
    let get = {
        let f: libloading::Symbol<unsafe extern "C" fn(*mut std::ffi::c_void, *const u32, usize, *mut f64) -> i32> =
            unsafe { fmu.lib.get(b"fmi2GetReal") }.unwrap();
        *f
    };
    expect(unsafe { get(fmu.c, std::ptr::null(), 1, [0.0].as_mut_ptr()) }, "vr is a null pointer");
    expect(unsafe { get(fmu.c, [vr::A_X].as_ptr(), 1, std::ptr::null_mut()) }, "value is a null pointer");
    // A null instance is an error, not a crash.
    assert_eq!(unsafe { get(std::ptr::null_mut(), [0].as_ptr(), 1, [0.0].as_mut_ptr()) }, ERROR);
    // A set that fails changes nothing, not even its valid part (values stay readable in the error state).
    assert_eq!(fmu.set_real(&[vr::A_X], &[0.5]), OK);
    assert_eq!(fmu.set_real(&[vr::A_X, vr::A_X], &[0.25, f64::NAN]), ERROR);
    assert_eq!(fmu.get_real(&[vr::A_X]), (OK, vec![0.5]));
}

#[test]
fn an_invalid_scene_fails_initialisation_naming_the_field() {
    let lib = load();
    let fmu = Instance::new(&lib);
    assert_eq!(fmu.setup(0.0), OK);
    assert_eq!(fmu.call0("fmi2EnterInitializationMode"), OK);
    assert_eq!(fmu.set_integer(&[vr::METHOD], &[6]), ERROR);
    assert!(
        fmu.last_message().contains(
            "method = 6: 6 is not an item of Method (1 = linear, 2 = seed, 3 = delta, 4 = auto, 5 = nonlinear)"
        ),
        "{}",
        fmu.last_message()
    );
    assert_eq!(fmu.call0("fmi2Reset"), OK);
    assert_eq!(fmu.call0("fmi2EnterInitializationMode"), OK);
    assert_eq!(fmu.set_real(&[vr::FILL_HEIGHT], &[3.5]), OK, "checked when the scene is built");
    assert_eq!(fmu.call0("fmi2ExitInitializationMode"), ERROR);
    let m = fmu.last_message();
    assert!(m.contains("invalid scene: fill_height = 3.5: must be > 0 and < tank.height = 3"), "{m}");
}

#[test]
fn outputs_can_be_read_in_initialisation_mode_and_reflect_the_parameters() {
    let lib = load();
    let fmu = Instance::new(&lib);
    assert_eq!(fmu.setup(0.0), OK);
    assert_eq!(fmu.get_real(&[vr::OUTPUTS]).0, ERROR, "not readable before initialisation mode");
    assert_eq!(fmu.call0("fmi2Reset"), OK);
    assert_eq!(fmu.call0("fmi2EnterInitializationMode"), OK);
    let (r, n) = params(1.5);
    for (vr, v) in r {
        assert_eq!(fmu.set_real(&[vr], &[v]), OK);
    }
    for (vr, v) in n {
        assert_eq!(fmu.set_integer(&[vr], &[v]), OK);
    }
    let model = Model::new(&scene(1.5)).unwrap();
    assert_eq!(bits(&fmu.outputs()), bits(&library_outputs(&model)));
    let (s, fill) = fmu.get_real(&[vr::FILL_HEIGHT]);
    assert_eq!((s, fill[0]), (OK, 1.5));
}

#[test]
fn debug_logging_follows_fmi2_set_debug_logging() {
    let lib = load();
    let (r, n) = params(1.5);
    let info = |fmu: &Instance| fmu.log().iter().filter(|m| m.status == OK).count();
    // Instantiated with loggingOn = false: failures only.
    let fmu = Instance::new(&lib);
    fmu.initialise(&r, &n);
    assert_eq!(info(&fmu), 0, "{:?}", fmu.log());
    assert_eq!(fmu.call0("fmi2Reset"), OK);
    assert_eq!(fmu.set_debug_logging(true, &["logStatusWarning"]), OK);
    fmu.initialise(&r, &n);
    assert_eq!(info(&fmu), 0, "logAll is not selected");
    assert_eq!(fmu.call0("fmi2Reset"), OK);
    assert_eq!(fmu.set_debug_logging(true, &[]), OK);
    fmu.initialise(&r, &n);
    let m = fmu.log().into_iter().find(|m| m.status == OK).expect("an information message");
    assert_eq!((m.category.as_str(), m.text.as_str()), ("logAll", "initialised at t = 0 s"));
    // logAll's information on steps and termination, one line each.
    let before = fmu.log().len();
    for k in 0..3 {
        assert_eq!(fmu.do_step(k as f64 * 0.5, 0.5), OK);
    }
    assert_eq!(fmu.call0("fmi2Terminate"), OK);
    let lines: Vec<(String, String)> =
        fmu.log()[before..].iter().map(|m| (m.category.clone(), m.text.clone())).collect();
    let expected: Vec<(String, String)> = [
        "stepped from t = 0 s to t = 0.5 s",
        "stepped from t = 0.5 s to t = 1 s",
        "stepped from t = 1 s to t = 1.5 s",
        "terminated at t = 1.5 s",
    ]
    .iter()
    .map(|t| ("logAll".into(), t.to_string()))
    .collect();
    assert_eq!(lines, expected);
    // fmi2Discard has its own category.
    assert_eq!(fmu.real_status(0).0, DISCARD);
    let m = fmu.log().pop().unwrap();
    assert_eq!((m.status, m.category.as_str()), (DISCARD, "logStatusDiscard"), "{}", m.text);
    assert_eq!(fmu.set_debug_logging(true, &["logNothing"]), ERROR);
    assert!(fmu.last_message().contains("unknown log category \"logNothing\""), "{}", fmu.last_message());
}

/// Parameters the scene accepts but that give the linear model periods far below any sub-step it can
/// take (a 10⁻³⁰⁰ m tank; gravity is now bounded to 1000 m/s²) fail the step at once with
/// fmi2Discard, as the SPH model's collapsed time step does (review: the step never returned, 20
/// sub-steps per shortest period being some 10¹⁴⁸ sub-steps, and the master hung with it).
#[test]
fn a_linear_step_with_a_collapsed_sub_step_is_a_discard_not_a_hang() {
    let lib = load();
    let fmu = Instance::new(&lib);
    fmu.initialise(&[(vr::TANK_LENGTH, 1e-300)], &[(vr::METHOD, 1)]);
    let (done, finished) = std::sync::mpsc::channel();
    let stepping = std::thread::spawn(move || {
        let status = fmu.do_step(0.0, H);
        done.send(()).unwrap();
        (status, fmu)
    });
    finished.recv_timeout(std::time::Duration::from_secs(10)).expect("the step returns");
    let (status, fmu) = stepping.join().unwrap();
    assert_eq!(status, DISCARD, "{:?}", fmu.log());
    let message = fmu.last_message();
    assert!(message.contains("last good state at t = 0 s") && message.contains("time step collapsed"), "{message}");
}

/// Direct feedthrough through the C interface: a_x set at a communication point reaches the outputs
/// read there — the impulsive force is −m_imp a_x of the value set — and the next step is the one a
/// master that never read them gets. (The outputs kept the input of the step before: the force of
/// a_x = 1 after a_x = 2 was set.)
#[test]
fn outputs_read_after_an_input_is_set_follow_it() {
    let lib = load();
    let (reader, other) = (start(&lib, 1.5), start(&lib, 1.5));
    let impulsive = Outputs::channels(MAX_PROBES).iter().position(|c| c.name == "force_impulsive").unwrap();
    let convective = Outputs::channels(MAX_PROBES).iter().position(|c| c.name == "force_convective").unwrap();
    for fmu in [&reader, &other] {
        assert_eq!(fmu.set_real(&[vr::A_X], &[1.0]), OK);
        assert_eq!(fmu.do_step(0.0, H), OK);
    }
    let at_one = reader.outputs();
    assert_eq!(reader.set_real(&[vr::A_X], &[2.0]), OK);
    let at_two = reader.outputs();
    assert_eq!(at_two[impulsive], 2.0 * at_one[impulsive], "−m_imp a_x, of the a_x just set");
    assert_eq!(at_two[convective], at_one[convective], "the state is not stepped");
    assert_eq!(other.set_real(&[vr::A_X], &[2.0]), OK);
    for fmu in [&reader, &other] {
        assert_eq!(fmu.do_step(H, H), OK);
    }
    assert_eq!(bits(&reader.outputs()), bits(&other.outputs()));
}
