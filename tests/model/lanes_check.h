// Shared by the model tests: sequences decoded side by side
// (Session::decode_lanes) against each decoded alone (Session::decode) on
// the part both Sessions have encoded.
#pragma once

#include <catch2/catch.hpp>

#include <array>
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

}  // namespace seamgen_test
