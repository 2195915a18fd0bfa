//! Whole-simulation tests of the SPH schemes, `seed` and `delta`, against known answers, at coarse resolutions and
//! a few simulated seconds (run in release: `cargo test --release`).

use slosh::analysis::decay;
use slosh::scene::{GhostPressure, Method, TimeStepPolicy};
use slosh::sph::SphModel;
use slosh::{Model, Scene, TankModel};

fn seed(nx: usize, fill: f64) -> Scene {
    let mut s = Scene { method: Method::Seed, fill_height: fill, ..Scene::default() };
    s.sph.nx = nx;
    s.sph.time_step = TimeStepPolicy::Adaptive;
    s
}

/// Runs to `t_end` under `a_x`, sampling every `dt_out`; returns the model and its outputs.
fn run(mut model: Model, t_end: f64, dt_out: f64, a_x: impl Fn(f64) -> f64 + Sync) -> (Model, Vec<slosh::Outputs>) {
    let n = (t_end / dt_out).round() as usize;
    let mut out = Vec::with_capacity(n);
    for k in 1..=n {
        model.advance(k as f64 * dt_out, &a_x).expect("the run stays stable");
        out.push(model.outputs());
    }
    (model, out)
}

fn particles(model: &Model) -> slosh::sph::ParticleView<'_> {
    match model {
        Model::Sph(m) => m.particles(),
        Model::Linear(_) | Model::Nonlinear(_) => unreachable!("an SPH model"),
    }
}

/// At rest for 2 s: no particle leaves, spurious speeds stay below 2 % of √(gH), and the mean
/// bottom pressure is ρ0 g H within 2.5 % with hydrostatic ghost pressure, 4.5 % with the paper's
/// plain mirror. The seed scheme cannot do better at h = 4Δx: on the initial lattice its Spiky
/// kernel reproduces the gradient of a linear field only to 0.985 (see the kernel's unit test), so
/// the liquid needs a pressure gradient 1.5 % steeper than ρ0 g to stand still; measured: +2.3 %
/// (hydrostatic ghosts) and +3.6 to +4 % (mirror) at nx = 30 and 40 alike.
#[test]
fn hydrostatic_rest() {
    let (h, l) = (2.0, 3.0);
    let weight = 1000.0 * 9.81 * h * l;
    for (ghosts, tolerance) in [(GhostPressure::Hydrostatic, 0.025), (GhostPressure::Mirror, 0.045)] {
        let mut scene = seed(30, h);
        scene.seed.ghost_pressure = ghosts;
        let (model, out) = run(Model::new(&scene).unwrap(), 2.0, 0.01, |_| 0.0);
        let bottom = out[out.len() / 2..].iter().map(|o| -o.force_bottom).sum::<f64>() / (out.len() / 2) as f64;
        assert!(
            (bottom / weight - 1.0).abs() < tolerance,
            "{ghosts:?}: mean bottom pressure / ρ0gH = {}",
            bottom / weight
        );
        let p = particles(&model);
        let vmax = (0..p.u.len()).map(|i| p.u[i].hypot(p.v[i])).fold(0.0, f64::max);
        assert!(vmax < 0.02 * (9.81 * h).sqrt(), "{ghosts:?}: spurious speed {vmax} m/s");
        assert!(out.iter().all(|o| o.escaped == 0.0));
        assert!(out.iter().all(|o| o.eta_left.abs() < 0.01 && o.eta_right.abs() < 0.01));
    }
}

/// Free sloshing of the first mode (H = 2 m, a = 5 cm): the period of the antisymmetric part of the
/// wall elevations, (η_left − η_right)/2, converges towards linear theory, 1.990 s. Our resolution
/// study (adaptive Δt, CFL 0.3, 6 s): nx = 20 → +2.3 %, 30 → +0.9 %, 40 → +0.3 % (docs/accuracy.md
/// has nx = 60); the bound at nx = 30 is 1.5 %.
#[test]
fn free_sloshing_period_converges_to_linear_theory() {
    let exact = slosh::linear::LinearModel::periods(&Scene { method: Method::Linear, ..Scene::default() })[0];
    assert!((exact - 1.990).abs() < 1e-3);
    let error = |nx| {
        let scene = seed(nx, 2.0);
        let (_, out) = run(Model::with_initial_mode(&scene, 0.05).unwrap(), 6.0, 0.01, |_| 0.0);
        let t: Vec<f64> = out.iter().map(|o| o.time).collect();
        let eta: Vec<f64> = out.iter().map(|o| 0.5 * (o.eta_left - o.eta_right)).collect();
        let d = decay(&t, &eta).expect("an oscillation");
        (d.period / exact - 1.0).abs()
    };
    let (coarse, fine) = (error(20), error(30));
    assert!(fine < coarse, "period error nx=30 {fine} not below nx=20 {coarse}");
    assert!(fine < 0.015, "period error at nx=30: {fine}");
}

