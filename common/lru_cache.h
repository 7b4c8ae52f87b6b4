// A cache of at most `capacity` values keyed by int, the least recently used one evicted
// first. Not thread-safe.
#ifndef RADSEARCH_COMMON_LRU_CACHE_H_
#define RADSEARCH_COMMON_LRU_CACHE_H_

#include <cstddef>
#include <list>
#include <unordered_map>
#include <utility>

namespace radsearch {

template <typename Value>
class LruCache {
 public:
  explicit LruCache(size_t capacity = 1) : capacity_(capacity < 1 ? 1 : capacity) {}
  // A copy indexes its own entries; a move keeps them (a list's iterators survive it).
  LruCache(const LruCache& other) : capacity_(other.capacity_), entries_(other.entries_) {
    Reindex();
  }
  LruCache& operator=(const LruCache& other) {
    if (this != &other) {
      capacity_ = other.capacity_;
      entries_ = other.entries_;
      Reindex();
    }
    return *this;
  }
  LruCache(LruCache&&) noexcept = default;
  LruCache& operator=(LruCache&&) noexcept = default;

  // The value of `key`, made by make() (returning Value) when it is missing. The reference
  // stays valid until the next Get or Clear (it may evict that value).
  template <typename Make>
  const Value& Get(int key, Make&& make) {
    if (auto it = index_.find(key); it != index_.end()) {
      entries_.splice(entries_.begin(), entries_, it->second);
      return it->second->second;
    }
    if (entries_.size() >= capacity_) {
      index_.erase(entries_.back().first);
      entries_.pop_back();
    }
    entries_.emplace_front(key, make());
    index_[key] = entries_.begin();
    return entries_.front().second;
  }

  bool Contains(int key) const { return index_.count(key) > 0; }
  size_t size() const { return entries_.size(); }
  size_t capacity() const { return capacity_; }
  void Clear() {
    entries_.clear();
    index_.clear();
  }
  // Empties the cache and sets a new capacity.
  void Reset(size_t capacity) {
    Clear();
    capacity_ = capacity < 1 ? 1 : capacity;
  }

 private:
  void Reindex() {
    index_.clear();
    for (auto it = entries_.begin(); it != entries_.end(); ++it) index_[it->first] = it;
  }

  size_t capacity_;
  std::list<std::pair<int, Value>> entries_;  // Most recently used first.
  std::unordered_map<int, typename std::list<std::pair<int, Value>>::iterator> index_;
};

}  // namespace radsearch

#endif  // RADSEARCH_COMMON_LRU_CACHE_H_
