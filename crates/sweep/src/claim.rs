//! Who works on a run: the claim (`running.json`) a worker takes on a run directory before it
//! trains or tests the run, refreshes as a heartbeat, and removes when it is done.
//!
//! * **Taking a claim is atomic.** The claim file is created exclusively (`O_CREAT | O_EXCL`,
//!   [`std::fs::OpenOptions::create_new`]): of several workers that try at once, exactly one
//!   succeeds; the others see its claim. That holds on local file systems and on NFS version 3
//!   and later (exclusive create is part of the protocol), and on the shared volumes Kubernetes
//!   mounts from them; NFSv2 and some FUSE file systems do not guarantee it (see
//!   docs/RELIABILITY.md).
//! * **A claim is a lease.** It names its holder (host, boot, pid) and a token unique to the
//!   worker; its modification time is the holder's heartbeat, refreshed every
//!   [`HEARTBEAT_EVERY`]. A claim whose holder is a dead process on this host is taken over at
//!   once; a claim from another host (whose processes cannot be checked) is respected while its
//!   heartbeat is younger than the lease, and taken over after.
//! * **Taking over is atomic too.** The old claim is renamed aside (one rename wins) and checked
//!   to be the claim that was judged stale before a new one is created; a worker never removes a
//!   claim that is not its own, nor any file of a run it does not hold.
//! * **A worker that lost its claim** (its heartbeat was late and another worker took over)
//!   notices at its next heartbeat and finishes harmlessly: a run is a pure function of its
//!   plan, so both write the same bytes, each through its own temporary files.

use serde::{Deserialize, Serialize};
use std::fs;
use std::io::{ErrorKind, Read, Write};
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicU64, Ordering};
use std::time::{Duration, SystemTime, UNIX_EPOCH};

/// The claim's file name in a run directory.
pub const CLAIM_FILE: &str = "running.json";

/// How often a holder refreshes its claim while it trains.
pub const HEARTBEAT_EVERY: Duration = Duration::from_secs(30);

/// How long a claim from another host is respected without a heartbeat, unless told otherwise:
/// ten heartbeats, so that a loaded node or a slow shared file system does not lose its runs.
pub const DEFAULT_LEASE: Duration = Duration::from_secs(300);

/// What a claim file holds.
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct Holder {
    pub host: String,
    /// The kernel's boot id: a pid from before a reboot names no process.
    #[serde(default)]
    pub boot: String,
    pub pid: u32,
    /// Unique to the worker that took the claim (several workers may share a process).
    #[serde(default)]
    pub token: String,
}

impl Holder {
    /// This worker: this host, boot and process, and a fresh token.
    pub fn this_worker() -> Holder {
        static WORKERS: AtomicU64 = AtomicU64::new(0);
        let host = gnprl_io::host_name();
        let pid = std::process::id();
        let nanos = SystemTime::now()
            .duration_since(UNIX_EPOCH)
            .map_or(0, |d| d.as_nanos());
        let n = WORKERS.fetch_add(1, Ordering::Relaxed);
        Holder {
            token: format!("{host}-{pid}-{nanos}-{n}"),
            host,
            boot: boot_id(),
            pid,
        }
    }

    /// `pid 123 on host-a`.
    pub fn describe(&self) -> String {
        format!("pid {} on {}", self.pid, self.host)
    }

    fn on_this_machine(&self) -> bool {
        self.host == gnprl_io::host_name() && self.boot == boot_id()
    }
}

fn boot_id() -> String {
    fs::read_to_string("/proc/sys/kernel/random/boot_id")
        .map(|b| b.trim().to_string())
        .unwrap_or_default()
}

/// Whether process `pid` of this machine is alive and a gnprl process (a pid reused by another
/// program does not count). This process is alive.
fn is_alive_gnprl(pid: u32) -> bool {
    if pid == std::process::id() {
        return true;
    }
    let comm = |p: &str| fs::read_to_string(format!("/proc/{p}/comm")).ok();
    match (comm(&pid.to_string()), comm("self")) {
        (Some(theirs), Some(ours)) => theirs == ours,
        _ => false,
    }
}

