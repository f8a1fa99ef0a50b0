// Rng: PCG32 (O'Neill), small state, fast, with independent streams chosen by a stream id, so that
// exploration, replay sampling and initialisation never share a sequence. Its whole state is two
// words, which is what a checkpoint stores.
#pragma once

#include <cstdint>

namespace rls {

class Rng {
 public:
  Rng() : Rng(0, 0) {}
  Rng(uint64_t seed, uint64_t stream) { reseed(seed, stream); }

  void reseed(uint64_t seed, uint64_t stream) {
    state_ = 0;
    increment_ = (stream << 1u) | 1u;
    next_u32();
    state_ += seed;
    next_u32();
  }

  uint32_t next_u32() {
    const uint64_t old = state_;
    state_ = old * 6364136223846793005ULL + increment_;
    const uint32_t xorshifted = static_cast<uint32_t>(((old >> 18u) ^ old) >> 27u);
    const uint32_t rot = static_cast<uint32_t>(old >> 59u);
    return (xorshifted >> rot) | (xorshifted << ((32u - rot) & 31u));
  }

  // Uniform in [0, bound) without modulo bias (Lemire's multiply-and-reject). bound must be > 0.
  uint32_t uniform_below(uint32_t bound) {
    uint64_t product = static_cast<uint64_t>(next_u32()) * bound;
    uint32_t low = static_cast<uint32_t>(product);
    if (low < bound) {
      const uint32_t threshold = (0u - bound) % bound;
      while (low < threshold) {
        product = static_cast<uint64_t>(next_u32()) * bound;
        low = static_cast<uint32_t>(product);
      }
    }
    return static_cast<uint32_t>(product >> 32);
  }

  // Uniform in [0, 1) with 24 random bits, exactly representable as float.
  float uniform_float() { return static_cast<float>(next_u32() >> 8) * (1.0f / 16777216.0f); }
  // Uniform in [low, high).
  float uniform_float(float low, float high) { return low + (high - low) * uniform_float(); }

  struct State {
    uint64_t state;
    uint64_t increment;
  };
  State save() const { return {state_, increment_}; }
  void restore(const State& saved) {
    state_ = saved.state;
    increment_ = saved.increment | 1u;
  }

 private:
  uint64_t state_;
  uint64_t increment_;
};

}  // namespace rls
