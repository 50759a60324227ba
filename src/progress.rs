//! Progress of the long commands (mission, sweep, Monte Carlo, verify) on stderr.
//!
//! On a terminal: an `indicatif` bar with the count, the rate and the ETA. Otherwise (CI logs,
//! pipes): a plain line, without `\r`, at most every [`PLAIN_INTERVAL`], and one at the end.
//! The count only grows ([`Progress::set`] ignores a smaller value), so a counter fed by
//! several worker threads stays monotonic. [`Progress::finish`] prints "done" and brings the
//! bar to 100 %; [`Progress::abandon`] ends it without claiming success.

use std::io::IsTerminal;
use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::Mutex;
use std::time::{Duration, Instant};

use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};

/// How often the plain (non-terminal) form prints a line.
pub const PLAIN_INTERVAL: Duration = Duration::from_secs(5);

/// Where the progress goes.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Mode {
    /// Nothing (`--quiet`).
    Hidden,
    /// A bar redrawn in place (stderr is a terminal).
    Bar,
    /// A plain line every [`PLAIN_INTERVAL`].
    Plain,
}

impl Mode {
    /// [`Mode::Bar`] when stderr is a terminal, else [`Mode::Plain`]; [`Mode::Hidden`] when
    /// not `enabled`.
    pub fn detect(enabled: bool) -> Mode {
        if !enabled {
            Mode::Hidden
        } else if std::io::stderr().is_terminal() {
            Mode::Bar
        } else {
            Mode::Plain
        }
    }
}

/// A progress counter of `total` items of `unit` ("runs", "members", "s simulated").
pub struct Progress {
    label: String,
    unit: String,
    total: u64,
    done: AtomicU64,
    started: Instant,
    mode: Mode,
    bar: Option<ProgressBar>,
    last_plain: Mutex<Instant>,
}

impl Progress {
    /// A counter at 0 of `total`, shown as `mode` says.
    pub fn new(label: &str, total: u64, unit: &str, mode: Mode) -> Progress {
        let bar = (mode == Mode::Bar).then(|| {
            let b = ProgressBar::with_draw_target(Some(total), ProgressDrawTarget::stderr());
            let style = ProgressStyle::with_template(&format!(
                "{{prefix}}: [{{bar:30}}] {{pos}}/{{len}} {unit} ({{per_sec}}, ETA {{eta}})"
            ))
            .unwrap_or_else(|_| ProgressStyle::default_bar())
            .progress_chars("=> ");
            b.set_style(style);
            b.set_prefix(label.to_string());
            b.enable_steady_tick(Duration::from_millis(200));
            b
        });
        Progress {
            label: label.into(),
            unit: unit.into(),
            total,
            done: AtomicU64::new(0),
            started: Instant::now(),
            mode,
            bar,
            last_plain: Mutex::new(Instant::now()),
        }
    }

    /// The count so far.
    pub fn position(&self) -> u64 {
        self.done.load(Ordering::Relaxed)
    }

    /// Sets the count to `done` if that is more than before (never backwards).
    pub fn set(&self, done: u64) {
        let done = done.min(self.total);
        let before = self.done.fetch_max(done, Ordering::Relaxed);
        if done > before {
            self.show(done);
        }
    }

    /// Adds `n` to the count.
    pub fn inc(&self, n: u64) {
        let done = (self.done.fetch_add(n, Ordering::Relaxed) + n).min(self.total);
        self.show(done);
    }

    fn show(&self, done: u64) {
        match self.mode {
            Mode::Hidden => {}
            Mode::Bar => {
                if let Some(b) = &self.bar {
                    // indicatif's position may only grow with ours.
                    if done > b.position() {
                        b.set_position(done);
                    }
                }
            }
            Mode::Plain => {
                let Ok(mut last) = self.last_plain.lock() else {
                    return;
                };
                if last.elapsed() >= PLAIN_INTERVAL {
                    *last = Instant::now();
                    eprintln!("{}", self.plain_line(done));
                }
            }
        }
    }

