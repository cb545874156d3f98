#include "cli/report_pages.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <set>

#include "cli/json_text.hpp"
#include "cli/mean_text.hpp"
#include "cli/report_site.hpp"
#include "provenance/manifest/keys.hpp"
#include "storage/event_format.hpp"

namespace chute::cli::report {

namespace {

std::string num(double v, const char* format = "%.4g") {
  if (!std::isfinite(v)) return "-";
  char buf[40];
  std::snprintf(buf, sizeof buf, format, v);
  return buf;
}

// A numeric cell: shown rounded, sorted by the full value (empty data-v: none).
std::string num_cell(double v, const char* format = "%.4g") {
  return "<td class=\"num\" data-v=\"" + (std::isfinite(v) ? json_number(v) : std::string()) +
         "\">" + num(v, format) + "</td>";
}

std::string text_cell(const std::string& text, const std::string& cls = "") {
  return "<td" + (cls.empty() ? std::string() : " class=\"" + cls + "\"") + ">" + escape(text) +
         "</td>";
}

std::string run_link(const std::string& id, const std::string& root) {
  return "<a href=\"" + root + "runs/" + escape(id) + ".html\"><code>" + escape(id.substr(0, 12)) +
         "</code></a>";
}

std::string steady_text(const provenance::RunSummary& s) {
  if (!s.results_error.empty()) return "?";
  return s.results.steady;
}

std::string index_row(const RunEntry& e) {
  const auto& s = e.summary;
  std::string row = "<tr class=\"" + escape(s.state) +
                    "\"><td><input type=\"checkbox\" class=\"pick\" value=\"" + escape(s.run_id) +
                    "\"></td><td>" + run_link(s.run_id, "") + "</td>" + text_cell(s.state, "state");
  if (s.state == "damaged") return row + "<td colspan=\"12\">" + escape(s.damage) + "</td></tr>\n";
  row += num_cell(s.alpha, "%.3g") + num_cell(s.coarse_mass_fraction, "%.3g") +
         num_cell(s.angle_deg, "%.3g") + num_cell(s.flow_time) + num_cell(s.duration) +
         num_cell(s.results.index_final, "%.3f") + num_cell(s.results.index_window_mean, "%.3f") +
         num_cell(s.results.index_final_raw, "%.3f") + text_cell(steady_text(s)) +
         num_cell(s.results.bursts ? static_cast<double>(*s.results.bursts) : NAN, "%.0f") +
         num_cell(s.results.flow_height, "%.3g");
  row += s.fork ? "<td>" + run_link(s.fork->parent_run_id, "") + "@" +
                      std::to_string(s.fork->parent_step) + "</td>"
                : "<td>-</td>";
  return row + "</tr>\n";
}

}  // namespace

std::string index_page(const Model& m) {
  std::string body = "<h1>Runs of store <code>" + escape(m.store) + "</code></h1>\n";
  body +=
      "<div class=\"filter\"><input type=\"search\" id=\"filter\" data-filter-for=\"runs\" "
      "data-count=\"run-count\" placeholder=\"filter: words that must all appear in a row "
      "(e.g. finished 0.7)\"> <span id=\"run-count\">" +
      std::to_string(m.runs.size()) +
      " runs</span> &middot; <a id=\"compare-link\" "
      "href=\"compare.html\">compare selected runs</a></div>\n";
  body +=
      "<p class=\"muted\">Click a column to sort it. S: the segregation index normalized to "
      "+1 at the start of flow, as for the paper's stacked starts (last sample; mean over the "
      "averaging window), meaningless where the start is mixed (its index near 0); S raw: "
      "2(COM<sub>c</sub> &minus; COM<sub>f</sub>)/H of the last sample; H: the flow height of "
      "the window average in d; flow time in &tau; = &radic;(d/g).</p>\n";
  body +=
      "<table class=\"sortable\" id=\"runs\"><thead><tr><th>pick</th><th>run</th>"
      "<th>status</th><th>&alpha;</th><th>f_c</th><th>angle</th><th>flow time</th>"
      "<th>duration</th><th>S (final)</th><th>S (window)</th><th>S raw</th><th>steady</th>"
      "<th>bursts</th><th>H</th><th>parent</th></tr></thead>\n<tbody>\n";
  for (const auto& [id, e] : m.runs) body += index_row(e);
  body += "</tbody></table>\n";
  return page("Chute report: runs", "", body);
}

namespace {

std::string commands(const Model& m, const RunEntry& e) {
  const auto& s = e.summary;
  const std::string store = provenance::quote(m.store);
  const std::string id = s.run_id.substr(0, 12);
  std::string text =
      "# verify every recorded digest by re-executing the run\n"
      "chute reproduce " +
      id + " --store " + store + "\n";
  if (std::isfinite(s.flow_time) && s.flow_time > 0)
    text += "# the first part only\nchute reproduce " + id + " --until " +
            num(s.flow_time, "%.6g") + " --store " + store + "\n";
  std::uint64_t step = 0;
  for (const auto& ev : e.events)
    if (const auto* c = std::get_if<storage::Checkpointed>(&ev.body))
      step = std::max(step, c->step);
  text +=
      "# continue its latest checkpoint with a changed key (chute keys lists them)\n"
      "chute fork " +
      id + "@" + std::to_string(step) + " --set run.duration=" + num(s.duration * 2, "%.6g") +
      " --note \"...\" --store " + store + "\n";
  text += "# a self-contained bundle for another machine\nchute export " + id + " -o " + id +
          ".bundle --store " + store + "\n";
  text += "# its events, its figures\nchute log " + id + " --store " + store + "\nchute plot " +
          id + " --store " + store + "\n";
  return "<h2>Commands</h2>\n<pre>" + escape(text) + "</pre>\n";
}

// The run's processes: a segment is the steps advanced by one process (same ranks and
// threads) until it stopped, failed or finished.
std::string segments(const RunEntry& e) {
  std::string rows;
  int n = 0;
  bool open = false;
  std::uint64_t from = 0, to = 0;
  std::int64_t start_ns = 0, end_ns = 0;
  std::uint32_t ranks = 0, threads = 0;
  auto close = [&](const std::string& how) {
    if (!open) return;
    rows += "<tr><td class=\"num\">" + std::to_string(++n) + "</td><td class=\"num\">" +
            std::to_string(from) + "</td><td class=\"num\">" + std::to_string(to) + "</td><td>" +
            storage::format_utc(start_ns) + "</td><td>" + storage::format_utc(end_ns) +
            "</td><td class=\"num\">" + (ranks ? std::to_string(ranks) : "?") +
            "</td><td class=\"num\">" + (threads ? std::to_string(threads) : "?") + "</td>" +
            text_cell(how) + "</tr>\n";
    open = false;
  };
  for (const auto& ev : e.events) {
    if (const auto* a = std::get_if<storage::Advanced>(&ev.body)) {
      if (open && (a->ranks != ranks || a->threads != threads || a->from_step != to))
        close("resumed differently");
      if (!open) {
        open = true;
        from = a->from_step;
        start_ns = ev.wall_time_ns;
        ranks = a->ranks;
        threads = a->threads;
      }
      to = a->to_step;
      end_ns = ev.wall_time_ns;
    } else if (const auto* st = std::get_if<storage::Stopped>(&ev.body)) {
      close("stopped (" + st->reason + ")");
    } else if (const auto* f = std::get_if<storage::Failed>(&ev.body)) {
      close("failed: " + f->reason);
    } else if (std::holds_alternative<storage::Finished>(ev.body)) {
      close("finished");
    }
  }
  close("open (running, or killed)");
  return "<h2>Processes</h2>\n<table><thead><tr><th>#</th><th>from step</th><th>to step</th>"
         "<th>first advance (UTC)</th><th>last advance (UTC)</th><th>ranks</th><th>threads</th>"
         "<th>ended</th></tr></thead><tbody>\n" +
         rows + "</tbody></table>\n";
}

// Events on a step axis: the advanced spans as bars, checkpoints as ticks, stops and
// failures as red marks.
std::string timeline_svg(const RunEntry& e) {
  std::uint64_t last = std::max<std::uint64_t>(1, e.summary.last_step);
  const double width = 900, left = 10;
  auto x = [&](std::uint64_t step) {
    return num(left + width * static_cast<double>(step) / static_cast<double>(last), "%.1f");
  };
  std::string svg =
      "<svg class=\"timeline\" width=\"920\" height=\"56\" role=\"img\" "
      "aria-label=\"events against steps\">\n";
  svg += "<line x1=\"10\" y1=\"30\" x2=\"910\" y2=\"30\" stroke=\"#999\"/>\n";
  for (const auto& ev : e.events) {
    if (const auto* a = std::get_if<storage::Advanced>(&ev.body))
      svg += "<rect x=\"" + x(a->from_step) + "\" y=\"24\" width=\"" +
             num(std::max(1.0, width * static_cast<double>(a->to_step - a->from_step) /
                                   static_cast<double>(last)),
                 "%.1f") +
             "\" height=\"12\" fill=\"#6a9fd4\"><title>advanced " + std::to_string(a->from_step) +
             " to " + std::to_string(a->to_step) + "</title></rect>\n";
    else if (const auto* c = std::get_if<storage::Checkpointed>(&ev.body))
      svg += "<line class=\"checkpoint\" x1=\"" + x(c->step) + "\" y1=\"18\" x2=\"" + x(c->step) +
             "\" y2=\"42\" stroke=\"#234\"><title>checkpoint at step " + std::to_string(c->step) +
             "</title></line>\n";
    else if (const auto* s = std::get_if<storage::Stopped>(&ev.body))
      svg += "<circle cx=\"" + x(s->step) +
             "\" cy=\"12\" r=\"4\" fill=\"#d80\"><title>stopped at " + std::to_string(s->step) +
             "</title></circle>\n";
    else if (const auto* f = std::get_if<storage::Failed>(&ev.body))
      svg += "<circle cx=\"" + x(f->step) + "\" cy=\"12\" r=\"4\" fill=\"#c00\"><title>failed at " +
             std::to_string(f->step) + "</title></circle>\n";
  }
  svg += "<text x=\"10\" y=\"54\">step 0</text><text x=\"860\" y=\"54\">" + std::to_string(last) +
         "</text></svg>\n";
  return svg;
}

std::string events_table(const RunEntry& e) {
  std::string rows;
  for (const auto& ev : e.events) {
    const std::string line = storage::format_event(ev);
    rows += "<tr><td class=\"num\">" + std::to_string(ev.sequence) + "</td><td>" +
            storage::format_utc(ev.wall_time_ns) + "</td>" +
            text_cell(std::string(storage::event_kind(ev.body))) + "<td><code>" + escape(line) +
            "</code></td></tr>\n";
  }
  return "<details><summary>every event (" + std::to_string(e.events.size()) +
         ")</summary><table><thead><tr><th>#</th><th>UTC</th><th>kind</th><th>record</th></tr>"
         "</thead><tbody>\n" +
         rows + "</tbody></table></details>\n";
}

std::string digests_table(const RunEntry& e) {
  std::string rows;
  for (const auto& ev : e.events)
    if (const auto* c = std::get_if<storage::Checkpointed>(&ev.body))
      rows += "<tr><td class=\"num\">" + std::to_string(c->step) + "</td><td><code>" +
              escape(c->digest) + "</code></td><td><code>" + escape(c->address.substr(0, 16)) +
              "</code></td></tr>\n";
  return "<h2>Checkpoints and their state digests</h2>\n<table><thead><tr><th>step</th>"
         "<th>state digest (SHA-256)</th><th>object</th></tr></thead><tbody>\n" +
         rows + "</tbody></table>\n";
}

std::string summary_table(const RunEntry& e) {
  const auto& s = e.summary;
  auto row = [](const std::string& k, const std::string& v) {
    return "<tr><th>" + k + "</th><td>" + v + "</td></tr>\n";
  };
  std::string t =
      "<table class=\"facts\">" + row("status", escape(s.state)) +
      row("&alpha;, f_c, angle", num(s.alpha, "%.3g") + ", " + num(s.coarse_mass_fraction, "%.3g") +
                                     ", " + num(s.angle_deg, "%.3g") + "&deg;") +
      row("flow time / duration",
          num(s.flow_time, "%.6g") + " / " + num(s.duration, "%.6g") + " &tau;") +
      row("last step", std::to_string(s.last_step)) +
      row("S final (raw), S window mean",
          num(s.results.index_final, "%.4f") + " (" + num(s.results.index_final_raw, "%.4f") +
              "), " +
              escape(mean_with_error(s.results.index_window_mean, s.results.index_window_error))) +
      row("steady, bursts, H",
          escape(steady_text(s)) + ", " +
              (s.results.bursts ? std::to_string(*s.results.bursts) : std::string("-")) + ", " +
              num(s.results.flow_height, "%.4g") + " d");
  if (!s.results_error.empty()) t += row("profiles", escape(s.results_error));
  if (s.failure) t += row("failure", escape(s.failure->reason));
  if (s.stop) t += row("stopped by", escape(s.stop->reason));
  return t + "</table>\n";
}

std::string lineage_section(const Model& m, const RunEntry& e) {
  std::string t = "<h2>Lineage</h2>\n";
  const auto& s = e.summary;
  if (s.fork) {
    t += "<p>Forked from " + run_link(s.fork->parent_run_id, "../") + " at step " +
         std::to_string(s.fork->parent_step) + ", changing:</p><pre>" + escape(s.fork->overrides) +
         "</pre>\n";
    if (!s.fork->note.empty())
      t += "<p>Note: <q class=\"note\">" + escape(s.fork->note) + "</q></p>\n";
  } else {
    t += "<p>Started from its manifest (no parent).</p>\n";
  }
  if (!e.children.empty()) {
    t += "<p>Forks of this run:</p><ul>\n";
    for (const auto& c : e.children) {
      const auto it = m.runs.find(c);
      t += "<li>" + run_link(c, "../") +
           (it != m.runs.end() && it->second.summary.fork
                ? " at step " + std::to_string(it->second.summary.fork->parent_step)
                : std::string()) +
           "</li>\n";
    }
    t += "</ul>\n";
  }
  return t;
}

}  // namespace

std::string run_page(const Model& m, const RunEntry& e) {
  const auto& s = e.summary;
  std::string body = "<h1>Run <code>" + escape(s.run_id.substr(0, 12)) + "</code></h1>\n<p><code>" +
                     escape(s.run_id) + "</code></p>\n";
  if (s.state == "damaged")
    return page("run " + s.run_id.substr(0, 12), "../",
                body + "<p class=\"damaged\">Damaged: " + escape(s.damage) + "</p>");
  body += summary_table(e);
  body += "<h2>Figures</h2>\n";
  if (e.figures.empty())
    body += "<p class=\"muted\">No figures in the store: <code>chute plot " +
            escape(s.run_id.substr(0, 12)) + "</code> draws them, then report again.</p>\n";
  else {
    body += "<div class=\"figures\">\n";
    for (const auto& f : e.figures)
      body += "<a href=\"../" + escape(f) + "\"><img src=\"../" + escape(f) + "\" alt=\"" +
              escape(f) + "\"></a>\n";
    body += "</div>\n";
  }
  body += lineage_section(m, e);
  body += "<h2>Timeline</h2>\n" + timeline_svg(e) + segments(e) + events_table(e);
  body += digests_table(e);
  body += commands(m, e);
  body += "<h2>Canonical manifest</h2>\n<p class=\"muted\">Its SHA-256 is the run id.</p>\n<pre>" +
          escape(e.manifest) + "</pre>\n";
  return page("run " + s.run_id.substr(0, 12), "../", body);
}

std::string campaigns_page(const Model& m) {
  std::string body = "<h1>Campaigns</h1>\n";
  if (m.campaigns.empty())
    body +=
        "<p class=\"muted\">No campaign of experiments/campaigns/ has a run in this store "
        "(name one with --campaign).</p>\n";
  body += "<ul>\n";
  for (const auto& c : m.campaigns) {
    std::size_t finished = 0;
    for (const auto& r : c.rows) finished += r.state == "finished";
    body += "<li><a href=\"campaigns/" + escape(c.name) + ".html\">" + escape(c.name) +
            "</a>: " + std::to_string(finished) + " of " + std::to_string(c.rows.size()) +
            " points finished</li>\n";
  }
  return page("Chute report: campaigns", "", body + "</ul>\n");
}

std::string campaign_page(const Model& m, const CampaignEntry& c) {
  std::string body = "<h1>Campaign " + escape(c.name) + "</h1>\n<p>Defined in <code>" +
                     escape(c.file.string()) + "</code>.</p>\n";
  body +=
      "<table class=\"sortable\" id=\"points\"><thead><tr><th>point</th><th>run</th>"
      "<th>state</th><th>&alpha;</th><th>f_c</th><th>flow time</th><th>duration</th>"
      "<th>S (last)</th><th>S (mean)</th><th>&plusmn; se</th><th>H</th><th>steady</th>"
      "<th>bursts</th></tr></thead><tbody>\n";
  for (const auto& r : c.rows) {
    const bool here = m.runs.count(r.run_id) > 0;
    body +=
        "<tr class=\"" + escape(r.state) + "\">" + text_cell(r.label) + "<td>" +
        (here ? run_link(r.run_id, "../") : "<code>" + escape(r.run_id.substr(0, 12)) + "</code>") +
        "</td>" + text_cell(r.state, "state") + num_cell(r.alpha, "%.3g") +
        num_cell(r.coarse_mass_fraction, "%.3g") + num_cell(r.flow_time) + num_cell(r.duration) +
        num_cell(r.judged_index_final(), r.normalizable ? "%.3f" : "%.3f*") +
        num_cell(r.judged_index_window_mean(), r.normalizable ? "%.3f" : "%.3f*") +
        num_cell(r.judged_index_window_error(), "%.2g") + num_cell(r.flow_height, "%.3g") +
        text_cell(r.steady) + num_cell(static_cast<double>(r.bursts), "%.0f") + "</tr>\n";
  }
  body += "</tbody></table>\n";
  if (std::any_of(c.rows.begin(), c.rows.end(), [](const auto& r) { return !r.normalizable; }))
    body +=
        "<p class=\"muted\">* the raw index 2 (COM_c &minus; COM_f) / H: a start other than "
        "the stacked one has no +1 to normalize by (and f_c* below is from the stacked "
        "starts).</p>\n";
  body += "<h2>f_c* (the index crosses zero)</h2>\n<ul>\n";
  for (const auto& f : c.fc_star)
    body += "<li>&alpha; = " + num(f.alpha, "%.3g") + ": " +
            (std::isfinite(f.value) ? num(f.value, "%.2f")
             : f.below_grid         ? "below " + num(f.lowest, "%.3g")
             : f.above_grid         ? "above " + num(f.highest, "%.3g")
                                    : std::string("-")) +
            " (" + std::to_string(f.points) + " points with an index)</li>\n";
  body += "</ul>\n<h2>Figures</h2>\n<div class=\"figures\">\n";
  for (const auto& f : c.figures)
    body += "<a href=\"../" + escape(f) + "\"><img src=\"../" + escape(f) + "\" alt=\"" +
            escape(f) + "\"></a>\n";
  if (c.figures.empty())
    body += "<p class=\"muted\">None yet: <code>chute campaign report " + escape(c.name) +
            "</code> draws them.</p>\n";
  body += "</div>\n<h2>summary.csv</h2>\n<pre>" + escape(c.summary_csv) + "</pre>\n";
  return page("campaign " + c.name, "../", body);
}

std::string compare_page(const Model& m) {
  JsonObject runs;
  std::vector<std::string> key_order;
  std::set<std::string> seen;
  for (const auto& [id, e] : m.runs) {
    JsonObject keys;
    for (const auto& [k, v] : e.keys) {
      keys.text(k, v);
      if (seen.insert(k).second) key_order.push_back(k);
    }
    runs.raw(id, keys.str());
  }
  const std::string data =
      JsonObject()
          .raw("keys", json_array(key_order, [](const std::string& k) { return json_string(k); }))
          .raw("runs", runs.str())
          .str();
  std::string body =
      "<h1>Compare runs</h1>\n<p id=\"compare-note\"></p>\n<label><input type=\"checkbox\" "
      "id=\"show-all\"> show the keys that agree too</label>\n<div id=\"comparison\"></div>\n"
      "<script type=\"application/json\" id=\"manifests\">" +
      data +
      "</script>\n"
      "<script type=\"application/json\" id=\"pair-pages\">" +
      json_array(m.pairs, [](const std::string& p) { return json_string(p); }) + "</script>\n";
  return page("Chute report: compare", "", body);
}

std::string pair_page(const RunEntry& a, const RunEntry& b, const provenance::DiffReport& diff,
                      const std::string& figure) {
  std::string body = "<h1>" + run_link(a.summary.run_id, "../") + " and " +
                     run_link(b.summary.run_id, "../") +
                     "</h1>\n<h2>Manifest differences</h2>\n"
                     "<table><thead><tr><th>key</th><th>A</th><th>B</th></tr></thead><tbody>\n";
  for (const auto& [k, va] : a.keys) {
    std::string vb = "-";
    for (const auto& [kb, v] : b.keys)
      if (kb == k) vb = v;
    if (va != vb) body += "<tr>" + text_cell(k) + text_cell(va) + text_cell(vb) + "</tr>\n";
  }
  body +=
      "</tbody></table>\n<h2>Time-averaged profiles (chute diff)</h2>\n<table><thead><tr>"
      "<th>field</th><th>L2 (z)</th><th>max (z)</th><th>L2 (z/H)</th><th>max (z/H)</th></tr>"
      "</thead><tbody>\n";
  for (const auto& f : diff.fields)
    body += "<tr>" + text_cell(f.field) + num_cell(f.l2_z) + num_cell(f.max_z) +
            num_cell(f.l2_scaled) + num_cell(f.max_scaled) + "</tr>\n";
  body += "</tbody></table>\n";
  if (!figure.empty())
    body += "<div class=\"figures\"><img src=\"../" + escape(figure) + "\" alt=\"" +
            escape(figure) + "\"></div>\n";
  return page("compare " + a.summary.run_id.substr(0, 12) + " " + b.summary.run_id.substr(0, 12),
              "../", body);
}

}  // namespace chute::cli::report
