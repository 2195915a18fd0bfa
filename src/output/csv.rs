//! Time-series results as CSV: a header `time [s]`, `name [unit]`, … (or the plain names, quoted,
//! as the FMI cross-check rules write them: [`Header`]) and one row per output time.
//!
//! Values are written with the shortest text that reads back to the same f64 (ryu), so a CSV
//! compares bitwise with the model's outputs. Rows go to a temporary file of their own beside the
//! target ([`AtomicFile`]), whole rows only, flushed at least once a second, and the file takes its
//! final name in [`ResultsWriter::finish`]: a name only ever holds a complete table. A run that stops
//! early keeps its rows as `<name>.partial.csv` ([`ResultsWriter::keep_partial`]), whose last line,
//! `# partial: …`, says until when and why; an older result under the final name stays untouched. A
//! writer dropped unfinished keeps its rows the same way (nothing if it has none).

use super::WriteError;
use super::atomic::{AtomicFile, is_stream, with_suffix};
use crate::model::{Channel, Outputs};
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

/// How long rows may sit in memory before they are written to the file.
const FLUSH_EVERY: Duration = Duration::from_secs(1);
/// The most bytes of rows held in memory before they are written.
const FLUSH_BYTES: usize = 1 << 20;
/// The alternatives `<name>-2` … tried for a results file that must not replace another.
const NEW_NAMES: usize = 999;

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

/// How the header row names the columns.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Deserialize, clap::ValueEnum)]
#[serde(rename_all = "lowercase")]
pub enum Header {
    /// `time [s],a_x [m/s2]`: each name with its unit (slosh's own readers take both forms).
    Units,
    /// `"time","a_x"`: the names alone, each in double quotes, as the FMI cross-check rules and fmpy
    /// write them, for tools that find columns by variable name (pandas, fmpy, the cross-check
    /// compare tools).
    Names,
}

/// Prints a line of a command's summary about the results at `results`: on stdout, or on stderr
/// when the results themselves go to a stream (`--out /dev/stdout`), so that the data stay clean.
pub fn print_summary(results: &Path, line: &str) {
    if is_stream(results) { eprintln!("{line}") } else { println!("{line}") }
}

/// The file a run that stopped early keeps its rows in: `out/k.csv` → `out/k.partial.csv`.
pub fn partial_path(path: &Path) -> PathBuf {
    with_suffix(path, ".partial")
}

/// Whether a results file may replace a file of its name.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Naming {
    /// The user named the file: it replaces what is there.
    Replace,
    /// A name the program chose: an existing file stays, and the results take the first free name
    /// of `<name>-2`, `<name>-3`, ….
    New,
}

/// Writes rows of (time, values) under a fixed header.
pub struct ResultsWriter {
    /// None once finished or kept.
    file: Option<AtomicFile>,
    naming: Naming,
    /// Whole rows not yet in the file (a csv writer over memory).
    pending: ::csv::Writer<Vec<u8>>,
    columns: usize,
    rows: usize,
    /// Time of the last row written [s].
    last_time: Option<f64>,
    row: Vec<f64>,
    last_flush: Instant,
}

impl ResultsWriter {
    /// Starts `path` (its directory is created if missing) with the header `time [s]` and one
    /// `name [unit]` per channel; `path` is replaced when the results are complete.
    pub fn create(path: &Path, channels: &[Channel]) -> Result<ResultsWriter, WriteError> {
        ResultsWriter::create_named(path, channels, Naming::Replace, Header::Units)
    }

    /// [`ResultsWriter::create`], replacing a file under `path` or not as `naming` says, with the
    /// header `header` asks for.
    pub fn create_named(
        path: &Path,
        channels: &[Channel],
        naming: Naming,
        header: Header,
    ) -> Result<ResultsWriter, WriteError> {
        let mut file = AtomicFile::create(path)?;
        let time = Channel { name: "time".into(), unit: "s", description: String::new() };
        let titles = std::iter::once(&time).chain(channels).map(|c| match header {
            Header::Units => column_title(c),
            Header::Names => c.name.clone(),
        });
        let quote = if header == Header::Names { ::csv::QuoteStyle::Always } else { ::csv::QuoteStyle::Necessary };
        let mut header = ::csv::WriterBuilder::new().quote_style(quote).from_writer(Vec::new());
        header.write_record(titles).map_err(|e| csv_error(path, e))?;
        file.write_all(&header.into_inner().map_err(|e| csv_error(path, e.into_error().into()))?)?;
        Ok(ResultsWriter {
            file: Some(file),
            naming,
            pending: ::csv::Writer::from_writer(Vec::new()),
            columns: channels.len(),
            rows: 0,
            last_time: None,
            row: Vec::with_capacity(channels.len() + 1),
            last_flush: Instant::now(),
        })
    }

