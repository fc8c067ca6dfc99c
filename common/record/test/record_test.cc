#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <limits>
#include <regex>
#include <type_traits>

#include "common/base/rng.h"
#include "common/record/recording.h"
#include "common/record/samples.h"
#include "idl/proto/shoal/samples.pb.h"
#include "tests/fuzz/fill.h"

namespace shoal::msg {
namespace {

// Fills every field of a sample from a seeded stream, doubles with all their
// bits (signed zeros, subnormals, NaN payloads) where `any_bits`.
class Filler {
 public:
  Filler(uint64_t seed, bool any_bits) : rng_(seed), any_bits_(any_bits) {}
  template <class C>
  C Scalar() {
    if constexpr (std::is_same_v<C, double>) {
      if (!any_bits_) return static_cast<double>(static_cast<int64_t>(rng_.NextU64() >> 11)) * 1e-7 - 3e8;
      const uint64_t bits = rng_.NextU64();
      double v;
      std::memcpy(&v, &bits, sizeof v);
      return v;
    } else if constexpr (std::is_same_v<C, bool>) {
      return (rng_.NextU64() & 1) != 0;
    } else if constexpr (std::is_enum_v<C>) {
      // Values past the enum's last too, as a broken writer may send them.
      return static_cast<C>(rng_.NextU64() % (any_bits_ ? 1000 : 3));
    } else {
      return static_cast<C>(rng_.NextU64());
    }
  }
  size_t Count() { return rng_.NextU64() % 5; }
  // Any bytes where `any_bits`: a DDS string need not be UTF-8.
  std::string Text() {
    std::string t = "text-" + std::to_string(rng_.NextU64() % 1000);
    if (any_bits_) t += std::string("\xff\xfe\x00\xc3", 4);
    return t;
  }

 private:
  Rng rng_;
  bool any_bits_;
};

}  // namespace
}  // namespace shoal::msg

namespace shoal::record {
namespace {

namespace fs = std::filesystem;

TEST(SamplesTest, SchemaAgreesWithTheWireFieldLists) {
  const std::vector<std::string> bad = CheckSchema();
  for (const auto& b : bad) ADD_FAILURE() << b;
  EXPECT_TRUE(bad.empty());
}

template <class T>
void RoundTrips(uint64_t seed) {
  msg::Filler plain(seed, false), bits(seed, true);
  for (int i = 0; i < 50; ++i) {
    T s;
    Fill(plain, s);
    EXPECT_EQ(Decode<T>(Encode(s)), s) << TypeName(msg::TypeOf<T>::id);
    // NaN != NaN: with any bits, the stored bytes must come back the same.
    T b;
    Fill(bits, b);
    const std::string once = Encode(b);
    EXPECT_EQ(Encode(Decode<T>(once)), once) << TypeName(msg::TypeOf<T>::id);
  }
}

// CheckSchema holds the fields; this holds the enums: a value's number in a
// recording must mean what it means on the wire (idl/shoal.idl), name for
// name and in order.
TEST(SamplesTest, EnumsAreTheIdlsInOrder) {
  std::ifstream in(SHOAL_IDL_FILE);
  const std::string idl((std::istreambuf_iterator<char>(in)), {});
  const std::regex enum_re(R"(enum\s+(\w+)\s*\{([^}]*)\})");
  const auto* file = shoal::samples::SensorReading::descriptor()->file();
  int enums = 0;
  for (std::sregex_iterator it(idl.begin(), idl.end(), enum_re), end; it != end; ++it, ++enums) {
    const std::string name = (*it)[1];
    std::vector<std::string> values;
    const std::string body = (*it)[2];
    const std::regex value_re(R"(\w+)");
    for (std::sregex_iterator v(body.begin(), body.end(), value_re), e; v != e; ++v) values.push_back(v->str());
    const auto* d = file->FindEnumTypeByName(name);
    ASSERT_NE(d, nullptr) << "samples.proto has no enum " << name;
    ASSERT_EQ(static_cast<size_t>(d->value_count()), values.size()) << name;
    for (int i = 0; i < d->value_count(); ++i) {
      EXPECT_EQ(d->value(i)->name(), values[static_cast<size_t>(i)]) << name;
      EXPECT_EQ(d->value(i)->number(), i) << name;
    }
  }
  EXPECT_EQ(enums, file->enum_type_count());
  EXPECT_GE(enums, 7);
}

TEST(SamplesTest, EveryTopicTypeComesBackBitForBit) {
#define RT(T) RoundTrips<msg::T>(0x5eed + static_cast<uint64_t>(msg::TypeId::k##T));
  SHOAL_WIRE_TOPIC_TYPES(RT)
#undef RT
}

TEST(SamplesTest, DoublesKeepSignedZeroAndNanPayload) {
  msg::ActionCommand a;
  a.turn = -0.0;
  const uint64_t nan_bits = 0x7ff8dead0000beefULL;
  std::memcpy(&a.speed, &nan_bits, sizeof nan_bits);
  const msg::ActionCommand b = Decode<msg::ActionCommand>(Encode(a));
  EXPECT_TRUE(std::signbit(b.turn));
  uint64_t got;
  std::memcpy(&got, &b.speed, sizeof got);
  EXPECT_EQ(got, nan_bits);
}

TEST(SamplesTest, AValueTheWireCannotHoldIsRefusedByName) {
  shoal::samples::Controller c;
  c.add_transfer(1);
  c.add_transfer(300);  // the wire's transfer codes are uint8
  try {
    Decode<msg::Controller>(c.SerializeAsString());
    FAIL() << "expected a refusal";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("shoal.samples.Controller.transfer = 300"), std::string::npos) << e.what();
  }
  EXPECT_THROW(Decode<msg::SensorReading>(std::string("\xff\xff\xff", 3)), std::runtime_error);
}

TEST(SamplesTest, TypesAreNamedAsTheSchemaNamesThem) {
  EXPECT_EQ(DescriptorOf(msg::TypeId::kSensorReading)->full_name(), "shoal.samples.SensorReading");
  EXPECT_EQ(TypeNamed("shoal.samples.Controller"), msg::TypeId::kController);
  EXPECT_THROW(TypeNamed("shoal.samples.Nope"), std::invalid_argument);
}

class RecordingTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("shoal_record_test_" + std::to_string(getpid()));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  std::string Path(const char* name) const { return (dir_ / name).string(); }

