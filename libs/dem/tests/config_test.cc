// Simulation::Create validation (field paths), the automatic time step and its warning,
// wall motion, insertion and removal.
#include <cmath>

#include "blendsim/dem/simulation.h"
#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "test_util.h"

namespace blendsim::dem {
namespace {

using ::testing::HasSubstr;
using testing::MakeMaterial;
using testing::Sphere;

SimulationConfig Base() {
  auto c = testing::OneMaterialConfig(MakeMaterial(2.5e7, 0.25, 1500, 0.3, 0.4), 0.0);
  c.options.time_step_s.reset();
  c.particles = {Sphere({0, 0, 0.01}, {}, 1e-3)};
  return c;
}

TEST(SimulationConfig, InvalidFieldsAreNamed) {
  SimulationConfig c = Base();
  c.particles.push_back(Sphere({0, 0, 0}, {}, -1e-3));
  c.particles[1].material = 3;
  c.walls.push_back(testing::Plane({0, 0, 0}, {0, 0, 0}, 2));
  c.options.time_step_s = -1;
  c.options.rayleigh_fraction = 2;
  c.options.num_chunks = 5000;
  auto s = Simulation::Create(c);
  ASSERT_FALSE(s.ok());
  const std::string msg(s.status().message());
  EXPECT_THAT(msg, HasSubstr("walls[0].material must be in [0, 0], got 2"));
  EXPECT_THAT(msg, HasSubstr("walls[0].plane.normal must be non-zero"));
  EXPECT_THAT(msg, HasSubstr("options.time_step_s must be > 0, got -1"));
  EXPECT_THAT(msg, HasSubstr("options.rayleigh_fraction must be in (0, 1], got 2"));
  EXPECT_THAT(msg, HasSubstr("options.num_chunks must be in [0, 4096], got 5000"));
  c.walls.clear();
  c.options = SimulationOptions{};
  auto p = Simulation::Create(c);
  ASSERT_FALSE(p.ok());
  EXPECT_THAT(p.status().message(), HasSubstr("particles[1].radius_m must be > 0, got -0.001"));
  EXPECT_THAT(p.status().message(), HasSubstr("particles[1].material must be in [0, 0], got 3"));
}

TEST(SimulationConfig, MaterialErrorsKeepTheirPaths) {
  SimulationConfig c = Base();
  c.materials.materials[0].shear_modulus_pa = -3;
  auto s = Simulation::Create(c);
  ASSERT_FALSE(s.ok());
  EXPECT_THAT(s.status().message(), HasSubstr("materials[0].shear_modulus_pa must be > 0, got -3"));
}

TEST(SimulationConfig, AutomaticTimeStepIsFractionOfRayleighTime) {
  auto s = testing::MustCreate(Base());
  // t_R = pi R sqrt(rho / G) / (0.1631 nu + 0.8766), G = E / (2 (1 + nu)) = 1e7.
  const double tr = M_PI * 1e-3 * std::sqrt(1500 / 1e7) / (0.1631 * 0.25 + 0.8766);
  EXPECT_NEAR(s->time_step_s(), 0.2 * tr, 1e-18);
  EXPECT_TRUE(s->warnings().empty()) << s->warnings()[0];
}

TEST(SimulationConfig, WarnsWhenContactIsResolvedInFewerThanTenSteps) {
  SimulationConfig c = Base();
  c.options.time_step_s = 2e-5;  // the 1 m/s Hertz contact of 1 mm spheres lasts ~1.2e-4 s
  auto s = testing::MustCreate(c);
  ASSERT_EQ(s->warnings().size(), 1u);
  EXPECT_THAT(s->warnings()[0], HasSubstr("(< 10); reduce options.time_step_s"));
}

TEST(SimulationConfig, EmptyStartNeedsRadiusHint) {
  SimulationConfig c = Base();
  c.particles.clear();
  EXPECT_FALSE(Simulation::Create(c).ok());
  c.options.min_radius_hint_m = 1e-3;
  auto s = testing::MustCreate(c);
  ASSERT_NE(s, nullptr);
  auto ids = s->AddParticles(
      std::vector<ParticleInit>{Sphere({0, 0, 0}, {}, 1e-3), Sphere({0.01, 0, 0}, {}, 1e-3)});
  ASSERT_TRUE(ids.ok());
  EXPECT_EQ(*ids, (std::vector<uint64_t>{0, 1}));
  auto bad = s->AddParticles(std::vector<ParticleInit>{Sphere({0, 0, 0}, {}, 0)});
  EXPECT_THAT(bad.status().message(), HasSubstr("particles[0].radius_m must be > 0"));
  s->Step(10);
  EXPECT_EQ(s->particle_steps(), 20);
  const uint64_t remove[] = {0};
  EXPECT_EQ(s->RemoveParticles(remove), 1u);
  ASSERT_EQ(s->particles().size(), 1u);
  EXPECT_EQ(s->particles().id()[0], 1u);
}

TEST(WallMotion, RotationRampAndRuntimeChangeFollowTheProfile) {
  SimulationConfig c = Base();
  WallSpec w = testing::Plane({0, 0, -1}, {0, 0, 1});
  w.motion.axis_direction = {0, 0, 1};
  w.motion.speed_rpm = 60;  // 2 pi rad/s
  w.motion.start_time_s = 0.001;
  w.motion.ramp_s = 0.002;
  c.walls.push_back(w);
  c.options.time_step_s = 1e-5;
  auto s = testing::MustCreate(c);
  s->Step(500);  // t = 5 ms: angle = w (T/2 + (t - t0 - T)) = 2 pi (1e-3 + 2e-3)
  WallPose p = s->wall_pose(0);
  EXPECT_NEAR(std::atan2(p.rotation[1][0], p.rotation[0][0]), 2 * M_PI * 3e-3, 1e-12);
  EXPECT_NEAR(p.angular_velocity_rad_s.z, 2 * M_PI, 1e-12);
  WallMotion stop;
  ASSERT_TRUE(s->SetWallMotion(0, stop).ok());
  s->Step(100);
  p = s->wall_pose(0);
  EXPECT_NEAR(std::atan2(p.rotation[1][0], p.rotation[0][0]), 2 * M_PI * 3e-3, 1e-12);
  EXPECT_EQ(p.angular_velocity_rad_s.z, 0.0);
  WallMotion bad;
  bad.speed_rpm = 10;
  bad.axis_direction = {0, 0, 0};
  EXPECT_THAT(std::string(s->SetWallMotion(0, bad).message()),
              HasSubstr("walls[0].motion.axis_direction must be non-zero"));
}

}  // namespace
}  // namespace blendsim::dem
