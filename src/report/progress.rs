//! Progress of long commands (`train`, `tune`, `eval`, `vision-eval`). On a terminal an
//! indicatif bar; otherwise (stderr redirected to a file: nohup, a Slurm log, CI) a plain
//! line at most every [`PLAIN_EVERY`] (and whenever the caller asks, e.g. at each training
//! episode's end): item count, success so far, the caller's rates, elapsed, ETA.

use std::io::IsTerminal;
use std::sync::Mutex;
use std::time::{Duration, Instant};

/// Least time between two plain progress lines.
pub const PLAIN_EVERY: Duration = Duration::from_secs(10);

/// How progress is shown.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Style {
    /// An indicatif bar (stderr is a terminal).
    Bar,
    /// Plain lines on stderr.
    Plain,
    /// Nothing (tests, nested runs).
    Hidden,
}

impl Style {
    /// Bar on a terminal, plain lines otherwise.
    pub fn for_stderr() -> Self {
        if std::io::stderr().is_terminal() {
            Style::Bar
        } else {
            Style::Plain
        }
    }
}

#[derive(Debug)]
struct Counts {
    pos: u64,
    done: u64,
    /// Items with a success verdict, and how many succeeded.
    judged: u64,
    successes: u64,
    msg: String,
    last_line: Option<Instant>,
    /// Items finished since the last plain line.
    unreported: bool,
}

/// A progress report over `total` items (episodes, candidates, samples).
pub struct Progress {
    verb: String,
    unit: &'static str,
    total: u64,
    style: Style,
    bar: Option<indicatif::ProgressBar>,
    start: Instant,
    counts: Mutex<Counts>,
}

/// `1h02m03s`, `4m05s` or `12s`.
pub fn hms(secs: f64) -> String {
    let s = secs.max(0.0).round() as u64;
    match (s / 3600, s / 60 % 60, s % 60) {
        (0, 0, s) => format!("{s}s"),
        (0, m, s) => format!("{m}m{s:02}s"),
        (h, m, s) => format!("{h}h{m:02}m{s:02}s"),
    }
}

impl Progress {
    /// Progress of `verb` over `total` `unit`s, shown as `style`.
    pub fn new(verb: &str, unit: &'static str, total: u64, style: Style) -> Self {
        let bar = (style == Style::Bar).then(|| {
            let bar = indicatif::ProgressBar::new(total);
            bar.set_style(
                indicatif::ProgressStyle::with_template(&format!(
                    "{{spinner}} {verb} [{{bar:25}}] {{pos}}/{{len}} {unit} ({{elapsed}}, eta {{eta}}) {{msg}}"
                ))
                .expect("static template")
                .progress_chars("=> "),
            );
            bar
        });
        Self {
            verb: verb.to_string(),
            unit,
            total,
            style,
            bar,
            start: Instant::now(),
            counts: Mutex::new(Counts {
                pos: 0,
                done: 0,
                judged: 0,
                successes: 0,
                msg: String::new(),
                last_line: None,
                unreported: false,
            }),
        }
    }

    /// On stderr: a bar on a terminal, plain lines otherwise.
    pub fn stderr(verb: &str, unit: &'static str, total: u64) -> Self {
        Self::new(verb, unit, total, Style::for_stderr())
    }

    fn counts(&self) -> std::sync::MutexGuard<'_, Counts> {
        self.counts.lock().unwrap_or_else(|e| e.into_inner())
    }

    /// Items already done before this process (a resumed run): counted in the position, not
    /// in the rate.
    pub fn set_position(&self, pos: u64) {
        self.counts().pos = pos;
        if let Some(b) = &self.bar {
            b.set_position(pos);
        }
    }

    /// The caller's part of the line (current path, rates, losses).
    pub fn set_message(&self, msg: String) {
        if let Some(b) = &self.bar {
            b.set_message(msg.clone());
        }
        self.counts().msg = msg;
    }

    /// One item finished (`success`: `None` where items have no success).
    pub fn item_done(&self, success: Option<bool>) {
        self.count(success);
        self.maybe_line(false);
    }

    /// One item finished, and a plain line for it now (a training episode's end).
    pub fn item_done_with_line(&self, success: Option<bool>) {
        self.count(success);
        self.maybe_line(true);
    }

    fn count(&self, success: Option<bool>) {
        {
            let mut c = self.counts();
            c.pos += 1;
            c.done += 1;
            c.judged += u64::from(success.is_some());
            c.successes += u64::from(success == Some(true));
        }
        self.counts().unreported = true;
        if let Some(b) = &self.bar {
            b.inc(1);
        }
    }

    fn maybe_line(&self, force: bool) {
        if self.style != Style::Plain {
            return;
        }
        let mut c = self.counts();
        let due = c.last_line.is_none_or(|t| t.elapsed() >= PLAIN_EVERY);
        if !(force || due) {
            return;
        }
        c.last_line = Some(Instant::now());
        c.unreported = false;
        eprintln!("{}", self.plain_line(&c));
    }

    fn plain_line(&self, c: &Counts) -> String {
        let elapsed = self.start.elapsed().as_secs_f64();
        let mut line = format!("{} {}/{} {}", self.verb, c.pos, self.total, self.unit);
        if c.judged > 0 {
            line += &format!(
                " | success {}/{} ({:.0}%)",
                c.successes,
                c.judged,
                100.0 * c.successes as f64 / c.judged as f64
            );
        }
        if !c.msg.is_empty() {
            line += &format!(" | {}", c.msg);
        }
        let eta = if c.done > 0 && c.pos < self.total {
            hms(elapsed / c.done as f64 * (self.total - c.pos) as f64)
        } else {
            "-".into()
        };
        line + &format!(" | elapsed {} | eta {eta}", hms(elapsed))
    }

    /// The run is over: clear the bar (a plain final line says where it ended).
    pub fn finish(&self) {
        if let Some(b) = &self.bar {
            b.finish_and_clear();
        }
        if self.counts().unreported {
            self.maybe_line(true);
        }
    }

    /// The run was cut (Ctrl-C): leave the bar where it stopped.
    pub fn abandon(&self) {
        if let Some(b) = &self.bar {
            b.abandon();
        }
        if self.counts().unreported {
            self.maybe_line(true);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn plain_lines_carry_counts_success_and_eta() {
        let p = Progress::new("eval", "episodes", 4, Style::Hidden);
        p.item_done(Some(true));
        p.item_done(Some(false));
        p.set_message("path4".into());
        let line = p.plain_line(&p.counts());
        assert!(
            line.starts_with("eval 2/4 episodes | success 1/2 (50%) | path4"),
            "{line}"
        );
        assert!(
            line.contains("elapsed ") && line.contains("| eta "),
            "{line}"
        );
    }

    #[test]
    fn durations_read_as_hours_minutes_seconds() {
        assert_eq!(hms(5.2), "5s");
        assert_eq!(hms(65.0), "1m05s");
        assert_eq!(hms(3723.0), "1h02m03s");
    }
}
