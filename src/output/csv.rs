//! Time-series results as CSV: a header `time [s]`, `name [unit]`, … and one row per output time.
//!
//! Values are written with the shortest text that reads back to the same f64 (ryu), so a CSV
//! compares bitwise with the model's outputs. Rows go to `<file>.partial`, flushed at least once a
//! second, and the file is renamed to its final name by [`ResultsWriter::finish`]: a crash leaves the
//! rows written so far in the `.partial` file, and a finished file is never half-written. A target
//! that exists and is not a regular file (`/dev/stdout`, a pipe, a device) is written directly:
//! renaming onto it would replace the device with a file.

use super::{WriteError, create_parent};
use crate::model::{Channel, Outputs};
use std::fs::File;
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

/// How long rows may sit in the buffer before they are flushed to disk.
const FLUSH_EVERY: Duration = Duration::from_secs(1);

/// The input column every tank results file ends with: the base acceleration a_x.
pub fn input_channel() -> Channel {
    Channel {
        name: "a_x".into(),
        unit: "m/s2",
        description: "Absolute horizontal base acceleration of the tank, +x to the right".into(),
    }
}

/// The columns of a tank results file after `time`: every output channel of a scene with `probes`
/// probes, then the input a_x. A row is `outputs.values()` followed by a_x.
pub fn tank_channels(probes: usize) -> Vec<Channel> {
    let mut channels = Outputs::channels(probes);
    channels.push(input_channel());
    channels
}

/// The header text of one column: `name [unit]`.
pub fn column_title(channel: &Channel) -> String {
    format!("{} [{}]", channel.name, channel.unit)
}

/// Whether `path` exists and is not a regular file (`/dev/stdout`, a pipe, a device): written
/// directly, not through a `.partial` file renamed onto it.
pub fn is_stream(path: &Path) -> bool {
    std::fs::metadata(path).is_ok_and(|m| !m.is_file())
}

/// Prints a line of a command's summary about the results at `results`: on stdout, or on stderr
/// when the results themselves go to a stream (`--out /dev/stdout`), so that the data stay clean.
pub fn print_summary(results: &Path, line: &str) {
    if is_stream(results) { eprintln!("{line}") } else { println!("{line}") }
}

/// Writes rows of (time, values) under a fixed header.
pub struct ResultsWriter {
    writer: ::csv::Writer<File>,
    /// Where the rows go: `<path>.partial`, or `path` itself when it is not a regular file.
    partial: PathBuf,
    path: PathBuf,
    columns: usize,
    rows: usize,
    row: Vec<f64>,
    last_flush: Instant,
}

impl ResultsWriter {
    /// Starts `path` (its directory is created if missing) with the header `time [s]` and one
    /// `name [unit]` per channel.
    pub fn create(path: &Path, channels: &[Channel]) -> Result<ResultsWriter, WriteError> {
        create_parent(path)?;
        let partial = if is_stream(path) {
            path.to_path_buf()
        } else {
            let mut partial = path.as_os_str().to_owned();
            partial.push(".partial");
            PathBuf::from(partial)
        };
        let file = File::create(&partial).map_err(WriteError::at(&partial))?;
        let mut writer = ::csv::Writer::from_writer(file);
        let header = std::iter::once("time [s]".to_string()).chain(channels.iter().map(column_title));
        writer.write_record(header).map_err(|e| csv_error(&partial, e))?;
        writer.flush().map_err(WriteError::at(&partial))?;
        Ok(ResultsWriter {
            writer,
            partial,
            path: path.to_path_buf(),
            columns: channels.len(),
            rows: 0,
            row: Vec::with_capacity(channels.len() + 1),
            last_flush: Instant::now(),
        })
    }

    /// Appends one row; `values` are in the order of the channels given to [`ResultsWriter::create`].
    pub fn write(&mut self, time: f64, values: &[f64]) -> Result<(), WriteError> {
        if values.len() != self.columns {
            let message = format!("a row of {} values under a header of {} channels", values.len(), self.columns);
            return Err(WriteError {
                path: self.partial.clone(),
                source: std::io::Error::new(std::io::ErrorKind::InvalidInput, message),
            });
        }
        self.row.clear();
        self.row.push(time);
        self.row.extend_from_slice(values);
        // csv serialises f64 with ryu: the shortest text that parses back to the same value.
        self.writer.serialize(&self.row).map_err(|e| csv_error(&self.partial, e))?;
        self.rows += 1;
        if self.last_flush.elapsed() >= FLUSH_EVERY {
            self.writer.flush().map_err(WriteError::at(&self.partial))?;
            self.last_flush = Instant::now();
        }
        Ok(())
    }

    /// Rows written so far.
    pub fn rows(&self) -> usize {
        self.rows
    }

