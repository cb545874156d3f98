// A run and its events as JSON: the rows of `chute ls --json`, the lines of `chute log
// --json` and the data the report's pages embed. Units are in the key names where a value
// has one (_tau: time in sqrt(d/g), _d: length in fine diameters, _deg), times of day are
// UTC ISO 8601 strings beside their Unix nanoseconds; the README lists every key.
#pragma once

#include <string>

#include "provenance/batch/campaign.hpp"
#include "provenance/run/run_summary.hpp"
#include "storage/events.hpp"

namespace chute::cli {

std::string run_summary_json(const provenance::RunSummary& r);

// One point of `chute campaign status` (provenance::CampaignRow).
std::string campaign_row_json(const provenance::CampaignRow& r);

// One event of run `run_id` as a JSON object: sequence, time, kind and the event's fields.
std::string event_json(const std::string& run_id, const storage::Event& e);

}  // namespace chute::cli
