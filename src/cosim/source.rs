//! Signals the master feeds to FMU inputs: a ground-motion record, a constant, a harmonic, or a
//! column of a CSV table. Between communication points a signal is passed on as the secant over the
//! step (its value at the step's start and the slope to its value at the end) to FMUs that can
//! interpolate inputs, and held at the start value to the others.
//!
//! A table column follows the FMI cross-check rules for input files: a continuous Real input is
//! interpolated linearly between rows, and a time written twice is a jump (the value before it on
//! the first row, after it on the second); any other input (a discrete Real, an Integer, a Boolean,
//! an Enumeration) holds each row's value until the next row's time. At a communication point on a
//! jump the value after it is set; a step that ends on one ramps to the value before it. Times
//! within [`same_time`] of each other are one instant, as in fmpy and fmusim.

use crate::records::Record;
use std::path::Path;

/// Whether two times [s] are one instant: equal to 10⁻⁹ of their size (Python's `math.isclose`,
/// as fmpy compares input times with communication points).
pub fn same_time(a: f64, b: f64) -> bool {
    (a - b).abs() <= 1e-9 * a.abs().max(b.abs())
}

/// How a table column passes from one row to the next.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Between {
    /// Linearly (a continuous Real input); a repeated time is a jump.
    Linear,
    /// Each row's value holds until the next row's time (discrete inputs).
    Held,
}

/// A time signal u(t).
#[derive(Clone, Debug, PartialEq)]
pub enum Signal {
    /// A record [m/s²], linearly interpolated, zero outside it.
    Record(Record),
    Constant(f64),
    /// offset + amplitude · sin(2π frequency t + phase) [unit of the input; Hz; rad].
    Harmonic {
        amplitude: f64,
        frequency: f64,
        phase: f64,
        offset: f64,
    },
    /// Samples (t_i, u_i) with non-decreasing t_i, held constant outside them.
    Table {
        times: std::sync::Arc<Vec<f64>>,
        values: Vec<f64>,
        between: Between,
    },
}

impl Signal {
    /// u(t), after a jump at t.
    pub fn at(&self, t: f64) -> f64 {
        match self {
            Signal::Record(r) => r.at(t),
            Signal::Constant(c) => *c,
            Signal::Harmonic { amplitude, frequency, phase, offset } => {
                offset + amplitude * (std::f64::consts::TAU * frequency * t + phase).sin()
            }
            Signal::Table { times, values, between } => {
                // Rows reached at t: the last of them is the value after any jump at t.
                let k = times.partition_point(|&ti| ti <= t || same_time(ti, t));
                table_value(times, values, *between, k, t)
            }
        }
    }

    /// u(t⁻), the value just before t: before a jump at t.
    pub fn before(&self, t: f64) -> f64 {
        match self {
            Signal::Table { times, values, between } => {
                // Rows before t: the next one is the first of those at t, the value before a jump.
                let k = times.partition_point(|&ti| ti < t && !same_time(ti, t));
                match between {
                    Between::Linear if k < times.len() && (times[k] <= t || same_time(times[k], t)) => values[k],
                    _ => table_value(times, values, *between, k, t),
                }
            }
            _ => self.at(t),
        }
    }

    /// (u(t), (u(t_end⁻) − u(t))/(t_end − t)): the value at the step's start and the secant slope to
    /// its value at the end, before a jump there (none for a held signal: slope 0).
    pub fn over_step(&self, t: f64, t_end: f64) -> (f64, f64) {
        let a = self.at(t);
        match self {
            Signal::Table { between: Between::Held, .. } => (a, 0.0),
            _ => (a, (self.before(t_end) - a) / (t_end - t)),
        }
    }

    /// The times at which the signal jumps, in order: a linear table's repeated times, a held table's
    /// rows whose value differs from the row before.
    pub fn jumps(&self) -> Vec<f64> {
        let Signal::Table { times, values, between } = self else { return Vec::new() };
        let mut jumps: Vec<f64> = (1..times.len())
            .filter(|&i| match between {
                Between::Linear => same_time(times[i - 1], times[i]),
                Between::Held => values[i] != values[i - 1],
            })
            .map(|i| times[i])
            .collect();
        jumps.dedup_by(|a, b| same_time(*a, *b));
        jumps
    }
}

