//! `/maps` over HTTP, through the harness's in-process client (`tests/common/api.rs`): uploads
//! in every accepted form and their content-derived ids, listing and deletion, and the answers
//! to maps that are malformed, too large or of an unsupported media type.
//!
//! Run: `cargo test --test http_maps`.

mod common;

use axum::http::StatusCode;
use common::*;
use gridplan::config::ServeConfig;
use serde_json::{json, Value};

#[tokio::test]
async fn upload_is_idempotent_across_formats_and_maps_can_be_listed_and_deleted() {
    let api = Api::default_config();
    let map = demo();

    let created = api.post_text("/maps", map_text(&map, "\n")).await;
    let info = created.ok(201);
    let id = info["id"].as_str().expect("id").to_string();
    assert!(!id.is_empty());
    assert_eq!(info["width"], 5);
    assert_eq!(info["height"], 3);
    assert_eq!(info["free_cells"], 12);
    assert_eq!(info["blocked_cells"], 3);
    assert_eq!(info["pinned"], false);

    // The same grid again, in every accepted form: 200 with the same id.
    let again = api.post_text("/maps", map_text(&map, "\n")).await;
    assert_eq!(again.ok(200), info);
    let crlf = api
        .post(
            "/maps",
            Some("text/plain; charset=utf-8"),
            map_text(&map, "\r\n"),
        )
        .await;
    assert_eq!(crlf.ok(200)["id"], id);
    let by_rows = api.post_json("/maps", &json!({ "rows": map })).await;
    assert_eq!(by_rows.ok(200)["id"], id);
    let by_cells = api
        .post_json("/maps", &json!({ "cells": cells(&map) }))
        .await;
    assert_eq!(by_cells.ok(200)["id"], id);
    // Other spellings of free (G, S) and blocked (O, T, W, #) are the same grid.
    let spelled = rows(&["G.S..", ".OT..", "..SW."]);
    let spelled = api.post_text("/maps", map_text(&spelled, "\n")).await;
    assert_eq!(spelled.ok(200)["id"], id);
    // Without a content type, the body is sniffed.
    let sniffed = api
        .post("/maps", None, json!({ "rows": map }).to_string())
        .await;
    assert_eq!(sniffed.ok(200)["id"], id);
    let sniffed = api.post("/maps", None, map_text(&map, "\n")).await;
    assert_eq!(sniffed.ok(200)["id"], id);

    // The id depends on the content only: a fresh server derives the same one from any form.
    let fresh = Api::default_config();
    let named = fresh
        .post_json("/maps", &json!({ "cells": cells(&map), "name": "demo" }))
        .await;
    let named = named.ok(201);
    assert_eq!(named["id"], id);
    assert_eq!(named["name"], "demo");
    // One changed cell is another map.
    let mut other = map.clone();
    other[0].replace_range(0..1, "@");
    let other = api.post_text("/maps", map_text(&other, "\n")).await;
    let other_id = other.ok(201)["id"].as_str().unwrap().to_string();
    assert_ne!(other_id, id);

    let list = api.get("/maps").await.ok(200);
    let listed = list["maps"].as_array().expect("maps array");
    assert_eq!(listed.len(), 2, "{list}");
    assert!(listed.contains(&info), "{list}");
    let ids: Vec<&str> = listed.iter().map(|m| m["id"].as_str().unwrap()).collect();
    assert!(ids.windows(2).all(|w| w[0] < w[1]), "sorted by id: {ids:?}");

    assert_eq!(api.get(&format!("/maps/{id}")).await.ok(200), info);

    let deleted = api.delete(&format!("/maps/{id}")).await;
    assert_eq!(deleted.status, StatusCode::NO_CONTENT);
    assert!(deleted.body.is_empty());
    let gone = api.get(&format!("/maps/{id}")).await;
    let body = gone.error(404, "map_not_found");
    assert!(body["message"].as_str().unwrap().contains(&id), "{body}");
    let again = api.delete(&format!("/maps/{id}")).await;
    again.error(404, "map_not_found");
    let plan = api
        .plan(&json!({"map_id": id, "start": {"x": 0, "y": 0}, "goal": {"x": 1, "y": 0}}))
        .await;
    plan.error(404, "map_not_found");
    let list = api.get("/maps").await.ok(200);
    assert_eq!(list["maps"].as_array().unwrap().len(), 1, "{list}");
    assert_eq!(list["maps"][0]["id"], other_id);
}

