#include "common/memory/memory_file.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <filesystem>

#include "common/base/atomic_file.h"
#include "idl/proto/shoal/memory.pb.h"

namespace shoal::memory {
namespace {

MemoryFile Sample(bool poses) {
  MemoryFile m;
  m.header = {3, "purposeful", "explore stationary", 42, 0.02, "2026-12-13T00:00:00Z", "test"};
  for (int i = 0; i < 50; ++i) {
    SensorActionPair p;
    p.left = 0.1 * i + 1.0 / 3.0;
    p.right = std::sqrt(2.0) * i;
    p.intensity = 0.5 * (p.left + p.right);
    p.action = static_cast<int8_t>(i % 3 - 1);
    p.turn = -0.0628318530717958 * p.action;
    p.speed = 1.2;
    p.tick = 100 + static_cast<uint64_t>(i);
    p.time = 0.02 * i;
    p.has_pose = poses;
    p.x = poses ? std::cos(i) : 0;
    p.y = poses ? std::sin(i) : 0;
    p.heading = poses ? 0.1 * i : 0;
    m.pairs.push_back(p);
  }
  return m;
}

void ExpectSame(const MemoryFile& a, const MemoryFile& b) {
  EXPECT_EQ(a.header.robot, b.header.robot);
  EXPECT_EQ(a.header.controller, b.header.controller);
  EXPECT_EQ(a.header.scenario, b.header.scenario);
  EXPECT_EQ(a.header.seed, b.header.seed);
  EXPECT_EQ(a.header.dt, b.header.dt);
  ASSERT_EQ(a.pairs.size(), b.pairs.size());
  for (size_t i = 0; i < a.pairs.size(); ++i) {
    const auto &p = a.pairs[i], &q = b.pairs[i];
    EXPECT_EQ(0, std::memcmp(&p.left, &q.left, sizeof(double)));  // bit for bit
    EXPECT_EQ(p.right, q.right);
    EXPECT_EQ(p.intensity, q.intensity);
    EXPECT_EQ(p.action, q.action);
    EXPECT_EQ(p.turn, q.turn);
    EXPECT_EQ(p.tick, q.tick);
    EXPECT_EQ(p.time, q.time);
    EXPECT_EQ(p.has_pose, q.has_pose);
    EXPECT_EQ(p.x, q.x);
    EXPECT_EQ(p.heading, q.heading);
  }
}

std::string ErrorOf(const std::string& bytes) {
  try {
    DecodeMemory(bytes, "m.pb");
  } catch (const MemoryFileError& e) {
    return e.what();
  }
  return "";
}

// Re-wraps a modified record with a valid envelope, so the value checks are reached.
std::string Rewrap(const std::string& bytes, void (*edit)(proto::MemoryRecord*)) {
  proto::MemoryRecord r;
  EXPECT_TRUE(r.ParseFromString(bytes.substr(24)));
  edit(&r);
  std::string payload = r.SerializeAsString();
  std::string out = bytes.substr(0, 12);
  for (int i = 0; i < 8; ++i) out.push_back(static_cast<char>((payload.size() >> (8 * i)) & 0xff));
  const uint32_t crc = Crc32(payload.data(), payload.size());
  for (int i = 0; i < 4; ++i) out.push_back(static_cast<char>((crc >> (8 * i)) & 0xff));
  return out + payload;
}

TEST(MemoryFile, RoundTripIsExact) {
  for (bool poses : {false, true}) {
    const MemoryFile m = Sample(poses);
    const std::string bytes = EncodeMemory(m);
    const MemoryFile back = DecodeMemory(bytes, "m.pb");
    ExpectSame(m, back);
    EXPECT_EQ(EncodeMemory(back), bytes);
  }
}

TEST(MemoryFile, SavesAtomicallyAndLoads) {
  const auto dir = std::filesystem::temp_directory_path() / ("shoal-mem-" + std::to_string(::getpid()));
  const std::string path = (dir / "m.pb").string();
  SaveMemory(path, Sample(true));
  ExpectSame(LoadMemory(path), Sample(true));
  EXPECT_THROW(LoadMemory((dir / "none.pb").string()), MemoryFileError);
  std::filesystem::remove_all(dir);
}

TEST(MemoryFile, Crc32IsTheIeeeOne) {
  EXPECT_EQ(Crc32("123456789", 9), 0xcbf43926u);  // the standard check value
}

TEST(MemoryFile, DamagedFilesAreRefusedWithTheReason) {
  const std::string good = EncodeMemory(Sample(true));
  EXPECT_NE(ErrorOf(good.substr(0, good.size() - 7)).find("truncated: header says"), std::string::npos);
  EXPECT_NE(ErrorOf(good.substr(0, 10)).find("truncated: 10 bytes"), std::string::npos);
  EXPECT_NE(ErrorOf(good + "x").find("trailing bytes"), std::string::npos);
  std::string flipped = good;
  flipped[good.size() / 2] ^= 0x10;
  EXPECT_NE(ErrorOf(flipped).find("checksum mismatch"), std::string::npos);
  std::string version = good;
  version[8] = 7;
  EXPECT_NE(ErrorOf(version).find("format version 7: this build reads version 1"), std::string::npos);
  EXPECT_NE(ErrorOf("PNG....................................").find("not a shoal memory file"), std::string::npos);
  EXPECT_NE(ErrorOf(Rewrap(good, [](proto::MemoryRecord* r) { r->set_left(3, NAN); })).find("left[3] = nan"),
            std::string::npos);
  EXPECT_NE(ErrorOf(Rewrap(good, [](proto::MemoryRecord* r) { r->set_action(5, 2); }))
                .find("action[5] = 2: expected -1 (left), 0 (straight) or 1 (right)"),
            std::string::npos);
  EXPECT_NE(ErrorOf(Rewrap(good, [](proto::MemoryRecord* r) { r->mutable_right()->RemoveLast(); }))
                .find("right has 49 values; left has 50"),
            std::string::npos);
  EXPECT_NE(ErrorOf(Rewrap(good, [](proto::MemoryRecord* r) { r->set_tick(9, 1); })).find("older than pair 8"),
            std::string::npos);
}

TEST(MemoryFile, CsvHasAHeaderAndOneRowPerPair) {
  const std::string csv = MemoryCsv(Sample(true));
  EXPECT_EQ(csv.rfind("tick,time,left,intensity,right,action,turn,speed,x,y,heading\n", 0), 0u);
  EXPECT_EQ(std::count(csv.begin(), csv.end(), '\n'), 51);
}

TEST(MergeMemoriesTest, LaterMemoriesFollowAfterATwoTickGapAndADifferentDtIsRefused) {
  MemoryFile a, b;
  a.header.controller = "purposeful";
  b.header.controller = "random";
  a.header.recorder = "shoal explore";
  for (uint64_t t = 0; t < 3; ++t) a.pairs.push_back({.left = 1, .tick = 10 + t, .time = 0.2 + 0.02 * static_cast<double>(t)});
  for (uint64_t t = 0; t < 2; ++t) b.pairs.push_back({.left = 2, .tick = 500 + t, .time = 9 + 0.02 * static_cast<double>(t)});
  const MemoryFile m = MergeMemories({a, b}, {"a.pb", "b.pb"});
  ASSERT_EQ(m.pairs.size(), 5u);
  EXPECT_EQ(m.pairs[3].tick, 12u + 2u);  // a gap of one missing tick
  EXPECT_EQ(m.pairs[4].tick, 15u);
  EXPECT_DOUBLE_EQ(m.pairs[3].time, 0.24 + 2 * 0.02);
  EXPECT_EQ(m.pairs[3].left, 2);
  EXPECT_EQ(m.header.controller, "purposeful + random");
  EXPECT_EQ(m.header.recorder, "shoal explore (merged)");
  b.header.dt = 0.05;
  try {
    MergeMemories({a, b}, {"a.pb", "b.pb"});
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_EQ(std::string(e.what()).rfind("b.pb: dt 0.050000 s differs from a.pb's 0.020000 s", 0), 0u) << e.what();
  }
}

}  // namespace
}  // namespace shoal::memory
