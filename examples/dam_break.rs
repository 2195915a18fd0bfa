//! The dam break's surge front at one resolution against the experiments, as read and with each
//! experiment's clock shifted by the delay that fits it best (docs/accuracy.md, *The dam break*):
//!
//!     cargo run --release --example dam_break -- [nx, default 360] [CFL, default 1.5]
//!
//! The delta scheme at its defaults (h = 2Δx), adaptive step. Prints the RMS relative error of the
//! front Z = x/a against Koshizuka & Oka's MPS computation and each experiment, the best delay ΔT
//! (and in milliseconds of that experiment's column), and the error left after it.

use slosh::accuracy::Config;
use slosh::accuracy::dam_break::{
    KOSHIZUKA_OKA, KOSHIZUKA_OKA_MPS, MARTIN_MOYCE, T_END, WIDTH, clock_shift, front, rms_relative,
};
use slosh::scene::{Method, TimeStepPolicy};

/// Column widths a [m]: Martin & Moyce's 2.25 in, Koshizuka & Oka's 0.146 m.
const MARTIN_MOYCE_WIDTH: f64 = 2.25 * 0.0254;
const KOSHIZUKA_OKA_WIDTH: f64 = 0.146;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let mut args = std::env::args().skip(1);
    let nx: usize = args.next().map_or(Ok(360), |a| a.parse())?;
    let mut config = Config::sph(Method::Delta, nx, TimeStepPolicy::Adaptive);
    config.cfl = args.next().map_or(Ok(1.5), |a| a.parse())?;
    let (z, _) = front(config, T_END)?;
    let g = slosh::Scene::default().gravity;
    println!("delta, nx = {nx}, CFL {}: the column a = {WIDTH} m resolved by {} particles", config.cfl, nx / 6);
    println!("{:<28} {:>9} {:>9} {:>9} {:>10} {:>10}", "reference", "RMS", "best ΔT", "[ms]", "RMS then", "worst then");
    for (name, reference, width) in [
        ("Koshizuka & Oka, MPS", &KOSHIZUKA_OKA_MPS[..], None),
        ("Martin & Moyce, experiment", &MARTIN_MOYCE[..], Some(MARTIN_MOYCE_WIDTH)),
        ("Koshizuka & Oka, experiment", &KOSHIZUKA_OKA[..], Some(KOSHIZUKA_OKA_WIDTH)),
    ] {
        let (shift, rms, worst) = clock_shift(&z, reference);
        // T = t √(2g/a): a delay ΔT is ΔT / √(2g/a) seconds of the experiment's own column.
        let ms = width.map_or("–".to_string(), |a| format!("{:.0}", 1e3 * shift / (2.0 * g / a).sqrt()));
        println!(
            "{name:<28} {:>8.1}% {shift:>9.3} {ms:>9} {:>9.1}% {:>9.1}%",
            100.0 * rms_relative(&z, reference),
            100.0 * rms,
            100.0 * worst
        );
    }
    Ok(())
}
