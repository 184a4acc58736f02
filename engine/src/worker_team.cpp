#include "worker_team.hpp"

#include <linux/futex.h>
#include <sys/syscall.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <atomic>
#include <chrono>
#include <climits>
#include <cstdint>
#include <exception>
#include <mutex>
#include <thread>
#include <utility>
#include <vector>

namespace rods {
namespace {

// How long a waiting thread spins before it sleeps: longer than the serial work between two
// loops of a standard step (a few µs to ~20 µs), so on a free core the next loop starts without
// a futex wake-up (several µs in a VM), and short against the scheduler's slices (ms), so a
// waiting thread gives its core back soon when another thread needs it.
constexpr auto kSpin = std::chrono::microseconds(50);

void relax() {
#if defined(__x86_64__) || defined(__i386__)
  __builtin_ia32_pause();
#endif
}

// A 32-bit word that threads wait on until it changes: they spin for up to kSpin, then sleep
// on the Linux futex of the word. (Not std::atomic::wait: libstdc++ 12's took ~100 µs per
// wake-up here, the whole step of the standard channel.) `sleepers` lets a change skip the wake
// system call when nobody sleeps; both sides use sequentially consistent order, so either the
// changer sees a sleeper or the sleeper sees the change before it sleeps.
struct WaitWord {
  std::atomic<std::uint32_t> value{0};
  std::atomic<std::uint32_t> sleepers{0};

  void wait_while_equal(std::uint32_t old) {
    const auto give_up = std::chrono::steady_clock::now() + kSpin;
    for (unsigned k = 1; value.load(std::memory_order_acquire) == old; ++k) {
      relax();
      if (k % 64 == 0 && std::chrono::steady_clock::now() >= give_up) {
        sleepers.fetch_add(1, std::memory_order_seq_cst);
        while (value.load(std::memory_order_seq_cst) == old) {
          syscall(SYS_futex, &value, FUTEX_WAIT_PRIVATE, old, nullptr, nullptr, 0);
        }
        sleepers.fetch_sub(1, std::memory_order_relaxed);
        return;
      }
    }
  }
  // After a change of `value`.
  void wake_all() {
    if (sleepers.load(std::memory_order_seq_cst) != 0) {
      syscall(SYS_futex, &value, FUTEX_WAKE_PRIVATE, INT_MAX, nullptr, nullptr, 0);
    }
  }
};

std::size_t part_begin(std::size_t n, int parts, int part) {
  return n * static_cast<std::size_t>(part) / static_cast<std::size_t>(parts);
}

void run_inline(int parts, std::size_t n, PartBody body, void* context) {
  for (int p = 0; p < parts; ++p) body(context, part_begin(n, parts, p), part_begin(n, parts, p + 1), p);
}

// The parts a thread owns and has not yet handed out, [front, back), tagged with the loop's
// generation so that a thread still looking at an earlier loop can never claim a part of this
// one: one 64-bit word, changed only by compare-and-swap. 24 bits of generation (a thread would
// have to sleep through 16 million loops to be fooled) and 20 bits for each end.
class PartRange {
 public:
  static constexpr std::uint64_t kGenerationMask = (1u << 24) - 1;
  static constexpr int kMaxParts = 1 << 20;

  void reset(std::uint32_t generation, int front, int back) {
    word_.store(pack(generation, front, back), std::memory_order_release);
  }
  // The next part from the front (the owner) or the back (a helper); -1 when none is left or
  // the range belongs to another loop.
  int take_front(std::uint32_t generation) { return take(generation, true); }
  int take_back(std::uint32_t generation) { return take(generation, false); }

