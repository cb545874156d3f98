#include "cli/verbs.hpp"

namespace chute::cli {

namespace {
int g_exit_code = 0;
}

void set_exit_code(int code) {
  g_exit_code = code;
}
int exit_code() {
  return g_exit_code;
}

void register_verbs(CLI::App& app) {
  register_run(app);
  register_resume(app);
  register_digest(app);
  register_log(app);
  register_manifest(app);
  register_keys(app);
  register_ls(app);
  register_plot(app);
  register_export_lammps(app);
  register_fork(app);
  register_export(app);
  register_import(app);
  register_reproduce(app);
  register_diff(app);
  register_sweep(app);
  register_replay(app);
  register_bursts(app);
  register_ensemble(app);
  register_campaign(app);
  register_report(app);
}

}  // namespace chute::cli
