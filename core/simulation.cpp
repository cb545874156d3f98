#include "core/simulation.hpp"

#include <omp.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <numeric>
#include <stdexcept>

#include "core/contact_kernel.hpp"
#include "core/neighbor_list.hpp"
#include "core/work_split.hpp"

namespace chute::core {

namespace {

// Where a particle's gather finds one of its contacts: the pair slot and which side of the
// pair it is on (the force on j is minus the slot's force).
struct GatherEntry {
  std::uint32_t slot;
  std::uint32_t is_j;
};

struct PairRecord {
  std::uint32_t i, j;
  double radsum;  // r_i + r_j
  double eta_n;   // beta sqrt(k_n m_eff), fixed for the pair's lifetime in the list
};

// Below this many items a loop runs on one thread: a parallel region costs more than it
// saves, and far more when the cores are shared with other work.
constexpr std::size_t kParallelMin = 2048;

// Runs body(k) for every item of `split`, each thread over its own contiguous range.
template <class Body>
void for_each_item(const WorkSplit& split, Body&& body) {
#pragma omp parallel if (split.size() > kParallelMin)
  {
    const auto [first, last] = split.range(omp_get_thread_num(), omp_get_num_threads());
    for (std::size_t k = first; k < last; ++k) body(k);
  }
}

bool id_pair_less(const PairHistory& a, const PairHistory& b) {
  return a.id_a != b.id_a ? a.id_a < b.id_a : a.id_b < b.id_b;
}

}  // namespace

struct Simulation::Impl {
  SimulationParams params;
  ContactCoefficients coef{};
  std::uint64_t step = 0;
  Box box;
  Particles p;                                   // memory order
  std::vector<std::uint32_t> index_of_id_order;  // k-th smallest id -> memory index

  // per-particle integration constants (same expressions as LAMMPS fix nve/sphere)
  std::vector<double> dtf_over_m;
  std::vector<double> dtf_rot_over_i;

  // Verlet list and the contact state that lives on it
  NeighborList neighbors;
  std::vector<PairRecord> pairs;
  std::vector<double> history;  // 3 per pair, as seen by pairs[k].i
  std::vector<std::uint8_t> touching;
  std::vector<ContactResult> slots;
  std::vector<std::uint32_t> gather_start;
  std::vector<GatherEntry> gather;
  std::vector<Vec3> position_at_build;
  bool list_valid = false;

  // Thread ranges of the per-pair, per-particle gather and integration loops, weighted by
  // their cost at the last rebuild (core/work_split.hpp).
  WorkSplit pair_split, gather_split, kick_split;

  // flat wall contacts, per particle in memory order
  std::vector<Vec3> wall_history;
  std::vector<std::uint8_t> wall_touching;

  // histories waiting to be attached to the next list (from a restored State)
  std::vector<PairHistory> pending_pairs;
  std::vector<WallHistory> pending_wall;

  bool time_phases = false;  // benchmarks: accumulate stats.phase_seconds in step()
  SimulationStats stats;

  void set_params(const SimulationParams& sp) {
    if (auto err = sp.contact.validate(); !err.empty()) throw std::invalid_argument(err);
    if (!(sp.dt > 0.0)) throw std::invalid_argument("dt must be > 0");
    if (!(sp.skin > 0.0)) throw std::invalid_argument("neighbor skin must be > 0");
    const bool eta_changes = !list_valid || sp.contact.k_n != params.contact.k_n ||
                             sp.contact.restitution != params.contact.restitution;
    params = sp;
    coef = {sp.contact.k_n,
            sp.contact.k_t(),
            sp.contact.friction,
            sp.contact.damping_factor(),
            sp.contact.tangential_damping,
            sp.dt};
    const double dtf = 0.5 * sp.dt;
    const double dtfrotate = dtf / 0.4;  // I = 0.4 m r^2
    dtf_over_m.resize(p.size());
    dtf_rot_over_i.resize(p.size());
    for (std::size_t k = 0; k < p.size(); ++k) {
      dtf_over_m[k] = dtf / p.mass[k];
      dtf_rot_over_i[k] = dtfrotate / (p.radius[k] * p.radius[k] * p.mass[k]);
    }
    if (eta_changes && list_valid) rebuild();
  }

  double eta_for(std::uint32_t i, std::uint32_t j) const {
    const double m_eff = effective_mass(p.mass[i], p.mass[j], p.frozen[i], p.frozen[j]);
    return coef.damping_factor * std::sqrt(m_eff * coef.k_n);
  }

