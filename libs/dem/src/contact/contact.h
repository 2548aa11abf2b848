// The vocabulary shared by every contact law: geometry computed once per contact by the force
// loop (particle-particle or particle-wall alike), per-pair coefficients resolved at setup,
// per-contact state, and the law's output. Laws never know what the other body is.
#ifndef BLENDSIM_DEM_SRC_CONTACT_CONTACT_H_
#define BLENDSIM_DEM_SRC_CONTACT_CONTACT_H_

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <vector>

#include "blendsim/dem/vec3.h"
#include "contact/numbers.h"

namespace blendsim::dem::internal {

// The contact's geometry for one contact (N = ScalarNumbers: ContactGeometry) or one per lane
// (numbers.h).
template <typename N>
struct ContactGeometryOf {
  using Real = typename N::Real;
  using Vec = typename N::Vec;
  Vec normal = {};                     // unit, from the other body towards particle i
  Real overlap = {};                   // [m]: r_i + r_j - distance (sphere-wall: r_i - distance)
  Vec relative_velocity = {};          // v_i - v_other at the contact point [m/s]
  Vec relative_angular_velocity = {};  // w_i - w_other [rad/s]
  Real effective_radius = {};          // R* = r_i r_j / (r_i + r_j); sphere-wall: r_i [m]
  Real effective_mass = {};            // m* [kg]; 0 when both bodies are immovable
  Real rolling_inverse_inertia = {};   // 1/I_i + 1/I_other [1/(kg m^2)]
  // a_other / I_other - a_i / I_i [1/(kg m)] (branch lengths a, 1/I = 0 for a wall or a fixed
  // particle): this contact's tangential force F_t turns the bodies' relative angular velocity
  // at d(w_i - w_other)/dt = roll_coupling (n x F_t) besides the rolling torque.
  Real roll_coupling = {};
  Real dt = {};  // time step [s]
};
using ContactGeometry = ContactGeometryOf<ScalarNumbers>;

// Number of ContactCoefficients::law slots; a law that needs more raises it.
inline constexpr int kLawSlots = 4;

// Per ordered material pair; derived from ResolvedInteraction at setup
// (SetUpContactCoefficients, registry.h), never checked later. The fields up to `model` are the
// Hertz family's (material moduli, restitution damping) and the friction every law reads.
struct ContactCoefficients {
  double youngs = 0.0;          // E* [Pa]
  double shear = 0.0;           // G* [Pa]
  double damping = 0.0;         // -2 sqrt(5/6) beta >= 0 (EDEM / LIGGGHTS form)
  double friction = 0.0;        // mu_s
  double rolling = 0.0;         // mu_r
  double surface_energy = 0.0;  // gamma [J/m^2]
  // sqrt(S_t / S_n) = sqrt(4 G* / E*): tangential damping = normal damping times this.
  double tangential_damping_ratio = 0.0;
  int model = 0;  // registry index
  // Which normal force caps friction (SimulationOptions::coulomb_cap), the same in every pair:
  // the Coulomb load is F_load - coulomb_damping c_n v_n, clamped at 0, so 1 = the total normal
  // force (elastic + damping), 0 = the elastic force alone. After `model`: the checkpoint
  // fingerprint hashes the fields before it, as before the option existed.
  double coulomb_damping = 1.0;
  // The law's own coefficients, slots named by the law: its declared parameters (each
  // LawParameter::slot) and what its SetUp derives from them. After `coulomb_damping`, and
  // fingerprinted only for laws with parameters there, so that the fingerprints of
  // hertz_mindlin and hertz_mindlin_jkr runs are as before these slots existed.
  double law[kLawSlots] = {};
};

// ---- What a law declares about itself (registry.h lists the members) ----

// How an unlike pair without an explicit entry gets a parameter from the two self values.
enum class MixingRule {
  kArithmeticMean,  // (x_a + x_b) / 2
  kGeometricMean,   // sqrt(x_a x_b)
  kHarmonicMean,    // 2 x_a x_b / (x_a + x_b): two springs in series (each body's share)
};

// LawParameter::slot of the pair's surface energy: InteractionParams::surface_energy_j_m2 and
// ContactCoefficients::surface_energy, the field that JKR specs used before law parameters;
// its default (the materials' values) and mixing (geometric mean) are that field's.
inline constexpr int kSurfaceEnergySlot = -1;

// One parameter of a law, given in InteractionParams::parameters (the spec's
// PairParams.parameters) under `name`, validated by MaterialTable::Create against this.
struct LawParameter {
  const char* name = "";  // the key, with its unit: "normal_stiffness_n_m"
  const char* unit = "";  // "N/m"; "-" for a ratio
  // Allowed range: min < x <= max (min_inclusive: min <= x); max may be +inf.
  double min = 0.0;
  bool min_inclusive = false;
  double max = 0.0;
  bool required = false;       // else default_value when a pair does not give it
  double default_value = 0.0;  // when not required
  MixingRule mixing = MixingRule::kArithmeticMean;
  int slot = 0;  // ContactCoefficients::law index, or kSurfaceEnergySlot
};

// What else a law declares besides its parameters.
struct LawTraits {
  uint32_t history = 0;   // the ContactState fields it keeps (kHistory...)
  bool cohesive = false;  // it may act in tension (InteractionRange > 0)
  // A cohesive law that equals another one at zero cohesion names it: an unlike pair without an
  // entry whose two self laws are this one and that one gets this one (cohesion is never
  // silently dropped); other unlike self laws are refused.
  const char* cohesion_free_form = nullptr;
};

// The smallest particle of one material of a pair, for the automatic time step.
struct SmallestSphere {
  double radius = 0.0;         // [m]; +inf: the material has none (and there is no hint)
  double density = 0.0;        // [kg/m^3]
  double shear_modulus = 0.0;  // [Pa]
  double poisson_ratio = 0.0;  // [-]
  double Mass() const { return density * 4.0 / 3.0 * M_PI * radius * radius * radius; }
};

// Per-contact history; every field is owned by one sub-model. Zero-initialised = no contact.
struct ContactState {
  Vec3 tangential_spring;      // Mindlin tangential displacement [m], in the tangent plane
  float contact_radius = 0.f;  // JKR contact radius a [m] (Newton warm start)
  uint32_t flags = 0;          // kInContact: the contact was active at the last evaluation

