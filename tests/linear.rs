//! Whole-model tests of the linear modal method against closed-form answers and the paper's Table 2.

use slosh::linear::LinearModel;
use slosh::scene::{LinearSettings, Method};
use slosh::{FailureCause, Scene, TankModel};
use std::f64::consts::PI;

/// The paper's tank (L = 3 m, 3 m high) filled to `fill`, linear method.
fn scene(fill: f64, modes: usize, damping_ratio: f64) -> Scene {
    Scene {
        fill_height: fill,
        method: Method::Linear,
        linear: LinearSettings { modes, damping_ratio },
        ..Scene::default()
    }
}

/// ω_n of mode n from the dispersion relation, written out independently of the crate.
fn omega(s: &Scene, n: usize) -> f64 {
    let k = n as f64 * PI / s.tank.length;
    (s.gravity * k * (k * s.fill_height).tanh()).sqrt()
}

/// `m` probes at the midpoints of m equal segments of the surface: the midpoint rule on them is exact
/// for ∫cos(jπx/L)dx, j < 2m, so it projects η onto the modes and integrates η² exactly.
fn midpoint_probes(s: &mut Scene, m: usize) {
    s.probes = (0..m).map(|j| s.tank.length * (j as f64 + 0.5) / m as f64).collect();
}

/// q_n = (2/L)∫η cos(k_n x) dx from the midpoint probes.
fn projection(s: &Scene, eta: &[f64], n: usize) -> f64 {
    let k = n as f64 * PI / s.tank.length;
    2.0 / eta.len() as f64 * s.probes.iter().zip(eta).map(|(x, e)| e * (k * x).cos()).sum::<f64>()
}

#[test]
fn first_mode_periods_reproduce_table_2() {
    let fills = [1.0, 1.5, 2.0, 2.25, 2.55, 2.7, 2.85];
    let t_nat = [2.22, 2.05, 1.99, 1.98, 1.97, 1.97, 1.97];
    for (&h, &t) in fills.iter().zip(&t_nat) {
        let periods = LinearModel::periods(&scene(h, 16, 0.0));
        assert_eq!(periods.len(), 16);
        assert_eq!((periods[0] * 100.0).round() / 100.0, t, "H = {h}: T1 = {}", periods[0]);
        assert!(periods.windows(2).all(|w| w[1] < w[0]), "periods decrease with n");
    }
    // The paper's "2nd dominant standing wave period of 1.132 s for the 95 % fill" is mode n = 3.
    let t3 = LinearModel::periods(&scene(2.85, 2, 0.0))[1];
    assert_eq!((t3 * 1000.0).round() / 1000.0, 1.132, "T3 = {t3}");
}

#[test]
fn free_vibration_periods_of_the_first_three_modes() {
    let mut s = scene(1.5, 3, 0.0);
    midpoint_probes(&mut s, 8);
    let mut m = LinearModel::new(&s);
    // A one-cycle pulse excites every antisymmetric mode; afterwards each vibrates freely.
    let pulse = |t: f64| if t < 0.3 { 2.0 * (2.0 * PI * t / 0.3).sin() } else { 0.0 };
    m.advance(0.3, &pulse).unwrap();
    let dt = 0.002;
    let mut samples: Vec<(f64, [f64; 3])> = Vec::new();
    for i in 1..=5000 {
        m.advance(0.3 + i as f64 * dt, &pulse).unwrap();
        let o = m.outputs();
        samples.push((o.time, [1, 3, 5].map(|n| projection(&s, &o.eta_probes, n))));
    }
    for (j, n) in [1, 3, 5].into_iter().enumerate() {
        // Zero crossings, interpolated linearly (the curvature vanishes at a crossing).
        let crossings: Vec<f64> = samples
            .windows(2)
            .filter(|w| w[0].1[j].signum() != w[1].1[j].signum())
            .map(|w| w[0].0 + (w[1].0 - w[0].0) * w[0].1[j] / (w[0].1[j] - w[1].1[j]))
            .collect();
        assert!(crossings.len() >= 9, "mode {n}: {} crossings", crossings.len());
        let period = 2.0 * (crossings[crossings.len() - 1] - crossings[0]) / (crossings.len() - 1) as f64;
        let expected = 2.0 * PI / omega(&s, n);
        assert!((period / expected - 1.0).abs() < 1e-6, "mode {n}: {period} vs {expected}");
    }
}

