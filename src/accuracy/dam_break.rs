//! 2-D dam break: a water column of width a = 0.5 m and height 2a in the bottom-left corner of the
//! 3 m × 3 m tank collapses at t = 0. The surge front x_f (the rightmost particle's outer edge,
//! max x + Δx/2) is compared, as Z = x_f/a against T = t√(2g/a), with a computation of the same
//! ideal (inviscid, free-slip) problem and with two experiments:
//!
//! - Koshizuka & Oka (1996), "Moving-particle semi-implicit method for fragmentation of
//!   incompressible fluid", Nucl. Sci. Eng. 123, 421–434: their MPS computation (incompressible,
//!   inviscid) and their experiment (a = 0.146 m);
//! - Martin & Moyce (1952), "An experimental study of the collapse of liquid columns on a rigid
//!   horizontal plane", Phil. Trans. R. Soc. Lond. A 244, 312–324, figure 3, n² = 2, a = 2.25 in.
//!
//! The values are those digitised in PySPH, `pysph/examples/db_exp_data.py` (github.com/pypr/pysph;
//! `ko_mps_data`, `ko_data` and `mm_data_2`), found through the code search corpus. Only points
//! before the front reaches the far wall (Z = L/a = 6) are used: Z ≤ 5. The column resolves a by
//! nx/6 particles.
//!
//! Figures: the RMS relative error of Z, √(mean (Z/Z_ref − 1)²), against the MPS computation (the
//! error figure: the model's known answer, to the MPS run's own accuracy, a few per cent early on)
//! and against both experiments' points together (the second figure). The experiments lag the ideal
//! model (the gate is not lifted at once, the plate has friction; the model's walls are free-slip):
//! the converged front runs 13–20 % ahead of Martin & Moyce and up to 23 % ahead of Koshizuka &
//! Oka's experiment (docs/accuracy.md, *The dam break*). The MPS data end at Z = 4, before the far wall of their
//! tank; until the front meets a wall the problem does not depend on the tank's length.

use super::{Case, Config, Measurement, simulate};
use crate::model::Model;
use crate::sph::SphModel;

/// Column width a [m]; the height is 2a.
pub const WIDTH: f64 = 0.5;

/// Martin & Moyce (1952), figure 3, n² = 2, a = 2.25 in: (T = t√(2g/a), Z = x/a), Z ≤ 5.
/// Source: PySPH, pysph/examples/db_exp_data.py, `mm_data_2`.
pub const MARTIN_MOYCE: [(f64, f64); 6] =
    [(0.832, 1.217), (1.219, 1.474), (1.997, 2.292), (2.547, 2.995), (3.345, 4.134), (4.034, 4.944)];

/// Koshizuka & Oka (1996), MPS computation: (T = t√(2g/a), Z = x/a), its (0, 1.002) left out.
/// Source: PySPH, pysph/examples/db_exp_data.py, `ko_mps_data`.
pub const KOSHIZUKA_OKA_MPS: [(f64, f64); 17] = [
    (0.227, 1.019),
    (0.416, 1.091),
    (0.591, 1.205),
    (0.778, 1.351),
    (0.958, 1.512),
    (1.095, 1.637),
    (1.226, 1.771),
    (1.381, 1.931),
    (1.536, 2.100),
    (1.684, 2.268),
    (1.858, 2.480),
    (2.043, 2.707),
    (2.278, 3.004),
    (2.451, 3.251),
    (2.604, 3.481),
    (2.752, 3.700),
    (2.943, 3.997),
];

/// Koshizuka & Oka (1996), experiment: (T = t√(2g/a), Z = x/a), the trivial (0, 1) left out.
/// Source: PySPH, pysph/examples/db_exp_data.py, `ko_data`.
pub const KOSHIZUKA_OKA: [(f64, f64); 8] = [
    (0.381, 1.111),
    (0.769, 1.252),
    (1.153, 1.505),
    (1.537, 1.892),
    (1.935, 2.241),
    (2.323, 2.615),
    (2.719, 3.003),
    (3.096, 3.624),
];

/// The span of T the cases run: to just past the last Martin & Moyce point.
pub const T_END: f64 = MARTIN_MOYCE[MARTIN_MOYCE.len() - 1].0 + 0.1;

/// The surge front Z(T) of a run of `config` (an SPH method) over 0 ≤ T ≤ `t_end` (dimensionless),
/// sampled every 0.01 s, with the timed run.
pub fn front(config: Config, t_end: f64) -> Result<(Vec<(f64, f64)>, super::Timed), crate::Error> {
    let scene = config.scene(2.0 * WIDTH);
    scene.validate()?;
    let scale = (2.0 * scene.gravity / WIDTH).sqrt();
    let half_dx = 0.5 * scene.dx();
    let model = Model::Sph(Box::new(SphModel::with_initial_block(&scene, WIDTH, 2.0 * WIDTH)));
    let mut z = Vec::new();
    let mut observe = |m: &Model| {
        if let Model::Sph(s) = m {
            let x = s.particles().x.iter().fold(0.0, |a: f64, &b| a.max(b));
            z.push((crate::model::TankModel::time(m) * scale, (x + half_dx) / WIDTH));
        }
    };
    let run = simulate(model, t_end / scale, 0.01, &|_| 0.0, &mut observe);
    Ok((z, run))
}

