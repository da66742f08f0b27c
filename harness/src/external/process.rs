//! One external planner process: started in a process group of its own with piped stdin,
//! stdout and stderr; lines written to it, lines read from it within a deadline (`poll` on its
//! stdout, so that a planner that hangs cannot block the run; a reader thread drains stderr,
//! so that one that floods it cannot either); the first line of its stderr that reads as an
//! error (Node and Go print the message first, the stack after) and the last lines kept for
//! error messages; on any fault, or when dropped, its whole group killed and the planner
//! reaped. The harness is the subreaper of its planners (`PR_SET_CHILD_SUBREAPER`) and every
//! planner runs with a token in its environment, so that what a planner leaves behind outside
//! its group (a `setsid` grandchild) is found, killed, reaped and named: no process outlives
//! its run.
//! Does not: know the messages' meaning (`super::protocol`, `super::session`).

use std::collections::VecDeque;
use std::io::{BufRead, BufReader, Read, Write};
use std::os::fd::AsFd;
use std::os::unix::process::{CommandExt, ExitStatusExt};
use std::process::{Child, ChildStdin, ChildStdout, Command, ExitStatus, Stdio};
use std::sync::{Arc, Mutex};
use std::thread::JoinHandle;
use std::time::{Duration, Instant};

use nix::poll::{PollFd, PollFlags, PollTimeout, poll};
use nix::sys::signal::{Signal, killpg};
use nix::unistd::Pid;

use super::protocol::ToPlanner;
use super::spec::ExternalSpec;

/// Lines of the planner's stderr an error message ends with.
pub const STDERR_TAIL_LINES: usize = 5;
/// Longest stderr line or malformed answer quoted in a message [chars].
const QUOTE_CHARS: usize = 160;
/// How long a planner may take to exit after `end` before it is killed.
const EXIT_GRACE: Duration = Duration::from_secs(2);
/// Longest answer line a planner may write [bytes]: a `command` of seven joints is under a
/// kilobyte, a `plan` of a whole turn at the servo tick a few megabytes; a longer line is a
/// planner that floods its stdout, and fails the run as soon as it passes this.
pub const MAX_LINE_BYTES: usize = 16 << 20;

/// The environment variable that carries a planner's token (its descendants inherit it).
pub const TOKEN_VAR: &str = "CP_HARNESS_PLANNER";

static SUBREAPER: std::sync::Once = std::sync::Once::new();
static TOKENS: std::sync::atomic::AtomicU64 = std::sync::atomic::AtomicU64::new(0);

/// Whether a stderr line reads as the start of an error report: `Error: ...`, `TypeError:
/// ...`, `panic: ...`, `Traceback ...`, `thread 'main' panicked at ...`, `fatal ...`.
pub fn looks_like_error(line: &str) -> bool {
    let t = line.trim_start();
    if t.starts_with("at ") {
        return false;
    }
    let word: String = t.chars().take_while(|c| c.is_alphanumeric() || *c == '_' || *c == '.').collect();
    let rest = &t[word.len()..];
    (word.ends_with("Error") || word.ends_with("Exception")) && (rest.starts_with(':') || rest.is_empty())
        || ["panic:", "fatal", "Traceback", "FATAL"].iter().any(|p| t.starts_with(p))
        || t.contains("' panicked at ")
}

/// Processes (pid, command line) whose environment holds `token`, other than `except`.
fn processes_with(token: &str, except: u32) -> Vec<(i32, String)> {
    let needle = format!("{TOKEN_VAR}={token}");
    let Ok(dir) = std::fs::read_dir("/proc") else { return Vec::new() };
    let mut out: Vec<(i32, String)> = dir
        .flatten()
        .filter_map(|e| e.file_name().to_str()?.parse::<i32>().ok())
        .filter(|pid| *pid as u32 != except && *pid as u32 != std::process::id())
        .filter(|pid| {
            std::fs::read(format!("/proc/{pid}/environ"))
                .is_ok_and(|env| env.split(|b| *b == 0).any(|kv| kv == needle.as_bytes()))
        })
        .map(|pid| (pid, super::descendants::command_of(pid)))
        .collect();
    out.sort();
    out
}

/// How many times the planner's leftovers are looked for after a run, each look killing
/// what the one before could not see yet.
const MAX_SWEEPS: usize = 20;

