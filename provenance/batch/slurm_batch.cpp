#include "provenance/batch/slurm_batch.hpp"

#include <algorithm>
#include <charconv>
#include <fstream>
#include <sstream>
#include <stdexcept>

#include "core/sha256.hpp"
#include "provenance/manifest/keys.hpp"
#include "storage/atomic_file.hpp"
#include "storage/posix_io.hpp"

namespace chute::provenance {
namespace fs = std::filesystem;
namespace {

constexpr const char* kPointsFile = "points.tsv";

void write_atomically(const fs::path& file, const std::string& text, unsigned mode) {
  storage::make_directories_durably(file.parent_path());
  storage::TempFile temp(file.parent_path());
  storage::write_all(temp.fd(), text.data(), text.size(), temp.path());
  temp.commit(file, mode);
}

std::string read_text(const fs::path& file) {
  std::ifstream in(file, std::ios::binary);
  if (!in) throw std::runtime_error(file.string() + ": cannot read");
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

std::size_t parse_index(const std::string& text, const std::string& where) {
  std::size_t v = 0;
  const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), v);
  if (text.empty() || ec != std::errc() || end != text.data() + text.size())
    throw std::invalid_argument(where + ": \"" + text + "\" is not an array index");
  return v;
}

// A #SBATCH line's value must stay on its line.
void require_one_line(const std::string& value, const std::string& option) {
  if (value.find_first_of("\n\r") != std::string::npos)
    throw std::invalid_argument(option + " must not contain a line break");
}

// Every user string that reaches the script (the store's path, the batch folder, the chute
// binary's path) is checked here first: a line break in one would end a comment or #SBATCH
// line and start a command (issue 28). Control characters have no safe spelling in the
// script's comments and #SBATCH lines, so they are refused, naming the string.
void require_script_safe(const std::string& value, const std::string& what) {
  for (const char c : value)
    if (static_cast<unsigned char>(c) < 0x20 || c == 0x7f)
      throw std::invalid_argument(what + " \"" + value.substr(0, 200) +
                                  "\" contains a line break or another control character, "
                                  "which a Slurm job script cannot hold safely; use a path "
                                  "without one");
}

// A path as an #SBATCH option value: sbatch reads these lines itself (no shell expands
// them), splitting at whitespace unless the value is double-quoted.
std::string sbatch_value(const std::string& path, const std::string& what) {
  if (path.find_first_of(" \t'") == std::string::npos) return path;
  if (path.find_first_of("\"\\") != std::string::npos)
    throw std::invalid_argument(what + " \"" + path.substr(0, 200) +
                                "\" has whitespace or a quote together with a double quote or "
                                "backslash, which an #SBATCH line cannot quote; use another path");
  return "\"" + path + "\"";
}

}  // namespace

std::string shell_quote(const std::string& text) {
  std::string out = "'";
  for (char c : text) out += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return out + "'";
}

std::string array_list(const std::vector<std::size_t>& tasks) {
  std::vector<std::size_t> t = tasks;
  std::sort(t.begin(), t.end());
  t.erase(std::unique(t.begin(), t.end()), t.end());
  std::string out;
  for (std::size_t i = 0; i < t.size();) {
    std::size_t j = i;
    while (j + 1 < t.size() && t[j + 1] == t[j] + 1) ++j;
    if (!out.empty()) out += ',';
    out += std::to_string(t[i]);
    if (j > i) out += '-' + std::to_string(t[j]);
    i = j + 1;
  }
  return out;
}

std::vector<std::size_t> parse_array_list(const std::string& text) {
  std::string list = text.substr(0, text.find('%'));
  std::vector<std::size_t> tasks;
  std::stringstream items(list);
  for (std::string item; std::getline(items, item, ',');) {
    const auto dash = item.find('-');
    if (dash == std::string::npos) {
      tasks.push_back(parse_index(item, "array list \"" + text + "\""));
      continue;
    }
    const std::size_t from = parse_index(item.substr(0, dash), "array list \"" + text + "\"");
    const std::size_t to = parse_index(item.substr(dash + 1), "array list \"" + text + "\"");
    if (to < from || to - from > 1000000)
      throw std::invalid_argument("array list \"" + text + "\": bad range " + item);
    for (std::size_t k = from; k <= to; ++k) tasks.push_back(k);
  }
  if (tasks.empty()) throw std::invalid_argument("array list \"" + text + "\" is empty");
  return tasks;
}

