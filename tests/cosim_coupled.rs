//! The support FMU coupled to the tank FMU by the master: rigid limit, coupled frequencies against the
//! closed-form two-degree-of-freedom model, explicit-coupling divergence and the iterative cure,
//! determinism of the parallel Jacobi algorithm.

mod common_cosim;

use common_cosim::{column, scratch, system_file};
use slosh::cosim::{CosimError, RunOptions, run_system};
use std::f64::consts::PI;
use std::path::Path;

/// The tank of every test: the default 3 m × 3 m tank, 1 m wide, filled to H = 2 m, linear model.
const TANK: &str = r#"parameters = { method = "linear", "linear.modes" = MODES, "linear.damping_ratio" = 0.0 }"#;

fn system(algorithm: &str, step: f64, stop: f64, support: &str, modes: usize, ground: &str) -> String {
    format!(
        r#"
stop = {stop}
step = {step}
algorithm = "{algorithm}"
[[fmu]]
name = "support"
path = "{{support}}"
parameters = {{ {support} }}
[[fmu]]
name = "tank"
path = "{{tank}}"
{tank}
[[connection]]
from = "support.a_tank"
to = "tank.a_x"
[[connection]]
from = "tank.force_net_x"
to = "support.F_fluid"
{ground}
[output]
variables = ["support.u", "support.a_tank", "tank.force_net_x"]
file = "out.csv"
"#,
        tank = TANK.replace("MODES", &modes.to_string())
    )
}

const HARMONIC: &str = r#"[[source]]
to = "support.a_g"
harmonic = { amplitude = 1.0, frequency = 0.4 }"#;

#[test]
fn a_very_stiff_support_reproduces_the_rigid_tank() {
    let dir = scratch("rigid");
    // Natural period 2 ms, half-critical damping: the base follows the ground.
    let coupled = system_file(dir.path(), &system("iterative", 0.01, 5.0, &support(5000.0, 0.002, 0.5), 3, HARMONIC));
    run_system(&coupled, &RunOptions::default()).unwrap();
    let f_coupled = column(&dir.path().join("out.csv"), "tank.force_net_x");
    // The rigid tank: the ground acceleration straight into a_x.
    let rigid = dir.path().join("rigid.toml");
    std::fs::write(
        &rigid,
        format!(
            "stop = 5.0\nstep = 0.01\n[[fmu]]\nname = \"tank\"\npath = \"{}\"\n{}\n[[source]]\nto = \"tank.a_x\"\nharmonic = {{ amplitude = 1.0, frequency = 0.4 }}\n[output]\nvariables = [\"tank.force_net_x\"]\nfile = \"rigid.csv\"\n",
            common_cosim::fmus().tank.display(),
            TANK.replace("MODES", "3")
        ),
    )
    .unwrap();
    run_system(&rigid, &RunOptions::default()).unwrap();
    let f_rigid = column(&dir.path().join("rigid.csv"), "tank.force_net_x");
    let peak = f_rigid.iter().fold(0.0f64, |m, f| m.max(f.abs()));
    let worst = f_coupled.iter().zip(&f_rigid).map(|(a, b)| (a - b).abs()).fold(0.0, f64::max);
    println!("rigid limit: peak |F| = {peak:.1} N, largest difference {worst:.3e} N");
    assert!(peak > 1000.0);
    assert!(worst < 1e-4 * peak, "{worst} vs {peak}");
}

/// |Σ w_k x_k e^{−iωt_k}| with a Hann window, at circular frequency ω.
fn spectrum(x: &[f64], dt: f64, omega: f64) -> f64 {
    let n = x.len();
    let (mut re, mut im) = (0.0, 0.0);
    for (k, v) in x.iter().enumerate() {
        let w = 0.5 - 0.5 * (2.0 * PI * k as f64 / (n - 1) as f64).cos();
        let phase = omega * k as f64 * dt;
        re += w * v * phase.cos();
        im -= w * v * phase.sin();
    }
    re.hypot(im)
}

/// The spectral peak in [lo, hi] rad/s: coarse scan, then golden-section refinement.
fn peak(x: &[f64], dt: f64, lo: f64, hi: f64) -> f64 {
    let scan = 400;
    let best = (0..=scan).map(|j| lo + (hi - lo) * j as f64 / scan as f64).fold((lo, 0.0), |b, w| {
        let s = spectrum(x, dt, w);
        if s > b.1 { (w, s) } else { b }
    });
    let (mut a, mut b) = (best.0 - (hi - lo) / scan as f64, best.0 + (hi - lo) / scan as f64);
    let g = (5f64.sqrt() - 1.0) / 2.0;
    for _ in 0..60 {
        let (c, d) = (b - g * (b - a), a + g * (b - a));
        if spectrum(x, dt, c) > spectrum(x, dt, d) { b = d } else { a = c }
    }
    0.5 * (a + b)
}