  void index_ids() {
    index_of_id_order.resize(p.size());
    std::iota(index_of_id_order.begin(), index_of_id_order.end(), 0u);
    std::sort(index_of_id_order.begin(), index_of_id_order.end(),
              [&](std::uint32_t a, std::uint32_t b) { return p.id[a] < p.id[b]; });
  }

  // Touching histories of the current list, keyed by ids (as seen by the lower id).
  void collect_histories(std::vector<PairHistory>& pair_out,
                         std::vector<WallHistory>& wall_out) const {
    if (!list_valid) {
      pair_out = pending_pairs;
      wall_out = pending_wall;
      return;
    }
    pair_out.clear();
    for (std::size_t k = 0; k < pairs.size(); ++k) {
      if (!touching[k]) continue;
      const auto& pr = pairs[k];
      PairHistory h;
      const double* hk = &history[3 * k];
      const bool flip = p.id[pr.i] > p.id[pr.j];
      h.id_a = flip ? p.id[pr.j] : p.id[pr.i];
      h.id_b = flip ? p.id[pr.i] : p.id[pr.j];
      h.displacement = flip ? Vec3(-hk[0], -hk[1], -hk[2]) : Vec3(hk[0], hk[1], hk[2]);
      pair_out.push_back(h);
    }
    std::sort(pair_out.begin(), pair_out.end(), id_pair_less);
    wall_out.clear();
    for (std::size_t k = 0; k < p.size(); ++k)
      if (wall_touching[k]) wall_out.push_back({p.id[k], wall_history[k]});
    std::sort(wall_out.begin(), wall_out.end(),
              [](const auto& a, const auto& b) { return a.id < b.id; });
  }

  void rebuild() {
    if (list_valid) collect_histories(pending_pairs, pending_wall);

    // Re-sort particles in memory for locality. Free for determinism: nothing below
    // depends on memory order except speed.
    const std::vector<std::size_t> order = neighbors.spatial_order(p, box);
    p.permute(order);
    auto reorder = [&](std::vector<double>& v) {
      std::vector<double> out(v.size());
      for (std::size_t k = 0; k < order.size(); ++k) out[k] = v[order[k]];
      v.swap(out);
    };
    reorder(dtf_over_m);
    reorder(dtf_rot_over_i);
    index_ids();

    neighbors.build(p, box, params.skin);
    const auto& cand = neighbors.pairs();
    pairs.resize(cand.size());
    history.assign(3 * cand.size(), 0.0);
    touching.assign(cand.size(), 0);
    slots.resize(cand.size());
    for (std::size_t k = 0; k < cand.size(); ++k) {
      const std::uint32_t i = cand[k].i, j = cand[k].j;
      pairs[k] = {i, j, p.radius[i] + p.radius[j], eta_for(i, j)};
      if (pending_pairs.empty()) continue;
      const bool flip = p.id[i] > p.id[j];
      PairHistory key;
      key.id_a = flip ? p.id[j] : p.id[i];
      key.id_b = flip ? p.id[i] : p.id[j];
      auto it = std::lower_bound(pending_pairs.begin(), pending_pairs.end(), key, id_pair_less);
      if (it != pending_pairs.end() && it->id_a == key.id_a && it->id_b == key.id_b) {
        const Vec3 d = flip ? Vec3(-it->displacement) : it->displacement;
        history[3 * k] = d.x();
        history[3 * k + 1] = d.y();
        history[3 * k + 2] = d.z();
        touching[k] = 1;
      }
    }
    pending_pairs.clear();

    wall_history.assign(p.size(), Vec3::Zero());
    wall_touching.assign(p.size(), 0);
    for (std::size_t k = 0; k < p.size() && !pending_wall.empty(); ++k) {
      auto it = std::lower_bound(pending_wall.begin(), pending_wall.end(), p.id[k],
                                 [](const WallHistory& w, std::uint64_t id) { return w.id < id; });
      if (it != pending_wall.end() && it->id == p.id[k]) {
        wall_history[k] = it->displacement;
        wall_touching[k] = 1;
      }
    }
    pending_wall.clear();

    build_gather_lists();
    split_work();
    position_at_build = p.position;
    list_valid = true;
    ++stats.neighbor_builds;
    stats.candidate_pairs = pairs.size();
  }