Batch make_batch(const storage::RunStore& store, const std::string& kind,
                 std::vector<BatchPoint> points) {
  std::string ids;
  for (const auto& p : points) ids += p.run_id + "\n";
  Batch b;
  b.name = kind + "-" +
           (points.size() == 1 ? points.front().run_id : core::sha256_hex(ids)).substr(0, 12);
  b.directory = fs::absolute(store.root()) / "slurm" / b.name;
  b.points = std::move(points);
  return b;
}

std::vector<Batch> list_batches(const storage::RunStore& store) {
  std::vector<Batch> batches;
  const fs::path root = fs::absolute(store.root()) / "slurm";
  std::error_code ec;
  if (!fs::is_directory(root, ec)) return batches;
  std::vector<fs::path> dirs;
  for (const auto& e : fs::directory_iterator(root))
    if (e.is_directory()) dirs.push_back(e.path());
  std::sort(dirs.begin(), dirs.end());
  for (const auto& dir : dirs) {
    Batch b;
    b.name = dir.filename().string();
    b.directory = dir;
    const fs::path file = dir / kPointsFile;
    std::istringstream lines(read_text(file));
    std::size_t line_number = 0;
    for (std::string line; std::getline(lines, line);) {
      ++line_number;
      if (line.empty() || line[0] == '#') continue;
      std::vector<std::string> f;
      std::stringstream cells(line);
      for (std::string c; std::getline(cells, c, '\t');) f.push_back(c);
      const std::string where = file.string() + ":" + std::to_string(line_number);
      if (f.size() != 4 || !storage::is_run_id(f[3]))
        throw std::runtime_error(where + ": expected index, alpha, f_c and run id, tab-separated");
      BatchPoint p;
      p.index = parse_index(f[0], where);
      const auto alpha = parse_float(f[1]), fc = parse_float(f[2]);
      if (!alpha || !fc) throw std::runtime_error(where + ": alpha or f_c is not a number");
      p.alpha = *alpha;
      p.coarse_mass_fraction = *fc;
      p.run_id = f[3];
      b.points.push_back(std::move(p));
    }
    batches.push_back(std::move(b));
  }
  return batches;
}

