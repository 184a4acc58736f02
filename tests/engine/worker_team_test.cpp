// The worker team behind the step's per-rod loops (worker_team.hpp): every index in exactly one
// part, parts as documented, any thread count in one process, and a loop started from a second
// thread while the team is busy.
#include "worker_team.hpp"

#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <cstddef>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

namespace rods {
namespace {

// Runs one loop and checks that each index was visited once, by the part that owns it.
void expect_each_index_once(int threads, std::size_t n) {
  std::vector<int> visits(n, 0);
  std::vector<int> owner(n, -1);
  for_parts(threads, n, [&](std::size_t begin, std::size_t end, int part) {
    for (std::size_t i = begin; i < end; ++i) {
      visits[i] += 1;
      owner[i] = part;
    }
  });
  const auto parts = static_cast<std::size_t>(part_count(threads, n));
  for (std::size_t i = 0; i < n; ++i) {
    ASSERT_EQ(visits[i], 1) << "index " << i << ", " << threads << " threads";
    // Part p covers [n p / parts, n (p + 1) / parts).
    const auto p = static_cast<std::size_t>(owner[i]);
    EXPECT_LE(n * p / parts, i) << "index " << i << ", " << threads << " threads";
    EXPECT_LT(i, n * (p + 1) / parts) << "index " << i << ", " << threads << " threads";
  }
}

TEST(WorkerTeam, EveryIndexInExactlyOnePartForAnyThreadCount) {
  for (int threads : {1, 2, 3, 2, 5, 1, 3}) {
    for (std::size_t n : {0, 1, 2, 3, 7, 550, 50000}) expect_each_index_once(threads, n);
  }
}

TEST(WorkerTeam, PartCountIsEightPerThreadCappedByTheWork) {
  EXPECT_EQ(part_count(2, 0), 1);
  EXPECT_EQ(part_count(2, 1), 1);
  EXPECT_EQ(part_count(3, 2), 2);
  EXPECT_EQ(part_count(2, 550), 2 * kPartsPerThread);
  EXPECT_EQ(part_count(3, 550), 3 * kPartsPerThread);
  EXPECT_EQ(part_count(1, 550), 1);
  EXPECT_EQ(part_count(0, 550), 1);
}

// A thread that stalls does not hold up the loop's other parts. The caller's first part waits
// until the worker is inside a part; the worker's first part then waits until the caller has
// run every other part, which the caller can only do by taking the worker's remaining parts.
// With a fixed split both waits would end by their (generous) timeouts and the counts below
// would be 8 and 8.
TEST(WorkerTeam, AStalledThreadsPartsAreTakenByTheOther) {
  const std::size_t n = 64;
  const int parts = part_count(2, n);
  ASSERT_EQ(parts, 2 * kPartsPerThread);
  const std::thread::id caller = std::this_thread::get_id();
  std::atomic<int> by_caller{0};
  std::atomic<int> by_worker{0};
  auto wait_for = [](auto&& done) {
    const auto give_up = std::chrono::steady_clock::now() + std::chrono::seconds(20);
    while (!done() && std::chrono::steady_clock::now() < give_up) {
      std::this_thread::sleep_for(std::chrono::microseconds(100));
    }
  };
  for_parts(2, n, [&](std::size_t, std::size_t, int) {
    if (std::this_thread::get_id() == caller) {
      if (by_caller.fetch_add(1) == 0) wait_for([&] { return by_worker.load() > 0; });
      return;
    }
    if (by_worker.fetch_add(1) == 0) wait_for([&] { return by_caller.load() == parts - 1; });
  });
  EXPECT_EQ(by_worker.load(), 1);
  EXPECT_EQ(by_caller.load(), parts - 1);
}

TEST(WorkerTeam, ManyShortLoopsInARowAllFinish) {
  std::atomic<long> total{0};
  for (int k = 0; k < 20000; ++k) {
    for_parts(2, 64, [&](std::size_t begin, std::size_t end, int) {
      total.fetch_add(static_cast<long>(end - begin), std::memory_order_relaxed);
    });
  }
  EXPECT_EQ(total.load(), 20000L * 64);
}

TEST(WorkerTeam, LoopsFromTwoThreadsAtOnceBothCompleteCorrectly) {
  auto many_loops = [] {
    for (int k = 0; k < 2000; ++k) expect_each_index_once(2, 300);
  };
  std::thread other(many_loops);
  many_loops();
  other.join();
}

TEST(WorkerTeam, AThrowingPartIsRethrownOnTheCallerAndTheTeamGoesOn) {
  for (int threads : {1, 2, 3}) {
    const std::size_t n = 240;
    const int parts = part_count(threads, n);
    std::vector<int> visits(n, 0);
    auto loop = [&] {
      for_parts(threads, n, [&](std::size_t begin, std::size_t end, int part) {
        for (std::size_t i = begin; i < end; ++i) visits[i] += 1;
        if (part == parts / 2 || part == parts - 1) {
          throw std::runtime_error("part " + std::to_string(part));
        }
      });
    };
    try {
      loop();
      FAIL() << threads << " threads: expected the part's exception";
    } catch (const std::runtime_error& e) {
      // The lowest failing part's error, whichever thread ran it.
      EXPECT_EQ(std::string(e.what()), "part " + std::to_string(parts / 2)) << threads << " threads";
    }
    // The other parts all ran, before and after the failing ones (one thread: the one part).
    for (std::size_t i = 0; i < n; ++i) ASSERT_EQ(visits[i], 1) << "index " << i << ", " << threads;
    expect_each_index_once(threads, n);  // the next loop runs normally
  }
}

}  // namespace
}  // namespace rods
