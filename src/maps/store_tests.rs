//! The store's own tests: budgets, eviction, variants, deferred jump tables.

use super::*;
use crate::grid::{inflate, Grid};

fn grid(seed: u32) -> Grid {
    Grid::from_fn(64, 64, move |x, y| (x * 31 + y * 17 + seed) % 5 != 0)
}

#[test]
fn uploads_are_idempotent() {
    let store = MapStore::new(1 << 20);
    let (a, first) = store.insert(grid(1), None, None, false).unwrap();
    let (b, second) = store.insert(grid(1), None, None, false).unwrap();
    assert_eq!((first, second), (Inserted::Created, Inserted::Existing));
    assert_eq!(a.id, b.id);
    assert_eq!(store.usage().0, 1);
}

#[test]
fn evicts_least_recently_used_but_never_pinned() {
    // A stored map counts its jump table too.
    let one = PreparedMap::new(grid(0)).memory_bytes() + 16;
    let store = MapStore::new(3 * one);
    let (pinned, _) = store.insert(grid(0), Some("p".into()), None, true).unwrap();
    assert!(pinned.prepared.jump_table().is_some());
    assert!(pinned.prepared.jump_table_build_time().is_some());
    let (a, _) = store.insert(grid(1), None, None, false).unwrap();
    let (b, _) = store.insert(grid(2), None, None, false).unwrap();
    store.get(&a.id); // a is now more recent than b
    let (c, _) = store.insert(grid(3), None, None, false).unwrap();
    assert!(store.get(&b.id).is_none(), "b was least recently used");
    assert!(store.get(&a.id).is_some());
    assert!(store.get(&c.id).is_some());
    assert!(store.get(&pinned.id).is_some());
    // An evicted map's grid stays alive for whoever still holds it.
    assert_eq!(b.prepared.grid().width(), 64);
}

fn ready(resolved: Option<Resolved>) -> Option<Arc<PreparedMap>> {
    match resolved? {
        Resolved::Ready(map) => Some(map),
        Resolved::Pending(_) => None,
    }
}

#[test]
fn resolve_builds_a_variant_once_then_serves_it_from_the_cache() {
    let store = Arc::new(MapStore::new(1 << 20));
    let (map, _) = store.insert(grid(1), None, None, false).unwrap();
    let base = ready(store.resolve(&map.id, Variant::BASE)).unwrap();
    assert!(Arc::ptr_eq(&base, &map.prepared));
    let inflated = Variant {
        inflate: 1,
        ..Variant::BASE
    };
    let Some(Resolved::Pending(pending)) = store.resolve(&map.id, inflated.clone()) else {
        panic!("an uncached variant must be built");
    };
    let built = pending.build();
    assert_eq!(*built.grid(), inflate(map.prepared.grid(), 1));
    let cached = ready(store.resolve(&map.id, inflated.clone())).expect("cached after the build");
    assert!(Arc::ptr_eq(&cached, &built));
    assert!(store.resolve("nope", inflated).is_none());
    // Deleting the map drops its variants and their bytes.
    assert_eq!(store.remove(&map.id), Removal::Removed);
    assert_eq!(store.remove(&map.id), Removal::NotFound);
    assert_eq!(store.usage(), (0, 0));
}

#[test]
fn a_variant_never_evicts_a_map() {
    let store = Arc::new(MapStore::new(PreparedMap::new(grid(1)).memory_bytes() + 16));
    let (map, _) = store.insert(grid(1), None, None, false).unwrap();
    let Some(Resolved::Pending(pending)) = store.resolve(
        &map.id,
        Variant {
            inflate: 1,
            ..Variant::BASE
        },
    ) else {
        panic!("an uncached variant must be built");
    };
    pending.build(); // no room beside its map: returned, not cached
    assert!(store.get(&map.id).is_some(), "the map stays");
    assert_eq!(store.usage(), (1, map.memory_bytes()));
    // Nor another map: with room for two maps and no more, the second map's variant is not
    // cached at the first map's expense.
    let two = Arc::new(MapStore::new(
        2 * (PreparedMap::new(grid(1)).memory_bytes() + 16),
    ));
    let (a, _) = two.insert(grid(1), None, None, false).unwrap();
    let (b, _) = two.insert(grid(2), None, None, false).unwrap();
    two.get(&b.id);
    let Some(Resolved::Pending(pending)) = two.resolve(
        &b.id,
        Variant {
            inflate: 1,
            ..Variant::BASE
        },
    ) else {
        panic!("an uncached variant must be built");
    };
    pending.build();
    assert!(two.get(&a.id).is_some() && two.get(&b.id).is_some());
    assert_eq!(two.usage().0, 2);
}

