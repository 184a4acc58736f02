// The command lines of rodd and rodctl as a newcomer meets them (issue 14): usage mistakes end
// with 64 and say what to type, parameter mistakes with 78 wherever they are made, typos get
// the nearest name, numbers are decimal and printed short, and both tell their build.
#include <gtest/gtest.h>

#include <cstdlib>

#include "e2e_support.hpp"
#include "rods/build_id.hpp"

namespace rods {
namespace {

using namespace testing;  // the helpers of tests/support and e2e_support.hpp

// Writes `toml` as dir/<name>.toml, runs a short batch job on it and checks that it ends as a
// config error (78) whose message holds `expected`; returns the run for further checks.
Result expect_batch_config_error(const TempDir& dir, const std::string& name, const std::string& toml,
                                 const std::string& expected) {
  const std::string config = dir / (name + ".toml");
  write_file(config, toml);
  const Result r = rodd_to_end({"--batch", "--until", "1", "--config", config}, dir / name);
  EXPECT_EQ(r.code, 78) << name << ": " << r.err;
  EXPECT_TRUE(contains(r.err, expected)) << name << ": " << r.err;
  return r;
}

// Item 12: no --until is a usage error, not a run to t = 0.
TEST(CommandLine, BatchWithoutUntilIsAUsageError) {
  TempDir dir;
  const Result r = rodd_to_end({"--batch", "--config", small_config(dir)}, dir / "batch");
  EXPECT_EQ(r.code, 64) << r.err;
  EXPECT_TRUE(contains(r.err, "--batch needs --until")) << r.err;
  EXPECT_TRUE(r.out.empty()) << r.out;  // no state_hash line
}

// A browser view needs a listener: asked for in batch mode it is refused, not silently dropped.
TEST(CommandLine, BatchRefusesABrowserView) {
  TempDir dir;
  const Result r = rodd_to_end({"--batch", "--until", "1", "--http-port", "0", "--config", small_config(dir)},
                               dir / "batch");
  EXPECT_EQ(r.code, 64) << r.err;
  EXPECT_TRUE(contains(r.err, "--http-port serves the browser view of a daemon")) << r.err;
  EXPECT_FALSE(std::filesystem::exists(std::filesystem::path(dir / "batch") / "checkpoints")) << "nothing was run";
}

// Item 13: a restart never takes a run backwards; the message says where the run is.
TEST(CommandLine, BatchUntilBeforeTheRunsTimeIsRefused) {
  TempDir dir;
  const std::string data = dir / "run";
  const std::vector<std::string> base{"--batch", "--config", small_config(dir), "--data-dir", data,
                                      "--restart", "auto", "--progress-every", "60"};
  auto with_until = [&](const std::string& until) {
    std::vector<std::string> a = base;
    a.insert(a.end(), {"--until", until});
    return a;
  };
  ASSERT_EQ(rodd_to_end(with_until("1"), dir / "first").code, 0);
  const auto segments_before = std::distance(std::filesystem::directory_iterator(data), {});
  const Result back = rodd_to_end(with_until("0.5"), dir / "back");
  EXPECT_EQ(back.code, 64) << back.err;
  EXPECT_TRUE(contains(back.err, "--until 0.5 lies before the run's current time t = 1")) << back.err;
  EXPECT_EQ(std::distance(std::filesystem::directory_iterator(data), {}), segments_before)
      << "the refused start wrote into the data directory";
  const Result same = rodd_to_end(with_until("1"), dir / "same");  // a job script's rerun: fine
  EXPECT_EQ(same.code, 0) << same.err;
}

// A dt too coarse for the contacts (here a = 4 under the growth-scaled contact law: t_c ∝ 1/a)
// is run as asked, and the log says so at the start and names the dt to take; a timed change
// that makes it so says it when it applies; the defaults say nothing.
TEST(CommandLine, ACoarseTimeStepIsNamedInTheLog) {
  TempDir dir;
  const Result fast = rodd_to_end({"--batch", "--until", "0.02", "--config", small_config(dir, "a = 4.0\n")},
                                  dir / "fast");
  EXPECT_EQ(fast.code, 0) << fast.err;
  EXPECT_TRUE(contains(fast.err, "dt = 0.0002 resolves a rod contact in about 10 steps")) << fast.err;
  EXPECT_TRUE(contains(fast.err, "take dt <= 5e-05")) << fast.err;
  const Result later = rodd_to_end({"--batch", "--until", "0.02", "--set", "0.01:a=4", "--config",
                                    small_config(dir)}, dir / "later");
  EXPECT_EQ(later.code, 0) << later.err;
  EXPECT_TRUE(contains(later.err, "after a = 4.0: dt = 0.0002 resolves")) << later.err;
  const Result fine = rodd_to_end({"--batch", "--until", "0.02", "--config", small_config(dir)}, dir / "fine");
  EXPECT_EQ(fine.code, 0) << fine.err;
  EXPECT_FALSE(contains(fine.err, "resolves a rod contact")) << fine.err;
}

// The environment's execution settings are checked before anything runs: a bad RODS_TEAM or
// RODS_SIMD is a usage error naming the variable and the allowed values, not an internal one.
TEST(CommandLine, ABadExecutionSettingInTheEnvironmentIsAUsageError) {
  TempDir dir;
  for (const char* variable : {"RODS_TEAM", "RODS_SIMD"}) {
    const char* before = std::getenv(variable);
    const std::string kept = before != nullptr ? before : "";
    setenv(variable, "sometimes", 1);  // inherited by the rodd this test starts
    const Result r = rodd_to_end({"--batch", "--until", "0.01", "--config", small_config(dir)},
                                 dir / variable);
    if (before != nullptr) setenv(variable, kept.c_str(), 1); else unsetenv(variable);
    EXPECT_EQ(r.code, 64) << variable << ": " << r.err;
    EXPECT_TRUE(contains(r.err, std::string("environment variable ") + variable)) << r.err;
    EXPECT_TRUE(contains(r.err, "'sometimes' is not one of")) << r.err;
  }
}

// Item 14: a bound is printed as people write it, not as 309 digits.
TEST(CommandLine, BoundsArePrintedShort) {
  TempDir dir;
  const Result r = rodd_to_end({"--batch", "--until", "-1"}, dir / "neg");
  EXPECT_EQ(r.code, 64);
  EXPECT_TRUE(contains(r.err, "--until: -1 is out of range: must be >= 0")) << r.err;
  EXPECT_LT(r.err.size(), 200u) << r.err;
  const Result hex = rodd_to_end({"--batch", "--until", "0x10"}, dir / "hex");
  EXPECT_EQ(hex.code, 64);
  EXPECT_TRUE(contains(hex.err, "'0x10' is not a decimal number")) << hex.err;
}

// Item 15: the config rodd prints holds the numbers as typed.
TEST(CommandLine, PrintConfigWritesTheShortestNumbers) {
  TempDir dir;
  const Result r = rodd_to_end({"--print-config"}, dir / "print");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_TRUE(contains(r.out, "\nmu = 0.1\n")) << r.out;
  EXPECT_TRUE(contains(r.out, "\ndt = 0.0002\n")) << r.out;
  EXPECT_FALSE(contains(r.out, "0000000000")) << r.out;
  // What it prints reads back as the same parameters.
  write_file(dir / "printed.toml", r.out);
  const Result again = rodd_to_end({"--print-config", "--config", dir / "printed.toml"}, dir / "again");
  EXPECT_EQ(again.out, r.out);
}

// Item 4: a config is a small regular file; a directory is not "all defaults".
TEST(CommandLine, AConfigMustBeASmallRegularFile) {
  TempDir dir;
  for (const std::string& config : {dir.path(), std::string("/dev/zero")}) {
    const Result r = rodd_to_end({"--batch", "--until", "1", "--config", config}, dir / "cfg", 20000ms);
    EXPECT_EQ(r.code, 78) << config << ": " << r.err;
    EXPECT_TRUE(contains(r.err, "is not a regular file")) << r.err;
    const Result daemon = rodd_to_end({"--data-dir", dir / "d", "--config", config}, dir / "cfgd", 20000ms);
    EXPECT_EQ(daemon.code, 78) << config << ": " << daemon.err;
  }
}

// Item 9: more rods than the channel holds is the config's fault (78), whether the table's
// bound sees it or the placement finds out; a daemon then leaves no run behind.
TEST(CommandLine, AColonyThatCannotFitIsAConfigError) {
  TempDir dir;
  const Result huge = expect_batch_config_error(dir, "huge", "Lx = 10.0\nLz = 10.0\nN0 = 1000000\n",
                                                "parameter 'N0' = 1000000 rods cannot fit");
  EXPECT_TRUE(contains(huge.err, "at most 34 could")) << huge.err;
  expect_batch_config_error(dir, "tight", "Lx = 20.0\nLz = 20.0\nN0 = 60\n",
                            "parameter 'N0' = 60: cannot place 60 non-overlapping rods");
  const Result daemon = rodd_to_end({"--data-dir", dir / "d", "--port", "0", "--config", dir / "tight.toml"}, dir / "d");
  EXPECT_EQ(daemon.code, 78) << daemon.err;
  EXPECT_FALSE(std::filesystem::exists(dir / "d/run.toml")) << "a failed start left a run behind";
}

// Items 16 and 17: an unknown parameter is 78 in a config, in --set and from rodctl set, and
// each says which name was meant; rodctl names the command it guesses.
TEST(CommandLine, UnknownNamesAreConfigErrorsWithTheNearestName) {
  TempDir dir;
  expect_batch_config_error(dir, "typo", "ell_0 = 3\n", "unknown parameter 'ell_0' (did you mean 'ell0'?)");
  const Result set = rodd_to_end({"--batch", "--until", "1", "--config", small_config(dir), "--set", "0.5:ell_0=3"}, dir / "set");
  EXPECT_EQ(set.code, 78) << set.err;
  EXPECT_TRUE(contains(set.err, "(did you mean 'ell0'?)")) << set.err;
  EXPECT_EQ(rodd_to_end({"--batch", "--until", "1", "--set", "0.5-mu=3"}, dir / "malformed").code, 64);

  const Result command = rodctl({"stauts"}, dir / "stauts");
  EXPECT_EQ(command.code, 64);
  EXPECT_TRUE(contains(command.err, "unknown command 'stauts' (did you mean \"status\"?)")) << command.err;
  EXPECT_EQ(rodctl({}, dir / "none").code, 64);

  Rodd rodd(dir, dir / "run", {"--config", small_config(dir), "--paused"});
  ASSERT_TRUE(rodd.started()) << rodd.log();
  const std::string endpoint = rodd.endpoint_file();
  const Result unknown = rodctl({"--endpoint-file", endpoint, "set", "ell_0", "3"}, dir / "ctl-unknown");
  EXPECT_EQ(unknown.code, 78) << unknown.err;
  EXPECT_TRUE(contains(unknown.err, "did you mean \"ell0\"")) << unknown.err;
  EXPECT_EQ(rodctl({"--endpoint-file", endpoint, "set", "mu", "-1"}, dir / "ctl-range").code, 78);
  EXPECT_EQ(rodctl({"--endpoint-file", endpoint, "set", "Lx", "30"}, dir / "ctl-fixed").code, 78);
  EXPECT_EQ(rodctl({"--endpoint-file", endpoint, "run-until", "0"}, dir / "ctl-past").code, 1);  // not a parameter
  EXPECT_EQ(rodctl({"--endpoint-file", endpoint, "shutdown"}, dir / "down").code, 0);
  EXPECT_EQ(rodd.wait(20000ms).value_or(-1), 0);
}

// Item 18: both tell their build.
TEST(CommandLine, VersionPrintsTheBuild) {
  TempDir dir;
  for (const char* tool : {RODD_PATH, RODCTL_PATH}) {
    const Result r = run_to_end({tool, "--version"}, dir / "version", 10000ms);
    EXPECT_EQ(r.code, 0) << tool << ": " << r.err;
    EXPECT_TRUE(contains(r.out, std::string(rods::build_id()))) << r.out;
  }
}

// Item 19: rodctl sends what was typed: "0x10" is not 16 and "nan" is not a time.
TEST(CommandLine, RodctlTakesDecimalNumbersOnly) {
  TempDir dir;
  Rodd rodd(dir, dir / "run", {"--config", small_config(dir), "--paused"});
  ASSERT_TRUE(rodd.started()) << rodd.log();
  const std::string endpoint = rodd.endpoint_file();
  const Result hex = rodctl({"--endpoint-file", endpoint, "set", "mu", "0x10"}, dir / "hex");
  EXPECT_EQ(hex.code, 78) << hex.err;  // sent as the string "0x10": not a number for mu
  for (const char* time : {"nan", "inf", "0x10"}) {
    const Result r = rodctl({"--endpoint-file", endpoint, "set", "mu", "0.2", "--at-time", time}, dir / "time");
    EXPECT_EQ(r.code, 64) << time << ": " << r.err;
  }
  EXPECT_EQ(rodctl({"--endpoint-file", endpoint, "set", "mu", "0.2", "--at-step", "010"}, dir / "octal").code, 0);
  const Json status = Json::parse(rodctl({"--endpoint-file", endpoint, "--json", "schedule"}, dir / "list").out);
  ASSERT_EQ(status.at("pending").size(), 1u);
  EXPECT_EQ(status.at("pending")[0].at("at_step"), 10);  // decimal 10, not octal 8
  EXPECT_EQ(rodctl({"--endpoint-file", endpoint, "set", "mu", "1e-1"}, dir / "exp").code, 0);
  const Json mu = Json::parse(rodctl({"--endpoint-file", endpoint, "--json", "get", "mu"}, dir / "mu").out);
  EXPECT_EQ(mu.at("parameters").at("mu").at("value"), 0.1);
}

// Item 24: cycle --help says when a cycle without --start begins.
TEST(CommandLine, CycleHelpSaysWhenItStarts) {
  TempDir dir;
  const Result r = rodctl({"cycle", "--help"}, dir / "help");
  EXPECT_EQ(r.code, 0);
  EXPECT_TRUE(contains(r.out, "about 2 s of wall time ahead")) << r.out;
}

}  // namespace
}  // namespace rods
