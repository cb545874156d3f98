#include "storage/snapshot_writer.hpp"

#include <algorithm>
#include <charconv>
#include <cstdio>
#include <stdexcept>
#include <type_traits>
#include <vector>

#include "core/particle_fields.hpp"
#include "storage/atomic_file.hpp"
#include "storage/zstd_stream.hpp"

namespace chute::storage {

namespace {

// std::to_chars: locale-independent, and with 17 significant digits exactly what
// printf("%.17g") prints, without its cost.
void put(std::string& out, double v) {
  char buf[32];
  const auto r = std::to_chars(buf, buf + sizeof buf, v, std::chars_format::general, 17);
  out.append(buf, r.ptr);
}

void put(std::string& out, std::uint64_t v) {
  char buf[24];
  const auto r = std::to_chars(buf, buf + sizeof buf, v);
  out.append(buf, r.ptr);
}

void put(std::string& out, std::int64_t v) {
  char buf[24];
  const auto r = std::to_chars(buf, buf + sizeof buf, v);
  out.append(buf, r.ptr);
}

std::vector<std::size_t> written(const core::Particles& p, bool include_frozen) {
  std::vector<std::size_t> order;
  for (std::size_t i = 0; i < p.size(); ++i) {
    if (include_frozen || p.frozen[i] == 0) order.push_back(i);
  }
  std::sort(order.begin(), order.end(),
            [&](std::size_t a, std::size_t b) { return p.id[a] < p.id[b]; });
  return order;
}

std::uint64_t type_of(const core::Particles& p, std::size_t i) {
  return 1 + static_cast<std::uint64_t>(p.species[i]) +
         2 * static_cast<std::uint64_t>(p.frozen[i] != 0);
}

// z extent of the particle surfaces, for the non-periodic box bounds.
std::pair<double, double> z_bounds(const core::Particles& p, const std::vector<std::size_t>& o) {
  if (o.empty()) return {0.0, 0.0};
  double lo = p.position[o[0]].z() - p.radius[o[0]];
  double hi = p.position[o[0]].z() + p.radius[o[0]];
  for (std::size_t i : o) {
    lo = std::min(lo, p.position[i].z() - p.radius[i]);
    hi = std::max(hi, p.position[i].z() + p.radius[i]);
  }
  return {lo, hi};
}

// One column value of a particle field, as the snapshot formats write it: integers as
// integers (the frozen flag as 0 or 1), doubles with 17 digits, a vector as three columns.
void put_value(std::string& out, std::uint64_t v) {
  put(out, v);
}
void put_value(std::string& out, core::Species v) {
  put(out, static_cast<std::uint64_t>(v));
}
void put_value(std::string& out, std::uint8_t v) {
  put(out, static_cast<std::uint64_t>(v != 0));
}
void put_value(std::string& out, std::int32_t v) {
  put(out, static_cast<std::int64_t>(v));
}
void put_value(std::string& out, double v) {
  put(out, v);
}
void put_value(std::string& out, const core::Vec3& v) {
  for (int c = 0; c < 3; ++c) {
    if (c > 0) out += ' ';
    put(out, v[c]);
  }
}

// Column names of the dump's ATOMS line: the dump fields in table order, with the type
// column (no field of its own: core::kDumpTypeColumnAfter) after the field the table names.
std::string dump_columns() {
  std::string s;
  core::for_each_field_of<core::codec::dump>([&](const auto& f) {
    if (!s.empty()) s += ' ';
    s += f.dump;
    if (f.name == core::kDumpTypeColumnAfter) s += " type";
  });
  return s;
}

// Extended XYZ's Properties: the XYZ fields in their XYZ order (Field::xyz_column), each
// as name:I|R:components.
std::string xyz_properties() {
  std::string s;
  constexpr int columns = static_cast<int>(core::field_count_of<core::codec::xyz>());
  for (int c = 0; c < columns; ++c) {
    core::for_each_field_of<core::codec::xyz>([&](const auto& f) {
      using T = typename std::remove_cvref_t<decltype(f)>::value_type;
      using Stored = core::Stored<T>;
      if (f.xyz_column != c) return;
      if (!s.empty()) s += ':';
      s += f.xyz;
      s += std::is_floating_point_v<typename Stored::type> ? ":R:" : ":I:";
      s += std::to_string(Stored::components);
    });
  }
  return s;
}

std::string lammps_dump(const core::Particles& p, const core::Box& box, std::uint64_t step,
                        double time, const std::vector<std::size_t>& o) {
  const auto [zlo, zhi] = z_bounds(p, o);
  std::string s;
  s.reserve(o.size() * 300 + 512);
  // The flow time first, as LAMMPS writes it with `dump_modify time yes` and OVITO reads it
  // (the step alone counts settling too and says nothing in time units).
  s += "ITEM: TIME\n";
  put(s, time);
  s += "\nITEM: TIMESTEP\n";
  put(s, step);
  s += "\nITEM: NUMBER OF ATOMS\n";
  put(s, static_cast<std::uint64_t>(o.size()));
  s += "\nITEM: BOX BOUNDS pp pp ff\n";
  put(s, 0.0);
  s += ' ';
  put(s, box.lx);
  s += '\n';
  put(s, 0.0);
  s += ' ';
  put(s, box.ly);
  s += '\n';
  put(s, zlo);
  s += ' ';
  put(s, zhi);
  s += "\nITEM: ATOMS " + dump_columns() + "\n";
  for (std::size_t i : o) {
    bool first = true;
    core::for_each_field_of<core::codec::dump>([&](const auto& f) {
      if (!first) s += ' ';
      first = false;
      put_value(s, f.of(p)[i]);
      if (f.name == core::kDumpTypeColumnAfter) {
        s += ' ';
        put(s, type_of(p, i));
      }
    });
    s += '\n';
  }
  return s;
}

std::string extended_xyz(const core::Particles& p, const core::Box& box, std::uint64_t step,
                         double time, const std::vector<std::size_t>& o) {
  const auto [zlo, zhi] = z_bounds(p, o);
  std::string s;
  s.reserve(o.size() * 300 + 512);
  put(s, static_cast<std::uint64_t>(o.size()));
  s += "\nLattice=\"";
  put(s, box.lx);
  s += " 0 0 0 ";
  put(s, box.ly);
  s += " 0 0 0 ";
  put(s, zhi - zlo);
  s += "\" Origin=\"0 0 ";
  put(s, zlo);
  s += "\" pbc=\"T T F\" Time=";
  put(s, time);
  s += " Timestep=";
  put(s, step);
  // No "type" column: OVITO takes "species" as the particle type, and a second one would
  // compete with it.
  s += " Properties=" + xyz_properties() + "\n";
  constexpr int columns = static_cast<int>(core::field_count_of<core::codec::xyz>());
  for (std::size_t i : o) {
    for (int c = 0; c < columns; ++c) {
      core::for_each_field_of<core::codec::xyz>([&](const auto& f) {
        if (f.xyz_column != c) return;
        if (c > 0) s += ' ';
        put_value(s, f.of(p)[i]);
      });
    }
    s += '\n';
  }
  return s;
}

}  // namespace

SnapshotFormat parse_snapshot_format(const std::string& name) {
  if (name == "dump") return SnapshotFormat::lammps_dump;
  if (name == "xyz") return SnapshotFormat::extended_xyz;
  throw std::invalid_argument("snapshot format must be \"dump\" or \"xyz\", got \"" + name + "\"");
}

std::string format_snapshot(const core::Particles& p, const core::Box& box, std::uint64_t step,
                            double time, const SnapshotOptions& options) {
  const auto order = written(p, options.include_frozen);
  return options.format == SnapshotFormat::lammps_dump ? lammps_dump(p, box, step, time, order)
                                                       : extended_xyz(p, box, step, time, order);
}

std::string snapshot_file_name(std::uint64_t step, const SnapshotOptions& options) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "snapshot.%012llu.%s%s", static_cast<unsigned long long>(step),
                options.format == SnapshotFormat::lammps_dump ? "dump" : "xyz",
                options.compress ? ".zst" : "");
  return buf;
}

void write_snapshot(const std::filesystem::path& path, const core::Particles& p,
                    const core::Box& box, std::uint64_t step, double time,
                    const SnapshotOptions& options) {
  const std::string text = format_snapshot(p, box, step, time, options);
  const fs::path dir = path.has_parent_path() ? path.parent_path() : fs::path(".");
  TempFile tmp(dir);
  if (options.compress) {
    ZstdOptions z;
    z.level = options.zstd_level;
    zstd_compress_to_fd(text, tmp.fd(), tmp.path(), z);
  } else {
    write_all(tmp.fd(), text.data(), text.size(), tmp.path());
  }
  tmp.commit(path, 0644);
}

}  // namespace chute::storage
