//! Per-client rate limits (`--rate-limit PER_SECOND`, `--rate-burst N`) with `governor`'s
//! keyed GCRA limiter: one budget per API key name, or per client IP address without keys.
//!
//! Requests without a known peer address (driven in process with `oneshot`, where there is no
//! `ConnectInfo`) share one fixed budget, [`UNKNOWN_CLIENT`].

use super::error::ApiError;
use governor::clock::{Clock, DefaultClock};
use governor::{DefaultKeyedRateLimiter, Quota, RateLimiter};
use std::num::NonZeroU32;

/// The budget of requests that carry neither a key name nor a peer address.
pub const UNKNOWN_CLIENT: &str = "unknown-client";

/// The keyed limiter.
pub struct Limiter {
    limiter: DefaultKeyedRateLimiter<String>,
    clock: DefaultClock,
}

impl Limiter {
    /// A limiter allowing `per_second` requests a second per client, in bursts of up to `burst`
    /// (at least one); `None` when `per_second` is zero (rate limiting off).
    pub fn new(per_second: u32, burst: u32) -> Option<Limiter> {
        let rate = NonZeroU32::new(per_second)?;
        let burst = NonZeroU32::new(burst).unwrap_or(rate);
        Some(Limiter {
            limiter: RateLimiter::keyed(Quota::per_second(rate).allow_burst(burst)),
            clock: DefaultClock::default(),
        })
    }

    /// Takes one request from `client`'s budget, or 429 `rate_limited` with the whole seconds
    /// to wait.
    pub fn check(&self, client: &str) -> Result<(), ApiError> {
        // Keys are few and IPs bounded by who talks to us; drop long-idle budgets now and then
        // so that the map does not grow without bound.
        if self.limiter.len() > 10_000 {
            self.limiter.retain_recent();
        }
        let key = client.to_string();
        self.limiter.check_key(&key).map_err(|not_until| {
            let wait = not_until.wait_time_from(self.clock.now());
            let seconds = wait.as_secs() + u64::from(wait.subsec_nanos() > 0);
            ApiError::RateLimited(seconds.max(1))
        })
    }
}
