#include "batch_runner.hpp"

#include <spdlog/spdlog.h>

#include <chrono>
#include <cmath>

namespace rods::server {
namespace {

std::string format_duration(double seconds) {
  if (!std::isfinite(seconds) || seconds < 0) return "?";
  const auto s = static_cast<long long>(seconds + 0.5);
  if (s >= 3600) return fmt::format("{}h{:02d}m", s / 3600, static_cast<int>((s % 3600) / 60));
  if (s >= 60) return fmt::format("{}m{:02d}s", s / 60, static_cast<int>(s % 60));
  return fmt::format("{}s", s);
}

}  // namespace

int run_batch(World& world, const BatchOptions& options, std::ostream& result_out) {
  using clock = std::chrono::steady_clock;
  const auto start = clock::now();
  auto last_report = start;
  const double t_start = world.state().time;
  std::int64_t rod_steps_at_report = world.timings().rod_steps;
  const double dt = world.params().dt;
  try {
    while (world.state().time + 0.5 * world.params().dt < options.until) {
      world.step();
      if ((world.state().step & 63) != 0) continue;
      const auto now = clock::now();
      const double since = std::chrono::duration<double>(now - last_report).count();
      if (since < options.progress_every_s) continue;
      const Observables& o = world.observables();
      const WorldState& s = world.state();
      const double elapsed = std::chrono::duration<double>(now - start).count();
      const double done = s.time - t_start;
      const double eta = done > 0 ? elapsed * (options.until - s.time) / done : -1.0;
      const double rate =
          static_cast<double>(world.timings().rod_steps - rod_steps_at_report) / since;
      spdlog::info("t={:.3f}/{:g} N={} Q={:.3f} <Px>={:.4g} <Pz>={:.4g} rod-steps/s={:.3g} ETA {}",
                   s.time, options.until, s.rods.size(), o.Q, o.pressure_x, o.pressure_z, rate,
                   format_duration(eta));
      last_report = now;
      rod_steps_at_report = world.timings().rod_steps;
    }
  } catch (const SimulationError& err) {
    spdlog::error("simulation stopped: {}", err.what());
    result_out << "state_hash=" << hash_hex(world.state_hash()) << std::endl;
    return 70;
  }
  (void)dt;
  const double elapsed = std::chrono::duration<double>(clock::now() - start).count();
  spdlog::info("reached t={:.6g} at step {} with {} rods in {}", world.state().time,
               world.state().step, world.state().rods.size(), format_duration(elapsed));
  result_out << "state_hash=" << hash_hex(world.state_hash()) << std::endl;
  return 0;
}

}  // namespace rods::server
