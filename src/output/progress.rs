//! The progress of a long run on stderr, for `slosh run`, `slosh cosim` (simulated time) and
//! `slosh sweep` (cases): on a terminal a bar with the speed and the ETA; elsewhere (a log file, CI,
//! a batch job) a line each time the run passes a tenth of its length, or 30 s after the last line,
//! whichever comes first. Off when asked (`--quiet`).

use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use std::io::IsTerminal;
use std::sync::Mutex;
use std::time::{Duration, Instant};

/// The longest wait between two progress lines off a terminal.
const LINE_INTERVAL: Duration = Duration::from_secs(30);

/// Progress of a run from nothing to a known total: simulated seconds, or cases.
pub struct Progress {
    /// Drawn on a terminal; hidden elsewhere, where it still counts (the cases done).
    bar: ProgressBar,
    /// Off a terminal: when the progress lines are due.
    lines: Option<Mutex<Lines>>,
    start: Instant,
    total: f64,
    unit: Unit,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Unit {
    /// Simulated seconds.
    Seconds,
    Cases,
}

/// The bar of a simulation counts simulated milliseconds.
const TICKS_PER_SECOND: f64 = 1000.0;

impl Progress {
    /// The progress of a simulation of `duration` simulated seconds; shown only if `show`.
    pub fn new(duration: f64, show: bool) -> Progress {
        let ticks = (duration * TICKS_PER_SECOND).ceil() as u64;
        Progress::with(Unit::Seconds, duration, ticks, "[{elapsed_precise}] {bar:36.cyan/blue} {msg}  ETA {eta}", show)
    }

    /// The progress of a sweep of `count` cases; shown only if `show`.
    pub fn cases(count: usize, show: bool) -> Progress {
        let template = "[{elapsed_precise}] {bar:36.cyan/blue} {pos}/{len} cases  ETA {eta}  {msg}";
        Progress::with(Unit::Cases, count as f64, count as u64, template, show)
    }

    fn with(unit: Unit, total: f64, ticks: u64, template: &str, show: bool) -> Progress {
        let terminal = std::io::stderr().is_terminal();
        let target = if show && terminal { ProgressDrawTarget::stderr() } else { ProgressDrawTarget::hidden() };
        let bar = ProgressBar::with_draw_target(Some(ticks), target);
        bar.set_style(ProgressStyle::with_template(template).expect("the template is valid").progress_chars("=> "));
        let start = Instant::now();
        let lines = (show && !terminal).then(|| Mutex::new(Lines::new(start)));
        Progress { bar, lines, start, total, unit }
    }

    /// Reports that the simulation has reached `time` [s] of its duration.
    pub fn set(&self, time: f64) {
        self.bar.set_position((time * TICKS_PER_SECOND) as u64);
        self.bar.set_message(format!(
            "t = {time:.3} / {:.3} s, {:.3}× real time",
            self.total,
            real_time_factor(time, self.start.elapsed().as_secs_f64())
        ));
        self.line(time);
    }

    /// Reports that one more case of the sweep has finished, the one named `key`.
    pub fn case_done(&self, key: &str) {
        self.bar.inc(1);
        self.bar.set_message(key.to_string());
        self.line(self.bar.position() as f64);
    }

    /// Prints the progress line for `done` of the total, if one is due.
    fn line(&self, done: f64) {
        let Some(lines) = &self.lines else { return };
        let fraction = done / self.total;
        // A poisoned lock only means another thread panicked while printing: the counts still hold.
        let mut lines = lines.lock().unwrap_or_else(|e| e.into_inner());
        if lines.due(fraction, Instant::now()) {
            eprintln!("{}", self.describe(done, self.start.elapsed()));
        }
    }

    /// The progress line: how far, how fast, how long still to go.
    fn describe(&self, done: f64, elapsed: Duration) -> String {
        let fraction = done / self.total;
        let wall = elapsed.as_secs_f64();
        // Nothing done yet (a line 30 s into a first step): no rate to go by.
        let eta = if fraction > 0.0 { span(wall * (1.0 - fraction) / fraction) } else { "unknown".into() };
        let percent = 100.0 * fraction;
        match self.unit {
            Unit::Seconds => format!(
                "t = {done:.2} / {:.2} s ({percent:.0} %), {:.2}× real time, ETA {eta}",
                self.total,
                real_time_factor(done, wall)
            ),
            Unit::Cases => format!("{done} / {} cases ({percent:.0} %), ETA {eta}", self.total),
        }
    }

    /// Removes the bar (the command prints its own summary).
    pub fn finish(&self) {
        self.bar.finish_and_clear();
    }
}

/// When the next progress line is due off a terminal.
#[derive(Debug)]
struct Lines {
    /// The next tenth of the run whose passing gets a line.
    next_tenth: f64,
    /// When the last line was printed (or the run began).
    last: Instant,
}

impl Lines {
    fn new(start: Instant) -> Lines {
        Lines { next_tenth: 1.0, last: start }
    }

    /// Whether a line is due at `fraction` of the run, `now`; if so, the next one is counted from
    /// here. None at the end: the command's summary says it.
    fn due(&mut self, fraction: f64, now: Instant) -> bool {
        // Within rounding of a tenth is at it (t = 0.3 s of 3 s is 0.0999… of the run).
        let tenths = (10.0 * fraction + 1e-9).floor();
        let due = fraction < 1.0 && (tenths >= self.next_tenth || now - self.last >= LINE_INTERVAL);
        if due {
            self.next_tenth = tenths + 1.0;
            self.last = now;
        }
        due
    }
}

/// A span of wall time for people: `42 s`, `3 min 05 s`, `2 h 07 min`.
fn span(seconds: f64) -> String {
    let s = seconds.round() as u64;
    match s {
        0..60 => format!("{s} s"),
        60..3600 => format!("{} min {:02} s", s / 60, s % 60),
        _ => format!("{} h {:02} min", s / 3600, s % 3600 / 60),
    }
}

/// Simulated seconds per wall-clock second (> 1: faster than real time).
pub fn real_time_factor(simulated: f64, wall: f64) -> f64 {
    if wall > 0.0 { simulated / wall } else { f64::INFINITY }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_line_is_due_at_every_tenth_and_after_30_s_without_one() {
        let start = Instant::now();
        let mut lines = Lines::new(start);
        let at = |s: u64| start + Duration::from_secs(s);
        let due: Vec<bool> = [0.0, 0.05, 0.1, 0.15, 0.35, 0.38].iter().map(|&f| lines.due(f, at(1))).collect();
        assert_eq!(due, [false, false, true, false, true, false]);
        // A slow run: nothing new passed, but 30 s since the last line.
        assert!(!lines.due(0.39, at(30)));
        assert!(lines.due(0.39, at(31)));
        assert!(!lines.due(0.395, at(40)));
        // The end gets none: the command's summary follows.
        assert!(!lines.due(1.0, at(100)));
    }

    #[test]
    fn the_lines_say_how_far_how_fast_and_how_long_still() {
        let run = Progress::new(40.0, false);
        assert_eq!(
            run.describe(10.0, Duration::from_secs(20)),
            "t = 10.00 / 40.00 s (25 %), 0.50× real time, ETA 1 min 00 s"
        );
        let sweep = Progress::cases(63, false);
        assert_eq!(sweep.describe(21.0, Duration::from_secs(10)), "21 / 63 cases (33 %), ETA 20 s");
        assert_eq!(span(7384.0), "2 h 03 min");
        assert!(sweep.describe(0.0, Duration::from_secs(31)).ends_with("(0 %), ETA unknown"));
    }
}
