//! The README's curl examples, executed (issue 13): a server is started on a loopback port, every
//! example runs against it, and each answer is compared with the one the README shows, so the
//! README cannot drift from what the service answers.
//!
//! # The convention
//! - Every ` ```sh ` block that holds a `curl` command is an example; blocks without one (cargo,
//!   docker) are not. A block opts out only with a first line `# not run: <reason>`, visible in
//!   the README (kept for load tests and benchmarks).
//! - The blocks run in README order as one bash script in a temporary folder (so `printf ... >
//!   demo.map` and `M=...` lines serve the lines after them), with `localhost:8080` replaced by
//!   the test server's address and `../shared/` by the checkout's benchmark data. The server is
//!   `gridplan serve` with the sample maps of `maps/` and, for the examples that say they need
//!   the benchmark data, `depot`, `depot_speed` and `TenByTen` from `../shared/robot-maps/`.
//! - The `#` lines right under a command are its shown answer: `# STATUS BODY`, the status
//!   optional (then any 2xx), the body JSON continued over the following `#` lines (joined with
//!   one space, so a string may break at a space) or text (compared line by line). In the JSON,
//!   `...` elides object members, array items or a whole value; numbers are compared to the
//!   digits shown; timing members (`*_time_us`, `*_ms`, `latency`) are ignored
//!   (`common/shown_json.rs`). A trailing `# STATUS` on the command line shows only the status.
//! - A command without a shown answer is only run: it must exit 0 and, when it is a curl
//!   command, answer 2xx.
//!
//! A failure names the README line of the command and of its answer, and the first difference
//! (`stats.path_cost: shown 34.485, answered 34.48528137423857`).
//!
//! Run: `cargo test --test readme_examples` (a few seconds; needs `bash`, `curl` and `jq`).

#[path = "common/shown_json.rs"]
mod shown_json;

use std::io::{Read, Write};
use std::net::{SocketAddr, TcpListener, TcpStream};
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

/// A README command and what the README shows under it.
#[derive(Debug)]
struct Example {
    /// README line of the command's first line.
    line: usize,
    command: String,
    /// README line of the shown answer, and the status and body shown.
    shown: Option<(usize, Option<u16>, Body)>,
}

#[derive(Debug)]
enum Body {
    None,
    Json(String),
    Text(String),
}

/// The marker of a block that is not run.
const OPT_OUT: &str = "# not run: ";

/// The examples of `readme`, and the opted-out blocks' lines and reasons.
fn examples(readme: &str) -> (Vec<Example>, Vec<(usize, String)>) {
    let lines: Vec<&str> = readme.lines().collect();
    let (mut examples, mut opted_out) = (Vec::new(), Vec::new());
    let mut i = 0;
    while i < lines.len() {
        if lines[i].trim_end() != "```sh" {
            i += 1;
            continue;
        }
        let start = i + 1;
        let end = (start..lines.len())
            .find(|&k| lines[k].trim_end() == "```")
            .expect("an unclosed ```sh block");
        i = end + 1;
        let block = &lines[start..end];
        let runs_curl = block
            .iter()
            .any(|l| !l.trim_start().starts_with('#') && l.contains("curl "));
        if !runs_curl {
            continue;
        }
        if let Some(reason) = block[0].strip_prefix(OPT_OUT) {
            assert!(
                !reason.trim().is_empty(),
                "README.md:{start}: an opt-out without a reason"
            );
            opted_out.push((start, reason.trim().to_string()));
            continue;
        }
        examples.extend(commands(block, start + 1));
    }
    (examples, opted_out)
}

