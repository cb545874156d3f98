// core/pair_lists.hpp as a unit, on an agitated pile: the outer list holds every pair
// within the skin once, lower id first, with its r_i + r_j and damping; springs given by id
// in contact come back by id; the inner list is exactly the pairs within the inner skin; each
// particle's entries run in partner-id order; with ghosts last, the interior pairs come
// first; the movement checks and the inner skin's adaptation.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <set>
#include <utility>
#include <vector>

#include "core/contact_law.hpp"
#include "core/pair_lists.hpp"
#include "support/agitated_pile.hpp"

using namespace chute;
using namespace chute::core;

namespace {

const ContactCoefficients kCoef{2e5, 2e5 * 2.0 / 7.0, 0.5, 0.05, 0.0, 5e-5};

// Every pair (by ids, lower first) closer than r_i + r_j + skin, by brute force; pairs of
// two frozen particles are never listed.
std::set<std::pair<std::uint64_t, std::uint64_t>> within(const Particles& p, const Box& box,
                                                         double skin) {
  std::set<std::pair<std::uint64_t, std::uint64_t>> out;
  const PeriodicSeparation sep(box);
  for (std::size_t a = 0; a < p.size(); ++a)
    for (std::size_t b = a + 1; b < p.size(); ++b) {
      if (p.frozen[a] && p.frozen[b]) continue;
      double d[3];
      const double reach = p.radius[a] + p.radius[b] + skin;
      if (sep(p.position[a], p.position[b], d) < reach * reach)
        out.insert(std::minmax(p.id[a], p.id[b]));
    }
  return out;
}

std::set<std::pair<std::uint64_t, std::uint64_t>> listed(PairLists& lists, const Particles& p) {
  std::set<std::pair<std::uint64_t, std::uint64_t>> out;
  const PairList view = lists.pair_view();
  for (std::size_t k = 0; k < view.size; ++k) {
    const PairRecord& pr = view.pairs[k];
    CHECK(p.id[pr.i] < p.id[pr.j]);  // the canonical orientation
    CHECK(pr.radsum == p.radius[pr.i] + p.radius[pr.j]);
    const double m_eff = effective_mass(p.mass[pr.i], p.mass[pr.j], p.frozen[pr.i], p.frozen[pr.j]);
    CHECK(pr.eta_n == kCoef.damping_factor * std::sqrt(m_eff * kCoef.k_n));
    CHECK(out.insert({p.id[pr.i], p.id[pr.j]}).second);  // once
  }
  return out;
}

}  // namespace

TEST_CASE("the outer and inner lists hold exactly the pairs within their skins",
          "[core][pair_lists]") {
  const State s = test::agitated_pile();
  const Particles& p = s.particles;
  PairLists lists;
  lists.prepare_inner_skin(0.3);
  CHECK(lists.inner_skin() == Approx(0.3 / 16));
  lists.build_outer(p, p.size(), s.box, 0.3, {}, {}, kCoef, false, 0);
  CHECK(listed(lists, p) == within(p, s.box, lists.inner_skin()));
  // a thicker inner skin picks more of the outer list (every pair within it)
  lists.adapt_inner_skin(10, 0.3);
  lists.adapt_inner_skin(10, 0.3);
  lists.build_inner(p, p.size(), s.box, false, 10);
  CHECK(lists.inner_skin() == Approx(1.96 * 0.3 / 16));
  CHECK(listed(lists, p) == within(p, s.box, lists.inner_skin()));
  CHECK(lists.interior() == lists.size());  // no ghosts
  CHECK(lists.size() < within(p, s.box, 0.3).size());
}

TEST_CASE("springs given by id come back by id, and only touching pairs keep one",
          "[core][pair_lists]") {
  const State s = test::agitated_pile();
  const Particles& p = s.particles;
  // a spring on every third pair in contact, keyed by ids
  std::vector<PairHistory> given;
  const PeriodicSeparation sep(s.box);
  for (std::size_t a = 0; a < p.size(); ++a)
    for (std::size_t b = a + 1; b < p.size(); ++b) {
      double d[3];
      const double reach = p.radius[a] + p.radius[b];
      if ((p.frozen[a] && p.frozen[b]) || !(sep(p.position[a], p.position[b], d) < reach * reach))
        continue;
      const auto [lo, hi] = std::minmax(p.id[a], p.id[b]);
      if ((lo + hi) % 3 == 0) given.push_back({lo, hi, Vec3(1e-3 * lo, -2e-3, 3e-3 * hi)});
    }
  REQUIRE(given.size() > 10);
  std::sort(given.begin(), given.end(), id_pair_less);
  PairLists lists;
  lists.prepare_inner_skin(0.3);
  lists.build_outer(p, p.size(), s.box, 0.3, {}, given, kCoef, false, 0);
  std::vector<PairHistory> back;
  lists.collect_springs(p, p.size(), back);
  REQUIRE(back.size() == given.size());
  for (std::size_t k = 0; k < back.size(); ++k) {
    CHECK(back[k].id_a == given[k].id_a);
    CHECK(back[k].id_b == given[k].id_b);
    CHECK(back[k].displacement == given[k].displacement);
  }
}

