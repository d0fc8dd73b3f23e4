//! The Dockerfile's promises, checked without a container engine (none runs here): what it
//! copies exists and passes `.dockerignore`; base images are pinned; the user is numeric; the
//! health check is the binary's own `healthcheck` and nothing installs `curl`; the binary is
//! stripped for the image only; and the binary, run the way the image runs it — its `ENV`, from
//! a copy of its working directory, as its unprivileged `USER` when the test runs as root —
//! serves `/readyz` with the sample maps, which `gridplan healthcheck` reports (and a closed
//! port it does not).
//!
//! Not verified here: that the image builds, that the pinned tags exist, the image size, and
//! Docker's own handling of `HEALTHCHECK` and `VOLUME`.

use std::collections::BTreeMap;
use std::net::TcpListener;
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Output, Stdio};
use std::time::{Duration, Instant};

const BIN: &str = env!("CARGO_BIN_EXE_gridplan");

/// One instruction of the Dockerfile: keyword and arguments, continuation lines joined.
fn instructions() -> Vec<(String, String)> {
    let text = std::fs::read_to_string("Dockerfile").expect("Dockerfile");
    let mut out = Vec::new();
    let mut current = String::new();
    for line in text.lines() {
        let line = line.trim();
        if current.is_empty() && (line.is_empty() || line.starts_with('#')) {
            continue;
        }
        match line.strip_suffix('\\') {
            Some(head) => current.push_str(head),
            None => {
                current.push_str(line);
                let (keyword, args) = current.split_once(' ').unwrap_or((&current, ""));
                out.push((keyword.to_uppercase(), args.trim().to_string()));
                current.clear();
            }
        }
    }
    out
}

/// The instructions of the last stage (the image that ships).
fn run_stage() -> Vec<(String, String)> {
    let all = instructions();
    let last_from = all.iter().rposition(|(k, _)| k == "FROM").expect("a FROM");
    all[last_from..].to_vec()
}

/// `KEY=value` pairs of the run stage's `ENV` lines.
fn image_env() -> BTreeMap<String, String> {
    run_stage()
        .iter()
        .filter(|(k, _)| k == "ENV")
        .flat_map(|(_, args)| {
            args.split_whitespace()
                .filter_map(|pair| pair.split_once('='))
                .map(|(k, v)| (k.to_string(), v.trim_matches('"').to_string()))
                .collect::<Vec<_>>()
        })
        .collect()
}

fn one(stage: &[(String, String)], keyword: &str) -> String {
    let found: Vec<_> = stage.iter().filter(|(k, _)| k == keyword).collect();
    assert_eq!(found.len(), 1, "one {keyword} in the run stage");
    found[0].1.clone()
}

#[test]
fn what_the_dockerfile_copies_exists_and_is_in_the_build_context() {
    let ignore =
        std::fs::read_to_string(".dockerignore").expect(".dockerignore beside the Dockerfile");
    let lines: Vec<&str> = ignore
        .lines()
        .map(str::trim)
        .filter(|l| !l.is_empty() && !l.starts_with('#'))
        .collect();
    // Everything out, then what the build needs back in: so `target/` can never slip in.
    assert_eq!(lines.first(), Some(&"*"), "{ignore}");
    let included: Vec<&str> = lines[1..]
        .iter()
        .map(|l| l.strip_prefix('!').expect("only re-inclusions after `*`"))
        .map(|l| l.trim_end_matches('/'))
        .collect();
    let mut copied = 0;
    for (keyword, args) in instructions() {
        if keyword != "COPY" || args.starts_with("--from") {
            continue;
        }
        let parts: Vec<&str> = args.split_whitespace().collect();
        for source in &parts[..parts.len() - 1] {
            assert!(Path::new(source).exists(), "COPY {source}: no such path");
            let name = source.trim_end_matches('/');
            assert!(
                included.contains(&name),
                "COPY {source} is excluded by .dockerignore"
            );
            copied += 1;
        }
    }
    assert!(copied >= 4, "Cargo.toml, Cargo.lock, src, maps");
    assert!(!included.contains(&"target"));
}

