//! The fast path's fits of F, kept across requests ([`FitCache`]).

use std::sync::{Arc, Mutex};

use foldhash::HashMap;
use rayon::prelude::*;

use crate::cache_stats::CacheStats;
use crate::model::fresnel::FresnelIndex;
use crate::model::fresnel_fit::FresnelFit;

/// Most fits a [`FitCache`] holds; when it is full it is cleared (~150
/// bytes an entry, ~2.5 MB full).
pub const FIT_CACHE_ENTRIES: usize = 16_384;

/// Fits of F by relative index, kept across requests: fitting is ~18 µs a
/// wavelength and print workflows repeat their metals and grids, so a
/// server keeps one in its state and a one-off caller makes its own. Keyed
/// by the index's defining numbers by their bits ([`FresnelIndex::key`]:
/// (n − 1)(n + 1) − κ² and nκ of the relative index), each entry F's fit or
/// `None` when no series meets its bound; bounded by [`FIT_CACHE_ENTRIES`].
pub struct FitCache {
    fits: Mutex<HashMap<(u64, u64), Option<FresnelFit>>>,
    stats: Arc<CacheStats>,
}

impl Default for FitCache {
    fn default() -> Self {
        FitCache {
            fits: Mutex::default(),
            stats: Arc::new(CacheStats::new("fresnel_fit")),
        }
    }
}

impl FitCache {
    /// An empty cache.
    pub fn new() -> Self {
        FitCache::default()
    }

    /// The lookup counters, shared (a metrics registry reads them).
    pub fn stats(&self) -> Arc<CacheStats> {
        self.stats.clone()
    }

    /// The cached fits of `indices`, `None` where the cache has none.
    pub(super) fn cached(&self, indices: &[FresnelIndex]) -> Vec<Option<Option<FresnelFit>>> {
        match self.fits.lock() {
            Ok(cache) => indices
                .iter()
                .map(|i| cache.get(&i.key()).cloned())
                .collect(),
            Err(_) => vec![None; indices.len()],
        }
    }

    /// The fits of `indices` if the cache holds every one of them.
    pub(crate) fn cached_fits(&self, indices: &[FresnelIndex]) -> Option<Vec<Option<FresnelFit>>> {
        self.cached(indices).into_iter().collect()
    }

    /// The fits of `indices`: from the cache, the missing ones fitted across
    /// the pool and remembered.
    pub(crate) fn fits_of(&self, indices: &[FresnelIndex]) -> Vec<Option<FresnelFit>> {
        let mut fits = self.cached(indices);
        let missing: Vec<usize> = (0..indices.len()).filter(|&j| fits[j].is_none()).collect();
        self.stats
            .add((indices.len() - missing.len()) as u64, missing.len() as u64);
        // One missing fit is made here: the pool would cost more.
        let fitted: Vec<Option<FresnelFit>> = if missing.len() > 1 {
            missing
                .par_iter()
                .map(|&j| FresnelFit::new(indices[j]))
                .collect()
        } else {
            missing
                .iter()
                .map(|&j| FresnelFit::new(indices[j]))
                .collect()
        };
        if let Ok(mut cache) = self.fits.lock() {
            if cache.len() + fitted.len() > FIT_CACHE_ENTRIES {
                cache.clear();
            }
            for (&j, fit) in missing.iter().zip(&fitted) {
                cache.insert(indices[j].key(), fit.clone());
            }
        }
        for (j, fit) in missing.into_iter().zip(fitted) {
            fits[j] = Some(fit);
        }
        fits.into_iter().map(|f| f.flatten()).collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn cached_fits_are_the_fits() {
        let indices: Vec<FresnelIndex> = [(0.2, 3.0), (1.0, 0.0), (0.2, 3.0), (2.29, 3.37)]
            .iter()
            .map(|&(n, k)| FresnelIndex::new(n, k))
            .collect();
        let want: Vec<Option<FresnelFit>> = indices.iter().map(|&i| FresnelFit::new(i)).collect();
        assert!(want[1].is_none(), "n = 1, κ = 0 has no fit");
        // Fitted (and remembered), then from the cache.
        let fits = FitCache::new();
        assert_eq!(fits.fits_of(&indices), want);
        assert_eq!(fits.fits_of(&indices), want);
        assert!(fits.fits.lock().unwrap().contains_key(&indices[3].key()));
        assert_eq!(fits.cached_fits(&indices), Some(want));
    }

    /// A full cache is cleared before it takes more.
    #[test]
    fn the_fit_cache_is_bounded() {
        let fits = FitCache::new();
        fits.fits
            .lock()
            .unwrap()
            .extend((0..FIT_CACHE_ENTRIES as u64).map(|k| ((k, k), None)));
        let index = FresnelIndex::new(2.29, 3.37);
        assert_eq!(fits.fits_of(&[index]), vec![FresnelFit::new(index)]);
        let cache = fits.fits.lock().unwrap();
        assert_eq!(cache.len(), 1);
        assert!(cache.contains_key(&index.key()));
    }
}
