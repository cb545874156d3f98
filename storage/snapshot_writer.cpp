#include "storage/snapshot_writer.hpp"

#include <algorithm>
#include <charconv>
#include <cstdio>
#include <stdexcept>
#include <vector>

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

void put_vec(std::string& out, const core::Vec3& v) {
  for (int c = 0; c < 3; ++c) {
    out += ' ';
    put(out, v[c]);
  }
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
  s += "\nITEM: ATOMS id type species frozen radius mass x y z vx vy vz omegax omegay omegaz "
       "ix iy\n";
  for (std::size_t i : o) {
    put(s, p.id[i]);
    s += ' ';
    put(s, type_of(p, i));
    s += ' ';
    put(s, static_cast<std::uint64_t>(p.species[i]));
    s += ' ';
    put(s, static_cast<std::uint64_t>(p.frozen[i] != 0));
    s += ' ';
    put(s, p.radius[i]);
    s += ' ';
    put(s, p.mass[i]);
    put_vec(s, p.position[i]);
    put_vec(s, p.velocity[i]);
    put_vec(s, p.angular_velocity[i]);
    s += ' ';
    put(s, static_cast<std::int64_t>(p.image_x[i]));
    s += ' ';
    put(s, static_cast<std::int64_t>(p.image_y[i]));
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
  s += " Properties=id:I:1:species:I:1:radius:R:1:pos:R:3:velo:R:3:omega:R:3:mass:R:1:"
       "frozen:I:1\n";
  for (std::size_t i : o) {
    put(s, p.id[i]);
    s += ' ';
    put(s, static_cast<std::uint64_t>(p.species[i]));
    s += ' ';
    put(s, p.radius[i]);
    put_vec(s, p.position[i]);
    put_vec(s, p.velocity[i]);
    put_vec(s, p.angular_velocity[i]);
    s += ' ';
    put(s, p.mass[i]);
    s += ' ';
    put(s, static_cast<std::uint64_t>(p.frozen[i] != 0));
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
