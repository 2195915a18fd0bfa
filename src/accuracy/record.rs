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

    /// The reference read from the results of a `slosh run` of it over the whole record (a CSV
    /// with the columns `time`, `eta_left` and `force_net_x`, units in brackets or not, a row every
    /// 0.01 s), so that a benchmark that re-runs one method need not run the reference again (an
    /// hour at nx = 240). The file must hold the window's rows from its start.
    pub fn read(path: &std::path::Path, window: (f64, f64)) -> Result<Reference, crate::Error> {
        let bad = |what: String| crate::Error::Parse(format!("{}: {what}", path.display()));
        let mut reader =
            ::csv::Reader::from_path(path).map_err(|e| crate::Error::Io(format!("{}: {e}", path.display())))?;
        let header = reader.headers().map_err(|e| bad(e.to_string()))?.clone();
        let column = |name: &str| {
            header
                .iter()
                .position(|h| h.split(" [").next() == Some(name))
                .ok_or_else(|| bad(format!("no column {name}")))
        };
        let (time, eta, force) = (column("time")?, column("eta_left")?, column("force_net_x")?);
        let rows = ((window.1 - window.0) / 0.01).round() as usize + 1;
        let (mut e, mut f) = (Vec::with_capacity(rows), Vec::with_capacity(rows));
        for (i, row) in reader.records().take(rows).enumerate() {
            let row = row.map_err(|e| bad(e.to_string()))?;
            let value = |k: usize| -> Result<f64, crate::Error> {
                row.get(k).and_then(|v| v.parse().ok()).ok_or_else(|| bad(format!("row {}: not a number", i + 2)))
            };
            let t = value(time)?;
            if (t - 0.01 * i as f64).abs() > 1e-9 {
                return Err(bad(format!(
                    "row {}: time {t} s, expected {} s (a row every 0.01 s)",
                    i + 2,
                    0.01 * i as f64
                )));
            }
            e.push(value(eta)?);
            f.push(value(force)?);
        }
        if e.len() < rows {
            return Err(bad(format!("{} rows, the window needs {rows}", e.len())));
        }
        Ok(Reference { window, eta: e, force: f, cpu: 0.0 })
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
/// The normalised RMS error of `x` against `reference` (over their common length).
pub(super) fn nrms(x: &[f64], reference: &[f64]) -> f64 {
    compare(x, reference).0
}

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