  // 3 robots x 20 ticks of readings and actions, one controller; robot 2's tick 7 reading is lost.
  std::vector<Sample> WriteSession(const std::string& path) {
    RecordingWriter w(path, MakeHeader({{"shoal/sensor", msg::TypeId::kSensorReading},
                                        {"shoal/action", msg::TypeId::kActionCommand},
                                        {"shoal/controller", msg::TypeId::kController}}),
                      false);
    std::vector<Sample> written;
    auto add = [&](uint32_t topic, int64_t t, std::string payload) {
      w.Add(topic, t, payload);
      written.push_back({topic, t, std::move(payload)});
    };
    msg::Controller c;
    c.robot_id = 1;
    c.version = 3;
    c.weights = {0.5, -0.25};
    add(2, 0, Encode(c));
    for (uint64_t tick = 0; tick < 20; ++tick)
      for (uint32_t r = 1; r <= 3; ++r) {
        const int64_t t = static_cast<int64_t>(tick * 20'000'000 + r);
        msg::SensorReading s;
        s.robot_id = r;
        s.tick = tick;
        s.left = std::sin(static_cast<double>(tick + r));
        if (!(r == 2 && tick == 7)) add(0, t, Encode(s));
        msg::ActionCommand a;
        a.robot_id = r;
        a.tick = tick;
        a.turn = s.left / 3;
        add(1, t + 1000, Encode(a));
      }
    w.Close();
    return written;
  }

  fs::path dir_;
};

TEST_F(RecordingTest, WhatIsWrittenIsReadBackInOrder) {
  const std::string path = Path("a.rec");
  const std::vector<Sample> written = WriteSession(path);
  EXPECT_TRUE(fs::exists(path));
  EXPECT_FALSE(fs::exists(path + ".part"));
  RecordingReader r(path);
  ASSERT_EQ(r.topics().size(), 3u);
  EXPECT_EQ(r.topics()[1].name, "shoal/action");
  EXPECT_EQ(r.topics()[1].type, msg::TypeId::kActionCommand);
  EXPECT_EQ(r.header().format_version(), kFormatVersion);
  // Self-describing: the schema in the header names every payload type.
  ASSERT_EQ(r.header().schema().file_size(), 1);
  EXPECT_EQ(r.header().schema().file(0).package(), "shoal.samples");
  Sample s;
  size_t i = 0;
  while (r.Next(&s)) {
    ASSERT_LT(i, written.size());
    EXPECT_EQ(s.topic, written[i].topic);
    EXPECT_EQ(s.time_ns, written[i].time_ns);
    EXPECT_EQ(s.payload, written[i].payload);
    ++i;
  }
  EXPECT_EQ(i, written.size());
  EXPECT_FALSE(r.cut().has_value());
}