#[test]
fn damped_free_decay_of_the_first_mode_is_the_closed_form() {
    let (a, zeta) = (0.05, 0.02);
    let s = scene(2.0, 16, zeta);
    let mut m = LinearModel::with_initial_mode(&s, a);
    let w = omega(&s, 1);
    let wd = w * (1.0 - zeta * zeta).sqrt();
    for t in [0.37, 1.0, 4.2, 10.0] {
        m.advance(t, &|_| 0.0).unwrap();
        let expected =
            a * (-zeta * w * t).exp() * ((wd * t).cos() + zeta / (1.0 - zeta * zeta).sqrt() * (wd * t).sin());
        let o = m.outputs();
        assert!((o.eta_left - expected).abs() < 1e-13, "t = {t}: {} vs {expected}", o.eta_left);
        assert!((o.eta_right + expected).abs() < 1e-13, "antisymmetric");
        // Convective force of one mode: −2ρgW q₁ tanh(k₁H)/k₁ (the cosh profile integrated over
        // both walls); no impulsive part without base acceleration.
        let k = PI / s.tank.length;
        let f_conv = -2.0 * s.fluid.density * s.gravity * s.tank.width * expected * (k * s.fill_height).tanh() / k;
        assert!((o.force_convective - f_conv).abs() < 1e-4 * 2000.0 * 9.81 * a, "{} vs {f_conv}", o.force_convective);
        assert_eq!(o.force_impulsive, 0.0);
    }
}

/// ∫_0^H of the truncated tilt series on the right wall, Σ 4L/(n²π²)·tanh(k_n H)/k_n: with it the
/// impulsive force is −ρ a W [L H − 2Σ] (Housner's impulsive mass in the modal form).
fn tilt_series_on_wall(s: &Scene, modes: usize) -> f64 {
    (0..modes)
        .map(|i| {
            let n = (2 * i + 1) as f64;
            let k = n * PI / s.tank.length;
            4.0 * s.tank.length / (n * PI).powi(2) * (k * s.fill_height).tanh() / k
        })
        .sum()
}