    /// Flushes, closes and renames the file to its final name, which it returns.
    pub fn finish(mut self) -> Result<PathBuf, WriteError> {
        self.writer.flush().map_err(WriteError::at(&self.partial))?;
        drop(self.writer);
        if self.partial != self.path {
            std::fs::rename(&self.partial, &self.path).map_err(WriteError::at(&self.path))?;
        }
        Ok(self.path)
    }
}

fn csv_error(path: &Path, e: ::csv::Error) -> WriteError {
    // With its I/O error's kind (a closed pipe is not a failure to the command line), which csv's own
    // conversion to io::Error turns into `Other`.
    let kind = match e.kind() {
        ::csv::ErrorKind::Io(io) => io.kind(),
        _ => std::io::ErrorKind::Other,
    };
    WriteError { path: path.to_path_buf(), source: std::io::Error::new(kind, e) }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn temp_dir(name: &str) -> PathBuf {
        let dir = std::env::temp_dir().join(format!("slosh-csv-{name}-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        dir
    }

    #[test]
    fn header_rows_and_round_trip() {
        let dir = temp_dir("round-trip");
        let path = dir.join("sub/run.csv");
        let channels = tank_channels(1);
        let mut w = ResultsWriter::create(&path, &channels).unwrap();
        let partial = dir.join("sub/run.csv.partial");
        assert!(partial.exists() && !path.exists(), "rows go to the .partial file until finish");
        let tricky = [0.1 + 0.2, 1e-300, -2.5e17, f64::MIN_POSITIVE, 1.0 / 3.0];
        let mut rows = Vec::new();
        for k in 0..3 {
            let values: Vec<f64> =
                (0..channels.len()).map(|i| tricky[(i + k) % tricky.len()] * (k + 1) as f64).collect();
            w.write(k as f64 * 0.01, &values).unwrap();
            rows.push(values);
        }
        assert_eq!(w.rows(), 3);
        assert_eq!(w.finish().unwrap(), path);
        assert!(!partial.exists());

        let mut r = ::csv::Reader::from_path(&path).unwrap();
        let header: Vec<String> = r.headers().unwrap().iter().map(str::to_owned).collect();
        assert_eq!(header[0], "time [s]");
        assert_eq!(header[1], "eta_left [m]");
        assert_eq!(header[3], "eta_probe1 [m]");
        assert_eq!(header.last().unwrap(), "a_x [m/s2]");
        assert_eq!(header.len(), channels.len() + 1);
        let read: Vec<Vec<f64>> =
            r.records().map(|rec| rec.unwrap().iter().map(|s| s.parse::<f64>().unwrap()).collect()).collect();
        assert_eq!(read.len(), 3);
        for (k, (got, want)) in read.iter().zip(&rows).enumerate() {
            assert_eq!(got[0], k as f64 * 0.01);
            assert_eq!(&got[1..], &want[..], "values read back bitwise");
        }
        std::fs::remove_dir_all(dir).unwrap();
    }

    /// A pipe (as `/dev/stdout` is under a shell pipeline) gets the rows and stays a pipe: a rename
    /// onto it would have replaced it with a regular file, and the reader would have seen nothing.
    #[test]
    fn a_target_that_is_not_a_regular_file_is_written_directly() {
        use std::os::unix::fs::FileTypeExt;
        let dir = temp_dir("fifo");
        let path = dir.join("pipe");
        assert!(std::process::Command::new("mkfifo").arg(&path).status().unwrap().success());
        let reader = {
            let path = path.clone();
            std::thread::spawn(move || std::fs::read_to_string(path).unwrap())
        };
        let mut w = ResultsWriter::create(&path, &[input_channel()]).unwrap();
        w.write(0.5, &[2.0]).unwrap();
        assert_eq!(w.finish().unwrap(), path);
        // Checked before joining the reader, which a rename would leave waiting for a writer.
        assert!(std::fs::metadata(&path).unwrap().file_type().is_fifo());
        assert_eq!(reader.join().unwrap(), "time [s],a_x [m/s2]\n0.5,2.0\n");
        assert!(!dir.join("pipe.partial").exists());
        std::fs::remove_dir_all(dir).unwrap();
    }

    #[test]
    fn wrong_row_length_is_an_error_naming_the_file() {
        let dir = temp_dir("length");
        let path = dir.join("run.csv");
        let mut w = ResultsWriter::create(&path, &[input_channel()]).unwrap();
        let e = w.write(0.0, &[1.0, 2.0]).unwrap_err().to_string();
        assert!(e.contains("run.csv.partial") && e.contains("2 values") && e.contains("1 channels"), "{e}");
        std::fs::remove_dir_all(dir).unwrap();
    }
}
