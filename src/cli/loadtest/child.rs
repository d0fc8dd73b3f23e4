//! The server under test as a child process: `gridplan serve` from this very binary, on a free
//! loopback port, with its own empty maps folder and its log in a file.
//!
//! A separate process rather than a task in the generator's runtime, because that is how it runs
//! in production: the two then share only the CPUs and the loopback device, never an allocator
//! or a scheduler, and the server's memory and CPU time can be read from `/proc/<pid>`.

use std::net::{SocketAddr, TcpListener};
use std::path::PathBuf;
use std::process::{Child, Command, Stdio};
use std::time::Duration;

/// Linux's `USER_HZ`, the unit of the CPU times in `/proc/<pid>/stat`; 100 on every
/// architecture Rust supports.
const CLOCK_TICKS_PER_SECOND: f64 = 100.0;

/// A running `gridplan serve` child.
pub struct ServerChild {
    child: Child,
    /// Where it listens.
    pub addr: SocketAddr,
    dir: PathBuf,
    log: PathBuf,
    keep_log: bool,
}

/// Memory of the child, from `/proc/<pid>/status`, in KiB.
#[derive(Debug, Clone, Copy, Default, serde::Serialize)]
pub struct Memory {
    /// Resident set size now.
    pub rss_kib: u64,
    /// Peak resident set size since the process started.
    pub peak_rss_kib: u64,
}

impl ServerChild {
    /// Starts the server with `extra` flags after the generator's own (`--addr`, `--maps-dir`);
    /// with `log` its output goes there and stays, else to a file removed at the end.
    pub fn start(extra: &[String], log: Option<PathBuf>) -> Result<Self, String> {
        let exe = std::env::current_exe().map_err(|e| format!("cannot find this binary: {e}"))?;
        // Port 0 lets the kernel pick a free port; the child binds it again a moment later.
        let addr = TcpListener::bind("127.0.0.1:0")
            .and_then(|l| l.local_addr())
            .map_err(|e| format!("no free loopback port: {e}"))?;
        let dir = std::env::temp_dir().join(format!("gridplan-loadtest-{}", std::process::id()));
        let maps = dir.join("maps");
        std::fs::create_dir_all(&maps).map_err(|e| format!("{}: {e}", maps.display()))?;
        let keep_log = log.is_some();
        let log = log.unwrap_or_else(|| dir.join("server.log"));
        let file = std::fs::File::create(&log).map_err(|e| format!("{}: {e}", log.display()))?;
        let err = file.try_clone().map_err(|e| e.to_string())?;
        let child = Command::new(exe)
            .arg("serve")
            .arg("--addr")
            .arg(addr.to_string())
            .arg("--maps-dir")
            .arg(&maps)
            .args(extra)
            .stdin(Stdio::null())
            .stdout(file)
            .stderr(err)
            .spawn()
            .map_err(|e| format!("cannot start the server: {e}"))?;
        Ok(Self {
            child,
            addr,
            dir,
            log,
            keep_log,
        })
    }

    /// The child's process id.
    pub fn pid(&self) -> u32 {
        self.child.id()
    }

    /// `Err` with the end of its log if the child has exited.
    pub fn check_alive(&mut self) -> Result<(), String> {
        match self.child.try_wait() {
            Ok(None) => Ok(()),
            Ok(Some(status)) => Err(format!(
                "the server exited ({status}); the end of its log:\n{}",
                self.log_tail()
            )),
            Err(e) => Err(format!("cannot watch the server: {e}")),
        }
    }

    fn log_tail(&self) -> String {
        let text = std::fs::read_to_string(&self.log).unwrap_or_default();
        let lines: Vec<&str> = text.lines().collect();
        lines[lines.len().saturating_sub(20)..].join("\n")
    }

    /// Bytes the server has logged so far.
    pub fn log_bytes(&self) -> u64 {
        std::fs::metadata(&self.log).map_or(0, |m| m.len())
    }

    /// Current and peak resident memory.
    pub fn memory(&self) -> Memory {
        let status =
            std::fs::read_to_string(format!("/proc/{}/status", self.pid())).unwrap_or_default();
        let field = |name: &str| {
            status
                .lines()
                .find_map(|l| l.strip_prefix(name))
                .and_then(|v| v.split_whitespace().next()?.parse().ok())
                .unwrap_or(0)
        };
        Memory {
            rss_kib: field("VmRSS:"),
            peak_rss_kib: field("VmHWM:"),
        }
    }

    /// Stops the server with SIGTERM (its graceful shutdown), or kills it if that fails.
    pub fn stop(mut self) {
        let pid = self.pid().to_string();
        // std cannot send SIGTERM without `unsafe`; the `kill` utility can.
        let asked = Command::new("kill")
            .args(["-TERM", &pid])
            .status()
            .is_ok_and(|s| s.success());
        if asked {
            for _ in 0..200 {
                if matches!(self.child.try_wait(), Ok(Some(_))) {
                    return;
                }
                std::thread::sleep(Duration::from_millis(25));
            }
        }
        let _ = self.child.kill();
        let _ = self.child.wait();
    }
}

impl Drop for ServerChild {
    fn drop(&mut self) {
        // Never leave a server behind, even when the run fails half-way.
        if matches!(self.child.try_wait(), Ok(None)) {
            let _ = self.child.kill();
            let _ = self.child.wait();
        }
        if self.keep_log {
            let _ = std::fs::remove_dir_all(self.dir.join("maps"));
            let _ = std::fs::remove_dir(&self.dir);
        } else {
            let _ = std::fs::remove_dir_all(&self.dir);
        }
    }
}

/// User plus system time of a process from its `/proc/.../stat` file; zero if unreadable.
pub fn process_cpu_time(stat_path: &str) -> Duration {
    let text = std::fs::read_to_string(stat_path).unwrap_or_default();
    // The command name (field 2) may hold spaces; the fields after its closing bracket are
    // state (3), ..., utime (14), stime (15).
    let after = text.rsplit_once(')').map_or("", |(_, rest)| rest);
    let fields: Vec<&str> = after.split_whitespace().collect();
    let ticks = |i: usize| {
        fields
            .get(i)
            .and_then(|v| v.parse::<u64>().ok())
            .unwrap_or(0)
    };
    let total = ticks(11) + ticks(12);
    Duration::from_secs_f64(total as f64 / CLOCK_TICKS_PER_SECOND)
}

/// Context switches (voluntary and forced) of every thread of process `pid` so far: each is a
/// thread going to sleep or being pushed off a CPU, the cost a hand-off between threads adds.
pub fn context_switches(pid: u32) -> u64 {
    let Ok(tasks) = std::fs::read_dir(format!("/proc/{pid}/task")) else {
        return 0;
    };
    tasks
        .filter_map(|t| std::fs::read_to_string(t.ok()?.path().join("status")).ok())
        .map(|status| {
            status
                .lines()
                .filter(|l| l.contains("ctxt_switches:"))
                .filter_map(|l| l.split_whitespace().nth(1)?.parse::<u64>().ok())
                .sum::<u64>()
        })
        .sum()
}
