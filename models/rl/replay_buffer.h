// Experience replay that stores measurements, not states.
#ifndef RADSEARCH_MODELS_RL_REPLAY_BUFFER_H_
#define RADSEARCH_MODELS_RL_REPLAY_BUFFER_H_

#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include "models/nn/layer.h"
#include "models/sim/area.h"
#include "models/sim/random.h"
#include "models/sim/search_state.h"

namespace radsearch::rl {

// A batch of n-step transitions laid out for the network.
struct TransitionBatch {
  int size = 0;
  nn::FloatVector states;       // size x input floats: s_t
  nn::FloatVector next_states;  // size x input floats: s_{t+m}
  std::vector<int> actions;     // a_t
  nn::FloatVector returns;      // sum_{k<m} gamma^k r_{t+k}
  nn::FloatVector discounts;    // gamma^m, or 0 when the episode ended within the m steps
};

// A ring of 24-byte step records. A state is the detector's history, so it is rebuilt
// from the episode's measurements when sampled; the paper's 2,500,000 transitions take
// about 60 MB instead of 2 x 1.7 KB of float planes each. Areas are stored once each.
// Eviction overwrites the oldest records; a transition whose episode start has been
// overwritten is no longer sampled. The source plane (SourcePlane), which a posterior
// computes and the history alone cannot cheaply rebuild, is stored beside each record
// when the buffer is made for it: one byte per area node. Not thread-safe.
class ReplayBuffer {
 public:
  // `capacity` records (one per measurement: about one per transition); with
  // `source_plane_nodes` > 0 each record also keeps a source plane of up to that many
  // nodes (an area with more gets a zero source plane).
  explicit ReplayBuffer(std::int64_t capacity, int source_plane_nodes = 0);

  // Starts an episode on `area` with the measurement at the start node. `source_plane`:
  // the SourcePlane::Values after that measurement (area.num_nodes() bytes; null stores
  // a zero plane) when the buffer keeps source planes, ignored otherwise.
  void BeginEpisode(const Area& area, const Measurement& first,
                    const std::uint8_t* source_plane = nullptr);

  // Adds the transition of the current episode: the action taken, its reward, the
  // measurement after it, and whether the episode ended in a terminal state (the source
  // found; a step-limit cut-off is not terminal: the state does not hold the time);
  // `source_plane` as for BeginEpisode, after `next`.
  void Add(int action, float reward, const Measurement& next, bool terminal,
           const std::uint8_t* source_plane = nullptr);

  // Transitions that can be sampled (an upper bound after wrap-around: some may belong
  // to partly overwritten episodes and be skipped by Sample).
  std::int64_t size() const;
  std::int64_t capacity() const { return capacity_; }
  // Bytes held by the records and areas.
  std::size_t MemoryBytes() const;

  // Draws `batch` transitions uniformly and writes them as n-step targets into `out`,
  // with inputs of `input` planes (areas padded with walls); an input with the source
  // plane needs a buffer that keeps it.
  // out->size is smaller than `batch` only when no transition is stored at all.
  void Sample(Rng& rng, int batch, int n_step, double gamma, const NetworkInputShape& input,
              TransitionBatch* out) const;

  // The two halves of Sample: draw the records (sequential, from `rng`), then rebuild
  // entries [begin, end) of the batch (Write may run on several threads for disjoint
  // ranges, each with its own scratch state).
  void SampleRecords(Rng& rng, int batch, std::vector<std::int64_t>* records) const;
  void Write(const std::vector<std::int64_t>& records, int begin, int end, int n_step, double gamma,
             const NetworkInputShape& input, SearchState* scratch, TransitionBatch* out) const;
  static void Resize(int batch, int input_size, TransitionBatch* out);

  // Rebuilds the states of transition `record` (the record holding its next measurement)
  // into `state` / `next_state`: exposed for tests.
  void WriteTransition(std::int64_t record, int n_step, double gamma,
                       const NetworkInputShape& input, SearchState* scratch, float* state,
                       float* next_state, int* action, float* ret, float* discount) const;

 private:
  struct Record {
    std::uint8_t x = 0;
    std::uint8_t y = 0;
    std::uint8_t action = 0;
    std::uint8_t terminal = 0;
    std::uint16_t back = 0;  // Records since the episode's first (0 for the first).
    std::uint16_t unused = 0;
    std::uint32_t area = 0;  // Index into areas_.
    float counts = 0.0f;
    float dwell = 0.0f;
    float reward = 0.0f;
  };
  static_assert(sizeof(Record) == 24, "keep replay records compact");

  const Record& At(std::int64_t g) const { return ring_[static_cast<size_t>(g % capacity_)]; }
  bool Valid(std::int64_t g) const { return g >= total_ - stored_ && g < total_; }
  void Push(const Record& r, const std::uint8_t* source_plane);
  const std::uint8_t* SourcePlaneAt(std::int64_t g) const {
    return source_planes_.data() + static_cast<size_t>(g % capacity_) * source_plane_nodes_;
  }
  std::uint8_t* SourcePlaneAt(std::int64_t g) {
    return source_planes_.data() + static_cast<size_t>(g % capacity_) * source_plane_nodes_;
  }
  std::uint32_t AreaIndex(const Area& area);

  std::int64_t capacity_;
  std::vector<Record> ring_;
  int source_plane_nodes_;
  std::vector<std::uint8_t> source_planes_;  // capacity_ x source_plane_nodes_
  std::int64_t total_ = 0;                   // Records ever pushed.
  std::int64_t stored_ = 0;                  // Records held (<= capacity_).
  std::int64_t episode_start_ = -1;
  std::uint32_t episode_area_ = 0;
  std::vector<Area> areas_;
  std::multimap<std::string, std::uint32_t> area_index_;  // Area::Hash() -> index.
};

}  // namespace radsearch::rl

#endif  // RADSEARCH_MODELS_RL_REPLAY_BUFFER_H_
