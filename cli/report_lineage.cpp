// The fork trees of lineage.html as SVG: a run at depth k of its tree is drawn in column
// k, its children below one another in the order of their fork steps, each edge labelled
// with the keys the fork changed (from its Forked record), written right of the child. The
// ensembles (sibling forks whose note says "ensemble member") are listed beside, member by member.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <sstream>

#include "cli/report_pages.hpp"
#include "cli/report_site.hpp"

namespace chute::cli::report {

namespace {

constexpr int kColumn = 480, kRow = 34, kBoxW = 110, kBoxH = 22;

// "run.duration = 310.0\n# comment\n" -> "run.duration = 310.0"
std::string changed_keys(const std::string& overrides) {
  std::istringstream in(overrides);
  std::string line, out;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '#' || line[0] == '[') continue;
    out += (out.empty() ? "" : "; ") + line;
  }
  if (out.size() > 60) out = out.substr(0, 57) + "...";
  return out.empty() ? "(no key changed)" : out;
}

struct Layout {
  std::map<std::string, std::pair<int, int>> at;  // id -> (column, row)
  int rows = 0, columns = 0;
};

std::vector<std::string> ordered_children(const Model& m, const RunEntry& e) {
  std::vector<std::string> c = e.children;
  std::sort(c.begin(), c.end(), [&](const std::string& a, const std::string& b) {
    const auto& fa = m.runs.at(a).summary.fork;
    const auto& fb = m.runs.at(b).summary.fork;
    const auto sa = fa ? fa->parent_step : 0, sb = fb ? fb->parent_step : 0;
    return sa != sb ? sa < sb : a < b;
  });
  return c;
}

void place(const Model& m, const std::string& id, int depth, Layout& l) {
  l.columns = std::max(l.columns, depth + 1);
  l.at[id] = {depth, l.rows};
  const auto children = ordered_children(m, m.runs.at(id));
  if (children.empty()) ++l.rows;
  for (const auto& c : children) place(m, c, depth + 1, l);
}

std::string fmt(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.0f", v);
  return buf;
}

}  // namespace

std::string lineage_svg(const Model& m, const std::string& root, const std::string& site_root) {
  Layout l;
  place(m, root, 0, l);
  const int width = l.columns * kColumn + 20, height = std::max(1, l.rows) * kRow + 10;
  std::string svg = "<svg class=\"lineage\" data-root=\"" + escape(root) + "\" width=\"" +
                    std::to_string(width) + "\" height=\"" + std::to_string(height) + "\">\n";
  auto cx = [](int col) { return 10.0 + col * kColumn; };
  auto cy = [](int row) { return 8.0 + row * kRow; };
  for (const auto& [id, pos] : l.at) {
    const auto& s = m.runs.at(id).summary;
    if (!s.fork || !l.at.count(s.fork->parent_run_id)) continue;
    const auto [pc, pr] = l.at.at(s.fork->parent_run_id);
    const double x1 = cx(pc) + kBoxW, y1 = cy(pr) + kBoxH / 2.0;
    const double x2 = cx(pos.first), y2 = cy(pos.second) + kBoxH / 2.0;
    svg += "<path class=\"edge\" d=\"M" + fmt(x1) + " " + fmt(y1) + " C" + fmt(x1 + 40) + " " +
           fmt(y1) + " " + fmt(x2 - 40) + " " + fmt(y2) + " " + fmt(x2) + " " + fmt(y2) +
           "\" fill=\"none\" stroke=\"#89a\"/>\n<text class=\"edge-label\" x=\"" +
           fmt(x2 + kBoxW + 8) + "\" y=\"" + fmt(y2 + 4) + "\">@" +
           std::to_string(s.fork->parent_step) + " " + escape(changed_keys(s.fork->overrides)) +
           "</text>\n";
  }
  for (const auto& [id, pos] : l.at) {
    const auto& s = m.runs.at(id).summary;
    const std::string fill = s.state == "finished"                         ? "#dfd"
                             : s.state == "failed" || s.state == "damaged" ? "#fdd"
                                                                           : "#ffe9c6";
    svg += "<a class=\"node\" data-run=\"" + escape(id) + "\" href=\"" + site_root + "runs/" +
           escape(id) + ".html\"><rect x=\"" + fmt(cx(pos.first)) + "\" y=\"" +
           fmt(cy(pos.second)) + "\" width=\"" + std::to_string(kBoxW) + "\" height=\"" +
           std::to_string(kBoxH) + "\" rx=\"4\" fill=\"" + fill + "\" stroke=\"#678\"/><text x=\"" +
           fmt(cx(pos.first) + 6) + "\" y=\"" + fmt(cy(pos.second) + 15) + "\">" +
           escape(id.substr(0, 12)) + "</text><title>" + escape(s.state) + "</title></a>\n";
  }
  return svg + "</svg>\n";
}

