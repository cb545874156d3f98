// RUN and RUN@STEP: one parser and one checkpoint lookup for every verb that takes them.
#include <catch2/catch.hpp>

#include "provenance/run/run_reference.hpp"

using namespace chute;
using Catch::Contains;
using provenance::parse_run_reference;

TEST_CASE("RUN and RUN@STEP parse, and anything else is refused with the text named",
          "[provenance][run_reference]") {
  const auto plain = parse_run_reference("5ea1f0");
  CHECK(plain.run == "5ea1f0");
  CHECK_FALSE(plain.step);
  const auto at = parse_run_reference("5ea1f0@120000");
  CHECK(at.run == "5ea1f0");
  CHECK(at.step == 120000u);
  CHECK(parse_run_reference("5ea1f0@0").step == 0u);

  CHECK_THROWS_WITH(parse_run_reference("5ea1f0", /*step_required=*/true),
                    Contains("'5ea1f0': no step; expected RUN@STEP"));
  CHECK_THROWS_WITH(parse_run_reference("@12"), Contains("'@12': no run"));
  CHECK_THROWS_WITH(parse_run_reference(""), Contains("no run"));
  for (const char* bad : {"ab@", "ab@x", "ab@12x", "ab@-1", "ab@ 12", "ab@1.5",
                          "ab@99999999999999999999"}) {
    INFO(bad);
    CHECK_THROWS_AS(parse_run_reference(bad), std::invalid_argument);
    CHECK_THROWS_WITH(parse_run_reference(bad), Contains("is not a whole number of steps"));
  }
}

TEST_CASE("a checkpoint is found by its step, or the run's checkpointed steps are listed",
          "[provenance][run_reference]") {
  storage::RunStatus s;
  s.run_id = "abc";
  CHECK_THROWS_WITH(provenance::checkpoint_at_step(s, 5),
                    Contains("run abc has no checkpoint at step 5 (its checkpoints: none)"));
  s.checkpoints = {{100, std::string(64, '1'), std::string(64, 'a'), ""},
                   {200, std::string(64, '2'), std::string(64, 'b'), ""}};
  CHECK(provenance::checkpoint_at_step(s, 200).address == std::string(64, '2'));
  CHECK_THROWS_WITH(provenance::checkpoint_at_step(s, 150),
                    Contains("no checkpoint at step 150 (its checkpoints: 100, 200)"));
}
