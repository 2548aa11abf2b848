// The force pass (force_pass.h lists its steps). CpuBackend::ForcePass runs the
// chunks on the threads and calls the steps; each step is a function of the pass's view and
// the thread's scratch, inlined into the one instantiation per contact law.
#include "force_pass.h"

#include <omp.h>

#include <algorithm>
#include <span>
#include <utility>

#include "absl/container/inlined_vector.h"
#include "contact/particle_pair.h"
#include "contact/registry.h"
#include "cpu_backend.h"
#include "store_access.h"

namespace blendsim::dem {

using internal::ContactBatch;
using internal::ContactCoefficients;
using internal::ContactForces;
using internal::ContactGeometry;
using internal::ContactState;
using internal::ForceRow;
using internal::PairBatch;
using internal::ParticleRow;
using internal::ScalarNumbers;
using internal::WallCandidate;
using internal::WallHit;
using internal::WallRuntime;

namespace {

// What a force pass reads and writes, as plain pointers (each thread holds a copy).
struct ForcePassView {
  std::size_t n = 0;                      // particles; ghost rows follow in `forces`
  const ParticleRow* rows = nullptr;      // n packed rows
  ForceRow* forces = nullptr;             // n particle rows, then the ghost rows
  const int32_t* material = nullptr;      // per particle
  const uint32_t* nbr_offsets = nullptr;  // pair list (each pair under its smaller index)
  const uint32_t* nbr = nullptr;
  const uint32_t* nbr_row = nullptr;       // the force row of each candidate's neighbour
  ContactState* nbr_state = nullptr;       // history per candidate
  uint8_t* nbr_active = nullptr;           // nbr_state[k].flags != 0
  const uint32_t* wall_offsets = nullptr;  // wall-candidate list
  const WallCandidate* wall_cand = nullptr;
  ContactState* wall_state = nullptr;
  std::span<const WallRuntime> walls;
  const ContactCoefficients* coeffs = nullptr;  // nmat x nmat
  int nmat = 0;
  double range = 0.0;  // largest tensile interaction range [m]
  double dt = 0.0;     // [s]
};

// A thread's accumulators of one force pass, on its own stack: vectors shared between threads
// (their headers, or small heap blocks next to each other) would share cache lines.
struct ThreadContacts {
  absl::InlinedVector<Vec3, 4> wall_force, wall_torque;  // of the current chunk, per wall
  internal::WallHits hits;
  ContactGeometry wall_geometry;
  ContactForces out;
  int64_t pair_contacts = 0, wall_contacts = 0;
};

template <int kModel>
constexpr bool kBatched = [] {
  if constexpr (kModel >= 0) {
    return requires { &internal::LawAt<kModel>::EvaluateBatch; };
  } else {
    return false;
  }
}();

// The law of registry index kModel, or (kModel = -1) the pair's own.
template <int kModel>
inline bool EvaluateLaw(const ContactGeometry& g, const ContactCoefficients& c, ContactState& s,
                        ContactForces& f) {
  if constexpr (kModel >= 0) {
    return internal::LawAt<kModel>::Evaluate(g, c, s, f);
  } else {
    return internal::DispatchContactLaw(
        c.model, [&](auto law) { return decltype(law)::Evaluate(g, c, s, f); });
  }
}

// The chunk's particle rows [begin, end) and the ghost rows it writes [ghost_begin,
// ghost_end) to zero. The writer clears its ghost rows (the owner only reads them in
// ReduceGhosts): a line then crosses between the cores once per step instead of twice.
inline void ClearChunkRows(const ForcePassView& v, uint32_t begin, uint32_t end,
                           uint32_t ghost_begin, uint32_t ghost_end) {
  std::fill(v.forces + begin, v.forces + end, ForceRow{});
  std::fill(v.forces + v.n + ghost_begin, v.forces + v.n + ghost_end, ForceRow{});
}

// Pass 1 for particles [i0, i1): the candidates within reach, |x_i - x_j| < r_i + r_j + range,
// into pb.k in list order (pb.row[i - i0]: the end of particle i's), by a branch-free test;
// the history of the others that were in contact is dropped. Returns how many touch.
inline uint32_t SelectTouchingCandidates(const ForcePassView& v, uint32_t i0, uint32_t i1,
                                         PairBatch& pb) {
  uint32_t* bk = pb.k.data();
  uint32_t* bc = pb.clear.data();
  uint32_t* row = pb.row.data();
  const uint8_t* act = v.nbr_active;
  uint32_t m = 0, mc = 0;
  for (uint32_t i = i0; i < i1; ++i) {
    const ParticleRow& p_i = v.rows[i];
    const double xi = p_i.position.x, yi = p_i.position.y, zi = p_i.position.z, ri = p_i.radius;
    for (uint32_t k = v.nbr_offsets[i]; k < v.nbr_offsets[i + 1]; ++k) {
      const ParticleRow& p_j = v.rows[v.nbr[k]];
      const double dx = xi - p_j.position.x, dy = yi - p_j.position.y, dz = zi - p_j.position.z;
      const double d2 = dx * dx + dy * dy + dz * dz;
      const double reach = (ri + p_j.radius) + v.range;
      const bool touch = d2 < reach * reach;
      bk[m] = k;
      bc[mc] = k;
      m += touch ? 1u : 0u;
      mc += (touch ? 0u : 1u) & act[k];  // act is 0 or 1; no branch
    }
    row[i - i0] = m;
  }
  for (uint32_t q = 0; q < mc; ++q) {
    v.nbr_state[bc[q]] = ContactState{};
    v.nbr_active[bc[q]] = 0;
  }
  return m;
}

// The batch kernel's inputs of the touching pairs of particles [i0, i1) (ContactBatch's
// fields), from the packed rows and the history the law keeps (kTraits); per-pair coefficients
// (the law's GatherBatchCoefficients) unless one material.
template <typename Law>
inline void GatherKernelInputs(const ForcePassView& v, uint32_t i0, uint32_t i1, PairBatch& pb) {
  constexpr bool kContactRadius = (Law::kTraits.history & ContactState::kHistoryContactRadius) != 0;
  using B = ContactBatch;
  B& cb = pb.soa;
  cb.uniform = v.nmat == 1;
  cb.coefficients = v.coeffs[0];
  cb.dt = v.dt;
  double* const in_dx = cb[B::kDx];
  double* const in_dy = cb[B::kDy];
  double* const in_dz = cb[B::kDz];
  double* const in_ri = cb[B::kRi];
  double* const in_rj = cb[B::kRj];
  double* const in_dvx = cb[B::kDvx];
  double* const in_dvy = cb[B::kDvy];
  double* const in_dvz = cb[B::kDvz];
  double* const in_wix = cb[B::kWix];
  double* const in_wiy = cb[B::kWiy];
  double* const in_wiz = cb[B::kWiz];
  double* const in_wjx = cb[B::kWjx];
  double* const in_wjy = cb[B::kWjy];
  double* const in_wjz = cb[B::kWjz];
  double* const in_im = cb[B::kInvMass];
  double* const in_iii = cb[B::kInvInertiaI];
  double* const in_iij = cb[B::kInvInertiaJ];
  double* const in_sx = cb[B::kSx];
  double* const in_sy = cb[B::kSy];
  double* const in_sz = cb[B::kSz];
  double* const in_a = cb[B::kContactRadius];
  double* const in_active = cb[B::kActive];
  const uint32_t* bk = pb.k.data();
  uint32_t cc = 0;
  for (uint32_t i = i0; i < i1; ++i) {
    const ParticleRow& p_i = v.rows[i];
    const int mi = v.material[i];
    for (const uint32_t ce = pb.row[i - i0]; cc < ce; ++cc) {
      const uint32_t k = bk[cc];
      const uint32_t j = v.nbr[k];
      const ParticleRow& p_j = v.rows[j];
      in_dx[cc] = p_i.position.x - p_j.position.x;
      in_dy[cc] = p_i.position.y - p_j.position.y;
      in_dz[cc] = p_i.position.z - p_j.position.z;
      in_ri[cc] = p_i.radius;
      in_rj[cc] = p_j.radius;
      in_dvx[cc] = p_i.velocity.x - p_j.velocity.x;
      in_dvy[cc] = p_i.velocity.y - p_j.velocity.y;
      in_dvz[cc] = p_i.velocity.z - p_j.velocity.z;
      in_im[cc] = p_i.inv_mass + p_j.inv_mass;
      in_wix[cc] = p_i.angular_velocity.x;
      in_wiy[cc] = p_i.angular_velocity.y;
      in_wiz[cc] = p_i.angular_velocity.z;
      in_iii[cc] = p_i.inv_inertia;
      in_iij[cc] = p_j.inv_inertia;
      in_wjx[cc] = p_j.angular_velocity.x;
      in_wjy[cc] = p_j.angular_velocity.y;
      in_wjz[cc] = p_j.angular_velocity.z;
      const ContactState& sk = v.nbr_state[k];
      const Vec3& sp = sk.tangential_spring;
      in_sx[cc] = sp.x;
      in_sy[cc] = sp.y;
      in_sz[cc] = sp.z;
      if constexpr (kContactRadius) in_a[cc] = static_cast<double>(sk.contact_radius);
      if constexpr (Law::kTraits.cohesive) in_active[cc] = sk.active() ? 1.0 : 0.0;
      if (v.nmat != 1) {
        Law::GatherBatchCoefficients(v.coeffs[mi * v.nmat + v.material[j]], cb, cc);
      }
    }
  }
}

// The kernel's new history of the batch's m touching candidates: the spring (and the contact
// radius, where the law keeps it) and the contact flag of those in contact, an empty state for
// the others.
template <typename Law>
inline void StoreKernelHistory(const ForcePassView& v, uint32_t m, PairBatch& pb) {
  using B = ContactBatch;
  B& cb = pb.soa;
  const double* const o_sx = cb[B::kNsx];
  const double* const o_sy = cb[B::kNsy];
  const double* const o_sz = cb[B::kNsz];
  const double* const o_a = cb[B::kNewContactRadius];
  const double* const o_ok = cb[B::kOk];
  for (uint32_t q = 0; q < m; ++q) {
    ContactState& sk = v.nbr_state[pb.k[q]];
    if (o_ok[q] != 0.0) {
      sk.tangential_spring = Vec3{o_sx[q], o_sy[q], o_sz[q]};
      if constexpr ((Law::kTraits.history & ContactState::kHistoryContactRadius) != 0) {
        sk.contact_radius = static_cast<float>(o_a[q]);
      }
      sk.flags |= ContactState::kInContact;
    } else {
      sk = ContactState{};
    }
    v.nbr_active[pb.k[q]] = sk.flags != 0 ? 1 : 0;
  }
}

// Pass 2 for a law with a batch kernel (every law of the registry; batch_kernel.h): gather,
// kernel, history.
template <int kModel>
inline void EvaluatePairsInKernel(const ForcePassView& v, uint32_t i0, uint32_t i1, uint32_t m,
                                  PairBatch& pb) {
  using Law = internal::LawAt<kModel>;
  GatherKernelInputs<Law>(v, i0, i1, pb);
  Law::EvaluateBatch(pb.soa);
  StoreKernelHistory<Law>(v, m, pb);
}

// Pass 2 for any law, one pair at a time (a run whose pairs have more than one law): the pair's
// geometry and its accumulation terms as the batch kernels compute them
// (contact/particle_pair.h), outputs into pb.soa.
template <int kModel>
inline void EvaluatePairsOneByOne(const ForcePassView& v, uint32_t i0, uint32_t i1, PairBatch& pb,
                                  ContactForces& out) {
  using B = ContactBatch;
  B& cb = pb.soa;
  double* const o_fx = cb[B::kFx];
  double* const o_fy = cb[B::kFy];
  double* const o_fz = cb[B::kFz];
  double* const o_tix = cb[B::kTix];
  double* const o_tiy = cb[B::kTiy];
  double* const o_tiz = cb[B::kTiz];
  double* const o_tjx = cb[B::kTjx];
  double* const o_tjy = cb[B::kTjy];
  double* const o_tjz = cb[B::kTjz];
  double* const o_ok = cb[B::kOk];
  uint32_t cc = 0;
  for (uint32_t i = i0; i < i1; ++i) {
    const ParticleRow& p_i = v.rows[i];
    const int mi = v.material[i];
    for (const uint32_t ce = pb.row[i - i0]; cc < ce; ++cc) {
      const uint32_t k = pb.k[cc];
      const uint32_t j = v.nbr[k];
      const ParticleRow& p_j = v.rows[j];
      internal::law::ParticlePair<ScalarNumbers> pair;
      pair.separation = p_i.position - p_j.position;
      pair.radius_i = p_i.radius;
      pair.radius_j = p_j.radius;
      pair.velocity_difference = p_i.velocity - p_j.velocity;
      pair.spin_i = p_i.angular_velocity;
      pair.spin_j = p_j.angular_velocity;
      pair.inverse_mass_sum = p_i.inv_mass + p_j.inv_mass;
      pair.inverse_inertia_i = p_i.inv_inertia;
      pair.inverse_inertia_j = p_j.inv_inertia;
      const internal::law::PairContact<ScalarNumbers> contact =
          internal::law::PairContactGeometry<ScalarNumbers>(pair, v.dt);
      const ContactCoefficients& c = v.coeffs[mi * v.nmat + v.material[j]];
      if (!EvaluateLaw<kModel>(contact.geometry, c, v.nbr_state[k], out)) {
        v.nbr_state[k] = ContactState{};
        v.nbr_active[k] = 0;
        o_ok[cc] = 0.0;
        continue;
      }
      v.nbr_active[k] = v.nbr_state[k].flags != 0 ? 1 : 0;
      o_ok[cc] = 1.0;
      const internal::law::PairTerms<ScalarNumbers> terms =
          internal::law::PairAccumulationTerms<ScalarNumbers>(contact, out);
      o_fx[cc] = terms.force_i.x;
      o_fy[cc] = terms.force_i.y;
      o_fz[cc] = terms.force_i.z;
      o_tix[cc] = terms.torque_i.x;
      o_tiy[cc] = terms.torque_i.y;
      o_tiz[cc] = terms.torque_i.z;
      o_tjx[cc] = terms.torque_j.x;
      o_tjy[cc] = terms.torque_j.y;
      o_tjz[cc] = terms.torque_j.z;
    }
  }
}

// Pass 3 for particle i, its touching candidates [cc, ce) of the batch: the forces on i into
// fi, ti, and the opposite force and j's torque into j's row (a ghost row when j is in a later
// chunk), in list order; counts the contacts.
inline void ScatterPairForces(const ForcePassView& v, PairBatch& pb, uint32_t cc, uint32_t ce,
                              Vec3& fi, Vec3& ti, int64_t& contacts) {
  using B = ContactBatch;
  B& cb = pb.soa;
  const double* const o_fx = cb[B::kFx];
  const double* const o_fy = cb[B::kFy];
  const double* const o_fz = cb[B::kFz];
  const double* const o_tix = cb[B::kTix];
  const double* const o_tiy = cb[B::kTiy];
  const double* const o_tiz = cb[B::kTiz];
  const double* const o_tjx = cb[B::kTjx];
  const double* const o_tjy = cb[B::kTjy];
  const double* const o_tjz = cb[B::kTjz];
  const double* const o_ok = cb[B::kOk];
  for (; cc < ce; ++cc) {
    if (o_ok[cc] == 0.0) continue;
    ++contacts;
    fi += Vec3{o_fx[cc], o_fy[cc], o_fz[cc]};
    ti += Vec3{o_tix[cc], o_tiy[cc], o_tiz[cc]};
    ForceRow& q = v.forces[v.nbr_row[pb.k[cc]]];
    q.force.x -= o_fx[cc];
    q.force.y -= o_fy[cc];
    q.force.z -= o_fz[cc];
    q.torque.x += o_tjx[cc];
    q.torque.y += o_tjy[cc];
    q.torque.z += o_tjz[cc];
  }
}

// Particle i's wall contacts (the same law evaluation; the other body is a wall): per wall,
// the candidates it touches, one contact per mesh feature (MergeMeshFeatureHits); the forces
// into fi, ti and the opposite load into the chunk's wall sums.
template <int kModel>
inline void AddWallContacts(const ForcePassView& v, uint32_t i, Vec3& fi, Vec3& ti,
                            ThreadContacts& tc) {
  const uint32_t wb = v.wall_offsets[i], we = v.wall_offsets[i + 1];
  if (wb == we) return;
  const ParticleRow& p_i = v.rows[i];
  const double ri = p_i.radius;
  const Vec3& x = p_i.position;
  const Vec3& vi = p_i.velocity;
  const Vec3& wi = p_i.angular_velocity;
  const double imi = p_i.inv_mass, iii = p_i.inv_inertia;
  const int mi = v.material[i];
  ContactGeometry& g = tc.wall_geometry;
  ContactForces& out = tc.out;
  uint32_t k = wb;
  while (k < we) {
    const uint32_t w = v.wall_cand[k].wall;
    uint32_t kend = k;
    while (kend < we && v.wall_cand[kend].wall == w) ++kend;
    const WallRuntime& wall = v.walls[w];
    const Vec3 X = wall.pose.ToBody(x);
    const ContactCoefficients& c = v.coeffs[mi * v.nmat + wall.spec.material];
    const double touch = ri + v.range;
    tc.hits.clear();
    internal::FindWallHits(wall, X, touch, v.wall_cand, k, kend, v.wall_state, tc.hits);
    if (wall.kind == internal::WallKind::kMesh && tc.hits.size() > 1) {
      internal::MergeMeshFeatureHits(wall.mesh, std::span<WallHit>(tc.hits), v.wall_state);
    }
    const internal::Mat3 rot = internal::PoseRotation(wall.pose);
    const Vec3 ref = wall.pose.ToWorld(wall.torque_reference_body);
    for (const WallHit& h : tc.hits) {
      if (!h.keep) continue;
      g.normal = rot * internal::WallContactNormalBody(wall, X, h);
      g.overlap = ri - h.distance;
      const double ai = ri - 0.5 * g.overlap;
      const Vec3 contact = x - ai * g.normal;
      g.relative_velocity = vi - ai * Cross(wi, g.normal) - wall.pose.PointVelocity(contact);
      g.relative_angular_velocity = wi - wall.pose.angular_velocity_rad_s;
      g.effective_radius = ri;
      g.effective_mass = imi > 0.0 ? 1.0 / imi : 0.0;
      g.rolling_inverse_inertia = iii;
      g.roll_coupling = -ai * iii;
      if (!EvaluateLaw<kModel>(g, c, v.wall_state[h.k], out)) {
        v.wall_state[h.k] = ContactState{};
        continue;
      }
      ++tc.wall_contacts;
      const Vec3 f = out.normal_force * g.normal + out.tangential_force;
      fi += f;
      ti += out.rolling_torque - ai * Cross(g.normal, out.tangential_force);
      tc.wall_force[w] -= f;
      tc.wall_torque[w] -= Cross(contact - ref, f) + out.rolling_torque;
    }
    k = kend;
  }
}

// The forces of chunk particles [begin, end), batch by batch: pass 1 keeps the touching
// candidates, pass 2 evaluates the law for them only, pass 3 accumulates in list order (the
// same order, hence the same sums, as one fused loop), then the walls of each particle.
template <int kModel>
inline void ComputeChunkForces(const ForcePassView& v, uint32_t begin, uint32_t end, PairBatch& pb,
                               ThreadContacts& tc) {
  for (uint32_t i0 = begin; i0 < end;) {
    const uint32_t i1 = end - i0 > internal::kPairBatch ? i0 + internal::kPairBatch : end;
    pb.Reserve(v.nbr_offsets[i1] - v.nbr_offsets[i0], i1 - i0);
    const uint32_t m = SelectTouchingCandidates(v, i0, i1, pb);
    pb.soa.n = m;
    if constexpr (kBatched<kModel>) {
      EvaluatePairsInKernel<kModel>(v, i0, i1, m, pb);
    } else {
      EvaluatePairsOneByOne<kModel>(v, i0, i1, pb, tc.out);
    }
    uint32_t cc = 0;
    for (uint32_t i = i0; i < i1; ++i) {
      Vec3 fi, ti;
      const uint32_t ce = pb.row[i - i0];
      ScatterPairForces(v, pb, cc, ce, fi, ti, tc.pair_contacts);
      cc = ce;
      AddWallContacts<kModel>(v, i, fi, ti, tc);
      ForceRow& q = v.forces[i];
      q.force += fi;
      q.torque += ti;
    }
    i0 = i1;
  }
}

}  // namespace

// Finishes the thread's pending chunks whose dependencies are done (with `wait`, all of them,
// spinning for the others): their ghost rows reduced, then what `after` asks for.
void internal::CpuBackend::FinishReadyChunks(PendingChunks& p, int t, AfterForces after,
                                             bool wait) {
  uint32_t spins = 0;
  double wait_from = 0.0;
  while (!p.chunks.empty()) {
    std::size_t kept = 0;
    for (const int c : p.chunks) {
      bool ready = true;
      for (uint32_t d = schedule.plan.dep_begin[c]; d < schedule.plan.dep_begin[c + 1] && ready;
           ++d) {
        ready = schedule.chunk_done.Done(static_cast<int>(schedule.plan.dep_chunk[d]),
                                         schedule.force_pass);
      }
      if (!ready) {
        p.chunks[kept++] = c;
        continue;
      }
      const double t0 = t == 0 ? omp_get_wtime() : 0.0;
      ReduceGhosts(c);
      if (after == AfterForces::kKick) KickChunk<true, false>(c);
      if (after == AfterForces::kKickDrift) {
        p.max_disp2 = std::max(p.max_disp2, KickChunk<true, true>(c));
      }
      if (t == 0) p.finish_seconds += omp_get_wtime() - t0;
    }
    p.chunks.resize(kept);
    if (!wait) return;
    if (p.chunks.empty()) break;
    if (spins == 0) wait_from = omp_get_wtime();
    internal::SpinPause(spins);
  }
  if (spins > 0) p.wait_seconds += omp_get_wtime() - wait_from;
}

template <int kModel>
void internal::CpuBackend::ForcePass(AfterForces after) {
  auto a = ParticleStoreAccess::Get(state.store);
  const ForcePassView view = {
      .n = state.store.size(),
      .rows = packed.hot.data(),
      .forces = packed.acc.data(),
      .material = a.material,
      .nbr_offsets = lists.nbr_offsets.data(),
      .nbr = lists.nbr.data(),
      .nbr_row = schedule.chunks > 1 ? schedule.plan.nbr_row.data() : lists.nbr.data(),
      .nbr_state = lists.nbr_state.data(),
      .nbr_active = lists.nbr_active.data(),
      .wall_offsets = lists.wall_offsets.data(),
      .wall_cand = lists.wall_cand.data(),
      .wall_state = lists.wall_state.data(),
      .walls = walls,
      .coeffs = config.coeffs.data(),
      .nmat = config.nmat,
      .range = state.range,
      .dt = config.dt,
  };
  const std::size_t nw = walls.size();
#pragma omp parallel num_threads(schedule.threads)
  {
    const int t = omp_get_thread_num();
    const ForcePassView v = view;  // this thread's copy, in registers
    PendingChunks pending;
    ThreadContacts tc;
    tc.wall_force.resize(nw);
    tc.wall_torque.resize(nw);
    tc.wall_geometry.dt = v.dt;
    for (int chunk; (chunk = schedule.force_queue.Next(t)) >= 0;) {
      ClearChunkRows(v, schedule.plan.part[chunk], schedule.plan.part[chunk + 1],
                     schedule.plan.ghost_base[chunk], schedule.plan.ghost_base[chunk + 1]);
      std::fill(tc.wall_force.begin(), tc.wall_force.end(), Vec3{});
      std::fill(tc.wall_torque.begin(), tc.wall_torque.end(), Vec3{});
      ComputeChunkForces<kModel>(v, schedule.plan.part[chunk], schedule.plan.part[chunk + 1],
                                 scratch.thread_batch[t], tc);
      std::copy(tc.wall_force.begin(), tc.wall_force.end(),
                scratch.chunk_wall_force.begin() + chunk * nw);
      std::copy(tc.wall_torque.begin(), tc.wall_torque.end(),
                scratch.chunk_wall_torque.begin() + chunk * nw);
      schedule.chunk_done.Mark(chunk, schedule.force_pass);
      pending.chunks.push_back(chunk);
      FinishReadyChunks(pending, t, after, /*wait=*/false);
    }
    FinishReadyChunks(pending, t, after, /*wait=*/true);
    scratch.thread_pair_contacts[t] = tc.pair_contacts;
    scratch.thread_wall_contacts[t] = tc.wall_contacts;
    if (after == AfterForces::kKickDrift) scratch.thread_max_disp2[t] = pending.max_disp2;
    if (t == 0) timers.finish_seconds = pending.finish_seconds;
    timers.thread_wait_seconds[t] = pending.wait_seconds;
    timers.thread_done_time[t] = omp_get_wtime();
  }
}

// Adds the earlier chunks' contributions to the forces of chunk c's particles, in fixed chunk
// order (bitwise reproducible). Called inside a parallel region.
void internal::CpuBackend::ReduceGhosts(int c) {
  ForceRow* rows = packed.acc.data();
  for (uint32_t e = schedule.plan.reduce_begin[c]; e < schedule.plan.reduce_begin[c + 1]; ++e) {
    const ForceRow& ghost = rows[schedule.plan.reduce_from[e]];
    ForceRow& row = rows[schedule.plan.reduce_to[e]];
    row.force += ghost.force;
    row.torque += ghost.torque;
  }
}

// The walls' loads: the sums of their chunks' loads, in chunk order.
void internal::CpuBackend::SumWallLoads() {
  const std::size_t nw = walls.size();
  for (std::size_t w = 0; w < nw; ++w) {
    Vec3 f, tq;
    for (int c = 0; c < schedule.chunks; ++c) {
      f += scratch.chunk_wall_force[c * nw + w];
      tq += scratch.chunk_wall_torque[c * nw + w];
    }
    walls[w].load.force_n = f;
    walls[w].load.torque_n_m = tq;
  }
}

// Forces at the current positions and velocities (contact loop, ghost rows reduced, wall
// loads), and what `after` asks for. The force loop is instantiated per contact law when every
// pair has the same law (uniform_model), else once with the law dispatched per contact.
void internal::CpuBackend::ComputeAllForces(AfterForces after) {
  packed.store_stale = true;
  schedule.force_queue.Reset(schedule.threads, schedule.chunks);
  ++schedule.force_pass;
  if (config.uniform_model >= 0) {
    [&]<int... K>(std::integer_sequence<int, K...>) {
      ((config.uniform_model == K ? (ForcePass<K>(after), true) : false) || ...);
    }
    (std::make_integer_sequence<int, internal::ContactLaws::kCount>{});
  } else {
    ForcePass<-1>(after);
  }
  const double t_joined = omp_get_wtime();
  counters.pair_contacts = counters.wall_contacts = 0;
  for (int t = 0; t < schedule.threads; ++t) {
    counters.seconds_waiting +=
        timers.thread_wait_seconds[t] + (t_joined - timers.thread_done_time[t]);
    counters.pair_contacts += scratch.thread_pair_contacts[t];
    counters.wall_contacts += scratch.thread_wall_contacts[t];
  }
  SumWallLoads();
}

}  // namespace blendsim::dem