/// The commands of a block whose first line is README line `first`.
fn commands(block: &[&str], first: usize) -> Vec<Example> {
    let mut out: Vec<Example> = Vec::new();
    let mut k = 0;
    while k < block.len() {
        let line = block[k];
        if line.trim().is_empty() || line.trim_start().starts_with('#') {
            // A comment that follows no command is a remark (a marker line).
            k += 1;
            continue;
        }
        // The command: its lines up to one that ends outside quotes and without `\` or `|`.
        let mut command = String::new();
        let start = k;
        loop {
            command.push_str(block[k]);
            command.push('\n');
            k += 1;
            let open = in_quotes(&command);
            let trimmed = command.trim_end();
            if k >= block.len() || !(open || trimmed.ends_with('\\') || trimmed.ends_with('|')) {
                break;
            }
        }
        // A trailing `# 204` shows the status only.
        let last = command.trim_end().lines().last().unwrap_or("");
        let mut shown = last
            .rsplit_once(" # ")
            .and_then(|(_, s)| s.trim().parse::<u16>().ok())
            .map(|status| (first + start, Some(status), Body::None));
        let answer: Vec<&str> = block[k..]
            .iter()
            .take_while(|l| l.trim_start().starts_with('#'))
            .copied()
            .collect();
        if !answer.is_empty() {
            shown = Some(shown_answer(&answer, first + k));
            k += answer.len();
        }
        out.push(Example {
            line: first + start,
            command,
            shown,
        });
    }
    out
}

/// Whether `text` ends inside a quoted string (single quotes, `$'...'`, double quotes).
fn in_quotes(text: &str) -> bool {
    let (mut quote, mut escaped) = (None, false);
    let mut previous = ' ';
    for c in text.chars() {
        match quote {
            None if c == '\'' || c == '"' => quote = Some((c, previous == '$')),
            None => {}
            Some((q, ansi)) => {
                if escaped {
                    escaped = false;
                } else if c == '\\' && (q == '"' || ansi) {
                    escaped = true;
                } else if c == q {
                    quote = None;
                }
            }
        }
        previous = c;
    }
    quote.is_some()
}

/// The status and body of the `#` lines `answer`, the first at README line `line`.
fn shown_answer(answer: &[&str], line: usize) -> (usize, Option<u16>, Body) {
    let strip = |l: &str| {
        let l = l.trim_start().trim_start_matches('#');
        l.strip_prefix(' ').unwrap_or(l).trim_end().to_string()
    };
    let first = strip(answer[0]);
    let (status, rest) = match first.split_once(' ') {
        Some((s, rest)) if s.len() == 3 && s.parse::<u16>().is_ok() => {
            (s.parse().ok(), rest.trim().to_string())
        }
        _ if first.len() == 3 && first.parse::<u16>().is_ok() => {
            (first.parse().ok(), String::new())
        }
        _ => (None, first.trim().to_string()),
    };
    let body = if rest.starts_with('{') || rest.starts_with('[') {
        let more = answer[1..].iter().map(|l| strip(l).trim().to_string());
        Body::Json(
            std::iter::once(rest)
                .chain(more)
                .collect::<Vec<_>>()
                .join(" "),
        )
    } else if rest.is_empty() && answer.len() == 1 {
        Body::None
    } else {
        let more = answer[1..].iter().map(|l| strip(l));
        Body::Text(
            std::iter::once(rest)
                .chain(more)
                .collect::<Vec<_>>()
                .join("\n"),
        )
    };
    (line, status, body)
}

/// `gridplan serve` on a free loopback port, killed on drop.
struct Server {
    child: Child,
    addr: SocketAddr,
    log: PathBuf,
}