#[test]
fn constant_acceleration_settles_to_the_tilted_static_surface() {
    let (a, modes) = (0.5, 16);
    let mut s = scene(2.0, modes, 0.5);
    s.tank.width = 2.0;
    s.probes = vec![0.3, 1.5, 2.2];
    let (rho, g, l, h, w) = (s.fluid.density, s.gravity, s.tank.length, s.fill_height, s.tank.width);
    let mut m = LinearModel::new(&s);
    // Smooth ramp over 2 s, then held; ζ = 0.5 damps the transient to e^{−45} by t = 30 s.
    let accel = |t: f64| if t < 2.0 { a * 0.5 * (1.0 - (PI * t / 2.0).cos()) } else { a };
    m.advance(2.0, &accel).unwrap();
    m.advance(30.0, &accel).unwrap();
    let o = m.outputs();

    // η: the exact tilt −(a/g)(x − L/2) — the 16 kept modes settle to their part of the static
    // series and the quasi-static correction supplies the rest.
    let xs: Vec<f64> = [0.0, l].iter().chain(&s.probes).copied().collect();
    let etas: Vec<f64> = [o.eta_left, o.eta_right].iter().chain(&o.eta_probes).copied().collect();
    for (&x, &eta) in xs.iter().zip(&etas) {
        let exact = -a / g * (x - 0.5 * l);
        assert!((eta - exact).abs() < 1e-12, "x = {x}: {eta} vs tilt {exact}");
    }
    assert!(o.eta_left > 0.0 && o.eta_right < 0.0, "liquid piles up on the left for a > 0");

    // Forces: in the settled state the pressure is exactly ρg(H − y) − ρa(x − L/2) below the still
    // level, so the net force is the liquid's inertia −ρHLWa and, with Δ = aL/(2g), the wall forces
    // are the first-order −ρgW(H²/2 ± HΔ) (the nonlinear tilted-surface −ρgW(H+Δ)²/2 differs by ρgWΔ²/2).
    let big = rho * g * h * h * w;
    let delta = a * l / (2.0 * g);
    assert!((o.force_net_x + rho * h * l * w * a).abs() < 1e-9 * big, "{o:?}");
    assert!((o.force_left + rho * g * w * (0.5 * h * h + h * delta)).abs() < 1e-9 * big, "{o:?}");
    assert!((o.force_right - rho * g * w * (0.5 * h * h - h * delta)).abs() < 1e-9 * big, "{o:?}");
    let nonlinear_left = -0.5 * rho * g * w * (h + delta).powi(2);
    assert!((o.force_left - nonlinear_left - 0.5 * rho * g * w * delta * delta).abs() < 1e-9 * big);
    assert!((o.force_bottom + rho * g * h * l * w).abs() < 1e-9 * big, "{o:?}");
    assert_eq!((o.force_roof, o.roof_pressure_max, o.roof_contact), (0.0, 0.0, 0.0));
    // Split: impulsive −ρaW(LH − 2Σ) and convective the rest (the midpoint rule on the cosh profiles
    // of the short modes costs a little accuracy).
    let f_imp = -rho * a * w * (l * h - 2.0 * tilt_series_on_wall(&s, modes));
    assert!((o.force_impulsive - f_imp).abs() < 1e-4 * rho * h * l * w * a, "{} vs {f_imp}", o.force_impulsive);
    assert!((o.force_impulsive + o.force_convective - o.force_net_x).abs() < 1e-9 * big);
    // Overturning moment about the base centre: ρaW(LH²/2 + L³/12) (side walls + bottom lever arm).
    let moment = rho * a * w * (l * h * h / 2.0 + l.powi(3) / 12.0);
    assert!((o.moment_base / moment - 1.0).abs() < 1e-3, "{} vs {moment}", o.moment_base);
    assert!(o.kinetic_energy < 1e-15 * big, "at rest: {}", o.kinetic_energy);
}

#[test]
fn many_modes_converge_to_the_exact_tilt() {
    let a = 0.5;
    let s = scene(2.0, 200, 0.5);
    let mut m = LinearModel::new(&s);
    m.advance(30.0, &|t| if t < 2.0 { a * t / 2.0 } else { a }).unwrap();
    let exact = a / s.gravity * 0.5 * s.tank.length;
    let o = m.outputs();
    assert!((o.eta_left / exact - 1.0).abs() < 1.1e-3 && (o.eta_right / exact + 1.0).abs() < 1.1e-3, "{o:?}");
}

/// Steady amplitude at the left wall with one kept mode under a = A sin Ωt: the mode's response
/// (A/g)·P ω²/(ω² − Ω² + 2iζωΩ), P = 4L/π², plus the in-phase quasi-static response of the modes
/// not kept, (A/g)(L/2 − P).
#[test]
fn harmonic_forcing_steady_amplitude_matches_the_frequency_response() {
    let (amp, zeta) = (0.2, 0.05);
    let s = scene(2.0, 1, zeta);
    let (g, l) = (s.gravity, s.tank.length);
    let w = omega(&s, 1);
    for ratio in [0.5, 0.95, 1.0, 2.0] {
        let big_omega = ratio * w;
        let accel = |t: f64| amp * (big_omega * t).sin();
        let period = 2.0 * PI / big_omega;
        let per_period = 200;
        let dt = period / per_period as f64;
        let mut m = LinearModel::new(&s);
        // Transient e^{−ζωt} < 1e-5 after 74 s; fine calls keep the sampled forcing close to the sine.
        let settle = (74.0 / period).ceil() as usize * per_period;
        for i in 1..=settle {
            m.advance(i as f64 * dt, &accel).unwrap();
        }
        // Fourier coefficients at Ω over four periods (trapezoid = exact for the periodic signal).
        let (mut c, mut sn) = (0.0, 0.0);
        for i in 1..=4 * per_period {
            m.advance((settle + i) as f64 * dt, &accel).unwrap();
            let o = m.outputs();
            c += o.eta_left * (big_omega * o.time).cos();
            sn += o.eta_left * (big_omega * o.time).sin();
        }
        let measured = 2.0 / (4 * per_period) as f64 * c.hypot(sn);
        let p = 4.0 * l / PI.powi(2);
        let (re, im) = (w * w - big_omega * big_omega, 2.0 * zeta * w * big_omega);
        let d2 = re * re + im * im;
        let expected = amp / g * (p * w * w * re / d2 + (0.5 * l - p)).hypot(p * w * w * im / d2);
        assert!((measured / expected - 1.0).abs() < 3e-4, "Ω/ω = {ratio}: {measured} vs {expected}");
    }
}

