#include "core/simulation.hpp"

#include <omp.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <numeric>
#include <map>
#include <optional>
#include <stdexcept>

#include "core/contact_kernel.hpp"
#include "core/decomposition.hpp"
#include "core/neighbor_list.hpp"
#include "core/particle_records.hpp"
#include "core/test_fault.hpp"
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

void check_params(const SimulationParams& sp) {
  if (auto err = sp.contact.validate(); !err.empty()) throw std::invalid_argument(err);
  if (!(sp.dt > 0.0)) throw std::invalid_argument("dt must be > 0");
  if (!(sp.skin > 0.0)) throw std::invalid_argument("neighbor skin must be > 0");
}

bool id_pair_less(const PairHistory& a, const PairHistory& b) {
  return a.id_a != b.id_a ? a.id_a < b.id_a : a.id_b < b.id_b;
}

}  // namespace

struct Simulation::Impl {
  // Over several ranks: the communicator, this rank's part in it and the sub-domains.
  // Alone: a serial communicator and no decomposition; every particle is owned.
  enum class Role { alone, leader, follower };
  std::shared_ptr<Comm> comm;
  Role role = Role::alone;
  std::uint64_t handle = 0;  // the leader's name for this engine on the followers
  std::optional<Decomposition> domain;
  double largest_radius = 0;  // of the whole pile: the ghost width is 2 of it + skin
  std::size_t n_own = 0;      // p[0, n_own) are owned here, the rest are ghosts
  // Per destination rank, the owned particles it holds as ghosts, in the order it stores
  // them (fixed between rebuilds, so a step's update is positions and velocities only).
  std::vector<std::vector<std::uint32_t>> ghost_send;
  mutable State gathered;  // the leader's copy of the whole state for particles()

