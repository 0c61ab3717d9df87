// The binary streams of models and checkpoints (core/serialize.h): values round-trip, and a
// corrupt size field is an InputError for a truncated stream, found without allocating the size
// it claims (a regression of the model-file and checkpoint fuzz targets: a flipped size byte made
// the reader ask for gigabytes).

#include "core/serialize.h"

#include <gtest/gtest.h>

#include <sstream>
#include <string>
#include <vector>

#include "core/error.h"

namespace rlsf {
namespace {

TEST(BinaryStreams, ValuesRoundTrip) {
  std::ostringstream out;
  BinaryWriter writer(out);
  writer.Tag("section");
  writer.Pod<std::int32_t>(-7);
  const std::vector<double> big(300000, 0.25);  // more than one block of the reader
  writer.Vector(big);
  writer.String("name");
  std::istringstream in(out.str());
  BinaryReader reader(in, "test stream");
  reader.ExpectTag("section");
  EXPECT_EQ(reader.Pod<std::int32_t>("value"), -7);
  EXPECT_EQ(reader.Vector<double>("values"), big);
  EXPECT_EQ(reader.String("name"), "name");
}

TEST(BinaryStreams, AHugeSizeFieldIsATruncatedStreamNotAnAllocation) {
  std::ostringstream out;
  BinaryWriter writer(out);
  writer.Pod<std::uint64_t>(std::uint64_t{1} << 33);  // 2^33 doubles: 64 GiB, more than the RAM
  writer.Pod<double>(1.0);
  std::istringstream in(out.str());
  BinaryReader reader(in, "model file m.bin");
  try {
    reader.Vector<double>("weights");
    FAIL() << "no error";
  } catch (const InputError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("m.bin"), std::string::npos) << what;
    EXPECT_NE(what.find("weights"), std::string::npos) << what;
  }
  // Above the reader's own bound: refused before anything is read.
  std::ostringstream over;
  BinaryWriter(over).Pod<std::uint64_t>(~std::uint64_t{0});
  std::istringstream over_in(over.str());
  BinaryReader over_reader(over_in, "checkpoint c.ckpt");
  EXPECT_THROW(over_reader.Vector<float>("features"), InputError);
}

}  // namespace
}  // namespace rlsf
