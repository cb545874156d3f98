#include "storage/lammps_data.hpp"

#include "core/neighbor_list.hpp"

#include <algorithm>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <map>
#include <optional>
#include <sstream>
#include <stdexcept>
#include <type_traits>

#include "core/particle_fields.hpp"
#include "core/periodic_box.hpp"
#include "core/sha256.hpp"

namespace chute::storage {

namespace {

// ---------------------------------------------------------------- writing

void append_double(std::string& out, double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.17g", v);
  out += buf;
}

// A plain column's value: integers as integers, doubles with %.17g, a vector as 3 columns.
void append_value(std::string& out, double v) {
  append_double(out, v);
}
void append_value(std::string& out, std::int32_t v) {
  out += std::to_string(v);
}
void append_value(std::string& out, std::uint64_t v) {
  out += std::to_string(v);
}
void append_value(std::string& out, std::uint8_t v) {
  out += std::to_string(v);
}
void append_value(std::string& out, core::Species v) {
  out += std::to_string(static_cast<int>(v));
}
void append_value(std::string& out, const core::Vec3& v) {
  for (int c = 0; c < 3; ++c) {
    if (c > 0) out += ' ';
    append_double(out, v[c]);
  }
}

// One particle's line of the Atoms section (atoms = true) or of the Velocities section:
// the data-file fields in table order, each as its core::LammpsColumn says.
void append_columns(std::string& out, const core::Particles& p, std::size_t k, bool atoms) {
  using core::LammpsColumn;
  bool first = true;
  auto column = [&] {
    if (!first) out += ' ';
    first = false;
  };
  core::for_each_field_of<core::codec::lammps_data>([&](const auto& f) {
    switch (f.lammps) {
      case LammpsColumn::id_plus_one:
        column();
        out += std::to_string(p.id[k] + 1);
        break;
      case LammpsColumn::type:
        if (!atoms) break;
        column();
        out += std::to_string(lammps_type(p.species[k], p.frozen[k] != 0));
        break;
      case LammpsColumn::diameter:
        if (!atoms) break;
        column();
        append_double(out, 2.0 * p.radius[k]);
        break;
      case LammpsColumn::density:
        // Chute's particles have density 1 exactly, so this writes "1".
        if (!atoms) break;
        column();
        append_double(out, p.mass[k] / core::sphere_mass(p.radius[k]));
        break;
      case LammpsColumn::atoms:
      case LammpsColumn::velocities:
        if (atoms != (f.lammps == LammpsColumn::atoms)) break;
        column();
        append_value(out, f.of(p)[k]);
        break;
      case LammpsColumn::in_type:
      case LammpsColumn::none:
        break;
    }
  });
  if (atoms) {
    out += ' ';
    out += core::kLammpsIzColumn;
  }
  out += '\n';
}

// ---------------------------------------------------------------- reading

// The columns of a section's line (Atoms with the image flags), from the table. The
// reader's messages spell the counts out (7 or 10, 7): a field added to the data file in
// the table stops the build here until they say the new count.
constexpr std::size_t section_columns(bool atoms) {
  using core::LammpsColumn;
  std::size_t n = atoms ? 1 : 0;  // iz
  core::for_each_field_of<core::codec::lammps_data>([&](const auto& f) {
    const std::size_t c =
        core::Stored<typename std::remove_cvref_t<decltype(f)>::value_type>::components;
    switch (f.lammps) {
      case LammpsColumn::id_plus_one:
        n += 1;
        break;
      case LammpsColumn::type:
      case LammpsColumn::diameter:
      case LammpsColumn::density:
        n += atoms ? 1 : 0;
        break;
      case LammpsColumn::atoms:
        n += atoms ? c : 0;
        break;
      case LammpsColumn::velocities:
        n += atoms ? 0 : c;
        break;
      case LammpsColumn::in_type:
      case LammpsColumn::none:
        break;
    }
  });
  return n;
}
static_assert(section_columns(true) == 10, "Atoms: id type diameter density x y z ix iy iz");
static_assert(section_columns(false) == 7, "Velocities: id vx vy vz wx wy wz");

// One line of the file, split into whitespace-separated words with its comment removed.
struct Line {
  std::size_t number = 0;  // 1-based
  std::vector<std::string> words;
  std::string comment;  // text after '#', trimmed
};

std::string trim(std::string_view s) {
  const auto b = s.find_first_not_of(" \t\r");
  if (b == std::string_view::npos) return {};
  const auto e = s.find_last_not_of(" \t\r");
  return std::string(s.substr(b, e - b + 1));
}

Line split_line(std::string_view raw, std::size_t number) {
  Line l;
  l.number = number;
  const auto hash = raw.find('#');
  if (hash != std::string_view::npos) {
    l.comment = trim(raw.substr(hash + 1));
    raw = raw.substr(0, hash);
  }
  std::size_t i = 0;
  while (i < raw.size()) {
    while (i < raw.size() && (raw[i] == ' ' || raw[i] == '\t' || raw[i] == '\r')) ++i;
    std::size_t j = i;
    while (j < raw.size() && raw[j] != ' ' && raw[j] != '\t' && raw[j] != '\r') ++j;
    if (j > i) l.words.emplace_back(raw.substr(i, j - i));
    i = j;
  }
  return l;
}

class Reader {
 public:
  Reader(const std::string& source, const TypeMap& types) : source_(source), types_(types) {}