/// The `invalid_map` answer for an upload, with its `row` and `column` (absent = `None`).
fn invalid_map(reply: Reply) -> (Option<u64>, Option<u64>, String) {
    let body = reply.error(422, "invalid_map");
    (
        body.get("row").and_then(Value::as_u64),
        body.get("column").and_then(Value::as_u64),
        body["message"].as_str().unwrap().to_string(),
    )
}

#[tokio::test]
async fn invalid_maps_are_422_with_the_row_and_column_at_fault() {
    let api = Api::default_config();
    let text = |body: &str| api.post_text("/maps", body.to_string());

    // Ragged: row 1 is short; row 0 is long.
    let r = text("type octile\nheight 2\nwidth 3\nmap\n...\n..\n").await;
    let (row, column, _) = invalid_map(r);
    assert_eq!((row, column), (Some(1), None));
    let r = text("type octile\nheight 2\nwidth 3\nmap\n....\n...\n").await;
    assert_eq!(invalid_map(r).0, Some(0));

    // An unknown character, in LF and CRLF text.
    for eol in ["\n", "\r\n"] {
        let body = format!("type octile{eol}height 2{eol}width 3{eol}map{eol}...{eol}.x.{eol}");
        let (row, column, message) = invalid_map(text(&body).await);
        assert_eq!((row, column), (Some(1), Some(1)), "{message}");
        assert!(message.contains('x'), "{message}");
    }

    // Trailing blank lines are not rows, in either line ending.
    for (body, free) in [
        ("type octile\nheight 1\nwidth 3\nmap\n...\n\n\n", 3),
        (
            "type octile\r\nheight 1\r\nwidth 3\r\nmap\r\n.@.\r\n\r\n",
            2,
        ),
    ] {
        assert_eq!(text(body).await.ok(201)["free_cells"], free, "{body:?}");
    }

    // The header and the rows disagree.
    let r = text("type octile\nheight 3\nwidth 3\nmap\n...\n...\n").await;
    assert_eq!(invalid_map(r).0, Some(2));
    let r = text("type octile\nheight 1\nwidth 3\nmap\n...\n...\n").await;
    assert_eq!(invalid_map(r).0, Some(1));

    // Header problems have no row.
    for body in [
        "type octile\nheight 0\nwidth 3\nmap\n",
        "type octile\nheight 2\nwidth 0\nmap\n\n\n",
        "type octile\nheight 2\nmap\n...\n...\n",
        "type octile\nheight two\nwidth 3\nmap\n...\n...\n",
        "type octile\nheight 2\nwidth 3\n",
        "",
    ] {
        let (row, column, _) = invalid_map(text(body).await);
        assert_eq!((row, column), (None, None), "{body:?}");
    }

    // The JSON forms.
    let r = api
        .post_json("/maps", &json!({"rows": ["...", ".."]}))
        .await;
    assert_eq!(invalid_map(r).0, Some(1));
    let r = api
        .post_json("/maps", &json!({"rows": ["...", "..?"]}))
        .await;
    let (row, column, _) = invalid_map(r);
    assert_eq!((row, column), (Some(1), Some(2)));
    let r = api
        .post_json("/maps", &json!({"cells": [[0, 0], [0, 7]]}))
        .await;
    let (row, column, _) = invalid_map(r);
    assert_eq!((row, column), (Some(1), Some(1)));
    let r = api
        .post_json("/maps", &json!({"cells": [[0, 0], [0]]}))
        .await;
    assert_eq!(invalid_map(r).0, Some(1));
    for empty in [
        json!({"rows": []}),
        json!({"rows": [""]}),
        json!({"cells": []}),
    ] {
        let r = api.post_json("/maps", &empty).await;
        assert_eq!(invalid_map(r).0, None, "{empty}");
    }

    // Not a map request at all: 400.
    for body in [
        json!({"rows": ["."], "cells": [[0]]}),
        json!({}),
        json!({"rows": ["."], "colour": "red"}),
        json!({"rows": "...."}),
    ] {
        api.post_json("/maps", &body)
            .await
            .error(400, "invalid_request");
    }
    api.post("/maps", Some("application/json"), "{\"rows\": [\"...\"")
        .await
        .error(400, "invalid_request");
    api.post_text("/maps", vec![0xffu8, 0xfe, b'\n'])
        .await
        .error(400, "invalid_request");

    // Only the two valid maps with trailing blank lines were stored.
    let list = api.get("/maps").await.ok(200);
    assert_eq!(list["maps"].as_array().map(Vec::len), Some(2), "{list}");
}