/// Issue 12's repro in small: variants of pinned maps used to be left out of the pinned
/// total and never evicted, so the next upload hit an `expect` and answered 500.
#[test]
fn variants_of_pinned_maps_are_evicted_to_make_room() {
    let big = |seed| Grid::from_fn(256, 256, move |x, y| (x * 7 + y * 13 + seed) % 9 != 0);
    // Room for the pinned map and the upload (ids: "p" and 16 hex digits), not for the
    // variant as well.
    let pinned_bytes = PreparedMap::new(big(0)).memory_bytes() + 1;
    let upload_bytes = PreparedMap::new(big(1)).memory_bytes() + 16;
    let store = Arc::new(MapStore::new(pinned_bytes + upload_bytes));
    let (pinned, _) = store.insert(big(0), Some("p".into()), None, true).unwrap();
    let Some(Resolved::Pending(pending)) = store.resolve(
        "p",
        Variant {
            inflate: 1,
            ..Variant::BASE
        },
    ) else {
        panic!("an uncached variant must be built");
    };
    pending.build();
    assert!(
        ready(store.resolve(
            "p",
            Variant {
                inflate: 1,
                ..Variant::BASE
            }
        ))
        .is_some(),
        "it fit"
    );
    let (upload, inserted) = store.insert(big(1), None, None, false).unwrap();
    assert_eq!(inserted, Inserted::Created);
    assert!(
        ready(store.resolve(
            "p",
            Variant {
                inflate: 1,
                ..Variant::BASE
            }
        ))
        .is_none(),
        "evicted"
    );
    assert!(store.get(&upload.id).is_some() && store.get(&pinned.id).is_some());
    // With only the pinned map left to hold, a map that cannot fit is refused, not a panic.
    let huge = Grid::from_fn(512, 512, |_, _| true);
    assert!(matches!(
        store.insert(huge, None, None, false),
        Err(StoreError::CacheFull { .. })
    ));
}

#[test]
fn refuses_a_map_larger_than_the_budget() {
    let store = MapStore::new(100);
    assert!(matches!(
        store.insert(grid(0), None, None, false),
        Err(StoreError::CacheFull { .. })
    ));
}

/// A map just over the deferral size: 1100 × 1000 cells with a few obstacles.
fn large(seed: u32) -> Grid {
    Grid::from_fn(1100, 1000, move |x, y| (x * 7 + y * 13 + seed) % 97 != 0)
}

#[test]
fn large_uploads_get_their_jump_table_after_they_are_stored() {
    let store = MapStore::new(1 << 30);
    let (map, _) = store.insert(large(1), None, None, false).unwrap();
    assert!(
        map.prepared.jump_table().is_none(),
        "stored before the table"
    );
    let bytes_before = store.lock().bytes;
    store.complete_jump_table(&map);
    let completed = store.get(&map.id).unwrap();
    assert!(completed.prepared.jump_table().is_some());
    assert!(completed.prepared.jump_table_build_time().is_some());
    assert_eq!(completed.prepared.grid(), map.prepared.grid());
    assert_eq!(
        store.lock().bytes,
        bytes_before - map.memory_bytes() + completed.memory_bytes()
    );
    // A second call has nothing to do.
    store.complete_jump_table(&completed);
    assert!(Arc::ptr_eq(&store.get(&map.id).unwrap(), &completed));
    // Pinned maps, loaded before the server is ready, build theirs at once.
    let (pinned, _) = store
        .insert(large(2), Some("p".into()), None, true)
        .unwrap();
    assert!(pinned.prepared.jump_table().is_some());
}

#[test]
fn a_deferred_table_for_a_deleted_map_or_without_room_is_dropped() {
    let store = MapStore::new(1 << 30);
    let (map, _) = store.insert(large(1), None, None, false).unwrap();
    store.remove(&map.id);
    store.complete_jump_table(&map);
    assert!(
        store.get(&map.id).is_none(),
        "a deleted map does not come back"
    );
    assert_eq!(store.lock().bytes, 0);

    // A budget that holds the grid but not its table: the map stays, without one.
    let (tight, _) = {
        let probe = MapStore::new(1 << 30);
        let (m, _) = probe.insert(large(3), None, None, false).unwrap();
        (MapStore::new(m.memory_bytes() + 1024), m)
    };
    let (map, _) = tight.insert(large(3), None, None, false).unwrap();
    tight.complete_jump_table(&map);
    let kept = tight
        .get(&map.id)
        .expect("the map itself is never evicted for its table");
    assert!(kept.prepared.jump_table().is_none());
    assert_eq!(tight.lock().bytes, map.memory_bytes());
}

/// A 64 × 64 map with a wall to walk around, so that `theta_star` has lines of sight to check.
fn walled() -> Grid {
    Grid::from_fn(64, 64, |x, y| !(x == 32 && y < 50))
}

/// `theta_star` across `map`'s wall: its waypoints.
fn theta_waypoints(map: &PreparedMap) -> Vec<crate::grid::Cell> {
    use crate::grid::Cell;
    use crate::search::{plan, Algorithm, Query, Scratch, Stop};
    let query = Query {
        algorithm: Algorithm::ThetaStar,
        ..Query::new(Cell::new(2, 3), Cell::new(60, 5))
    };
    let plan = plan(map, &query, &mut Scratch::default(), &Stop::never()).expect("a path");
    plan.waypoints.expect("theta_star returns its corners")
}