  [[noreturn]] void fail(const Line& l, const std::string& why) const {
    throw LammpsDataError(source_ + ":" + std::to_string(l.number) + ": " + why);
  }
  [[noreturn]] void fail_file(const std::string& why) const {
    throw LammpsDataError(source_ + ": " + why);
  }

  // strtod over the whole word: the exact inverse of %.17g. Refuses nan and inf.
  double real(const Line& l, std::size_t k, const char* what) const {
    const std::string& w = l.words[k];
    errno = 0;
    char* end = nullptr;
    const double v = std::strtod(w.c_str(), &end);
    if (end != w.c_str() + w.size() || w.empty())
      fail(l, std::string(what) + ": \"" + w + "\" is not a number");
    if (!std::isfinite(v)) fail(l, std::string(what) + ": \"" + w + "\" is not a finite number");
    return v;
  }

  template <class Int>
  Int integer(const Line& l, std::size_t k, const char* what) const {
    const std::string& w = l.words[k];
    Int v{};
    const char* b = w.data();
    if (!w.empty() && w[0] == '+') ++b;
    auto r = std::from_chars(b, w.data() + w.size(), v);
    if (r.ec != std::errc() || r.ptr != w.data() + w.size() || b == w.data() + w.size())
      fail(l, std::string(what) + ": \"" + w + "\" is not an integer");
    return v;
  }

  core::State parse(std::string_view text) {
    std::vector<Line> lines;
    std::size_t start = 0, number = 0;
    while (start <= text.size()) {
      auto nl = text.find('\n', start);
      if (nl == std::string_view::npos) nl = text.size();
      lines.push_back(split_line(text.substr(start, nl - start), ++number));
      start = nl + 1;
    }
    if (lines.empty() || text.empty()) fail_file("empty file, not a LAMMPS data file");

    // Header: line 1 is the title; then "<numbers> <keyword...>" lines until a section.
    std::size_t k = 1;
    for (; k < lines.size(); ++k) {
      const Line& l = lines[k];
      if (l.words.empty()) continue;
      if (!starts_numeric(l.words[0])) break;
      header_line(l);
    }
    if (!atoms_) fail_file("the header has no \"N atoms\" line");
    if (!have_x_ || !have_y_) fail_file("the header has no \"xlo xhi\" and \"ylo yhi\" lines");

    // Sections: a keyword line, then its data lines (which start with a number).
    while (k < lines.size()) {
      const Line& head = lines[k++];
      if (head.words.empty()) continue;
      std::vector<const Line*> body;
      for (; k < lines.size(); ++k) {
        if (lines[k].words.empty()) continue;
        if (!starts_numeric(lines[k].words[0])) break;
        body.push_back(&lines[k]);
      }
      section(head, body);
    }
    if (!have_atoms_section_) fail_file("no Atoms section");
    return finish();
  }