 private:
  static std::uint64_t pack(std::uint32_t generation, int front, int back) {
    return (static_cast<std::uint64_t>(generation) & kGenerationMask) << 40 |
           static_cast<std::uint64_t>(front) << 20 | static_cast<std::uint64_t>(back);
  }
  int take(std::uint32_t generation, bool from_front) {
    std::uint64_t seen = word_.load(std::memory_order_acquire);
    for (;;) {
      if ((seen >> 40) != (static_cast<std::uint64_t>(generation) & kGenerationMask)) return -1;
      const int front = static_cast<int>((seen >> 20) & (kMaxParts - 1));
      const int back = static_cast<int>(seen & (kMaxParts - 1));
      if (front >= back) return -1;
      const std::uint64_t next = from_front ? pack(generation, front + 1, back)
                                            : pack(generation, front, back - 1);
      if (word_.compare_exchange_weak(seen, next, std::memory_order_acq_rel,
                                      std::memory_order_acquire)) {
        return from_front ? front : back - 1;
      }
    }
  }

  std::atomic<std::uint64_t> word_{0};
};

// The most threads one loop uses: the largest `threads` Params accepts.
constexpr int kMaxMembers = 256;

// The persistent workers. A loop is published by writing its fields and every thread's
// PartRange, then bumping `generation_`; every thread of the loop (the caller is thread 0) takes
// its own parts, then the others' from the back, and adds the parts it finished to `done_` once
// nothing is left to claim. The caller returns when every part is done. A worker reads the loop's fields only after it
// has claimed a part of that loop, and a part is claimable only while the caller waits for it,
// so the caller may publish the next loop at once, whether or not every worker has woken.
class WorkerTeam {
 public:
  WorkerTeam() = default;
  WorkerTeam(const WorkerTeam&) = delete;
  WorkerTeam& operator=(const WorkerTeam&) = delete;
  ~WorkerTeam() {
    stopping_.store(true, std::memory_order_relaxed);
    generation_.value.fetch_add(1, std::memory_order_seq_cst);
    generation_.wake_all();
    for (std::thread& t : workers_) t.join();
  }

  void run(int threads, int parts, std::size_t n, PartBody body, void* context) {
    std::unique_lock<std::mutex> lock(busy_, std::try_to_lock);
    if (!lock.owns_lock()) {  // another thread's loop holds the team: same results inline
      run_inline(parts, n, body, context);
      return;
    }
    const int members = std::min({threads, parts, kMaxMembers});
    const std::uint32_t generation = generation_.value.load(std::memory_order_relaxed) + 1;
    while (workers_.size() + 1 < static_cast<std::size_t>(members)) {
      const int index = static_cast<int>(workers_.size()) + 1;
      workers_.emplace_back([this, index, generation] { work(index, generation - 1); });
    }
    body_.store(body, std::memory_order_relaxed);
    context_.store(context, std::memory_order_relaxed);
    n_.store(n, std::memory_order_relaxed);
    parts_.store(parts, std::memory_order_relaxed);
    members_.store(members, std::memory_order_relaxed);
    done_.value.store(0, std::memory_order_relaxed);
    // Member m owns parts [parts m / members, parts (m + 1) / members).
    for (int m = 0; m < members; ++m) {
      ranges_[static_cast<std::size_t>(m)].value.reset(generation, parts * m / members,
                                                       parts * (m + 1) / members);
    }
    generation_.value.store(generation, std::memory_order_seq_cst);
    generation_.wake_all();
    run_claimed(0, generation);
    const auto total = static_cast<std::uint32_t>(parts);
    for (std::uint32_t seen; (seen = done_.value.load(std::memory_order_acquire)) != total;) {
      done_.wait_while_equal(seen);
    }
    // Every part has finished, so no thread still uses the caller's context: only now may its
    // frame unwind. The rethrown error is that of the lowest part that failed, as inline.
    std::exception_ptr error;
    {
      const std::lock_guard<std::mutex> guard(error_mutex_);
      error = std::exchange(error_, nullptr);
      error_part_ = INT_MAX;
    }
    if (error) std::rethrow_exception(error);
  }