/// Mass is conserved exactly, and a mirror-symmetric start (the symmetric second mode) stays
/// mirror-symmetric.
#[test]
fn mass_conserved_and_symmetry_kept() {
    let scene = seed(24, 1.5);
    let start = Model::Sph(Box::new(SphModel::with_initial_surface(&scene, |x| {
        0.04 * (std::f64::consts::TAU * x / 3.0).cos()
    })));
    let mass0: f64 = particles(&start).m.iter().sum();
    let n0 = particles(&start).x.len();
    let (model, out) = run(start, 1.0, 0.05, |_| 0.0);
    let p = particles(&model);
    assert_eq!(p.x.len(), n0);
    assert_eq!(p.m.iter().sum::<f64>(), mass0);
    for o in &out {
        assert!((o.eta_left - o.eta_right).abs() < 1e-6, "t = {}: {} vs {}", o.time, o.eta_left, o.eta_right);
        assert!(o.force_net_x.abs() < 1e-3 * o.force_right.abs(), "net force {} at t = {}", o.force_net_x, o.time);
    }
    // The wave moved: the test is not of a liquid at rest.
    assert!(out.iter().any(|o| (o.eta_left - out[0].eta_left).abs() > 0.01));
}

/// A small harmonic base acceleration well below resonance (0.25 Hz against 0.5 Hz): SPH and the
/// linear model agree on the largest left-wall elevation within 15 %.
#[test]
fn harmonic_below_resonance_matches_linear_model() {
    let a_x = |t: f64| 0.1 * (std::f64::consts::TAU * 0.25 * t).sin();
    let peak = |scene: Scene| {
        let (_, out) = run(Model::new(&scene).unwrap(), 6.0, 0.01, a_x);
        out.iter().map(|o| o.eta_left.abs()).fold(0.0, f64::max)
    };
    let sph = peak(seed(30, 2.0));
    let linear = peak(Scene { method: Method::Linear, ..Scene::default() });
    assert!(linear > 0.015, "the linear response is not negligible: {linear}");
    assert!((sph / linear - 1.0).abs() < 0.15, "SPH {sph} m against linear {linear} m");
}

/// The same run on 1, 2 and 3 threads gives bitwise the same outputs, for both schemes and delta
/// with `surface_diffusion = true` too (their pair loops split the work into blocks that do not
/// depend on the thread count).
#[test]
fn identical_on_one_two_and_three_threads() {
    let mut diffused = delta(20, 1.5);
    diffused.delta.surface_diffusion = true;
    for scene in [seed(20, 1.5), delta(20, 1.5), diffused] {
        let go = |threads| {
            let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap();
            pool.install(|| run(Model::with_initial_mode(&scene, 0.05).unwrap(), 0.3, 0.05, |t| (3.0 * t).sin()).1)
        };
        let one = go(1);
        assert_eq!(one, go(2), "{:?}", scene.method);
        assert_eq!(one, go(3), "{:?}", scene.method);
    }
}

/// A blow-up is reported with its time and cause, and the model stays at its last good state.
#[test]
fn failure_is_reported_and_state_kept() {
    let mut scene = seed(20, 1.5);
    scene.sph.time_step = TimeStepPolicy::Fixed;
    scene.sph.dt = 0.005; // far above the acoustic limit (~5·10⁻⁴ s here)
    let mut model = Model::new(&scene).unwrap();
    let err = (1..=200).find_map(|k| model.advance(k as f64 * 0.05, &|_| 0.0).err()).expect("the run fails");
    assert_eq!(err.time, model.time());
    let o = model.outputs();
    assert!(o.values().iter().all(|v| v.is_finite()), "outputs stay finite: {o:?}");
}

