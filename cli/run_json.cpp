#include "cli/run_json.hpp"

#include "cli/json_text.hpp"
#include "storage/event_format.hpp"
#include "storage/overloaded.hpp"

namespace chute::cli {

std::string run_summary_json(const provenance::RunSummary& r) {
  JsonObject o;
  o.text("run_id", r.run_id).text("status", r.state);
  if (r.state == "damaged") return o.text("damage", r.damage).str();
  const auto& res = r.results;
  const bool has_steady = r.results_error.empty() && res.steady != "-";
  o.count("last_step", r.last_step)
      .number("flow_time_tau", r.flow_time)
      .number("duration_tau", r.duration)
      .number("dt_tau", r.dt)
      .number("alpha", r.alpha)
      .number("coarse_mass_fraction", r.coarse_mass_fraction)
      .number("angle_deg", r.angle_deg)
      .text("preset", r.preset)
      .raw("steady", has_steady ? (res.steady == "yes" ? "true" : "false") : "null")
      .number("index_final", res.index_final)
      .number("index_final_raw", res.index_final_raw)
      .number("index_window_mean", res.index_window_mean)
      .number("index_window_mean_raw", res.index_window_mean_raw)
      .number("index_window_error", res.index_window_error)
      .number("index_window_error_raw", res.index_window_error_raw)
      .number("flow_height_d", res.flow_height)
      .count_or_null("bursts",
                     res.bursts ? std::optional<std::uint64_t>(*res.bursts) : std::nullopt)
      .text_or_null("results_error", r.results_error.empty()
                                         ? std::nullopt
                                         : std::optional<std::string>(r.results_error))
      .text_or_null("parent_run_id",
                    r.fork ? std::optional<std::string>(r.fork->parent_run_id) : std::nullopt)
      .count_or_null("parent_step",
                     r.fork ? std::optional<std::uint64_t>(r.fork->parent_step) : std::nullopt)
      .text_or_null("fork_overrides",
                    r.fork ? std::optional<std::string>(r.fork->overrides) : std::nullopt)
      .text_or_null("note", r.fork && !r.fork->note.empty()
                                ? std::optional<std::string>(r.fork->note)
                                : std::nullopt)
      .text_or_null("failure",
                    r.failure ? std::optional<std::string>(r.failure->reason) : std::nullopt)
      .text_or_null("stop", r.stop ? std::optional<std::string>(r.stop->reason) : std::nullopt)
      .count("checkpoints", r.checkpoints)
      .text_or_null("latest_digest", r.latest_digest.empty()
                                         ? std::nullopt
                                         : std::optional<std::string>(r.latest_digest))
      .text("created_utc", storage::format_utc(r.created_ns))
      .text("last_event_utc", storage::format_utc(r.last_event_ns));
  return o.str();
}

std::string campaign_row_json(const provenance::CampaignRow& r) {
  return JsonObject()
      .text("point", r.label)
      .text("variant", r.variant)
      .number("alpha", r.alpha)
      .number("coarse_mass_fraction", r.coarse_mass_fraction)
      .text("run_id", r.run_id)
      .text("state", r.state)
      .number("flow_time_tau", r.flow_time)
      .number("duration_tau", r.duration)
      .number("index_final", r.index_final)
      .number("index_window_mean", r.index_window_mean)
      .number("index_final_raw", r.index_final_raw)
      .number("index_window_mean_raw", r.index_window_mean_raw)
      .number("index_window_error", r.index_window_error)
      .number("index_window_error_raw", r.index_window_error_raw)
      .raw("index_normalizable", r.normalizable ? "true" : "false")
      .number("steps_per_second", r.steps_per_second)
      .number("hours_left", r.hours_left)
      .number("flow_height_d", r.flow_height)
      .raw("steady", r.steady == "yes"  ? "true"
                     : r.steady == "no" ? "false"
                                        : "null")
      .count("bursts", r.bursts)
      .str();
}

namespace {

void add_fields(JsonObject& o, const storage::EventBody& body) {
  std::visit(
      storage::Overloaded{
          [&](const storage::RunCreated& e) {
            o.text("created_run_id", e.run_id).count("manifest_bytes", e.manifest.size());
          },
          [&](const storage::Advanced& e) {
            o.count("from_step", e.from_step).count("to_step", e.to_step).text("digest", e.digest);
            if (e.ranks > 0) o.count("ranks", e.ranks).count("threads", e.threads);
            if (!e.build.empty()) o.text("build", e.build);
            // Over several ranks: the exchanges since the process's previous record, summed
            // over the ranks (the text shows them per rank and step).
            if (e.ranks > 1)
              o.count("messages", e.messages)
                  .count("exchange_bytes", e.exchange_bytes)
                  .count("comm_nanoseconds", e.comm_nanoseconds);
          },
          [&](const storage::Checkpointed& e) {
            o.count("step", e.step).text("digest", e.digest).text("object", e.address);
            if (!e.profiles_sha256.empty()) o.text("profiles_sha256", e.profiles_sha256);
          },
          [&](const storage::ProfilesWritten& e) {
            o.count("from_step", e.from_step)
                .count("to_step", e.to_step)
                .number("from_time_tau", e.from_time)
                .number("to_time_tau", e.to_time)
                .text("file", e.file);
            if (!e.sha256.empty()) o.text("sha256", e.sha256);
          },
          [&](const storage::Finished& e) { o.count("step", e.step).text("digest", e.digest); },
          [&](const storage::Failed& e) { o.count("step", e.step).text("reason", e.reason); },
          [&](const storage::Forked& e) {
            o.text("parent_run_id", e.parent_run_id)
                .count("parent_step", e.parent_step)
                .text("parent_object", e.parent_checkpoint)
                .text("overrides", e.overrides);
            if (!e.note.empty()) o.text("note", e.note);
          },
          [&](const storage::Sliced& e) {
            o.count("from_step", e.from_step)
                .count("to_step", e.to_step)
                .text("file", e.output_file);
            if (!e.sha256.empty()) o.text("sha256", e.sha256);
          },
          [&](const storage::Stopped& e) { o.count("step", e.step).text("reason", e.reason); },
          [&](const storage::FlowStarted& e) { o.count("step", e.step); },
      },
      body);
}

}  // namespace

std::string event_json(const std::string& run_id, const storage::Event& e) {
  JsonObject o;
  o.text("run_id", run_id)
      .count("sequence", e.sequence)
      .text("time_utc", storage::format_utc(e.wall_time_ns))
      .raw("time_unix_ns", std::to_string(e.wall_time_ns))
      .text("kind", std::string(storage::event_kind(e.body)));
  add_fields(o, e.body);
  return o.str();
}

}  // namespace chute::cli
