#include "storage/event_format.hpp"

#include <cstdio>
#include <ctime>

#include "storage/overloaded.hpp"

namespace chute::storage {
namespace {

// Quotes text and escapes what would break the line or hide characters.
std::string quoted(const std::string& text) {
  std::string out = "\"";
  for (char c : text) {
    switch (c) {
      case '\n':
        out += "\\n";
        break;
      case '\r':
        out += "\\r";
        break;
      case '\t':
        out += "\\t";
        break;
      case '"':
        out += "\\\"";
        break;
      case '\\':
        out += "\\\\";
        break;
      default:
        if (static_cast<unsigned char>(c) < 0x20) {
          char buf[8];
          std::snprintf(buf, sizeof buf, "\\x%02x", static_cast<unsigned char>(c));
          out += buf;
        } else {
          out += c;
        }
    }
  }
  return out + "\"";
}

std::string steps(std::uint64_t from, std::uint64_t to) {
  return "steps " + std::to_string(from) + " -> " + std::to_string(to);
}

std::string number(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.6g", v);
  return buf;
}

}  // namespace

std::string format_utc(std::int64_t unix_ns) {
  // Floor division so times before 1970 still print a valid (if unlikely) date.
  std::int64_t seconds = unix_ns / 1000000000;
  std::int64_t rem = unix_ns % 1000000000;
  if (rem < 0) {
    rem += 1000000000;
    --seconds;
  }
  const std::time_t t = static_cast<std::time_t>(seconds);
  std::tm tm{};
  gmtime_r(&t, &tm);
  char buf[64];
  std::snprintf(buf, sizeof buf, "%04d-%02d-%02dT%02d:%02d:%02d.%03dZ", tm.tm_year + 1900,
                tm.tm_mon + 1, tm.tm_mday, tm.tm_hour, tm.tm_min, tm.tm_sec,
                static_cast<int>(rem / 1000000));
  return buf;
}

std::string format_event(const Event& event) {
  const std::string detail = std::visit(
      Overloaded{
          [](const RunCreated& e) {
            return "run " + e.run_id + "  manifest " + std::to_string(e.manifest.size()) + " bytes";
          },
          [](const Advanced& e) {
            std::string t = steps(e.from_step, e.to_step) + "  digest " + e.digest;
            if (e.ranks > 0)
              t += "  ranks " + std::to_string(e.ranks) + " threads " + std::to_string(e.threads);
            if (!e.build.empty()) t += "  build " + e.build;
            // per rank and step: what a neighbour-only exchange keeps independent of P
            if (e.ranks > 1 && e.to_step > e.from_step && e.messages > 0) {
              const double per = static_cast<double>(e.to_step - e.from_step) * e.ranks;
              char buf[160];
              std::snprintf(buf, sizeof buf,
                            "  per rank and step %.2f messages %.0f bytes %.1f us in communication",
                            static_cast<double>(e.messages) / per,
                            static_cast<double>(e.exchange_bytes) / per,
                            1e-3 * static_cast<double>(e.comm_nanoseconds) / per);
              t += buf;
            }
            return t;
          },
          [](const Checkpointed& e) {
            std::string t =
                "step " + std::to_string(e.step) + "  digest " + e.digest + "  object " + e.address;
            if (!e.profiles_sha256.empty()) t += "  profiles " + e.profiles_sha256;
            return t;
          },
          [](const ProfilesWritten& e) {
            return steps(e.from_step, e.to_step) + "  time " + number(e.from_time) + " -> " +
                   number(e.to_time) + "  file " + quoted(e.file) +
                   (e.sha256.empty() ? std::string() : "  sha256 " + e.sha256);
          },
          [](const Finished& e) {
            return "step " + std::to_string(e.step) + "  digest " + e.digest;
          },
          [](const Failed& e) {
            return "step " + std::to_string(e.step) + "  reason " + quoted(e.reason);
          },
          [](const Forked& e) {
            std::string s = "from run " + e.parent_run_id + " step " +
                            std::to_string(e.parent_step) + "  object " + e.parent_checkpoint +
                            "  overrides " + quoted(e.overrides);
            if (!e.note.empty()) s += "  note " + quoted(e.note);
            return s;
          },
          [](const Sliced& e) {
            return steps(e.from_step, e.to_step) + "  file " + quoted(e.output_file) +
                   (e.sha256.empty() ? std::string() : "  sha256 " + e.sha256);
          },
          [](const Stopped& e) {
            return "step " + std::to_string(e.step) + "  reason " + quoted(e.reason);
          },
          [](const FlowStarted& e) { return "step " + std::to_string(e.step); },
      },
      event.body);
  // Appended piecewise: GCC 12 gives a false -Wrestrict for "literal" + std::string&&.
  std::string line = "#";
  line += std::to_string(event.sequence);
  line += "  ";
  line += format_utc(event.wall_time_ns);
  line += "  ";
  line += event_kind(event.body);
  line += "  ";
  line += detail;
  return line;
}

}  // namespace chute::storage