/// A claim as found in a run directory.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Found {
    /// `None` when the file could not be read as a claim (being written, or damaged).
    pub holder: Option<Holder>,
    /// Time since the last heartbeat; zero for a claim from the future (clock skew).
    pub age: Duration,
}

/// How a found claim stands.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Standing {
    /// Held by a live worker here, or by another host within its lease.
    Live,
    /// Its holder is a dead process of this machine: free at once.
    Dead,
    /// From another host, silent for longer than the lease (or unreadable and that old).
    Stale,
}

impl Found {
    /// The claim of `dir`, if there is one.
    pub fn read(dir: &Path) -> Option<Found> {
        let path = dir.join(CLAIM_FILE);
        let mut file = fs::File::open(&path).ok()?;
        let modified = file.metadata().and_then(|m| m.modified()).ok();
        let mut text = String::new();
        let holder = file
            .read_to_string(&mut text)
            .ok()
            .and_then(|_| serde_json::from_str(&text).ok());
        let age = modified
            .map(|t| SystemTime::now().duration_since(t).unwrap_or_default())
            .unwrap_or_default();
        Some(Found { holder, age })
    }

    pub fn standing(&self, lease: Duration) -> Standing {
        match &self.holder {
            Some(h) if h.on_this_machine() => {
                if is_alive_gnprl(h.pid) {
                    Standing::Live
                } else {
                    Standing::Dead
                }
            }
            // Another host's, another boot's (which this machine cannot check), or one being
            // written: the heartbeat decides.
            _ if self.age < lease => Standing::Live,
            _ => Standing::Stale,
        }
    }

    /// `pid 123 on host-a, heartbeat 12 s ago` (or `an unreadable claim, 12 s old`).
    pub fn describe(&self) -> String {
        match &self.holder {
            Some(h) => format!("{}, heartbeat {} s ago", h.describe(), self.age.as_secs()),
            None => format!("an unreadable claim, {} s old", self.age.as_secs()),
        }
    }
}

/// The outcome of [`try_claim`].
#[derive(Debug)]
pub enum Attempt {
    /// The run is ours; `took_over` says whose claim we replaced, if any.
    Claimed {
        claim: Claim,
        took_over: Option<Found>,
    },
    /// Another worker holds it.
    Held(Found),
}

/// A claim this worker holds; [`Claim::release`] removes it.
#[derive(Debug)]
pub struct Claim {
    path: PathBuf,
    me: Holder,
}

/// Tries to claim the run in `dir` (created if missing) for `me`: creates the claim, or takes
/// over a dead or stale one, or reports the live holder.
pub fn try_claim(dir: &Path, me: &Holder, lease: Duration) -> std::io::Result<Attempt> {
    fs::create_dir_all(dir)?;
    let path = dir.join(CLAIM_FILE);
    let mut took_over = None;
    // Each round either creates the claim, finds a live one, or removes one stale claim; a
    // handful of rounds covers any realistic race.
    for _ in 0..8 {
        if create_exclusive(&path, me)? {
            return Ok(Attempt::Claimed {
                claim: Claim {
                    path,
                    me: me.clone(),
                },
                took_over,
            });
        }
        let Some(found) = Found::read(dir) else {
            continue; // removed in between: try again
        };
        if found.standing(lease) == Standing::Live {
            return Ok(Attempt::Held(found));
        }
        if remove_if_same(&path, &found, me)? {
            took_over = Some(found);
        }
    }
    Err(std::io::Error::other(format!(
        "{}: the claim kept changing hands; try again",
        path.display()
    )))
}

/// Creates the claim file exclusively and writes `me` into it; false if it exists.
fn create_exclusive(path: &Path, me: &Holder) -> std::io::Result<bool> {
    let mut file = match fs::OpenOptions::new()
        .write(true)
        .create_new(true)
        .open(path)
    {
        Ok(file) => file,
        Err(e) if e.kind() == ErrorKind::AlreadyExists => return Ok(false),
        Err(e) => return Err(e),
    };
    let text = serde_json::to_string(me).expect("a holder serialises");
    file.write_all(text.as_bytes())?;
    file.sync_all()?;
    Ok(true)
}