impl Server {
    fn start(dir: &Path, repo: &Path) -> Self {
        let maps = dir.join("maps");
        std::fs::create_dir_all(&maps).expect("the maps folder");
        let mut served: Vec<PathBuf> = std::fs::read_dir(repo.join("maps"))
            .expect("maps/")
            .map(|e| e.expect("maps/").path())
            .collect();
        let robot = repo.join("../shared/robot-maps");
        for stem in ["depot", "depot_speed", "TenByTen"] {
            for ext in ["yaml", "pgm"] {
                let file = robot.join(format!("{stem}.{ext}"));
                assert!(
                    file.exists(),
                    "the benchmark data: {} is missing",
                    file.display()
                );
                served.push(file);
            }
        }
        for file in served {
            let name = file.file_name().expect("a file name");
            std::fs::copy(&file, maps.join(name)).expect("copy a served map");
        }
        let addr = TcpListener::bind("127.0.0.1:0")
            .and_then(|l| l.local_addr())
            .expect("a free loopback port");
        let log = dir.join("server.log");
        let file = std::fs::File::create(&log).expect("the log file");
        let mut command = Command::new(env!("CARGO_BIN_EXE_gridplan"));
        for (key, _) in std::env::vars().filter(|(k, _)| k.starts_with("GRIDPLAN_")) {
            command.env_remove(key);
        }
        let child = command
            .args(["serve", "--addr", &addr.to_string(), "--maps-dir"])
            .arg(&maps)
            .stdin(Stdio::null())
            .stdout(file.try_clone().expect("the log file"))
            .stderr(file)
            .spawn()
            .expect("start gridplan serve");
        let mut server = Self { child, addr, log };
        server.wait_ready();
        server
    }

    fn wait_ready(&mut self) {
        let began = Instant::now();
        while began.elapsed() < Duration::from_secs(120) {
            if let Ok(Some(status)) = self.child.try_wait() {
                panic!("the server exited ({status}): {}", self.log_text());
            }
            if self.get("/readyz").starts_with("HTTP/1.1 200") {
                return;
            }
            std::thread::sleep(Duration::from_millis(100));
        }
        panic!("the server was not ready within 120 s: {}", self.log_text());
    }

    fn get(&self, path: &str) -> String {
        let Ok(mut stream) = TcpStream::connect(self.addr) else {
            return String::new();
        };
        let request = format!("GET {path} HTTP/1.1\r\nHost: x\r\nConnection: close\r\n\r\n");
        let mut answer = String::new();
        let _ = stream.write_all(request.as_bytes());
        let _ = stream.read_to_string(&mut answer);
        answer
    }

    fn log_text(&self) -> String {
        std::fs::read_to_string(&self.log).unwrap_or_default()
    }
}

impl Drop for Server {
    fn drop(&mut self) {
        let _ = self.child.kill();
        let _ = self.child.wait();
    }
}

/// What one command did: its exit code, its output and the HTTP status of its curl call.
#[derive(Debug, Default, Clone)]
struct Ran {
    exit: Option<i32>,
    stdout: String,
    status: Option<u16>,
}

/// Runs the examples as one bash script in `dir`, against `addr`.
fn run(examples: &[Example], dir: &Path, addr: SocketAddr, repo: &Path) -> Vec<Ran> {
    let shared = repo.join("../shared/");
    let mut script = String::from(
        "curl() { command curl --max-time 60 --write-out \"%{stderr}@@status $__cmd %{http_code}\\n\" \"$@\"; }\n",
    );
    for (i, e) in examples.iter().enumerate() {
        let command = e
            .command
            .replace("localhost:8080", &addr.to_string())
            .replace("../shared/", &shared.to_string_lossy());
        script.push_str(&format!(
            "__cmd={i}; printf '@@begin {i}\\n'\n{command}\nprintf '\\n@@end {i} %d\\n' $?\n"
        ));
    }
    let output = Command::new("bash")
        .arg("-c")
        .arg(&script)
        .current_dir(dir)
        .stdin(Stdio::null())
        .output()
        .expect("run bash");
    let stdout = String::from_utf8_lossy(&output.stdout);
    let stderr = String::from_utf8_lossy(&output.stderr);
    let mut ran = vec![Ran::default(); examples.len()];
    for (i, r) in ran.iter_mut().enumerate() {
        let begin = format!("@@begin {i}\n");
        let end = format!("\n@@end {i} ");
        if let Some(from) = stdout.find(&begin).map(|p| p + begin.len()) {
            if let Some(to) = stdout[from..].find(&end).map(|p| p + from) {
                r.stdout = stdout[from..to].to_string();
                let code = stdout[to + end.len()..].lines().next().unwrap_or("");
                r.exit = code.trim().parse().ok();
            }
        }
        let mark = format!("@@status {i} ");
        r.status = stderr
            .lines()
            .rev()
            .find_map(|l| l.strip_prefix(&mark))
            .and_then(|s| s.trim().parse().ok());
    }
    ran
}

