#include "physical_state.h"

#include <algorithm>
#include <numeric>

#include "simulation_impl.h"

namespace blendsim::dem {

class SimulationInternals {
 public:
  static const Simulation::Impl& Of(const Simulation& s) { return *s.impl_; }
};

namespace internal {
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
  m.backend->ExportHistory(s.pair_history, s.wall_history);
  for (int w = 0; w < simulation.num_walls(); ++w) {
    s.wall_pose.push_back(simulation.wall_pose(w));
    s.wall_load.push_back(simulation.wall_load(w));
  }
  return s;
}

}  // namespace internal
}  // namespace blendsim::dem
