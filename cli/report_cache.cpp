#include "cli/report_cache.hpp"

#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <limits>
#include <map>
#include <sstream>

#include "cli/report_site.hpp"

namespace chute::cli::report {

namespace {

std::string escaped(const std::string& s) {
  std::string out;
  for (char c : s) {
    if (c == '\\')
      out += "\\\\";
    else if (c == '\n')
      out += "\\n";
    else if (c == '\t')
      out += "\\t";
    else
      out += c;
  }
  return out;
}

std::string unescaped(const std::string& s) {
  std::string out;
  for (std::size_t i = 0; i < s.size(); ++i) {
    if (s[i] != '\\' || i + 1 == s.size()) {
      out += s[i];
      continue;
    }
    const char c = s[++i];
    out += c == 'n' ? '\n' : c == 't' ? '\t' : c;
  }
  return out;
}

std::string real(double v) {
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.17g", v);
  return buf;
}

// The fields of a cached entry, in one place for writing and reading.
template <class Visit>
void fields(provenance::RunSummary& s, std::string& manifest, Visit&& v) {
  v.text("state", s.state);
  v.text("damage", s.damage);
  v.whole("last_step", s.last_step);
  v.real("flow_time", s.flow_time);
  v.real("duration", s.duration);
  v.real("dt", s.dt);
  v.real("alpha", s.alpha);
  v.real("fc", s.coarse_mass_fraction);
  v.real("angle", s.angle_deg);
  v.text("preset", s.preset);
  v.signed_whole("created", s.created_ns);
  v.signed_whole("last_event", s.last_event_ns);
  v.size("checkpoints", s.checkpoints);
  v.text("latest_digest", s.latest_digest);
  v.real("index_final", s.results.index_final);
  v.real("index_final_raw", s.results.index_final_raw);
  v.real("index_window_mean", s.results.index_window_mean);
  v.real("index_window_mean_raw", s.results.index_window_mean_raw);
  v.real("index_window_error", s.results.index_window_error);
  v.real("index_window_error_raw", s.results.index_window_error_raw);
  v.text("steady", s.results.steady);
  v.optional_size("bursts", s.results.bursts);
  v.real("flow_height", s.results.flow_height);
  v.text("results_error", s.results_error);
  v.fork(s.fork);
  v.failure(s.failure);
  v.stop(s.stop);
  v.text("manifest", manifest);
}

struct Writer {
  std::string out;
  void line(const std::string& k, const std::string& v) { out += k + "\t" + escaped(v) + "\n"; }
  void text(const char* k, const std::string& v) { line(k, v); }
  void whole(const char* k, std::uint64_t v) { line(k, std::to_string(v)); }
  void signed_whole(const char* k, std::int64_t v) { line(k, std::to_string(v)); }
  void size(const char* k, std::size_t v) { line(k, std::to_string(v)); }
  void real(const char* k, double v) { line(k, cli::report::real(v)); }
  void optional_size(const char* k, const std::optional<std::size_t>& v) {
    if (v) line(k, std::to_string(*v));
  }
  void fork(const std::optional<storage::Forked>& f) {
    if (!f) return;
    line("fork.parent", f->parent_run_id);
    line("fork.step", std::to_string(f->parent_step));
    line("fork.object", f->parent_checkpoint);
    line("fork.overrides", f->overrides);
    line("fork.note", f->note);
  }
  void failure(const std::optional<storage::Failed>& f) {
    if (f) line("failure", f->reason), line("failure.step", std::to_string(f->step));
  }
  void stop(const std::optional<storage::Stopped>& f) {
    if (f) line("stop", f->reason), line("stop.step", std::to_string(f->step));
  }
};

struct Reader {
  const std::map<std::string, std::string>& in;
  bool has(const std::string& k) const { return in.count(k) > 0; }
  const std::string& at(const std::string& k) const {
    static const std::string none;
    const auto it = in.find(k);
    return it == in.end() ? none : it->second;
  }
  void text(const char* k, std::string& v) { v = at(k); }
  void whole(const char* k, std::uint64_t& v) { v = std::strtoull(at(k).c_str(), nullptr, 10); }
  void signed_whole(const char* k, std::int64_t& v) {
    v = std::strtoll(at(k).c_str(), nullptr, 10);
  }
  void size(const char* k, std::size_t& v) { v = std::strtoull(at(k).c_str(), nullptr, 10); }
  // A key an older cache lacks reads as NaN ("none"), not 0.
  void real(const char* k, double& v) {
    v = has(k) ? std::strtod(at(k).c_str(), nullptr) : std::numeric_limits<double>::quiet_NaN();
  }
  void optional_size(const char* k, std::optional<std::size_t>& v) {
    if (has(k)) v = std::strtoull(at(k).c_str(), nullptr, 10);
  }
  void fork(std::optional<storage::Forked>& f) {
    if (!has("fork.parent")) return;
    f = storage::Forked{at("fork.parent"), std::strtoull(at("fork.step").c_str(), nullptr, 10),
                        at("fork.object"), at("fork.overrides"), at("fork.note")};
  }
  void failure(std::optional<storage::Failed>& f) {
    if (has("failure"))
      f = storage::Failed{at("failure"), std::strtoull(at("failure.step").c_str(), nullptr, 10)};
  }
  void stop(std::optional<storage::Stopped>& f) {
    if (has("stop"))
      f = storage::Stopped{at("stop"), std::strtoull(at("stop.step").c_str(), nullptr, 10)};
  }
};

}  // namespace

std::optional<RunEntry> load_cached(const std::filesystem::path& file, const std::string& key) {
  std::ifstream in(file);
  if (!in) return std::nullopt;
  std::map<std::string, std::string> values;
  RunEntry e;
  std::string line;
  while (std::getline(in, line)) {
    const auto tab = line.find('\t');
    if (tab == std::string::npos) return std::nullopt;
    const std::string k = line.substr(0, tab), v = unescaped(line.substr(tab + 1));
    if (k.rfind("key.", 0) == 0)
      e.keys.emplace_back(k.substr(4), v);
    else
      values[k] = v;
  }
  if (values["cache-key"] != key || values["end"] != "1") return std::nullopt;
  e.summary.run_id = values["run"];
  Reader r{values};
  fields(e.summary, e.manifest, r);
  return e;
}

void save_cached(const std::filesystem::path& file, const std::string& key, const RunEntry& e) {
  Writer w;
  w.line("cache-key", key);
  w.line("run", e.summary.run_id);
  RunEntry copy = e;
  fields(copy.summary, copy.manifest, w);
  for (const auto& [k, v] : e.keys) w.line("key." + k, v);
  w.line("end", "1");  // a torn file lacks it
  replace_file(file, w.out);
}

}  // namespace chute::cli::report
