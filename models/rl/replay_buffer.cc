#include "models/rl/replay_buffer.h"

#include <algorithm>
#include <cmath>
#include <cstring>

#include "models/estimate/source_plane.h"

namespace radsearch::rl {

ReplayBuffer::ReplayBuffer(std::int64_t capacity, int source_plane_nodes)
    : capacity_(std::max<std::int64_t>(capacity, 2)),
      ring_(static_cast<size_t>(capacity_)),
      source_plane_nodes_(std::max(source_plane_nodes, 0)),
      source_planes_(static_cast<size_t>(capacity_) * source_plane_nodes_) {}

std::uint32_t ReplayBuffer::AreaIndex(const Area& area) {
  const std::string hash = area.Hash();
  auto [lo, hi] = area_index_.equal_range(hash);
  for (auto it = lo; it != hi; ++it) {
    if (areas_[it->second] == area) return it->second;
  }
  areas_.push_back(area);
  const auto index = static_cast<std::uint32_t>(areas_.size() - 1);
  area_index_.emplace(hash, index);
  return index;
}

void ReplayBuffer::Push(const Record& r, const std::uint8_t* source_plane) {
  if (source_plane_nodes_ > 0) {
    std::uint8_t* slot = SourcePlaneAt(total_);
    const size_t nodes =
        static_cast<size_t>(std::min(areas_[r.area].num_nodes(), source_plane_nodes_));
    if (source_plane) {
      std::memcpy(slot, source_plane, nodes);
    } else {
      std::memset(slot, 0, nodes);
    }
  }
  ring_[static_cast<size_t>(total_ % capacity_)] = r;
  ++total_;
  stored_ = std::min(stored_ + 1, capacity_);
}

void ReplayBuffer::BeginEpisode(const Area& area, const Measurement& first,
                                const std::uint8_t* source_plane) {
  episode_area_ = AreaIndex(area);
  episode_start_ = total_;
  Record r;
  r.x = static_cast<std::uint8_t>(first.position.x);
  r.y = static_cast<std::uint8_t>(first.position.y);
  r.counts = static_cast<float>(first.counts);
  r.dwell = static_cast<float>(first.dwell_seconds);
  r.area = episode_area_;
  Push(r, source_plane);
}

void ReplayBuffer::Add(int action, float reward, const Measurement& next, bool terminal,
                       const std::uint8_t* source_plane) {
  Record r;
  r.x = static_cast<std::uint8_t>(next.position.x);
  r.y = static_cast<std::uint8_t>(next.position.y);
  r.action = static_cast<std::uint8_t>(action);
  r.terminal = terminal ? 1 : 0;
  r.back = static_cast<std::uint16_t>(std::min<std::int64_t>(total_ - episode_start_, 65535));
  r.area = episode_area_;
  r.counts = static_cast<float>(next.counts);
  r.dwell = static_cast<float>(next.dwell_seconds);
  r.reward = reward;
  Push(r, source_plane);
}

std::int64_t ReplayBuffer::size() const { return stored_; }

std::size_t ReplayBuffer::MemoryBytes() const {
  std::size_t bytes = ring_.capacity() * sizeof(Record) + source_planes_.capacity();
  for (const Area& a : areas_) bytes += sizeof(Area) + static_cast<size_t>(a.num_nodes());
  return bytes;
}

void ReplayBuffer::WriteTransition(std::int64_t record, int n_step, double gamma,
                                   const NetworkInputShape& input, SearchState* scratch,
                                   float* state, float* next_state, int* action, float* ret,
                                   float* discount) const {
  const Record& head = At(record);
  const std::int64_t start = record - head.back;
  scratch->Reset(areas_[head.area]);
  std::int64_t latest = start;  // The state's latest measurement: its source plane.
  auto observe = [&](std::int64_t g) {
    const Record& r = At(g);
    // Records come from the simulator and were valid when stored.
    (void)scratch->Observe({{r.x, r.y}, r.counts, r.dwell});
    latest = g;
  };
  const bool kept = source_plane_nodes_ >= areas_[head.area].num_nodes();  // Whole planes.
  auto write = [&](float* out) {
    WriteNetworkInput(*scratch, kept ? SourcePlaneAt(latest) : nullptr, input, out);
  };
  for (std::int64_t g = start; g < record; ++g) observe(g);
  write(state);
  *action = head.action;
  double total = 0.0;
  double scale = 1.0;
  bool ended = false;
  std::int64_t g = record;
  for (int k = 0; k < n_step; ++k, ++g) {
    if (!Valid(g)) break;
    const Record& r = At(g);
    if (r.back == 0 || g - r.back != start) break;  // Next episode (or not yet written).
    observe(g);
    total += scale * r.reward;
    scale *= gamma;
    if (r.terminal) {
      ended = true;
      break;
    }
  }
  write(next_state);
  *ret = static_cast<float>(total);
  *discount = ended ? 0.0f : static_cast<float>(scale);
}

void ReplayBuffer::Resize(int batch, int input_size, TransitionBatch* out) {
  out->size = batch;
  out->states.resize(static_cast<size_t>(batch) * input_size);
  out->next_states.resize(static_cast<size_t>(batch) * input_size);
  out->actions.resize(batch);
  out->returns.resize(batch);
  out->discounts.resize(batch);
}

void ReplayBuffer::SampleRecords(Rng& rng, int batch, std::vector<std::int64_t>* records) const {
  records->clear();
  if (stored_ == 0) return;
  std::uniform_int_distribution<std::int64_t> pick(total_ - stored_, total_ - 1);
  for (int i = 0; i < batch; ++i) {
    // A record that starts an episode is no transition; nor is one whose episode start
    // has been overwritten. Redraw (uniform over the valid transitions).
    std::int64_t g = pick(rng);
    int tries = 0;
    while ((At(g).back == 0 || !Valid(g - At(g).back)) && ++tries < 100000) g = pick(rng);
    if (tries >= 100000) return;  // No transition stored at all.
    records->push_back(g);
  }
}

void ReplayBuffer::Write(const std::vector<std::int64_t>& records, int begin, int end, int n_step,
                         double gamma, const NetworkInputShape& input, SearchState* scratch,
                         TransitionBatch* out) const {
  const size_t size = static_cast<size_t>(input.size());
  for (int i = begin; i < end; ++i) {
    WriteTransition(records[i], n_step, gamma, input, scratch, out->states.data() + i * size,
                    out->next_states.data() + i * size, &out->actions[i], &out->returns[i],
                    &out->discounts[i]);
  }
}

void ReplayBuffer::Sample(Rng& rng, int batch, int n_step, double gamma,
                          const NetworkInputShape& input, TransitionBatch* out) const {
  std::vector<std::int64_t> records;
  SampleRecords(rng, batch, &records);
  const int n = static_cast<int>(records.size());
  Resize(n, input.size(), out);
  if (n == 0) return;
  SearchState scratch(areas_.front());
  Write(records, 0, n, n_step, gamma, input, &scratch, out);
}

}  // namespace radsearch::rl