 private:
  static bool starts_numeric(const std::string& w) {
    const char c = w[0];
    return (c >= '0' && c <= '9') || c == '-' || c == '+' || c == '.';
  }

  static std::string keyword_of(const Line& l, std::size_t from) {
    std::string out;
    for (std::size_t i = from; i < l.words.size(); ++i) {
      if (!out.empty()) out += ' ';
      out += l.words[i];
    }
    return out;
  }

  void header_line(const Line& l) {
    // "N atoms", "N atom types", "lo hi xlo xhi", "xy xz yz"; other counts (bonds, ...)
    // carry nothing a sphere state needs and are ignored.
    const std::string key2 = keyword_of(l, 2), key1 = keyword_of(l, 1);
    if (key1 == "atoms") {
      const auto n = integer<std::int64_t>(l, 0, "atom count");
      if (n < 0) fail(l, "negative atom count");
      atoms_ = static_cast<std::uint64_t>(n);
    } else if (key1 == "atom types") {
      atom_types_ = integer<int>(l, 0, "atom type count");
    } else if (key2 == "xlo xhi" || key2 == "ylo yhi" || key2 == "zlo zhi") {
      const double lo = real(l, 0, key2.substr(0, 3).c_str());
      const double hi = real(l, 1, key2.substr(4, 3).c_str());
      if (!(hi > lo)) fail(l, key2 + ": the box must have hi > lo");
      if (key2[0] == 'x') {
        xlo_ = lo, xhi_ = hi, have_x_ = true;
      } else if (key2[0] == 'y') {
        ylo_ = lo, yhi_ = hi, have_y_ = true;
      }
    } else if (keyword_of(l, 3) == "xy xz yz") {
      for (std::size_t i = 0; i < 3; ++i)
        if (real(l, i, "tilt") != 0.0)
          fail(l, "a triclinic box is not supported (Chute's box is orthogonal)");
    }
  }

  void section(const Line& head, const std::vector<const Line*>& body) {
    const std::string name = keyword_of(head, 0);
    if (name == "Atoms") {
      if (have_atoms_section_) fail(head, "a second Atoms section");
      have_atoms_section_ = true;
      if (!head.comment.empty() && head.comment != "sphere")
        fail(head, "the Atoms section is for atom_style " + head.comment +
                       "; Chute reads atom_style sphere (id type diameter density x y z)");
      for (const Line* l : body) atom_line(*l);
      if (ids_.size() != *atoms_)
        fail(head, "the Atoms section has " + std::to_string(ids_.size()) +
                       " atoms, the header says " + std::to_string(*atoms_));
    } else if (name == "Velocities") {
      if (have_velocities_) fail(head, "a second Velocities section");
      have_velocities_ = true;
      velocity_lines_ = body;
      velocities_head_ = head;
    }
    // Masses, coefficient sections, bonds...: nothing a sphere state needs.
  }

  // A plain column's value (LammpsColumn::atoms or velocities) from column `col` on, with
  // the table's names for its messages; col moves past it.
  template <class T>
  void read_plain(const Line& l, std::size_t& col, const core::Field<T>& f, T& out) const {
    auto name = [&](int c) { return std::string(f.lammps_names[c]); };
    if constexpr (std::is_same_v<T, core::Vec3>) {
      for (int c = 0; c < 3; ++c) out[c] = real(l, col++, name(c).c_str());
    } else if constexpr (std::is_floating_point_v<T>) {
      out = real(l, col++, name(0).c_str());
    } else if constexpr (std::is_integral_v<T>) {
      out = integer<T>(l, col++, name(0).c_str());
    } else {
      throw std::logic_error(std::string(f.name) + " cannot be a plain data-file column");
    }
  }

