// The step's per-rod loops on `threads` threads: [0, n) split into contiguous parts, run by the
// calling thread and persistent worker threads that stay alive between loops.
//
// Why not OpenMP's parallel regions: a step of the standard channel (~550 rods) is ~100 µs and
// runs four or five loops, and libgomp's workers spin for ~300 000 iterations at every join (its
// default wait policy, read from OMP_WAIT_POLICY when the library loads, before the engine could
// change it). On the project's shared 2-core VM, whenever other processes run, a spinning worker
// holds a core that the thread it waits for needs: with two other single-thread simulations on
// the machine, two threads ran at 0.09 × one thread under libgomp and 0.29 × with this team
// (rods-bench, same window); on a quiet machine both give ~1.4–1.5 ×. Here a waiting thread
// spins only for about the gap between two loops of one step (kSpin), then sleeps on a futex,
// and a loop costs ~0.3 µs to start and join on a free core (libgomp's region: ~2 µs).
//
// Parts are claimed, not assigned. With two or more threads a loop is cut into
// kPartsPerThread × threads contiguous parts; each thread owns a contiguous run of them, takes
// its own from the front and, when they are done, takes what is left of the others' from the
// back. A fixed split waits at every loop for its slowest thread — one descheduled, or whose
// rows cost more (the pair loop's weights only estimate the work); claimed parts let the other
// take over what is left. Measured (rods-bench, alternated with the fixed split, 2026-12-22):
// +5–6 % at 50 000 rods on 2 threads, no change at the standard size. It does not cure this VM's
// "slow windows" (README, performance: 2 threads at 0.6–0.7 × one thread there, with either
// split), which are cache lines crossing between cores that share no cache, not a slower core.
// Locality stays as with a fixed split while both threads keep pace: each walks its own rows
// in order.
//
// Results never depend on the parts or on which thread ran them: each loop body writes only
// the rows of its part, and a loop that combines per-part values (max, integer counts, lists)
// does so in part order; the parts themselves depend on threads and n only.
#pragma once

#include <cstddef>

namespace rods {

using PartBody = void (*)(void* context, std::size_t begin, std::size_t end, int part);

// Runs body(context, begin, end, part) for part = 0 … parts − 1, where parts = part_count(threads,
// n) and part p covers [n p / parts, n (p + 1) / parts), each on one of min(threads, parts)
// threads. Returns after every part has finished. A call made while another thread's loop runs
// on the team runs all parts on the calling thread (same results, as above). A part that throws
// does not stop the others (in a call run inline the parts after it do not run); once all have
// finished, run_parts rethrows the exception of the lowest part that threw, on the calling
// thread, and the team stays usable.
void run_parts(int threads, std::size_t n, PartBody body, void* context);

// Parts per thread of a loop run on two or more threads: enough for the fast thread to take a
// slow one's work in small pieces, few enough that claiming them costs nothing measurable.
inline constexpr int kPartsPerThread = 8;

// The number of parts run_parts uses for these arguments: 1 for one thread, else
// min(n, kPartsPerThread × threads) (at least 1).
int part_count(int threads, std::size_t n);

// for_parts(threads, n, [&](std::size_t begin, std::size_t end, int part) { ... });
template <class Body>
void for_parts(int threads, std::size_t n, Body&& body) {
  run_parts(threads, n,
            [](void* context, std::size_t begin, std::size_t end, int part) {
              (*static_cast<Body*>(context))(begin, end, part);
            },
            &body);
}

}  // namespace rods