/// Removes the claim at `path` if it still is the one judged (`found`): renames it aside (one
/// rename wins), checks what was moved, and puts back a claim that turned out to be another's.
fn remove_if_same(path: &Path, found: &Found, me: &Holder) -> std::io::Result<bool> {
    let aside = path.with_file_name(format!(".{CLAIM_FILE}.{}.taken", me.token));
    match fs::rename(path, &aside) {
        Ok(()) => {}
        Err(e) if e.kind() == ErrorKind::NotFound => return Ok(false),
        Err(e) => return Err(e),
    }
    let moved = fs::read_to_string(&aside)
        .ok()
        .and_then(|t| serde_json::from_str::<Holder>(&t).ok());
    if moved == found.holder {
        fs::remove_file(&aside)?;
        return Ok(true);
    }
    // A claim made after we looked: put it back unless yet another exists now (its holder will
    // notice the loss at its heartbeat and finish harmlessly).
    let _ = fs::hard_link(&aside, path);
    fs::remove_file(&aside)?;
    Ok(false)
}

impl Claim {
    /// Refreshes the heartbeat if the claim is still ours; false if another worker took it
    /// over (or removed it).
    pub fn heartbeat(&self) -> bool {
        let Ok(file) = fs::File::open(&self.path) else {
            return false;
        };
        if !self.is_ours(&file) {
            return false;
        }
        // Touching the open file (not the path) cannot touch a claim that replaced ours.
        file.set_modified(SystemTime::now()).is_ok()
    }

    fn is_ours(&self, mut file: &fs::File) -> bool {
        let mut text = String::new();
        file.read_to_string(&mut text).is_ok()
            && serde_json::from_str::<Holder>(&text).is_ok_and(|h| h.token == self.me.token)
    }

    /// Whether the claim file is still ours.
    pub fn still_ours(&self) -> bool {
        fs::File::open(&self.path).is_ok_and(|f| self.is_ours(&f))
    }

