//! One feasibility map per layout, task variant and safety distance (issue 33), built the first
//! time a run, the classification or a figure needs it and shared by every method and run of
//! that layout after (the map is a pure function of its key, so which thread builds it does
//! not change a byte).

use std::collections::BTreeMap;
use std::sync::{Arc, Mutex, OnceLock};

use planner::feasibility::FeasibilityMap;

/// What a map depends on: the layout, the circle (speed and radius), the teaching points and
/// the safety distance's bits.
pub type MapKey = (String, usize, usize, u64);

/// A map built once and shared.
#[derive(Clone, Debug)]
pub struct MapHandle(Arc<OnceLock<FeasibilityMap>>);

impl std::ops::Deref for MapHandle {
    type Target = FeasibilityMap;
    fn deref(&self) -> &FeasibilityMap {
        self.0.get().expect("a handle is handed out built")
    }
}

/// The maps of one scenario.
#[derive(Default)]
pub struct MapCache {
    maps: Mutex<BTreeMap<MapKey, Arc<OnceLock<FeasibilityMap>>>>,
}

impl std::fmt::Debug for MapCache {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let n = self.maps.lock().map(|m| m.len()).unwrap_or(0);
        write!(f, "MapCache({n} maps)")
    }
}

impl MapCache {
    /// The map of `key`, built by `build` if nobody has built it yet (others asking for the
    /// same key meanwhile wait for it; other keys do not).
    pub fn get(&self, key: MapKey, build: impl FnOnce() -> FeasibilityMap) -> MapHandle {
        let cell = {
            let mut maps = self.maps.lock().unwrap_or_else(|e| e.into_inner());
            maps.entry(key).or_default().clone()
        };
        cell.get_or_init(build);
        MapHandle(cell)
    }

    /// Keeps a map built elsewhere (the classification of generated layouts at load).
    pub fn insert(&self, key: MapKey, map: FeasibilityMap) {
        let cell = OnceLock::new();
        let _ = cell.set(map);
        self.maps.lock().unwrap_or_else(|e| e.into_inner()).insert(key, Arc::new(cell));
    }
}

/// The key of a map.
pub fn key(layout: &str, circle: usize, teaching_points: usize, safety_distance_m: f64) -> MapKey {
    (layout.to_string(), circle, teaching_points, safety_distance_m.to_bits())
}
