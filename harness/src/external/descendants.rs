//! Every process a planner starts, found whatever it did to hide: its token in the
//! environment (inherited unless scrubbed), its own cgroup where the kernel lets the harness
//! make one (a daemon that double-forks, calls `setsid` and scrubs its environment still
//! stays in it), and, the harness being the subreaper of its planners, every process
//! reparented to the harness that left the harness's session (an orphaned daemon). Does not:
//! kill or name them (`super::process`).

use std::path::PathBuf;
use std::sync::Mutex;

/// The planners running now (their pids): their own children, not leftovers.
static LIVE: Mutex<Vec<u32>> = Mutex::new(Vec::new());

/// Where the harness makes its planners' cgroups, tried in order: the unified (v2) hierarchy
/// and the v1 `pids` controller's. Either needs write access (root, or a delegated subtree).
const CGROUP_ROOTS: [&str; 3] = ["/sys/fs/cgroup/unified", "/sys/fs/cgroup/pids", "/sys/fs/cgroup"];

/// Set (to anything) to run planners without a cgroup of their own, as where the kernel
/// offers none: the token and the orphan scan alone find their leftovers.
pub const NO_CGROUP_VAR: &str = "CP_HARNESS_NO_CGROUP";

/// One planner's cgroup: its descendants stay members, whatever session or environment they
/// make themselves.
#[derive(Debug)]
pub(super) struct Cgroup {
    dir: PathBuf,
}

impl Cgroup {
    /// A new cgroup named after `token`, or `None` where none can be made (no cgroup file
    /// system, no write access): the token and the orphan scan still find leftovers.
    pub(super) fn create(token: &str) -> Option<Self> {
        // The fallback can be asked for, to try it where cgroups work (tests, diagnosis).
        if std::env::var_os(NO_CGROUP_VAR).is_some() {
            return None;
        }
        for root in CGROUP_ROOTS {
            let root = PathBuf::from(root);
            if !root.join("cgroup.procs").exists() {
                continue;
            }
            let dir = root.join(format!("cp-harness-{token}"));
            if std::fs::create_dir(&dir).is_err() {
                continue;
            }
            return Some(Self { dir });
        }
        None
    }

    /// Moves process `pid` into the cgroup (its later children are born in it). The harness
    /// does so as soon as the planner has started (`spawn` returns after its `exec`): a
    /// process that forks within microseconds of its `exec` could put a child outside, which
    /// the token and the orphan scan still look for (the workspace forbids the `unsafe` a
    /// `pre_exec` hook would take). `false` when it could not.
    pub(super) fn adopt(&self, pid: u32) -> bool {
        std::fs::write(self.dir.join("cgroup.procs"), format!("{pid}\n")).is_ok()
    }

    /// The pids in the cgroup now.
    pub(super) fn members(&self) -> Vec<i32> {
        std::fs::read_to_string(self.dir.join("cgroup.procs"))
            .map(|t| t.lines().filter_map(|l| l.trim().parse().ok()).collect())
            .unwrap_or_default()
    }
}

impl Drop for Cgroup {
    fn drop(&mut self) {
        // Empty by now (its members were killed and reaped); a cgroup with members stays.
        let _ = std::fs::remove_dir(&self.dir);
    }
}

/// Records a planner as running (its pid is no leftover while it runs).
pub(super) fn register(pid: u32) {
    LIVE.lock().unwrap_or_else(|e| e.into_inner()).push(pid);
}

/// Records a planner as ended.
pub(super) fn unregister(pid: u32) {
    LIVE.lock().unwrap_or_else(|e| e.into_inner()).retain(|p| *p != pid);
}

/// Whether another planner than `except` is running now (an orphan cannot then be told apart
/// by its parent alone).
pub(super) fn others_running(except: u32) -> bool {
    LIVE.lock().unwrap_or_else(|e| e.into_inner()).iter().any(|p| *p != except)
}

/// The command line of process `pid` (its arguments joined by spaces).
pub(super) fn command_of(pid: i32) -> String {
    let cmd = std::fs::read(format!("/proc/{pid}/cmdline")).unwrap_or_default();
    let words: Vec<String> = cmd
        .split(|b| *b == 0)
        .filter(|w| !w.is_empty())
        .map(|w| String::from_utf8_lossy(w).into_owned())
        .collect();
    words.join(" ")
}

/// (parent pid, session id, start time in clock ticks since boot) of process `pid`, from
/// `/proc/PID/stat` (fields 4, 6 and 22, after the command in parentheses, which may itself
/// hold spaces and parentheses).
fn stat_of(pid: i32) -> Option<(i32, i32, u64)> {
    let stat = std::fs::read_to_string(format!("/proc/{pid}/stat")).ok()?;
    let after = &stat[stat.rfind(')')? + 1..];
    let fields: Vec<&str> = after.split_whitespace().collect();
    Some((fields.get(1)?.parse().ok()?, fields.get(3)?.parse().ok()?, fields.get(19)?.parse().ok()?))
}

/// When process `pid` started [clock ticks since boot] (0 when it cannot be read).
pub(super) fn started(pid: u32) -> u64 {
    stat_of(pid as i32).map_or(0, |(_, _, t)| t)
}

/// Processes reparented to the harness (it is the subreaper of its planners) that are not a
/// running planner, left the harness's session and started no earlier than `since` (the
/// planner's start): a planner's daemon whose parents exited. A process the harness's host
/// started before (the Python package's user's own daemons) is not one.
pub(super) fn orphans(since: u64) -> Vec<i32> {
    let me = std::process::id() as i32;
    let Some((_, my_session, _)) = stat_of(me) else { return Vec::new() };
    let live = LIVE.lock().unwrap_or_else(|e| e.into_inner()).clone();
    let Ok(dir) = std::fs::read_dir("/proc") else { return Vec::new() };
    let mut out: Vec<i32> = dir
        .flatten()
        .filter_map(|e| e.file_name().to_str()?.parse::<i32>().ok())
        .filter(|pid| *pid != me && !live.contains(&(*pid as u32)))
        .filter(|pid| {
            stat_of(*pid).is_some_and(|(ppid, sid, start)| ppid == me && sid != my_session && start >= since)
        })
        .collect();
    out.sort();
    out
}
