// The pages of `chute report`, each a function of the model (cli/report_model.hpp) that
// returns the page's whole text (cli/report_site.hpp writes it when it changed).
#pragma once

#include <string>

#include "cli/report_model.hpp"
#include "provenance/run/diff.hpp"

namespace chute::cli::report {

// index.html: every run in one sortable, filterable table, with boxes to pick runs to compare.
std::string index_page(const Model& m);

// runs/<id>.html: manifest, event timeline, digests, lineage, figures, commands. Needs the
// entry's events.
std::string run_page(const Model& m, const RunEntry& run);

// lineage.html: every fork tree as a graph (cli/report_lineage.cpp), ensembles side by side.
std::string lineage_page(const Model& m);

// campaigns.html and campaigns/<name>.html: the grid, each point's state, figures, summary.
std::string campaigns_page(const Model& m);
std::string campaign_page(const Model& m, const CampaignEntry& c);

// compare.html: the manifests' differences of any runs named in its address (script), and
// compare/<a12>-<b12>.html: one pair's differences and `chute diff` figure, drawn ahead.
std::string compare_page(const Model& m);
std::string pair_page(const RunEntry& a, const RunEntry& b, const provenance::DiffReport& diff,
                      const std::string& figure);

// The SVG of the fork tree under `root` (cli/report_lineage.cpp); links relative to `site_root`.
std::string lineage_svg(const Model& m, const std::string& root, const std::string& site_root);

}  // namespace chute::cli::report