#[test]
fn images_are_pinned_the_user_is_numeric_and_the_health_check_needs_no_curl() {
    let text = std::fs::read_to_string("Dockerfile").unwrap();
    for (keyword, args) in instructions() {
        if keyword == "FROM" {
            let image = args.split_whitespace().next().unwrap();
            let tag = image.split_once(':').map_or("", |(_, t)| t);
            // A full version such as 1.95.0 or 12.12, never `latest` or a floating major.
            let version = tag.split('-').next().unwrap_or("");
            assert!(
                version.split('.').count() >= 2
                    && version.split('.').all(|p| p.parse::<u32>().is_ok()),
                "FROM {image} is not pinned to a version"
            );
        }
    }
    let stage = run_stage();
    let user = one(&stage, "USER");
    assert!(
        user.split(':')
            .all(|id| id.parse::<u32>().is_ok_and(|id| id != 0)),
        "USER {user} is not a numeric unprivileged id"
    );
    let health = one(&stage, "HEALTHCHECK");
    assert!(
        health.contains("\"/usr/local/bin/gridplan\", \"healthcheck\""),
        "{health}"
    );
    assert!(!text.contains("curl"), "nothing needs curl");
    assert!(!stage
        .iter()
        .any(|(k, a)| k == "RUN" && a.contains("apt-get install")));
    // Stripped in the image's build only (the release profile keeps its line tables).
    let env: String = instructions()
        .iter()
        .filter(|(k, _)| k == "ENV")
        .map(|(_, a)| a.clone())
        .collect();
    assert!(env.contains("CARGO_PROFILE_RELEASE_STRIP=true"), "{env}");
    let manifest = std::fs::read_to_string("Cargo.toml").unwrap();
    assert!(
        !manifest.contains("strip = true"),
        "strip belongs to the image build"
    );
}

/// `gridplan healthcheck` with `env`, the image's environment; its output.
fn healthcheck(env: &BTreeMap<String, String>, extra: &[&str]) -> Output {
    let mut command = Command::new(BIN);
    command.arg("healthcheck").args(extra).env_clear().envs(env);
    command.output().expect("running gridplan healthcheck")
}

/// The image's `/app`, rebuilt in a temporary folder: `maps/` copied as `COPY maps ./maps`
/// does, and an empty data folder owned by the image's user.
struct ImageRoot(PathBuf);