/// Whether the command's run matches what the README shows; `Err` says what differs.
fn check(example: &Example, ran: &Ran) -> Result<(), String> {
    if ran.exit == Some(127) {
        return Err("a command was not found (the examples need bash, curl and jq)".into());
    }
    if ran.exit != Some(0) {
        return Err(format!("exited with {:?}: {}", ran.exit, ran.stdout));
    }
    let (status, body) = match &example.shown {
        None => (None, &Body::None),
        Some((_, status, body)) => (*status, body),
    };
    match (ran.status, status) {
        (None, None) => {}
        (None, Some(s)) => return Err(format!("shown status {s}, but no curl answered")),
        (Some(got), Some(s)) if got != s => {
            return Err(format!("shown status {s}, answered {got}: {}", ran.stdout))
        }
        (Some(got), None) if !(200..300).contains(&got) => {
            return Err(format!(
                "answered {got} where a 2xx is shown: {}",
                ran.stdout
            ))
        }
        _ => {}
    }
    match body {
        Body::None => Ok(()),
        Body::Text(text) => match ran.stdout.trim_end() == text.trim_end() {
            true => Ok(()),
            false => Err(format!("shown text\n{text}\nanswered\n{}", ran.stdout)),
        },
        Body::Json(text) => {
            let shown = shown_json::parse(text).map_err(|e| format!("the shown JSON: {e}"))?;
            let answer: serde_json::Value = serde_json::from_str(&ran.stdout)
                .map_err(|e| format!("the answer is not JSON ({e}): {}", ran.stdout))?;
            shown_json::compare(&shown, &answer, "")
                .map_err(|e| format!("{e}\n  answered: {}", ran.stdout))
        }
    }
}

#[test]
fn every_readme_example_answers_what_the_readme_shows() {
    let repo = PathBuf::from(env!("CARGO_MANIFEST_DIR"));
    let readme = std::fs::read_to_string(repo.join("README.md")).expect("README.md");
    let (examples, opted_out) = examples(&readme);
    let dir = std::env::temp_dir().join(format!("gridplan-readme-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    let work = dir.join("work");
    std::fs::create_dir_all(&work).expect("the work folder");
    let server = Server::start(&dir, &repo);
    let ran = run(&examples, &work, server.addr, &repo);
    let mut failures = Vec::new();
    for (example, ran) in examples.iter().zip(&ran) {
        if let Err(why) = check(example, ran) {
            let answer = match &example.shown {
                Some((line, ..)) => format!(" (answer shown at line {line})"),
                None => String::new(),
            };
            let first = example.command.lines().next().unwrap_or("");
            failures.push(format!(
                "README.md:{}{answer}: `{first}`\n  {why}",
                example.line
            ));
        }
    }
    let shown = examples.iter().filter(|e| e.shown.is_some()).count();
    eprintln!(
        "{} README commands run, {shown} with a shown answer; {} blocks opted out: {opted_out:?}",
        examples.len(),
        opted_out.len()
    );
    drop(server);
    let _ = std::fs::remove_dir_all(&dir);
    assert!(
        failures.is_empty(),
        "{} of {} README examples differ from what the server answers:\n\n{}",
        failures.len(),
        examples.len(),
        failures.join("\n\n")
    );
    // The parser found the examples (a README or parser change that loses them fails here).
    assert!(shown >= 40, "only {shown} shown answers were found");
    assert!(
        opted_out.len() <= 4,
        "opt-outs are for load tests and benchmarks: {opted_out:?}"
    );
}
