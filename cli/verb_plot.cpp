// chute plot RUN [-o DIR]: PNG figures of the run's profiles and time series, drawn by
// chute_plot.py (matplotlib + h5py), which is installed next to the chute binary.
#include "cli/python_script.hpp"
#include "cli/store_option.hpp"
#include "cli/verbs.hpp"

namespace chute::cli {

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
    set_exit_code(run_python_script("chute plot", "chute_plot.py", {h5.string(), "-o", dir}));
  });
}

}  // namespace chute::cli
