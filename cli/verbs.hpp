// Registration of the chute verbs with CLI11. A verb's callback stores its exit code.
#pragma once

#include <CLI/CLI.hpp>

namespace chute::cli {

void register_verbs(CLI::App& app);
void set_exit_code(int code);
int exit_code();

void register_run(CLI::App& app);
void register_resume(CLI::App& app);
void register_digest(CLI::App& app);
void register_log(CLI::App& app);
void register_manifest(CLI::App& app);
void register_keys(CLI::App& app);
void register_ls(CLI::App& app);
void register_plot(CLI::App& app);
void register_export_lammps(CLI::App& app);
void register_fork(CLI::App& app);
void register_export(CLI::App& app);
void register_import(CLI::App& app);
void register_reproduce(CLI::App& app);
void register_diff(CLI::App& app);
void register_sweep(CLI::App& app);
void register_replay(CLI::App& app);
void register_bursts(CLI::App& app);
void register_ensemble(CLI::App& app);
void register_campaign(CLI::App& app);
void register_report(CLI::App& app);

}  // namespace chute::cli
