// The chunk plan of a force pass: which particles each chunk holds, where its pairs' forces on
// later chunks' particles go (ghost rows), in which order those are added to their owners
// (reduction lists), and which chunks each chunk waits for (docs/dem.md "Parallelism and
// determinism"). Drawn at each rebuild from the pair list; the force loop, the reduction and
// the kicks only read it. Every sum's order follows from the plan alone, never from the
// thread that ran a chunk.
#ifndef BLENDSIM_DEM_SRC_CHUNK_PLAN_H_
#define BLENDSIM_DEM_SRC_CHUNK_PLAN_H_

#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

namespace blendsim::dem::internal {

struct ChunkPlan {
  // Chunk c is particles [part[c], part[c + 1]).
  std::vector<uint32_t> part;
  // Ghost rows: chunk c accumulates the forces of its pairs on particles of later chunks in
  // rows of its own after the n particles' rows: rows [n + ghost_base[c], n + ghost_base[c +
  // 1]), one per particle of ghost_ids[c] (sorted). For a candidate k of chunk c, nbr_row[k]
  // is the row its force on nbr[k] goes to (nbr[k] itself inside the chunk), so the scatter
  // needs no branch; empty with one chunk (the row is nbr[k]).
  std::vector<uint32_t> ghost_base;
  std::vector<std::vector<uint32_t>> ghost_ids;
  std::vector<uint32_t> nbr_row;
  // What the reduction of chunk c adds: entries [reduce_begin[c], reduce_begin[c + 1]) of
  // reduce_from (a ghost row) and reduce_to (a particle of chunk c), sorted by (writing chunk,
  // particle): the fixed order of the sums.
  std::vector<uint32_t> reduce_begin, reduce_from, reduce_to;
  // The chunks whose force loops write ghost rows into chunk c (and read its particles'
  // rows): dep_chunk[dep_begin[c] .. dep_begin[c + 1]), ascending, all earlier than c. Once
  // they and c are done, c's forces are final and nobody reads its rows in this pass any
  // more, so it can be kicked and drifted while other chunks' forces still run.
  std::vector<uint32_t> dep_begin, dep_chunk;

  int chunks() const { return static_cast<int>(part.size()) - 1; }
  std::size_t ghost_rows() const { return ghost_base.empty() ? 0 : ghost_base.back(); }
  std::size_t memory_bytes() const;
};

// Ranges of `chunks` chunks over n = cost.size() - 1 particles, cost[i] being the cost of the
// particles before i (cost[0] = 0, non-decreasing), into `part` (chunks + 1 entries, 0 .. n).
// The chunks are `threads` homes of chunks / threads chunks each. With `shape_homes` (and more
// than two chunks per home) each home's chunks hold shares of its cost whose weights fall
// geometrically from 1 in the middle to `end_chunk_weight` at both ends; otherwise equal
// shares. With home_begin (threads + 1 entries ending at n, the slabs of the rebuild's sort)
// each home's chunks share its own slab's cost and its first chunk starts at the slab's first
// particle; empty: the homes are shares of the whole cost.
void DrawChunkRanges(std::span<const double> cost, int chunks, int threads,
                     std::span<const uint32_t> home_begin, bool shape_homes,
                     double end_chunk_weight, std::vector<uint32_t>& part);

// The ghost rows, reduction lists and dependencies of the ranges in plan.part for a pair list
// of n = nbr_offsets.size() - 1 particles (particle i's neighbours nbr[nbr_offsets[i] ..
// nbr_offsets[i + 1]), each pair once, under its smaller index). `threads` run the parallel
// parts; the plan does not depend on it. Reuses plan's buffers.
void BuildChunkPlan(std::span<const uint32_t> nbr_offsets, std::span<const uint32_t> nbr,
                    int threads, ChunkPlan& plan);

}  // namespace blendsim::dem::internal

#endif  // BLENDSIM_DEM_SRC_CHUNK_PLAN_H_
