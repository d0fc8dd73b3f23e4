//! The committed OpenAPI document as its users use it, against a `gridplan serve` on loopback:
//!
//! - a Python client generated from it by `openapi-python-client` uploads a map, plans a path
//!   and reads a typed error (`tests/openapi/use_client.py`);
//! - `schemathesis` runs every check it has (`--checks all`, stateful links included) over
//!   every operation, with zero failures: a request the document allows is one the server takes
//!   (or refuses for what the map holds, 4xx but never 400), a request it forbids one the server
//!   refuses, and every answer matches its schema (`tests/openapi/schemathesis.toml` and
//!   `hooks.py` say what the document cannot).
//!
//! `.ci/run` installs both tools, pinned, in a virtual environment at `target/openapi-tools`
//! (or `GRIDPLAN_OPENAPI_TOOLS` names another). Without them the tests say so and pass, except
//! in CI (`CI` set), where a missing tool fails them.

use std::io::{Read, Write};
use std::net::{SocketAddr, TcpListener, TcpStream};
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Output, Stdio};
use std::time::{Duration, Instant};

/// Examples per operation and phase: enough to find what the earlier runs found, small enough
/// for about half a minute.
const MAX_EXAMPLES: &str = "20";

/// A fixed seed, so that a CI failure can be replayed.
const SEED: &str = "1";

/// The folder of the tools' executables, or `None` (after saying why) when they are absent
/// outside CI.
fn tools() -> Option<PathBuf> {
    let root = std::env::var_os("GRIDPLAN_OPENAPI_TOOLS")
        .map(PathBuf::from)
        .unwrap_or_else(|| Path::new(env!("CARGO_MANIFEST_DIR")).join("target/openapi-tools"));
    let bin = root.join("bin");
    let missing: Vec<&str> = ["schemathesis", "openapi-python-client", "python"]
        .into_iter()
        .filter(|tool| !bin.join(tool).exists())
        .collect();
    if missing.is_empty() {
        return Some(bin);
    }
    let why = format!(
        "{} not found in {} (.ci/run installs them)",
        missing.join(", "),
        bin.display()
    );
    assert!(std::env::var_os("CI").is_none(), "in CI: {why}");
    eprintln!("skipped: {why}");
    None
}

/// A scratch folder of this test under `target/`.
fn scratch(name: &str) -> PathBuf {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("target/openapi-clients")
        .join(name);
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).expect("the scratch folder");
    dir
}

/// `gridplan serve` on a free loopback port with the sample maps of `maps/`; killed on drop.
struct Server {
    child: Child,
    addr: SocketAddr,
}

impl Server {
    fn start(log: &Path) -> Self {
        let addr = TcpListener::bind("127.0.0.1:0")
            .and_then(|l| l.local_addr())
            .expect("a free loopback port");
        let log = std::fs::File::create(log).expect("the server log");
        let child = Command::new(env!("CARGO_BIN_EXE_gridplan"))
            .current_dir(env!("CARGO_MANIFEST_DIR"))
            .args(["serve", "--addr", &addr.to_string(), "--maps-dir", "maps"])
            .env_remove("GRIDPLAN_DATA_DIR")
            .env_remove("GRIDPLAN_API_KEYS")
            .stdin(Stdio::null())
            .stdout(log.try_clone().expect("the server log"))
            .stderr(log)
            .spawn()
            .expect("start the server");
        let server = Self { child, addr };
        let began = Instant::now();
        while !server.ready() {
            assert!(
                began.elapsed() < Duration::from_secs(60),
                "not ready in 60 s"
            );
            std::thread::sleep(Duration::from_millis(20));
        }
        server
    }

    /// Whether `/readyz` answers 200.
    fn ready(&self) -> bool {
        let Ok(mut stream) = TcpStream::connect(self.addr) else {
            return false;
        };
        let request = "GET /readyz HTTP/1.1\r\nHost: localhost\r\nConnection: close\r\n\r\n";
        let mut answer = String::new();
        stream.write_all(request.as_bytes()).is_ok()
            && stream.read_to_string(&mut answer).is_ok()
            && answer.starts_with("HTTP/1.1 200")
    }

    fn url(&self) -> String {
        format!("http://{}", self.addr)
    }
}

impl Drop for Server {
    fn drop(&mut self) {
        let _ = self.child.kill();
        let _ = self.child.wait();
    }
}

/// Runs `command`, failing the test with its output unless it succeeds.
fn run(command: &mut Command, what: &str) -> Output {
    let output = command.output().unwrap_or_else(|e| panic!("{what}: {e}"));
    assert!(
        output.status.success(),
        "{what} failed ({}):\n{}\n{}",
        output.status,
        String::from_utf8_lossy(&output.stdout),
        String::from_utf8_lossy(&output.stderr)
    );
    output
}

fn committed_document() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("openapi/openapi.json")
}

fn support(file: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/openapi")
        .join(file)
}

#[test]
fn a_generated_python_client_uploads_plans_and_reads_a_typed_error() {
    let Some(bin) = tools() else { return };
    let dir = scratch("python-client");
    run(
        Command::new(bin.join("openapi-python-client"))
            .current_dir(&dir)
            .args([
                "generate",
                "--meta",
                "none",
                "--output-path",
                "gridplan_client",
            ])
            .arg("--path")
            .arg(committed_document()),
        "openapi-python-client generate",
    );
    let server = Server::start(&dir.join("server.log"));
    let output = run(
        Command::new(bin.join("python"))
            .arg(support("use_client.py"))
            .arg(server.url())
            .arg(&dir),
        "the generated client",
    );
    let said = String::from_utf8_lossy(&output.stdout);
    assert!(said.contains("error goal_blocked"), "{said}");
}

#[test]
fn schemathesis_finds_no_failure_in_any_operation() {
    let Some(bin) = tools() else { return };
    let dir = scratch("schemathesis");
    let server = Server::start(&dir.join("server.log"));
    let output = run(
        Command::new(bin.join("schemathesis"))
            // Its cache and reports go in the scratch folder.
            .current_dir(&dir)
            .env("SCHEMATHESIS_HOOKS", "hooks")
            .env("PYTHONPATH", support(""))
            // No `__pycache__` beside the hooks in the source tree.
            .env("PYTHONDONTWRITEBYTECODE", "1")
            .arg("--config-file")
            .arg(support("schemathesis.toml"))
            .arg("run")
            .arg(committed_document())
            .args(["--url", &server.url(), "--checks", "all", "--workers", "1"])
            .args(["--max-examples", MAX_EXAMPLES, "--seed", SEED]),
        "schemathesis",
    );
    let report = String::from_utf8_lossy(&output.stdout);
    // Every operation of the document was tested.
    let document: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(committed_document()).unwrap()).unwrap();
    let operations: usize = document["paths"]
        .as_object()
        .unwrap()
        .values()
        .map(|item| item.as_object().unwrap().len())
        .sum();
    assert!(
        report.contains(&format!("Tested: {operations}")),
        "{report}"
    );
    assert!(!report.contains("Failures:"), "{report}");
}
