// Shared by the model tests: sequences decoded side by side
// (Session::decode_lanes) against each decoded alone (Session::decode) on
// the part both Sessions have encoded.
#pragma once

#include <catch2/catch.hpp>

#include <algorithm>
#include <array>
#include <span>
#include <vector>

#include "model/model.h"

namespace seamgen_test {

// Eight options that make the lanes differ and leave the batch at different
// steps: greedy, sampled at two temperatures, a short t_max, a forced prefix
// (the greedy sequence's first chain) and forbidden edges (that chain's).
// Checks every lane's tokens and hit_t_max against decode() alone and
// returns how many lanes decoded a sequence of a length no other lane has.
inline int check_lanes_equal_alone(seamgen::Session& alone, seamgen::Session& lanes) {
  REQUIRE(lanes.lanes() >= 8);
  seamgen::DecodeOptions greedy;
  greedy.greedy = true;
  const seamgen::DecodeResult g = alone.decode(greedy);
  std::vector<int> prefix;
  std::vector<std::array<int, 2>> forbid;
  for (size_t i = 0; i < g.tokens.size() && g.tokens[i] >= seamgen::kVertexToken; ++i) {
    prefix.push_back(g.tokens[i]);
    if (i > 0) forbid.push_back({g.tokens[i - 1] - seamgen::kVertexToken, g.tokens[i] - seamgen::kVertexToken});
  }
  if (prefix.size() < 2) prefix.clear();
  else prefix.push_back(seamgen::kEOC);
  std::vector<seamgen::DecodeOptions> opts(8);
  opts[0] = greedy;
  for (int j = 1; j < 8; ++j) {
    opts[j].seed = 100 + j;
    opts[j].temperature = j % 2 ? 0.1 : 1.0;
  }
  opts[3].t_max = 5;
  opts[6].forced_prefix = prefix;
  opts[7].forbidden = forbid;
  const std::vector<seamgen::DecodeResult> r = lanes.decode_lanes(opts);
  REQUIRE(r.size() == opts.size());
  std::vector<size_t> lengths;
  for (size_t j = 0; j < opts.size(); ++j) {
    INFO("lane " << j);
    const seamgen::DecodeResult a = alone.decode(opts[j]);
    CHECK(r[j].tokens == a.tokens);
    CHECK(r[j].hit_t_max == a.hit_t_max);
    lengths.push_back(a.tokens.size());
  }
  CHECK(r[3].tokens.size() <= 5);
  int unique = 0;
  for (size_t j = 0; j < lengths.size(); ++j) {
    int same = 0;
    for (size_t i = 0; i < lengths.size(); ++i) same += lengths[i] == lengths[j];
    unique += same == 1;
  }
  return unique;
}

// What check_shared_samples saw over its calls.
struct SharedLanes {
  int64_t rows = 0;        // rows the lanes Session forwarded (Session::decode_rows)
  int64_t lane_steps = 0;  // the eight sequences' steps, summed
  int split = 0;           // decode_lanes calls whose eight sequences were not all the same
  int shared = 0;          // calls where some sequences shared rows (rows < lane_steps)
};

// Eight samples that differ only in their seeds, at `temperature`: decoded
// side by side they are forwarded as one row while they agree and split
// when their draws differ. Checks each sequence's tokens and hit_t_max
// against decode() alone, and that the Session's own mask state afterwards
// is sequence 0's (its allowed list after decoding sequence 0 alone).
inline void check_shared_samples(seamgen::Session& alone, seamgen::Session& lanes, double temperature,
                                 SharedLanes& seen) {
  REQUIRE(lanes.lanes() >= 8);
  std::vector<seamgen::DecodeOptions> opts(8);
  for (int j = 0; j < 8; ++j) {
    opts[j].seed = 200 + j;
    opts[j].temperature = temperature;
  }
  const std::vector<seamgen::DecodeResult> r = lanes.decode_lanes(opts);
  REQUIRE(r.size() == opts.size());
  const std::span<const uint32_t> after = lanes.mask_allowed();
  const std::vector<uint32_t> lane0_allowed(after.begin(), after.end());
  int64_t steps = 0;
  bool all_same = true;
  size_t longest = 0;
  for (size_t j = 0; j < opts.size(); ++j) {
    INFO("lane " << j << ", temperature " << temperature);
    const seamgen::DecodeResult a = alone.decode(opts[j]);
    CHECK(r[j].tokens == a.tokens);
    CHECK(r[j].hit_t_max == a.hit_t_max);
    if (j == 0) {
      const std::span<const uint32_t> al = alone.mask_allowed();
      CHECK(std::vector<uint32_t>(al.begin(), al.end()) == lane0_allowed);
    }
    steps += static_cast<int64_t>(a.tokens.size());
    all_same = all_same && r[j].tokens == r[0].tokens;
    longest = std::max(longest, a.tokens.size());
  }
  // At least the longest sequence's steps, at most every sequence's.
  CHECK(lanes.decode_rows() >= static_cast<int64_t>(longest));
  CHECK(lanes.decode_rows() <= steps);
  seen.rows += lanes.decode_rows();
  seen.lane_steps += steps;
  seen.split += all_same ? 0 : 1;
  seen.shared += lanes.decode_rows() < steps ? 1 : 0;
}

}  // namespace seamgen_test
