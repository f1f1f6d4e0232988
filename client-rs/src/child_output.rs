//! The output of a child process, read to its end by one thread per stream (so that the
//! child never blocks on a full pipe): its standard error shown as if inherited, the first
//! and the last lines kept for error messages, the service's ready line noted.

use std::collections::VecDeque;
use std::io::{BufRead, BufReader, Read};
use std::sync::{Arc, Condvar, Mutex, MutexGuard, PoisonError};
use std::time::Duration;

/// Lines kept from the start of the output (where an error message stands, before any
/// backtrace).
const HEAD_LINES: usize = 20;
/// Lines kept from the end of the output.
const TAIL_LINES: usize = 40;
/// The start of the line the service prints once it is set up.
const READY_PREFIX: &str = "cik-service: ready";

/// Which of the child's streams a reader reads.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Stream {
    /// Kept (its ready line noted), not shown.
    Stdout,
    /// Shown on our standard error, as if inherited, and kept.
    Stderr,
}

/// What the child wrote, as far as it is kept.
#[derive(Debug, Default)]
pub(crate) struct Output {
    state: Mutex<OutputState>,
    changed: Condvar,
}

#[derive(Debug)]
struct OutputState {
    ready_line: Option<String>,
    head: Vec<String>,
    /// Lines neither in `head` nor in `tail`.
    skipped: usize,
    tail: VecDeque<String>,
    stdout_open: bool,
    stderr_open: bool,
}

impl Default for OutputState {
    fn default() -> Self {
        Self {
            ready_line: None,
            head: Vec::with_capacity(HEAD_LINES),
            skipped: 0,
            tail: VecDeque::with_capacity(TAIL_LINES),
            stdout_open: true,
            stderr_open: true,
        }
    }
}

impl Output {
    fn lock(&self) -> MutexGuard<'_, OutputState> {
        self.state.lock().unwrap_or_else(PoisonError::into_inner)
    }

    fn push(&self, stream: Stream, line: String) {
        let mut s = self.lock();
        if stream == Stream::Stdout && s.ready_line.is_none() && line.starts_with(READY_PREFIX) {
            s.ready_line = Some(line.clone());
        }
        if s.head.len() < HEAD_LINES {
            s.head.push(line);
        } else {
            if s.tail.len() == TAIL_LINES {
                s.tail.pop_front();
                s.skipped += 1;
            }
            s.tail.push_back(line);
        }
        self.changed.notify_all();
    }

    fn close(&self, stream: Stream) {
        let mut s = self.lock();
        match stream {
            Stream::Stdout => s.stdout_open = false,
            Stream::Stderr => s.stderr_open = false,
        }
        self.changed.notify_all();
    }

    /// The ready line, waiting (at most `limit`) while standard output is open without it.
    pub(crate) fn ready_line(&self, limit: Duration) -> Option<String> {
        let state = self.lock();
        let (state, _) = self
            .changed
            .wait_timeout_while(state, limit, |s| s.ready_line.is_none() && s.stdout_open)
            .unwrap_or_else(PoisonError::into_inner);
        state.ready_line.clone()
    }

    /// Waits (at most `limit`) until both streams have ended.
    pub(crate) fn wait_closed(&self, limit: Duration) {
        let state = self.lock();
        let _ = self
            .changed
            .wait_timeout_while(state, limit, |s| s.stdout_open || s.stderr_open);
    }

    /// The kept lines in order, with a note of the lines left out between head and tail.
    pub(crate) fn text(&self) -> String {
        let s = self.lock();
        let gap = (s.skipped > 0).then(|| format!("[... {} lines ...]", s.skipped));
        let lines: Vec<&str> = s
            .head
            .iter()
            .map(String::as_str)
            .chain(gap.as_deref())
            .chain(s.tail.iter().map(String::as_str))
            .collect();
        lines.join("\n")
    }
}

/// Reads `stream` to its end on a thread of its own, so that the child never blocks on a
/// full pipe.
pub(crate) fn read(
    pipe: impl Read + Send + 'static,
    stream: Stream,
    output: &Arc<Output>,
) -> std::io::Result<std::thread::JoinHandle<()>> {
    let output = Arc::clone(output);
    std::thread::Builder::new()
        .name("cik-service-output".into())
        .spawn(move || {
            for line in BufReader::new(pipe).split(b'\n').map_while(Result::ok) {
                let line = String::from_utf8_lossy(&line).into_owned();
                if stream == Stream::Stderr {
                    // Through the macro, so that a test harness captures it with the test's
                    // own output.
                    eprintln!("{line}");
                }
                output.push(stream, line);
            }
            output.close(stream);
        })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_first_and_the_last_lines_are_kept() {
        let out = Output::default();
        for k in 0..100 {
            out.push(Stream::Stderr, format!("line {k}"));
        }
        out.push(Stream::Stdout, "cik-service: ready: x".into());
        let text = out.text();
        let lines: Vec<&str> = text.lines().collect();
        assert_eq!(lines.len(), HEAD_LINES + 1 + TAIL_LINES);
        assert_eq!(lines[0], "line 0");
        assert_eq!(lines[HEAD_LINES], "[... 41 lines ...]");
        assert_eq!(lines.last(), Some(&"cik-service: ready: x"));
        assert_eq!(
            out.ready_line(Duration::ZERO).as_deref(),
            Some("cik-service: ready: x")
        );
    }
}