/// A running planner.
#[derive(Debug)]
pub struct Process {
    name: String,
    /// This planner's token ([`TOKEN_VAR`]).
    token: String,
    /// The first stderr line that reads as an error.
    first_error: Arc<Mutex<Option<String>>>,
    /// Processes the planner left behind, named as they were killed.
    left_behind: Vec<String>,
    /// Whether they were looked for (once a run: the look reads every process's environment).
    swept: bool,
    /// The planner's own cgroup, where the kernel lets the harness make one.
    cgroup: Option<super::descendants::Cgroup>,
    command_line: String,
    child: Child,
    stdin: Option<ChildStdin>,
    stdout: ChildStdout,
    /// Bytes read from stdout and not yet returned as a line.
    pending: Vec<u8>,
    /// How much of `pending` holds no newline (searched already).
    scanned: usize,
    /// The message the last answer was to, empty before the first (a line before the next
    /// message is sent answers it twice).
    answered: String,
    stderr: Arc<Mutex<VecDeque<String>>>,
    readers: Vec<JoinHandle<()>>,
    reaped: Option<ExitStatus>,
    line: Vec<u8>,
    /// How long a message may wait for the planner to read it (its `timeout_s`).
    write_timeout: Duration,
}

/// Writes all of `bytes` to the non-blocking `stdin`, waiting in `poll` while the pipe is full,
/// for at most `timeout` in all: a planner that does not read its stdin fails its run instead
/// of holding the harness.
fn write_within(stdin: &mut ChildStdin, bytes: &[u8], timeout: Duration) -> std::io::Result<()> {
    let until = Instant::now() + timeout;
    let mut rest = bytes;
    while !rest.is_empty() {
        match stdin.write(rest) {
            Ok(0) => return Err(std::io::Error::from(std::io::ErrorKind::WriteZero)),
            Ok(n) => rest = &rest[n..],
            Err(e) if e.kind() == std::io::ErrorKind::Interrupted => {}
            Err(e) if e.kind() == std::io::ErrorKind::WouldBlock => {
                let left = until.saturating_duration_since(Instant::now());
                if super::interrupt::requested() {
                    return Err(std::io::Error::new(
                        std::io::ErrorKind::Interrupted,
                        "the harness was interrupted",
                    ));
                }
                let mut fds = [PollFd::new(stdin.as_fd(), PollFlags::POLLOUT)];
                let wait =
                    PollTimeout::try_from(left.min(super::interrupt::SLICE)).unwrap_or(PollTimeout::MAX);
                match poll(&mut fds, wait) {
                    Ok(0) if !left.is_zero() => {}
                    Ok(0) => {
                        return Err(std::io::Error::new(
                            std::io::ErrorKind::TimedOut,
                            format!(
                                "it read {} of its {} bytes within {} s (timeout_s)",
                                bytes.len() - rest.len(),
                                bytes.len(),
                                timeout.as_secs_f64()
                            ),
                        ));
                    }
                    Ok(_) | Err(nix::errno::Errno::EINTR) => {}
                    Err(e) => return Err(e.into()),
                }
            }
            Err(e) => return Err(e),
        }
    }
    Ok(())
}

/// `text` cut to 160 characters (a stderr line or a malformed answer in a message).
pub fn quote(text: &str) -> String {
    quote_within(text, QUOTE_CHARS)
}

/// A planner's own message (its `error`) as it goes into a run's row: [`quote`] at
/// [`MESSAGE_CHARS`] characters.
pub fn quote_long(text: &str) -> String {
    quote_within(text, MESSAGE_CHARS)
}

/// The most characters of a planner's own message a run's row keeps.
pub const MESSAGE_CHARS: usize = 2000;

fn quote_within(text: &str, chars: usize) -> String {
    let text = text.trim_end();
    let cut: String = text.chars().take(chars).collect();
    // Control characters (NUL, escapes, bytes that were not UTF-8 and became U+FFFD stay
    // visible as such) never reach a message, a CSV cell or a terminal as they are.
    let mut out: String = cut
        .chars()
        .map(|c| if c.is_control() { format!("\\u{{{:x}}}", c as u32) } else { c.to_string() })
        .collect();
    if text.chars().count() > chars {
        out.push_str(&format!("... ({} bytes in all)", text.len()));
    }
    out
}

