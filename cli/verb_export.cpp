// chute export RUN -o FILE [--all|--latest]: the run as one self-contained bundle file
// (provenance/run/bundle.hpp): manifest, event log, checkpoints (first and last, all, or the
// latest) and profiles.
#include <cstdio>
#include <string>

#include "cli/output_path.hpp"
#include "cli/store_option.hpp"
#include "cli/verbs.hpp"
#include "provenance/run/bundle.hpp"
#include "provenance/run/stop_request.hpp"

namespace chute::cli {

namespace {

struct ExportOptions {
  std::string run;
  std::string output;
  bool all = false;
  bool latest = false;
  std::optional<std::string> store;
};

int export_verb(const ExportOptions& o) {
  refuse_output_inside_store(o.output, o.store);
  provenance::install_stop_handlers();
  storage::RunStore store = open_store(o.store);
  const std::string id = store.resolve_run(o.run);
  provenance::ExportOptions options;
  if (o.all && o.latest) throw std::invalid_argument("--all and --latest: give one");
  options.checkpoints = o.all      ? provenance::BundleCheckpoints::all
                        : o.latest ? provenance::BundleCheckpoints::latest
                                   : provenance::BundleCheckpoints::ends;
  provenance::ExportResult r;
  try {
    r = provenance::export_bundle(store, id, o.output, options);
  } catch (const provenance::StopRequested&) {
    const int sig = provenance::stop_signal();
    std::fprintf(stderr, "chute export: stopped by %s; %s was not written\n",
                 provenance::signal_name(sig).c_str(), o.output.c_str());
    return 128 + sig;
  }
  std::printf("exported run %s with %zu checkpoint%s to %s (%llu bytes)\n", id.c_str(),
              r.checkpoints, r.checkpoints == 1 ? "" : "s", o.output.c_str(),
              static_cast<unsigned long long>(r.bytes));
  return 0;
}

}  // namespace

void register_export(CLI::App& app) {
  auto* cmd = app.add_subcommand("export", "Write a run as a self-contained bundle file");
  auto o = std::make_shared<ExportOptions>();
  cmd->add_option("run", o->run, "Run id or a unique prefix of at least 6 hex digits")->required();
  cmd->add_option("-o,--output", o->output, "Bundle file to write")->required();
  cmd->add_flag("--all", o->all, "Include every checkpoint (default: the first and the last)");
  cmd->add_flag("--latest", o->latest,
                "Include only the latest checkpoint (and a fork's start): enough to resume");
  add_store_option(cmd, o->store);
  cmd->callback([o] { set_exit_code(export_verb(*o)); });
}

}  // namespace chute::cli
