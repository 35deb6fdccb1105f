#pragma once
// Sequence: one submission to the Context's queue — a command buffer that passes record into and
// the fence that tells when the device has finished it. Record, submit() (does not wait), then
// poll() or wait(); any number can be in flight at once, recorded on any threads (each has its own
// command pool). Queue order is submission order, and every pass starts with a barrier against
// earlier work on its buffers, so sequences that touch the same pass run one after the other on
// the device without host waits.
//
// Host state that describes device buffers (which window a field buffer holds, which threshold a
// binary map was made with) must only change when the commands that make it true are submitted:
// passes register that with onEnd() (TrackedState below), and a sequence destroyed without
// submit() changes nothing. Resources a pending sequence may still read are never written
// from the host: parameters travel inside the command buffer (vkCmdUpdateBuffer) and replaced
// buffers go to Context::retire(), which frees them only once every sequence that could use them
// has finished.
#include <vulkan/vulkan.h>

#include <cstdint>
#include <functional>
#include <memory>
#include <stdexcept>
#include <vector>

namespace spt::vk {

class Context;

class Sequence {
 public:
  // Begins recording (one-time-submit command buffer).
  explicit Sequence(Context& ctx);
  // Waits for a submitted sequence to finish; an unsubmitted one is discarded (onEnd(false)).
  ~Sequence();
  Sequence(Sequence&& o) noexcept;
  Sequence& operator=(Sequence&&) = delete;
  Sequence(const Sequence&) = delete;
  Sequence& operator=(const Sequence&) = delete;

  VkCommandBuffer cmd() const { return cmd_; }
  operator VkCommandBuffer() const { return cmd_; }  // for the leaf passes' record(cmd, ...)
  Context& context() const { return *ctx_; }
  // Order of creation in the Context (retire() uses it).
  uint64_t serial() const { return serial_; }

  // Runs once, in registration order: hook(true) just before the command buffer goes to the
  // queue, or hook(false) when the sequence is discarded. A hook(true) may throw: the sequence is
  // then not submitted, the later hooks get false, and submit() rethrows.
  void onEnd(std::function<void(bool submitted)> hook);
  // Keeps `resource` alive until the device has finished this sequence.
  void keep(std::shared_ptr<const void> resource);

  // Ends recording and submits; does not wait. Once only.
  void submit();
  bool submitted() const { return submitted_; }
  // True once the device has finished (false before submit()).
  bool poll();
  // Blocks until the device has finished (submits first if still recording).
  void wait();
  bool finished() const { return finished_; }

 private:
  void release();
  Context* ctx_;
  uint64_t serial_ = 0;
  VkCommandPool pool_ = VK_NULL_HANDLE;
  VkCommandBuffer cmd_ = VK_NULL_HANDLE;
  VkFence fence_ = VK_NULL_HANDLE;
  bool submitted_ = false, finished_ = false;
  std::vector<std::function<void(bool)>> onEnd_;
  std::vector<std::shared_ptr<const void>> kept_;
};

// Host state of a pass's device buffers (e.g. "the field buffer holds window W"), committed only
// when the recording that produces it is submitted. While a recording is unsubmitted nothing may
// be assumed about the buffers (assumed() is null), so a second recording records everything.
// A recording that relied on the committed state must be submitted before any later recording
// of the same pass; submitting out of that order throws std::logic_error.
template <class T>
class TrackedState {
 public:
  // The state the next recording may rely on: null if unknown or a recording is unsubmitted.
  const T* assumed() const { return unsubmitted_ == 0 && known_ ? &state_ : nullptr; }
  // `seq` records commands that leave the buffers in state `next`; `reliedOnAssumed`: they are
  // only correct on top of what assumed() returned.
  void recorded(Sequence& seq, T next, bool reliedOnAssumed) {
    const uint64_t basis = version_;
    ++unsubmitted_;
    seq.onEnd([this, next = std::move(next), basis, reliedOnAssumed](bool submitted) {
      --unsubmitted_;
      if (!submitted) return;
      if (reliedOnAssumed && version_ != basis) {
        known_ = false;
        throw std::logic_error("sequences recorded against the same pass were submitted out of order");
      }
      state_ = next;
      known_ = true;
      ++version_;
    });
  }
  // The buffers were changed outside a tracked recording.
  void invalidate() { known_ = false; ++version_; }
  int unsubmitted() const { return unsubmitted_; }

 private:
  T state_{};
  bool known_ = false;
  uint64_t version_ = 0;
  int unsubmitted_ = 0;
};

}  // namespace spt::vk