#[tokio::test]
async fn oversized_maps_are_413_decided_from_the_header() {
    let api = Api::new(ServeConfig {
        max_map_cells: 100,
        ..ServeConfig::default()
    });
    // Rows that are not a map at all: the size alone decides.
    let r = api
        .post_text(
            "/maps",
            "type octile\nheight 100\nwidth 100\nmap\nthese rows are never read\n",
        )
        .await;
    let body = r.error(413, "map_too_large");
    assert!(body["message"].as_str().unwrap().contains("100"), "{body}");
    let r = api
        .post_text(
            "/maps",
            "type octile\nheight 11\nwidth 10\nmap\n???\n".to_string(),
        )
        .await;
    r.error(413, "map_too_large");
    let garbage = vec!["?".repeat(10); 11];
    api.post_json("/maps", &json!({ "rows": garbage }))
        .await
        .error(413, "map_too_large");
    api.post_json("/maps", &json!({ "cells": vec![vec![9u8; 11]; 10] }))
        .await
        .error(413, "map_too_large");
    let inline = api
        .plan(&json!({"map": {"rows": garbage}, "start": {"x": 0, "y": 0},
            "goal": {"x": 1, "y": 0}}))
        .await;
    inline.error(413, "map_too_large");

    // Exactly at the limit is fine.
    let r = api.post_text("/maps", map_text(&open_rows(10), "\n")).await;
    assert_eq!(r.ok(201)["free_cells"], 100);
}

#[tokio::test]
async fn unsupported_content_types_are_415() {
    let api = Api::default_config();
    // (multipart/form-data is a map format since robot maps: a Nav2 bundle's parts.)
    for content_type in ["image/png", "application/xml", "application/x-yaml"] {
        let r = api
            .post("/maps", Some(content_type), map_text(&demo(), "\n"))
            .await;
        let body = r.error(415, "unsupported_media_type");
        assert!(
            body["message"].as_str().unwrap().contains(content_type),
            "{body}"
        );
    }
    assert_eq!(api.get("/maps").await.ok(200), json!({"maps": []}));
}

/// Issue 12's repro, scaled down: an inflated copy of a pinned map used to be left out of the
/// pinned total and never evicted, so the next upload that needed its room hit an `expect` in
/// the store and answered 500. Now the copy is evicted like any derived data and the upload
/// is stored.
#[tokio::test]
async fn inflated_copies_of_pinned_maps_make_room_for_uploads() {
    let pinned_rows = random_rows(256, 256, 10, 1);
    let upload_rows = random_rows(256, 256, 10, 2);
    let pinned_grid = || gridplan::grid::parse_rows(&pinned_rows, &Default::default()).unwrap();
    // Measure what the two maps count against the budget on a roomy server first.
    let roomy = Api::default_config();
    roomy
        .state
        .store
        .insert(pinned_grid(), Some("pinned".into()), None, true)
        .unwrap();
    let pinned_bytes = roomy.get("/maps/pinned").await.ok(200)["memory_bytes"]
        .as_u64()
        .unwrap();
    let upload_id = roomy.upload(&upload_rows).await;
    let upload_bytes = roomy.get(&format!("/maps/{upload_id}")).await.ok(200)["memory_bytes"]
        .as_u64()
        .unwrap();

    // Room for both maps, not for an inflated copy as well.
    let api = Api::new(ServeConfig {
        cache_bytes: (pinned_bytes + upload_bytes) as usize,
        ..ServeConfig::default()
    });
    api.state
        .store
        .insert(pinned_grid(), Some("pinned".into()), None, true)
        .unwrap();
    let goal = (0..256)
        .rev()
        .find(|&x| free(&pinned_rows, x, 255))
        .unwrap();
    let inflated_plan = json!({"map_id": "pinned", "start": {"x": 0, "y": 0},
        "goal": {"x": goal, "y": 255}, "inflate": 1});
    // The start may be blocked once inflated; either way the copy is built and cached.
    let first = api.plan(&inflated_plan).await;
    assert_ne!(first.status.as_u16(), 500, "{}", first.text());
    let with_copy = api.state.store.usage().1 as u64;
    assert!(with_copy > pinned_bytes, "the inflated copy was cached");

    let reply = api.post_text("/maps", map_text(&upload_rows, "\n")).await;
    let stored = reply.ok(201);
    assert_eq!(stored["id"], upload_id);
    assert_eq!(
        api.state.store.usage().1 as u64,
        pinned_bytes + upload_bytes,
        "the copy made room"
    );
    // The copy is rebuilt on demand, and with no room left beside the two maps it is not
    // cached at the upload's expense.
    let again = api.plan(&inflated_plan).await;
    assert_eq!(again.status, first.status, "{}", again.text());
    api.get(&format!("/maps/{upload_id}")).await.ok(200);
    assert_eq!(
        api.state.store.usage().1 as u64,
        pinned_bytes + upload_bytes
    );
}