namespace {

std::string ensembles(const Model& m) {
  // Siblings of one fork point whose note names them ensemble members.
  std::map<std::string, std::vector<std::string>> groups;
  for (const auto& [id, e] : m.runs) {
    const auto& f = e.summary.fork;
    if (f && f->note.rfind("ensemble member", 0) == 0)
      groups[f->parent_run_id + "@" + std::to_string(f->parent_step)].push_back(id);
  }
  if (groups.empty()) return "";
  std::string t = "<h2>Ensembles</h2>\n";
  for (const auto& [point, members] : groups) {
    const auto at = point.find('@');
    t += "<h3>From <a href=\"runs/" + escape(point.substr(0, at)) + ".html\"><code>" +
         escape(point.substr(0, 12)) + "</code></a> at step " + escape(point.substr(at + 1)) +
         "</h3>\n<table class=\"sortable ensemble\"><thead><tr><th>member</th><th>run</th>"
         "<th>status</th><th>flow time</th><th>S (final)</th><th>bursts</th></tr></thead><tbody>\n";
    for (const auto& id : members) {
      const auto& s = m.runs.at(id).summary;
      char flow[32], index[32];
      std::snprintf(flow, sizeof flow, "%.6g", s.flow_time);
      std::snprintf(index, sizeof index, "%.4f", s.results.index_final);
      t += "<tr><td>" + escape(s.fork->note) + "</td><td><a href=\"runs/" + escape(id) +
           ".html\"><code>" + escape(id.substr(0, 12)) + "</code></a></td><td>" + escape(s.state) +
           "</td><td class=\"num\">" + flow + "</td><td class=\"num\">" +
           (std::isfinite(s.results.index_final) ? index : "-") + "</td><td class=\"num\">" +
           (s.results.bursts ? std::to_string(*s.results.bursts) : "-") + "</td></tr>\n";
    }
    t += "</tbody></table>\n";
  }
  return t;
}

}  // namespace

std::string lineage_page(const Model& m) {
  std::string body =
      "<h1>Lineage</h1>\n<p class=\"muted\">Each tree: a run started from its "
      "manifest and every fork of it, with the step forked at and the keys "
      "changed on each edge. Green: finished, orange: stopped or unfinished, "
      "red: failed or damaged.</p>\n";
  int trees = 0;
  for (const auto& [id, e] : m.runs) {
    const auto& f = e.summary.fork;
    // A root: no parent, or a parent this store does not hold.
    if (f && m.runs.count(f->parent_run_id)) continue;
    if (e.children.empty()) continue;
    ++trees;
    body +=
        "<h2>Tree of <code>" + escape(id.substr(0, 12)) + "</code></h2>\n" + lineage_svg(m, id, "");
  }
  if (trees == 0) body += "<p>No run of this store has been forked.</p>\n";
  body += ensembles(m);
  return page("Chute report: lineage", "", body);
}

}  // namespace chute::cli::report