  // Per particle, its pair slots ordered by partner id: the fixed summation order.
  void build_gather_lists() {
    const std::size_t n = p.size();
    gather_start.assign(n + 1, 0);
    for (const auto& pr : pairs) {
      ++gather_start[pr.i + 1];
      ++gather_start[pr.j + 1];
    }
    for (std::size_t k = 0; k < n; ++k) gather_start[k + 1] += gather_start[k];
    gather.resize(gather_start[n]);
    std::vector<std::uint32_t> fill(gather_start.begin(), gather_start.end() - 1);
    for (std::uint32_t s = 0; s < pairs.size(); ++s) {
      gather[fill[pairs[s].i]++] = {s, 0};
      gather[fill[pairs[s].j]++] = {s, 1};
    }
#pragma omp parallel for schedule(static) if (n > kParallelMin)
    for (std::size_t k = 0; k < n; ++k) {
      auto partner = [&](const GatherEntry& e) {
        return p.id[e.is_j ? pairs[e.slot].i : pairs[e.slot].j];
      };
      std::sort(
          gather.begin() + gather_start[k], gather.begin() + gather_start[k + 1],
          [&](const GatherEntry& a, const GatherEntry& b) { return partner(a) < partner(b); });
    }
  }

  // Relative costs measured on the chute benchmark: a touching pair costs about five
  // times an open one; a frozen particle is skipped by the integrator and the gather.
  void split_work() {
    const double half_lx = 0.5 * box.lx, half_ly = 0.5 * box.ly;
    std::vector<double> cost(pairs.size());
    std::vector<std::uint8_t> closed(pairs.size());
    for (std::size_t k = 0; k < pairs.size(); ++k) {
      const Vec3& a = p.position[pairs[k].i];
      const Vec3& b = p.position[pairs[k].j];
      const double dx = minimum_image(a.x() - b.x(), box.lx, half_lx);
      const double dy = minimum_image(a.y() - b.y(), box.ly, half_ly);
      const double dz = a.z() - b.z();
      closed[k] = dx * dx + dy * dy + dz * dz < pairs[k].radsum * pairs[k].radsum;
      cost[k] = closed[k] ? 5.0 : 1.0;
    }
    pair_split.assign(cost);
    cost.assign(p.size(), 0.0);
    for (std::size_t k = 0; k < p.size(); ++k) {
      if (p.frozen[k]) {
        cost[k] = 0.1;
        continue;
      }
      double c = 2.0;
      for (std::uint32_t q = gather_start[k]; q < gather_start[k + 1]; ++q)
        c += closed[gather[q].slot] ? 1.0 : 0.25;
      cost[k] = c;
    }
    gather_split.assign(cost);
    for (std::size_t k = 0; k < p.size(); ++k) cost[k] = p.frozen[k] ? 0.1 : 1.0;
    kick_split.assign(cost);
  }

  bool list_needs_rebuild() const {
    if (!list_valid) return true;
    const double limit = 0.25 * params.skin * params.skin;  // (skin/2)^2
    const double half_lx = 0.5 * box.lx, half_ly = 0.5 * box.ly;
    int exceeded = 0;
#pragma omp parallel for schedule(static) reduction(| : exceeded) if (p.size() > kParallelMin)
    for (std::size_t k = 0; k < p.size(); ++k) {
      const Vec3& a = p.position[k];
      const Vec3& b = position_at_build[k];
      const double dx = minimum_image(a.x() - b.x(), box.lx, half_lx);
      const double dy = minimum_image(a.y() - b.y(), box.ly, half_ly);
      const double dz = a.z() - b.z();
      if (dx * dx + dy * dy + dz * dz > limit) exceeded |= 1;
    }
    return exceeded != 0;
  }

  void evaluate_pairs(bool setup) {
    const double half_lx = 0.5 * box.lx, half_ly = 0.5 * box.ly;
    const Vec3* x = p.position.data();
    const Vec3* v = p.velocity.data();
    const Vec3* w = p.angular_velocity.data();
    const double* rad = p.radius.data();
    std::size_t touching_count = 0;
#pragma omp parallel reduction(+ : touching_count) if (pairs.size() > kParallelMin)
    {
      const auto [first, last] = pair_split.range(omp_get_thread_num(), omp_get_num_threads());
      for (std::size_t k = first; k < last; ++k) {
        const PairRecord& pr = pairs[k];
        const std::uint32_t i = pr.i, j = pr.j;
        double d[3] = {minimum_image(x[i].x() - x[j].x(), box.lx, half_lx),
                       minimum_image(x[i].y() - x[j].y(), box.ly, half_ly), x[i].z() - x[j].z()};
        const double rsq = d[0] * d[0] + d[1] * d[1] + d[2] * d[2];
        double* h = &history[3 * k];
        if (rsq >= pr.radsum * pr.radsum) {
          // the contact is open: its spring is forgotten
          touching[k] = 0;
          h[0] = h[1] = h[2] = 0.0;
          continue;
        }
        touching[k] = 1;
        ++touching_count;
        const double vr[3] = {v[i].x() - v[j].x(), v[i].y() - v[j].y(), v[i].z() - v[j].z()};
        const double wr[3] = {rad[i] * w[i].x() + rad[j] * w[j].x(),
                              rad[i] * w[i].y() + rad[j] * w[j].y(),
                              rad[i] * w[i].z() + rad[j] * w[j].z()};
        evaluate_contact(coef, d, rsq, pr.radsum, vr, wr, pr.eta_n, h, setup, slots[k]);
      }
    }
    stats.touching_pairs = touching_count;
  }

