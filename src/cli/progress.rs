//! Progress of long work (sweeps, transitions, constrained designs) on standard error: a live
//! bar on a terminal, and off one (a batch job's log) a line every few seconds, so that a
//! Slurm log shows how far a run has come. `--progress auto|always|never`.

use std::io::{IsTerminal, Write};
use std::sync::Mutex;
use std::sync::atomic::{AtomicU64, Ordering};
use std::time::{Duration, Instant};

use clap::{Args, ValueEnum};

/// When progress is shown.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, ValueEnum)]
pub enum ProgressMode {
    /// A bar on a terminal; off one, a line every few seconds once the work has run that long
    /// (short work prints nothing).
    #[default]
    Auto,
    /// Lines on any standard error, terminal or not: one at the start, one every few seconds,
    /// one at the end.
    Always,
    /// Nothing.
    Never,
}

/// `--progress`.
#[derive(Args, Clone, Copy, Debug, Default)]
pub struct ProgressArgs {
    /// Progress on standard error: auto (the default: a bar on a terminal, a line every 5 s
    /// off one), always (lines, terminal or not), never.
    #[arg(long, value_enum, value_name = "WHEN", default_value_t = ProgressMode::Auto, hide_default_value = true)]
    pub progress: ProgressMode,
}

/// How often a line is written off a terminal.
pub const LINE_INTERVAL: Duration = Duration::from_secs(5);

/// Lines of progress, thread-safe (a sweep counts from every worker).
struct Lines {
    what: String,
    total: Option<u64>,
    unit: &'static str,
    started: Instant,
    interval: Duration,
    /// The last line's time, and the message to show.
    state: Mutex<(Instant, String)>,
    first_and_last: bool,
    sink: Mutex<Box<dyn Write + Send>>,
}

impl Lines {
    fn line(&self, done: u64, message: &str) -> String {
        let elapsed = self.started.elapsed().as_secs_f64();
        let count = match self.total {
            Some(n) => format!("{done}/{n} {}", self.unit),
            None => format!("{done} {}", self.unit),
        };
        let message = if message.is_empty() {
            String::new()
        } else {
            format!(", {message}")
        };
        format!("{}: {count}{message}, {elapsed:.1} s elapsed", self.what)
    }

    fn write(&self, line: &str) {
        if let Ok(mut sink) = self.sink.lock() {
            let _ = writeln!(sink, "{line}").and_then(|()| sink.flush());
        }
    }

    /// Writes a line when the interval has passed since the last one.
    fn maybe(&self, done: u64) {
        let Ok(mut state) = self.state.try_lock() else {
            return;
        };
        if state.0.elapsed() >= self.interval {
            state.0 = Instant::now();
            let line = self.line(done, &state.1);
            drop(state);
            self.write(&line);
        }
    }
}

/// Progress of one piece of work: counted (`inc`) or described (`message`).
pub struct Progress {
    bar: Option<indicatif::ProgressBar>,
    lines: Option<Lines>,
    done: AtomicU64,
}

impl Progress {
    fn new(
        mode: ProgressMode,
        what: String,
        total: Option<u64>,
        unit: &'static str,
        sink: Box<dyn Write + Send>,
        terminal: bool,
        interval: Duration,
    ) -> Progress {
        let bar = (mode == ProgressMode::Auto && terminal).then(|| {
            let bar = match total {
                Some(n) => indicatif::ProgressBar::new(n),
                None => indicatif::ProgressBar::new_spinner(),
            };
            let template = match total {
                Some(_) => format!("{{prefix}} [{{bar:40}}] {{pos}}/{{len}} {unit}, {{elapsed}} elapsed, eta {{eta}}"),
                None => "{prefix}: {msg}, {elapsed}".to_string(),
            };
            if let Ok(style) = indicatif::ProgressStyle::with_template(&template) {
                bar.set_style(style.progress_chars("=> "));
            }
            bar.set_prefix(what.clone());
            bar
        });
        let lines = match (mode, terminal) {
            (ProgressMode::Never, _) | (ProgressMode::Auto, true) => None,
            (m, _) => {
                let started = Instant::now();
                let lines = Lines {
                    what,
                    total,
                    unit,
                    started,
                    interval,
                    state: Mutex::new((started, String::new())),
                    first_and_last: m == ProgressMode::Always,
                    sink: Mutex::new(sink),
                };
                if lines.first_and_last {
                    lines.write(&lines.line(0, ""));
                }
                Some(lines)
            }
        };
        Progress {
            bar,
            lines,
            done: AtomicU64::new(0),
        }
    }