namespace {

// Refuses a request whose script would not run as asked, before anything is written.
void check_request(const SlurmRequest& r) {
  if (r.ntasks < 1)
    throw std::invalid_argument("--ntasks " + std::to_string(r.ntasks) +
                                ": expected 1 or more (MPI ranks per point)");
#ifndef CHUTE_WITH_MPI
  if (r.ntasks != 1)
    throw std::invalid_argument("--ntasks " + std::to_string(r.ntasks) +
                                ": this chute was built without MPI (CHUTE_WITH_MPI=OFF), so "
                                "a run is one process; rebuild with MPI or use --ntasks 1");
#endif
  if (r.cpus_per_task < 1)
    throw std::invalid_argument("--cpus-per-task " + std::to_string(r.cpus_per_task) +
                                ": expected 1 or more");
  if (r.stop_before_s < 1)
    throw std::invalid_argument("--stop-before " + std::to_string(r.stop_before_s) +
                                ": expected 1 or more seconds");
  require_one_line(r.partition, "--partition");
  require_one_line(r.time, "--time");
  for (const auto& a : r.sbatch_args) {
    require_one_line(a, "--sbatch-arg");
    if (a.empty() || a[0] != '-')
      throw std::invalid_argument("--sbatch-arg \"" + a +
                                  "\": expected one sbatch option, e.g. --mem=4G");
  }
}

// The script's header: what it is, how its time limits work, and its #SBATCH options.
void write_header(std::ostream& s, const Batch& batch, const SlurmRequest& r,
                  const fs::path& store_root) {
  const std::string dir = batch.directory.string();
  s << "#!/bin/bash\n"
    << "# Chute batch " << batch.name << ": " << batch.points.size()
    << (batch.points.size() == 1 ? " run" : " points") << ", one array task per point.\n"
    << "# Written by chute; task K runs " << dir << "/points/K.toml into the store\n"
    << "# " << fs::absolute(store_root).string() << ", or continues that run if it exists.\n"
    << "# The same chute command submits only the points that are neither finished nor\n"
    << "# queued; by hand: sbatch --array=K,... " << dir << "/job.sh\n"
    << "#\n"
    << "# Time limits: Slurm sends SIGTERM to this shell " << r.stop_before_s
    << " s before the limit (--signal=B:TERM@" << r.stop_before_s << "),\n"
    << "# which passes it on to chute; chute finishes its chunk of steps, writes a checkpoint,\n"
    << "# records `stopped` and exits 143, and the task requeues itself: the next piece resumes\n"
    << "# from that checkpoint and ends at the bits of one uninterrupted run.\n"
    << "#SBATCH --job-name=chute-" << batch.name << "\n"
    << "#SBATCH --output=" << sbatch_value(dir + "/logs/%A_%a.out", "the batch folder") << "\n"
    << "#SBATCH --open-mode=append\n"
    << "#SBATCH --requeue\n"
    << "#SBATCH --signal=B:TERM@" << r.stop_before_s << "\n"
    << "#SBATCH --ntasks=" << r.ntasks << "\n"
    << "#SBATCH --cpus-per-task=" << r.cpus_per_task << "\n";
  if (!r.partition.empty()) s << "#SBATCH --partition=" << r.partition << "\n";
  if (!r.time.empty()) s << "#SBATCH --time=" << r.time << "\n";
  for (const auto& a : r.sbatch_args) s << "#SBATCH " << a << "\n";
}

// The script's variables, and the task's point (its run id) picked by the array index.
void write_point_selection(std::ostream& s, const Batch& batch, const fs::path& chute,
                           const fs::path& store_root) {
  const std::string dir = batch.directory.string();
  s << "set -u\n"
    << "chute=" << shell_quote(fs::absolute(chute).string()) << "\n"
    << "store=" << shell_quote(fs::absolute(store_root).string()) << "\n"
    << "batch=" << shell_quote(dir) << "\n"
    << "task=${SLURM_ARRAY_TASK_ID:?this script runs as a Slurm array task}\n"
    << "job=${SLURM_ARRAY_JOB_ID}_${task}\n"
    << "case $task in\n";
  for (const auto& p : batch.points)
    s << "  " << p.index << ") run=" << p.run_id << " ;;  # alpha " << format_float(p.alpha)
      << ", f_c " << format_float(p.coarse_mass_fraction) << "\n";
  s << "  *) echo \"chute: batch " << batch.name << " has no point $task\" >&2; exit 2 ;;\n"
    << "esac\n";
}

// Runs the point, waits out its checkpoint after a SIGTERM, and requeues the task if the
// signal was the time limit's warning.
void write_launch(std::ostream& s, const SlurmRequest& r) {
  s << "echo \"chute: task $job (piece $((${SLURM_RESTART_COUNT:-0} + 1))) runs $run on "
       "$(hostname) at $(date -u +%FT%TZ)\"\n"
    << "# The trap is set first, so a SIGTERM that comes while chute starts is passed on too.\n"
    << "pid=\n"
    << "stop=\n"
    << "trap 'stop=1; [ -n \"$pid\" ] && kill -TERM \"$pid\" 2>/dev/null' TERM\n";
  // Over several tasks the point runs as that many MPI ranks started by srun, which talks
  // PMIx to Open MPI and passes the script's SIGTERM on to every rank (the followers ignore
  // it, rank 0 checkpoints and releases them); a rank that fails ends the step
  // (--kill-on-bad-exit). srun does not inherit --cpus-per-task from sbatch (Slurm 22.05),
  // so it is given again. One task runs chute directly, as it always has.
  if (r.ntasks > 1)
    s << "# " << r.ntasks << " MPI ranks x $SLURM_CPUS_PER_TASK threads (Open MPI over PMIx)\n"
      << "srun --mpi=pmix --ntasks=\"${SLURM_NTASKS:-" << r.ntasks << "}\" "
      << "--cpus-per-task=\"${SLURM_CPUS_PER_TASK:-1}\" --kill-on-bad-exit=1 \\\n  ";
  s << "\"$chute\" run \"$batch/points/$task.toml\" --continue --expect-id \"$run\" \\\n"
    << "  --store \"$store\" --threads \"${SLURM_CPUS_PER_TASK:-1}\" &\n"
    << "pid=$!\n"
    << "[ -n \"$stop\" ] && kill -TERM \"$pid\" 2>/dev/null\n"
    << "wait \"$pid\"\n"
    << "rc=$?\n"
    << "# A trapped signal ends `wait` at once, while chute is still writing its checkpoint.\n"
    << "while kill -0 \"$pid\" 2>/dev/null; do\n"
    << "  wait \"$pid\"\n"
    << "  rc=$?\n"
    << "done\n"
    << "if [ \"$rc\" -eq 143 ]; then\n"
    << "  # Still RUNNING: the SIGTERM was the time limit's warning. A cancelled task is\n"
    << "  # CANCELLED by now and stays stopped until it is submitted again.\n"
    << "  if scontrol show job \"$job\" 2>/dev/null | grep -q 'JobState=RUNNING'; then\n"
    << "    echo \"chute: $run stopped before the time limit; requeueing $job\"\n"
    << "    scontrol requeue \"$job\"\n"
    << "  fi\n"
    << "fi\n"
    << "exit \"$rc\"\n";
}

}  // namespace