/// A map over 1024 × 1024 cells is answered before its jump table is built; the table appears
/// in its metadata once the background build is done, and `jps` answers the same path before
/// and after.
#[tokio::test]
async fn a_large_upload_gets_its_jump_table_after_the_answer() {
    let api = Api::default_config();
    let rows: Vec<String> = (0..1000)
        .map(|y| {
            (0..1100)
                .map(|x| if (x * 7 + y * 13) % 97 == 0 { '@' } else { '.' })
                .collect()
        })
        .collect();
    let created = api
        .post_json("/maps", &json!({ "rows": rows }))
        .await
        .ok(201);
    assert!(
        created.get("jump_table_ms").is_none(),
        "answered before the table: {created}"
    );
    let id = created["id"].as_str().unwrap().to_string();
    let plan = |api: &Api| {
        let body = json!({"map_id": id, "start": point((1, 1)), "goal": point((1098, 998)), "algorithm": "jps"});
        let api = api.clone();
        async move { api.plan(&body).await.ok(200) }
    };
    let before = plan(&api).await;
    // Poll until the background build has swapped the table in (bounded: it takes well under a
    // second in a release build; the loop gives a slow debug build a minute).
    let mut info = api.get(&format!("/maps/{id}")).await.ok(200);
    for _ in 0..600 {
        if info.get("jump_table_ms").is_some() {
            break;
        }
        tokio::time::sleep(std::time::Duration::from_millis(100)).await;
        info = api.get(&format!("/maps/{id}")).await.ok(200);
    }
    assert!(
        info["jump_table_ms"].as_f64().is_some(),
        "no table after a minute: {info}"
    );
    assert!(info["memory_bytes"].as_u64() > created["memory_bytes"].as_u64());
    let after = plan(&api).await;
    assert_eq!(before["stats"]["path_cost"], after["stats"]["path_cost"]);
}

/// `theta_star`'s cone field (8 bytes per padded cell) counts in `memory_bytes` and the budget
/// once a `theta_star` query has built it, not before; on a server without room for it the
/// query plans without it and finds the same path.
#[tokio::test]
async fn a_theta_star_field_counts_once_built_and_without_room_is_not_built() {
    let rows = random_rows(128, 96, 10, 3);
    let goal_x = (0..128).rev().find(|&x| free(&rows, x, 95)).unwrap();
    let start_x = (0..128).find(|&x| free(&rows, x, 0)).unwrap();
    let memory = |body: Value| body["memory_bytes"].as_u64().unwrap();

    let roomy = Api::default_config();
    let id = roomy.upload(&rows).await;
    let query = json!({"map_id": id, "start": {"x": start_x, "y": 0},
        "goal": {"x": goal_x, "y": 95}, "algorithm": "theta_star"});
    let stored = memory(roomy.get(&format!("/maps/{id}")).await.ok(200));
    let astar = roomy
        .plan(&with(&query, "algorithm", json!("astar")))
        .await
        .ok(200);
    assert_eq!(
        memory(roomy.get(&format!("/maps/{id}")).await.ok(200)),
        stored
    );
    let planned = roomy.plan(&query).await.ok(200);
    let built = memory(roomy.get(&format!("/maps/{id}")).await.ok(200));
    let field = built - stored;
    assert!(
        (8 * 130 * 98..8 * 130 * 98 + 256).contains(&field),
        "eight bytes per padded cell: {field}"
    );
    assert_eq!(
        roomy.state.store.usage().1 as u64,
        built,
        "counted in the budget"
    );
    roomy.plan(&query).await.ok(200);
    assert_eq!(
        memory(roomy.get(&format!("/maps/{id}")).await.ok(200)),
        built
    );

    // Room for the map, not for its field.
    let tight = Api::new(ServeConfig {
        cache_bytes: (stored + field / 2) as usize,
        ..ServeConfig::default()
    });
    assert_eq!(tight.upload(&rows).await, id);
    let unbuilt = tight.plan(&query).await.ok(200);
    assert_eq!(unbuilt["waypoints"], planned["waypoints"]);
    assert_eq!(unbuilt["path"], planned["path"]);
    assert_eq!(
        memory(tight.get(&format!("/maps/{id}")).await.ok(200)),
        stored
    );
    assert_eq!(tight.state.store.usage().1 as u64, stored);
    // Other planners are untouched by it.
    assert_eq!(
        tight
            .plan(&with(&query, "algorithm", json!("astar")))
            .await
            .ok(200)["path"],
        astar["path"]
    );
}