fn describe(status: ExitStatus) -> String {
    match (status.code(), status.signal()) {
        (Some(code), _) => format!("exited with status {code}"),
        (None, Some(sig)) => {
            let name =
                Signal::try_from(sig).map_or_else(|_| format!("signal {sig}"), |s| s.as_str().to_string());
            format!("was killed by {name}")
        }
        _ => "ended".to_string(),
    }
}

impl Process {
    /// Starts the planner of `spec`; with `echo`, every line of its stderr is also copied to
    /// the harness's own, prefixed with the planner's name (`harness run` does this: one run is
    /// where a planner is debugged).
    ///
    /// # Errors
    /// One line naming the planner and the command when it cannot be started.
    pub fn start(spec: &ExternalSpec, echo: bool) -> Result<Self, String> {
        // Orphans of a planner's descendants come to the harness, not to init, so that they
        // can be reaped (Linux; elsewhere the token still finds them).
        SUBREAPER.call_once(|| {
            let _ = nix::sys::prctl::set_child_subreaper(true);
        });
        let token =
            format!("{}-{}", std::process::id(), TOKENS.fetch_add(1, std::sync::atomic::Ordering::Relaxed));
        let command_line = spec.command_line();
        let mut command = Command::new(&spec.command[0]);
        command
            .args(&spec.command[1..])
            .current_dir(&spec.cwd)
            .envs(&spec.env)
            .env(TOKEN_VAR, &token)
            .stdin(Stdio::piped())
            .stdout(Stdio::piped())
            .stderr(Stdio::piped())
            .process_group(0);
        let mut child = command.spawn().map_err(|e| {
            format!(
                "cannot start external planner {} (`{command_line}` in {}): {e}",
                spec.name,
                spec.cwd.display()
            )
        })?;
        let started = super::descendants::started(child.id());
        super::descendants::register(child.id(), &spec.name.to_string(), started);
        let cgroup = super::descendants::Cgroup::create(&token).filter(|c| c.adopt(child.id()));
        let stdin = child.stdin.take();
        if let Some(s) = &stdin {
            // Writes that would block wait in `poll` with the timeout (`write_within`).
            let flags = nix::fcntl::fcntl(s, nix::fcntl::FcntlArg::F_GETFL)
                .map_err(|e| format!("{command_line}: {e}"))?;
            let flags = nix::fcntl::OFlag::from_bits_retain(flags) | nix::fcntl::OFlag::O_NONBLOCK;
            nix::fcntl::fcntl(s, nix::fcntl::FcntlArg::F_SETFL(flags))
                .map_err(|e| format!("{command_line}: {e}"))?;
        }
        let stdout = child.stdout.take().expect("stdout is piped");
        let stderr_pipe = child.stderr.take().expect("stderr is piped");
        let stderr = Arc::new(Mutex::new(VecDeque::new()));
        let tail = Arc::clone(&stderr);
        let first_error = Arc::new(Mutex::new(None));
        let first = Arc::clone(&first_error);
        let prefix = spec.name.to_string();
        let err_reader = std::thread::spawn(move || {
            let reader = BufReader::new(stderr_pipe);
            for line in reader.split(b'\n') {
                let Ok(bytes) = line else { return };
                let text = String::from_utf8_lossy(&bytes).trim_end().to_string();
                if echo {
                    eprintln!("[{prefix}] {text}");
                }
                if looks_like_error(&text) {
                    first.lock().unwrap_or_else(|e| e.into_inner()).get_or_insert_with(|| quote(&text));
                }
                let mut t = tail.lock().unwrap_or_else(|e| e.into_inner());
                if t.len() == STDERR_TAIL_LINES {
                    t.pop_front();
                }
                t.push_back(quote(&text));
            }
        });
        Ok(Self {
            name: spec.name.to_string(),
            token,
            first_error,
            left_behind: Vec::new(),
            swept: false,
            cgroup,
            command_line,
            child,
            stdin,
            stdout,
            pending: Vec::new(),
            scanned: 0,
            answered: String::new(),
            stderr,
            readers: vec![err_reader],
            reaped: None,
            line: Vec::new(),
            write_timeout: Duration::from_secs_f64(spec.timeout_s),
        })
    }

