//! The accuracy chart: one log–log panel per case, error against the CPU time of the run, one marker
//! colour per method and time-step policy (the same in every panel), each SPH run's marker tagged
//! with its nx, and the Pareto front (the runs no other run beats on both error and cost) as a
//! black line. Errors below [`FLOOR`] (the linear model against its own theory: round-off) are drawn at
//! the floor; exact zeros (a model against itself) are not drawn. The cost is the CPU time of the
//! run, or its wall time where the CPU time is below two ticks of the CPU clock (20 ms: the linear
//! model's runs), where only the wall clock resolves it.

use super::{Measurement, Report};
use crate::output::plot::{Axes, Panel, Scale, Series, plot_with};
use crate::scene::Method;
use std::path::Path;

/// The smallest error drawn.
pub const FLOOR: f64 = 1e-6;

/// Writes the chart of `report` as SVG at `path`.
pub fn chart(report: &Report, path: &Path) -> Result<(), crate::output::WriteError> {
    let mut cases: Vec<&super::Case> = Vec::new();
    for m in &report.measurements {
        if !cases.contains(&&m.case) {
            cases.push(&m.case);
        }
    }
    let panels: Vec<Panel> = cases
        .into_iter()
        .map(|case| {
            let runs: Vec<&Measurement> = report
                .measurements
                .iter()
                .filter(|m| &m.case == case && m.error.is_finite() && m.error > 0.0)
                .collect();
            let mut kinds: Vec<String> = Vec::new();
            for m in &report.measurements {
                if !kinds.contains(&kind(&m.config)) {
                    kinds.push(kind(&m.config));
                }
            }
            let point = |m: &Measurement| (if m.cpu >= 0.02 { m.cpu } else { m.wall }, m.error.max(FLOOR));
            let mut series: Vec<Series> = kinds
                .into_iter()
                .map(|k| {
                    let of_kind: Vec<&&Measurement> = runs.iter().filter(|m| kind(&m.config) == k).collect();
                    let tags = of_kind.iter().map(|m| {
                        if m.config.method == Method::Linear { String::new() } else { m.config.nx.to_string() }
                    });
                    Series::markers(k, of_kind.iter().map(|m| point(m)).collect(), tags.collect())
                })
                .collect();
            let points: Vec<(f64, f64)> = runs.iter().map(|m| point(m)).collect();
            series.push(Series { colour: Some("black"), ..Series::line("", pareto_front(&points)) });
            Panel { title: case.name.clone(), y_label: case.error.clone(), series }
        })
        .collect();
    let x_label = "CPU time of the run [s] (1 thread; below 20 ms: wall time) · line: Pareto front";
    plot_with("", x_label, &panels, Axes { x: Scale::Log, y: Scale::Log }, path)
}

/// `linear`, `nonlinear`, or the method and time-step policy, e.g. `delta cfl=1`: one marker series
/// each (the markers are tagged with the resolution).
fn kind(c: &super::Config) -> String {
    if c.is_sph() { format!("{} {}", c.method_label(), c.step_label()) } else { c.method.name().into() }
}

/// The (cost, error) points not dominated by another (cheaper and at least as accurate), by cost.
pub fn pareto_front(points: &[(f64, f64)]) -> Vec<(f64, f64)> {
    let mut sorted = points.to_vec();
    sorted.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.total_cmp(&b.1)));
    let mut front: Vec<(f64, f64)> = Vec::new();
    for p in sorted {
        if front.last().is_none_or(|last| p.1 < last.1) {
            front.push(p);
        }
    }
    front
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn front_keeps_only_undominated_runs() {
        let points = [(1.0, 0.1), (2.0, 0.2), (3.0, 0.01), (0.5, 0.5), (4.0, 0.01)];
        assert_eq!(pareto_front(&points), vec![(0.5, 0.5), (1.0, 0.1), (3.0, 0.01)]);
    }
}
