//! The limits that protect the server: request size, geometries,
//! wavelengths, values, work and time, all refused up front, before any
//! work (the OpenAPI document, "Limits").

use std::sync::OnceLock;

use crate::model::QuadratureLimits;

/// Limits that protect the server (all refused up front, before any work).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Limits {
    /// Largest request body, bytes (413 beyond).
    pub max_body_bytes: usize,
    /// Most geometries in one request.
    pub max_geometries: usize,
    /// Most wavelengths in one request.
    pub max_wavelengths: usize,
    /// Most result values (geometries × wavelengths).
    pub max_samples: usize,
    /// Most work: geometries × wavelengths × typical quadrature points
    /// ([`super::request::estimated_work`]); by default what the slowest path does within
    /// the time limit on this machine's threads ([`WORK_PER_THREAD_SECOND`]),
    /// so that an admitted request finishes.
    pub max_work: f64,
    /// Quadrature budget per geometry.
    pub quadrature: QuadratureLimits,
    /// Wall-clock limit of one request, seconds.
    pub timeout_s: f64,
    /// Most time the request body may take to arrive, seconds (408 beyond).
    pub body_timeout_s: f64,
}

impl Limits {
    /// The limits of a job (`Prefer: respond-async`) that may compute for
    /// `timeout_s`: the time limit, and the work limit in proportion.
    pub fn for_jobs(&self, timeout_s: f64) -> Limits {
        Limits {
            max_work: self.max_work * timeout_s / self.timeout_s,
            timeout_s,
            ..*self
        }
    }
}

/// Evaluations (as [`super::request::estimated_work`] counts them) one thread does in a
/// second on the slowest path, point-source scans: about 1.25·10⁷ measured
/// on the 2-core development machine (BENCHMARKS.md), rounded down.
pub const WORK_PER_THREAD_SECOND: f64 = 1e7;

/// The processors this process may run on, asked of the system once:
/// `available_parallelism` reads the cgroup's files (tens of µs a call),
/// which every `Limits::default()` in a loop would otherwise pay.
fn available_threads() -> usize {
    static THREADS: OnceLock<usize> = OnceLock::new();
    *THREADS.get_or_init(|| std::thread::available_parallelism().map_or(1, |n| n.get()))
}

impl Default for Limits {
    fn default() -> Self {
        const TIMEOUT_S: f64 = 60.0;
        let threads = available_threads();
        Limits {
            max_body_bytes: 4 << 20,
            max_geometries: 1_000_000,
            max_wavelengths: 4_001,
            max_samples: 4_000_000,
            max_work: WORK_PER_THREAD_SECOND * threads as f64 * TIMEOUT_S,
            quadrature: QuadratureLimits::default(),
            timeout_s: TIMEOUT_S,
            body_timeout_s: 30.0,
        }
    }
}
