//! Built catenary models shared between runs: a study builds each distinct catenary once, and
//! `ctsim validate` builds one model for both speeds (the model depends on the catenary and
//! the time step only, not on the speed or the pantographs).

use std::sync::{Arc, Mutex, OnceLock};

use super::{CatenaryError, CatenaryModel, CatenaryParams};

/// One entry: the key and the model, built by the first run that asks for it.
type Entry = (
    CatenaryParams,
    f64,
    Arc<OnceLock<Result<Arc<CatenaryModel>, CatenaryError>>>,
);

/// Catenary models by (parameters, time step), each built once, on the first request;
/// concurrent requests for a model being built wait for it. Thread-safe.
#[derive(Debug, Default)]
pub struct ModelCache {
    entries: Mutex<Vec<Entry>>,
}

impl ModelCache {
    /// An empty cache.
    pub fn new() -> Self {
        Self::default()
    }

    /// The model of `params` at time step `dt`, built now if no run has asked for it yet.
    pub fn get(
        &self,
        params: &CatenaryParams,
        dt: f64,
    ) -> Result<Arc<CatenaryModel>, CatenaryError> {
        let cell = {
            let mut entries = self.entries.lock().unwrap_or_else(|e| e.into_inner());
            match entries.iter().find(|(p, d, _)| p == params && *d == dt) {
                Some((_, _, cell)) => cell.clone(),
                None => {
                    let cell = Arc::new(OnceLock::new());
                    entries.push((params.clone(), dt, cell.clone()));
                    cell
                }
            }
        };
        // Built outside the lock: requests for other models go on meanwhile.
        cell.get_or_init(|| CatenaryModel::new(params, dt).map(Arc::new))
            .clone()
    }

    /// Number of distinct models asked for.
    pub fn len(&self) -> usize {
        self.entries.lock().unwrap_or_else(|e| e.into_inner()).len()
    }

    /// Whether no model was asked for.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn small() -> CatenaryParams {
        CatenaryParams {
            spans: 2,
            terms_per_span: 6,
            messenger_terms_per_span: 6,
            ..CatenaryParams::paper()
        }
    }

    #[test]
    fn one_model_per_catenary_and_time_step() {
        let cache = ModelCache::new();
        let a = cache.get(&small(), 1e-4).unwrap();
        let b = cache.get(&small(), 1e-4).unwrap();
        assert!(Arc::ptr_eq(&a, &b));
        let other_dt = cache.get(&small(), 2e-4).unwrap();
        assert!(!Arc::ptr_eq(&a, &other_dt));
        let mut p = small();
        p.droppers.stiffness *= 2.0;
        let other = cache.get(&p, 1e-4).unwrap();
        assert!(!Arc::ptr_eq(&a, &other));
        assert_eq!(cache.len(), 3);
    }

    #[test]
    fn concurrent_requests_share_the_model_built_once() {
        let cache = ModelCache::new();
        let models: Vec<_> = std::thread::scope(|s| {
            let handles: Vec<_> = (0..4)
                .map(|_| s.spawn(|| cache.get(&small(), 1e-4)))
                .collect();
            handles
                .into_iter()
                .map(|h| h.join().unwrap().unwrap())
                .collect()
        });
        assert!(models.windows(2).all(|w| Arc::ptr_eq(&w[0], &w[1])));
        assert_eq!(cache.len(), 1);
    }

    #[test]
    fn an_invalid_catenary_is_an_error_every_time() {
        let cache = ModelCache::new();
        let mut p = small();
        p.droppers.compressive_factor = 1.0;
        assert!(cache.get(&p, 1e-4).is_err());
        assert!(cache.get(&p, 1e-4).is_err());
    }
}
