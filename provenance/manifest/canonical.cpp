#include "provenance/manifest/canonical.hpp"

#include <bit>
#include <charconv>
#include <cstdint>
#include <cstdio>
#include <optional>
#include <variant>
#include <vector>

#include "core/sha256.hpp"
#include "provenance/manifest/keys.hpp"

namespace chute::provenance {
namespace {

constexpr std::string_view kHeader = "chute canonical manifest v1";
constexpr std::string_view kCodeHeader = "[code]";
constexpr std::string_view kForkHeader = "[fork]";
constexpr std::string_view kForkSetHeader = "[fork.set]";

using CodeMember = std::variant<std::string BuildInfo::*, bool BuildInfo::*>;
struct CodeField {
  std::string_view name;
  CodeMember member;
};

// Sorted by name.
const CodeField kCodeFields[] = {
    {"capnp_version", &BuildInfo::capnp_version},
    {"commit", &BuildInfo::commit},
    {"compiler", &BuildInfo::compiler},
    {"dirty", &BuildInfo::dirty},
    {"engine_version", &BuildInfo::engine_version},
    {"flags", &BuildInfo::flags},
    {"hdf5_version", &BuildInfo::hdf5_version},
    {"zstd_version", &BuildInfo::zstd_version},
};

std::string canonical_value(const Value& v) {
  struct Text {
    std::string operator()(double d) const {
      char buf[32];
      std::snprintf(buf, sizeof buf, "f64:0x%016llx",
                    static_cast<unsigned long long>(std::bit_cast<std::uint64_t>(d)));
      return buf;
    }
    std::string operator()(std::uint64_t i) const { return std::to_string(i); }
    std::string operator()(const std::string& s) const { return quote(s); }
    std::string operator()(bool b) const { return b ? "true" : "false"; }
  };
  return std::visit(Text{}, v);
}

std::optional<std::uint64_t> parse_unsigned(std::string_view s, int base) {
  std::uint64_t v = 0;
  auto r = std::from_chars(s.data(), s.data() + s.size(), v, base);
  if (s.empty() || r.ec != std::errc() || r.ptr != s.data() + s.size()) return std::nullopt;
  return v;
}

int hex_digit(char c) {
  if (c >= '0' && c <= '9') return c - '0';
  if (c >= 'a' && c <= 'f') return c - 'a' + 10;
  return -1;
}

// The inverse of quote(): exactly the escapes it writes.
std::optional<std::string> unquote(std::string_view s) {
  if (s.size() < 2 || s.front() != '"' || s.back() != '"') return std::nullopt;
  s = s.substr(1, s.size() - 2);
  std::string out;
  for (std::size_t i = 0; i < s.size(); ++i) {
    if (s[i] == '"') return std::nullopt;
    if (s[i] != '\\') {
      out += s[i];
      continue;
    }
    if (i + 1 < s.size() && (s[i + 1] == '"' || s[i + 1] == '\\')) {
      out += s[++i];
    } else if (i + 5 < s.size() && s.substr(i + 1, 3) == "u00" && hex_digit(s[i + 4]) >= 0 &&
               hex_digit(s[i + 5]) >= 0) {
      out += static_cast<char>(hex_digit(s[i + 4]) * 16 + hex_digit(s[i + 5]));
      i += 5;
    } else {
      return std::nullopt;
    }
  }
  return out;
}

std::optional<Value> parse_canonical_value(std::string_view s, ValueKind kind) {
  switch (kind) {
    case ValueKind::Float: {
      constexpr std::string_view prefix = "f64:0x";
      if (s.size() != prefix.size() + 16 || s.substr(0, prefix.size()) != prefix)
        return std::nullopt;
      auto bits = parse_unsigned(s.substr(prefix.size()), 16);
      if (!bits) return std::nullopt;
      return Value(std::bit_cast<double>(*bits));
    }
    case ValueKind::Integer:
      if (auto v = parse_unsigned(s, 10)) return Value(*v);
      return std::nullopt;
    case ValueKind::String:
      if (auto v = unquote(s)) return Value(*v);
      return std::nullopt;
    case ValueKind::Boolean:
      if (s == "true") return Value(true);
      if (s == "false") return Value(false);
      return std::nullopt;
  }
  return std::nullopt;
}

std::string kind_name(ValueKind kind) {
  switch (kind) {
    case ValueKind::Float:
      return "float (f64:0x and 16 hex digits)";
    case ValueKind::Integer:
      return "integer";
    case ValueKind::String:
      return "string";
    case ValueKind::Boolean:
      return "boolean";
  }
  return "value";
}

// Splits "key = value"; nullopt unless the separator is exactly " = ".
std::optional<std::pair<std::string_view, std::string_view>> split_line(std::string_view line) {
  const auto eq = line.find(" = ");
  if (eq == std::string_view::npos) return std::nullopt;
  return std::pair{line.substr(0, eq), line.substr(eq + 3)};
}

class LineReader {
 public:
  LineReader(const std::string& text, const std::string& source) : source_(source) {
    std::size_t start = 0;
    while (start < text.size()) {
      const auto nl = text.find('\n', start);
      if (nl == std::string::npos) fail_at(lines_.size() + 1, "the last line has no newline");
      lines_.push_back(std::string_view(text).substr(start, nl - start));
      start = nl + 1;
    }
  }