  // One Atoms line: the table's data-file fields in table order (core/particle_fields.hpp),
  // each read as its LammpsColumn says, then iz. The image flags (ix iy iz) may be left out.
  void atom_line(const Line& l) {
    constexpr std::size_t all = section_columns(true), without_images = all - 3;
    const std::size_t n = l.words.size();
    if (n != without_images && n != all)
      fail(l,
           "an atom_style sphere line has 7 or 10 columns (id type diameter density x y z "
           "[ix iy iz]), this one has " +
               std::to_string(n));
    // a particle at rest, its plain columns read into it as they come, the rest set below
    p_.add(0, core::Species::fine, false, 0.0, 0.0, core::Vec3::Zero());
    const std::size_t k = p_.size() - 1;
    std::uint64_t id = 0;
    int type = 0;
    double d = 0.0, rho = 0.0;
    std::size_t col = 0;
    const std::size_t plain_end = n == all ? n - 1 : n;  // iz, the last, is no field's
    core::for_each_field_of<core::codec::lammps_data>([&](const auto& f) {
      using core::LammpsColumn;
      switch (f.lammps) {
        case LammpsColumn::id_plus_one:
          id = integer<std::uint64_t>(l, col++, "atom id");
          if (id == 0) fail(l, "atom id 0: LAMMPS ids start at 1");
          break;
        case LammpsColumn::type:
          type = integer<int>(l, col++, "atom type");
          if (type < 1 || (atom_types_ && type > *atom_types_))
            fail(l, "atom " + std::to_string(id) + " has type " + std::to_string(type) +
                        ", outside 1.." + std::to_string(atom_types_.value_or(0)));
          break;
        case LammpsColumn::diameter:
          d = real(l, col++, "diameter");
          break;
        case LammpsColumn::density:  // after the diameter, as in the file
          rho = real(l, col++, "density");
          if (!(d > 0.0)) fail(l, "diameter must be > 0");
          if (!(rho > 0.0)) fail(l, "density must be > 0");
          break;
        case LammpsColumn::atoms:
          if (col < plain_end) read_plain(l, col, f, f.of(p_)[k]);
          break;
        case LammpsColumn::in_type:
        case LammpsColumn::velocities:
        case LammpsColumn::none:
          break;
      }
    });
    if (n == all) {
      const auto iz = integer<std::int32_t>(l, col, "image flag iz");
      if (iz != 0) fail(l, "image flag iz = " + std::to_string(iz) + ", but z is not periodic");
    }
    const bool fine = contains(types_.fine_types, type);
    const bool coarse = contains(types_.coarse_types, type);
    if (!fine && !coarse)
      fail(l, "atom " + std::to_string(id) + " has type " + std::to_string(type) +
                  ", which the type map does not name (fine_types " + list(types_.fine_types) +
                  ", coarse_types " + list(types_.coarse_types) + ")");
    if (auto [it, fresh] = line_of_id_.emplace(id, l.number); !fresh)
      fail(l, "duplicate atom id " + std::to_string(id) + " (first on line " +
                  std::to_string(it->second) + ")");
    ids_.push_back(id);
    // the converted columns (LammpsColumn: id_plus_one, type and in_type, diameter, density)
    const double r = 0.5 * d;
    p_.id[k] = id - 1;
    p_.species[k] = fine ? core::Species::fine : core::Species::coarse;
    p_.frozen[k] = contains(types_.frozen_types, type) ? 1 : 0;
    p_.radius[k] = r;
    p_.mass[k] = rho * core::sphere_mass(r);
  }

