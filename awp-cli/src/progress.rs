//! Progress bars on stderr, only when it is a terminal.

use std::io::IsTerminal;

use indicatif::{ProgressBar, ProgressStyle};

/// Steps of a simulation's bar.
const SIMULATION_STEPS: u64 = 1000;

fn bar(len: u64, template: &str) -> Option<ProgressBar> {
    if !std::io::stderr().is_terminal() {
        return None;
    }
    let bar = ProgressBar::new(len);
    bar.set_style(
        ProgressStyle::with_template(template)
            .unwrap_or_else(|_| ProgressStyle::default_bar())
            .progress_chars("=> "),
    );
    Some(bar)
}

/// A simulation's progress up to `t_end` (s).
pub struct SimulationProgress {
    bar: Option<ProgressBar>,
    t_end: f64,
}

impl SimulationProgress {
    pub fn new(t_end: f64) -> SimulationProgress {
        let bar = bar(
            SIMULATION_STEPS,
            "{spinner} simulating [{bar:40}] t = {msg} s ({eta} left)",
        );
        if let Some(b) = &bar {
            b.set_message(format!("0 / {t_end}"));
        }
        SimulationProgress { bar, t_end }
    }

    /// The simulation has reached time `t` (s).
    pub fn at(&self, t: f64) {
        if let Some(b) = &self.bar {
            b.set_position(((t / self.t_end) * SIMULATION_STEPS as f64) as u64);
            b.set_message(format!("{t:.3} / {}", self.t_end));
        }
    }

    pub fn finish(&self) {
        if let Some(b) = &self.bar {
            b.finish_and_clear();
        }
    }
}

/// A sweep's progress over `cases` cases.
pub struct SweepProgress(Option<ProgressBar>);

impl SweepProgress {
    pub fn new(cases: usize) -> SweepProgress {
        SweepProgress(bar(
            cases as u64,
            "{spinner} sweep [{bar:40}] {pos}/{len} cases, {per_sec}, ETA {eta}",
        ))
    }

    /// One more case is done.
    pub fn case_done(&self) {
        if let Some(b) = &self.0 {
            b.inc(1);
        }
    }

    pub fn finish(&self) {
        if let Some(b) = &self.0 {
            b.finish_and_clear();
        }
    }
}