fn delta(nx: usize, fill: f64) -> Scene {
    let mut s = seed(nx, fill);
    s.method = Method::Delta;
    // c0 = √(40 g H) ≈ 28 m/s: still ten times the wave speeds of these tests, five times fewer steps.
    s.sph.stiffness = 40.0;
    s
}

/// 20 s of `scene` at rest: the final model, the outputs, and over the last 5 s the mean bottom
/// force over the weight and the mean level at the walls [m].
fn rest(scene: &Scene) -> (Model, Vec<slosh::Outputs>, f64, f64) {
    let start = Model::new(scene).unwrap();
    let weight = particles(&start).m.iter().sum::<f64>() * 9.81;
    let (model, out) = run(start, 20.0, 0.01, |_| 0.0);
    let last = &out[out.len() - 500..];
    let bottom = last.iter().map(|o| -o.force_bottom).sum::<f64>() / last.len() as f64 / weight;
    let level = last.iter().map(|o| 0.5 * (o.eta_left + o.eta_right)).sum::<f64>() / last.len() as f64;
    (model, out, bottom, level)
}

/// The `delta` scheme at rest for 20 s: the bottom carries the liquid's weight within 0.5 %
/// (measured +0.19 %), the surface stays at its level within 0.03 Δx (measured over the last 5 s:
/// +2.0 mm, 0.02 Δx), no escape, small spurious speeds. The level is what the density diffusion
/// decides (`delta_with_surface_diffusion_lets_the_level_rise_at_rest`); its default fades it out
/// where the kernel is truncated (`delta.surface_diffusion = false`).
#[test]
fn delta_hydrostatic_rest() {
    let h = 2.0;
    let scene = delta(30, h);
    assert!(!scene.delta.surface_diffusion);
    let (model, out, bottom, level) = rest(&scene);
    assert!((bottom - 1.0).abs() < 0.005, "bottom force / weight = {bottom}");
    assert!(level.abs() < 0.03 * scene.dx(), "the surface moved by {level} m");
    let p = particles(&model);
    let vmax = (0..p.u.len()).map(|i| p.u[i].hypot(p.v[i])).fold(0.0, f64::max);
    assert!(vmax < 0.02 * (9.81 * h).sqrt(), "spurious speed {vmax} m/s");
    assert!(out.iter().all(|o| o.escaped == 0.0));
}

/// With the density diffusion at the free surface too (`delta.surface_diffusion = true`, the
/// default until the chart was re-run with it off), as `delta_hydrostatic_rest`: the level rises by
/// 0.05–0.1 Δx (measured +8.1 mm against the default's +2.0 mm; at k = 200 +5.4 against +0.2 mm).
/// With the diffusion's hydrostatic reference linearised, ρ0 b·x/c0² as in Fourtakas et al., the
/// liquid sank 14.9 mm instead (at h = 1.5Δx). The rise grows with the kernel's width and falls with
/// Δx (at t = 20 s, nx = 30): within ±2 mm at h = 1.5Δx, +8.6 mm at 2Δx, +13 mm at 2.5Δx; +4.3 mm
/// at nx = 60, h = 2Δx; none without the diffusion. It is the diffusion where the kernel is
/// truncated: Σ m/ρ stays within 0.03 mm of its start while the top row sinks 6 mm.
#[test]
fn delta_with_surface_diffusion_lets_the_level_rise_at_rest() {
    let mut scene = delta(30, 2.0);
    scene.delta.surface_diffusion = true;
    let (_, _, bottom, level) = rest(&scene);
    assert!((bottom - 1.0).abs() < 0.015, "bottom force / weight = {bottom}");
    assert!((0.05..0.1).contains(&(level / scene.dx())), "the surface moved by {level} m");
}