#[test]
fn coupled_frequencies_match_the_two_degree_of_freedom_model() {
    // Tank: L = 3 m, H = 2 m, W = 1 m, ρ = 1000 kg/m³, g = 9.81 m/s² (the defaults), one sloshing mode.
    let (l, h, w, rho, g) = (3.0f64, 2.0f64, 1.0, 1000.0, 9.81);
    let total = rho * l * h * w;
    let k1 = PI / l;
    let omega1_sq = g * k1 * (k1 * h).tanh();
    // Linear modal model, mode 1: its convective (sloshing) mass, m1 = M · 8 L tanh(πH/L) / (π³ H), and the
    // impulsive mass, the rest of the liquid (derived in the module docs of slosh::linear::pressure: the
    // impulsive force of the kept modes is −(M − Σ m_n) a_x).
    let m1 = total * 8.0 * l * (k1 * h).tanh() / (PI.powi(3) * h);
    let m0 = total - m1;
    let (ms, t_support) = (5000.0, 0.4);
    let k = ms * (2.0 * PI / t_support).powi(2);
    let spring1 = m1 * omega1_sq;
    // det(K − ω² M) = 0 with M = diag(ms + m0, m1), K = [[k + k1, −k1], [−k1, k1]].
    let (a, b, c) = ((ms + m0) * m1, -((k + spring1) * m1 + spring1 * (ms + m0)), k * spring1);
    let disc = (b * b - 4.0 * a * c).sqrt();
    let closed = [((-b - disc) / (2.0 * a)).sqrt(), ((-b + disc) / (2.0 * a)).sqrt()];

    let dir = scratch("modes");
    let dt = 0.01;
    let released = format!("{}, u0 = 0.01", support(ms, t_support, 0.0));
    let path = system_file(dir.path(), &system("iterative", dt, 30.0, &released, 1, ""));
    run_system(&path, &RunOptions::default()).unwrap();
    let u = column(&dir.path().join("out.csv"), "support.u");
    let measured = [peak(&u, dt, 0.5 * closed[0], 1.5 * closed[0]), peak(&u, dt, 0.7 * closed[1], 1.3 * closed[1])];
    for (m, c) in measured.iter().zip(&closed) {
        println!("coupled frequency {m:.5} rad/s, closed form {c:.5} rad/s ({:+.3e})", m / c - 1.0);
        assert!((m / c - 1.0).abs() < 2e-3, "{m} vs {c}");
    }
    // The coupling moved both away from the uncoupled ones (√(k/(ms+M)) and ω1): the test can fail.
    assert!((closed[0] / omega1_sq.sqrt() - 1.0).abs() > 0.005);
}

/// The support FMU's parameters: `mass` [kg] on a spring of natural period `period` [s].
fn support(mass: f64, period: f64, damping_ratio: f64) -> String {
    let k = mass * (2.0 * PI / period).powi(2);
    format!("mass = {mass:?}, stiffness = {k}, damping_ratio = {damping_ratio:?}")
}

/// The system file, in `dir`, of a 500 kg support under ~3.7 t of impulsive liquid: the loop gain
/// m_imp / m is about 7.
fn heavy_liquid_system(dir: &std::path::Path, algorithm: &str, step: f64) -> std::path::PathBuf {
    system_file(dir, &system(algorithm, step, 3.0, &support(500.0, 0.2, 0.02), 3, HARMONIC))
}

fn heavy_liquid_on_light_support(
    algorithm: &str,
    step: f64,
) -> (std::path::PathBuf, Result<slosh::cosim::RunSummary, CosimError>, slosh::cosim::archive::ScratchDir) {
    let dir = scratch("unstable");
    let r = run_system(&heavy_liquid_system(dir.path(), algorithm, step), &RunOptions::default());
    (dir.path().join("out.csv"), r, dir)
}

#[test]
fn explicit_coupling_of_heavy_liquid_on_a_light_support_is_reported_as_divergent() {
    for algorithm in ["jacobi", "gauss-seidel"] {
        let (out, r, _dir) = heavy_liquid_on_light_support(algorithm, 0.02);
        let e = r.unwrap_err();
        let text = e.to_string();
        println!("{algorithm}: {text}");
        match &e {
            CosimError::Stopped { time, results, .. } => {
                assert!(*time < 1.0, "caught early: {time}");
                assert_eq!(results, &slosh::output::csv::partial_path(&out));
            }
            other => panic!("{other}"),
        }
        assert!(text.contains("diverges") && text.contains("iterative"), "{text}");
        // The rows up to the failure are kept, as partial.
        let u = column(&slosh::output::csv::partial_path(&out), "support.u");
        assert!(u.len() > 2 && u.iter().all(|x| x.is_finite()));
    }
}

