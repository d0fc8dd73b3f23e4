//! The `POST /plan` body: decoding it and reading its settings, its costmap settings and its
//! points (both frames, via points, tolerances) and its motion settings never panic, and
//! settings that convert also pass the core's own validation.
#![no_main]

use gridplan::http::cost_request::CostRequest;
use gridplan::http::motion_request::MotionRequest;
use gridplan::http::plan_request::{query_settings, CreatePlanRequest, RouteRequest};
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let Ok(request) = serde_json::from_slice::<CreatePlanRequest>(data) else {
        return;
    };
    let _ = MotionRequest::read(request.motion.as_ref(), request.speed_mask.as_ref());
    let Ok(costs) = CostRequest::try_from(&request) else {
        return;
    };
    if let Ok(query) = query_settings(&request, &costs) {
        assert!(
            query.validate().is_ok(),
            "converted settings fail validation: {query:?}"
        );
    }
    if let Ok(route) = RouteRequest::try_from(&request) {
        assert!(route.start_tolerance >= 0.0 && route.goal_tolerance >= 0.0);
    }
});