    /// "sweep: 12/36 runs (33 %), 2.1 runs/s, ETA 11 s".
    pub fn plain_line(&self, done: u64) -> String {
        let secs = self.started.elapsed().as_secs_f64();
        let rate = if secs > 0.0 { done as f64 / secs } else { 0.0 };
        let pct = if self.total > 0 {
            100.0 * done as f64 / self.total as f64
        } else {
            100.0
        };
        let eta = if rate > 0.0 && done < self.total {
            format!(
                ", ETA {}",
                human_duration((self.total - done) as f64 / rate)
            )
        } else {
            String::new()
        };
        format!(
            "{}: {done}/{} {} ({pct:.0} %), {} {}/s{eta}",
            self.label,
            self.total,
            self.unit,
            significant(rate, 3),
            self.unit
        )
    }

    /// Brings the count to the total and prints "LABEL: done in T".
    pub fn finish(&self) {
        self.done.store(self.total, Ordering::Relaxed);
        let took = human_duration(self.started.elapsed().as_secs_f64());
        match self.mode {
            Mode::Hidden => {}
            Mode::Bar => {
                if let Some(b) = &self.bar {
                    b.set_position(self.total);
                    b.finish_and_clear();
                }
                eprintln!("{}: done in {took}", self.label);
            }
            Mode::Plain => eprintln!("{}: done in {took}", self.label),
        }
    }

    /// Ends the display where the count is, printing "LABEL: stopped at N/TOTAL UNIT: why".
    pub fn abandon(&self, why: &str) {
        let done = self.position();
        if let Some(b) = &self.bar {
            b.abandon();
        }
        if self.mode != Mode::Hidden {
            eprintln!(
                "{}: stopped at {done}/{} {}: {why}",
                self.label, self.total, self.unit
            );
        }
    }
}

impl Drop for Progress {
    fn drop(&mut self) {
        if let Some(b) = &self.bar {
            if !b.is_finished() {
                b.abandon();
            }
        }
    }
}

/// `x` with `digits` significant digits in plain notation: 2.13, 31.4, 1240.
pub fn significant(x: f64, digits: usize) -> String {
    if x == 0.0 || !x.is_finite() {
        return format!("{x}");
    }
    let mag = x.abs().log10().floor() as i32;
    let decimals = (digits as i32 - 1 - mag).max(0) as usize;
    format!("{x:.decimals$}")
}

/// "0.8 s", "42 s", "3 min 20 s", "1 h 05 min".
pub fn human_duration(secs: f64) -> String {
    if secs < 10.0 {
        format!("{secs:.1} s")
    } else if secs < 60.0 {
        format!("{secs:.0} s")
    } else if secs < 3600.0 {
        let m = (secs / 60.0).floor();
        format!("{m:.0} min {:02.0} s", (secs - 60.0 * m).floor())
    } else {
        let h = (secs / 3600.0).floor();
        format!("{h:.0} h {:02.0} min", ((secs - 3600.0 * h) / 60.0).floor())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_count_never_goes_back() {
        let p = Progress::new("t", 10, "runs", Mode::Hidden);
        p.set(5);
        p.set(3);
        assert_eq!(p.position(), 5);
        p.inc(2);
        assert_eq!(p.position(), 7);
        p.set(50);
        assert_eq!(p.position(), 10, "capped at the total");
    }

    #[test]
    fn the_plain_line_has_count_percent_rate_and_no_carriage_return() {
        let p = Progress::new("sweep", 36, "runs", Mode::Hidden);
        let l = p.plain_line(12);
        assert!(l.starts_with("sweep: 12/36 runs (33 %), "), "{l}");
        assert!(l.contains("runs/s"), "{l}");
        assert!(!l.contains('\r'));
    }

    #[test]
    fn finish_reaches_the_total() {
        let p = Progress::new("mission", 248_225, "s simulated", Mode::Hidden);
        p.set(1000);
        p.finish();
        assert_eq!(p.position(), 248_225);
    }

    #[test]
    fn numbers_in_plain_notation() {
        assert_eq!(significant(31.4410, 4), "31.44");
        assert_eq!(significant(0.0021345, 3), "0.00213");
        assert_eq!(significant(1240.2, 3), "1240");
        assert_eq!(human_duration(0.84), "0.8 s");
        assert_eq!(human_duration(200.0), "3 min 20 s");
        assert_eq!(human_duration(3900.0), "1 h 05 min");
    }
}