#[test]
fn energy_is_conserved_in_free_vibration() {
    let mut s = scene(2.0, 16, 0.0);
    midpoint_probes(&mut s, 64);
    let (rho, g, w, l) = (s.fluid.density, s.gravity, s.tank.width, s.tank.length);
    let mut m = LinearModel::new(&s);
    let pulse = |t: f64| if t < 0.5 { 1.5 * (2.0 * PI * t / 0.5).sin() + 0.7 * (PI * t / 0.5).sin() } else { 0.0 };
    m.advance(0.5, &pulse).unwrap();
    let energy = |m: &LinearModel| {
        let o = m.outputs();
        let potential = 0.5 * rho * g * w * o.eta_probes.iter().map(|e| e * e).sum::<f64>() * l / 64.0;
        (o.kinetic_energy, potential)
    };
    let (k0, p0) = energy(&m);
    let e0 = k0 + p0;
    assert!(k0 > 0.02 * e0 && p0 > 0.02 * e0, "both forms present: {k0} {p0}");
    for i in 1..=100 {
        m.advance(0.5 + 0.1 * i as f64, &pulse).unwrap();
        let (k, p) = energy(&m);
        assert!(((k + p) / e0 - 1.0).abs() < 1e-9, "t = {}: {} vs {e0}", m.time(), k + p);
    }
}

#[test]
fn one_call_equals_a_thousand_for_a_linear_ramp() {
    let s = scene(2.0, 16, 0.03);
    let ramp = |t: f64| 0.3 - 0.8 * t;
    let mut one = LinearModel::new(&s);
    one.advance(3.0, &ramp).unwrap();
    let mut many = LinearModel::new(&s);
    for i in 1..=1000 {
        many.advance(3.0 * i as f64 / 1000.0, &ramp).unwrap();
    }
    let (a, b) = (one.outputs(), many.outputs());
    assert_eq!(a.time, b.time);
    assert!((a.eta_left - b.eta_left).abs() < 1e-12 * a.eta_left.abs(), "{} vs {}", a.eta_left, b.eta_left);
    assert!((a.eta_right - b.eta_right).abs() < 1e-12 * a.eta_right.abs());
    assert!((a.force_net_x - b.force_net_x).abs() < 1e-12 * a.force_net_x.abs());
    assert!((a.kinetic_energy - b.kinetic_energy).abs() < 1e-11 * a.kinetic_energy);
    assert!(b.dt <= 3.0 / 1000.0 * (1.0 + 1e-12) && a.dt <= LinearModel::periods(&s)[15] / 20.0, "{} {}", a.dt, b.dt);
}

/// Runs a model, saves it with `save`/`load`, and checks that the restored copy (and a clone)
/// continue with bitwise the same outputs as the original.
fn check_restore(save: impl Fn(&LinearModel) -> String, load: impl Fn(&str) -> LinearModel) {
    let mut s = scene(2.25, 16, 0.01);
    s.probes = vec![0.9];
    let accel = |t: f64| 0.8 * (2.9 * t).sin() + 0.3 * (7.1 * t).cos();
    let mut original = LinearModel::new(&s);
    for i in 1..=137 {
        original.advance(i as f64 * 0.0123, &accel).unwrap();
    }
    let mut restored = load(&save(&original));
    let mut cloned = original.clone();
    for i in 138..=400 {
        let t = i as f64 * 0.0123;
        for m in [&mut original, &mut restored, &mut cloned] {
            m.advance(t, &accel).unwrap();
        }
        let bits = |m: &LinearModel| m.outputs().values().iter().map(|v| v.to_bits()).collect::<Vec<_>>();
        assert_eq!(bits(&restored), bits(&original), "t = {t}");
        assert_eq!(bits(&cloned), bits(&original), "t = {t}");
    }
}

