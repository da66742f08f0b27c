//! Every process a planner starts, found whatever it did to hide: its token in the
//! environment (inherited unless scrubbed), its own cgroup where the kernel lets the harness
//! make one (a daemon that double-forks, calls `setsid` and scrubs its environment still
//! stays in it), and, the harness being the subreaper of its planners, every process
//! reparented to the harness that left the harness's session (an orphaned daemon). Does not:
//! kill or name them (`super::process`).

use std::path::PathBuf;
use std::sync::Mutex;

/// A planner of this process, running or ended, that an orphan may be left by.
#[derive(Debug)]
struct Planner {
    pid: u32,
    name: String,
    /// When it started [clock ticks since boot].
    started: u64,
    /// When it ended (its leftovers were looked for), `None` while it runs.
    ended: Option<u64>,
}

/// The planners running now and those that ended while one that started before them still
/// ran: whose orphans a process reparented to the harness may be (the no-cgroup fallback).
static PLANNERS: Mutex<Vec<Planner>> = Mutex::new(Vec::new());

/// The kernel's clock ticks per second in `/proc` (`USER_HZ`, 100 on every architecture Linux
/// runs the harness on).
const TICKS_PER_S: f64 = 100.0;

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

/// Now [clock ticks since boot], from `/proc/uptime` (0 when it cannot be read).
fn now_ticks() -> u64 {
    let uptime = std::fs::read_to_string("/proc/uptime").unwrap_or_default();
    let seconds: f64 = uptime.split_whitespace().next().and_then(|s| s.parse().ok()).unwrap_or(0.0);
    (seconds * TICKS_PER_S).ceil() as u64
}

/// Records planner `name` (process `pid`, started at `started`) as running: its pid is no
/// leftover, and an orphan started while it runs may be its.
pub(super) fn register(pid: u32, name: &str, started: u64) {
    let mut planners = PLANNERS.lock().unwrap_or_else(|e| e.into_inner());
    planners.push(Planner { pid, name: name.to_string(), started, ended: None });
}

/// Records a planner as ended, and forgets the ended planners no running one overlaps (no
/// orphan a later scan looks at can be theirs).
pub(super) fn unregister(pid: u32) {
    let mut planners = PLANNERS.lock().unwrap_or_else(|e| e.into_inner());
    end(&mut planners, pid);
    let oldest_running = planners.iter().filter(|p| p.ended.is_none()).map(|p| p.started).min();
    planners
        .retain(|p| p.ended.is_none() || oldest_running.is_some_and(|o| p.ended.is_some_and(|e| e + 1 >= o)));
}

fn end(planners: &mut [Planner], pid: u32) {
    let now = now_ticks();
    for p in planners.iter_mut().filter(|p| p.pid == pid && p.ended.is_none()) {
        p.ended = Some(now);
    }
}

/// The orphans (see [`orphans`]) planner `pid` answers for as it ends, each with the other
/// planners that ran when it started: those started while it ran whose other possible parents
/// have all ended. One that a planner still running may have left waits for that planner's
/// end, so that of two planners ending at once, the second takes it (the planner is recorded
/// as ended here, under the same lock).
pub(super) fn claim_orphans(pid: u32) -> Vec<(i32, Vec<String>)> {
    let mut planners = PLANNERS.lock().unwrap_or_else(|e| e.into_inner());
    end(&mut planners, pid);
    let Some(since) = planners.iter().find(|p| p.pid == pid).map(|p| p.started) else { return Vec::new() };
    let known: Vec<u32> = planners.iter().map(|p| p.pid).collect();
    let mut out = Vec::new();
    for orphan in orphans(since, &known) {
        let born = stat_of(orphan).map_or(0, |(_, _, t)| t);
        // A tick of slack each way: `/proc` counts in whole ticks.
        let parents: Vec<&Planner> = planners
            .iter()
            .filter(|p| p.started <= born + 1 && p.ended.is_none_or(|e| e + 1 >= born))
            .collect();
        if parents.iter().any(|p| p.pid != pid && p.ended.is_none()) {
            continue;
        }
        out.push((orphan, parents.iter().filter(|p| p.pid != pid).map(|p| p.name.clone()).collect()));
    }
    out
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
/// planner (`known`), left the harness's session and started no earlier than `since` (the
/// planner's start): a planner's daemon whose parents exited. A process the harness's host
/// started before (the Python package's user's own daemons) is not one.
fn orphans(since: u64, known: &[u32]) -> Vec<i32> {
    let me = std::process::id() as i32;
    let Some((_, my_session, _)) = stat_of(me) else { return Vec::new() };
    let live = known;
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
