#include "rods/proto/line_reader.hpp"

#include <gtest/gtest.h>

#include <random>
#include <string>
#include <vector>

namespace rods::proto {
namespace {

// Drains every ready event; overflow reports become "<too long>".
std::vector<std::string> drain(LineReader& reader) {
  std::vector<std::string> out;
  while (auto event = reader.next()) {
    out.push_back(event->is_line() ? event->text : "<too long>");
  }
  return out;
}

using Lines = std::vector<std::string>;

TEST(LineReader, SplitsOneChunkHoldingSeveralLines) {
  LineReader reader;
  reader.feed("{\"a\":1}\n{\"b\":2}\n{\"c\":3}\n");
  EXPECT_EQ(drain(reader), (Lines{"{\"a\":1}", "{\"b\":2}", "{\"c\":3}"}));
  EXPECT_EQ(reader.partial_bytes(), 0u);
}

TEST(LineReader, HoldsAPartialLineUntilItsNewline) {
  LineReader reader;
  reader.feed("{\"jsonrpc\":");
  EXPECT_FALSE(reader.next().has_value());
  EXPECT_EQ(reader.partial_bytes(), 11u);
  reader.feed("\"2.0\"}");
  EXPECT_FALSE(reader.next().has_value());
  reader.feed("\n{\"x\"");
  EXPECT_EQ(drain(reader), (Lines{"{\"jsonrpc\":\"2.0\"}"}));
  EXPECT_EQ(reader.partial_bytes(), 4u);
}

TEST(LineReader, AssemblesALineFedOneByteAtATime) {
  LineReader reader;
  const std::string text = "first\r\nsecond\n";
  for (char c : text) reader.feed(std::string_view(&c, 1));
  EXPECT_EQ(drain(reader), (Lines{"first", "second"}));
}

TEST(LineReader, StripsCrLfButKeepsOtherCarriageReturns) {
  LineReader reader;
  reader.feed("a\r\nb\rc\n\r\n");
  EXPECT_EQ(drain(reader), (Lines{"a", "b\rc", ""}));
}

TEST(LineReader, CrAndLfInSeparateChunks) {
  LineReader reader;
  reader.feed("abc\r");
  EXPECT_FALSE(reader.next().has_value());
  reader.feed("\n");
  EXPECT_EQ(drain(reader), (Lines{"abc"}));
}

TEST(LineReader, YieldsEmptyLinesWhichAreBlank) {
  LineReader reader;
  reader.feed("\n \t\nx\n");
  const Lines lines = drain(reader);
  ASSERT_EQ(lines, (Lines{"", " \t", "x"}));
  EXPECT_TRUE(is_blank_line(lines[0]));
  EXPECT_TRUE(is_blank_line(lines[1]));
  EXPECT_FALSE(is_blank_line(lines[2]));
  EXPECT_FALSE(is_blank_line(" {}"));
}

TEST(LineReader, AcceptsALineOfExactlyTheLimit) {
  LineReader reader(16);
  reader.feed(std::string(16, 'x') + "\n");
  reader.feed(std::string(16, 'y') + "\r\n");  // the "\r" does not count
  EXPECT_EQ(drain(reader), (Lines{std::string(16, 'x'), std::string(16, 'y')}));
}

TEST(LineReader, DefaultLimitIsTheProtocolLimit) {
  LineReader reader;
  EXPECT_EQ(reader.max_line_bytes(), kMaxLineBytes);
  EXPECT_EQ(kMaxLineBytes, 65536u);
  reader.feed(std::string(kMaxLineBytes, 'x') + "\n" + std::string(kMaxLineBytes + 1, 'y') + "\n");
  EXPECT_EQ(drain(reader), (Lines{std::string(kMaxLineBytes, 'x'), "<too long>"}));
}

TEST(LineReader, ReportsAnOverlongLineOnceAndBeforeItsNewline) {
  LineReader reader(16);
  reader.feed(std::string(17, 'x'));  // no newline yet: the limit is already passed
  EXPECT_EQ(drain(reader), (Lines{"<too long>"}));
  EXPECT_TRUE(reader.discarding());
  reader.feed(std::string(1000, 'x'));  // more of the same line: no second report
  reader.feed(std::string(1000, 'x'));
  EXPECT_TRUE(drain(reader).empty());
  EXPECT_EQ(reader.partial_bytes(), 0u);
  reader.feed("tail\nnext\n");  // the rest up to "\n" is dropped; reading resumes after it
  EXPECT_EQ(drain(reader), (Lines{"next"}));
  EXPECT_FALSE(reader.discarding());
}

TEST(LineReader, OverlongLineInsideOneChunkKeepsItsNeighbours) {
  LineReader reader(8);
  reader.feed("short\n" + std::string(9, 'x') + "\nafter\n");
  EXPECT_EQ(drain(reader), (Lines{"short", "<too long>", "after"}));
}

TEST(LineReader, CarriageReturnDoesNotExtendTheLimitUnlessANewlineFollows) {
  LineReader reader(8);
  reader.feed(std::string(8, 'x') + "\r");  // could still be a CRLF: wait
  EXPECT_TRUE(drain(reader).empty());
  reader.feed("y\n");  // it was not: 10 bytes of content
  EXPECT_EQ(drain(reader), (Lines{"<too long>"}));

  LineReader second(8);
  second.feed(std::string(8, 'x') + "\r\r\n");  // content is 9 bytes ("x" * 8 + "\r")
  EXPECT_EQ(drain(second), (Lines{"<too long>"}));
}

TEST(LineReader, MemoryStaysBoundedWhileDiscarding) {
  LineReader reader(1024);
  const std::string chunk(64 * 1024, 'z');
  for (int i = 0; i < 160; ++i) reader.feed(chunk);  // 10 MiB without a newline
  EXPECT_EQ(drain(reader), (Lines{"<too long>"}));
  EXPECT_EQ(reader.partial_bytes(), 0u);
  reader.feed("\nok\n");
  EXPECT_EQ(drain(reader), (Lines{"ok"}));
}

TEST(LineReader, ChunkBoundariesDoNotChangeTheLines) {
  // The same stream cut at random places always yields the same events.
  const std::string stream = "alpha\n\nbeta\r\n" + std::string(40, 'L') + "\ngamma\r\n" +
                             std::string(33, 'M') + "\r\ndelta\n";
  const Lines expected = {"alpha", "", "beta", "<too long>", "gamma", "<too long>", "delta"};
  std::mt19937 random(12345);
  for (int trial = 0; trial < 500; ++trial) {
    LineReader reader(32);
    Lines got;
    std::size_t at = 0;
    while (at < stream.size()) {
      const std::size_t size = std::uniform_int_distribution<std::size_t>(1, 12)(random);
      reader.feed(std::string_view(stream).substr(at, size));
      at += size;
      for (auto& line : drain(reader)) got.push_back(line);
    }
    ASSERT_EQ(got, expected) << "trial " << trial;
  }
}

}  // namespace
}  // namespace rods::proto
