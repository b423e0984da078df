//! Spectral data: the metal database and sampling grids.

pub mod database;

pub use database::{check_table, DataError, Database, MetalTable, Provenance};

/// Points start, start + step, … up to and including `stop` (within a
/// relative 1e-9 of a step, so that 380..780 step 10 ends at exactly 780).
/// Each point is computed as start + i·step, without accumulated rounding.
/// The caller guarantees start ≤ stop and step > 0, all finite.
pub fn arange(start: f64, stop: f64, step: f64) -> Vec<f64> {
    let count = range_len(start, stop, step);
    (0..count)
        .map(|i| {
            let x = start + step * i as f64;
            if i + 1 == count && (x - stop).abs() <= 1e-9 * step {
                stop
            } else {
                x
            }
        })
        .collect()
}

/// Number of points [`arange`] yields, computed without allocating (used to
/// refuse oversized requests up front).
pub fn range_len(start: f64, stop: f64, step: f64) -> usize {
    let span = ((stop - start) / step + 1e-9).floor();
    if span.is_finite() && span >= 0.0 {
        (span as usize).saturating_add(1)
    } else {
        1
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn arange_includes_stop_exactly() {
        let g = arange(380.0, 780.0, 10.0);
        assert_eq!(g.len(), 41);
        assert_eq!(g[40], 780.0);
        let a = arange(0.0, 90.0, 0.1);
        assert_eq!(a.len(), 901);
        assert_eq!(a[900], 90.0);
        assert_eq!(arange(5.0, 5.0, 1.0), vec![5.0]);
        assert_eq!(arange(0.0, 1.0, 0.3).len(), 4);
        assert_eq!(range_len(0.0, 1e6, 1e-3), 1_000_000_001);
    }
}