 private:
  // Thread `member` runs parts of loop `generation` until none is left to claim. A worker
  // beyond the loop's members (the team keeps the workers of an earlier, larger thread count)
  // takes nothing; a worker late for the loop reads the members of a later one, whose ranges
  // all refuse its generation.
  void run_claimed(int member, std::uint32_t generation) {
    const int count = members_.load(std::memory_order_relaxed);
    if (member >= count) return;
    // Finished parts are counted here and added to done_ once, when this thread finds nothing
    // left to claim: one write of the shared line per thread and loop instead of one per part
    // (16 per loop on two threads). Where the two vCPUs share no cache each write moves the line
    // between cores (~350 ns, rods-bench's round trip), and a standard step runs ~6 loops.
    std::uint32_t finished = 0;
    for (int step = 0; step < count; ++step) {
      const int owner = (member + step) % count;
      for (;;) {
        PartRange& range = ranges_[static_cast<std::size_t>(owner)].value;
        const int part = step == 0 ? range.take_front(generation) : range.take_back(generation);
        if (part < 0) break;
        const std::size_t n = n_.load(std::memory_order_relaxed);
        const int parts = parts_.load(std::memory_order_relaxed);
        // A part that throws (std::bad_alloc, say) still counts as done, so the loop ends and
        // the caller rethrows; a worker thread that let it escape would end the process.
        try {
          body_.load(std::memory_order_relaxed)(context_.load(std::memory_order_relaxed),
                                                part_begin(n, parts, part),
                                                part_begin(n, parts, part + 1), part);
        } catch (...) {
          keep_error(part, std::current_exception());
        }
        finished += 1;
      }
    }
    const auto parts = static_cast<std::uint32_t>(parts_.load(std::memory_order_relaxed));
    if (finished > 0 && done_.value.fetch_add(finished, std::memory_order_acq_rel) + finished == parts) {
      done_.wake_all();
    }
  }

  void keep_error(int part, std::exception_ptr error) {
    const std::lock_guard<std::mutex> guard(error_mutex_);
    if (part < error_part_) {
      error_part_ = part;
      error_ = std::move(error);
    }
  }

  void work(int index, std::uint32_t seen) {
    for (;;) {
      generation_.wait_while_equal(seen);
      seen = generation_.value.load(std::memory_order_acquire);
      if (stopping_.load(std::memory_order_relaxed)) return;
      run_claimed(index, seen);
    }
  }

  struct alignas(64) OwnRange {
    PartRange value;
  };

  std::mutex busy_;
  std::vector<std::thread> workers_;  // worker k is member k + 1
  // One per member (index 0: the caller), each on its own cache line; as many as Params allows
  // threads, so the array never moves under a running worker.
  std::array<OwnRange, kMaxMembers> ranges_;
  // The loop being run: written before the release of its PartRanges, read after a claim.
  std::atomic<PartBody> body_{nullptr};
  std::atomic<void*> context_{nullptr};
  std::atomic<std::size_t> n_{0};
  std::atomic<int> parts_{1};
  std::atomic<int> members_{1};
  std::atomic<bool> stopping_{false};
  // The error of the loop's lowest failed part, rethrown by the caller.
  std::mutex error_mutex_;
  std::exception_ptr error_;
  int error_part_ = INT_MAX;
  // Each on its own cache line: the workers spin on generation_, and every finished part
  // writes done_.
  alignas(64) WaitWord generation_;
  alignas(64) WaitWord done_;
};

WorkerTeam& team() {
  static WorkerTeam the_team;
  return the_team;
}

}  // namespace

int part_count(int threads, std::size_t n) {
  if (threads <= 1) return 1;
  const auto most = static_cast<std::size_t>(kPartsPerThread) * static_cast<std::size_t>(threads);
  return static_cast<int>(std::clamp<std::size_t>(n, 1, std::min<std::size_t>(most, PartRange::kMaxParts - 1)));
}

void run_parts(int threads, std::size_t n, PartBody body, void* context) {
  const int parts = part_count(threads, n);
  if (parts == 1) {
    body(context, 0, n, 0);
    return;
  }
  team().run(threads, parts, n, body, context);
}

}  // namespace rods
