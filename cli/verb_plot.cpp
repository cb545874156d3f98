// chute plot RUN [-o DIR]: PNG figures of the run's profiles and time series, drawn by
// chute_plot.py (matplotlib + h5py), which is installed next to the chute binary.
#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <stdexcept>

#include "cli/store_option.hpp"
#include "cli/verbs.hpp"

namespace chute::cli {

namespace {

std::filesystem::path plot_script() {
  const auto exe = std::filesystem::read_symlink("/proc/self/exe");
  const auto script = exe.parent_path() / "chute_plot.py";
  if (!std::filesystem::exists(script))
    throw std::runtime_error("plot script not found: " + script.string());
  return script;
}

}  // namespace

void register_plot(CLI::App& app) {
  auto* cmd = app.add_subcommand("plot", "Write PNG figures of a run's profiles");
  auto run = std::make_shared<std::string>();
  auto out = std::make_shared<std::string>();
  auto store_flag = std::make_shared<std::optional<std::string>>();
  cmd->add_option("run", *run, "Run id or a unique prefix of at least 6 hex digits")->required();
  cmd->add_option("-o,--output", *out, "Output folder (default: the run's folder/plots)");
  add_store_option(cmd, *store_flag);
  cmd->callback([=] {
    storage::RunStore store = open_store(*store_flag);
    const std::string id = store.resolve_run(*run);
    const auto h5 = store.profiles_path(id);
    const std::string dir = out->empty() ? (store.run_directory(id) / "plots").string() : *out;
    const std::string script = plot_script().string();
    std::fflush(stdout);
    const pid_t pid = fork();
    if (pid == 0) {
      execl("/usr/bin/python3", "python3", script.c_str(), h5.c_str(), "-o", dir.c_str(),
            static_cast<char*>(nullptr));
      std::perror("chute plot: cannot start /usr/bin/python3");
      _exit(127);
    }
    int status = 0;
    waitpid(pid, &status, 0);
    set_exit_code(WIFEXITED(status) ? WEXITSTATUS(status) : 1);
  });
}

}  // namespace chute::cli