    /// Writes one message line.
    ///
    /// # Errors
    /// The fault (the planner has exited or closed its stdin), as [`Process::fault`] words it.
    pub fn send(&mut self, message: &ToPlanner<'_>) -> Result<(), String> {
        let what = message.kind();
        if !self.answered.is_empty() && self.has_output() {
            let previous = std::mem::take(&mut self.answered);
            return Err(self.fault(&format!(
                "wrote a second line after answering `{previous}` (one answer a message: the protocol)"
            )));
        }
        self.line.clear();
        serde_json::to_writer(&mut self.line, message).expect("messages serialise");
        self.line.push(b'\n');
        let written = match self.stdin.as_mut() {
            Some(stdin) => write_within(stdin, &self.line, self.write_timeout),
            None => Err(std::io::Error::other("stdin closed")),
        };
        written.map_err(|e| {
            let exit = self.reap_within(Duration::from_millis(500));
            let how = if exit.starts_with("was still running") {
                "it closed its stdin but kept running: killed".to_string()
            } else {
                format!("it {exit}")
            };
            self.fault(&format!("could not be sent `{what}` ({e}); {how}"))
        })
    }

    /// The next line of the planner's stdout within `timeout`. Read in this thread, waiting
    /// with `poll`, so that an answer costs one wake-up.
    ///
    /// # Errors
    /// The fault: no answer within the deadline, or the planner closed its stdout (exited).
    pub fn receive_line(&mut self, waiting_for: &str, timeout: Duration) -> Result<String, String> {
        let until = Instant::now() + timeout;
        let mut chunk = [0u8; 65536];
        loop {
            // Only the bytes not searched yet (a long line arrives in many chunks).
            if let Some(at) = self.pending[self.scanned..].iter().position(|b| *b == b'\n') {
                let end = self.scanned + at;
                let line: Vec<u8> = self.pending.drain(..=end).collect();
                self.scanned = 0;
                self.answered.clear();
                self.answered.push_str(waiting_for);
                return Ok(String::from_utf8_lossy(&line).into_owned());
            }
            self.scanned = self.pending.len();
            if self.pending.len() > MAX_LINE_BYTES {
                return Err(self.fault(&format!(
                    "wrote more than {} MB without a newline answering `{waiting_for}` (an answer is one line of at most that); killed",
                    MAX_LINE_BYTES >> 20
                )));
            }
            let left = until.saturating_duration_since(Instant::now());
            if super::interrupt::requested() {
                return Err(self
                    .fault(&format!("interrupted while waiting for its answer to `{waiting_for}`; killed")));
            }
            let ready = {
                let mut fds = [PollFd::new(self.stdout.as_fd(), PollFlags::POLLIN)];
                let wait =
                    PollTimeout::try_from(left.min(super::interrupt::SLICE)).unwrap_or(PollTimeout::MAX);
                match poll(&mut fds, wait) {
                    Ok(n) => n > 0,
                    Err(nix::errno::Errno::EINTR) => continue,
                    Err(e) => return Err(self.fault(&format!("stdout could not be polled ({e})"))),
                }
            };
            if !ready && !left.is_zero() {
                continue;
            }
            if !ready {
                // The planner itself may be gone while a process it started holds its stdout.
                let exited = self.reap_within(Duration::ZERO);
                let why = if exited.starts_with("was still running") {
                    format!(
                        "no answer to `{waiting_for}` within {} s (timeout_s); killed",
                        timeout.as_secs_f64()
                    )
                } else {
                    format!(
                        "{exited} without answering `{waiting_for}`, and a process it started kept its stdout open for {} s (timeout_s); killed",
                        timeout.as_secs_f64()
                    )
                };
                return Err(self.fault(&why));
            }
            match self.stdout.read(&mut chunk) {
                Ok(0) => {
                    let exit = self.reap_within(Duration::from_secs(1));
                    let how = if exit.starts_with("was still running") {
                        format!(
                            "it closed its stdout before answering `{waiting_for}` and {exit} after: killed"
                        )
                    } else {
                        format!("it {exit} before answering `{waiting_for}`")
                    };
                    return Err(self.fault(&how));
                }
                Ok(n) => self.pending.extend_from_slice(&chunk[..n]),
                Err(e) if e.kind() == std::io::ErrorKind::Interrupted => {}
                Err(e) => return Err(self.fault(&format!("stdout could not be read ({e})"))),
            }
        }
    }

