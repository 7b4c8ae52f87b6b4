#The search session : one Observe->Guidance step for every caller.
add_library(radsearch_session candidate_grid_cache.cc search_session.cc)
    target_link_libraries(radsearch_session PUBLIC radsearch_policy radsearch_estimate radsearch_sim
                              radsearch_status absl::strings)