    /// Progress of `total` units of work (`unit`: "cells", ...) on standard error.
    pub fn counter(mode: ProgressMode, what: String, total: u64, unit: &'static str) -> Progress {
        let terminal = std::io::stderr().is_terminal();
        Progress::new(
            mode,
            what,
            Some(total),
            unit,
            Box::new(std::io::stderr()),
            terminal,
            LINE_INTERVAL,
        )
    }

    /// Progress of work whose length is not known: its latest message.
    pub fn spinner(mode: ProgressMode, what: String, unit: &'static str) -> Progress {
        let terminal = std::io::stderr().is_terminal();
        Progress::new(
            mode,
            what,
            None,
            unit,
            Box::new(std::io::stderr()),
            terminal,
            LINE_INTERVAL,
        )
    }

    /// One more unit done.
    pub fn inc(&self) {
        let done = self.done.fetch_add(1, Ordering::Relaxed) + 1;
        if let Some(bar) = &self.bar {
            bar.inc(1);
        }
        if let Some(lines) = &self.lines {
            lines.maybe(done);
        }
    }

    /// What the work is doing now (a spinner's message; off a terminal, in the next line).
    pub fn message(&self, message: String) {
        if let Some(bar) = &self.bar {
            bar.set_message(message.clone());
            bar.tick();
        }
        if let Some(lines) = &self.lines {
            if let Ok(mut state) = lines.state.lock() {
                state.1 = message;
            }
            self.inc();
        }
    }

    /// The work is done: the bar cleared, or (`always`) a last line.
    pub fn finish(&self) {
        if let Some(bar) = &self.bar {
            bar.finish_and_clear();
        }
        if let Some(lines) = &self.lines
            && lines.first_and_last
        {
            let message = lines.state.lock().map(|s| s.1.clone()).unwrap_or_default();
            lines.write(&format!(
                "{} (done)",
                lines.line(self.done.load(Ordering::Relaxed), &message)
            ));
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::sync::Arc;

    /// A sink the test reads back.
    #[derive(Clone, Default)]
    struct Shared(Arc<Mutex<Vec<u8>>>);

    impl Write for Shared {
        fn write(&mut self, b: &[u8]) -> std::io::Result<usize> {
            self.0.lock().unwrap().extend_from_slice(b);
            Ok(b.len())
        }
        fn flush(&mut self) -> std::io::Result<()> {
            Ok(())
        }
    }

    fn text(s: &Shared) -> String {
        String::from_utf8(s.0.lock().unwrap().clone()).unwrap()
    }

    #[test]
    fn off_a_terminal_auto_writes_a_line_per_interval_and_always_brackets_the_work() {
        let sink = Shared::default();
        let p = Progress::new(
            ProgressMode::Auto,
            "sweep x".into(),
            Some(4),
            "cells",
            Box::new(sink.clone()),
            false,
            Duration::from_millis(30),
        );
        p.inc();
        assert_eq!(text(&sink), "", "no line before the interval");
        std::thread::sleep(Duration::from_millis(40));
        p.inc();
        let t = text(&sink);
        assert!(
            t.starts_with("sweep x: 2/4 cells, ") && t.ends_with(" s elapsed\n"),
            "{t}"
        );
        p.finish();
        assert_eq!(
            text(&sink).lines().count(),
            1,
            "auto writes no closing line"
        );

        let sink = Shared::default();
        let p = Progress::new(
            ProgressMode::Always,
            "transition".into(),
            None,
            "attempts",
            Box::new(sink.clone()),
            true,
            Duration::from_secs(3600),
        );
        p.message("2 step(s) infeasible".into());
        p.finish();
        let t = text(&sink);
        let lines: Vec<&str> = t.lines().collect();
        assert_eq!(lines.len(), 2, "{t}");
        assert!(lines[0].starts_with("transition: 0 attempts"), "{t}");
        assert!(
            lines[1].contains("1 attempts, 2 step(s) infeasible") && lines[1].ends_with("(done)"),
            "{t}"
        );

        let sink = Shared::default();
        let p = Progress::new(
            ProgressMode::Never,
            "x".into(),
            Some(1),
            "cells",
            Box::new(sink.clone()),
            false,
            Duration::ZERO,
        );
        p.inc();
        p.finish();
        assert_eq!(text(&sink), "");
    }
}