/// The table's value at t given k, the number of rows that count as reached (see [`Signal::at`] and
/// [`Signal::before`]): the first row's before them all, the last's after them, else the row
/// before t held, or interpolated towards the next.
fn table_value(times: &[f64], values: &[f64], between: Between, k: usize, t: f64) -> f64 {
    match k {
        0 => values.first().copied().unwrap_or(0.0),
        k if k == times.len() => values.last().copied().unwrap_or(0.0),
        k => {
            let (t0, t1, u0, u1) = (times[k - 1], times[k], values[k - 1], values[k]);
            match between {
                // t at or just before t0, within the same instant: the row's own value.
                Between::Linear if t > t0 => u0 + (u1 - u0) * (t - t0) / (t1 - t0),
                _ => u0,
            }
        }
    }
}

/// A CSV table that cannot be used; the message names the line or column.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{file}: {message}")]
pub struct TableError {
    pub file: String,
    pub message: String,
}

/// A CSV file with a header row: a `time` column [s] and named columns (the names may be quoted, as
/// the FMI cross-check rules write them). A header may carry a unit in brackets (`time [s]`,
/// `u [m]`): the name is the part before it, and the unit is kept to be checked against the input
/// the column drives (the time's must be s). Times do not decrease; one written twice is a jump.
#[derive(Clone, Debug, PartialEq)]
pub struct CsvTable {
    pub times: std::sync::Arc<Vec<f64>>,
    pub columns: Vec<(String, Vec<f64>)>,
    /// Per column, the unit its header declares.
    pub units: Vec<Option<String>>,
}

impl CsvTable {
    pub fn read(path: &Path) -> Result<CsvTable, TableError> {
        let file = path.display().to_string();
        let err = |message: String| TableError { file: file.clone(), message };
        let mut reader =
            ::csv::ReaderBuilder::new().trim(::csv::Trim::All).from_path(path).map_err(|e| err(e.to_string()))?;
        let (names, mut units): (Vec<String>, Vec<Option<String>>) = reader
            .headers()
            .map_err(|e| err(e.to_string()))?
            .iter()
            .map(|h| match h.split_once(" [") {
                Some((name, unit)) => (name.trim().to_string(), Some(unit.trim_end_matches(']').trim().to_string())),
                None => (h.trim().to_string(), None),
            })
            .unzip();
        let time = names
            .iter()
            .position(|n| n == "time")
            .ok_or_else(|| err(format!("no `time` column (columns: {})", names.join(", "))))?;
        if let Some(unit) = units.remove(time).filter(|u| u != "s") {
            return Err(err(format!("column time is in {unit}: times are in s")));
        }
        let mut times = Vec::new();
        let mut columns: Vec<(String, Vec<f64>)> =
            names.iter().enumerate().filter(|(i, _)| *i != time).map(|(_, n)| (n.clone(), Vec::new())).collect();
        for (row, record) in reader.records().enumerate() {
            let line = row + 2;
            let record = record.map_err(|e| err(format!("line {line}: {e}")))?;
            let number = |i: usize| -> Result<f64, TableError> {
                let text = record.get(i).unwrap_or("");
                text.parse::<f64>()
                    .ok()
                    .filter(|x| x.is_finite())
                    .ok_or_else(|| err(format!("line {line}, column {}: `{text}` is not a finite number", names[i])))
            };
            let t = number(time)?;
            if let Some(&last) = times.last().filter(|&&last| t < last) {
                return Err(err(format!(
                    "line {line}: time {t} is before the time above it ({last}): times must not decrease \
                     (the same time twice is a jump: the value before it, then the value after it)"
                )));
            }
            times.push(t);
            let mut c = 0;
            for i in 0..names.len() {
                if i != time {
                    columns[c].1.push(number(i)?);
                    c += 1;
                }
            }
        }
        if times.is_empty() {
            return Err(err("no data rows".into()));
        }
        Ok(CsvTable { times: std::sync::Arc::new(times), columns, units })
    }

    /// The unit the header of column `name` declares.
    pub fn unit(&self, name: &str) -> Option<&str> {
        self.columns.iter().position(|(n, _)| n == name).and_then(|k| self.units[k].as_deref())
    }

