// chute ensemble RUN@STEP --members M --perturbation EPS [--until T] [--jobs N]: a
// predictability ensemble of exact forks (provenance/batch/ensemble.hpp). Runs the members that
// are not finished yet as `chute fork` children (at most --jobs at once, their output in
// STORE/ensembles/<parent>-<step>/member-K.log), checks that member 0 reproduces the
// parent's bits, and reports each member's next burst and its divergence from member 0;
// --plot draws the divergence and the onsets against the lead time.
#include <cmath>
#include <cstdio>
#include <fstream>
#include <string>
#include <thread>

#include "cli/json_text.hpp"
#include "cli/option_checks.hpp"
#include "cli/output_path.hpp"
#include "cli/python_script.hpp"
#include "cli/store_option.hpp"
#include "cli/verbs.hpp"
#include "provenance/batch/child_processes.hpp"
#include "provenance/batch/ensemble.hpp"
#include "provenance/run/run_reference.hpp"
#include "provenance/run/scratch_dir.hpp"
#include "provenance/run/stop_request.hpp"

namespace chute::cli {

namespace {

struct EnsembleOptions {
  std::string point;
  std::size_t members = 8;
  double eps = 1e-6;
  std::optional<double> until;
  std::optional<double> checkpoint_every;
  std::size_t jobs = 1;
  int threads = 1;
  bool plot = false;
  std::string output;
  std::optional<std::string> store;
};

std::string num(double v) {
  if (!std::isfinite(v)) return "-";
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.4g", v);
  return buf;
}

// Forks the members not yet finished, `o.jobs` at once, each a child `chute fork` with its
// log in the ensemble's folder. 0, or the exit status for the verb (143 when stopped).
int run_members(storage::RunStore& store, const EnsembleOptions& o,
                const provenance::EnsembleRequest& r,
                const std::vector<provenance::ForkRequest>& requests,
                const std::vector<std::string>& ids) {
  const auto folder = store.root() / "ensembles" /
                      (r.parent_run.substr(0, 12) + "-" + std::to_string(r.parent_step));
  std::filesystem::create_directories(folder);
  std::vector<provenance::ChildCommand> commands;
  std::vector<std::size_t> which;
  for (std::size_t k = 0; k < requests.size(); ++k) {
    if (store.has_run(ids[k]) && store.status(ids[k]).finished) continue;
    std::vector<std::string> argv = {"chute", "fork", r.parent_run + "@" + std::to_string(r.parent_step),
                                     "--store", store.root().string(), "--threads",
                                     std::to_string(o.threads), "--note", requests[k].note};
    for (const auto& a : requests[k].assignments) argv.insert(argv.end(), {"--set", a});
    if (requests[k].perturbation)
      argv.insert(argv.end(), {"--perturb", provenance::format_float(requests[k].perturbation->eps),
                               "--member", std::to_string(requests[k].perturbation->member)});
    commands.push_back({argv, folder / ("member-" + std::to_string(k) + ".log")});
    which.push_back(k);
  }
  std::fprintf(stderr, "ensemble of run %s at step %llu: %zu members, %zu to run, %zu at once\n",
               r.parent_run.substr(0, 12).c_str(), static_cast<unsigned long long>(r.parent_step),
               r.members, commands.size(), o.jobs);
  const auto status = provenance::run_children(
      std::filesystem::read_symlink("/proc/self/exe"), commands, o.jobs,
      [&](std::size_t i) { std::fprintf(stderr, "member %zu: running as %s\n", which[i], ids[which[i]].substr(0, 12).c_str()); },
      [&](std::size_t i, int rc) {
        std::fprintf(stderr, "member %zu: %s\n", which[i],
                     rc == 0 ? "finished" : ("exit " + std::to_string(rc) + ", log " +
                                             commands[i].log.string()).c_str());
      },
      [] { return provenance::stop_signal() != 0; });
  for (int rc : status)
    if (rc != 0) return rc == provenance::kNotStarted ? 143 : 1;
  return 0;
}

void print_report(const provenance::EnsembleRequest& r, const provenance::EnsembleReport& rep) {
  std::printf("ensemble of run %s at flow time %s (step %llu), %zu members, eps %s\n",
              r.parent_run.substr(0, 12).c_str(), num(rep.fork_time).c_str(),
              static_cast<unsigned long long>(r.parent_step), r.members,
              provenance::format_float(r.eps).c_str());
  std::printf("member 0 %s its parent's bits at %zu of %zu common recorded steps\n",
              rep.member0_mismatches == 0 ? "reproduces" : "DOES NOT reproduce",
              rep.member0_common_steps - rep.member0_mismatches, rep.member0_common_steps);
  std::printf("parent's next burst after the fork: %s\n", num(rep.parent_next_burst_start).c_str());
  std::printf("%6s %-12s %12s %14s %14s\n", "member", "run", "next burst", "RMS dr (end)",
              "dKE/KE (end)");
  for (const auto& m : rep.members)
    std::printf("%6zu %-12s %12s %14s %14s\n", m.member, m.run_id.substr(0, 12).c_str(),
                num(m.next_burst_start).c_str(),
                num(m.rms_displacement.empty() ? NAN : m.rms_displacement.back()).c_str(),
                num(m.energy_difference.empty() ? NAN : m.energy_difference.back()).c_str());
}

// The members' divergence as a figure (chute_ensemble_plot.py); its exit status.
int plot_report(const EnsembleOptions& o, const provenance::EnsembleRequest& r,
                const provenance::EnsembleReport& rep) {
  provenance::ScratchDir scratch("ensemble");
  const auto json = scratch.path() / "ensemble.json";
  {
    std::ofstream out(json);
    out << "{\"parent\":\"" << r.parent_run << "\",\"fork_time\":" << json_number(rep.fork_time)
        << ",\"parent_next_burst\":" << json_number(rep.parent_next_burst_start) << ",\"members\":[";
    for (std::size_t k = 0; k < rep.members.size(); ++k) {
      const auto& m = rep.members[k];
      out << (k ? "," : "") << "{\"member\":" << m.member << ",\"next_burst\":"
          << json_number(m.next_burst_start) << ",\"time\":" << json_array(m.time)
          << ",\"rms\":" << json_array(m.rms_displacement)
          << ",\"energy_time\":" << json_array(m.energy_time)
          << ",\"energy\":" << json_array(m.energy_difference) << "}";
    }
    out << "]}\n";
  }
  const std::string png = o.output.empty() ? "chute-ensemble-" + r.parent_run.substr(0, 12) + ".png"
                                           : o.output;
  return run_python_script("chute ensemble", "chute_ensemble_plot.py", {json.string(), "-o", png});
}

int ensemble(const EnsembleOptions& o) {
  if (o.plot && !o.output.empty()) refuse_output_inside_store(o.output, o.store);
  provenance::install_stop_handlers();
  storage::RunStore store = open_store(o.store);
  const auto ref = provenance::parse_run_reference(o.point, /*step_required=*/true);
  provenance::EnsembleRequest r;
  r.parent_run = store.resolve_run(ref.run);
  r.parent_step = *ref.step;
  r.members = o.members;
  r.eps = o.eps;
  r.until = o.until;
  r.checkpoint_every = o.checkpoint_every;

  const auto requests = provenance::ensemble_requests(r);
  std::vector<std::string> ids;
  for (const auto& q : requests) ids.push_back(provenance::plan_fork(store, q).run_id);
  if (const int rc = run_members(store, o, r, requests, ids); rc != 0) return rc;

  const auto rep = provenance::analyse_ensemble(store, r, ids);
  print_report(r, rep);
  const int rc = rep.member0_mismatches == 0 ? 0 : 1;
  if (!o.plot) return rc;
  const int drawn = plot_report(o, r, rep);
  return rc != 0 ? rc : drawn;
}

}  // namespace

void register_ensemble(CLI::App& app) {
  auto* cmd = app.add_subcommand(
      "ensemble", "A predictability ensemble: M exact forks of one checkpoint, perturbed");
  auto o = std::make_shared<EnsembleOptions>();
  cmd->add_option("point", o->point, "RUN@STEP: the parent run and one of its checkpoint steps")
      ->required();
  cmd->add_option("--members", o->members, "Members, member 0 unperturbed (default 8)")
      ->check(whole_number_at_least(2));
  cmd->add_option("--perturbation", o->eps,
                  "EPS: velocities scaled by 1 + EPS xi, xi in [-1, 1) (default 1e-6)")
      ->check(CLI::Range(0.0, 1.0));
  cmd->add_option("--until", o->until, "Every member's run.duration (default: the parent's)")
      ->check(finite_non_negative());
  cmd->add_option("--checkpoint-every", o->checkpoint_every,
                  "The members' checkpoint interval: where the RMS displacement is measured "
                  "(default: the parent's)")
      ->check(CLI::PositiveNumber);
  cmd->add_option("--jobs", o->jobs, "Members at once (default 1)")->check(whole_number_at_least(1));
  cmd->add_option("--threads", o->threads, "OpenMP threads per member (default 1)")
      ->check(thread_count());
  cmd->add_flag("--plot", o->plot, "Draw the divergence from member 0 and the burst onsets");
  cmd->add_option("-o,--output", o->output,
                  "PNG for --plot (default: chute-ensemble-<run>.png in the current folder)");
  add_store_option(cmd, o->store);
  cmd->callback([o] { set_exit_code(ensemble(*o)); });
}

}  // namespace chute::cli