  // Sums each particle's contacts in partner-id order, then the wall, then gravity.
  void gather_forces(bool setup) {
    const Vec3 g = params.gravity;
    const bool has_wall = params.wall_z.has_value();
    const double wall_z = has_wall ? *params.wall_z : 0.0;
    for_each_item(gather_split, [&](std::size_t k) {
      if (p.frozen[k]) {
        p.force[k].setZero();
        p.torque[k].setZero();
        return;
      }
      double f0 = 0, f1 = 0, f2 = 0, t0 = 0, t1 = 0, t2 = 0;
      const double rk = p.radius[k];
      for (std::uint32_t q = gather_start[k]; q < gather_start[k + 1]; ++q) {
        const GatherEntry e = gather[q];
        if (!touching[e.slot]) continue;
        const ContactResult& c = slots[e.slot];
        if (e.is_j) {
          f0 -= c.f[0];
          f1 -= c.f[1];
          f2 -= c.f[2];
        } else {
          f0 += c.f[0];
          f1 += c.f[1];
          f2 += c.f[2];
        }
        const double arm = rk - c.half_overlap;
        t0 -= arm * c.tor[0];
        t1 -= arm * c.tor[1];
        t2 -= arm * c.tor[2];
      }
      if (has_wall) {
        const double dz = p.position[k].z() - wall_z;
        double* h = wall_history[k].data();
        if (dz < rk) {
          wall_touching[k] = 1;
          const double d[3] = {0.0, 0.0, dz};
          const Vec3& vk = p.velocity[k];
          const Vec3& wk = p.angular_velocity[k];
          const double vr[3] = {vk.x(), vk.y(), vk.z()};
          const double wr[3] = {rk * wk.x(), rk * wk.y(), rk * wk.z()};
          const double eta = coef.damping_factor * std::sqrt(p.mass[k] * coef.k_n);
          ContactResult c;
          evaluate_contact(coef, d, dz * dz, rk, vr, wr, eta, h, setup, c);
          f0 += c.f[0];
          f1 += c.f[1];
          f2 += c.f[2];
          const double arm = rk - c.half_overlap;
          t0 -= arm * c.tor[0];
          t1 -= arm * c.tor[1];
          t2 -= arm * c.tor[2];
        } else {
          wall_touching[k] = 0;
          h[0] = h[1] = h[2] = 0.0;
        }
      }
      const double m = p.mass[k];
      p.force[k] = Vec3(f0 + m * g.x(), f1 + m * g.y(), f2 + m * g.z());
      p.torque[k] = Vec3(t0, t1, t2);
    });
  }

  // The step's phases, timed into stats.phase_seconds when time_phases is set (benchmarks)
  // and otherwise a branch per phase: one sequence of calls serves both.
  struct PhaseClock {
    SimulationStats::PhaseSeconds* out;  // nullptr: not timing
    std::chrono::steady_clock::time_point last;
    explicit PhaseClock(SimulationStats::PhaseSeconds* o) : out(o) {
      if (out) last = std::chrono::steady_clock::now();
    }
    void lap(double SimulationStats::PhaseSeconds::*phase) {
      if (!out) return;
      const auto now = std::chrono::steady_clock::now();
      out->*phase += std::chrono::duration<double>(now - last).count();
      last = now;
    }
  };

  void compute_forces(bool setup, PhaseClock& clock) {
    if (list_needs_rebuild()) rebuild();
    clock.lap(&SimulationStats::PhaseSeconds::neighbor);
    evaluate_pairs(setup);
    clock.lap(&SimulationStats::PhaseSeconds::pairs);
    gather_forces(setup);
    clock.lap(&SimulationStats::PhaseSeconds::gather);
  }

  void half_kick() {
    for_each_item(kick_split, [&](std::size_t k) {
      if (p.frozen[k]) return;
      const double a = dtf_over_m[k];
      Vec3& v = p.velocity[k];
      const Vec3& f = p.force[k];
      v = Vec3(v.x() + a * f.x(), v.y() + a * f.y(), v.z() + a * f.z());
      const double b = dtf_rot_over_i[k];
      Vec3& w = p.angular_velocity[k];
      const Vec3& t = p.torque[k];
      w = Vec3(w.x() + b * t.x(), w.y() + b * t.y(), w.z() + b * t.z());
    });
  }

