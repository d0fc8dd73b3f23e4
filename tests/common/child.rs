//! A `gridplan serve` child process on a free loopback port, for the tests that need what only
//! a process of its own has: its own file-descriptor limit, and SIGTERM.

use super::socket::Socket;
use std::net::{SocketAddr, TcpListener};
use std::path::PathBuf;
use std::process::{Child, Command, ExitStatus, Stdio};
use std::time::{Duration, Instant};

/// How long a server may take to become ready.
const START_PATIENCE: Duration = Duration::from_secs(60);

/// A running server child with an empty maps folder; killed and cleaned up on drop.
pub struct ChildServer {
    child: Child,
    pub socket: Socket,
    dir: PathBuf,
}

impl ChildServer {
    /// Starts `gridplan serve` with `args` besides `--addr` and `--maps-dir`, and waits until
    /// `/readyz` answers 200.
    pub async fn start(tag: &str, args: &[&str]) -> Self {
        Self::start_with_env(tag, args, &[]).await
    }

    /// As [`start`](Self::start), with `env` set for the child on top of a clean slate for
    /// the variables a test must not inherit (`GRIDPLAN_DATA_DIR`, `GRIDPLAN_STORE_PASSWORD`).
    /// The binary is this build's, or `GRIDPLAN_BIN` (a figures run may use a release binary
    /// from a debug test build, which is quicker to build).
    pub async fn start_with_env(tag: &str, args: &[&str], env: &[(&str, &str)]) -> Self {
        let dir = std::env::temp_dir().join(format!("gridplan-child-{tag}-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(dir.join("maps")).expect("the maps folder");
        let addr: SocketAddr = TcpListener::bind("127.0.0.1:0")
            .and_then(|l| l.local_addr())
            .expect("a free loopback port");
        let log = std::fs::File::create(dir.join("server.log")).expect("the log file");
        let binary = std::env::var_os("GRIDPLAN_BIN")
            .map_or_else(|| env!("CARGO_BIN_EXE_gridplan").into(), PathBuf::from);
        let child = Command::new(binary)
            .arg("serve")
            .arg("--addr")
            .arg(addr.to_string())
            .arg("--maps-dir")
            .arg(dir.join("maps"))
            .args(args)
            .env_remove("GRIDPLAN_DATA_DIR")
            .env_remove("GRIDPLAN_STORE_PASSWORD")
            .envs(env.iter().copied())
            .env("RUST_LOG", "info")
            .stdin(Stdio::null())
            .stdout(log.try_clone().expect("the log file"))
            .stderr(log)
            .spawn()
            .expect("start the server");
        let mut server = Self {
            child,
            socket: Socket(addr),
            dir,
        };
        server.wait_ready().await;
        server
    }

    async fn wait_ready(&mut self) {
        let began = Instant::now();
        loop {
            if let Ok(Some(status)) = self.child.try_wait() {
                panic!("the server exited ({status}):\n{}", self.log_text());
            }
            if tokio::net::TcpStream::connect(self.socket.0).await.is_ok()
                && self.socket.get("/readyz").await.status == 200
            {
                return;
            }
            assert!(
                began.elapsed() < START_PATIENCE,
                "not ready within {START_PATIENCE:?}:\n{}",
                self.log_text()
            );
            tokio::time::sleep(Duration::from_millis(20)).await;
        }
    }

    /// Everything the server logged so far.
    pub fn log_text(&self) -> String {
        std::fs::read_to_string(self.dir.join("server.log")).unwrap_or_default()
    }

    /// The number the server logged as `NAME=` in its start-up line, e.g. `max_connections`.
    pub fn logged_number(&self, name: &str) -> u64 {
        let key = format!("{name}=");
        // The server writes its log from a thread of its own: give the line a moment.
        let began = Instant::now();
        let mut log = self.log_text();
        while !log.contains(&key) && began.elapsed() < Duration::from_secs(5) {
            std::thread::sleep(Duration::from_millis(20));
            log = self.log_text();
        }
        let at = log
            .find(&key)
            .unwrap_or_else(|| panic!("no {key} in the log:\n{log}"));
        log[at + key.len()..]
            .chars()
            .take_while(char::is_ascii_digit)
            .collect::<String>()
            .parse()
            .unwrap_or_else(|_| panic!("{key} is no number in the log:\n{log}"))
    }

    /// The server's resident memory in KiB (Linux), for the tests that print it.
    pub fn resident_kib(&self) -> Option<u64> {
        let status = std::fs::read_to_string(format!("/proc/{}/status", self.child.id())).ok()?;
        let line = status.lines().find(|l| l.starts_with("VmRSS:"))?;
        line.split_whitespace().nth(1)?.parse().ok()
    }

    /// Sends SIGTERM (std cannot without `unsafe`; the `kill` utility can) and returns.
    pub fn terminate(&self) {
        let pid = self.child.id().to_string();
        let sent = Command::new("kill").args(["-TERM", &pid]).status();
        assert!(sent.is_ok_and(|s| s.success()), "kill -TERM {pid}");
    }

    /// The exit status, once the process has exited within `within`; `None` if it still runs.
    pub async fn wait_exit(&mut self, within: Duration) -> Option<ExitStatus> {
        let began = Instant::now();
        while began.elapsed() < within {
            if let Ok(Some(status)) = self.child.try_wait() {
                return Some(status);
            }
            tokio::time::sleep(Duration::from_millis(10)).await;
        }
        None
    }
}

impl Drop for ChildServer {
    fn drop(&mut self) {
        let _ = self.child.kill();
        let _ = self.child.wait();
        let _ = std::fs::remove_dir_all(&self.dir);
    }
}
