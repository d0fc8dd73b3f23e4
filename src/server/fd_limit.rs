//! The open-file limit, and the default `--max-connections` derived from it.
//!
//! Every connection is a file descriptor. The soft limit is often far below the hard one (1024
//! against 524 288 on many Linux systems), so the server raises it to the hard limit at
//! start-up, as Go's runtime and nginx (`worker_rlimit_nofile`) do, and keeps its connections
//! below it with room left for the files it opens itself (maps, the data folder, logs).

/// Connections by default are capped at this many, whatever the file limit: an idle
/// connection costs the process about 16 KiB (its task, hyper's read buffer; 260 MiB resident
/// with 16 383 open, measured by `tests/http_connections.rs`), and past this many that adds up
/// to more than a planning service should spend on clients that send nothing.
pub const MAX_DEFAULT_CONNECTIONS: u64 = 16_384;

/// Raises the soft limit on open files to the hard limit; gives the soft limit now in force,
/// or `None` where the platform has no such limit or it cannot be read.
pub fn raise() -> Option<u64> {
    #[cfg(unix)]
    {
        match rlimit::increase_nofile_limit(u64::MAX) {
            Ok(limit) => Some(limit),
            Err(error) => {
                tracing::warn!(%error, "cannot raise the open-file limit; keeping it");
                current()
            }
        }
    }
    #[cfg(not(unix))]
    None
}

/// The soft limit on open files, or `None` where there is none or it cannot be read.
pub fn current() -> Option<u64> {
    #[cfg(unix)]
    {
        rlimit::getrlimit(rlimit::Resource::NOFILE)
            .ok()
            .map(|(soft, _)| soft)
    }
    #[cfg(not(unix))]
    None
}

/// The default `--max-connections` under a soft file limit of `limit`: the limit less a tenth
/// kept for other files (at least 64, at most 1024), between 16 and
/// [`MAX_DEFAULT_CONNECTIONS`]. Without a known limit, the cap.
pub fn default_max_connections(limit: Option<u64>) -> u64 {
    let Some(limit) = limit else {
        return MAX_DEFAULT_CONNECTIONS;
    };
    let headroom = (limit / 10).clamp(64, 1024);
    limit
        .saturating_sub(headroom)
        .clamp(16, MAX_DEFAULT_CONNECTIONS)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_default_leaves_room_for_files_and_stays_capped() {
        assert_eq!(default_max_connections(Some(1024)), 1024 - 102);
        assert_eq!(default_max_connections(Some(20_000)), 16_384);
        assert_eq!(default_max_connections(Some(10_000)), 10_000 - 1000);
        assert_eq!(default_max_connections(Some(256)), 256 - 64);
        assert_eq!(default_max_connections(Some(50)), 16);
        assert_eq!(
            default_max_connections(Some(1 << 20)),
            MAX_DEFAULT_CONNECTIONS
        );
        assert_eq!(default_max_connections(None), MAX_DEFAULT_CONNECTIONS);
    }
}