    /// Removes the claim if it is still ours; false if another worker had taken it over.
    pub fn release(self) -> bool {
        let found = Found {
            holder: Some(self.me.clone()),
            age: Duration::ZERO,
        };
        remove_if_same(&self.path, &found, &self.me).unwrap_or(false)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn other_host(pid: u32) -> Holder {
        Holder {
            host: "elsewhere".into(),
            boot: "another-boot".into(),
            pid,
            token: format!("elsewhere-{pid}"),
        }
    }

    fn write_claim(dir: &Path, holder: &Holder, age: Duration) {
        let path = dir.join(CLAIM_FILE);
        fs::write(&path, serde_json::to_string(holder).unwrap()).unwrap();
        let file = fs::File::options().write(true).open(&path).unwrap();
        file.set_modified(SystemTime::now() - age).unwrap();
    }

    fn claimed(attempt: Attempt) -> (Claim, Option<Found>) {
        match attempt {
            Attempt::Claimed { claim, took_over } => (claim, took_over),
            Attempt::Held(found) => panic!("held by {found:?}"),
        }
    }

    /// Many workers at once, in many rounds: each round exactly one of them gets the claim.
    #[test]
    fn of_many_workers_claiming_at_once_exactly_one_wins() {
        let root = tempfile::tempdir().unwrap();
        for round in 0..50 {
            let dir = root.path().join(format!("run{round}"));
            let wins = std::sync::atomic::AtomicUsize::new(0);
            let barrier = std::sync::Barrier::new(8);
            std::thread::scope(|s| {
                for _ in 0..8 {
                    s.spawn(|| {
                        let me = Holder::this_worker();
                        barrier.wait();
                        match try_claim(&dir, &me, DEFAULT_LEASE).unwrap() {
                            Attempt::Claimed { took_over, .. } => {
                                assert!(took_over.is_none(), "{took_over:?}");
                                wins.fetch_add(1, Ordering::SeqCst);
                            }
                            Attempt::Held(found) => {
                                // A sibling thread of this live process holds it.
                                assert_eq!(found.standing(DEFAULT_LEASE), Standing::Live);
                            }
                        }
                    });
                }
            });
            assert_eq!(wins.load(Ordering::SeqCst), 1, "round {round}");
        }
    }

    #[test]
    fn another_hosts_claim_is_respected_within_its_lease_and_taken_over_after() {
        let dir = tempfile::tempdir().unwrap();
        let me = Holder::this_worker();
        let lease = Duration::from_secs(60);
        write_claim(dir.path(), &other_host(7), Duration::from_secs(10));
        match try_claim(dir.path(), &me, lease).unwrap() {
            Attempt::Held(found) => {
                assert_eq!(found.holder, Some(other_host(7)));
                assert!(
                    found
                        .describe()
                        .starts_with("pid 7 on elsewhere, heartbeat 1")
                );
            }
            other => panic!("{other:?}"),
        }
        write_claim(dir.path(), &other_host(7), Duration::from_secs(61));
        let (claim, took_over) = claimed(try_claim(dir.path(), &me, lease).unwrap());
        let old = took_over.expect("took over");
        assert_eq!(old.holder, Some(other_host(7)));
        assert!(old.age >= Duration::from_secs(61));
        assert!(claim.still_ours());
        assert!(claim.heartbeat());
        assert!(claim.release());
        assert!(!dir.path().join(CLAIM_FILE).exists());
        let names: Vec<_> = fs::read_dir(dir.path()).unwrap().collect();
        assert!(names.is_empty(), "nothing left aside: {names:?}");
    }

    #[test]
    fn a_dead_process_of_this_machine_loses_its_claim_at_once() {
        let dir = tempfile::tempdir().unwrap();
        let mut dead = Holder::this_worker();
        // A pid that is not a gnprl process (pid 1 is init, or absent in a container).
        dead.pid = 1;
        write_claim(dir.path(), &dead, Duration::ZERO);
        let found = Found::read(dir.path()).unwrap();
        assert_eq!(found.standing(DEFAULT_LEASE), Standing::Dead);
        let (claim, took_over) =
            claimed(try_claim(dir.path(), &Holder::this_worker(), DEFAULT_LEASE).unwrap());
        assert_eq!(took_over.unwrap().holder, Some(dead));
        assert!(claim.release());
    }

    /// A worker whose claim was taken over neither refreshes nor removes the new holder's claim.
    #[test]
    fn a_worker_that_lost_its_claim_leaves_the_new_one_alone() {
        let dir = tempfile::tempdir().unwrap();
        let (late, _) =
            claimed(try_claim(dir.path(), &Holder::this_worker(), DEFAULT_LEASE).unwrap());
        // Its claim seen from another host after the lease: taken over.
        let path = dir.path().join(CLAIM_FILE);
        let text = fs::read_to_string(&path).unwrap();
        let mut seen: Holder = serde_json::from_str(&text).unwrap();
        seen.host = "elsewhere".into();
        write_claim(dir.path(), &seen, Duration::from_secs(3600));
        let (taker, took_over) =
            claimed(try_claim(dir.path(), &Holder::this_worker(), DEFAULT_LEASE).unwrap());
        assert!(took_over.is_some());
        assert!(!late.heartbeat());
        assert!(!late.still_ours());
        assert!(!late.release());
        assert!(taker.still_ours(), "the new holder's claim survives");
        assert!(taker.release());
    }

    #[test]
    fn an_unreadable_claim_counts_as_being_written_until_the_lease_runs_out() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join(CLAIM_FILE);
        fs::write(&path, "").unwrap();
        let me = Holder::this_worker();
        assert!(matches!(
            try_claim(dir.path(), &me, DEFAULT_LEASE).unwrap(),
            Attempt::Held(_)
        ));
        let file = fs::File::options().write(true).open(&path).unwrap();
        file.set_modified(SystemTime::now() - Duration::from_secs(600))
            .unwrap();
        let (claim, took_over) = claimed(try_claim(dir.path(), &me, DEFAULT_LEASE).unwrap());
        assert_eq!(took_over.unwrap().holder, None);
        assert!(claim.release());
    }
}