  // The Velocities lines: the id, then the table's Velocities fields in table order.
  void velocity_lines() {
    std::map<std::uint64_t, std::size_t> index;
    for (std::size_t k = 0; k < ids_.size(); ++k) index.emplace(ids_[k], k);
    std::map<std::uint64_t, std::size_t> seen;
    for (const Line* lp : velocity_lines_) {
      const Line& l = *lp;
      if (l.words.size() != section_columns(false))
        fail(l,
             "a Velocities line for atom_style sphere has 7 columns (id vx vy vz wx wy wz), "
             "this one has " +
                 std::to_string(l.words.size()));
      std::size_t col = 0, k = 0;
      core::for_each_field_of<core::codec::lammps_data>([&](const auto& f) {
        using core::LammpsColumn;
        if (f.lammps == LammpsColumn::id_plus_one) {
          const auto id = integer<std::uint64_t>(l, col++, "atom id");
          auto it = index.find(id);
          if (it == index.end())
            fail(l, "velocity for atom " + std::to_string(id) + ", which has no Atoms line");
          if (auto [s, fresh] = seen.emplace(id, l.number); !fresh)
            fail(l, "duplicate velocity for atom " + std::to_string(id) + " (first on line " +
                        std::to_string(s->second) + ")");
          k = it->second;
        } else if (f.lammps == LammpsColumn::velocities) {
          read_plain(l, col, f, f.of(p_)[k]);
        }
      });
    }
    if (seen.size() != ids_.size())
      fail(velocities_head_, "the Velocities section has " + std::to_string(seen.size()) +
                                 " atoms, the Atoms section " + std::to_string(ids_.size()));
  }

  core::State finish() {
    if (have_velocities_) velocity_lines();
    core::State s;
    s.box = {xhi_ - xlo_, yhi_ - ylo_};
    const double lx = s.box.lx, ly = s.box.ly;
    double r_max = 0.0;
    for (std::size_t k = 0; k < p_.size(); ++k) {
      core::Vec3& x = p_.position[k];
      // LAMMPS boxes may start anywhere; Chute's starts at 0. Subtracting 0 is exact, so
      // a file Chute wrote comes back bit for bit.
      double px = x.x() - xlo_, py = x.y() - ylo_;
      if (!core::wrap_once(px, lx, p_.image_x[k]) || !core::wrap_once(py, ly, p_.image_y[k]))
        fail_file("atom " + std::to_string(p_.id[k] + 1) +
                  " lies more than a box length "
                  "outside the periodic box");
      x = core::Vec3(px, py, x.z());
      r_max = std::max(r_max, p_.radius[k]);
    }
    const double side = core::minimum_periodic_side(r_max);
    if (lx < side || ly < side)
      fail_file("the box (" + fmt(lx) + " x " + fmt(ly) +
                ") is smaller than twice the "
                "largest interaction range, " +
                fmt(side) + " = " + core::kMinimumPeriodicSideRule);
    s.particles = std::move(p_);
    s.canonicalize();
    return s;
  }

  static bool contains(const std::vector<int>& v, int t) {
    return std::find(v.begin(), v.end(), t) != v.end();
  }
  static std::string list(const std::vector<int>& v) {
    std::string out;
    for (int t : v) {
      if (!out.empty()) out += ',';
      out += std::to_string(t);
    }
    return out.empty() ? "(none)" : out;
  }
  static std::string fmt(double v) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.6g", v);
    return buf;
  }

  std::string source_;
  const TypeMap& types_;
  std::optional<std::uint64_t> atoms_;
  std::optional<int> atom_types_;
  double xlo_ = 0, xhi_ = 0, ylo_ = 0, yhi_ = 0;
  bool have_x_ = false, have_y_ = false;
  bool have_atoms_section_ = false, have_velocities_ = false;
  core::Particles p_;
  std::vector<std::uint64_t> ids_;  // LAMMPS ids in file order
  std::map<std::uint64_t, std::size_t> line_of_id_;
  std::vector<const Line*> velocity_lines_;
  Line velocities_head_;
};

std::string read_whole(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw StorageError(path.string() + ": cannot open the LAMMPS data file");
  std::ostringstream text;
  text << in.rdbuf();
  if (in.bad()) throw StorageError(path.string() + ": cannot read the LAMMPS data file");
  return text.str();
}

}  // namespace

