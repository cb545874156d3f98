// What `chute report` knows about a store before it writes a page: one entry per run (its
// listing row, canonical manifest, events, figures, children) and one per campaign. The
// pages (cli/report_pages.hpp) are functions of this model only, so a page's bytes change
// exactly when something it shows changed.
#pragma once

#include <filesystem>
#include <map>
#include <string>
#include <utility>
#include <vector>

#include "provenance/batch/campaign.hpp"
#include "provenance/run/run_summary.hpp"
#include "storage/events.hpp"

namespace chute::cli::report {

struct RunEntry {
  provenance::RunSummary summary;
  std::string manifest;                // canonical text ("" for a damaged run)
  std::vector<storage::Event> events;  // empty when the page is up to date (not re-read)
  // Every manifest key and its value as the manifest spells it, in canonical order.
  std::vector<std::pair<std::string, std::string>> keys;
  std::vector<std::string> figures;   // site-relative paths of the run's PNGs
  std::vector<std::string> children;  // runs forked from this one, by id
};

struct CampaignEntry {
  std::string name;
  std::filesystem::path file;
  std::vector<provenance::CampaignRow> rows;
  std::vector<provenance::FcStar> fc_star;
  std::vector<std::string> figures;  // site-relative
  std::string summary_csv;
};

struct Model {
  std::string store;  // as the user named it, for the commands shown
  std::map<std::string, RunEntry> runs;
  std::vector<CampaignEntry> campaigns;
  std::vector<std::string> pairs;  // "<a12>-<b12>": compare pages written (--compare)
};

}  // namespace chute::cli::report