    /// The signal of column `name`, passing from row to row as `between` says.
    pub fn signal(&self, name: &str, between: Between) -> Option<Signal> {
        self.columns.iter().find(|(n, _)| n == name).map(|(_, v)| Signal::Table {
            times: self.times.clone(),
            values: v.clone(),
            between,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn table(times: &[f64], values: &[f64], between: Between) -> Signal {
        Signal::Table { times: std::sync::Arc::new(times.to_vec()), values: values.to_vec(), between }
    }

    #[test]
    fn table_interpolates_and_holds_its_ends() {
        let s = table(&[0.0, 1.0, 3.0], &[1.0, 3.0, -1.0], Between::Linear);
        assert_eq!([s.at(-1.0), s.at(0.5), s.at(2.0), s.at(9.0)], [1.0, 2.0, 1.0, -1.0]);
        assert_eq!(s.over_step(0.0, 0.5), (1.0, 2.0));
        assert!(s.jumps().is_empty());
    }

    /// The cross-check input format: a repeated time is a jump, the value after it at the instant
    /// and the value before it as a step's end (a time 10⁻¹² s off is the same instant).
    #[test]
    fn a_repeated_time_is_a_jump() {
        let s = table(&[0.0, 0.5, 0.5, 1.0], &[0.0, 1.0, 3.0, 4.0], Between::Linear);
        assert_eq!([s.at(0.25), s.at(0.5), s.before(0.5), s.at(0.75)], [0.5, 3.0, 1.0, 3.5]);
        assert_eq!([s.at(0.5 - 1e-12), s.before(0.5 + 1e-12)], [3.0, 1.0]);
        assert_eq!(s.over_step(0.0, 0.5), (0.0, 2.0), "the ramp ends before the jump");
        assert_eq!(s.over_step(0.5, 1.0), (3.0, 2.0), "and starts after it");
        assert_eq!(s.jumps(), vec![0.5]);
        // A jump at the first row: the value before it is the first row's.
        let s = table(&[0.0, 0.0, 1.0], &[5.0, 1.0, 2.0], Between::Linear);
        assert_eq!([s.before(0.0), s.at(0.0), s.at(0.5)], [5.0, 1.0, 1.5]);
    }

    /// A discrete input holds each row's value from its time until the next row's.
    #[test]
    fn a_held_table_changes_at_its_rows() {
        let s = table(&[0.0, 0.5, 0.5, 1.0, 2.0], &[1.0, 1.0, 2.0, 2.0, 7.0], Between::Held);
        assert_eq!(
            [s.at(0.0), s.at(0.49), s.at(0.5), s.before(0.5), s.at(1.5), s.at(2.0)],
            [1.0, 1.0, 2.0, 1.0, 2.0, 7.0]
        );
        assert_eq!(s.over_step(0.5, 2.0), (2.0, 0.0), "no slope");
        assert_eq!(s.jumps(), vec![0.5, 2.0]);
    }

    #[test]
    fn csv_table_reads_named_columns_and_names_bad_cells() {
        let dir = crate::cosim::archive::ScratchDir::new("table").unwrap();
        let p = dir.path().join("in.csv");
        std::fs::write(&p, "time [s],u [m],w\n0,1,2\n1,3,4\n").unwrap();
        let t = CsvTable::read(&p).unwrap();
        assert_eq!(t.signal("u", Between::Linear).unwrap().at(0.5), 2.0);
        assert_eq!(t.signal("w", Between::Linear).unwrap().at(1.0), 4.0);
        // Quoted names, as the cross-check rules write them, and a repeated time.
        std::fs::write(&p, "\"time\",\"u\"\n0,1\n0.5,2\n0.5,4\n").unwrap();
        let t = CsvTable::read(&p).unwrap();
        assert_eq!(t.signal("u", Between::Linear).unwrap().at(0.5), 4.0);
        std::fs::write(&p, "time,u\n0,1\n0.5,2\n0.4,4\n").unwrap();
        let e = CsvTable::read(&p).unwrap_err().to_string();
        assert!(e.contains("line 4: time 0.4 is before the time above it (0.5): times must not decrease"), "{e}");
        std::fs::write(&p, "time,u\n0,1\n1,x\n").unwrap();
        let e = CsvTable::read(&p).unwrap_err().to_string();
        assert!(e.contains("line 3, column u: `x`"), "{e}");
        std::fs::write(&p, "t,u\n0,1\n").unwrap();
        assert!(CsvTable::read(&p).unwrap_err().to_string().contains("no `time` column"));
        std::fs::write(&p, "time [ms],u [g],w\n0,1,2\n").unwrap();
        let e = CsvTable::read(&p).unwrap_err().to_string();
        assert!(e.contains("column time is in ms: times are in s"), "{e}");
        std::fs::write(&p, "time [s],u [g],w\n0,1,2\n").unwrap();
        let t = CsvTable::read(&p).unwrap();
        assert_eq!((t.unit("u"), t.unit("w")), (Some("g"), None));
    }
}