  std::string_view next(std::string_view what) {
    if (pos_ >= lines_.size()) fail_at(pos_ + 1, "expected " + std::string(what) + ", got the end");
    return lines_[pos_++];
  }
  bool at_end() const { return pos_ == lines_.size(); }
  // The next line is "name = ...".
  bool next_is_entry(std::string_view name) const {
    if (pos_ >= lines_.size()) return false;
    const std::string_view line = lines_[pos_];
    return line.size() > name.size() + 3 && line.substr(0, name.size()) == name &&
           line.substr(name.size(), 3) == " = ";
  }
  [[noreturn]] void fail(const std::string& why) const { fail_at(pos_, why); }

 private:
  [[noreturn]] void fail_at(std::size_t line, const std::string& why) const {
    throw ManifestError(source_ + ":" + std::to_string(line) +
                        ": not a canonical manifest: " + why);
  }

  std::string source_;
  std::vector<std::string_view> lines_;
  std::size_t pos_ = 0;
};

// Reads "name = value" where name must be `expected_name`.
std::string_view read_entry(LineReader& in, std::string_view expected_name) {
  const std::string_view line = in.next(expected_name);
  auto kv = split_line(line);
  if (!kv || kv->first != expected_name)
    in.fail("expected \"" + std::string(expected_name) + " = ...\", got \"" + std::string(line) +
            "\"");
  return kv->second;
}

std::string read_string_entry(LineReader& in, std::string_view name) {
  const std::string_view raw = read_entry(in, name);
  auto v = unquote(raw);
  if (!v) in.fail(std::string(name) + ": \"" + std::string(raw) + "\" is not a canonical string");
  return *v;
}

// The [fork] part, after [code]. Each [fork.set] value must be the manifest's own value
// of that key: the part records which keys changed, never a second opinion on them.
void read_fork_part(LineReader& in, CanonicalRecord& rec) {
  if (in.next(kForkHeader) != kForkHeader)
    in.fail("unexpected text after the [code] part (expected \"[fork]\" or the end)");
  ForkOrigin fork;
  fork.parent_checkpoint = read_string_entry(in, "parent_checkpoint");
  fork.parent_run = read_string_entry(in, "parent_run");
  const std::string_view step = read_entry(in, "parent_step");
  auto parsed = parse_unsigned(step, 10);
  if (!parsed) in.fail("parent_step: \"" + std::string(step) + "\" is not a canonical integer");
  fork.parent_step = *parsed;
  std::string_view line = in.next(kForkSetHeader);
  if (auto kv = split_line(line); kv && kv->first == "start_step") {
    auto start = parse_unsigned(kv->second, 10);
    if (!start || *start <= fork.parent_step)
      in.fail("start_step: \"" + std::string(kv->second) +
              "\" is not a canonical integer above parent_step");
    fork.start_step = *start;
    line = in.next(kForkSetHeader);
  }
  if (auto kv = split_line(line); kv && kv->first == "perturbation") {
    auto eps = parse_canonical_value(kv->second, ValueKind::Float);
    if (!eps || !(std::get<double>(*eps) > 0.0))
      in.fail("perturbation: \"" + std::string(kv->second) + "\" is not a canonical float > 0");
    const std::string_view m = read_entry(in, "perturbation_member");
    auto member = parse_unsigned(m, 10);
    if (!member || *member == 0)
      in.fail("perturbation_member: \"" + std::string(m) + "\" is not a canonical integer >= 1");
    fork.perturbation = ForkOrigin::Perturbation{std::get<double>(*eps), *member};
    line = in.next(kForkSetHeader);
  }
  if (line != kForkSetHeader) in.fail("expected \"[fork.set]\"");
  while (!in.at_end()) {
    const std::string_view line = in.next("a changed key");
    auto kv = split_line(line);
    if (!kv) in.fail("expected \"key = value\", got \"" + std::string(line) + "\"");
    const std::string key(kv->first);
    const KeyInfo* info = find_key(key);
    if (!info) in.fail("[fork.set]: unknown key " + key);
    if (!fork.changes.empty() && fork.changes.back().first >= key)
      in.fail("[fork.set]: keys not strictly sorted at " + key);
    auto v = parse_canonical_value(kv->second, info->kind);
    if (!v)
      in.fail(key + ": \"" + std::string(kv->second) + "\" is not a canonical " +
              kind_name(info->kind));
    if (canonical_value(*v) != canonical_value(get_value(rec.manifest, key)))
      in.fail("[fork.set]: " + key + " differs from the manifest's value of that key");
    fork.changes.emplace_back(key, *v);
  }
  rec.fork = std::move(fork);
}

}  // namespace

std::string parameters_text(const Manifest& m) {
  static const Manifest defaults;
  std::string out;
  for (const auto& k : manifest_keys()) {
    const std::string value = canonical_value(get_value(m, k.key));
    if (k.canonical_when_set && value == canonical_value(get_value(defaults, k.key))) continue;
    out += std::string(k.key) + " = " + value + "\n";
  }
  return out;
}

std::string code_text(const BuildInfo& code) {
  std::string out = std::string(kCodeHeader) + "\n";
  for (const auto& f : kCodeFields) {
    const Value v = std::visit([&](auto member) { return Value(code.*member); }, f.member);
    out += std::string(f.name) + " = " + canonical_value(v) + "\n";
  }
  return out;
}

std::string canonical_text(const Manifest& m, const BuildInfo& code) {
  return std::string(kHeader) + "\n" + parameters_text(m) + code_text(code);
}

std::string canonical_text(const Manifest& m, const BuildInfo& code, const ForkOrigin& fork) {
  std::string out = canonical_text(m, code);
  out += std::string(kForkHeader) + "\n";
  out += "parent_checkpoint = " + quote(fork.parent_checkpoint) + "\n";
  out += "parent_run = " + quote(fork.parent_run) + "\n";
  out += "parent_step = " + std::to_string(fork.parent_step) + "\n";
  if (fork.start_step) out += "start_step = " + std::to_string(*fork.start_step) + "\n";
  if (fork.perturbation)
    out += "perturbation = " + canonical_value(Value(fork.perturbation->eps)) +
           "\nperturbation_member = " + std::to_string(fork.perturbation->member) + "\n";
  out += std::string(kForkSetHeader) + "\n";
  for (const auto& [key, value] : fork.changes) out += key + " = " + canonical_value(value) + "\n";
  return out;
}

std::string run_id(const std::string& canonical) {
  return core::sha256_hex(canonical);
}

std::string manifest_run_id(const Manifest& m, const BuildInfo& code) {
  return run_id(canonical_text(m, code));
}

CanonicalRecord recorded_record(const storage::RunStatus& status) {
  return parse_canonical(status.manifest, "run " + status.run_id + " (RunCreated)");
}

Manifest recorded_manifest(const storage::RunStatus& status) {
  return recorded_record(status).manifest;
}

CanonicalRecord parse_canonical(const std::string& text, const std::string& source_name) {
  LineReader in(text, source_name);
  if (in.next("the header") != kHeader)
    in.fail("expected the header \"" + std::string(kHeader) + "\"");

  CanonicalRecord rec;
  for (const auto& k : manifest_keys()) {
    // A key written only when set: absent, it keeps its default (the text re-serialized
    // below must then omit it too).
    if (k.canonical_when_set && !in.next_is_entry(k.key)) continue;
    const std::string_view raw = read_entry(in, k.key);
    auto v = parse_canonical_value(raw, k.kind);
    if (!v)
      in.fail(std::string(k.key) + ": \"" + std::string(raw) + "\" is not a canonical " +
              kind_name(k.kind));
    if (std::string p = set_value(rec.manifest, k.key, *v); !p.empty())
      in.fail(std::string(k.key) + ": " + p);
  }

  if (in.next(kCodeHeader) != kCodeHeader) in.fail("expected \"[code]\"");
  for (const auto& f : kCodeFields) {
    const std::string_view raw = read_entry(in, f.name);
    const bool is_bool = std::holds_alternative<bool BuildInfo::*>(f.member);
    auto v = parse_canonical_value(raw, is_bool ? ValueKind::Boolean : ValueKind::String);
    if (!v) in.fail(std::string(f.name) + ": \"" + std::string(raw) + "\" is not canonical");
    if (is_bool)
      rec.code.*std::get<bool BuildInfo::*>(f.member) = std::get<bool>(*v);
    else
      rec.code.*std::get<std::string BuildInfo::*>(f.member) = std::get<std::string>(*v);
  }
  if (!in.at_end()) read_fork_part(in, rec);

  validate_manifest(rec.manifest, source_name);
  // Anything the line checks let through that is not byte-identical (a -0.0, a leading
  // zero) would give another run id: refuse it rather than silently re-hash.
  const std::string again = rec.fork ? canonical_text(rec.manifest, rec.code, *rec.fork)
                                     : canonical_text(rec.manifest, rec.code);
  if (again != text)
    throw ManifestError(source_name +
                        ": not a canonical manifest: it does not re-encode to "
                        "the same bytes");
  return rec;
}

}  // namespace chute::provenance
