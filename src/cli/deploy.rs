//! `gridplan deploy kubernetes|compose`: prints the files that run replicas sharing their maps
//! through Redis (`--store`), the way `gridplan openapi` prints the API. The repository's top
//! level is fixed, so the files are generated from the binary rather than kept beside it; the
//! tests validate them against the Kubernetes schemas and the Compose specification.
//!
//! Every replica answers for every map because a map's id is derived from its content and the
//! store holds each upload under that id: whichever replica the load balancer picks reads it
//! through on a miss.

use super::{deploy_compose as compose, deploy_kubernetes as kubernetes};
use clap::{Args, Subcommand};

/// Arguments of `gridplan deploy`.
#[derive(Debug, Clone, Args)]
pub struct DeployArgs {
    /// What to print.
    #[command(subcommand)]
    pub target: DeployTarget,
}

/// The deployment files `gridplan deploy` can print.
#[derive(Debug, Clone, Subcommand)]
pub enum DeployTarget {
    /// Kubernetes manifests: a Secret holding the Redis URL, a Deployment with liveness and
    /// readiness probes and resource requests and limits, a Service, a HorizontalPodAutoscaler
    /// and a PodDisruptionBudget.
    Kubernetes(KubernetesArgs),
    /// A Compose file: three replicas, Redis and nginx balancing round robin over them.
    Compose(ComposeArgs),
}

/// Arguments of `gridplan deploy kubernetes`.
#[derive(Debug, Clone, Args)]
pub struct KubernetesArgs {
    /// The container image (built from the repository's Dockerfile).
    #[arg(long, default_value = "gridplan:latest")]
    pub image: String,
    /// Replicas at rest: the Deployment's count and the autoscaler's minimum.
    #[arg(long, default_value_t = 3, value_parser = clap::value_parser!(u32).range(2..=100))]
    pub replicas: u32,
    /// The autoscaler's maximum.
    #[arg(long, default_value_t = 10, value_parser = clap::value_parser!(u32).range(2..=1000))]
    pub max_replicas: u32,
    /// The Redis URL written into the Secret (`redis://HOST:PORT/DB` or `rediss://…`).
    #[arg(long, default_value = "redis://redis:6379/0")]
    pub store: String,
}

/// Arguments of `gridplan deploy compose`.
#[derive(Debug, Clone, Args)]
pub struct ComposeArgs {
    /// The container image (built from the repository's Dockerfile).
    #[arg(long, default_value = "gridplan:latest")]
    pub image: String,
    /// The host port nginx listens on.
    #[arg(long, default_value_t = 8080)]
    pub port: u16,
}

/// The text `gridplan deploy` prints, or why the arguments do not make a deployment.
pub fn deploy_text(args: &DeployArgs) -> Result<String, String> {
    match &args.target {
        DeployTarget::Kubernetes(k) => {
            if k.max_replicas < k.replicas {
                return Err(format!(
                    "--max-replicas {} is below --replicas {}",
                    k.max_replicas, k.replicas
                ));
            }
            check_store_url(&k.store)?;
            Ok(kubernetes::manifests(k))
        }
        DeployTarget::Compose(c) => Ok(compose::file(c)),
    }
}

fn check_store_url(url: &str) -> Result<(), String> {
    crate::store::SharedStore::open(url, None)
        .map(|_| ())
        .map_err(|e| e.to_string())
}

/// `value` as a double-quoted YAML scalar (valid JSON too), safe for any text.
pub(super) fn quoted(value: &str) -> String {
    serde_json::Value::from(value).to_string()
}
