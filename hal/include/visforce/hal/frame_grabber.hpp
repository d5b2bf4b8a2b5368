#pragma once
// FrameGrabber: the newest complete camera image with the time stamp of its exposure, from three
// buffers whose roles rotate as in the book's DSP implementation (Appendix D): one is being
// grabbed, one is being processed, one is being saved. Nobody waits: the grabber always has a
// buffer to fill, the vision step always gets the newest complete frame, and saving, which may
// span several vision cycles, simply skips the images it has no buffer for.
//
// FrameBuffers below is the statically allocated implementation every backend uses (the board's
// DCMI driver and the emulator's camera fill it; the vision partition reads it through the
// FrameGrabber interface). Roles are kept in one atomic word, changed by compare-and-swap, so the
// grabber (an interrupt on the board, a thread in the emulator), the vision step and the saver
// may preempt each other anywhere.

#include <atomic>
#include <cstddef>
#include <cstdint>

#include "core/types.hpp"
#include "visforce/hal/hal_status.hpp"

namespace visforce::hal {

struct FrameView {
  const std::uint8_t* pixels = nullptr;  ///< 8-bit grey values, row-major
  std::uint16_t width = 0;
  std::uint16_t height = 0;
  std::uint32_t stride = 0;        ///< bytes per row
  TimeUs exposure_us = 0;          ///< middle of the exposure, HAL clock
  std::uint32_t sequence = 0;      ///< grab counter (gaps = frames that were never processed)
  std::uint8_t buffer = 0;         ///< which of the three buffers (for diagnostics)
};

struct FrameGrabberStats {
  std::uint32_t grabbed = 0;         ///< complete frames published
  std::uint32_t overwritten = 0;     ///< published frames replaced before vision took them
  std::uint32_t dropped = 0;         ///< frames lost because no buffer was free to publish into
  std::uint32_t saves_accepted = 0;  ///< processed frames handed to the saver
  std::uint32_t saves_refused = 0;   ///< save requests refused because a save was still running
};

class FrameGrabber {
 public:
  /// Hands the newest complete frame to the caller (the processing role), releasing the frame
  /// it held before. `empty` when no new frame was completed since the last call.
  virtual HalStatus acquire_newest(FrameView& out) = 0;
  /// Gives the processed frame back; with `save` it goes to the saver if the saver is idle.
  /// Returns true when the frame was handed to the saver.
  virtual bool release_processed(bool save) = 0;
  /// The frame waiting to be saved, if any (the saver role).
  virtual HalStatus acquire_save(FrameView& out) = 0;
  /// The saver is done with its frame; the buffer returns to the pool.
  virtual void finish_save() = 0;
  virtual FrameGrabberStats stats() const = 0;

 protected:
  ~FrameGrabber() = default;
};

/// Three statically allocated image buffers of up to `kMaxBytes` each, with lock-free role
/// rotation (grab / ready / process / save). Place the object where the board wants the pixels
/// (e.g. `__attribute__((section(".extram")))`); it allocates nothing.
template <std::size_t kMaxBytes>
class FrameBuffers final : public FrameGrabber {
 public:
  static constexpr std::size_t kBuffers = 3;

  FrameBuffers() { roles_.store(pack(kGrabbing, kFree, kFree), std::memory_order_relaxed); }

  // ---- producer side (the grabber) ----

  /// The buffer being filled now, `kMaxBytes` long.
  std::uint8_t* grab_target() { return storage_[index_of(roles_.load(std::memory_order_acquire), kGrabbing)]; }

  /// Publishes the buffer just filled as the newest frame and moves the grabber to another
  /// buffer. Returns false (frame dropped, same buffer grabbed again) when processing and saving
  /// hold the two other buffers, or when the geometry does not fit.
  bool complete_grab(TimeUs exposure_us, std::uint16_t width, std::uint16_t height, std::uint32_t stride) {
    std::uint32_t roles = roles_.load(std::memory_order_acquire);
    const int g = index_of(roles, kGrabbing);
    if (static_cast<std::size_t>(stride) * height > kMaxBytes || stride < width) {
      bump(dropped_);
      return false;
    }
    Meta& m = meta_[g];
    m.exposure_us = exposure_us;
    m.width = width;
    m.height = height;
    m.stride = stride;
    m.sequence = ++sequence_;
    for (;;) {
      int next = index_of(roles, kFree);
      bool overwrote = false;
      if (next < 0) {
        next = index_of(roles, kReady);
        overwrote = next >= 0;
      }
      if (next < 0) {
        bump(dropped_);
        return false;
      }
      std::uint32_t updated = roles;
      const int old_ready = index_of(roles, kReady);
      if (old_ready >= 0 && old_ready != next) {
        updated = set(updated, old_ready, kFree);
        overwrote = true;
      }
      updated = set(set(updated, g, kReady), next, kGrabbing);
      if (roles_.compare_exchange_weak(roles, updated, std::memory_order_acq_rel, std::memory_order_acquire)) {
        bump(grabbed_);
        if (overwrote) bump(overwritten_);
        return true;
      }
    }
  }