/// The surface detector at the walls: a lattice whose surface is the plane of slope −a/g, the
/// tank-frame hydrostatic surface under a base acceleration a, is read at both walls as that plane,
/// within 0.5 % with the `delta` scheme's kernel and 1.5 % with the seed scheme's wider one
/// (measured at nx = 30: +0.02 / −0.04 % and −0.87 / +0.72 %). Read through the mirror ghosts as they are,
/// the plane is folded into a ridge at the high wall and a trough at the low one, and reads −4.8 %
/// and −6.6 % (`src/sph/surface.rs`).
#[test]
fn a_tilted_lattice_reads_as_its_plane_at_the_walls() {
    for (method, tolerance) in [(Method::Delta, 0.005), (Method::Seed, 0.015)] {
        let (a, l) = (1.0, 3.0);
        let plane = |x: f64| a / 9.81 * (0.5 * l - x);
        let scene = Scene { method, ..delta(30, 2.0) };
        let mut model = Model::Sph(Box::new(SphModel::with_initial_surface(&scene, plane)));
        model.advance(1e-4, &|_| a).unwrap();
        let o = model.outputs();
        for (name, got, want) in [("left", o.eta_left, plane(0.0)), ("right", o.eta_right, plane(l))] {
            assert!(
                (got / want - 1.0).abs() < tolerance,
                "{method:?}, {name} wall: η = {got} m against the plane's {want} m"
            );
        }
    }
}

/// Hydrostatics in the tank frame: a constant horizontal base acceleration a, ramped in slowly,
/// tilts the surface to the plane of slope a/g, η(x) = (a/g)(L/2 − x), seen in the antisymmetric
/// part (η(x) − η(L − x))/2. Measured at nx = 40, a = 1 m/s² (η = 0.15 m at the wall, two Δx):
/// +2.5 % at the wall, +0.50 % at 0.15 m, +0.04 % at 0.75 m (at h = 1.5Δx: +2.1, +0.20, +0.02 %;
/// 0.15 m is within a kernel radius of the wall, 0.3 m at h = 2Δx). The ghosts must carry the
/// horizontal body force for the bulk to see it (without it, h = 1.5Δx: +0.64 % at 0.15 m, +1.2 %
/// at 0.75 m). At nx = 20 the tilt is a fraction of a particle and the figures move by a few
/// percent with a.
#[test]
fn delta_constant_acceleration_tilts_the_surface_to_a_over_g() {
    let (a, ramp) = (1.0, 10.0);
    let mut scene = delta(40, 2.0);
    scene.probes = vec![0.15, 0.75, 2.25, 2.85];
    let a_x = move |t: f64| a * if t < ramp { 0.5 * (1.0 - (std::f64::consts::PI * t / ramp).cos()) } else { 1.0 };
    let (_, out) = run(Model::new(&scene).unwrap(), 16.0, 0.01, a_x);
    // Averaged over the last 6 s (three sloshing periods) against what the ramp leaves oscillating.
    let held = &out[1000..];
    let mean = |f: &dyn Fn(&slosh::Outputs) -> f64| held.iter().map(f).sum::<f64>() / held.len() as f64;
    let plane = |x: f64| a / 9.81 * (1.5 - x);
    for (name, got, want, tolerance) in [
        ("wall", mean(&|o| 0.5 * (o.eta_left - o.eta_right)), plane(0.0), 0.03),
        ("x = 0.15 m", mean(&|o| 0.5 * (o.eta_probes[0] - o.eta_probes[3])), plane(0.15), 0.01),
        ("x = 0.75 m", mean(&|o| 0.5 * (o.eta_probes[1] - o.eta_probes[2])), plane(0.75), 0.005),
    ] {
        assert!((got / want - 1.0).abs() < tolerance, "{name}: η = {got} m against the plane's {want} m");
    }
}

/// The `delta` scheme's free sloshing: period within 1 % of linear theory and numerical damping
/// ratio below 1 % at nx = 30 (measured over the test's 6 s: −0.14 % and ζ = 0.004).
#[test]
fn delta_free_sloshing_is_accurate_and_barely_damped() {
    let exact = slosh::linear::LinearModel::periods(&Scene { method: Method::Linear, ..Scene::default() })[0];
    let (_, out) = run(Model::with_initial_mode(&delta(30, 2.0), 0.05).unwrap(), 6.0, 0.01, |_| 0.0);
    let t: Vec<f64> = out.iter().map(|o| o.time).collect();
    let eta: Vec<f64> = out.iter().map(|o| 0.5 * (o.eta_left - o.eta_right)).collect();
    let d = decay(&t, &eta).expect("an oscillation");
    assert!((d.period / exact - 1.0).abs() < 0.01, "{d:?} against {exact}");
    assert!(d.damping_ratio.abs() < 0.01, "{d:?}");
}

