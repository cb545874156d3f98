// The public Simulation (core/simulation.hpp) over its Impl (core/simulation_impl.hpp):
// construction, the calls a leader rank sends to its followers so every rank takes part,
// and the followers' service loop.
#include "core/simulation.hpp"

#include <omp.h>

#include <map>
#include <stdexcept>

#include "core/byte_pack.hpp"
#include "core/owned_sums.hpp"
#include "core/particle_records.hpp"
#include "core/simulation_impl.hpp"
#include "core/test_fault.hpp"

namespace chute::core {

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
  rank_totals,
  check_state,
  owned_sums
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
    s.compute_forces(/*setup=*/true, s.moved_past_half_skin(), untimed);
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
    // the last step's closing kick is given however the run ends, a throw included
    struct GiveClosingKick {
      Impl& s;
      ~GiveClosingKick() { s.integrator.give_closing_kick(s.p); }
    } at_end{s};
    for (std::uint64_t k = 0; k < steps; ++k) s.step_once();
  });
}

void Simulation::time_phases(bool on) {
  impl_->time_phases = on;
}

std::uint64_t Simulation::step_count() const {
  return impl_->step;
}
const SimulationParams& Simulation::params() const {
  return impl_->params;
}
void Simulation::set_params(const SimulationParams& params) {
  Impl& s = *impl_;
  lead_and_prepare(s, Op::set_params, pack_params(params), [&] {
    check_params(params);
    // a new skin changes the ghost width: the box must still fit the ranks
    if (s.distributed() && params.skin != s.params.skin) s.rank->set_skin(s.box, params.skin);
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
  m.stats.split_touching_pairs = m.n_own < m.p.size() ? m.lists.split_touching(m.n_own) : 0;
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
  // read before this call's own reductions, so that they are not counted in it
  const CommCounters c = s.comm->counters();
  std::vector<std::uint64_t> v{c.exchange_bytes, c.exchanges, c.gather_bytes, c.broadcast_bytes,
                               c.reductions,     s.n_own,     s.p.size() - s.n_own,
                               c.messages,       c.all_to_all, c.nanoseconds};
  RankTotals t;
  t.max_messages = c.messages;
  t.max_exchange_bytes = c.exchange_bytes;
  t.max_comm_nanoseconds = c.nanoseconds;
  if (s.role != Impl::Role::alone)
    collective(s, [&] {
      s.comm->sum(v);
      t.max_messages = s.comm->max(t.max_messages);
      t.max_exchange_bytes = s.comm->max(t.max_exchange_bytes);
      t.max_comm_nanoseconds = s.comm->max(t.max_comm_nanoseconds);
    });
  t.exchange_bytes = v[0];
  t.exchanges = v[1];
  t.gather_bytes = v[2];
  t.broadcast_bytes = v[3];
  t.reductions = v[4];
  t.owned = v[5];
  t.ghosts = v[6];
  t.messages = v[7];
  t.all_to_all = v[8];
  t.comm_nanoseconds = v[9];
  return t;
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

std::vector<ExactSum> Simulation::owned_sums(const std::string& name,
                                             const std::string& args) const {
  const Impl& s = *impl_;
  BytePacker call;
  call.put_bytes(name);
  call.put_bytes(args);
  OwnedSumsFn fn = nullptr;
  lead_and_prepare(s, Op::owned_sums, call.str(), [&] { fn = find_owned_sums(name); });
  return collective(s, [&] {
    std::vector<ExactSum> sums = fn(s.p, s.n_own, s.box, args);
    if (s.role == Impl::Role::alone) return sums;
    // a function must give every rank as many sums; a rank that got another count fails
    // (and the others with it) rather than adding mismatched vectors
    if (s.comm->max(sums.size()) != sums.size())
      throw std::logic_error("sums \"" + name + "\" gave " + std::to_string(sums.size()) +
                             " values here and more on another rank");
    std::vector<std::uint64_t> limbs;
    limbs.reserve(4 * sums.size());
    for (const ExactSum& x : sums)
      for (std::uint64_t l : x.limbs()) limbs.push_back(l);
    s.comm->sum(limbs);
    for (std::size_t k = 0; k < sums.size(); ++k)
      sums[k] = ExactSum::from_limb_sums(
          {limbs[4 * k], limbs[4 * k + 1], limbs[4 * k + 2], limbs[4 * k + 3]});
    return sums;
  });
}

double Simulation::kinetic_energy_exact() const {
  const std::vector<ExactSum> e = owned_sums(kKineticEnergySums);
  return e[0].value() + e[1].value();
}

std::size_t Simulation::particle_count() const {
  return impl_->total_particles;
}

std::optional<ParticleProblem> Simulation::first_unsound_particle() const {
  const Impl& s = *impl_;
  lead_and_prepare(s, Op::check_state, {}, [] {});
  const std::optional<ParticleProblem> own =
      core::first_unsound_particle(s.p, s.n_own, s.params.dt, s.params.wall_z);
  if (s.role == Impl::Role::alone) return own;
  return collective(s, [&]() -> std::optional<ParticleProblem> {
    // the smallest id with a problem is the largest complement; 0: none anywhere (an id
    // of 2^64 - 1, whose complement is 0 too, is never made)
    const std::uint64_t best = s.comm->max(own ? ~own->id : 0);
    if (best == 0) return std::nullopt;
    // a run about to stop: only now the text, from the rank that owns the particle
    const std::uint64_t id = ~best;
    const std::vector<std::string> texts =
        s.comm->gather(own && own->id == id ? own->what : std::string(), 0);
    ParticleProblem out{id, {}};
    for (const std::string& t : texts)
      if (!t.empty()) out.what = t;
    return out;
  });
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
        case Op::check_state:
          sim.first_unsound_particle();
          break;
        case Op::owned_sums: {
          const std::string name = a.bytes();
          sim.owned_sums(name, a.bytes());
          break;
        }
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