#[test]
fn iterative_coupling_runs_the_divergent_case_stably_and_accurately() {
    let (out, r, _dir) = heavy_liquid_on_light_support("iterative", 0.02);
    let summary = r.unwrap();
    let coarse = column(&out, "support.a_tank");
    let (fine_out, fine, _dir2) = heavy_liquid_on_light_support("iterative", 0.005);
    fine.unwrap();
    let fine = column(&fine_out, "support.a_tank");
    let peak = |v: &[f64]| v.iter().fold(0.0f64, |m, x| m.max(x.abs()));
    println!(
        "iterative, h = 0.02 s: {} iterations, at most {} per step; peak |a_tank| {:.4} (h = 0.005 s: {:.4}) m/s²",
        summary.iterations.0,
        summary.iterations.1,
        peak(&coarse),
        peak(&fine)
    );
    // Bounded: the base moves roughly with the ground (amplitude 1 m/s²), no blow-up.
    assert!(peak(&coarse) < 3.0);
    assert!((peak(&coarse) / peak(&fine) - 1.0).abs() < 0.05);
    assert!(summary.iterations.1 <= 10);
}

#[test]
fn parallel_jacobi_is_deterministic() {
    let run = |threads: usize| {
        let dir = scratch("jacobi");
        let support = "mass = 5000.0, stiffness = 1.2e6, damping_ratio = 0.02";
        let path = system_file(dir.path(), &system("jacobi", 0.01, 2.0, support, 3, HARMONIC));
        let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap();
        pool.install(|| run_system(&path, &RunOptions::default())).unwrap();
        std::fs::read_to_string(dir.path().join("out.csv")).unwrap()
    };
    assert_eq!(run(1), run(2));
}

#[test]
fn explicit_coupling_is_stable_exactly_while_the_support_outweighs_the_impulsive_liquid() {
    // Impulsive mass of the linear model with three modes: M − Σ m_n, m_n = M 8L tanh(nπH/L)/(n³π³H).
    let (l, h, total) = (3.0f64, 2.0f64, 6000.0);
    let convective: f64 = [1.0f64, 3.0, 5.0]
        .iter()
        .map(|n| total * 8.0 * l * (n * PI * h / l).tanh() / (n.powi(3) * PI.powi(3) * h))
        .sum();
    let m_imp = total - convective;
    for (factor, stable) in [(0.9, false), (1.1, true)] {
        let ms = factor * m_imp;
        let dir = scratch("limit");
        let path = system_file(dir.path(), &system("jacobi", 0.02, 20.0, &support(ms, 0.2, 0.02), 3, HARMONIC));
        let r = run_system(&path, &RunOptions::default());
        println!(
            "m = {factor} m_imp ({ms:.0} kg): {}",
            r.as_ref().map_or_else(|e| e.to_string(), |s| format!("{} steps", s.steps))
        );
        assert_eq!(r.is_ok(), stable);
    }
}

/// At a short step the net force fed back starts as a small difference of two wall forces of
/// 2·10⁴ N: its rounding noise is above the relative test of its own small value, so a relative-only
/// test (absolute_tolerance = 0) cannot converge, and says to set the absolute floor; the default
/// floor (10⁻⁹) converges.
#[test]
fn iterative_coupling_of_a_small_difference_converges_to_an_absolute_floor() {
    let dir = scratch("floor");
    // The FMUs' defaults (support: 5 t, T = 0.4 s; tank: the linear model, 16 modes), a 1 Hz ground motion.
    let ground = "[[source]]\nto = \"support.a_g\"\nharmonic = { amplitude = 1.0, frequency = 1.0 }";
    let floored = system("iterative", 0.001, 0.01, "", 16, ground);
    let relative = format!("{floored}\n[iteration]\nabsolute_tolerance = 0\n");
    let e = run_system(&system_file(dir.path(), &relative), &RunOptions::default()).unwrap_err();
    assert!(
        matches!(
            &e,
            CosimError::Stopped {
                cause: slosh::cosim::Cut::Step(slosh::cosim::algorithm::StepError::NotConverged { .. }),
                ..
            }
        ) && e.to_string().contains("iteration.absolute_tolerance"),
        "{e}"
    );
    let summary = run_system(&system_file(dir.path(), &floored), &RunOptions::default()).unwrap();
    assert!(summary.iterations.1 <= 10, "{:?} iterations", summary.iterations);
}