std::string TypeMap::validate() const {
  auto has = [](const std::vector<int>& v, int t) {
    return std::find(v.begin(), v.end(), t) != v.end();
  };
  for (const auto* v : {&fine_types, &coarse_types, &frozen_types})
    for (std::size_t i = 0; i < v->size(); ++i) {
      if ((*v)[i] < 1) return "type " + std::to_string((*v)[i]) + " is not a LAMMPS type (>= 1)";
      for (std::size_t j = 0; j < i; ++j)
        if ((*v)[j] == (*v)[i]) return "type " + std::to_string((*v)[i]) + " is listed twice";
    }
  for (int t : fine_types)
    if (has(coarse_types, t)) return "type " + std::to_string(t) + " is both fine and coarse";
  for (int t : frozen_types)
    if (!has(fine_types, t) && !has(coarse_types, t))
      return "frozen type " + std::to_string(t) + " is neither fine nor coarse";
  return {};
}

int lammps_type(core::Species species, bool frozen) {
  const int base = species == core::Species::fine ? 1 : 2;
  return frozen ? base + 2 : base;
}

std::string lammps_data_text(const core::State& state, std::string_view title) {
  core::State s = state;
  s.canonicalize();
  const core::Particles& p = s.particles;
  // A file with nan or inf in it is one Chute's own reader (and LAMMPS) refuses: never
  // write one, whatever state is handed over.
  for (std::size_t k = 0; k < p.size(); ++k) {
    bool finite = true;  // every real number the file holds
    core::for_each_field_of<core::codec::lammps_data>([&](const auto& f) {
      using T = typename std::remove_cvref_t<decltype(f)>::value_type;
      if constexpr (std::is_same_v<T, core::Vec3>) {
        finite = finite && f.of(p)[k].allFinite();
      } else if constexpr (std::is_floating_point_v<T>) {
        finite = finite && std::isfinite(f.of(p)[k]);
      }
    });
    if (!finite)
      throw std::invalid_argument("particle " + std::to_string(p.id[k]) +
                                  " has a non-finite position, velocity, spin, radius or mass; "
                                  "no LAMMPS data file is written of this state");
  }
  // z is open in Chute. The box only has to hold every centre (LAMMPS drops atoms outside
  // a fixed boundary): one largest diameter of margin on both sides, and never above 0 at
  // the bottom so the floor z = 0 lies inside.
  double zlo = 0.0, zhi = 1.0, r_max = 0.5;
  for (std::size_t k = 0; k < p.size(); ++k) {
    zlo = std::min(zlo, p.position[k].z() - p.radius[k]);
    zhi = std::max(zhi, p.position[k].z() + p.radius[k]);
    r_max = std::max(r_max, p.radius[k]);
  }
  zlo = std::floor(zlo - 2.0 * r_max);
  zhi = std::ceil(zhi + 2.0 * r_max);

  std::string out;
  out.reserve(160 * p.size() + 512);
  std::string t(title);
  std::replace(t.begin(), t.end(), '\n', ' ');
  out += t + "\n\n";
  out +=
      std::to_string(p.size()) + " atoms\n" + std::to_string(kLammpsTypeCount) + " atom types\n\n";
  auto bounds = [&](double lo, double hi, const char* name) {
    append_double(out, lo);
    out += ' ';
    append_double(out, hi);
    out += name;
  };
  bounds(0.0, s.box.lx, " xlo xhi\n");
  bounds(0.0, s.box.ly, " ylo yhi\n");
  bounds(zlo, zhi, " zlo zhi\n");

  out += "\nAtoms # sphere\n\n";
  for (std::size_t k = 0; k < p.size(); ++k) append_columns(out, p, k, /*atoms=*/true);
  out += "\nVelocities\n\n";
  for (std::size_t k = 0; k < p.size(); ++k) append_columns(out, p, k, /*atoms=*/false);
  return out;
}