TEST_F(RecordingTest, AnExistingRecordingIsNotReplacedUnlessAsked) {
  const std::string path = Path("a.rec");
  WriteSession(path);
  const auto size = fs::file_size(path);
  try {
    RecordingWriter w(path, MakeHeader({}), false);
    FAIL() << "expected a refusal";
  } catch (const std::runtime_error& e) {
    EXPECT_EQ(std::string(e.what()), path + ": exists; give another file or --force to replace it");
  }
  EXPECT_EQ(fs::file_size(path), size);
  RecordingWriter w(path, MakeHeader({}), true);
  w.Close();
  EXPECT_LT(fs::file_size(path), size);
}

// Every length a file can be cut to: the whole samples before the cut are
// read, and the cut is named unless it falls between two samples.
TEST_F(RecordingTest, ACutFileReadsUpToItsLastWholeSample) {
  const std::string path = Path("a.rec");
  const std::vector<Sample> written = WriteSession(path);
  std::string bytes;
  {
    std::ifstream in(path, std::ios::binary);
    bytes.assign(std::istreambuf_iterator<char>(in), {});
  }
  // The header's end and each sample's, from the framing read by hand.
  size_t header_end;
  std::vector<size_t> boundaries;
  {
    size_t at = sizeof kMagic;
    uint64_t n = 0;
    for (int shift = 0;; shift += 7) {
      const auto c = static_cast<unsigned char>(bytes[at++]);
      n |= static_cast<uint64_t>(c & 0x7f) << shift;
      if (!(c & 0x80)) break;
    }
    header_end = at + n;
    at = header_end;
    boundaries.push_back(at);
    while (at < bytes.size()) {
      n = 0;
      for (int shift = 0;; shift += 7) {
        const auto c = static_cast<unsigned char>(bytes[at++]);
        n |= static_cast<uint64_t>(c & 0x7f) << shift;
        if (!(c & 0x80)) break;
      }
      at += n;
      boundaries.push_back(at);
    }
    ASSERT_EQ(boundaries.size(), written.size() + 1);
  }
  const std::string cut_path = Path("cut.rec");
  for (size_t len = header_end; len < bytes.size(); ++len) {
    {
      std::ofstream out(cut_path, std::ios::binary | std::ios::trunc);
      out.write(bytes.data(), static_cast<std::streamsize>(len));
    }
    RecordingReader r(cut_path);
    Sample s;
    size_t n = 0;
    while (r.Next(&s)) {
      ASSERT_EQ(s.payload, written[n].payload) << "cut at " << len;
      ++n;
    }
    const size_t whole = static_cast<size_t>(std::upper_bound(boundaries.begin(), boundaries.end(), len) -
                                             boundaries.begin()) - 1;
    ASSERT_EQ(n, whole) << "cut at " << len;
    const bool on_boundary = boundaries[whole] == len;
    ASSERT_EQ(r.cut().has_value(), !on_boundary) << "cut at " << len;
    if (!on_boundary) {
      EXPECT_EQ(r.cut()->find(cut_path + ": cut in"), 0u) << *r.cut();
      EXPECT_NE(r.cut()->find("sample " + std::to_string(whole + 1) + " at byte " + std::to_string(boundaries[whole])),
                std::string::npos)
          << *r.cut();
    }
  }
  // Cut inside the header: the file is refused outright.
  {
    std::ofstream out(cut_path, std::ios::binary | std::ios::trunc);
    out.write(bytes.data(), static_cast<std::streamsize>(header_end - 3));
  }
  EXPECT_THROW(RecordingReader r(cut_path), std::runtime_error);
}

