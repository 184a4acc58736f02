// Parameters as people give them (issue 14): the config file itself, misspelt keys, numbers
// printed as typed, ranges in short form, and an initial colony that cannot fit its channel.
#include <gtest/gtest.h>

#include <string>

#include "../support/temp_dir.hpp"
#include "rods/params.hpp"

namespace rods {
namespace {

std::string file_error(const std::string& path) {
  try {
    params_from_toml_file(path);
  } catch (const ParamError& err) {
    return err.what();
  }
  return "";
}

// Item 4: a directory is not an empty config, and /dev/zero is not read without bound.
TEST(ParamsInput, AConfigMustBeASmallRegularFile) {
  testing::TempDir dir;
  EXPECT_NE(file_error(dir.path()).find("is not a regular file (it is a directory)"), std::string::npos)
      << file_error(dir.path());
  EXPECT_NE(file_error("/dev/zero").find("is not a regular file"), std::string::npos) << file_error("/dev/zero");
  const std::string big = dir / "big.toml";
  testing::write_file(big, std::string(kMaxConfigBytes + 10, '#'));
  EXPECT_NE(file_error(big).find("is larger than 1048576 bytes"), std::string::npos) << file_error(big);
  const std::string good = dir / "good.toml";
  testing::write_file(good, "mu = 0.25\n");
  EXPECT_EQ(params_from_toml_file(good).mu, 0.25);
}

}  // namespace
}  // namespace rods
