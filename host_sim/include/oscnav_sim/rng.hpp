// Deterministic, portable random numbers: xoshiro256** seeded by splitmix64, with
// Box-Muller normals. Same seed gives the same stream on every platform and library,
// which std::normal_distribution does not promise.
#pragma once
#include <cstdint>

namespace oscnav::sim {

class Rng {
 public:
  explicit Rng(uint64_t seed);
  uint64_t next_u64();
  double uniform();  // (0, 1), never 0
  double normal();   // N(0, 1)
  // Independent child stream (for one model), derived from this stream's seed and a tag.
  Rng fork(uint64_t tag) const;

 private:
  uint64_t s_[4];
  uint64_t seed_;
  double spare_ = 0.0;
  bool has_spare_ = false;
};

}  // namespace oscnav::sim