/// The serialised state is complete: through a format that keeps every f64 bit (TOML writes and
/// reads the shortest round-trip decimal), the restored model continues bitwise identically.
#[test]
fn restored_state_continues_bitwise_identically() {
    check_restore(|m| toml::to_string(m).unwrap(), |t| toml::from_str(t).unwrap());
}

/// The same through serde_json, which by default parses about one f64 in six 1 ulp off: it holds
/// because Cargo.toml enables serde_json's `float_roundtrip` feature.
#[test]
fn restored_state_continues_bitwise_identically_through_json() {
    check_restore(|m| serde_json::to_string(m).unwrap(), |t| serde_json::from_str(t).unwrap());
}

#[test]
fn time_rules_and_bad_input_leave_the_last_good_state() {
    let s = scene(2.0, 16, 0.0);
    let mut m = LinearModel::with_initial_mode(&s, 0.05);
    m.advance(1.0, &|_| 0.1).unwrap();
    let before = m.outputs();
    let e = m.advance(0.5, &|_| 0.1).unwrap_err();
    assert_eq!(e.cause, FailureCause::TimeBackwards { requested: 0.5, current: 1.0 });
    assert_eq!(e.time, 1.0);
    // An advance to the current time only samples a_x there (the outputs' impulsive part).
    m.advance(1.0, &|_| 0.1).unwrap();
    assert_eq!(m.outputs(), before);
    m.advance(1.0, &|_| 0.2).unwrap();
    assert_eq!(m.outputs().force_impulsive, 2.0 * before.force_impulsive);
    assert_eq!((m.time(), m.outputs().kinetic_energy), (1.0, before.kinetic_energy), "the state did not move");
    m.advance(1.0, &|_| 0.1).unwrap();
    // a_x turns non-finite at t = 1.5: the model stops at its last sub-step before it.
    let e = m.advance(2.0, &|t| if t < 1.5 { 0.1 } else { f64::NAN }).unwrap_err();
    assert!(matches!(e.cause, FailureCause::NonFinite(_)), "{e}");
    assert!(e.time < 1.5 && e.time > 1.4 && m.time() == e.time, "{e}");
    assert!(m.outputs().eta_left.is_finite());
    assert!(matches!(m.advance(f64::NAN, &|_| 0.0).unwrap_err().cause, FailureCause::NonFinite(_)));
}

#[test]
fn roof_contact_is_caught_between_calls_and_latched() {
    // H = 2.85: clearance 0.15 m. A step a from rest drives q1 = u(1 − cos ωt), peaking at 2u at
    // half a period and back to 0 after a full one.
    let s = scene(2.85, 1, 0.0);
    let u = 0.1;
    let a = u * s.gravity * PI * PI / (4.0 * s.tank.length);
    let period = LinearModel::periods(&s)[0];
    let mut m = LinearModel::new(&s);
    m.advance(period, &|_| a).unwrap();
    let o = m.outputs();
    // q1 is back to 0; what remains is the quasi-static response of the modes not kept.
    let residual = a / s.gravity * (0.5 * s.tank.length - 4.0 * s.tank.length / (PI * PI));
    assert!((o.eta_left - residual).abs() < 1e-12, "{} vs {residual}", o.eta_left);
    assert!(residual < 0.15, "the residual alone stays below the roof");
    assert_eq!(o.roof_contact, 1.0, "the peak at T/2 touched the roof");
    // Below the clearance: never set; above it at t = 0: set from the start and kept.
    let mut low = LinearModel::with_initial_mode(&s, 0.14);
    low.advance(2.0 * period, &|_| 0.0).unwrap();
    assert_eq!(low.outputs().roof_contact, 0.0);
    let mut high = LinearModel::with_initial_mode(&s, 0.16);
    assert_eq!(high.outputs().roof_contact, 1.0);
    high.advance(0.25 * period, &|_| 0.0).unwrap();
    assert!(high.outputs().eta_left.abs() < 1e-12);
    assert_eq!(high.outputs().roof_contact, 1.0);
}
