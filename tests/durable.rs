//! Durable maps (`--data-dir`): uploads survive a SIGKILL and a restart, deletes too, and a
//! folder holding bad files still starts. Each test runs the built binary as a child process on
//! a free loopback port.

mod common;

use common::*;
use serde_json::json;
use std::net::{SocketAddr, TcpListener};
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

/// How long a server may take to become ready.
const START_PATIENCE: Duration = Duration::from_secs(60);

/// A test's folder (data folder, empty maps folder, logs), removed at the end.
struct Workspace(PathBuf);

impl Workspace {
    fn new(tag: &str) -> Self {
        let path =
            std::env::temp_dir().join(format!("gridplan-durable-{tag}-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&path);
        std::fs::create_dir_all(path.join("maps")).unwrap();
        Self(path)
    }

    fn data(&self) -> PathBuf {
        self.0.join("data")
    }
}

impl Drop for Workspace {
    fn drop(&mut self) {
        let _ = std::fs::remove_dir_all(&self.0);
    }
}

/// A `gridplan serve` child on the workspace's data folder.
struct Server {
    child: Child,
    socket: Socket,
    log: PathBuf,
}

impl Server {
    /// Starts the server (its log in `log_name`) and waits until `/readyz` answers 200.
    async fn start(ws: &Workspace, log_name: &str) -> Self {
        Self::start_with(ws, log_name, &[]).await
    }

    /// [`start`](Self::start) with more command-line arguments.
    async fn start_with(ws: &Workspace, log_name: &str, extra: &[&str]) -> Self {
        let addr: SocketAddr = TcpListener::bind("127.0.0.1:0")
            .and_then(|l| l.local_addr())
            .expect("a free loopback port");
        let log = ws.0.join(log_name);
        let file = std::fs::File::create(&log).unwrap();
        let child = Command::new(env!("CARGO_BIN_EXE_gridplan"))
            .arg("serve")
            .arg("--addr")
            .arg(addr.to_string())
            .arg("--maps-dir")
            .arg(ws.0.join("maps"))
            .arg("--data-dir")
            .arg(ws.data())
            .args(extra)
            .env_remove("GRIDPLAN_DATA_DIR")
            .env("RUST_LOG", "info")
            .stdin(Stdio::null())
            .stdout(file.try_clone().unwrap())
            .stderr(file)
            .spawn()
            .expect("start the server");
        let mut server = Self {
            child,
            socket: Socket(addr),
            log,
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
            tokio::time::sleep(Duration::from_millis(50)).await;
        }
    }

    fn log_text(&self) -> String {
        std::fs::read_to_string(&self.log).unwrap_or_default()
    }

    /// The log once it holds every one of `needles`, or as it is after 5 s: the server writes
    /// its log from a thread of its own, a moment after the line is made.
    async fn log_with(&self, needles: &[&str]) -> String {
        let began = Instant::now();
        loop {
            let log = self.log_text();
            let all = needles.iter().all(|n| log.contains(n));
            if all || began.elapsed() > Duration::from_secs(5) {
                return log;
            }
            tokio::time::sleep(Duration::from_millis(20)).await;
        }
    }

    /// SIGKILL: no shutdown code runs.
    fn kill(mut self) {
        self.child.kill().expect("SIGKILL");
        self.child.wait().unwrap();
    }

    /// SIGTERM, the graceful shutdown, waited for (bounded).
    fn terminate(mut self) {
        let pid = self.child.id().to_string();
        let sent = Command::new("kill").args(["-TERM", &pid]).status();
        assert!(sent.is_ok_and(|s| s.success()), "kill -TERM");
        let began = Instant::now();
        while self.child.try_wait().unwrap().is_none() {
            assert!(
                began.elapsed() < Duration::from_secs(20),
                "no exit on SIGTERM"
            );
            std::thread::sleep(Duration::from_millis(25));
        }
    }
}

impl Drop for Server {
    fn drop(&mut self) {
        let _ = self.child.kill();
        let _ = self.child.wait();
    }
}

fn plan_request(id: &str) -> serde_json::Value {
    json!({"map_id": id, "start": {"x": 0, "y": 0}, "goal": {"x": 4, "y": 2}})
}

async fn upload(socket: &Socket, rows: &[String], name: Option<&str>) -> (u16, String) {
    let reply = match name {
        Some(name) => {
            socket
                .post_json("/maps", &json!({"rows": rows, "name": name}))
                .await
        }
        None => socket.post_text("/maps", &map_text(rows, "\n")).await,
    };
    let status = reply.status.as_u16();
    assert!(
        status == 200 || status == 201,
        "upload: {status} {}",
        reply.text()
    );
    (status, reply.json()["id"].as_str().unwrap().to_string())
}

#[tokio::test]
async fn an_upload_survives_sigkill_and_a_restart() {
    let ws = Workspace::new("kill");
    let server = Server::start(&ws, "first.log").await;
    let (status, id) = upload(&server.socket, &demo(), Some("demo floor")).await;
    assert_eq!(status, 201);
    let before = server.socket.plan(&plan_request(&id)).await.ok(200);
    server.kill();

    let server = Server::start(&ws, "second.log").await;
    let after = server.socket.plan(&plan_request(&id)).await.ok(200);
    assert_eq!(after["path_cost"], before["path_cost"]);
    let info = server.socket.get(&format!("/maps/{id}")).await.ok(200);
    assert_eq!(info["name"], "demo floor", "the name survives too");
    assert_eq!(
        info["pinned"], false,
        "a reloaded map is an ordinary upload"
    );
    // Uploading it again finds it already there.
    assert_eq!(upload(&server.socket, &demo(), None).await.0, 200);
    server.terminate();

    // And a graceful stop keeps it as well.
    let server = Server::start(&ws, "third.log").await;
    server.socket.plan(&plan_request(&id)).await.ok(200);
}

/// A 200 × 200 map with a pattern of obstacles that `seed` shifts: about 0.7 MB with its jump
/// table, so that a 1 MB cache holds one of them and not two.
fn square(seed: usize) -> Vec<String> {
    (0..200)
        .map(|y| {
            (0..200)
                .map(|x| {
                    if (x * 7 + y * 13 + seed) % 23 == 0 {
                        '@'
                    } else {
                        '.'
                    }
                })
                .collect()
        })
        .collect()
}

#[tokio::test]
async fn a_durable_map_the_cache_evicted_is_read_back_on_request() {
    let ws = Workspace::new("evict");
    let server = Server::start_with(&ws, "server.log", &["--cache-bytes", "1000000"]).await;
    let (first_rows, second_rows) = (square(1), square(2));
    let (_, first) = upload(&server.socket, &first_rows, Some("first")).await;
    let (_, second) = upload(&server.socket, &second_rows, None).await;
    let listed = server.socket.get("/maps").await.ok(200);
    let ids: Vec<&str> = listed["maps"]
        .as_array()
        .unwrap()
        .iter()
        .map(|m| m["id"].as_str().unwrap())
        .collect();
    assert!(
        !ids.contains(&first.as_str()),
        "the budget evicts the first map: {ids:?}"
    );
    assert!(ids.contains(&second.as_str()));

    // Evicted from the cache, not lost: a plan and the metadata read it back from the folder.
    let request = json!({"map_id": first, "start": {"x": 1, "y": 1}, "goal": {"x": 198, "y": 198}});
    let plan = server.socket.plan(&request).await.ok(200);
    assert!(plan["stats"]["path_cost"].as_f64().unwrap() > 197.0);
    let info = server.socket.get(&format!("/maps/{first}")).await.ok(200);
    assert_eq!(info["name"], "first", "with its name");
    assert!(server
        .log_with(&["read a durable map back into the cache"])
        .await
        .contains("read a durable map back into the cache"));

    // A deleted map is gone from both, and an id never uploaded stays 404.
    let deleted = server
        .socket
        .send("DELETE", &format!("/maps/{first}"), None)
        .await;
    assert_eq!(deleted.status, 204);
    server
        .socket
        .plan(&request)
        .await
        .error(404, "map_not_found");
    server
        .socket
        .get("/maps/0123456789abcdef")
        .await
        .error(404, "map_not_found");
}

#[tokio::test]
async fn a_durable_map_too_large_for_the_cache_now_is_507_not_404() {
    let ws = Workspace::new("tight");
    let server = Server::start(&ws, "first.log").await;
    let (_, id) = upload(&server.socket, &square(1), None).await;
    server.terminate();
    // Restarted with a cache too small for it: it stays on disk, and asking for it says why.
    let server = Server::start_with(&ws, "second.log", &["--cache-bytes", "100000"]).await;
    server
        .socket
        .get(&format!("/maps/{id}"))
        .await
        .error(507, "cache_full");
    assert!(
        ws.data().join(format!("{id}.map")).is_file(),
        "still on disk"
    );
}

#[tokio::test]
async fn a_delete_survives_a_restart() {
    let ws = Workspace::new("delete");
    let server = Server::start(&ws, "first.log").await;
    let (_, kept) = upload(&server.socket, &demo(), None).await;
    let (_, gone) = upload(&server.socket, &open_rows(6), Some("temporary")).await;
    let deleted = server
        .socket
        .send("DELETE", &format!("/maps/{gone}"), None)
        .await;
    assert_eq!(deleted.status, 204, "{}", deleted.text());
    server.kill();

    let server = Server::start(&ws, "second.log").await;
    server
        .socket
        .get(&format!("/maps/{gone}"))
        .await
        .error(404, "map_not_found");
    server
        .socket
        .plan(&plan_request(&gone))
        .await
        .error(404, "map_not_found");
    server.socket.plan(&plan_request(&kept)).await.ok(200);
    let files = file_names(&ws.data());
    assert_eq!(files, vec![format!("{kept}.map")], "no name file is left");
}

#[tokio::test]
async fn bad_files_in_the_folder_are_skipped_and_logged() {
    let ws = Workspace::new("bad");
    let server = Server::start(&ws, "first.log").await;
    let (_, good) = upload(&server.socket, &demo(), None).await;
    server.kill();

    let data = ws.data();
    let good_text = std::fs::read_to_string(data.join(format!("{good}.map"))).unwrap();
    std::fs::write(
        data.join("00000000deadbeef.map"),
        "type octile\nheight 2\nwid",
    )
    .unwrap();
    // A real map under a name that is not its content id.
    std::fs::write(data.join("0123456789abcdef.map"), &good_text).unwrap();
    let temp = data.join(format!(".{good}.map.1-7.tmp"));
    std::fs::write(&temp, "type octile\nhei").unwrap();
    std::fs::write(data.join("README.txt"), "not a map").unwrap();

    let server = Server::start(&ws, "second.log").await;
    server.socket.plan(&plan_request(&good)).await.ok(200);
    for bad in ["00000000deadbeef", "0123456789abcdef"] {
        server
            .socket
            .get(&format!("/maps/{bad}"))
            .await
            .error(404, "map_not_found");
    }
    let list = server.socket.get("/maps").await.ok(200);
    assert_eq!(list["maps"].as_array().unwrap().len(), 1, "{list}");
    assert!(!temp.exists(), "the leftover temp file is removed");
    let log = server
        .log_with(&[
            "removed a leftover temporary file",
            "00000000deadbeef.map",
            "0123456789abcdef.map",
            "README.txt",
        ])
        .await;
    for file in ["00000000deadbeef.map", "0123456789abcdef.map", "README.txt"] {
        assert!(
            log.lines()
                .any(|l| l.contains("ERROR") && l.contains(file) && l.contains("skipped")),
            "no error logged for {file}:\n{log}"
        );
    }
    assert!(log.contains("removed a leftover temporary file"), "{log}");
}

#[tokio::test]
async fn a_failed_write_answers_storage_failed_never_201() {
    let ws = Workspace::new("fail");
    let server = Server::start(&ws, "first.log").await;
    // The data folder is replaced by a file: every save must fail.
    std::fs::remove_dir_all(ws.data()).unwrap();
    std::fs::write(ws.data(), "in the way").unwrap();
    let reply = server
        .socket
        .post_text("/maps", &map_text(&demo(), "\n"))
        .await;
    reply.error(507, "storage_failed");
    let list = server.socket.get("/maps").await.ok(200);
    assert!(
        list["maps"].as_array().unwrap().is_empty(),
        "nothing is served unsaved"
    );
    assert!(server
        .log_with(&["cannot save the map durably"])
        .await
        .contains("cannot save the map durably"));
}

fn file_names(dir: &Path) -> Vec<String> {
    let mut names: Vec<String> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    names.sort();
    names
}
