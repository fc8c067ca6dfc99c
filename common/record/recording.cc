#include "common/record/recording.h"

#include <google/protobuf/descriptor.pb.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cstring>
#include <filesystem>
#include <map>
#include <set>
#include <sstream>
#include <stdexcept>

#include "common/base/utc.h"
#include "idl/proto/shoal/samples.pb.h"

namespace shoal::record {

namespace {

void PutVarint(std::string& out, uint64_t v) {
  while (v >= 0x80) {
    out.push_back(static_cast<char>((v & 0x7f) | 0x80));
    v >>= 7;
  }
  out.push_back(static_cast<char>(v));
}

std::string Framed(const google::protobuf::Message& m) {
  std::string body;
  m.SerializeToString(&body);
  std::string out;
  PutVarint(out, body.size());
  out += body;
  return out;
}


// Calls f(static_cast<msg::T*>(nullptr)) for the type `id` names.
template <class F>
void WithType(msg::TypeId id, F&& f) {
  switch (id) {
#define CASE(T)              \
  case msg::TypeId::k##T:    \
    f(static_cast<msg::T*>(nullptr)); \
    return;
    SHOAL_WIRE_TOPIC_TYPES(CASE)
#undef CASE
  }
}

}  // namespace

proto::RecordingHeader MakeHeader(const std::vector<RecordedTopic>& topics) {
  proto::RecordingHeader h;
  h.set_format_version(kFormatVersion);
  h.set_created_utc(NowUtc());
  h.set_start_unix_ns(std::chrono::duration_cast<std::chrono::nanoseconds>(
                          std::chrono::system_clock::now().time_since_epoch())
                          .count());
  for (const RecordedTopic& t : topics) {
    auto* rt = h.add_topics();
    rt->set_name(t.name);
    rt->set_type(DescriptorOf(t.type)->full_name());
  }
  // samples.proto imports nothing: its own descriptor is the whole schema.
  shoal::samples::SensorReading::descriptor()->file()->CopyTo(h.mutable_schema()->add_file());
  return h;
}

RecordingWriter::RecordingWriter(std::string path, const proto::RecordingHeader& header, bool overwrite)
    : path_(std::move(path)), part_(path_ + ".part"), topics_(static_cast<uint32_t>(header.topics_size())) {
  std::error_code ec;
  if (!overwrite && std::filesystem::exists(path_, ec))
    throw std::runtime_error(path_ + ": exists; give another file or --force to replace it");
  // What a recorder that was killed left: it replays up to its last sample.
  if (!overwrite && std::filesystem::exists(part_, ec))
    throw std::runtime_error(part_ + ": exists (a recording that did not finish; it replays as it is); move it, or "
                             "--force to replace it");
  f_ = std::fopen(part_.c_str(), "wb");
  if (f_ == nullptr) throw std::runtime_error(part_ + ": cannot create: " + std::strerror(errno));
  try {
    std::string head(kMagic, sizeof kMagic);
    head += Framed(header);
    Put(head);
    Flush();
  } catch (...) {
    std::fclose(f_);  // no destructor runs for a constructor that throws
    f_ = nullptr;
    throw;
  }
}

RecordingWriter::~RecordingWriter() {
  if (f_ != nullptr) std::fclose(f_);
}

void RecordingWriter::Put(const std::string& framed) {
  if (std::fwrite(framed.data(), 1, framed.size(), f_) != framed.size())
    throw std::runtime_error(part_ + ": write failed: " + std::strerror(errno));
  bytes_ += framed.size();
}

void RecordingWriter::Add(uint32_t topic, int64_t time_ns, std::string_view payload) {
  if (f_ == nullptr) throw std::logic_error(path_ + ": add after close");
  if (topic >= topics_) throw std::logic_error(path_ + ": topic " + std::to_string(topic) + " is not in the header");
  proto::RecordedSample s;
  s.set_topic(topic);
  s.set_time_ns(time_ns);
  s.set_payload(payload.data(), payload.size());
  Put(Framed(s));
  ++samples_;
}

void RecordingWriter::Flush() {
  if (f_ != nullptr && std::fflush(f_) != 0) throw std::runtime_error(part_ + ": write failed: " + std::strerror(errno));
}

void RecordingWriter::Close() {
  if (f_ == nullptr) return;
  Flush();
  const int rc = std::fclose(f_);
  f_ = nullptr;
  if (rc != 0) throw std::runtime_error(part_ + ": close failed: " + std::strerror(errno));
  std::error_code ec;
  std::filesystem::rename(part_, path_, ec);
  if (ec) throw std::runtime_error(part_ + ": cannot rename to " + path_ + ": " + ec.message());
}

RecordingReader::RecordingReader(const std::string& path) : path_(path) {
  f_ = std::fopen(path.c_str(), "rb");
  if (f_ == nullptr) throw std::runtime_error(path + ": cannot open: " + std::strerror(errno));
  ReadHeader();
}

// What is left to read, so that a length is checked against the file before
// anything that size is allocated (a corrupt length would otherwise ask for
// up to kMaxSampleBytes). Unknown (a pipe): as much as a length may claim.
uint64_t RecordingReader::Left() {
  if (size_ == 0) {
    const long at = std::ftell(f_);
    if (at >= 0 && std::fseek(f_, 0, SEEK_END) == 0) {
      const long end = std::ftell(f_);
      size_ = end >= 0 ? static_cast<uint64_t>(end) : UINT64_MAX;
      std::fseek(f_, at, SEEK_SET);
    } else {
      size_ = UINT64_MAX;
    }
  }
  return size_ == UINT64_MAX ? UINT64_MAX : size_ - std::min(size_, offset_);
}

RecordingReader::RecordingReader(std::FILE* f, std::string name) : path_(std::move(name)), f_(f) {
  if (f_ == nullptr) throw std::runtime_error(path_ + ": no stream to read");
  ReadHeader();
}

void RecordingReader::ReadHeader() {
  try {
    ReadHeaderOrThrow();
  } catch (...) {
    std::fclose(f_);  // no destructor runs for a constructor that throws
    f_ = nullptr;
    throw;
  }
}

void RecordingReader::ReadHeaderOrThrow() {
  const std::string& path = path_;
  char magic[sizeof kMagic];
  if (std::fread(magic, 1, sizeof magic, f_) != sizeof magic || std::memcmp(magic, kMagic, sizeof magic) != 0)
    throw std::runtime_error(path + ": not a shoal recording (expected it to start with SHOALREC)");
  offset_ = sizeof magic;
  uint64_t n = 0;
  bool end = false;
  if (!ReadVarint(&n, &end) || n > kMaxHeaderBytes)
    throw std::runtime_error(path + ": the header's length is cut or over " + std::to_string(kMaxHeaderBytes) + " bytes");
  if (n > Left()) throw std::runtime_error(path + ": cut inside the header");
  std::string body(n, '\0');
  if (std::fread(body.data(), 1, n, f_) != n) throw std::runtime_error(path + ": cut inside the header");

  offset_ += n;
  if (!header_.ParseFromString(body)) throw std::runtime_error(path + ": the header does not parse (RecordingHeader)");
  if (header_.format_version() == 0 || header_.format_version() > kFormatVersion)
    throw std::runtime_error(path + ": format_version " + std::to_string(header_.format_version()) +
                             ": this shoal reads 1 to " + std::to_string(kFormatVersion));
  for (int i = 0; i < header_.topics_size(); ++i) {
    const auto& t = header_.topics(i);
    try {
      topics_.push_back({t.name(), TypeNamed(t.type())});
    } catch (const std::invalid_argument& e) {
      throw std::runtime_error(path + ": topic " + t.name() + ": " + e.what());
    }
  }
}

RecordingReader::~RecordingReader() {
  if (f_ != nullptr) std::fclose(f_);
}

bool RecordingReader::ReadVarint(uint64_t* v, bool* clean_end) {
  *v = 0;
  *clean_end = false;
  for (int shift = 0, i = 0; i < 10; ++i, shift += 7) {
    const int c = std::fgetc(f_);
    if (c == EOF) {
      *clean_end = i == 0;
      return false;
    }
    ++offset_;
    *v |= static_cast<uint64_t>(c & 0x7f) << shift;
    if ((c & 0x80) == 0) return true;
  }
  return false;
}

bool RecordingReader::Next(Sample* out) {
  if (cut_ || f_ == nullptr) return false;
  const uint64_t at = offset_;
  const std::string which = "sample " + std::to_string(read_ + 1) + " at byte " + std::to_string(at);
  uint64_t n = 0;
  bool end = false;
  if (!ReadVarint(&n, &end)) {
    if (!end) cut_ = path_ + ": cut in the length of " + which;
    return false;
  }
  if (n > kMaxSampleBytes) {
    cut_ = path_ + ": " + which + " declares " + std::to_string(n) + " bytes (at most " +
           std::to_string(kMaxSampleBytes) + "): corrupt from here";
    return false;
  }
  const uint64_t left = Left();
  if (n > left) {
    cut_ = path_ + ": cut in " + which + " (" + std::to_string(n) + " bytes declared, " + std::to_string(left) +
           " there)";
    return false;
  }
  std::string body(n, '\0');
  const size_t got = std::fread(body.data(), 1, n, f_);
  offset_ += got;
  if (got != n) {
    cut_ = path_ + ": cut in " + which + " (" + std::to_string(n) + " bytes declared, " + std::to_string(got) +
           " there)";
    return false;
  }
  proto::RecordedSample s;
  if (!s.ParseFromString(body)) {
    cut_ = path_ + ": " + which + " does not parse (RecordedSample): corrupt from here";
    return false;
  }
  if (s.topic() >= topics_.size()) {
    cut_ = path_ + ": " + which + " names topic " + std::to_string(s.topic()) + " of " +
           std::to_string(topics_.size()) + ": corrupt from here";
    return false;
  }
  out->topic = s.topic();
  out->time_ns = s.time_ns();
  out->payload = std::move(*s.mutable_payload());
  ++read_;
  return true;
}

Summary Summarize(RecordingReader& reader) {
  Summary sum;
  sum.header = reader.header();
  for (const auto& t : reader.topics()) {
    TopicSummary ts;
    ts.name = t.name;
    ts.type = TypeName(t.type);
    sum.topics.push_back(std::move(ts));
  }
  std::vector<std::set<uint32_t>> robots(sum.topics.size());
  // Per topic and robot: the ticks seen.
  std::vector<std::map<uint32_t, std::set<uint64_t>>> ticks(sum.topics.size());
  Sample s;
  int64_t first = 0, last = 0;
  while (reader.Next(&s)) {
    TopicSummary& t = sum.topics[s.topic];
    if (t.samples == 0) t.first_ns = s.time_ns;
    t.last_ns = s.time_ns;
    ++t.samples;
    t.bytes += s.payload.size();
    if (sum.samples == 0) first = s.time_ns;
    last = std::max(last, s.time_ns);
    ++sum.samples;
    WithType(reader.topics()[s.topic].type, [&]<class T>(T*) {
      try {
        const T v = Decode<T>(s.payload);
        if constexpr (requires { v.robot_id; }) {
          robots[s.topic].insert(v.robot_id);
          // Readings and actions come every tick; poses and statuses do not.
          if constexpr (std::is_same_v<T, msg::SensorReading> || std::is_same_v<T, msg::ActionCommand>)
            ticks[s.topic][v.robot_id].insert(v.tick);
        }
      } catch (const std::exception&) {
        ++t.undecodable;
      }
    });
  }
  for (size_t i = 0; i < sum.topics.size(); ++i) {
    sum.topics[i].robots.assign(robots[i].begin(), robots[i].end());
    for (const auto& [robot, seen] : ticks[i]) {
      TopicSummary& t = sum.topics[i];
      // span - (size - 1): exact even when the ticks span all of uint64.
      t.missing_ticks += (*seen.rbegin() - *seen.begin()) - (seen.size() - 1);
      t.distinct_ticks += seen.size();
      t.first_tick = t.has_ticks ? std::min(t.first_tick, *seen.begin()) : *seen.begin();
      t.last_tick = t.has_ticks ? std::max(t.last_tick, *seen.rbegin()) : *seen.rbegin();
      t.has_ticks = true;
    }
  }
  sum.duration_ns = last - first;
  sum.cut = reader.cut();
  return sum;
}

namespace {
// "1-4,7"
std::string Ranges(const std::vector<uint32_t>& ids) {
  std::string out;
  for (size_t i = 0; i < ids.size();) {
    size_t j = i;
    while (j + 1 < ids.size() && ids[j + 1] == ids[j] + 1) ++j;
    if (!out.empty()) out += ",";
    out += std::to_string(ids[i]);
    if (j > i) out += "-" + std::to_string(ids[j]);
    i = j + 1;
  }
  return out.empty() ? "-" : out;
}
}  // namespace

std::string FormatSummary(const Summary& s) {
  std::ostringstream o;
  const auto& h = s.header;
  o << "format " << h.format_version() << ", recorded by " << (h.recorder().empty() ? "?" : h.recorder()) << " at "
    << h.created_utc() << " on domain " << h.domain() << (h.dds().empty() ? "" : " (" + h.dds() + ")") << "\n";
  if (!h.note().empty()) o << "note: " << h.note() << "\n";
  char line[256];
  std::snprintf(line, sizeof line, "%-22s %-20s %9s %10s %9s %9s %13s %8s  %s\n", "topic", "type", "samples",
                "bytes", "first s", "rate Hz", "ticks", "missing", "robots");
  o << line;
  for (const auto& t : s.topics) {
    const double span = static_cast<double>(t.last_ns - t.first_ns) * 1e-9;
    const double rate = t.samples > 1 && span > 0 ? static_cast<double>(t.samples - 1) / span : 0;
    const std::string ticks =
        t.has_ticks ? std::to_string(t.first_tick) + "-" + std::to_string(t.last_tick) : std::string("-");
    const std::string missing = t.has_ticks ? std::to_string(t.missing_ticks) : std::string("-");
    // The robots last and outside the buffer: a list of thousands is not cut.
    std::snprintf(line, sizeof line, "%-22.22s %-20.20s %9llu %10llu %9.3f %9.1f %13s %8s  ", t.name.c_str(),
                  t.type.c_str(), static_cast<unsigned long long>(t.samples),
                  static_cast<unsigned long long>(t.bytes), static_cast<double>(t.first_ns) * 1e-9, rate,
                  ticks.c_str(), missing.c_str());
    o << line << Ranges(t.robots) << "\n";
    if (t.undecodable > 0) o << "  " << t.undecodable << " sample(s) of " << t.name << " do not decode\n";
  }
  std::snprintf(line, sizeof line, "%llu samples over %.3f s\n", static_cast<unsigned long long>(s.samples),
                static_cast<double>(s.duration_ns) * 1e-9);
  o << line;
  return o.str();
}

}  // namespace shoal::record
