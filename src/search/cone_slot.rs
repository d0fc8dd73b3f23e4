//! Where a map keeps `theta_star`'s [`ConeClearance`]: built by the map's first `theta_star`
//! query, and only if whoever holds the map can afford it.
//!
//! The field is eight bytes a padded cell, more than the grid and its cost layer together, and
//! most maps never see a `theta_star` query. So a map does not count it until it exists, and a
//! cache that holds the map (the service's map store) decides, when it is about to be built,
//! whether it has room: it installs an [`Admission`] with [`ConeSlot::admit_with`]. A refused
//! field is not built; that query, and every later one until one is admitted, walks its lines
//! of sight cell by cell instead (the same paths, only slower). A map no cache holds (a bare
//! planning call, a one-shot inline map) builds the field whenever it is asked for.

use crate::grid::{ConeClearance, CostLayer, Grid};
use std::sync::{Mutex, OnceLock};

/// Asked, with the field's size in bytes, whether it may be built and kept: `true` commits the
/// asker to count those bytes for as long as it holds the map.
pub type Admission = Box<dyn Fn(usize) -> bool + Send + Sync>;

/// One map's field, empty until built.
#[derive(Default)]
pub struct ConeSlot {
    field: OnceLock<ConeClearance>,
    /// Held while the field is admitted and built, so that concurrent first queries build it
    /// once (the others wait, as they would for any one-time initialisation) and the
    /// admission is asked once per field.
    building: Mutex<()>,
    admission: OnceLock<Admission>,
}

impl ConeSlot {
    /// The field of `grid` (with `costs`), built now if this is the first call; `None` when
    /// the admission refuses it.
    pub fn get_or_build(&self, grid: &Grid, costs: Option<&CostLayer>) -> Option<&ConeClearance> {
        if let Some(field) = self.field.get() {
            return Some(field);
        }
        // Nothing that holds this lock can panic midway and leave the slot inconsistent.
        let _building = self.building.lock().unwrap_or_else(|e| e.into_inner());
        if let Some(field) = self.field.get() {
            return Some(field);
        }
        let admitted = self
            .admission
            .get()
            .is_none_or(|admit| admit(ConeClearance::memory_bytes_for(grid)));
        if !admitted {
            return None;
        }
        Some(self.field.get_or_init(|| ConeClearance::build(grid, costs)))
    }

    /// Installs the admission every later build asks; `false` (and nothing changes) when one
    /// is installed already.
    pub fn admit_with(&self, admission: Admission) -> bool {
        self.admission.set(admission).is_ok()
    }

    /// The field, when it is built.
    pub fn get(&self) -> Option<&ConeClearance> {
        self.field.get()
    }

    /// Bytes the built field holds; 0 before it is built.
    pub fn memory_bytes(&self) -> usize {
        self.field.get().map_or(0, ConeClearance::memory_bytes)
    }
}

impl std::fmt::Debug for ConeSlot {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("ConeSlot")
            .field("built", &self.field.get().is_some())
            .field("admission", &self.admission.get().is_some())
            .finish()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::sync::atomic::{AtomicUsize, Ordering};
    use std::sync::Arc;

    fn grid() -> Grid {
        Grid::from_fn(20, 12, |x, y| (x * 5 + y * 3) % 7 != 0)
    }

    #[test]
    fn without_an_admission_the_field_is_built_once() {
        let (slot, grid) = (ConeSlot::default(), grid());
        assert_eq!(slot.memory_bytes(), 0);
        let first = slot
            .get_or_build(&grid, None)
            .expect("no admission to refuse") as *const _;
        let again = slot.get_or_build(&grid, None).unwrap() as *const _;
        assert_eq!(first, again);
        assert_eq!(slot.memory_bytes(), ConeClearance::memory_bytes_for(&grid));
    }

    #[test]
    fn a_refused_field_is_not_built_and_is_asked_for_again_later() {
        let (slot, grid) = (ConeSlot::default(), grid());
        let asked = Arc::new(AtomicUsize::new(0));
        let counter = asked.clone();
        let expected = ConeClearance::memory_bytes_for(&grid);
        assert!(slot.admit_with(Box::new(move |bytes| {
            assert_eq!(bytes, expected);
            // Refuses the first two requests, then admits.
            counter.fetch_add(1, Ordering::SeqCst) >= 2
        })));
        assert!(
            !slot.admit_with(Box::new(|_| true)),
            "the first admission stays"
        );
        assert!(slot.get_or_build(&grid, None).is_none());
        assert!(slot.get_or_build(&grid, None).is_none());
        assert_eq!(slot.memory_bytes(), 0);
        assert!(slot.get_or_build(&grid, None).is_some());
        assert!(slot.get_or_build(&grid, None).is_some());
        // Once built, the admission is not asked again.
        assert_eq!(asked.load(Ordering::SeqCst), 3);
        assert_eq!(slot.memory_bytes(), expected);
    }
}