impl ImageRoot {
    fn new(uid: Option<(u32, u32)>) -> Self {
        let root = std::env::temp_dir().join(format!("gridplan-container-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&root);
        let app = root.join("app");
        std::fs::create_dir_all(app.join("maps")).unwrap();
        std::fs::create_dir_all(app.join("data")).unwrap();
        for entry in std::fs::read_dir("maps").unwrap() {
            let path = entry.unwrap().path();
            std::fs::copy(&path, app.join("maps").join(path.file_name().unwrap())).unwrap();
        }
        if let Some((uid, gid)) = uid {
            std::os::unix::fs::chown(app.join("data"), Some(uid), Some(gid)).unwrap();
        }
        Self(root)
    }

    /// A path of the image (`/app/...`) inside this folder.
    fn at(&self, image_path: &str) -> PathBuf {
        self.0.join(image_path.trim_start_matches('/'))
    }
}

impl Drop for ImageRoot {
    fn drop(&mut self) {
        let _ = std::fs::remove_dir_all(&self.0);
    }
}

struct Server(Child);

impl Drop for Server {
    fn drop(&mut self) {
        let _ = self.0.kill();
        let _ = self.0.wait();
    }
}

fn free_port() -> u16 {
    TcpListener::bind("127.0.0.1:0")
        .unwrap()
        .local_addr()
        .unwrap()
        .port()
}

#[test]
fn the_binary_run_as_the_image_runs_it_is_ready_with_the_sample_maps() {
    let stage = run_stage();
    let workdir = one(&stage, "WORKDIR");
    let user = one(&stage, "USER");
    let entrypoint: Vec<String> = serde_json::from_str(&one(&stage, "ENTRYPOINT")).unwrap();
    let cmd: Vec<String> = serde_json::from_str(&one(&stage, "CMD")).unwrap();
    assert_eq!(
        entrypoint,
        ["/usr/local/bin/gridplan"],
        "the image runs the binary itself"
    );

    let is_root = std::fs::read_to_string("/proc/self/status")
        .unwrap_or_default()
        .lines()
        .any(|l| l.starts_with("Uid:") && l.split_whitespace().nth(1) == Some("0"));
    let ids: Vec<u32> = user.split(':').map(|id| id.parse().unwrap()).collect();
    let (uid, gid) = (ids[0], *ids.get(1).unwrap_or(&ids[0]));
    let setpriv = Path::new("/usr/bin/setpriv").exists();
    let as_user = is_root && setpriv;
    if !is_root {
        println!("not root: the server runs as this (unprivileged) user, not as USER {user}");
    } else if !setpriv {
        println!("no setpriv (util-linux): the server runs as root, not as USER {user}");
    }
    let root = ImageRoot::new(as_user.then_some((uid, gid)));

    // The image's environment, its paths moved into the rebuilt /app; the port is a free one
    // (the image's 8080 may be taken here), on loopback.
    let port = free_port();
    let mut env: BTreeMap<String, String> = image_env()
        .into_iter()
        .map(|(k, v)| {
            let v = if v.starts_with("/app") {
                root.at(&v).display().to_string()
            } else {
                v
            };
            (k, v)
        })
        .collect();
    assert_eq!(
        env.get("GRIDPLAN_ADDR").map(String::as_str),
        Some("0.0.0.0:8080")
    );
    env.insert("GRIDPLAN_ADDR".into(), format!("127.0.0.1:{port}"));
    env.insert("PATH".into(), "/usr/bin:/bin".into());

    let mut command = if as_user {
        let mut c = Command::new("/usr/bin/setpriv");
        c.args([
            &format!("--reuid={uid}"),
            &format!("--regid={gid}"),
            "--clear-groups",
            "--",
            BIN,
        ]);
        c
    } else {
        Command::new(BIN)
    };
    command
        .args(&cmd)
        .env_clear()
        .envs(&env)
        .current_dir(root.at(&workdir))
        .stdout(Stdio::null())
        .stderr(Stdio::piped());
    let server = Server(command.spawn().expect("starting the server"));

    // Polled as Docker would: the health check until it passes.
    let deadline = Instant::now() + Duration::from_secs(60);
    let mut last = None;
    while Instant::now() < deadline {
        let output = healthcheck(&env, &[]);
        if output.status.success() {
            last = None;
            break;
        }
        last = Some(String::from_utf8_lossy(&output.stderr).into_owned());
        std::thread::sleep(Duration::from_millis(100));
    }
    assert!(last.is_none(), "never ready: {last:?}");

    // Ready with every sample map, served under its file stem.
    for entry in std::fs::read_dir("maps").unwrap() {
        let path = entry.unwrap().path();
        let stem = path.file_stem().unwrap().to_str().unwrap().to_string();
        let output = healthcheck(&env, &["--path", &format!("/maps/{stem}")]);
        assert!(output.status.success(), "map {stem}: {:?}", output);
    }
    if as_user {
        let status = std::fs::read_to_string(format!("/proc/{}/status", server.0.id())).unwrap();
        let uid_line = status.lines().find(|l| l.starts_with("Uid:")).unwrap();
        assert_eq!(
            uid_line.split_whitespace().nth(1),
            Some(uid.to_string().as_str()),
            "{uid_line}"
        );
    }
    drop(server);

    // A closed port is unhealthy.
    let closed = free_port();
    let output = healthcheck(&env, &["--addr", &format!("127.0.0.1:{closed}")]);
    assert_eq!(output.status.code(), Some(1), "{output:?}");
    assert!(
        String::from_utf8_lossy(&output.stderr).contains("cannot connect"),
        "{output:?}"
    );
}
