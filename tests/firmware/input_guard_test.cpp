// The SIL node's sequence window (firmware/ports/sil/input_guard.hpp): a jump, a wrap and a
// publisher restart are counted and genuine traffic is accepted at once; duplicates are told
// from conflicting numbers by content; nothing locks a channel out.
#include "input_guard.hpp"

#include <gtest/gtest.h>

#include <cstdint>
#include <limits>

using oscnav::sil::ChannelStats;
using oscnav::sil::SequenceWindow;
using oscnav::sil::SeqVerdict;

namespace {
// A genuine message's content hash: a function of its number (distinct per message).
uint64_t genuine(int64_t seq) { return static_cast<uint64_t>(seq) * 2654435761u + 17u; }
}  // namespace

TEST(SequenceWindow, InOrderGapsDuplicatesAndLateArrivals) {
  SequenceWindow w;
  ChannelStats st;
  for (int64_t s = 0; s < 10; ++s) EXPECT_EQ(w.check(s, genuine(s), st), SeqVerdict::kAccept);
  EXPECT_EQ(w.check(9, genuine(9), st), SeqVerdict::kDropDuplicate);
  EXPECT_EQ(w.check(13, genuine(13), st), SeqVerdict::kAccept);  // 10..12 missing
  EXPECT_EQ(st.missing, 3);
  EXPECT_EQ(w.check(11, genuine(11), st), SeqVerdict::kAccept);  // late: passed on
  EXPECT_EQ(st.out_of_order, 1);
  EXPECT_EQ(st.missing, 2);
  EXPECT_EQ(w.check(11, genuine(11), st), SeqVerdict::kDropDuplicate);
  EXPECT_EQ(st.duplicate, 2);
  EXPECT_EQ(st.resync, 0);
}

TEST(SequenceWindow, FutureNumberDoesNotTurnTheGenuineOneIntoADuplicate) {
  SequenceWindow w;
  ChannelStats st;
  for (int64_t s = 0; s <= 100; ++s) w.check(s, genuine(s), st);
  EXPECT_EQ(w.check(103, 0xBAD, st), SeqVerdict::kAccept);  // forged, 3 ahead
  for (int64_t s = 101; s <= 110; ++s)
    EXPECT_EQ(w.check(s, genuine(s), st), SeqVerdict::kAccept) << s;
  EXPECT_EQ(st.seq_conflict, 1);  // the genuine 103 has other content
  EXPECT_EQ(st.duplicate, 0);
  EXPECT_EQ(st.out_of_order, 2);  // 101, 102 came after 103
}

TEST(SequenceWindow, HugeNumberIsPassedOnAndTheStreamGoesOn) {
  SequenceWindow w;
  ChannelStats st;
  for (int64_t s = 0; s <= 100; ++s) w.check(s, genuine(s), st);
  EXPECT_EQ(w.check(int64_t{1} << 62, 0xBAD, st), SeqVerdict::kAccept);
  EXPECT_EQ(st.resync, 1);
  for (int64_t s = 101; s <= 200; ++s)
    EXPECT_EQ(w.check(s, genuine(s), st), SeqVerdict::kAccept) << s;
  EXPECT_EQ(st.missing, 0) << "the stray number must not make the stream look like a gap";
  EXPECT_EQ(st.out_of_order + st.duplicate + st.seq_conflict, 0);
}

TEST(SequenceWindow, PublisherRestartAndWrapResynchronise) {
  SequenceWindow w;
  ChannelStats st;
  for (int64_t s = 0; s <= 5000; ++s) w.check(s, genuine(s), st);
  for (int64_t s = 0; s <= 50; ++s)  // the publisher restarts at 0 with new content
    EXPECT_EQ(w.check(s, genuine(s) ^ 1u, st), SeqVerdict::kAccept) << s;
  EXPECT_EQ(st.resync, 1);
  EXPECT_EQ(st.duplicate, 0);
  EXPECT_EQ(w.check(50, genuine(50) ^ 1u, st), SeqVerdict::kDropDuplicate);
  const int64_t top = std::numeric_limits<int64_t>::max();
  SequenceWindow v;
  ChannelStats sv;
  for (int64_t s = top - 20; s < top; ++s) v.check(s, genuine(s), sv);
  v.check(top, genuine(top), sv);
  const int64_t low = std::numeric_limits<int64_t>::min();
  for (int64_t s = low; s < low + 20; ++s)
    EXPECT_EQ(v.check(s, genuine(s), sv), SeqVerdict::kAccept);
  EXPECT_EQ(sv.resync, 1);
  EXPECT_EQ(sv.missing, 0);
}
