//! The progress display of a run: one line per stage state change, and a live bar per running stage
//! when the output is a terminal.

use std::io::IsTerminal;
use std::time::Duration;

use indicatif::{MultiProgress, ProgressBar, ProgressDrawTarget, ProgressStyle};

#[derive(Clone)]
pub struct Console {
    multi: MultiProgress,
    live: bool,
    /// Plain lines go to stderr (when stdout carries machine output, as a JSON sweep's does).
    to_stderr: bool,
}

impl Console {
    pub fn new() -> Self {
        let live = std::io::stderr().is_terminal() && std::env::var_os("CI").is_none();
        let multi = MultiProgress::with_draw_target(if live { ProgressDrawTarget::stderr() } else { ProgressDrawTarget::hidden() });
        Console { multi, live, to_stderr: false }
    }

    /// The same display with its plain lines on stderr.
    pub fn on_stderr(self) -> Self {
        Console { to_stderr: true, ..self }
    }

    /// A line of the run's own (its summary), where this console's plain lines go.
    pub fn say(&self, text: &str) {
        if self.to_stderr {
            eprintln!("{text}");
        } else {
            println!("{text}");
        }
    }

    /// A display that shows nothing (tests).
    #[cfg(test)]
    pub fn hidden() -> Self {
        Console { multi: MultiProgress::with_draw_target(ProgressDrawTarget::hidden()), live: false, to_stderr: false }
    }

    pub fn is_live(&self) -> bool {
        self.live
    }

    /// The whole run's bar, at the top, on a terminal only (elsewhere progress is heartbeat lines).
    pub fn overall_bar(&self) -> Option<ProgressBar> {
        if !self.live {
            return None;
        }
        let bar = self.multi.insert(0, ProgressBar::new_spinner());
        bar.set_style(ProgressStyle::with_template("{msg}").unwrap());
        Some(bar)
    }

    /// Prints a line above the bars (or plainly, without a terminal).
    pub fn line(&self, text: &str) {
        if self.live {
            self.multi.println(text).ok();
        } else {
            self.say(text);
        }
    }

    /// A bar for a stage that starts running.
    pub fn stage_bar(&self, name: &str) -> ProgressBar {
        let bar = if self.live { self.multi.add(ProgressBar::new(1)) } else { ProgressBar::hidden() };
        bar.set_style(
            ProgressStyle::with_template("{prefix:.bold} [{bar:30.cyan/blue}] {pos}/{len} {msg} ({elapsed})")
                .unwrap()
                .progress_chars("=> "),
        );
        bar.set_prefix(name.to_string());
        if self.live {
            bar.enable_steady_tick(Duration::from_millis(250));
        }
        bar
    }

    pub fn remove(&self, bar: &ProgressBar) {
        bar.finish_and_clear();
        self.multi.remove(bar);
    }
}

/// A state word padded to a column, so the stage names line up.
pub fn state(word: &str, name: &str, rest: &str) -> String {
    if rest.is_empty() {
        format!("{word:<8} {name}")
    } else {
        format!("{word:<8} {name}: {rest}")
    }
}
