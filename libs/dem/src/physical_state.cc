#include "physical_state.h"

#include <algorithm>
#include <cstring>
#include <numeric>
#include <tuple>

#include "simulation_impl.h"

namespace blendsim::dem {

class SimulationInternals {
 public:
  static const Simulation::Impl& Of(const Simulation& s) { return *s.impl_; }
};

namespace internal {
namespace {

bool Empty(const ContactState& s) {
  static constexpr ContactState kEmpty{};
  return std::memcmp(&s, &kEmpty, sizeof s) == 0;
}

}  // namespace

PhysicalState CapturePhysicalState(const Simulation& simulation) {
  const ParticleStore& p = simulation.particles();  // brings the store up to date
  const Simulation::Impl& m = SimulationInternals::Of(simulation);
  PhysicalState s;
  s.step = simulation.step_count();
  s.time_s = simulation.time_s();
  const std::size_t n = p.size();
  std::vector<uint32_t> by_id(n);
  std::iota(by_id.begin(), by_id.end(), 0u);
  std::sort(by_id.begin(), by_id.end(),
            [&](uint32_t a, uint32_t b) { return p.id()[a] < p.id()[b]; });
  for (const uint32_t i : by_id) {
    s.id.push_back(p.id()[i]);
    s.position_m.push_back(p.position(i));
    s.velocity_m_s.push_back(p.velocity(i));
    s.angular_velocity_rad_s.push_back(p.angular_velocity(i));
    s.force_n.push_back({p.fx()[i], p.fy()[i], p.fz()[i]});
    s.torque_n_m.push_back({p.tx()[i], p.ty()[i], p.tz()[i]});
    s.radius_m.push_back(p.radius()[i]);
    s.inv_mass_1_kg.push_back(p.inv_mass()[i]);
    s.inv_inertia_1_kg_m2.push_back(p.inv_inertia()[i]);
    s.material.push_back(p.material()[i]);
  }
  const auto id = p.id();
  for (std::size_t i = 0; i + 1 < m.lists.nbr_offsets.size(); ++i) {
    for (uint32_t k = m.lists.nbr_offsets[i]; k < m.lists.nbr_offsets[i + 1]; ++k) {
      ContactState state = m.lists.nbr_state[k];
      if (Empty(state)) continue;
      uint64_t a = id[i], b = id[m.lists.nbr[k]];
      if (a > b) {  // the spring of b relative to a is the opposite one (exact)
        std::swap(a, b);
        state.tangential_spring = -state.tangential_spring;
      }
      s.pair_history.push_back({.id_a = a, .id_b = b, .state = state});
    }
  }
  std::sort(s.pair_history.begin(), s.pair_history.end(),
            [](const PairHistory& x, const PairHistory& y) {
              return std::tie(x.id_a, x.id_b) < std::tie(y.id_a, y.id_b);
            });
  for (std::size_t i = 0; i + 1 < m.lists.wall_offsets.size(); ++i) {
    for (uint32_t k = m.lists.wall_offsets[i]; k < m.lists.wall_offsets[i + 1]; ++k) {
      if (Empty(m.lists.wall_state[k])) continue;
      s.wall_history.push_back({.id = id[i],
                                .wall = m.lists.wall_cand[k].wall,
                                .feature = m.lists.wall_cand[k].feature,
                                .state = m.lists.wall_state[k]});
    }
  }
  std::sort(s.wall_history.begin(), s.wall_history.end(),
            [](const WallHistory& x, const WallHistory& y) {
              return std::tie(x.id, x.wall, x.feature) < std::tie(y.id, y.wall, y.feature);
            });
  for (int w = 0; w < simulation.num_walls(); ++w) {
    s.wall_pose.push_back(simulation.wall_pose(w));
    s.wall_load.push_back(simulation.wall_load(w));
  }
  return s;
}

}  // namespace internal
}  // namespace blendsim::dem
