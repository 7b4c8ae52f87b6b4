add_library(radsearch_rl
  config_json.cc
  double_dqn_trainer.cc
  fine_tune.cc
  imitation_trainer.cc
  replay_buffer.cc
  train_config.cc
  worker_pool.cc
)
target_link_libraries(radsearch_rl
  PUBLIC radsearch_nn radsearch_sim radsearch_policy radsearch_eval radsearch_store nlohmann_json::nlohmann_json
         Threads::Threads)
