// chute fork RUN@STEP --set key=value ... [--note TEXT]: a new run continuing the parent's
// checkpoint at STEP with changed parameters (provenance/run/fork.hpp), executed like `chute
// run`. Repeating the command continues an interrupted fork.
#include <cstdio>
#include <string>
#include <vector>

#include "cli/driver_progress.hpp"
#include "cli/option_checks.hpp"
#include "cli/stepping_options.hpp"
#include "cli/store_option.hpp"
#include "cli/verbs.hpp"
#include "provenance/run/fork.hpp"
#include "provenance/manifest/key_reference.hpp"
#include "provenance/run/run_reference.hpp"

namespace chute::cli {

namespace {

struct ForkOptions {
  std::string point;
  std::vector<std::string> set;
  std::string note;
  std::optional<std::string> store;
  int threads = 0;
  long long steps = -1;
  std::optional<double> perturb;
  std::optional<long long> member;
};

int fork_verb(const ForkOptions& o) {
  apply_threads(o.threads);
  provenance::install_stop_handlers();
  storage::RunStore store = open_store(o.store);
  const provenance::RunReference point =
      provenance::parse_run_reference(o.point, /*step_required=*/true);
  const std::uint64_t step = *point.step;
  provenance::ForkRequest request;
  request.parent_run = store.resolve_run(point.run);
  request.parent_step = step;
  request.assignments = o.set;
  request.note = o.note;
  if (o.perturb.has_value() != o.member.has_value())
    throw std::invalid_argument(
        "--perturb EPS and --member K go together (member 0 is the "
        "fork without them)");
  if (o.perturb)
    request.perturbation =
        provenance::ForkOrigin::Perturbation{*o.perturb, static_cast<std::uint64_t>(*o.member)};
  provenance::DriverOptions d = terminal_driver_options();
  apply_steps(o.steps, d);
  const auto r = provenance::fork_run(store, request, d);
  std::printf("fork %s of %s@%llu\n", r.run_id.c_str(), request.parent_run.c_str(),
              static_cast<unsigned long long>(step));
  print_run_result(store, r);
  return run_exit_code(r);
}

}  // namespace

void register_fork(CLI::App& app) {
  auto* cmd = app.add_subcommand(
      "fork", "Continue a run's checkpoint as a new run with changed parameters");
  auto o = std::make_shared<ForkOptions>();
  cmd->add_option("point", o->point, "RUN@STEP: the parent run and one of its checkpoint steps")
      ->required();
  cmd->add_option(
      "--set", o->set,
      "section.key=value to change (" + provenance::forkable_keys_text() + "); repeatable");
  cmd->add_option("--note", o->note, "Free text recorded in the Forked event (not hashed)");
  cmd->add_option("--perturb", o->perturb,
                  "Scale every mobile velocity by 1 + EPS xi at the start (an ensemble member)")
      ->check(CLI::PositiveNumber);
  cmd->add_option("--member", o->member,
                  "With --perturb: the member K >= 1 whose xi (RNG keyed by K and the id) it uses")
      ->check(whole_number_at_least(1));
  add_store_option(cmd, o->store);
  add_threads_option(cmd, o->threads);
  add_steps_option(cmd, o->steps);
  cmd->callback([o] { set_exit_code(fork_verb(*o)); });
}

}  // namespace chute::cli