  static constexpr uint32_t kInContact = 1u;
  bool active() const { return (flags & kInContact) != 0; }

  // The history fields, for a law's kHistory (which of them it keeps; registry.h).
  static constexpr uint32_t kHistoryTangentialSpring = 1u << 0;
  static constexpr uint32_t kHistoryContactRadius = 1u << 1;
  // Bytes of history that the fields `history` name take per contact.
  static constexpr int HistoryBytes(uint32_t history) {
    return ((history & kHistoryTangentialSpring) ? int{sizeof(Vec3)} : 0) +
           ((history & kHistoryContactRadius) ? int{sizeof(float)} : 0);
  }
};

// A law's output for one contact (N = ScalarNumbers: ContactForces) or one per lane.
template <typename N>
struct ContactForcesOf {
  typename N::Real normal_force = {};     // along the normal, > 0 repulsive [N]
  typename N::Vec tangential_force = {};  // on particle i [N]
  typename N::Vec rolling_torque = {};    // on particle i [N m]; the other body gets the opposite
};
using ContactForces = ContactForcesOf<ScalarNumbers>;

// Touching particle pairs of one force-loop batch, structure of arrays, for laws with a
// vectorised kernel (`static void EvaluateBatch(ContactBatch&)`): the force loop fills the
// inputs of contacts [0, n) that the law reads (the geometry and spring always, the rest as
// the law's GatherBatchCoefficients and kTraits say), the kernel writes the outputs and the new
// history. Field f of contact c is at data[f * cap + c].
struct ContactBatch {
  enum In : int {
    kDx,
    kDy,
    kDz,  // x_i - x_j
    kRi,
    kRj,  // radii
    kDvx,
    kDvy,
    kDvz,  // v_i - v_j
    kWix,
    kWiy,
    kWiz,  // w_i
    kWjx,
    kWjy,
    kWjz,          // w_j
    kInvMass,      // 1/m_i + 1/m_j
    kInvInertiaI,  // 1/I_i
    kInvInertiaJ,  // 1/I_j
    kSx,
    kSy,
    kSz,  // tangential spring (history)
    kYoungs,
    kShear,
    kDamping,
    kFriction,
    kRolling,
    kTangentialDamping,                 // when !uniform (kYoungs...: the Hertz family's)
    kSurfaceEnergy,                     // gamma, when !uniform (JKR)
    kLaw,                               // ContactCoefficients::law[s] at kLaw + s, when !uniform
    kContactRadius = kLaw + kLawSlots,  // history: JKR contact radius a [m] (the float widened)
    kActive,  // cohesive laws: 1 where the contact was active at the last evaluation, else 0
    kNumIn
  };
  enum Out : int {
    kFx = kNumIn,
    kFy,
    kFz,  // force on i
    kTix,
    kTiy,
    kTiz,  // torque on i
    kTjx,
    kTjy,
    kTjz,  // torque on j
    kNsx,
    kNsy,
    kNsz,               // new tangential spring
    kNewContactRadius,  // new JKR contact radius a [m] (stored as a float)
    kOk,                // 1: in contact (flags |= kInContact), 0: not (state cleared)
    kNumFields
  };
  std::size_t cap = 0, n = 0;
  std::vector<double> data;
  bool uniform = true;  // every pair has `coefficients` (else per-contact inputs)
  ContactCoefficients coefficients;
  double dt = 0.0;
  // The field of ContactCoefficients::law[slot].
  static constexpr int LawField(int slot) { return kLaw + slot; }
  double* operator[](int field) { return data.data() + field * cap; }
  // The fields' stride is a whole number of vectors of 8 (EvaluateBatch), and an odd number of
  // 64-byte lines: a stride of 512 doubles put all the fields of a contact in one set of the
  // 8-way L1 cache, and the force loop of the thread that got it (vb_mono_50k, 2 threads) ran
  // at half speed.
  void Reserve(std::size_t count) {
    if (count <= cap) return;
    cap = (count + count / 2 + 16 + 7) / 8 * 8;
    if (cap / 8 % 2 == 0) cap += 8;
    data.assign(kNumFields * cap, 0.0);
  }
};

// ---- Sub-models shared by the laws, written once over the number policy N (numbers.h) ----
// The scalar laws call the ScalarNumbers instantiations (the overloads after these), the batch
// kernel its lanes'; branches are selects, so every instantiation gives the same bits.
namespace law {

// Keeps the tangential spring in the current tangent plane: removes its normal component and
// restores its length (the contact frame rotates with the bodies; LIGGGHTS/EDEM convention).
// A zero spring stays as it is; one along the normal becomes its (zero) projection.
template <typename N>
inline typename N::Vec RotateIntoTangentPlane(const typename N::Vec& spring,
                                              const typename N::Vec& normal) {
  using Real = typename N::Real;
  const Real zero = N::Splat(0.0), one = N::Splat(1.0);
  const Real before = Norm2(spring);
  const typename N::Vec projected = spring - Dot(spring, normal) * normal;
  const Real after = Norm2(projected);
  const auto rescale = after > zero;
  const typename N::Vec kept = N::Sqrt(before / (rescale ? after : one)) * projected;
  return Select(before != zero, Select(rescale, kept, projected), spring);
}

// The load that caps friction, |F_t| <= mu_s CoulombLoad: `load` (elastic Hertz force, JKR:
// the Thornton-Yin load) minus coulomb_damping times the normal damping force c_n v_n, clamped
// at 0: coulomb_damping = 1 is the total normal force, 0 the elastic one (docs/dem.md "Which
// normal force caps friction").
template <typename N>
inline typename N::Real CoulombLoad(const typename N::Real& coulomb_damping,
                                    const typename N::Real& load, const typename N::Real& cn,
                                    const typename N::Real& vn) {
  const typename N::Real zero = N::Splat(0.0);
  const typename N::Real total = load - coulomb_damping * (cn * vn);
  return total < zero ? zero : total;  // std::max(total, 0)
}

// Mindlin no-slip tangential force with incremental displacement and a Coulomb cap:
//   xi += v_t dt;  F_t = -k_t xi - c_t v_t;  |F_t| <= limit, and on sliding xi = -F_t / k_t
// (xi = 0 when k_t = 0). k_t = S_t (tangential stiffness), c_t viscous (Hertz-Mindlin:
// 2 sqrt(5/6) |beta| sqrt(S_t m*)). `spring` is xi, rotated into the tangent plane first.
template <typename N>
inline typename N::Vec MindlinTangentialForce(const ContactGeometryOf<N>& g,
                                              const typename N::Real& stiffness,
                                              const typename N::Real& ct,
                                              const typename N::Real& limit,
                                              typename N::Vec& spring) {
  using Real = typename N::Real;
  using Vec = typename N::Vec;
  const Real zero = N::Splat(0.0), one = N::Splat(1.0);
  const Vec rotated = RotateIntoTangentPlane<N>(spring, g.normal);
  const Vec vt = g.relative_velocity - Dot(g.relative_velocity, g.normal) * g.normal;
  const Vec stuck_spring = rotated + g.dt * vt;
  const Vec trial = (-stiffness) * stuck_spring - ct * vt;
  const Real f2 = Norm2(trial);
  const auto slide = f2 > limit * limit;
  const Vec capped = (limit / N::Sqrt(f2 > zero ? f2 : one)) * trial;
  const auto stiff = stiffness > zero;
  const Vec slid_spring =
      Select(stiff, (-1.0 / (stiff ? stiffness : one)) * capped, Vec{zero, zero, zero});
  spring = Select(slide, slid_spring, stuck_spring);
  return Select(slide, capped, trial);
}

// Constant directional rolling torque (EDEM "type A" / LIGGGHTS CDT) with a static branch:
//   rolling: T = -mu_r F_load R* w_r / |w_r|, w_r = tangential part of w_i - w_other (spin
//   excluded); 0 while w_r = 0, and 0 when mu_r = 0 or F_load <= 0;
//   held: T = the torque that stops w_r within one step against this contact's own tangential
//   torque, T_hold = -(w_r / dt + roll_coupling (n x F_t)) / (1/I_i + 1/I_other), whenever
//   |T_hold| <= mu_r F_load R* (rolling resistance holds like static friction).
// The tangential term is what keeps a resting sphere at rest: with T_hold = -w_r / (dt (1/I_i +
// 1/I_other)) alone, each step's torque cancels the last step's w_r and the tangential force's
// torque rebuilds it, a steady roll at w R = 2.5 g sin(theta) dt on an incline.
template <typename N>
inline typename N::Vec ConstantDirectionalRollingTorque(const ContactGeometryOf<N>& g,
                                                        const typename N::Real& mu_r,
                                                        const typename N::Real& load,
                                                        const typename N::Vec& tangential_force) {
  using Real = typename N::Real;
  using Vec = typename N::Vec;
  const Real zero = N::Splat(0.0), one = N::Splat(1.0);
  const Vec& w = g.relative_angular_velocity;
  const Vec wr = w - Dot(w, g.normal) * g.normal;
  const Real wr2 = Norm2(wr);
  const Real magnitude = mu_r * load * g.effective_radius;
  const Real rii = g.rolling_inverse_inertia;
  const Vec drive = wr + (g.dt * g.roll_coupling) * Cross(g.normal, tangential_force);
  const Real reverse = magnitude * g.dt * rii;  // the |drive| that the cap stops in a step
  const auto no_roll = (mu_r == zero) || (load <= zero);
  const auto hold = (rii > zero) && (Norm2(drive) <= reverse * reverse);
  const Real k_hold = -1.0 / (g.dt * (rii > zero ? rii : one));
  const Real k_roll = -magnitude / N::Sqrt(wr2 > zero ? wr2 : one);
  const Vec torque = (hold ? k_hold : k_roll) * Select(hold, drive, wr);
  return Select(no_roll || (!hold && wr2 == zero), Vec{zero, zero, zero}, torque);
}

}  // namespace law

// The scalar laws' forms of the sub-models.
inline void RotateIntoTangentPlane(ContactState& state, const Vec3& normal) {
  state.tangential_spring =
      law::RotateIntoTangentPlane<ScalarNumbers>(state.tangential_spring, normal);
}
inline double CoulombLoad(const ContactCoefficients& c, double load, double cn, double vn) {
  return law::CoulombLoad<ScalarNumbers>(c.coulomb_damping, load, cn, vn);
}
inline Vec3 MindlinTangentialForce(const ContactGeometry& g, double stiffness, double ct,
                                   double limit, ContactState& state) {
  return law::MindlinTangentialForce<ScalarNumbers>(g, stiffness, ct, limit,
                                                    state.tangential_spring);
}
inline Vec3 ConstantDirectionalRollingTorque(const ContactGeometry& g, double mu_r, double load,
                                             const Vec3& tangential_force) {
  return law::ConstantDirectionalRollingTorque<ScalarNumbers>(g, mu_r, load, tangential_force);
}

}  // namespace blendsim::dem::internal

#endif  // BLENDSIM_DEM_SRC_CONTACT_CONTACT_H_
