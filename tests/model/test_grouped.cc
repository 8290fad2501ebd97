// The grouped stop decision (trainer/SAMPLING.md "Grouped stop decision")
// against the reference sampler's draw_grouped on 300 recorded cases
// (tests/data/golden/grouped_draws.json, made by make_grouped_draws.py):
// chain starts and in-chain steps, greedy and sampled, three temperatures,
// stop biases on and off. Also known answers where the grouped rule and the
// plain argmax disagree.
#include <catch2/catch.hpp>

#include <cstdint>
#include <fstream>
#include <vector>

#include <nlohmann/json.hpp>

#include "model/model.h"

using seamgen::draw_grouped;

TEST_CASE("grouped stop decision matches the reference sampler on recorded cases") {
  std::ifstream in(std::string(SEAMGEN_SOURCE_DIR) + "/tests/data/golden/grouped_draws.json");
  REQUIRE(in.good());
  const nlohmann::json j = nlohmann::json::parse(in);
  const auto& cases = j.at("cases");
  REQUIRE(cases.size() == 300);
  int specials = 0, vertices = 0;
  for (const auto& c : cases) {
    std::vector<uint32_t> ids;
    std::vector<float> lg;
    for (const auto& v : c.at("ids")) ids.push_back(v.get<uint32_t>());
    for (const auto& v : c.at("logits")) lg.push_back(static_cast<float>(v.get<double>()));
    const size_t got = draw_grouped(ids.data(), lg.data(), ids.size(), c.at("T").get<double>(),
                                    c.at("u").get<double>(), c.at("greedy").get<bool>(),
                                    c.at("eoc_bias").get<double>(), c.at("eos_bias").get<double>());
    INFO("case " << c.dump());
    CHECK(got == c.at("index").get<size_t>());
    (ids[got] < 2 ? specials : vertices)++;
  }
  // the cases exercise both outcomes
  CHECK(specials > 30);
  CHECK(vertices > 30);
}

TEST_CASE("grouped greedy stops when the stop probability beats the vertex group, not one vertex") {
  // [EOC], [EOS], four vertices. EOC alone has the largest logit, but the
  // four vertices together are more likely: the grouped rule continues.
  const std::vector<uint32_t> ids = {0, 1, 10, 11, 12, 13};
  const std::vector<float> lg = {1.0f, -5.0f, 0.5f, 0.6f, 0.4f, 0.55f};
  CHECK(seamgen::argmax_first(lg.data(), lg.size()) == 0);
  const size_t g = draw_grouped(ids.data(), lg.data(), ids.size(), 0.1, 0.0, true, 0.0, 0.0);
  CHECK(g == 3);  // the most likely vertex (logit 0.6)
  // With an [EOC] bias of +2 the stop wins.
  CHECK(draw_grouped(ids.data(), lg.data(), ids.size(), 0.1, 0.0, true, 2.0, 0.0) == 0);
  // Chain start: [EOS] against 3 vertices; P(EOS) = 1/3 < P(vertices) = 2/3.
  const std::vector<uint32_t> st = {1, 5, 6, 7};
  const std::vector<float> sl = {0.0f, -0.4054651f, -0.4054651f, -0.4054651f};  // e^-0.405 = 2/3
  CHECK(draw_grouped(st.data(), sl.data(), st.size(), 0.1, 0.0, true, 0.0, 0.0) == 1);  // first vertex
  CHECK(draw_grouped(st.data(), sl.data(), st.size(), 0.1, 0.0, true, 0.0, 1.0) == 0);  // biased: stop
}

TEST_CASE("grouped sampling uses one uniform: low u picks the first group, high u the last") {
  const std::vector<uint32_t> ids = {0, 1, 10, 11};
  const std::vector<float> lg = {0.0f, 0.0f, 0.0f, 0.0f};  // masses 1/4, 1/4, 1/2
  CHECK(draw_grouped(ids.data(), lg.data(), ids.size(), 1.0, 0.1, false, 0.0, 0.0) == 0);
  CHECK(draw_grouped(ids.data(), lg.data(), ids.size(), 1.0, 0.3, false, 0.0, 0.0) == 1);
  // u in the vertex group [0.5, 1): rescaled to [0, 1) over the two equal vertices
  CHECK(draw_grouped(ids.data(), lg.data(), ids.size(), 1.0, 0.6, false, 0.0, 0.0) == 2);
  CHECK(draw_grouped(ids.data(), lg.data(), ids.size(), 1.0, 0.9, false, 0.0, 0.0) == 3);
}