pub fn measure(config: Config) -> Result<Measurement, crate::Error> {
    let case =
        Case {
            name: "dam break".into(), error: "RMS Z/Z_MPS − 1".into(), second: "RMS Z/Z_experiments − 1".into()
        };
    let (z, run) = front(config, T_END)?;
    let experiments = MARTIN_MOYCE.iter().chain(&KOSHIZUKA_OKA);
    Ok(Measurement::new(&case, config, (rms_relative(&z, &KOSHIZUKA_OKA_MPS), rms_relative(&z, experiments)), &run))
}

/// RMS of the simulated Z at each reference point's T ([`front_at`]) relative to the reference's
/// Z: √(mean (Z/Z_ref − 1)²); NaN when the run does not reach the largest reference T.
pub fn rms_relative<'a>(z: &[(f64, f64)], reference: impl IntoIterator<Item = &'a (f64, f64)>) -> f64 {
    relative_errors(z, reference).map_or(f64::NAN, |e| (e.iter().map(|e| e * e).sum::<f64>() / e.len() as f64).sqrt())
}

/// Z/Z_ref − 1 at each reference point; None when the run does not reach one of their T.
fn relative_errors<'a>(z: &[(f64, f64)], reference: impl IntoIterator<Item = &'a (f64, f64)>) -> Option<Vec<f64>> {
    reference.into_iter().map(|&(t, zr)| front_at(z, t).map(|zs| zs / zr - 1.0)).collect()
}

/// The delay ΔT (dimensionless, to 10⁻³, within −0.5 … 1) by which the run `z` read late,
/// Z(T − ΔT), best matches `reference` in RMS relative error, with that error and the worst point's:
/// how much of a lag behind an experiment a late start (a gate not lifted at once) can explain.
pub fn clock_shift(z: &[(f64, f64)], reference: &[(f64, f64)]) -> (f64, f64, f64) {
    let read_late = |shift: f64| -> Vec<(f64, f64)> { reference.iter().map(|&(t, zr)| (t - shift, zr)).collect() };
    let (shift, rms) = (-500..=1000)
        .map(|k| k as f64 * 1e-3)
        .map(|shift| (shift, rms_relative(z, &read_late(shift))))
        .min_by(|a, b| a.1.total_cmp(&b.1))
        .unwrap_or((0.0, f64::NAN));
    let worst =
        relative_errors(z, &read_late(shift)).map_or(f64::NAN, |e| e.iter().fold(0.0, |w: f64, e| w.max(e.abs())));
    (shift, rms, worst)
}

/// The front Z of the run `z` at T, linearly interpolated; None beyond its last T.
pub fn front_at(z: &[(f64, f64)], t: f64) -> Option<f64> {
    let k = z.iter().position(|&(tk, _)| tk >= t)?;
    if k == 0 {
        return Some(z[0].1);
    }
    let ((t0, z0), (t1, z1)) = (z[k - 1], z[k]);
    Some(z0 + (z1 - z0) * (t - t0) / (t1 - t0))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rms_interpolates_and_needs_the_whole_span() {
        let z = [(0.0, 1.0), (1.0, 2.0), (2.0, 3.0)];
        assert_eq!(rms_relative(&z, &[(0.5, 1.5), (1.5, 2.5)]), 0.0);
        // 1.5 against 1.0 is +50 %, 2.5 against 5.0 is −50 %.
        assert!((rms_relative(&z, &[(0.5, 1.0), (1.5, 5.0)]) - 0.5).abs() < 1e-15);
        assert!(rms_relative(&z, &[(0.5, 1.5), (2.5, 3.0)]).is_nan());
    }

    /// A reference that is the run read 0.25 later gives back that delay, with no error left.
    #[test]
    fn clock_shift_finds_a_late_start() {
        let z: Vec<(f64, f64)> = (0..400).map(|k| k as f64 * 0.01).map(|t| (t, 1.0 + 0.3 * t * t)).collect();
        let late: Vec<(f64, f64)> =
            [0.8, 1.5, 2.2, 3.0].iter().map(|&t| (t, 1.0 + 0.3 * (t - 0.25) * (t - 0.25))).collect();
        let (shift, rms, worst) = clock_shift(&z, &late);
        assert!((shift - 0.25).abs() < 1e-9, "{shift}");
        assert!(rms < 1e-3 && worst < 2e-3, "{rms} {worst}");
        assert!(rms_relative(&z, &late) > 0.1);
    }
}
