//! `gridplan deploy kubernetes|compose`: the printed files pass the Kubernetes schemas
//! (`kubernetes-validate --strict`, which bundles them) and the Compose specification's schema
//! (`check-jsonschema --builtin-schema vendor.compose-spec`, which vendors it), both from PyPI,
//! pinned and installed by `.ci/run`. Without the tools the validations skip with a reason,
//! unless `CI` is set. The content checks below run everywhere.

use std::path::PathBuf;
use std::process::{Command, Output, Stdio};

fn gridplan(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_gridplan"))
        .args(args)
        .stdin(Stdio::null())
        .output()
        .expect("run gridplan")
}

fn printed(args: &[&str]) -> String {
    let out = gridplan(args);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    String::from_utf8(out.stdout).expect("UTF-8")
}

/// Whether `tool` can run; if not, skips (prints why) or, under CI, fails.
fn have(tool: &str) -> bool {
    let found = Command::new(tool)
        .arg("--version")
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .status()
        .is_ok_and(|s| s.success());
    if !found {
        assert!(
            std::env::var_os("CI").is_none(),
            "{tool} is not installed; .ci/run installs it"
        );
        eprintln!("skipped: {tool} is not installed (pip install {tool})");
    }
    found
}

/// Writes `text` to a temporary file named `name`; the path.
fn temp_file(name: &str, text: &str) -> PathBuf {
    let path = std::env::temp_dir().join(format!("gridplan-deploy-{}-{name}", std::process::id()));
    std::fs::write(&path, text).unwrap();
    path
}

/// Runs `tool args… file`; its exit status and output.
fn validate(tool: &str, args: &[&str], name: &str, text: &str) -> (bool, String) {
    let file = temp_file(name, text);
    let out = Command::new(tool)
        .args(args)
        .arg(&file)
        .stdin(Stdio::null())
        .output()
        .expect("run the validator");
    let _ = std::fs::remove_file(&file);
    let said = format!(
        "{}{}",
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr)
    );
    (out.status.success(), said)
}

#[test]
fn the_kubernetes_manifests_hold_every_object_the_issue_names() {
    let text = printed(&["deploy", "kubernetes"]);
    for kind in [
        "kind: Secret",
        "kind: Deployment",
        "kind: Service",
        "kind: HorizontalPodAutoscaler",
        "kind: PodDisruptionBudget",
    ] {
        assert!(text.contains(kind), "no {kind}:\n{text}");
    }
    for probe in [
        "livenessProbe:\n            httpGet:\n              path: /healthz",
        "readinessProbe:\n            httpGet:\n              path: /readyz",
    ] {
        assert!(text.contains(probe), "no {probe}");
    }
    assert!(text.contains(
        "secretKeyRef:\n                  name: gridplan-store\n                  key: url"
    ));
    assert!(text.contains("requests:") && text.contains("limits:"));
    let custom = printed(&[
        "deploy",
        "kubernetes",
        "--image",
        "registry.example/gridplan:1.2",
        "--replicas",
        "4",
    ]);
    assert!(custom.contains("image: \"registry.example/gridplan:1.2\""));
    assert!(custom.contains("replicas: 4") && custom.contains("minReplicas: 4"));
    assert!(custom.contains("minAvailable: 3"));
}

#[test]
fn the_kubernetes_manifests_pass_the_kubernetes_schemas() {
    if !have("kubernetes-validate") {
        return;
    }
    let text = printed(&["deploy", "kubernetes"]);
    let (ok, said) = validate("kubernetes-validate", &["--strict"], "k8s.yaml", &text);
    assert!(ok, "{said}");
    assert_eq!(said.matches(" passed for resource ").count(), 5, "{said}");
    // The validator can fail: a misspelt field is refused.
    let broken = text.replace("minAvailable:", "minAvailible:");
    let (ok, said) = validate(
        "kubernetes-validate",
        &["--strict"],
        "k8s-bad.yaml",
        &broken,
    );
    assert!(!ok, "a misspelt field passed: {said}");
}

#[test]
fn the_compose_file_passes_the_compose_specification() {
    let text = printed(&["deploy", "compose"]);
    for part in [
        "  redis:",
        "  gridplan:",
        "  nginx:",
        "replicas: 3",
        "GRIDPLAN_STORE: \"redis://redis:6379/0\"",
        "server gridplan:8080;",
    ] {
        assert!(text.contains(part), "no {part}:\n{text}");
    }
    if !have("check-jsonschema") {
        return;
    }
    let args = ["--builtin-schema", "vendor.compose-spec"];
    let (ok, said) = validate("check-jsonschema", &args, "compose.yaml", &text);
    assert!(ok, "{said}");
    let broken = text.replace("    image: \"redis", "    imagex: \"redis");
    let (ok, said) = validate("check-jsonschema", &args, "compose-bad.yaml", &broken);
    assert!(!ok, "an unknown key passed: {said}");
}

#[test]
fn deploy_refuses_arguments_that_make_no_deployment() {
    let out = gridplan(&[
        "deploy",
        "kubernetes",
        "--replicas",
        "5",
        "--max-replicas",
        "3",
    ]);
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("--max-replicas 3 is below --replicas 5"));
    let out = gridplan(&["deploy", "kubernetes", "--store", "http://not-redis"]);
    assert_eq!(
        out.status.code(),
        Some(2),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
}