/// The shipped example system runs under the iterative algorithm that the jacobi run's note
/// recommends, at its own settings (it stopped at t = 0 on the rounding noise of the net force).
#[test]
fn the_example_system_runs_iteratively_at_its_defaults() {
    let dir = scratch("example-iterative");
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let example = std::fs::read_to_string(root.join("examples/coupled_system.toml")).unwrap();
    let text = example
        .replace("algorithm = \"jacobi\"", "algorithm = \"iterative\"")
        .replace("stop = 20.0", "stop = 0.5")
        .replace("../fmu/slosh_support.fmu", "{support}")
        .replace("../fmu/slosh_tank.fmu", "{tank}")
        .replace("../records/", &format!("{}/records/", root.display()))
        .replace("../out/", "");
    assert!(
        text.contains("algorithm = \"iterative\"") && text.contains("stop = 0.5") && !text.contains("../"),
        "{text}"
    );
    let summary = run_system(&system_file(dir.path(), &text), &RunOptions::default()).unwrap();
    assert!(summary.iterations.1 <= 10, "{:?} iterations", summary.iterations);
}

/// A run that stops says why even when its plot cannot be drawn either (here: the plot's path is a
/// folder); the plot's failure is said beside the step's, not instead of it.
#[test]
fn a_stopped_run_whose_plot_fails_too_says_both() {
    let dir = scratch("plot-fails");
    let path = heavy_liquid_system(dir.path(), "jacobi", 0.02);
    let options = RunOptions { plot: Some(dir.path().to_path_buf()), ..RunOptions::default() };
    let e = run_system(&path, &options).unwrap_err().to_string();
    assert!(e.contains("diverges") && e.contains("the plot could not be drawn either"), "{e}");
}

/// A system's results name each column `instance.variable`, in quotes, without units (what pandas or
/// the FMI cross-check tools look a column up by); `output.header = "units"` adds them, and
/// `--header` (RunOptions::header) overrides the file.
#[test]
fn the_results_header_names_the_variables_unless_units_are_asked_for() {
    use slosh::output::csv::Header;
    let dir = scratch("header");
    let body = |header: &str| {
        format!(
            "stop = 0.02\nstep = 0.01\n[[fmu]]\nname = \"support\"\npath = \"{{support}}\"\n[output]\nvariables = [\"support.u\", \"support.a_tank\"]\nfile = \"out.csv\"\n{header}"
        )
    };
    let first = |options: &RunOptions, header: &str| {
        run_system(&system_file(dir.path(), &body(header)), options).unwrap();
        std::fs::read_to_string(dir.path().join("out.csv")).unwrap().lines().next().unwrap().to_string()
    };
    let plain = r#""time","support.u","support.a_tank""#;
    let units = "time [s],support.u [m],support.a_tank [m/s2]";
    assert_eq!(first(&RunOptions::default(), ""), plain);
    assert_eq!(first(&RunOptions::default(), "header = \"units\"\n"), units);
    let names = RunOptions { header: Some(Header::Names), ..RunOptions::default() };
    assert_eq!(first(&names, "header = \"units\"\n"), plain);
}

/// The tank and its support form an algebraic loop, as the FMUs now declare their direct
/// feedthrough (the support's a_tank follows F_fluid, the tank's net force a_x): the master names
/// its connections (and notes it when an explicit algorithm lags it). A chain without a way back is
/// none. (The FMUs declared no direct dependency: no loop could be seen.)
#[test]
fn the_tank_on_its_support_is_an_algebraic_loop() {
    let dir = scratch("loop");
    let coupled = system_file(dir.path(), &system("jacobi", 0.01, 0.1, &support(5000.0, 0.4, 0.02), 3, HARMONIC));
    let system = slosh::cosim::system::System::load(&coupled).unwrap();
    assert_eq!(system.algebraic_loop, ["support.a_tank → tank.a_x", "tank.force_net_x → support.F_fluid"]);
    let chain = system_file(
        dir.path(),
        "stop = 0.1\nstep = 0.01\n[[fmu]]\nname = \"support\"\npath = \"{support}\"\n[[fmu]]\nname = \"tank\"\npath = \"{tank}\"\n[[connection]]\nfrom = \"support.a_tank\"\nto = \"tank.a_x\"\n",
    );
    assert!(slosh::cosim::system::System::load(&chain).unwrap().algebraic_loop.is_empty());
}