  // Half kick and drift together (LAMMPS initial_integrate), then the periodic wrap, which
  // happens every step so that positions are always in their canonical image.
  void kick_drift_wrap() {
    const double dt = params.dt;
    const double lx = box.lx, ly = box.ly;
    for_each_item(kick_split, [&](std::size_t k) {
      if (p.frozen[k]) return;
      const double a = dtf_over_m[k];
      Vec3& v = p.velocity[k];
      const Vec3& f = p.force[k];
      v = Vec3(v.x() + a * f.x(), v.y() + a * f.y(), v.z() + a * f.z());
      Vec3& x = p.position[k];
      double px = x.x() + dt * v.x(), py = x.y() + dt * v.y();
      const double pz = x.z() + dt * v.z();
      wrap_once(px, lx, p.image_x[k]);
      wrap_once(py, ly, p.image_y[k]);
      x = Vec3(px, py, pz);
      const double b = dtf_rot_over_i[k];
      Vec3& w = p.angular_velocity[k];
      const Vec3& t = p.torque[k];
      w = Vec3(w.x() + b * t.x(), w.y() + b * t.y(), w.z() + b * t.z());
    });
  }
};

Simulation::Simulation(const State& initial, const SimulationParams& params)
    : impl_(std::make_unique<Impl>()) {
  Impl& s = *impl_;
  s.step = initial.step;
  s.box = initial.box;
  s.p = initial.particles;
  if (!(s.box.lx > 0.0 && s.box.ly > 0.0)) throw std::invalid_argument("box must be positive");
  s.pending_pairs = initial.pair_history;
  std::sort(s.pending_pairs.begin(), s.pending_pairs.end(), id_pair_less);
  s.pending_wall = initial.wall_history;
  std::sort(s.pending_wall.begin(), s.pending_wall.end(),
            [](const auto& a, const auto& b) { return a.id < b.id; });
  s.wall_history.assign(s.p.size(), Vec3::Zero());
  s.wall_touching.assign(s.p.size(), 0);
  s.index_ids();
  s.set_params(params);
  s.rebuild();
}

Simulation::~Simulation() = default;
Simulation::Simulation(Simulation&&) noexcept = default;
Simulation& Simulation::operator=(Simulation&&) noexcept = default;

void Simulation::evaluate_forces() {
  Impl::PhaseClock untimed(nullptr);
  impl_->compute_forces(/*setup=*/true, untimed);
}

void Simulation::step() {
  Impl& s = *impl_;
  Impl::PhaseClock clock(s.time_phases ? &s.stats.phase_seconds : nullptr);
  s.kick_drift_wrap();
  clock.lap(&SimulationStats::PhaseSeconds::integrate);
  s.compute_forces(/*setup=*/false, clock);
  s.half_kick();
  clock.lap(&SimulationStats::PhaseSeconds::integrate);
  ++s.step;
}

void Simulation::time_phases(bool on) {
  impl_->time_phases = on;
}

void Simulation::advance(std::uint64_t steps) {
  for (std::uint64_t k = 0; k < steps; ++k) step();
}

std::uint64_t Simulation::step_count() const {
  return impl_->step;
}
double Simulation::time() const {
  return static_cast<double>(impl_->step) * impl_->params.dt;
}
const SimulationParams& Simulation::params() const {
  return impl_->params;
}
void Simulation::set_params(const SimulationParams& params) {
  impl_->set_params(params);
}
const Particles& Simulation::particles() const {
  return impl_->p;
}
const Box& Simulation::box() const {
  return impl_->box;
}
const SimulationStats& Simulation::stats() const {
  return impl_->stats;
}

State Simulation::state() const {
  const Impl& s = *impl_;
  State out;
  out.step = s.step;
  out.box = s.box;
  out.particles = s.p;
  s.collect_histories(out.pair_history, out.wall_history);
  out.canonicalize();
  return out;
}

double Simulation::kinetic_energy() const {
  const Impl& s = *impl_;
  double e = 0.0;
  for (std::uint32_t k : s.index_of_id_order) {
    if (s.p.frozen[k]) continue;
    const double m = s.p.mass[k], r = s.p.radius[k];
    e += 0.5 * m * s.p.velocity[k].squaredNorm() +
         0.5 * 0.4 * m * r * r * s.p.angular_velocity[k].squaredNorm();
  }
  return e;
}

}  // namespace chute::core