/// The delta scheme's two integrators (symplectic Euler, the default, and the midpoint one) give
/// the same free sloshing: period and wall elevation agree closely (measured at nx = 20, CFL 1:
/// periods within 10⁻⁶, elevations within 0.4 mm), and symplectic Euler also at CFL 1.9 (period
/// within 2·10⁻⁵), beyond the midpoint integrator's limit (see `slosh bench stability`). Both
/// diffuse at the surface too, the one diffusion the midpoint integrator has.
#[test]
fn delta_integrators_agree_on_free_sloshing() {
    use slosh::scene::{Integrator, TimeStepPolicy};
    let mut scene = delta(20, 2.0);
    scene.sph.time_step = TimeStepPolicy::Adaptive;
    scene.sph.cfl = Some(1.0);
    scene.delta.surface_diffusion = true;
    let history = |integrator, cfl| {
        let mut s = scene.clone();
        s.delta.integrator = integrator;
        s.sph.cfl = Some(cfl);
        let (_, out) = run(Model::with_initial_mode(&s, 0.05).unwrap(), 3.0, 0.01, |_| 0.0);
        let t: Vec<f64> = out.iter().map(|o| o.time).collect();
        let eta: Vec<f64> = out.iter().map(|o| 0.5 * (o.eta_left - o.eta_right)).collect();
        (decay(&t, &eta).expect("an oscillation").period, eta)
    };
    let (euler, eta_euler) = history(Integrator::SymplecticEuler, 1.0);
    let (midpoint, eta_midpoint) = history(Integrator::Midpoint, 1.0);
    assert!((euler / midpoint - 1.0).abs() < 2e-3, "periods {euler} and {midpoint}");
    let worst = eta_euler.iter().zip(&eta_midpoint).map(|(a, b)| (a - b).abs()).fold(0.0, f64::max);
    assert!(worst < 2e-3, "elevations differ by up to {worst} m");
    let (large_step, _) = history(Integrator::SymplecticEuler, 1.9);
    assert!((large_step / euler - 1.0).abs() < 5e-3, "CFL 1.9: period {large_step} against {euler}");
}

/// The adaptive step is measured against h (`Scene::step_length`): at h = 2.5Δx the delta scheme
/// takes 1.5/2.5 of the steps of the same CFL number at h = 1.5Δx, and its free sloshing is the one
/// a step that much shorter gives (measured at nx = 30 over 20 s: period error 0.519 % either way).
#[test]
fn a_wider_kernel_takes_proportionally_longer_steps_to_the_same_answer() {
    let scene = delta(20, 2.0);
    let history = |ratio: f64, cfl: f64| {
        let mut s = scene.clone();
        s.delta.smoothing_ratio = ratio;
        s.sph.cfl = Some(cfl);
        // Outputs every 0.05 s: the steps fit the interval in equal parts, so a shorter interval
        // would round the two step counts to the same number.
        let (model, out) = run(Model::with_initial_mode(&s, 0.05).unwrap(), 3.0, 0.05, |_| 0.0);
        let Model::Sph(sph) = &model else { unreachable!("an SPH model") };
        let t: Vec<f64> = out.iter().map(|o| o.time).collect();
        let eta: Vec<f64> = out.iter().map(|o| 0.5 * (o.eta_left - o.eta_right)).collect();
        (decay(&t, &eta).expect("an oscillation").period, sph.work().1 as f64)
    };
    let (_, narrow_steps) = history(1.5, 1.0);
    let (wide, wide_steps) = history(2.5, 1.0);
    let (short, short_steps) = history(2.5, 0.6);
    let ratio = wide_steps / narrow_steps;
    assert!((ratio - 0.6).abs() < 0.05, "steps at h = 2.5Δx over h = 1.5Δx: {ratio}");
    assert!((wide_steps / short_steps - 0.6).abs() < 0.05, "{wide_steps} against {short_steps} steps");
    assert!((wide / short - 1.0).abs() < 2e-3, "periods {wide} and {short}");
}
