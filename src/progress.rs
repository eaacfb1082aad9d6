//! Progress of a multi-case run: an indicatif bar on a terminal, plain lines otherwise.
//!
//! Result lines go to stdout in both cases (through the bar, so they do not tear it); the
//! bar itself draws on stderr and only when stderr is a terminal.

use std::io::{IsTerminal as _, Write as _};

use indicatif::{ProgressBar, ProgressStyle};

/// Reports progress over `total` cases.
#[derive(Debug)]
pub struct Progress {
    bar: Option<ProgressBar>,
    total: usize,
    done: usize,
}

impl Progress {
    /// A bar when stderr is a terminal, plain lines otherwise.
    pub fn new(total: usize) -> Self {
        Self::with_bar(total, std::io::stderr().is_terminal())
    }

    /// As [`Progress::new`] with the choice made by the caller.
    pub fn with_bar(total: usize, bar: bool) -> Self {
        let bar = bar.then(|| {
            let b = ProgressBar::new(total as u64);
            if let Ok(style) =
                ProgressStyle::with_template("{elapsed_precise} [{bar:30}] {pos}/{len} {msg}")
            {
                b.set_style(style.progress_chars("=> "));
            }
            // a plan takes seconds to minutes: keep the clock moving
            b.enable_steady_tick(std::time::Duration::from_millis(250));
            b
        });
        Self {
            bar,
            total,
            done: 0,
        }
    }

    /// The case being worked on and what is being done to it.
    pub fn stage(&self, case: &str, stage: impl std::fmt::Display) {
        match &self.bar {
            Some(b) => b.set_message(format!("{case}: {stage}")),
            None => self.line(&format!(
                "[{}/{}] {case}: {stage}",
                (self.done + 1).min(self.total),
                self.total
            )),
        }
    }

    /// A line of results on stdout.
    pub fn line(&self, text: &str) {
        match &self.bar {
            Some(b) => b.println(text),
            None => {
                let mut out = std::io::stdout().lock();
                let _ = writeln!(out, "{text}");
                let _ = out.flush();
            }
        }
    }

    /// One case finished.
    pub fn inc(&mut self) {
        self.done += 1;
        if let Some(b) = &self.bar {
            b.inc(1);
        }
    }

    /// All done: the bar is removed.
    pub fn finish(&self) {
        if let Some(b) = &self.bar {
            b.finish_and_clear();
        }
    }
}
