#include "input_guard.hpp"

namespace oscnav::sil {

// sim_status_t: fingerprint, utime, seq (8 bytes each), then the scenario string as an int32
// length (including the terminating NUL) and its bytes. The length must be 1..the bytes left.
template <>
bool structurally_sane<oscnav::sim_status_t>(const void* data, size_t size) {
  constexpr size_t kStringAt = 24;
  if (size < kStringAt + 4) return true;  // too short: the decoder itself refuses it
  const auto* b = static_cast<const uint8_t*>(data) + kStringAt;
  const uint32_t u = (uint32_t{b[0]} << 24) | (uint32_t{b[1]} << 16) | (uint32_t{b[2]} << 8) | b[3];
  const int64_t len = static_cast<int32_t>(u);
  return len >= 1 && static_cast<uint64_t>(len) <= size - kStringAt - 4;
}

uint64_t content_hash(const void* data, size_t size) {
  uint64_t h = 1469598103934665603ULL;
  const auto* b = static_cast<const uint8_t*>(data);
  for (size_t i = 0; i < size; ++i) {
    h ^= b[i];
    h *= 1099511628211ULL;
  }
  return h;
}

void SequenceWindow::remember(int64_t seq, uint64_t hash) {
  Slot& s = slots_[static_cast<size_t>(static_cast<uint64_t>(seq) % kWindow)];
  s.seq = seq;
  s.hash = hash;
}

const SequenceWindow::Slot* SequenceWindow::find(int64_t seq) const {
  const Slot& s = slots_[static_cast<size_t>(static_cast<uint64_t>(seq) % kWindow)];
  return s.seq == seq ? &s : nullptr;
}

SeqVerdict SequenceWindow::check(int64_t seq, uint64_t hash, ChannelStats& st) {
  if (!started_) {
    started_ = true;
    newest_ = seq;
    remember(seq, hash);
    return SeqVerdict::kAccept;
  }
  // Differences without signed overflow: a hostile seq may be anywhere in int64.
  const bool ahead = seq > newest_;
  const uint64_t dist = ahead ? static_cast<uint64_t>(seq) - static_cast<uint64_t>(newest_)
                              : static_cast<uint64_t>(newest_) - static_cast<uint64_t>(seq);
  if (ahead && dist <= static_cast<uint64_t>(kMaxGap)) {
    st.missing += static_cast<int64_t>(dist) - 1;
    newest_ = seq;
    remember(seq, hash);
    return SeqVerdict::kAccept;
  }
  if (!ahead && dist < static_cast<uint64_t>(kWindow)) {
    if (const Slot* s = find(seq)) {
      if (s->hash == hash) {
        ++st.duplicate;
        return SeqVerdict::kDropDuplicate;
      }
      ++st.seq_conflict;
      remember(seq, hash);
      return SeqVerdict::kAccept;
    }
    ++st.out_of_order;
    if (st.missing > 0) --st.missing;  // counted missing when the newer one came
    remember(seq, hash);
    return SeqVerdict::kAccept;
  }
  // Outside the window. A second message continuing from an earlier jump confirms a restart
  // (or a wrap): the window moves there. A single stray number is passed on and counted, and
  // the window stays, so the genuine stream is not mistaken for a gap.
  const bool confirms = have_candidate_ && seq > candidate_ &&
                        static_cast<uint64_t>(seq) - static_cast<uint64_t>(candidate_) <= 16u;
  if (confirms) {
    newest_ = seq;
    slots_.fill(Slot{});
    remember(seq, hash);
    have_candidate_ = false;
    return SeqVerdict::kAccept;
  }
  ++st.resync;
  candidate_ = seq;
  have_candidate_ = true;
  return SeqVerdict::kAccept;
}

void RateLimitedLog::roll() {
  const auto now = std::chrono::steady_clock::now();
  if (now - period_start_ < kPeriod) return;
  flush();
  period_start_ = now;
  in_period_ = 0;
}

void RateLimitedLog::flush() {
  if (suppressed_ > 0 && !quiet_)
    std::fprintf(stderr, "[sil] %lld similar lines suppressed\n",
                 static_cast<long long>(suppressed_));
  suppressed_total_ += suppressed_;
  suppressed_ = 0;
}

}  // namespace oscnav::sil