#[test]
fn a_theta_star_field_counts_once_built_and_leaves_with_its_map() {
    let store = MapStore::new(1 << 24);
    let (map, _) = store.insert(walled(), None, None, false).unwrap();
    let stored = store.usage().1;
    assert_eq!(
        stored,
        map.memory_bytes(),
        "nothing counted for a field not built"
    );
    assert_eq!(map.prepared.cone_bytes(), 0);
    let waypoints = theta_waypoints(&map.prepared);
    let field = map.prepared.cone_bytes();
    assert!(field >= 8 * 64 * 64, "built by the query");
    assert_eq!(store.usage().1, stored + field);
    // A second query finds it built and counts nothing more.
    assert_eq!(theta_waypoints(&map.prepared), waypoints);
    assert_eq!(store.usage().1, stored + field);
    assert_eq!(store.remove(&map.id), Removal::Removed);
    assert_eq!(store.usage(), (0, 0));
}

#[test]
fn a_field_without_room_is_not_built_and_the_path_is_the_same() {
    let probe = PreparedMap::new(walled());
    let expected = theta_waypoints(&probe);
    let (map_bytes, field) = (
        probe.memory_bytes() - probe.cone_bytes(),
        probe.cone_bytes(),
    );
    // Room for the map and its id, not for the field.
    let store = MapStore::new(map_bytes + 64 + field / 2);
    let (map, _) = store.insert(walled(), None, None, false).unwrap();
    let stored = store.usage().1;
    assert_eq!(theta_waypoints(&map.prepared), expected);
    assert_eq!(map.prepared.cone_bytes(), 0, "refused, so not built");
    assert_eq!(store.usage().1, stored);
    // Asked again by the next query, and refused again.
    assert_eq!(theta_waypoints(&map.prepared), expected);
    assert_eq!(map.prepared.cone_bytes(), 0);
}

#[test]
fn a_field_evicts_variants_never_maps_and_a_variant_counts_its_own() {
    let probe = PreparedMap::new(walled());
    theta_waypoints(&probe);
    let (map_bytes, field) = (
        probe.memory_bytes() - probe.cone_bytes(),
        probe.cone_bytes(),
    );
    let store = Arc::new(MapStore::new(map_bytes + 64 + field));
    let (map, _) = store.insert(walled(), None, None, false).unwrap();
    let inflated = Variant {
        inflate: 1,
        ..Variant::BASE
    };
    let Some(Resolved::Pending(pending)) = store.resolve(&map.id, inflated.clone()) else {
        panic!("an uncached variant must be built");
    };
    let variant = pending.build();
    assert!(
        ready(store.resolve(&map.id, inflated.clone())).is_some(),
        "cached"
    );
    let with_variant = store.usage().1;
    assert!(with_variant > map.memory_bytes());
    // The map's field needs the variant's room: the variant goes, the map stays.
    theta_waypoints(&map.prepared);
    assert_eq!(map.prepared.cone_bytes(), field);
    assert!(
        ready(store.resolve(&map.id, inflated.clone())).is_none(),
        "evicted"
    );
    assert_eq!(store.usage(), (1, map.memory_bytes()));
    // An evicted variant's field is not the store's to count: refused, the plan still runs.
    theta_waypoints(&variant);
    assert_eq!(variant.cone_bytes(), 0);
    assert_eq!(store.usage().1, map.memory_bytes());

    // In a roomier store, a cached variant counts its field, and both leave with the map.
    let store = Arc::new(MapStore::new(1 << 24));
    let (map, _) = store.insert(walled(), None, None, false).unwrap();
    let Some(Resolved::Pending(pending)) = store.resolve(&map.id, inflated) else {
        panic!("an uncached variant must be built");
    };
    let variant = pending.build();
    let before = store.usage().1;
    theta_waypoints(&variant);
    assert!(variant.cone_bytes() > 0);
    assert_eq!(store.usage().1, before + variant.cone_bytes());
    assert_eq!(store.remove(&map.id), Removal::Removed);
    assert_eq!(store.usage(), (0, 0));
}

#[test]
fn a_deferred_table_keeps_the_field_counted() {
    let store = MapStore::new(1 << 30);
    let (map, _) = store.insert(large(1), None, None, false).unwrap();
    theta_waypoints(&map.prepared);
    let field = map.prepared.cone_bytes();
    assert!(field > 0);
    let before = store.usage().1;
    store.complete_jump_table(&map);
    let completed = store.get(&map.id).unwrap();
    let table = completed
        .prepared
        .jump_table()
        .expect("built")
        .memory_bytes();
    assert_eq!(completed.prepared.cones_key(), map.prepared.cones_key());
    assert_eq!(completed.prepared.cone_bytes(), field);
    assert_eq!(store.usage().1, before + table);
    assert_eq!(store.remove(&map.id), Removal::Removed);
    assert_eq!(store.usage(), (0, 0));
}