void write_lammps_data(const std::filesystem::path& path, const core::State& state,
                       std::string_view title) {
  const std::string text = lammps_data_text(state, title);
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out.write(text.data(), static_cast<std::streamsize>(text.size()));
  out.close();
  if (!out) throw StorageError(path.string() + ": cannot write the LAMMPS data file");
}

core::State parse_lammps_data(std::string_view text, const std::string& source,
                              const TypeMap& types) {
  if (std::string err = types.validate(); !err.empty())
    throw LammpsDataError(source + ": type map: " + err);
  return Reader(source, types).parse(text);
}

core::State read_lammps_data(const std::filesystem::path& path, const TypeMap& types) {
  return parse_lammps_data(read_whole(path), path.string(), types);
}

std::vector<std::uint64_t> frozen_ids(const core::State& state) {
  std::vector<std::uint64_t> out;
  for (std::size_t k = 0; k < state.particles.size(); ++k)
    if (state.particles.frozen[k]) out.push_back(state.particles.id[k]);
  std::sort(out.begin(), out.end());
  return out;
}

LammpsStart load_lammps_start(const std::filesystem::path& path, const TypeMap& types,
                              const std::string& expected_sha256) {
  const std::string text = read_whole(path);
  LammpsStart start;
  start.sha256 = core::sha256_hex(text);
  if (!expected_sha256.empty() && expected_sha256 != start.sha256)
    throw LammpsDataError(path.string() + ": SHA-256 is " + start.sha256 +
                          ", the manifest expects " + expected_sha256 +
                          " (initial.lammps_data_sha256): the file has changed");
  start.state = parse_lammps_data(text, path.string(), types);
  start.text = text;
  return start;
}

std::vector<int> parse_type_list(std::string_view text) {
  std::vector<int> out;
  std::size_t i = 0;
  auto skip_spaces = [&] {
    while (i < text.size() && text[i] == ' ') ++i;
  };
  skip_spaces();
  if (i == text.size()) return out;
  while (true) {
    skip_spaces();
    int v = 0;
    auto r = std::from_chars(text.data() + i, text.data() + text.size(), v);
    if (r.ec != std::errc() || r.ptr == text.data() + i || v < 1)
      throw std::invalid_argument(
          "expected comma-separated LAMMPS types >= 1, e.g. \"1,3\", got \"" + std::string(text) +
          "\"");
    if (std::find(out.begin(), out.end(), v) != out.end())
      throw std::invalid_argument("type " + std::to_string(v) + " is listed twice in \"" +
                                  std::string(text) + "\"");
    out.push_back(v);
    i = static_cast<std::size_t>(r.ptr - text.data());
    skip_spaces();
    if (i == text.size()) return out;
    if (text[i] != ',')
      throw std::invalid_argument(
          "expected comma-separated LAMMPS types >= 1, e.g. \"1,3\", got \"" + std::string(text) +
          "\"");
    ++i;
  }
}

TypeMap type_map(std::string_view fine, std::string_view coarse, std::string_view frozen) {
  TypeMap t;
  t.fine_types = parse_type_list(fine);
  t.coarse_types = parse_type_list(coarse);
  t.frozen_types = parse_type_list(frozen);
  if (std::string err = t.validate(); !err.empty()) throw std::invalid_argument(err);
  return t;
}

std::filesystem::path resolve_lammps_data_path(const std::filesystem::path& manifest_file,
                                               const std::string& lammps_data) {
  const std::filesystem::path p(lammps_data);
  return p.is_absolute() ? p : manifest_file.parent_path() / p;
}

}  // namespace chute::storage
