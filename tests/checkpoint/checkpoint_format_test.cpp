// The checkpoint format: round trips, exact continuation in one process, the corruption
// battery, content invariants and the version-1 fixture.
#include <gtest/gtest.h>
#include <xxhash.h>

#include <cmath>
#include <cstring>
#include <limits>

#include "rods/build_id.hpp"
#include "rods/checkpoint.hpp"
#include "rods/world.hpp"
#include "../support/temp_dir.hpp"
#include "../support/test_world.hpp"

namespace rods {
namespace {

using testing::TempDir;

// Little-endian fields of the envelope (rods/checkpoint.hpp), for crafting damaged files.
std::uint32_t u32_at(const std::string& b, std::size_t at) {
  std::uint32_t v = 0;
  for (int k = 0; k < 4; ++k) v |= static_cast<std::uint32_t>(static_cast<unsigned char>(b[at + k])) << (8 * k);
  return v;
}
void put_u32_at(std::string& b, std::size_t at, std::uint32_t v) {
  for (int k = 0; k < 4; ++k) b[at + k] = static_cast<char>((v >> (8 * k)) & 0xffu);
}
void put_u64_at(std::string& b, std::size_t at, std::uint64_t v) {
  for (int k = 0; k < 8; ++k) b[at + k] = static_cast<char>((v >> (8 * k)) & 0xffu);
}
std::size_t header_bytes(const std::string& b) { return u32_at(b, 12); }

// Recomputes both checksums after an edit, so the edit reaches the later checks.
void reseal(std::string& b) {
  const std::size_t h = header_bytes(b);
  put_u64_at(b, 16, b.size() - h);
  put_u64_at(b, 24, XXH3_64bits(b.data() + h, b.size() - h));
  put_u64_at(b, h - 8, XXH3_64bits(b.data(), h - 8));
}


// The state after t = 4 in the small channel, computed once.
const Checkpoint& sample_checkpoint() {
  static const Checkpoint ckpt = [] {
    World world(testing::small_channel());
    world.run_until(4.0);
    Checkpoint c = make_checkpoint(world);
    c.extensions["test.note"] = "hello";
    c.extensions["batch.schedule"] = "applied=0\n";
    return c;
  }();
  return ckpt;
}

// ---- Round trips ---------------------------------------------------------------------------------

TEST(CheckpointFormat, RoundTripKeepsStateParamsAndExtensions) {
  const Checkpoint& ckpt = sample_checkpoint();
  ASSERT_GT(ckpt.state.rods.size(), 30u);
  CheckpointInfo info;
  const Checkpoint back = checkpoint_from_bytes(checkpoint_bytes(ckpt), "memory", &info);
  EXPECT_EQ(state_hash(back.state), state_hash(ckpt.state));
  EXPECT_TRUE(changed_params(ckpt.params, back.params).empty());
  EXPECT_EQ(back.extensions, ckpt.extensions);
  EXPECT_EQ(info.format_version, kCheckpointFormatVersion);
  EXPECT_EQ(info.build_id, rods::build_id());
  EXPECT_EQ(info.step, ckpt.state.step);
  EXPECT_EQ(info.rods, ckpt.state.rods.size());
  EXPECT_EQ(info.state_hash, state_hash(ckpt.state));
  // Every counter, not just what the hash covers.
  EXPECT_EQ(back.state.time, ckpt.state.time);
  EXPECT_EQ(back.state.next_id, ckpt.state.next_id);
  EXPECT_EQ(back.state.divisions, ckpt.state.divisions);
  EXPECT_EQ(back.state.sample_origin, ckpt.state.sample_origin);
}

// A value of the parameter other than its default and within its range.
ParamValue other_value(const ParamSpec& spec, const ParamValue& now) {
  switch (spec.type) {
    case ParamType::kBool: return !std::get<bool>(now);
    case ParamType::kEnum:
      return std::string(std::get<std::string>(now) == spec.choices[0] ? spec.choices[1] : spec.choices[0]);
    case ParamType::kInt: {
      const std::int64_t v = std::get<std::int64_t>(now);
      return static_cast<double>(v + 1) <= spec.max ? v + 1 : v - 1;
    }
    case ParamType::kReal: {
      const double v = std::get<double>(now);
      const double up = v == 0.0 ? std::min(spec.max, 0.015625) : v * 1.0625;
      return up <= spec.max ? up : v * 0.9375;
    }
  }
  return now;
}

// Every parameter of the table, each changed on its own (so each passes validation with the
// others at their defaults), comes back bit for bit. New parameters are covered automatically.
TEST(CheckpointFormat, EveryParameterRoundTrips) {
  for (const ParamSpec& spec : param_specs()) {
    SCOPED_TRACE(std::string(spec.name));
    Params p;
    set_param(p, spec.name, other_value(spec, get_param(p, spec.name)));
    ASSERT_EQ(changed_params(Params{}, p), std::vector<std::string>{std::string(spec.name)});
    validate(p);
    const Checkpoint back = checkpoint_from_bytes(checkpoint_bytes(Checkpoint{p, WorldState{}, {}}), "memory");
    EXPECT_TRUE(changed_params(p, back.params).empty());
  }
}

// Many at once, with values that need all 17 digits.
TEST(CheckpointFormat, ChangedParametersRoundTripTogether) {
  Params p;
  p.Lx = 31.5; p.Lz = 47.25; p.length_includes_caps = false;
  p.a = 1.25; p.ell0 = 3.5; p.growth_rate_cv = 0.05; p.division_length_cv = 0.15;
  p.division_kick = 0.01; p.k_n = 1.5e6; p.gamma_n = 200.5; p.gamma_t = 190.25;
  p.nu_cc = 0.1; p.nu_cw = 0.2; p.alpha = 1.0; p.growth_velocity_in_contacts = false;
  p.contact_rule = ContactRule::kSphereChain; p.contact_sphere_spacing = 0.3;
  p.mu = 0.123456789012345678; p.rotational_drag = false; p.mass_model = MassModel::kVolume;
  p.dt = 1.0e-4; p.max_overlap = 0.25; p.neighbour_skin = 0.75; p.N0 = 12;
  p.seed = 1234567890123LL; p.sample_interval = 0.2; p.stress_grid_nx = 7;
  p.stress_grid_nz = 9; p.profile_bins = 33; p.threads = 3;
  p.snapshot_interval = 2.5; p.field_interval = 0.5;
  validate(p);
  const Checkpoint back = checkpoint_from_bytes(checkpoint_bytes(Checkpoint{p, WorldState{}, {}}), "memory");
  EXPECT_TRUE(changed_params(p, back.params).empty());
  EXPECT_EQ(back.params.mu, p.mu);  // bit for bit
  EXPECT_EQ(back.params.seed, p.seed);
}

TEST(CheckpointFormat, PayloadUnder200BytesPerRod) {
  Checkpoint ckpt;
  ckpt.params = testing::small_channel();
  for (int i = 0; i < 5000; ++i) {
    Rod r;
    r.id = i;
    r.x = 0.001 * i - 2.5;
    r.length = 5;
    r.growth_rate = 1;
    r.division_length = 8;
    ckpt.state.rods.push_back(r);
  }
  ckpt.state.next_id = 5000;
  const std::string bytes = checkpoint_bytes(ckpt);
  EXPECT_LT(static_cast<double>(bytes.size()) / 5000.0, 200.0);
  EXPECT_GE(bytes.size(), 5000u * 15u * 8u);  // 15 columns of 8 bytes: nothing was dropped
  EXPECT_EQ(checkpoint_from_bytes(bytes, "memory").state.rods.size(), 5000u);
}

// ---- Exact continuation in one process -----------------------------------------------------------

// 2N steps straight vs N steps, checkpoint bytes, a new World from them with another thread
// count, N steps. μ changes once before the checkpoint (so the stored params must carry it) and
// once inside the second interval; divisions and removals happen in both halves.
TEST(CheckpointContinuation, SplitRunMatchesStraightRun) {
  const double t_split = 4.0, t_mu1 = 2.0, t_mu2 = 5.0, t_end = 6.0;
  auto with_mu = [](Params p, double mu) { p.mu = mu; return p; };

  Params p1 = testing::small_channel();
  p1.threads = 1;
  World straight(p1);
  straight.run_until(t_mu1);
  straight.set_params(with_mu(straight.params(), 0.3));
  straight.run_until(t_split);
  const WorldState at_split = straight.state();
  straight.run_until(t_mu2);
  straight.set_params(with_mu(straight.params(), 0.05));
  straight.run_until(t_end);
  ASSERT_GT(straight.state().divisions, at_split.divisions);
  ASSERT_GT(straight.state().exits_low + straight.state().exits_high,
            at_split.exits_low + at_split.exits_high);
  ASSERT_GT(at_split.exits_low + at_split.exits_high, 0);

  World first(p1);
  first.run_until(t_mu1);
  first.set_params(with_mu(first.params(), 0.3));
  first.run_until(t_split);
  ASSERT_EQ(first.state_hash(), state_hash(at_split));
  const std::string bytes = checkpoint_bytes(make_checkpoint(first));

  Checkpoint loaded = checkpoint_from_bytes(bytes, "memory");
  EXPECT_EQ(loaded.params.mu, 0.3);
  loaded.params.threads = 2;
  World second(loaded.params, std::move(loaded.state));
  second.run_until(t_mu2);
  second.set_params(with_mu(second.params(), 0.05));
  second.run_until(t_end);
  EXPECT_EQ(hash_hex(second.state_hash()), hash_hex(straight.state_hash()));
  EXPECT_EQ(second.state().step, straight.state().step);
}

// The continuation test can fail: restoring with the wrong μ diverges.
TEST(CheckpointContinuation, WrongParametersDiverge) {
  Params p = testing::small_channel();
  World straight(p);
  straight.run_until(4.0);
  Checkpoint ckpt = checkpoint_from_bytes(checkpoint_bytes(make_checkpoint(straight)), "memory");
  straight.run_until(5.0);
  ckpt.params.mu = 0.1000001;
  World other(ckpt.params, std::move(ckpt.state));
  other.run_until(5.0);
  EXPECT_NE(other.state_hash(), straight.state_hash());
}

// ---- Corruption battery: each damage has its own kind and message, and names the file --------

class CheckpointCorruption : public ::testing::Test {
 protected:
  void SetUp() override { good_ = checkpoint_bytes(sample_checkpoint()); }