    /// Whether the planner's stdout holds bytes not read yet (or read and not returned).
    fn has_output(&self) -> bool {
        if !self.pending.is_empty() {
            return true;
        }
        let mut fds = [PollFd::new(self.stdout.as_fd(), PollFlags::POLLIN)];
        matches!(poll(&mut fds, PollTimeout::ZERO), Ok(n) if n > 0)
            && fds[0].revents().is_some_and(|r| r.contains(PollFlags::POLLIN))
    }

    /// Kills the planner (if still running), reaps it and returns the fault message: the
    /// planner, its command, `what`, and the last lines of its stderr.
    pub fn fault(&mut self, what: &str) -> String {
        // What it started goes with it, reaped (the harness is their subreaper: no zombie).
        self.reap_descendants();
        self.kill_and_reap();
        let tail = self.stderr_tail();
        format!("external planner {} (`{}`): {what}; {tail}", self.name, self.command_line)
    }

    /// "its stderr ended: a | b | c", or "it wrote nothing to stderr"; with "its stderr said
    /// first: Error: boom; and ended: ..." when the first line that reads as an error is not
    /// among the last ones (a Node or Go error: the message first, the stack after).
    pub fn stderr_tail(&self) -> String {
        let t = self.stderr.lock().unwrap_or_else(|e| e.into_inner());
        if t.is_empty() {
            return "it wrote nothing to stderr".to_string();
        }
        let last = t.iter().cloned().collect::<Vec<_>>().join(" | ");
        let first = self.first_error.lock().unwrap_or_else(|e| e.into_inner()).clone();
        match first {
            Some(f) if !t.contains(&f) => format!("its stderr said first: {f}; and ended: {last}"),
            _ => format!("its stderr ended: {last}"),
        }
    }

    /// Kills and reaps every process the planner left behind: inside its process group or
    /// outside it, found by its token, as a member of its cgroup, or (where no cgroup could be
    /// made) reparented to the harness out of its session while it ran; names
    /// each in `left_behind`: what a planner leaves running must
    /// not outlive its run. Once: later calls do nothing.
    fn reap_descendants(&mut self) {
        if std::mem::replace(&mut self.swept, true) {
            return;
        }
        // Again until a look finds nothing new: a process killed just after it started
        // another leaves that one behind (a respawning chain outlived a single look).
        let mut killed = std::collections::BTreeSet::new();
        for _ in 0..MAX_SWEEPS {
            let found: Vec<(i32, Vec<String>)> =
                self.left_running().into_iter().filter(|(pid, _)| !killed.contains(pid)).collect();
            if found.is_empty() {
                break;
            }
            for (pid, others) in found {
                killed.insert(pid);
                let cmd = super::descendants::command_of(pid);
                let _ = nix::sys::signal::kill(Pid::from_raw(pid), Signal::SIGKILL);
                // An orphan is the harness's child (the subreaper): reap it, so no zombie stays.
                let _ = nix::sys::wait::waitpid(Pid::from_raw(pid), None);
                let who = if others.is_empty() {
                    self.name.to_string()
                } else {
                    format!("{} (or {}, which also ran when it started)", self.name, others.join(", "))
                };
                self.left_behind.push(format!(
                    "external planner {who} left `{}` (pid {pid}) running after its run: killed",
                    quote(&cmd)
                ));
            }
        }
    }

    /// The processes the planner left running, each with the other planners that may have
    /// started it: by its token, as a member of its cgroup, or (where no cgroup could be made)
    /// reparented to the harness out of its session while it ran.
    fn left_running(&self) -> Vec<(i32, Vec<String>)> {
        let me = self.child.id();
        let mut found: Vec<(i32, Vec<String>)> =
            processes_with(&self.token, me).into_iter().map(|(pid, _)| (pid, Vec::new())).collect();
        if let Some(c) = &self.cgroup {
            found.extend(
                c.members()
                    .into_iter()
                    .filter(|p| *p as u32 != me && *p as u32 != std::process::id())
                    .map(|p| (p, Vec::new())),
            );
        }
        // The orphan scan is the fallback where no cgroup could be made: a process reparented
        // to the harness cannot be told from one of the host's own children in a session of
        // their own (the Python package's user's), so it is asked only when the planner's
        // cgroup cannot answer; an orphan is this planner's to end when it started while this
        // one ran and no other planner that ran then still runs (`descendants::claim_orphans`).
        if self.cgroup.is_none() {
            found.extend(super::descendants::claim_orphans(me));
        }
        // One entry a process, the one that names other planners first kept.
        found.sort_by(|a, b| a.0.cmp(&b.0).then(b.1.len().cmp(&a.1.len())));
        found.dedup_by_key(|(pid, _)| *pid);
        found
    }