TEST_F(RecordingTest, AKilledRecorderLeavesAReadablePart) {
  const std::string path = Path("k.rec");
  {
    RecordingWriter w(path, MakeHeader({{"shoal/sensor", msg::TypeId::kSensorReading}}), false);
    msg::SensorReading s;
    for (int i = 0; i < 5; ++i) {
      s.tick = static_cast<uint64_t>(i);
      w.Add(0, i, s);
    }
    w.Flush();
  }  // no Close(): as if the recorder died
  EXPECT_FALSE(fs::exists(path));
  RecordingReader r(path + ".part");
  Sample s;
  int n = 0;
  while (r.Next(&s)) ++n;
  EXPECT_EQ(n, 5);
  EXPECT_FALSE(r.cut().has_value());
}

TEST_F(RecordingTest, ForeignOrNewerFilesAreRefusedByName) {
  const std::string junk = Path("junk.rec");
  std::ofstream(junk) << "not a recording at all";
  try {
    RecordingReader r(junk);
    FAIL();
  } catch (const std::runtime_error& e) {
    EXPECT_EQ(std::string(e.what()), junk + ": not a shoal recording (expected it to start with SHOALREC)");
  }
  auto write_header = [&](const std::string& p, const proto::RecordingHeader& h) {
    std::string body = h.SerializeAsString();
    std::ofstream out(p, std::ios::binary);
    out.write(kMagic, sizeof kMagic);
    out.put(static_cast<char>(body.size()));  // < 128 bytes: one varint byte
    out << body;
  };
  proto::RecordingHeader newer;
  newer.set_format_version(kFormatVersion + 1);
  write_header(Path("newer.rec"), newer);
  try {
    RecordingReader r(Path("newer.rec"));
    FAIL();
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("format_version 2: this shoal reads 1 to 1"), std::string::npos) << e.what();
  }
  proto::RecordingHeader unknown;
  unknown.set_format_version(1);
  auto* t = unknown.add_topics();
  t->set_name("shoal/other");
  t->set_type("shoal.samples.Other");
  write_header(Path("unknown.rec"), unknown);
  try {
    RecordingReader r(Path("unknown.rec"));
    FAIL();
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("topic shoal/other: type shoal.samples.Other"), std::string::npos)
        << e.what();
  }
  EXPECT_THROW(RecordingReader r(Path("absent.rec")), std::runtime_error);
}

TEST_F(RecordingTest, ASampleNamingATopicNotInTheHeaderStopsTheReader) {
  const std::string path = Path("bad.rec");
  {
    RecordingWriter w(path, MakeHeader({{"shoal/sensor", msg::TypeId::kSensorReading}}), false);
    w.Add(0, 1, msg::SensorReading{});
    w.Close();
  }
  proto::RecordedSample bad;
  bad.set_topic(5);
  const std::string body = bad.SerializeAsString();
  {
    std::ofstream out(path, std::ios::binary | std::ios::app);
    out.put(static_cast<char>(body.size()));
    out << body;
  }
  RecordingReader r(path);
  Sample s;
  EXPECT_TRUE(r.Next(&s));
  EXPECT_FALSE(r.Next(&s));
  ASSERT_TRUE(r.cut().has_value());
  EXPECT_NE(r.cut()->find("names topic 5 of 1"), std::string::npos) << *r.cut();
}

TEST_F(RecordingTest, TheSummaryCountsSamplesRobotsAndLostTicks) {
  const std::string path = Path("a.rec");
  WriteSession(path);
  RecordingReader r(path);
  const Summary s = Summarize(r);
  EXPECT_EQ(s.samples, 1u + 59u + 60u);
  ASSERT_EQ(s.topics.size(), 3u);
  EXPECT_EQ(s.topics[0].samples, 59u);
  EXPECT_EQ(s.topics[0].missing_ticks, 1u);  // robot 2, tick 7
  EXPECT_EQ(s.topics[1].missing_ticks, 0u);
  EXPECT_EQ(s.topics[0].first_tick, 0u);
  EXPECT_EQ(s.topics[0].last_tick, 19u);
  EXPECT_FALSE(s.topics[2].has_ticks);
  EXPECT_EQ(s.topics[0].robots, (std::vector<uint32_t>{1, 2, 3}));
  EXPECT_EQ(s.topics[2].robots, (std::vector<uint32_t>{1}));
  const std::string text = FormatSummary(s);
  EXPECT_NE(text.find("shoal/sensor"), std::string::npos) << text;
  EXPECT_NE(text.find("1-3"), std::string::npos) << text;
}

}  // namespace
}  // namespace shoal::record
