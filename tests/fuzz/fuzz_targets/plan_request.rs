//! The `POST /plan` body: decoding it and turning it into a core query never panics, and a query
//! that converts also passes the core's own validation.
#![no_main]

use gridplan::http::plan_request::CreatePlanRequest;
use gridplan::search::Query;
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let Ok(request) = serde_json::from_slice::<CreatePlanRequest>(data) else {
        return;
    };
    if let Ok(query) = Query::try_from(&request) {
        assert!(
            query.validate().is_ok(),
            "a converted query fails validation: {query:?}"
        );
    }
});