    fn file(&mut self) -> &mut AtomicFile {
        self.file.as_mut().expect("rows are written before the file is finished")
    }

    /// The file the user asked for.
    pub fn path(&self) -> &Path {
        self.file.as_ref().expect("not finished").target()
    }

    /// Appends one row; `values` are in the order of the channels given to [`ResultsWriter::create`].
    pub fn write(&mut self, time: f64, values: &[f64]) -> Result<(), WriteError> {
        if values.len() != self.columns {
            let message = format!("a row of {} values under a header of {} channels", values.len(), self.columns);
            return Err(WriteError {
                path: self.path().to_path_buf(),
                source: std::io::Error::new(std::io::ErrorKind::InvalidInput, message),
            });
        }
        self.row.clear();
        self.row.push(time);
        self.row.extend_from_slice(values);
        // csv serialises f64 with ryu: the shortest text that parses back to the same value. The row
        // goes to memory whole, and memory to the file in whole rows.
        let file = self.file.as_ref().expect("rows are written before the file is finished");
        self.pending.serialize(&self.row).map_err(|e| csv_error(file.target(), e))?;
        self.rows += 1;
        self.last_time = Some(time);
        if self.last_flush.elapsed() >= FLUSH_EVERY || self.pending.get_ref().len() >= FLUSH_BYTES {
            self.flush()?;
        }
        Ok(())
    }

    /// Writes the rows held in memory to the file.
    fn flush(&mut self) -> Result<(), WriteError> {
        let pending = std::mem::replace(&mut self.pending, ::csv::Writer::from_writer(Vec::new()));
        let path = self.path().to_path_buf();
        let rows = pending.into_inner().map_err(|e| csv_error(&path, e.into_error().into()))?;
        self.file().write_all(&rows)?;
        self.last_flush = Instant::now();
        Ok(())
    }

    /// Rows written so far.
    pub fn rows(&self) -> usize {
        self.rows
    }

    /// Time [s] of the last row written (None before any).
    pub fn last_time(&self) -> Option<f64> {
        self.last_time
    }

    /// Closes the complete file under its final name, which it returns: the target, or with
    /// [`Naming::New`] the first free name. A partial file an earlier run left for it goes.
    pub fn finish(mut self) -> Result<PathBuf, WriteError> {
        self.flush()?;
        let file = self.file.take().expect("finished once");
        let target = file.target().to_path_buf();
        let stream = file.is_stream();
        let path = place(file, &target, self.naming)?;
        if !stream {
            let _ = std::fs::remove_file(partial_path(&path));
        }
        Ok(path)
    }

    /// Closes the rows written so far as `<name>.partial.csv`, ending with the line
    /// `# partial: rows to t = … s; <why>`, and returns its path (a stream gets the line, and stays
    /// what it is). The file under the final name, if any, is left as it was.
    pub fn keep_partial(mut self, why: &str) -> Result<PathBuf, WriteError> {
        self.keep(why)
    }

    fn keep(&mut self, why: &str) -> Result<PathBuf, WriteError> {
        self.flush()?;
        let until = self.last_time.map_or("no rows".into(), |t| format!("rows to t = {t} s"));
        let line = format!("# partial: {until}; {}\n", why.replace(['\n', '\r'], "; "));
        self.file().write_all(line.as_bytes())?;
        let file = self.file.take().expect("kept once");
        if file.is_stream() {
            return file.commit();
        }
        let partial = partial_path(file.target());
        place(file, &partial, self.naming)
    }
}

impl Drop for ResultsWriter {
    /// Unfinished (an error was passed on): rows written are kept as partial, none leave nothing.
    fn drop(&mut self) {
        if self.file.is_some() && self.rows > 0 {
            let _ = self.keep("the run stopped on an error before its end");
        }
    }
}

/// Gives `file` the name `path`: replacing a file there, or with [`Naming::New`] the first free name
/// of `path`, `<path>-2`, ….
fn place(file: AtomicFile, path: &Path, naming: Naming) -> Result<PathBuf, WriteError> {
    match naming {
        Naming::Replace => file.keep_as(path),
        Naming::New => {
            let candidates =
                std::iter::once(path.to_path_buf()).chain((2..=NEW_NAMES).map(|n| with_suffix(path, &format!("-{n}"))));
            file.commit_new(candidates)?.ok_or_else(|| WriteError {
                path: path.to_path_buf(),
                source: std::io::Error::new(
                    std::io::ErrorKind::AlreadyExists,
                    format!("it and {} numbered alternatives exist: give --out FILE to replace one", NEW_NAMES - 1),
                ),
            })
        }
    }
}