  // Writes `bytes` to a file and loads it, expecting a rejection of `kind` whose message names
  // the file and contains `phrase`.
  void expect_rejected(const std::string& bytes, CheckpointErrorKind kind, const std::string& phrase,
                       const std::string& label) {
    SCOPED_TRACE(label);
    const std::string path = dir_ / ("case-" + std::to_string(++cases_) + ".rods");
    testing::write_file(path, bytes);
    try {
      read_checkpoint(path);
      ADD_FAILURE() << "accepted a damaged checkpoint: " << label;
    } catch (const CheckpointError& err) {
      EXPECT_EQ(to_string(err.kind()), std::string(to_string(kind))) << err.what();
      EXPECT_NE(std::string(err.what()).find(path), std::string::npos) << err.what();
      EXPECT_NE(std::string(err.what()).find(phrase), std::string::npos) << err.what();
    }
  }

  std::string good_;
  TempDir dir_;
  int cases_ = 0;
};

TEST_F(CheckpointCorruption, GoodFileLoads) {
  const std::string path = dir_ / "good.rods";
  testing::write_file(path, good_);
  EXPECT_EQ(state_hash(read_checkpoint(path).state), state_hash(sample_checkpoint().state));
}

TEST_F(CheckpointCorruption, EmptyFile) {
  expect_rejected("", CheckpointErrorKind::kEmpty, "empty file", "empty");
}

TEST_F(CheckpointCorruption, MissingFile) {
  const std::string path = dir_ / "nope.rods";
  try {
    read_checkpoint(path);
    ADD_FAILURE();
  } catch (const CheckpointError& err) {
    EXPECT_EQ(err.kind(), CheckpointErrorKind::kMissing);
    EXPECT_NE(std::string(err.what()).find(path), std::string::npos);
    EXPECT_NE(std::string(err.what()).find("No such file"), std::string::npos) << err.what();
  }
}

TEST_F(CheckpointCorruption, TruncatedAtSeveralPoints) {
  const std::size_t h = header_bytes(good_);
  expect_rejected(good_.substr(0, 5), CheckpointErrorKind::kTruncated, "truncated inside the header", "in magic");
  expect_rejected(good_.substr(0, 12), CheckpointErrorKind::kTruncated, "truncated inside the header", "in version");
  expect_rejected(good_.substr(0, h - 1), CheckpointErrorKind::kTruncated, "truncated inside the header", "before header checksum");
  expect_rejected(good_.substr(0, h), CheckpointErrorKind::kTruncated, "the payload has 0 of", "no payload");
  expect_rejected(good_.substr(0, h + 100), CheckpointErrorKind::kTruncated, "the payload has 100 of", "early payload");
  expect_rejected(good_.substr(0, good_.size() / 2), CheckpointErrorKind::kTruncated, "truncated: the payload has", "half");
  expect_rejected(good_.substr(0, good_.size() - 1), CheckpointErrorKind::kTruncated, "truncated: the payload has", "last byte");
}

TEST_F(CheckpointCorruption, FlippedByteInHeader) {
  const std::size_t h = header_bytes(good_);
  auto flipped = [&](std::size_t at) {
    std::string b = good_;
    b[at] = static_cast<char>(b[at] ^ 0x5a);
    return b;
  };
  expect_rejected(flipped(3), CheckpointErrorKind::kWrongMagic, "not a rods checkpoint", "magic");
  for (std::size_t at : {std::size_t{8}, std::size_t{10}, std::size_t{17}, std::size_t{25},
                         std::size_t{33}, std::size_t{40}, h - 8, h - 1}) {
    expect_rejected(flipped(at), CheckpointErrorKind::kCorruptHeader, "header checksum mismatch",
                    "header byte " + std::to_string(at));
  }
  // The header length itself: either impossible or pointing at the wrong checksum.
  expect_rejected(flipped(12), CheckpointErrorKind::kCorruptHeader, "corrupt header", "header length");
}

TEST_F(CheckpointCorruption, FlippedByteInPayload) {
  const std::size_t h = header_bytes(good_);
  for (std::size_t at : {h, h + 7, h + 200, (h + good_.size()) / 2, good_.size() - 9, good_.size() - 1}) {
    std::string b = good_;
    b[at] = static_cast<char>(b[at] ^ 0x01);
    expect_rejected(b, CheckpointErrorKind::kCorruptPayload, "payload checksum mismatch",
                    "payload byte " + std::to_string(at));
  }
}

TEST_F(CheckpointCorruption, WrongMagic) {
  expect_rejected("Lx = 20\nLz = 20\n", CheckpointErrorKind::kWrongMagic, "instead of the magic",
                  "a TOML file");
  std::string b = good_;
  std::memcpy(b.data(), "RODSCKPU", 8);
  expect_rejected(b, CheckpointErrorKind::kWrongMagic, "starts with \"RODSCKPU\"", "near miss");
  expect_rejected(std::string("\x89PNG\r\n\x1a\n", 8) + std::string(100, '\0'),
                  CheckpointErrorKind::kWrongMagic, "\\x89PNG", "binary");
}

TEST_F(CheckpointCorruption, FutureVersion) {
  std::string b = good_;
  put_u32_at(b, 8, kCheckpointFormatVersion + 1);
  reseal(b);
  expect_rejected(b, CheckpointErrorKind::kFutureVersion,
                  "format version " + std::to_string(kCheckpointFormatVersion + 1) + " is newer",
                  "version + 1");
  put_u32_at(b, 8, 0);
  reseal(b);
  expect_rejected(b, CheckpointErrorKind::kCorruptHeader, "format version 0", "version 0");
}

TEST_F(CheckpointCorruption, TrailingBytes) {
  expect_rejected(good_ + "xyz", CheckpointErrorKind::kCorruptPayload, "3 unexpected bytes", "trailing");
}

TEST_F(CheckpointCorruption, SealedGarbagePayloadDoesNotDecode) {
  const std::size_t h = header_bytes(good_);
  std::string b = good_.substr(0, h) + std::string(500, '\x07');
  reseal(b);
  expect_rejected(b, CheckpointErrorKind::kCorruptPayload, "not start with a Boost binary archive",
                  "garbage");
  // A payload cut short of its last field, with valid checksums.
  std::string cut = good_.substr(0, good_.size() - 4);
  reseal(cut);
  expect_rejected(cut, CheckpointErrorKind::kCorruptPayload, "payload does not decode", "short payload");
}

// A length field that passed the checksum but promises more than the payload holds is refused
// before anything is allocated.
TEST_F(CheckpointCorruption, ImpossibleLengthIsRefusedBeforeAllocating) {
  // The id column's length follows the column count 15 (u32) of the rod store.
  const std::uint64_t n = sample_checkpoint().state.rods.size();
  std::string pattern("\x0f\0\0\0", 4);
  for (int k = 0; k < 8; ++k) pattern += static_cast<char>((n >> (8 * k)) & 0xffu);
  std::string b = good_;
  const std::size_t at = b.find(pattern, header_bytes(b));
  ASSERT_NE(at, std::string::npos);
  put_u64_at(b, at + 4, 0x0707070707070707ull);
  reseal(b);
  expect_rejected(b, CheckpointErrorKind::kCorruptPayload, "runs past the end of the payload",
                  "huge column");
}

TEST_F(CheckpointCorruption, RecordedHashMustMatch) {
  std::string b = good_;
  b[b.size() - 1] = static_cast<char>(b[b.size() - 1] ^ 0x10);  // the recorded state hash
  reseal(b);
  expect_rejected(b, CheckpointErrorKind::kInvalidContent, "differs from the recorded", "hash");
}

// ---- Content invariants: checked before anything is used ------------------------------------------

class CheckpointInvariants : public CheckpointCorruption {
 protected:
  void expect_invalid(const Checkpoint& ckpt, const std::string& phrase) {
    expect_rejected(checkpoint_bytes(ckpt), CheckpointErrorKind::kInvalidContent, phrase, phrase);
  }
};

TEST_F(CheckpointInvariants, NonFiniteValue) {
  Checkpoint c = sample_checkpoint();
  c.state.rods.vx[3] = std::numeric_limits<double>::quiet_NaN();
  expect_invalid(c, "non-finite");
  c = sample_checkpoint();
  c.state.time = std::numeric_limits<double>::infinity();
  expect_invalid(c, "not finite");
}

TEST_F(CheckpointInvariants, DuplicateIds) {
  Checkpoint c = sample_checkpoint();
  c.state.rods.id[5] = c.state.rods.id[4];
  expect_invalid(c, "unique");
}

TEST_F(CheckpointInvariants, InconsistentCounts) {
  Checkpoint c = sample_checkpoint();
  c.state.rods.z.pop_back();
  expect_invalid(c, "different lengths");
  c = sample_checkpoint();
  c.state.next_id = c.state.rods.id.back();
  expect_invalid(c, "next_id");
  c = sample_checkpoint();
  c.state.divisions = -1;
  expect_invalid(c, "negative counters");
}

TEST_F(CheckpointInvariants, InvalidParameters) {
  Checkpoint c = sample_checkpoint();
  c.params.dt = -1.0;
  expect_invalid(c, "parameter 'dt'");
  c = sample_checkpoint();
  c.params.sample_interval = c.params.dt / 2;
  expect_invalid(c, "sample_interval");
}

// ---- Files ---------------------------------------------------------------------------------------

TEST(CheckpointFile, WriteAndReadBack) {
  TempDir dir;
  const std::string path = dir / "a.rods";
  const std::size_t n = write_checkpoint(path, sample_checkpoint());
  EXPECT_EQ(n, std::filesystem::file_size(path));
  EXPECT_EQ(state_hash(read_checkpoint(path).state), state_hash(sample_checkpoint().state));
  EXPECT_FALSE(std::filesystem::exists(dir / ".a.rods.tmp"));
}

TEST(CheckpointFile, WriteIntoMissingDirectoryFailsNamingTheFile) {
  TempDir dir;
  const std::string path = dir / "no/such/dir/a.rods";
  try {
    write_checkpoint(path, sample_checkpoint());
    ADD_FAILURE();
  } catch (const CheckpointWriteError& err) {
    EXPECT_NE(std::string(err.what()).find("no/such/dir/.a.rods.tmp"), std::string::npos) << err.what();
    EXPECT_NE(std::string(err.what()).find("No such file"), std::string::npos) << err.what();
  }
}

// ---- The version-1 fixture -----------------------------------------------------------------------
//
// fixtures/v1-small-t5.rods was written by rodd at format version 1 (fixtures/README.md). It is
// never regenerated: it is the file every later build must still read.

TEST(CheckpointFixture, Version1StillLoadsWithItsHash) {
  const std::string path = std::string(RODS_CHECKPOINT_FIXTURES) + "/v1-small-t5.rods";
  CheckpointInfo info;
  Checkpoint ckpt = read_checkpoint(path, &info);
  EXPECT_EQ(info.format_version, 1u);
  EXPECT_EQ(hash_hex(state_hash(ckpt.state)), "0e4fa1745fbe579b");
  EXPECT_EQ(ckpt.state.step, 25000);
  EXPECT_EQ(ckpt.params.Lx, 20.0);
  EXPECT_EQ(ckpt.params.Lz, 20.0);
  EXPECT_EQ(ckpt.params.mu, 0.3);  // changed at t = 2 by --set 2:mu=0.3
  EXPECT_TRUE(ckpt.extensions.count("batch.schedule"));
  // Written before the division-noise switches existed: it continues without division noise,
  // whatever today's defaults are (a restart continues the model it was started with).
  EXPECT_EQ(ckpt.params.division_kick_tip, 0.0);
  EXPECT_FALSE(ckpt.params.division_kick_about_inner_cap);
  EXPECT_EQ(ckpt.params.division_kick_room, kUnlimitedKickRoom);
  EXPECT_EQ(ckpt.params.division_spin, 0.0);
  EXPECT_EQ(ckpt.params.growth_arrest_overlap, 0.0);
  EXPECT_FALSE(ckpt.params.division_under_load);
  EXPECT_EQ(ckpt.params.contact_rule, ContactRule::kClosestPoints);  // also written before it existed
  EXPECT_EQ(ckpt.params.spatial_sort_interval, 0);  // and before the spatial sort: id order
  EXPECT_FALSE(ckpt.params.contact_scales_with_growth);  // and fixed contacts, as it was run
  // And it is a state the engine accepts and runs on.
  World world(ckpt.params, std::move(ckpt.state));
  world.run_steps(100);
  EXPECT_EQ(world.state().step, 25100);
}

}  // namespace
}  // namespace rods