  // ---- FrameGrabber (processing and saving roles) ----

  HalStatus acquire_newest(FrameView& out) override {
    std::uint32_t roles = roles_.load(std::memory_order_acquire);
    for (;;) {
      const int r = index_of(roles, kReady);
      if (r < 0) return HalStatus::empty;
      std::uint32_t updated = roles;
      const int p = index_of(roles, kProcessing);
      if (p >= 0) updated = set(updated, p, kFree);
      updated = set(updated, r, kProcessing);
      if (roles_.compare_exchange_weak(roles, updated, std::memory_order_acq_rel, std::memory_order_acquire)) {
        out = view(r);
        return HalStatus::ok;
      }
    }
  }

  bool release_processed(bool save) override {
    std::uint32_t roles = roles_.load(std::memory_order_acquire);
    for (;;) {
      const int p = index_of(roles, kProcessing);
      if (p < 0) return false;
      const bool to_saver = save && index_of(roles, kSaving) < 0;
      const std::uint32_t updated = set(roles, p, to_saver ? kSaving : kFree);
      if (roles_.compare_exchange_weak(roles, updated, std::memory_order_acq_rel, std::memory_order_acquire)) {
        if (save) bump(to_saver ? saves_accepted_ : saves_refused_);
        return to_saver;
      }
    }
  }

  HalStatus acquire_save(FrameView& out) override {
    const int s = index_of(roles_.load(std::memory_order_acquire), kSaving);
    if (s < 0) return HalStatus::empty;
    out = view(s);
    return HalStatus::ok;
  }

  void finish_save() override {
    std::uint32_t roles = roles_.load(std::memory_order_acquire);
    for (;;) {
      const int s = index_of(roles, kSaving);
      if (s < 0) return;
      if (roles_.compare_exchange_weak(roles, set(roles, s, kFree), std::memory_order_acq_rel,
                                       std::memory_order_acquire)) {
        return;
      }
    }
  }

  FrameGrabberStats stats() const override {
    FrameGrabberStats s;
    s.grabbed = grabbed_.load(std::memory_order_relaxed);
    s.overwritten = overwritten_.load(std::memory_order_relaxed);
    s.dropped = dropped_.load(std::memory_order_relaxed);
    s.saves_accepted = saves_accepted_.load(std::memory_order_relaxed);
    s.saves_refused = saves_refused_.load(std::memory_order_relaxed);
    return s;
  }

 private:
  enum Role : std::uint32_t { kFree = 0, kGrabbing = 1, kReady = 2, kProcessing = 3, kSaving = 4 };
  struct Meta {
    TimeUs exposure_us = 0;
    std::uint32_t sequence = 0;
    std::uint32_t stride = 0;
    std::uint16_t width = 0;
    std::uint16_t height = 0;
  };

  static constexpr std::uint32_t pack(std::uint32_t a, std::uint32_t b, std::uint32_t c) {
    return a | (b << 3) | (c << 6);
  }
  static constexpr std::uint32_t role(std::uint32_t roles, int i) { return (roles >> (3 * i)) & 7u; }
  static constexpr std::uint32_t set(std::uint32_t roles, int i, std::uint32_t r) {
    return (roles & ~(7u << (3 * i))) | (r << (3 * i));
  }
  static constexpr int index_of(std::uint32_t roles, std::uint32_t r) {
    for (int i = 0; i < static_cast<int>(kBuffers); ++i) {
      if (role(roles, i) == r) return i;
    }
    return -1;
  }

  static void bump(std::atomic<std::uint32_t>& counter) { counter.fetch_add(1u, std::memory_order_relaxed); }

  FrameView view(int i) const {
    FrameView v;
    v.pixels = storage_[i];
    v.width = meta_[i].width;
    v.height = meta_[i].height;
    v.stride = meta_[i].stride;
    v.exposure_us = meta_[i].exposure_us;
    v.sequence = meta_[i].sequence;
    v.buffer = static_cast<std::uint8_t>(i);
    return v;
  }

  alignas(32) std::uint8_t storage_[kBuffers][kMaxBytes] = {};
  Meta meta_[kBuffers] = {};
  std::atomic<std::uint32_t> roles_{0};
  std::uint32_t sequence_ = 0;  // producer only
  std::atomic<std::uint32_t> grabbed_{0};
  std::atomic<std::uint32_t> overwritten_{0};
  std::atomic<std::uint32_t> dropped_{0};
  std::atomic<std::uint32_t> saves_accepted_{0};
  std::atomic<std::uint32_t> saves_refused_{0};
};

}  // namespace visforce::hal
