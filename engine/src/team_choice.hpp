// Whether a step runs its loops on the worker team or on the calling thread alone, chosen by
// measuring both from time to time.
//
// Why: results never depend on the thread count (worker_team.hpp), so the choice is only about
// speed, and on this project's 2-core VM the answer changes with the host's placement of the
// vCPUs. Where the two cores share a cache a standard step (~550 rods) runs 1.5 × faster on two
// threads; where they share none, one loop of the team costs 1.1–1.7 µs to start and join against
// 0.17 µs inline, a step runs ~7 loops, and two threads ran the standard channel at 0.74–0.92 ×
// one thread (README, performance). At 5×10⁴ rods the team pays in both kinds of window (1.47 ×).
// A fixed size threshold would lose one case or the other; a measurement does not.
//
// How: a cycle starts with a probe of kProbe steps in blocks of kBlock, alternately on the team
// and on the calling thread alone (team, one, team, one: a slow drift of the machine's load
// during the probe falls on both sides); the rest of the cycle runs on the team only if its
// median step time beat the one-thread median by more than kMargin (near a tie one thread is
// kept: it leaves the other core free). The probe also sets its cycle's length: kMinCycle
// steps when it changed the choice (and for the first), twice the previous cycle's (up to
// kMaxCycle) when it confirmed it — a misjudged probe costs one short cycle, and a settled
// choice the slower side of a probe once in up to kMaxCycle steps. The first kWarm steps of
// each block are not counted: a step pays for the caches the other mode left (its rows sit in
// the other core's cache, or in one core's), and steps alternated one by one measured that
// switch, not the modes (every step then looked faster on the team). The median ignores the
// odd expensive step (a spatial sort, an observable sample, a full list rebuild). With one
// thread requested nothing is measured.
#pragma once

#include <algorithm>
#include <cstdint>
#include <vector>

#include "rods/team_use.hpp"

namespace rods {

class TeamChoice {
 public:
  static constexpr std::int64_t kMinCycle = 1024;   // steps between the starts of two probes,
  static constexpr std::int64_t kMaxCycle = 16384;  // at first and at most
  static constexpr std::int64_t kProbe = 64;    // steps of a probe,
  static constexpr std::int64_t kBlock = 16;    // in blocks, the even ones on the team
  static constexpr std::int64_t kWarm = 4;      // steps of each block not counted
  static constexpr double kMargin = 0.03;       // the team's median must be this much faster

  // The threads the next step uses, for `requested` threads: `requested` or 1 (always
  // `requested` under `use` kAlways, rods/team_use.hpp).
  std::int64_t threads_for_next_step(std::int64_t requested, TeamUse use) {
    if (requested <= 1) return 1;
    if (use == TeamUse::kAlways) return requested;
    const std::int64_t phase = position_;
    if (phase < kProbe) return (phase / kBlock) % 2 == 0 ? requested : 1;
    return team_pays_ ? requested : 1;
  }

  // Whether the next step belongs to a probe: only then does record() read its time.
  bool probing() const { return position_ < kProbe; }

  // After a step chosen under kMeasured: the threads it ran on and, in a probe, its wall
  // time [s] (ignored otherwise).
  void record(std::int64_t threads_used, double seconds) {
    const std::int64_t phase = position_;
    position_ = position_ + 1 < cycle_ ? position_ + 1 : 0;
    if (phase >= kProbe) return;
    if (phase % kBlock >= kWarm) (threads_used > 1 ? team_ : inline_).push_back(seconds);
    if (phase + 1 < kProbe) return;
    const bool pays = median(team_) * (1.0 + kMargin) < median(inline_);
    cycle_ = pays == team_pays_ ? std::min(2 * cycle_, kMaxCycle) : kMinCycle;
    team_pays_ = pays;
    team_.clear();
    inline_.clear();
  }

  // The choice the settled steps take now (for the benchmark's report and tests).
  bool team_pays() const { return team_pays_; }

 private:
  static double median(std::vector<double>& v) {
    if (v.empty()) return 0.0;
    const auto mid = v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2);
    std::nth_element(v.begin(), mid, v.end());
    return *mid;
  }

  std::int64_t position_ = 0;  // steps recorded in this cycle
  std::int64_t cycle_ = kMinCycle;
  bool team_pays_ = true;      // until a probe says otherwise
  std::vector<double> team_, inline_;
};

}  // namespace rods
