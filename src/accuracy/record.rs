//! An earthquake record, KOBE/SHI000 in `slosh bench accuracy`, at H = 2 m: the left-wall elevation
//! and the net horizontal force histories against a reference run, the best scheme (delta) at the
//! finest affordable resolution: nx = 240 at its defaults (h = 2Δx, CFL 1.5) in the full plan,
//! whose nx = 30, 60 and 120 runs show how far it is from converged (F_x at first order, η_left
//! more slowly: docs/accuracy.md, *The record case's reference*; nx = 120 at h = 2.5Δx, the reference before,
//! is 16.4 % / 7.6 % from it in η_left / F_x). The whole record is run, from rest (the quick plan
//! runs a window of it, from rest at its start). Figures: the normalised RMS error
//! √(Σ(x − x_ref)²/Σx_ref²) of each history, and the relative error of its peak,
//! (max|x| − max|x_ref|)/max|x_ref|.

use super::{Case, Config, Measurement, Timed, simulate};
use crate::model::Model;
use crate::records::Record;

/// Still-water depth [m].
const FILL: f64 = 2.0;

/// The reference histories at every 0.01 s of the window.
pub struct Reference {
    window: (f64, f64),
    eta: Vec<f64>,
    force: Vec<f64>,
    /// CPU time of the reference run [s].
    pub cpu: f64,
}

/// Runs `config` over the window of the record, shifted to start at t = 0.
fn run_window(config: Config, record: &Record, window: (f64, f64)) -> Result<Timed, crate::Error> {
    let a_x = |t: f64| record.at(t + window.0);
    Ok(simulate(Model::new(&config.scene(FILL))?, window.1 - window.0, 0.01, &a_x, &mut |_| ()))
}

impl Reference {
    pub fn run(config: Config, record: &Record, window: (f64, f64)) -> Result<Reference, crate::Error> {
        let run = run_window(config, record, window)?;
        if let Some(e) = run.failure {
            return Err(e.into());
        }
        Ok(Reference {
            window,
            eta: run.outputs.iter().map(|o| o.eta_left).collect(),
            force: run.outputs.iter().map(|o| o.force_net_x).collect(),
            cpu: run.cpu,
        })
    }

    /// The two measurements of `config`: left-wall elevation and net horizontal force.
    pub fn measure(&self, config: Config, record: &Record) -> Result<Vec<Measurement>, crate::Error> {
        let run = run_window(config, record, self.window)?;
        let name = |what: &str| format!("{} {}–{} s: {what}", record.name, self.window.0, self.window.1);
        let eta: Vec<f64> = run.outputs.iter().map(|o| o.eta_left).collect();
        let force: Vec<f64> = run.outputs.iter().map(|o| o.force_net_x).collect();
        let case =
            |what: &str| Case { name: name(what), error: "normalised RMS error".into(), second: "peak error".into() };
        Ok(vec![
            Measurement::new(&case("η_left"), config, compare(&eta, &self.eta), &run),
            Measurement::new(&case("F_x"), config, compare(&force, &self.force), &run),
        ])
    }
}

/// Normalised RMS error and relative peak error of `x` against `reference`, sample by sample.
fn compare(x: &[f64], reference: &[f64]) -> (f64, f64) {
    let n = x.len().min(reference.len());
    let (x, r) = (&x[..n], &reference[..n]);
    let diff: f64 = x.iter().zip(r).map(|(a, b)| (a - b).powi(2)).sum();
    let norm: f64 = r.iter().map(|b| b * b).sum();
    let peak = |v: &[f64]| v.iter().fold(0.0, |m: f64, a| m.max(a.abs()));
    ((diff / norm).sqrt(), peak(x) / peak(r) - 1.0)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn compare_known_histories() {
        let r = [1.0, -2.0, 1.0];
        assert_eq!(compare(&r, &r), (0.0, 0.0));
        let (rms, peak) = compare(&[1.0, -3.0, 1.0], &r);
        assert!((rms - (1.0f64 / 6.0).sqrt()).abs() < 1e-15 && (peak - 0.5).abs() < 1e-15);
    }
}
