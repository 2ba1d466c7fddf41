// SIL node input hygiene: guarded decoding, a sequence-number window that resynchronises
// instead of locking a channel out, and a rate-limited reject log. Nothing here trusts the
// message: every failure is classified and counted, none throws.
#pragma once
#include <array>
#include <chrono>
#include <cstdint>
#include <cstdio>
#include <string>

#include "oscnav/sim_status_t.hpp"

namespace oscnav::sil {

// Counters of one input channel (all cumulative).
struct ChannelStats {
  int64_t received = 0;           // messages seen on the channel
  int64_t accepted = 0;           // passed to the firmware and accepted by it
  int64_t undecodable = 0;        // failed to decode (truncated, malformed, absurd lengths)
  int64_t wrong_fingerprint = 0;  // a message of another type
  int64_t duplicate = 0;          // same sequence number and same content: dropped
  int64_t out_of_order = 0;       // behind the newest sequence number, not seen before: passed on
  int64_t resync = 0;             // sequence jump beyond the window: restart, wrap or bogus
  int64_t seq_conflict = 0;       // a sequence number seen before with other content: passed on
  int64_t missing = 0;            // sequence numbers never received (net of late arrivals)
  int64_t filter_rejected = 0;    // decoded but refused by the firmware's own validation
};

// What to do with a message after its sequence number is checked.
enum class SeqVerdict { kAccept, kDropDuplicate };

// Sequence tracking with a window of the last kWindow numbers (like an anti-replay window):
//  - ahead of the newest by 1..kMaxGap: accepted, the skipped numbers counted missing;
//  - behind the newest within the window: a duplicate if seen with the same content (dropped),
//    a conflict if seen with other content, else a late (out-of-order) arrival; the last two
//    are passed on, since the firmware's own time checks decide what is usable;
//  - anything else (a huge number, a wrap, a publisher restart at 0) is passed on and counted
//    as a resync; the window moves there only when the next message continues from it (a
//    restart), so neither one bogus number nor a restart can lock genuine traffic out.
class SequenceWindow {
 public:
  static constexpr int kWindow = 256;
  static constexpr int64_t kMaxGap = 100000;  // 33 min of INS at 50 Hz
  SeqVerdict check(int64_t seq, uint64_t content_hash, ChannelStats& st);

 private:
  struct Slot {
    int64_t seq = -1;
    uint64_t hash = 0;
  };
  void remember(int64_t seq, uint64_t hash);
  const Slot* find(int64_t seq) const;
  bool started_ = false;
  int64_t newest_ = 0;
  bool have_candidate_ = false;
  int64_t candidate_ = 0;  // the last number outside the window (a possible restart)
  std::array<Slot, kWindow> slots_{};
};

// FNV-1a over a message's bytes (content identity for the duplicate test).
uint64_t content_hash(const void* data, size_t size);

// Structural checks the generated decoder does not make safely: a type with variable-length
// fields gets a specialisation (input_guard.cpp). Default: nothing to check.
template <typename T>
bool structurally_sane(const void*, size_t) {
  return true;
}
template <>
bool structurally_sane<oscnav::sim_status_t>(const void* data, size_t size);

// Decodes into msg; returns false (never throws) for any failure, classified into st.
// LCM's generated C++ decoders throw std::length_error / std::bad_alloc on absurd array or
// string lengths, and compute `length - 1` in a signed int for a string length of INT32_MIN
// (undefined behaviour, found by tests/fuzz/fuzz_sil_decode): string lengths are checked
// first (structurally_sane), and every failure counts as undecodable.
template <typename T>
bool guarded_decode(const void* data, size_t size, T& msg, ChannelStats& st, bool& wrong_type) {
  wrong_type = false;
  bool ok = false;
  try {
    ok = size <= INT32_MAX && structurally_sane<T>(data, size) &&
         msg.decode(data, 0, static_cast<int>(size)) >= 0;
  } catch (...) {
    ok = false;
  }
  if (ok) return true;
  int64_t fp = 0;
  if (size >= 8) {
    const auto* b = static_cast<const uint8_t*>(data);
    for (int i = 0; i < 8; ++i) fp = static_cast<int64_t>((static_cast<uint64_t>(fp) << 8) | b[i]);
  }
  if (size >= 8 && fp != T::getHash()) {
    ++st.wrong_fingerprint;
    wrong_type = true;
  } else {
    ++st.undecodable;
  }
  return false;
}

// A reject log of at most kBurst lines per kPeriod; the rest are counted and reported as
// "N similar lines suppressed" once per period.
class RateLimitedLog {
 public:
  static constexpr int kBurst = 20;
  static constexpr std::chrono::seconds kPeriod{5};
  explicit RateLimitedLog(bool quiet) : quiet_(quiet) {}
  template <typename... A>
  void operator()(const char* fmt, A... a) {
    if (quiet_) return;
    roll();
    if (in_period_ >= kBurst) {
      ++suppressed_;
      return;
    }
    ++in_period_;
    std::fprintf(stderr, "[sil] ");
    std::fprintf(stderr, fmt, a...);
    std::fprintf(stderr, "\n");
  }
  // Reports what was suppressed in the finished period (call periodically and at exit).
  void flush();
  int64_t suppressed_total() const { return suppressed_total_; }

 private:
  void roll();
  bool quiet_;
  int in_period_ = 0;
  int64_t suppressed_ = 0, suppressed_total_ = 0;
  std::chrono::steady_clock::time_point period_start_ = std::chrono::steady_clock::now();
};

}  // namespace oscnav::sil
