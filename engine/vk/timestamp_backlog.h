#pragma once
// TimestampBacklog: the timestamps of finished submissions, read only when reading does not block
// the host. On lavapipe every vkGetQueryPoolResults waits for the whole queue to be idle
// (Context::queryReadIsFree), so reading a finished submission's timestamps while later work is
// queued stalled the viewer's frame behind all of that work (≈ 150 ms in the first frame of a
// view, 10–20 ms in each frame after it). Entries wait here until the queue is idle (at once on
// other drivers); beyond `capacity` the oldest are dropped unread (their pools reused): a cost
// estimate then learns from the later ones. Also the pool of free Timestamps objects.
#include <cstddef>
#include <cstdint>
#include <deque>
#include <memory>
#include <utility>
#include <vector>

#include "engine/vk/context.h"
#include "engine/vk/timestamps.h"

namespace spt::vk {

template <class Info>
class TimestampBacklog {
 public:
  TimestampBacklog(Context& ctx, uint32_t queries, size_t capacity = 256)
      : ctx_(ctx), queries_(queries), capacity_(capacity) {}

  // A Timestamps of `queries` entries for a new submission (null without device timestamps).
  std::unique_ptr<Timestamps> take() {
    if (!ctx_.hasTimestamps()) return nullptr;
    if (free_.empty()) return std::make_unique<Timestamps>(ctx_, queries_);
    std::unique_ptr<Timestamps> t = std::move(free_.back());
    free_.pop_back();
    return t;
  }
  // An unsubmitted one back to the pool.
  void giveBack(std::unique_ptr<Timestamps> t) {
    if (t) free_.push_back(std::move(t));
  }
  // The timestamps of a submission the device has finished, with what it measured.
  void add(std::unique_ptr<Timestamps> t, Info info) {
    if (!t) return;
    pending_.emplace_back(std::move(t), std::move(info));
    while (pending_.size() > capacity_) {
      free_.push_back(std::move(pending_.front().first));
      pending_.pop_front();
      ++dropped_;
    }
  }
  // Calls read(timestamps, info) for each pending entry, oldest first, when that is free.
  template <class F>
  void drain(F&& read) {
    if (pending_.empty() || !ctx_.queryReadIsFree()) return;
    while (!pending_.empty()) {
      auto [t, info] = std::move(pending_.front());
      pending_.pop_front();
      read(static_cast<const Timestamps&>(*t), info);
      free_.push_back(std::move(t));
    }
  }
  size_t pending() const { return pending_.size(); }
  uint64_t dropped() const { return dropped_; }

 private:
  Context& ctx_;
  uint32_t queries_;
  size_t capacity_;
  std::deque<std::pair<std::unique_ptr<Timestamps>, Info>> pending_;
  std::vector<std::unique_ptr<Timestamps>> free_;
  uint64_t dropped_ = 0;
};

}  // namespace spt::vk