TEST_CASE("each particle's gather entries run in partner-id order", "[core][pair_lists]") {
  const State s = test::agitated_pile();
  const Particles& p = s.particles;
  PairLists lists;
  lists.prepare_inner_skin(0.3);
  lists.build_outer(p, p.size(), s.box, 0.3, {}, {}, kCoef, false, 0);
  const PairLists::GatherView g = lists.gather_view();
  const PairList view = lists.pair_view();
  std::size_t entries = 0;
  for (std::size_t k = 0; k < p.size(); ++k) {
    std::uint64_t last = 0;
    for (std::uint32_t q = g.start[k]; q < g.start[k + 1]; ++q, ++entries) {
      const PairRecord& pr = view.pairs[g.entries[q].slot];
      const std::uint32_t partner = g.entries[q].is_j ? pr.i : pr.j;
      CHECK((g.entries[q].is_j ? pr.j : pr.i) == k);
      CHECK(p.id[partner] > last);
      last = p.id[partner];
    }
    CHECK(lists.entries_of(k) == g.start[k + 1] - g.start[k]);
  }
  CHECK(entries == 2 * lists.size());  // each pair once on each side
}

TEST_CASE("with ghosts last the pairs of two owned particles come first",
          "[core][pair_lists]") {
  const State s = test::agitated_pile();
  const Particles& p = s.particles;
  // the last quarter of the particles play ghosts
  const std::size_t owned = 3 * p.size() / 4;
  PairLists lists;
  lists.prepare_inner_skin(0.3);
  lists.build_outer(p, owned, s.box, 0.3, {}, {}, kCoef, true, 0);
  const PairList view = lists.pair_view();
  REQUIRE(view.interior > 0);
  REQUIRE(view.interior < view.size);
  for (std::size_t k = 0; k < view.size; ++k) {
    const bool interior = view.pairs[k].i < owned && view.pairs[k].j < owned;
    CHECK(interior == (k < view.interior));
  }
  std::size_t touching_split = 0;
  for (std::size_t k = view.interior; k < view.size; ++k) touching_split += view.touching[k];
  CHECK(lists.split_touching(owned) == touching_split);
}

TEST_CASE("the movement checks and the inner skin's adaptation", "[core][pair_lists]") {
  State s = test::agitated_pile();
  Particles& p = s.particles;
  PairLists lists;
  CHECK_FALSE(lists.moved_past_half_skin(p, p.size(), s.box));  // no list yet
  CHECK(lists.built_at() == nullptr);
  lists.prepare_inner_skin(0.32);
  lists.build_outer(p, p.size(), s.box, 0.32, {}, {}, kCoef, false, 100);
  const double inner = lists.inner_skin();  // 0.02
  CHECK(lists.built_at() != nullptr);
  p.position[5].z() += 0.49 * inner;
  CHECK_FALSE(lists.moved_past_half_skin(p, p.size(), s.box));
  p.position[5].z() += 0.02 * inner;
  CHECK(lists.moved_past_half_skin(p, p.size(), s.box));
  CHECK_FALSE(lists.moved_past_outer(p, p.size(), s.box));
  p.position[5].z() += 0.5 * (0.32 - inner);  // beyond (outer - inner) / 2
  CHECK(lists.moved_past_outer(p, p.size(), s.box));
  // rebuilt after 20 steps: thicker; after 300: thinner, never beyond the outer skin
  lists.adapt_inner_skin(120, 0.32);
  CHECK(lists.inner_skin() == Approx(1.4 * inner));
  lists.build_inner(p, p.size(), s.box, false, 120);
  lists.adapt_inner_skin(420, 0.32);
  CHECK(lists.inner_skin() == Approx(inner));
  for (int k = 0; k < 20; ++k) lists.adapt_inner_skin(lists.last_build_step() + 1, 0.32);
  CHECK(lists.inner_skin() <= 0.32);
  CHECK(lists.inner_skin() == Approx(0.32));
  // under a ceiling (the engine's while it still grows the outer skin): never above it,
  // and a thicker skin is brought down to it at once
  lists.adapt_inner_skin(lists.last_build_step() + 1, 0.16);
  CHECK(lists.inner_skin() == Approx(0.16));
  for (int k = 0; k < 20; ++k) lists.adapt_inner_skin(lists.last_build_step() + 1, 0.16);
  CHECK(lists.inner_skin() == Approx(0.16));
}