    /// Whether the planner has not been seen to exit (nor been killed) yet.
    pub fn is_running(&self) -> bool {
        self.reaped.is_none()
    }

    /// Closes the planner's stdin and gives it 2 s to exit, then kills it; returns
    /// how it ended when it did not exit with status 0 by itself.
    pub fn finish(&mut self) -> Option<String> {
        drop(self.stdin.take());
        let exit = self.reap_within(EXIT_GRACE);
        let clean = self.reaped.is_some_and(|s| s.success());
        // Before the group is killed, so that what it left in its group is named too.
        self.reap_descendants();
        self.kill_and_reap();
        (!clean).then(|| {
            let killed = if exit.starts_with("was still running") { " (the grace time): killed" } else { "" };
            format!("external planner {} {exit} after `end`{killed}", self.name)
        })
    }

    /// What the planner left behind and was killed: found by [`Process::finish`], or now
    /// (after a fault, which killed the planner's group); once.
    pub fn take_left_behind(&mut self) -> Vec<String> {
        self.reap_descendants();
        std::mem::take(&mut self.left_behind)
    }

    /// Waits up to `wait` for the planner to exit; how it ended, or "is still running".
    fn reap_within(&mut self, wait: Duration) -> String {
        let until = Instant::now() + wait;
        loop {
            if let Some(status) = self.reaped {
                return describe(status);
            }
            match self.child.try_wait() {
                Ok(Some(status)) => self.reaped = Some(status),
                Ok(None) if Instant::now() < until => std::thread::sleep(Duration::from_millis(5)),
                Ok(None) => return format!("was still running {} s", wait.as_secs_f64()),
                Err(e) => return format!("could not be waited for ({e})"),
            }
        }
    }

    /// SIGKILL to the planner's process group, then wait for it and for the pipe readers
    /// (which end when the pipes close).
    fn kill_and_reap(&mut self) {
        super::descendants::unregister(self.child.id());
        drop(self.stdin.take());
        if self.reaped.is_none() {
            let pid = Pid::from_raw(self.child.id() as i32);
            let _ = killpg(pid, Signal::SIGKILL);
            if let Ok(status) = self.child.wait() {
                self.reaped = Some(status);
            }
        } else {
            // The planner exited; children it left in its group go too (named first by
            // `reap_descendants` when the run ends normally).
            let _ = killpg(Pid::from_raw(self.child.id() as i32), Signal::SIGKILL);
        }
        // The readers end when the pipes close; a grandchild that left the group could hold
        // them open, so they are given a second and otherwise left to end on their own.
        let until = Instant::now() + Duration::from_secs(1);
        while self.readers.iter().any(|r| !r.is_finished()) && Instant::now() < until {
            std::thread::sleep(Duration::from_millis(2));
        }
        for reader in self.readers.drain(..) {
            if reader.is_finished() {
                let _ = reader.join();
            }
        }
    }
}

impl Drop for Process {
    fn drop(&mut self) {
        self.kill_and_reap();
        // A faulted run's leftovers go too (its fault message was written already).
        self.reap_descendants();
    }
}

#[cfg(test)]
mod tests {
    use super::{MESSAGE_CHARS, quote_long};

    /// Issue 53: a planner's 10 MB error message went whole into every output; it is cut.
    #[test]
    fn a_planners_long_message_is_cut_and_says_how_long_it_was() {
        let message = "x".repeat(10 << 20);
        let q = quote_long(&message);
        assert!(
            q.len() < MESSAGE_CHARS + 40 && q.ends_with("... (10485760 bytes in all)"),
            "{}",
            &q[q.len() - 40..]
        );
        assert_eq!(quote_long("no solution\n"), "no solution");
    }
}