  bool distributed() const { return domain.has_value(); }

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
    check_params(sp);
    const bool eta_changes = !list_valid || sp.contact.k_n != params.contact.k_n ||
                             sp.contact.restitution != params.contact.restitution;
    params = sp;
    coef = {sp.contact.k_n,
            sp.contact.k_t(),
            sp.contact.friction,
            sp.contact.damping_factor(),
            sp.contact.tangential_damping,
            sp.dt};
    integration_constants();
    if (eta_changes && list_valid) rebuild();
  }

  void integration_constants() {
    const double dtf = 0.5 * params.dt;
    const double dtfrotate = dtf / 0.4;  // I = 0.4 m r^2
    dtf_over_m.resize(p.size());
    dtf_rot_over_i.resize(p.size());
    for (std::size_t k = 0; k < p.size(); ++k) {
      dtf_over_m[k] = dtf / p.mass[k];
      dtf_rot_over_i[k] = dtfrotate / (p.radius[k] * p.radius[k] * p.mass[k]);
    }
  }

  double eta_for(std::uint32_t i, std::uint32_t j) const {
    const double m_eff = effective_mass(p.mass[i], p.mass[j], p.frozen[i], p.frozen[j]);
    return coef.damping_factor * std::sqrt(m_eff * coef.k_n);
  }

  void index_ids() {
    index_of_id_order.resize(n_own);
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
      // Over ranks, the owner of the lower id reports the pair (once; the copy on the other
      // side has the same bits). Alone, every particle is owned.
      if ((flip ? pr.j : pr.i) >= n_own) continue;
      h.id_a = flip ? p.id[pr.j] : p.id[pr.i];
      h.id_b = flip ? p.id[pr.i] : p.id[pr.j];
      h.displacement = flip ? Vec3(-hk[0], -hk[1], -hk[2]) : Vec3(hk[0], hk[1], hk[2]);
      pair_out.push_back(h);
    }
    std::sort(pair_out.begin(), pair_out.end(), id_pair_less);
    wall_out.clear();
    for (std::size_t k = 0; k < n_own; ++k)
      if (wall_touching[k]) wall_out.push_back({p.id[k], wall_history[k]});
    std::sort(wall_out.begin(), wall_out.end(),
              [](const auto& a, const auto& b) { return a.id < b.id; });
  }

  void rebuild() {
    if (list_valid) collect_histories(pending_pairs, pending_wall);

    if (distributed()) {
      redistribute();
    } else {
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
      n_own = p.size();
    }
    index_ids();

    neighbors.build(p, box, params.skin, n_own);
    const auto& cand = neighbors.pairs();
    pairs.resize(cand.size());
    history.assign(3 * cand.size(), 0.0);
    touching.assign(cand.size(), 0);
    slots.resize(cand.size());
    for (std::size_t k = 0; k < cand.size(); ++k) {
      // Every pair in one canonical orientation, lower id first: a pair split over two
      // ranks is then evaluated on both from the same inputs in the same order. (The
      // kernel's result only changes sign with the orientation, exactly, so this is also
      // what a single process computed before.)
      const bool lower_first = p.id[cand[k].i] < p.id[cand[k].j];
      const std::uint32_t i = lower_first ? cand[k].i : cand[k].j;
      const std::uint32_t j = lower_first ? cand[k].j : cand[k].i;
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
    for (std::size_t k = 0; k < n_own && !pending_wall.empty(); ++k) {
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
    // ghosts' lists are never gathered: only the owned ones need the fixed order
#pragma omp parallel for schedule(static) if (n_own > kParallelMin)
    for (std::size_t k = 0; k < n_own; ++k) {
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
    cost.assign(n_own, 0.0);
    for (std::size_t k = 0; k < n_own; ++k) {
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
    for (std::size_t k = 0; k < n_own; ++k) cost[k] = p.frozen[k] ? 0.1 : 1.0;
    kick_split.assign(cost);
  }

  bool list_needs_rebuild() const {
    if (!list_valid) return true;
    const double limit = 0.25 * params.skin * params.skin;  // (skin/2)^2
    const double half_lx = 0.5 * box.lx, half_ly = 0.5 * box.ly;
    int exceeded = 0;
#pragma omp parallel for schedule(static) reduction(| : exceeded) if (n_own > kParallelMin)
    for (std::size_t k = 0; k < n_own; ++k) {
      const Vec3& a = p.position[k];
      const Vec3& b = position_at_build[k];
      const double dx = minimum_image(a.x() - b.x(), box.lx, half_lx);
      const double dy = minimum_image(a.y() - b.y(), box.ly, half_ly);
      const double dz = a.z() - b.z();
      if (dx * dx + dy * dy + dz * dz > limit) exceeded |= 1;
    }
    // Over ranks every rank rebuilds when any one must: an exact maximum of a flag, so the
    // schedule is a function of the whole state, the same for every rank count.
    if (distributed()) return comm->max(static_cast<std::uint64_t>(exceeded)) != 0;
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
    if (list_needs_rebuild())
      rebuild();
    else if (distributed())
      update_ghosts();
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

  // One velocity-Verlet step; the phases are timed into stats.phase_seconds when
  // time_phases is set (benchmarks) and otherwise a branch per phase.
  void step_once() {
    test_fault(comm->rank(), step, 1, FaultPoint::step);  // tests only (core/test_fault.hpp)
    PhaseClock clock(time_phases ? &stats.phase_seconds : nullptr);
    kick_drift_wrap();
    clock.lap(&SimulationStats::PhaseSeconds::integrate);
    compute_forces(/*setup=*/false, clock);
    half_kick();
    clock.lap(&SimulationStats::PhaseSeconds::integrate);
    ++step;
  }

  // Takes the initial state (the whole pile, on every rank) and keeps this rank's part:
  // alone, everything; over ranks, the particles of its sub-domain and the histories keyed
  // by them. No communication, so a failure here is reported by agree(), not fatal.
  void init(const State& initial, const SimulationParams& sp) {
    step = initial.step;
    box = initial.box;
    if (!(box.lx > 0.0 && box.ly > 0.0)) throw std::invalid_argument("box must be positive");
    check_params(sp);
    pending_pairs = initial.pair_history;
    pending_wall = initial.wall_history;
    if (role == Role::alone) {
      p = initial.particles;
    } else {
      for (double r : initial.particles.radius) largest_radius = std::max(largest_radius, r);
      domain.emplace(box, comm->size(), 2.0 * largest_radius + sp.skin);
      std::vector<std::size_t> mine;
      for (std::size_t k = 0; k < initial.particles.size(); ++k)
        if (domain->owner(initial.particles.position[k]) == comm->rank()) mine.push_back(k);
      p = initial.particles;
      p.permute(mine);
      std::vector<std::uint64_t> ids(p.id.begin(), p.id.end());
      std::sort(ids.begin(), ids.end());
      auto owned = [&](std::uint64_t id) { return std::binary_search(ids.begin(), ids.end(), id); };
      std::erase_if(pending_pairs, [&](const PairHistory& h) { return !owned(h.id_a); });
      std::erase_if(pending_wall, [&](const WallHistory& h) { return !owned(h.id); });
    }
    std::sort(pending_pairs.begin(), pending_pairs.end(), id_pair_less);
    std::sort(pending_wall.begin(), pending_wall.end(),
              [](const auto& a, const auto& b) { return a.id < b.id; });
    n_own = p.size();
    wall_history.assign(p.size(), Vec3::Zero());
    wall_touching.assign(p.size(), 0);
    index_ids();
    set_params(sp);
  }

  // ---- over several ranks ----

  // Keeps particles [0, n) of p (the owned ones), dropping the ghosts.
  void keep_first(std::size_t n) {
    std::vector<std::size_t> order(n);
    std::iota(order.begin(), order.end(), std::size_t{0});
    p.permute(order);
  }

  // Moves the cuts by the cost of each owned particle: a frozen one is skipped by the
  // integrator and the gather, a mobile one costs its candidate pairs (measured on the
  // list being replaced; coarse particles near fine ones are the expensive ones). Integer
  // costs summed over ranks exactly, so every rank places the same cuts.
  void balance_cuts() {
    std::vector<std::uint64_t> xc(domain->x_bins(), 0), yc(domain->y_bins(), 0);
    const bool have_list = list_valid && gather_start.size() > n_own;
    for (std::size_t k = 0; k < n_own; ++k) {
      std::uint64_t c = p.frozen[k] ? 1 : 8;
      if (have_list && !p.frozen[k]) c += 2 * (gather_start[k + 1] - gather_start[k]);
      xc[domain->x_bin(p.position[k].x())] += c;
      yc[domain->y_bin(p.position[k].y())] += c;
    }
    comm->sum(xc);
    comm->sum(yc);
    domain->balance(xc, yc);
  }

  // At a rebuild over ranks: new cuts, particles to their new owners (with their force,
  // images and the histories keyed by them), owned particles re-sorted for locality, then
  // ghosts from every sub-domain within the ghost width. Leaves pending_pairs and
  // pending_wall holding every history a local pair can need.
  void redistribute() {
    keep_first(n_own);
    balance_cuts();
    const int me = comm->rank(), nr = comm->size();
    std::vector<BytePacker> out(nr);
    std::vector<std::size_t> stay;
    stay.reserve(n_own);
    for (std::size_t k = 0; k < n_own; ++k) {
      const int dest = domain->owner(p.position[k]);
      if (dest == me) {
        stay.push_back(k);
        continue;
      }
      pack_particle(out[dest], p, k, Record::owned);
      pack_histories(out[dest], p.id[k], pending_pairs, pending_wall);
    }
    std::vector<std::uint64_t> moved{n_own - stay.size()};
    comm->sum(moved);
    stats.migrated += moved[0];
    std::vector<std::string> send(nr);
    for (int r = 0; r < nr; ++r) send[r] = std::move(out[r].str());
    const std::vector<std::string> arrived = comm->exchange(send);
    p.permute(stay);
    for (int r = 0; r < nr; ++r) {
      ByteReader in(arrived[r]);
      while (!in.done()) {
        unpack_particle(in, p, Record::owned);
        unpack_histories(in, pending_pairs, pending_wall);
      }
    }
    p.permute(neighbors.spatial_order(p, box));
    n_own = p.size();
    std::sort(pending_pairs.begin(), pending_pairs.end(), id_pair_less);
    std::sort(pending_wall.begin(), pending_wall.end(),
              [](const auto& a, const auto& b) { return a.id < b.id; });

    // ghosts, with the histories keyed by them (a local pair's lower id may be a ghost).
    // A particle of radius r_k is a candidate partner (distance < r_k + r_j + skin) only of
    // particles within r_k + largest_radius + skin of it, and every owned particle lies in
    // its sub-domain now: so it is a ghost only that close to another sub-domain. At large
    // alpha that halves the halo, whose ghosts are nearly all fine (README, MPI).
    ghost_send.assign(nr, {});
    std::vector<BytePacker> gout(nr);
    for (std::size_t k = 0; k < n_own; ++k) {
      const double reach = p.radius[k] + largest_radius + params.skin;
      for (int r = 0; r < nr; ++r) {
        if (r == me || !domain->near(r, p.position[k], reach)) continue;
        ghost_send[r].push_back(static_cast<std::uint32_t>(k));
        pack_particle(gout[r], p, k, Record::ghost);
        pack_histories(gout[r], p.id[k], pending_pairs, pending_wall);
      }
    }
    for (int r = 0; r < nr; ++r) send[r] = std::move(gout[r].str());
    const std::vector<std::string> ghosts = comm->exchange(send);
    std::vector<WallHistory> ghost_walls;  // never used: walls act on owned particles only
    for (int r = 0; r < nr; ++r) {
      ByteReader in(ghosts[r]);
      while (!in.done()) {
        unpack_particle(in, p, Record::ghost);
        unpack_histories(in, pending_pairs, ghost_walls);
      }
    }
    std::sort(pending_pairs.begin(), pending_pairs.end(), id_pair_less);
    integration_constants();
    stats.ghosts = p.size() - n_own;
  }

  // Between rebuilds: the ghosts' new positions and velocities, in the order of the last
  // rebuild's exchange. Exact bits, so a pair split over two ranks sees the same inputs.
  void update_ghosts() {
    const int nr = comm->size();
    std::vector<std::string> send(nr);
    for (int r = 0; r < nr; ++r) {
      BytePacker out;
      for (std::uint32_t k : ghost_send[r]) {
        out.put(p.position[k]);
        out.put(p.velocity[k]);
        out.put(p.angular_velocity[k]);
      }
      send[r] = std::move(out.str());
    }
    const std::vector<std::string> in = comm->exchange(send);
    std::size_t g = n_own;
    for (int r = 0; r < nr; ++r) {
      ByteReader rd(in[r]);
      while (!rd.done()) {
        if (g >= p.size()) throw std::runtime_error("more ghost updates than ghosts");
        p.position[g] = rd.vec();
        p.velocity[g] = rd.vec();
        p.angular_velocity[g] = rd.vec();
        ++g;
      }
    }
    if (g != p.size()) throw std::runtime_error("fewer ghost updates than ghosts");
  }

  // This rank's owned particles and the histories it reports, as a message.
  std::string local_part() const {
    State part;
    part.step = step;
    part.box = box;
    for (std::size_t k = 0; k < n_own; ++k) {
      BytePacker tmp;
      pack_particle(tmp, p, k, Record::owned);
      ByteReader rd(tmp.str());
      unpack_particle(rd, part.particles, Record::owned);
    }
    collect_histories(part.pair_history, part.wall_history);
    return pack_state(part);
  }

  // The whole state on the leader (empty elsewhere), merged in id order.
  State gather_state() const {
    const std::vector<std::string> parts = comm->gather(local_part(), 0);
    State out;
    out.step = step;
    out.box = box;
    for (const auto& bytes : parts) {
      State s = unpack_state(bytes);
      for (std::size_t k = 0; k < s.particles.size(); ++k) {
        BytePacker tmp;
        pack_particle(tmp, s.particles, k, Record::owned);
        ByteReader rd(tmp.str());
        unpack_particle(rd, out.particles, Record::owned);
      }
      out.pair_history.insert(out.pair_history.end(), s.pair_history.begin(),
                              s.pair_history.end());
      out.wall_history.insert(out.wall_history.end(), s.wall_history.begin(),
                              s.wall_history.end());
    }
    out.canonicalize();
    return out;
  }

  // Kinetic energy of one owned particle: the single-process sum's term, bit for bit.
  double energy_of(std::size_t k) const {
    const double m = p.mass[k], r = p.radius[k];
    return 0.5 * m * p.velocity[k].squaredNorm() +
           0.5 * 0.4 * m * r * r * p.angular_velocity[k].squaredNorm();
  }

  // Over ranks: every rank's (id, term) pairs, summed on the leader in id order, the order
  // of the single-process sum (0 elsewhere).
  double gather_kinetic_energy() const {
    BytePacker out;
    for (std::size_t k = 0; k < n_own; ++k) {
      if (p.frozen[k]) continue;
      out.put(p.id[k]);
      out.put(energy_of(k));
    }
    const std::vector<std::string> parts = comm->gather(out.str(), 0);
    std::vector<std::pair<std::uint64_t, double>> terms;
    for (const auto& bytes : parts) {
      ByteReader rd(bytes);
      while (!rd.done()) {
        const auto id = rd.get<std::uint64_t>();
        terms.emplace_back(id, rd.get<double>());
      }
    }
    std::sort(terms.begin(), terms.end(),
              [](const auto& a, const auto& b) { return a.first < b.first; });
    double e = 0.0;
    for (const auto& t : terms) e += t.second;
    return e;
  }
};

namespace {

// The calls the leader sends to the other ranks (serve_simulations).
enum class Op : std::uint8_t {
  construct = 1,
  destroy,
  evaluate,
  advance,
  set_params,
  state,
  kinetic_energy,
  stop,
  rank_totals
};

// A call every rank dropped because some rank could not prepare it (followers only).
struct CallAbandoned {};

// After preparing a call, every rank learns whether all could (an exact max over ranks).
// If not, no rank runs it: the leader throws its own error as it was, or else one naming
// the failing rank and its reason; a follower throws CallAbandoned and waits for the next.
void agree(Comm& comm, std::exception_ptr own) {
  std::string text;
  if (own) {
    try {
      std::rethrow_exception(own);
    } catch (const std::exception& e) {
      text = e.what();
    } catch (...) {
      text = "unknown error";
    }
  }
  const std::uint64_t failed = comm.max(own ? static_cast<std::uint64_t>(comm.rank()) + 1 : 0);
  if (failed == 0) return;
  const std::vector<std::string> texts = comm.gather(text, 0);
  if (comm.rank() != 0) throw CallAbandoned{};
  if (own) std::rethrow_exception(own);
  throw std::runtime_error("rank " + std::to_string(failed - 1) + " of " +
                           std::to_string(comm.size()) + " failed: " + texts[failed - 1]);
}

std::uint64_t next_handle = 1;

}  // namespace

// Sends a call to the followers (leader only), then prepares it on this rank and agrees
// with the others that every rank could; only then do the ranks compute together.
template <class Prepare>
void lead_and_prepare(const Simulation::Impl& s, Op op, const std::string& args, Prepare&& prep);

// Runs a collective part. A failure there leaves the other ranks inside (or on their way
// to) a collective this rank will not join, so it cannot be agreed like a preparation:
// this rank tells the others (Comm::fail), whose waits throw PeerFailed with its text, and
// throws that text itself. The leader's caller records it (a Failed event naming the rank
// and step); the communicator is broken and the job ends when the verb is done
// (cli/mpi_world.cpp).
template <class Body>
auto collective(const Simulation::Impl& s, Body&& body) {
  if (s.role == Simulation::Impl::Role::alone) return body();
  try {
    return body();
  } catch (const PeerFailed&) {
    throw;  // another rank failed first; its text travels on
  } catch (const std::exception& e) {
    const std::string why = "rank " + std::to_string(s.comm->rank()) + " of " +
                            std::to_string(s.comm->size()) + " failed at step " +
                            std::to_string(s.step) + ": " + e.what();
    s.comm->fail(why);
    throw PeerFailed(why);
  }
}

Simulation::Simulation(const State& initial, const SimulationParams& params)
    : Simulation(initial, params, world_comm()) {}

Simulation::Simulation(const State& initial, const SimulationParams& params,
                       std::shared_ptr<Comm> comm)
    : impl_(std::make_unique<Impl>()) {
  Impl& s = *impl_;
  s.comm = comm ? std::move(comm) : serial_comm();
  if (s.comm->size() > 1) s.role = s.comm->rank() == 0 ? Impl::Role::leader : Impl::Role::follower;
  BytePacker args;
  if (s.role == Impl::Role::leader) {
    s.handle = next_handle++;
    args.put<std::int32_t>(omp_get_max_threads());
    args.put_bytes(pack_params(params));
    args.put_bytes(pack_state(initial));
  }
  lead_and_prepare(s, Op::construct, args.str(), [&] { s.init(initial, params); });
  collective(s, [&] { s.rebuild(); });
}

void Simulation::release() {
  if (!impl_ || impl_->role != Impl::Role::leader) return;
  try {
    BytePacker h;
    h.put(Op::destroy);
    h.put(impl_->handle);
    impl_->comm->broadcast(h.str(), 0);
  } catch (const std::exception&) {
    // the followers are gone already (the job is ending)
  }
}

Simulation::~Simulation() {
  release();
}
Simulation::Simulation(Simulation&&) noexcept = default;
Simulation& Simulation::operator=(Simulation&& other) noexcept {
  if (this != &other) {
    release();
    impl_ = std::move(other.impl_);
  }
  return *this;
}

template <class Prepare>
void lead_and_prepare(const Simulation::Impl& s, Op op, const std::string& args, Prepare&& prep) {
  if (s.role == Simulation::Impl::Role::leader) {
    BytePacker h;
    h.put(op);
    h.put(s.handle);
    h.put_bytes(args);
    s.comm->broadcast(h.str(), 0);
  }
  if (s.role == Simulation::Impl::Role::alone) {
    prep();
    return;
  }
  std::exception_ptr err;
  try {
    prep();
  } catch (...) {
    err = std::current_exception();
  }
  agree(*s.comm, err);
}

void Simulation::evaluate_forces() {
  Impl& s = *impl_;
  lead_and_prepare(s, Op::evaluate, {}, [] {});
  collective(s, [&] {
    Impl::PhaseClock untimed(nullptr);
    s.compute_forces(/*setup=*/true, untimed);
  });
}

void Simulation::step() {
  advance(1);
}

void Simulation::advance(std::uint64_t steps) {
  Impl& s = *impl_;
  BytePacker args;
  args.put(steps);
  lead_and_prepare(s, Op::advance, args.str(),
                   [&] { test_fault(s.comm->rank(), s.step, steps, FaultPoint::prepare); });
  collective(s, [&] {
    for (std::uint64_t k = 0; k < steps; ++k) s.step_once();
  });
}

void Simulation::time_phases(bool on) {
  impl_->time_phases = on;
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
  Impl& s = *impl_;
  lead_and_prepare(s, Op::set_params, pack_params(params), [&] {
    check_params(params);
    // a new skin changes the ghost width: the box must still fit the ranks
    if (s.distributed() && params.skin != s.params.skin)
      s.domain.emplace(s.box, s.comm->size(), 2.0 * s.largest_radius + params.skin);
  });
  collective(s, [&] { s.set_params(params); });
}
const Particles& Simulation::particles() const {
  const Impl& s = *impl_;
  if (s.role != Impl::Role::leader) return s.p;
  s.gathered = state();
  return s.gathered.particles;
}
const Box& Simulation::box() const {
  return impl_->box;
}
const SimulationStats& Simulation::stats() const {
  // Counted when asked, not in the pair loop of every step: only tests and benchmarks
  // read it, and a serial engine has no ghosts.
  Impl& m = *impl_;
  std::size_t split = 0;
  if (m.n_own < m.p.size())
    for (std::size_t k = 0; k < m.pairs.size(); ++k)
      split += m.touching[k] && (m.pairs[k].i >= m.n_own || m.pairs[k].j >= m.n_own);
  m.stats.split_touching_pairs = split;
  return m.stats;
}

int Simulation::ranks() const {
  return impl_->comm->size();
}

State Simulation::state() const {
  const Impl& s = *impl_;
  lead_and_prepare(s, Op::state, {}, [] {});
  if (s.role != Impl::Role::alone) return collective(s, [&] { return s.gather_state(); });
  State out;
  out.step = s.step;
  out.box = s.box;
  out.particles = s.p;
  s.collect_histories(out.pair_history, out.wall_history);
  out.canonicalize();
  return out;
}

Simulation::RankTotals Simulation::rank_totals() const {
  const Impl& s = *impl_;
  lead_and_prepare(s, Op::rank_totals, {}, [] {});
  auto local = [&] {
    const CommCounters& c = s.comm->counters();
    return std::vector<std::uint64_t>{c.exchange_bytes, c.exchanges,         c.gather_bytes,
                                      c.broadcast_bytes, c.reductions,       s.n_own,
                                      s.p.size() - s.n_own};
  };
  std::vector<std::uint64_t> v = local();
  if (s.role != Impl::Role::alone) collective(s, [&] { s.comm->sum(v); });
  return {v[0], v[1], v[2], v[3], v[4], v[5], v[6]};
}

double Simulation::kinetic_energy() const {
  const Impl& s = *impl_;
  lead_and_prepare(s, Op::kinetic_energy, {}, [] {});
  if (s.role != Impl::Role::alone) return collective(s, [&] { return s.gather_kinetic_energy(); });
  double e = 0.0;
  for (std::uint32_t k : s.index_of_id_order) {
    if (s.p.frozen[k]) continue;
    const double m = s.p.mass[k], r = s.p.radius[k];
    e += 0.5 * m * s.p.velocity[k].squaredNorm() +
         0.5 * 0.4 * m * r * r * s.p.angular_velocity[k].squaredNorm();
  }
  return e;
}

void serve_simulations(const std::shared_ptr<Comm>& comm) {
  std::map<std::uint64_t, Simulation> sims;
  for (;;) {
    std::string header;
    comm->broadcast(header, 0);
    ByteReader in(header);
    const Op op = in.get<Op>();
    const auto handle = in.get<std::uint64_t>();
    if (op == Op::stop) return;
    if (op == Op::destroy) {
      sims.erase(handle);
      continue;
    }
    const std::string args = in.bytes();
    ByteReader a(args);
    try {
      if (op == Op::construct) {
        State initial;
        SimulationParams sp;
        try {
          const auto threads = a.get<std::int32_t>();
          const std::string params = a.bytes();
          ByteReader pr(params);
          sp = unpack_params(pr);
          initial = unpack_state(a.bytes());
          if (threads > 0) omp_set_num_threads(threads);
        } catch (...) {
          agree(*comm, std::current_exception());
        }
        Simulation sim(initial, sp, comm);
        sims.erase(handle);
        sims.emplace(handle, std::move(sim));
        continue;
      }
      const auto it = sims.find(handle);
      if (it == sims.end()) {
        agree(*comm, std::make_exception_ptr(std::runtime_error(
                         "no engine " + std::to_string(handle) + " on this rank")));
        continue;
      }
      Simulation& sim = it->second;
      switch (op) {
        case Op::evaluate:
          sim.evaluate_forces();
          break;
        case Op::advance:
          sim.advance(a.get<std::uint64_t>());
          break;
        case Op::set_params:
          sim.set_params(unpack_params(a));
          break;
        case Op::state:
          sim.state();
          break;
        case Op::kinetic_energy:
          sim.kinetic_energy();
          break;
        case Op::rank_totals:
          sim.rank_totals();
          break;
        default:
          comm->abort("unknown call from the leader", 70);
      }
    } catch (const CallAbandoned&) {
      // some rank could not prepare the call: none ran it; wait for the next
    }
  }
}

void stop_simulation_service(Comm& comm) {
  if (comm.size() < 2 || comm.rank() != 0) return;
  BytePacker h;
  h.put(Op::stop);
  h.put(std::uint64_t{0});
  comm.broadcast(h.str(), 0);
}

}  // namespace chute::core