std::string job_script(const Batch& batch, const SlurmRequest& r, const fs::path& chute,
                       const fs::path& store_root) {
  check_request(r);
  require_script_safe(batch.directory.string(), "the batch folder");
  require_script_safe(fs::absolute(store_root).string(), "the store path");
  require_script_safe(fs::absolute(chute).string(), "the chute binary's path");
  require_script_safe(batch.name, "the batch name");
  std::ostringstream s;
  write_header(s, batch, r, store_root);
  write_point_selection(s, batch, chute, store_root);
  write_launch(s, r);
  return s.str();
}

void write_batch(const Batch& batch, const std::string& script) {
  std::ostringstream tsv;
  tsv << "# index\talpha\tf_c\trun_id\n";
  for (const auto& p : batch.points) {
    tsv << p.index << '\t' << format_float(p.alpha) << '\t' << format_float(p.coarse_mass_fraction)
        << '\t' << p.run_id << '\n';
    write_atomically(batch.directory / "points" / (std::to_string(p.index) + ".toml"), p.manifest,
                     0644);
  }
  write_atomically(batch.directory / kPointsFile, tsv.str(), 0644);
  write_atomically(batch.directory / "job.sh", script, 0755);
  storage::make_directories_durably(batch.directory / "jobs");
  storage::make_directories_durably(batch.directory / "logs");
}

std::vector<Submission> read_submissions(const Batch& batch) {
  std::vector<Submission> out;
  const fs::path dir = batch.directory / "jobs";
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) return out;
  for (const auto& e : fs::directory_iterator(dir)) {
    const std::string name = e.path().filename().string();
    if (!e.is_regular_file() || storage::is_temp_name(name)) continue;
    std::string text = read_text(e.path());
    while (!text.empty() && (text.back() == '\n' || text.back() == ' ')) text.pop_back();
    Submission s;
    s.job_id = name;
    try {
      s.tasks = parse_array_list(text);
    } catch (const std::invalid_argument& err) {
      throw std::runtime_error(e.path().string() + ": " + err.what());
    }
    out.push_back(std::move(s));
  }
  // Job ids grow with time: numeric order is submission order.
  std::sort(out.begin(), out.end(), [](const Submission& a, const Submission& b) {
    return a.job_id.size() != b.job_id.size() ? a.job_id.size() < b.job_id.size()
                                              : a.job_id < b.job_id;
  });
  return out;
}

void record_submission(const Batch& batch, const Submission& submission) {
  if (submission.job_id.empty() ||
      submission.job_id.find_first_not_of("0123456789") != std::string::npos)
    throw std::runtime_error("sbatch answered \"" + submission.job_id + "\", not a job id");
  write_atomically(batch.directory / "jobs" / submission.job_id,
                   array_list(submission.tasks) + "\n", 0644);
}

}  // namespace chute::provenance