/// Writes rows of text cells as one CSV table (the directory is created if missing), whole.
pub fn write_table(path: &Path, rows: &[Vec<String>]) -> Result<(), WriteError> {
    let mut w = ::csv::Writer::from_writer(Vec::new());
    for row in rows {
        w.write_record(row).map_err(|e| csv_error(path, e))?;
    }
    super::atomic::write_file(path, &w.into_inner().map_err(|e| csv_error(path, e.into_error().into()))?)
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
        assert!(!path.exists(), "rows go to a temporary file until finish");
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
        assert_eq!(std::fs::read_dir(dir.join("sub")).unwrap().count(), 1, "the temporary file is gone");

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
        assert_eq!(std::fs::read_dir(&dir).unwrap().count(), 1, "no temporary file");
        std::fs::remove_dir_all(dir).unwrap();
    }

    #[test]
    fn wrong_row_length_is_an_error_naming_the_file() {
        let dir = temp_dir("length");
        let path = dir.join("run.csv");
        let mut w = ResultsWriter::create(&path, &[input_channel()]).unwrap();
        let e = w.write(0.0, &[1.0, 2.0]).unwrap_err().to_string();
        assert!(e.contains("run.csv:") && e.contains("2 values") && e.contains("1 channels"), "{e}");
        std::fs::remove_dir_all(dir).unwrap();
    }

    /// A run that stops keeps its rows beside the complete result of an earlier run, marked as
    /// partial: the failed run replaced the complete file with its fragment, unmarked.
    #[test]
    fn a_stopped_run_keeps_its_rows_as_partial_and_the_complete_file_stays() {
        let dir = temp_dir("partial");
        let path = dir.join("k.csv");
        let mut w = ResultsWriter::create(&path, &[input_channel()]).unwrap();
        w.write(0.0, &[1.0]).unwrap();
        w.finish().unwrap();
        let complete = std::fs::read_to_string(&path).unwrap();
        let mut w = ResultsWriter::create(&path, &[input_channel()]).unwrap();
        w.write(0.0, &[2.0]).unwrap();
        w.write(0.5, &[3.0]).unwrap();
        let kept = w.keep_partial("solver failed at t = 0.5 s:\ndensity blow-up").unwrap();
        assert_eq!(kept, dir.join("k.partial.csv"));
        assert_eq!(std::fs::read_to_string(&path).unwrap(), complete, "the complete file is untouched");
        assert_eq!(
            std::fs::read_to_string(&kept).unwrap(),
            "time [s],a_x [m/s2]\n0.0,2.0\n0.5,3.0\n# partial: rows to t = 0.5 s; solver failed at t = 0.5 s:; density blow-up\n"
        );
        // Dropped after an error: the rows are kept all the same; a success clears the partial file.
        let mut w = ResultsWriter::create(&path, &[input_channel()]).unwrap();
        w.write(0.0, &[4.0]).unwrap();
        drop(w);
        assert!(
            std::fs::read_to_string(&kept)
                .unwrap()
                .ends_with("# partial: rows to t = 0 s; the run stopped on an error before its end\n")
        );
        let w = ResultsWriter::create(&path, &[input_channel()]).unwrap();
        drop(w);
        ResultsWriter::create(&path, &[input_channel()]).unwrap().finish().unwrap();
        assert_eq!(
            std::fs::read_dir(&dir).unwrap().count(),
            1,
            "only k.csv: {:?}",
            std::fs::read_dir(&dir).unwrap().collect::<Vec<_>>()
        );
        std::fs::remove_dir_all(dir).unwrap();
    }

    /// Rows reach the file whole: what is on disk at any moment ends with a newline.
    #[test]
    fn rows_reach_the_file_whole() {
        let dir = temp_dir("whole");
        let path = dir.join("w.csv");
        let mut w = ResultsWriter::create(&path, &tank_channels(0)).unwrap();
        let values = vec![1.0 / 3.0; tank_channels(0).len()];
        let temp = std::fs::read_dir(&dir).unwrap().next().unwrap().unwrap().path();
        for k in 0..40_000 {
            w.write(k as f64, &values).unwrap();
            if k % 5000 == 0 {
                let bytes = std::fs::read(&temp).unwrap();
                assert_eq!(bytes.last(), Some(&b'\n'), "after row {k}");
            }
        }
        w.finish().unwrap();
        std::fs::remove_dir_all(dir).unwrap();
    }

    #[test]
    fn a_new_name_leaves_the_existing_file() {
        let dir = temp_dir("naming");
        let path = dir.join("r.csv");
        std::fs::write(&path, "mine").unwrap();
        let w = ResultsWriter::create_named(&path, &[input_channel()], Naming::New, Header::Units).unwrap();
        assert_eq!(w.finish().unwrap(), dir.join("r-2.csv"));
        assert_eq!(std::fs::read_to_string(&path).unwrap(), "mine");
        std::fs::remove_dir_all(dir).unwrap();
    }
}
