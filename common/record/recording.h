// A recorded session on disk (idl/proto/shoal/recording.proto): a magic, a
// header naming the topics and carrying the samples' schema, then one
// length-delimited RecordedSample per sample, in arrival order.
//
// The writer streams into FILE.part and renames it to FILE on Close(), so a
// finished recording is never half-written and an existing one is never
// replaced unless asked; a recorder that is killed leaves FILE.part, which
// reads up to its last whole sample. The reader stops at a cut or corrupt
// sample with a reason (cut()), after every sample before it.
#pragma once

#include <cstdint>
#include <cstdio>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "common/record/samples.h"
#include "common/transport/wire.h"
#include "idl/proto/shoal/recording.pb.h"

namespace shoal::record {

inline constexpr char kMagic[8] = {'S', 'H', 'O', 'A', 'L', 'R', 'E', 'C'};
// 1: this layout. A reader refuses a newer version by name.
inline constexpr uint32_t kFormatVersion = 1;
// Larger lengths are corruption, not samples (a 3000-pair memory is ~200 kB).
inline constexpr uint64_t kMaxSampleBytes = 64ull << 20;
inline constexpr uint64_t kMaxHeaderBytes = 16ull << 20;

struct RecordedTopic {
  std::string name;  // "shoal/sensor"
  msg::TypeId type;
};

// Fills in the format version, the schema and the topics' types.
proto::RecordingHeader MakeHeader(const std::vector<RecordedTopic>& topics);

class RecordingWriter {
 public:
  // Opens `path`.part. Throws std::runtime_error naming the file when it
  // cannot, or when `path` exists and !overwrite.
  RecordingWriter(std::string path, const proto::RecordingHeader& header, bool overwrite);
  ~RecordingWriter();  // without Close(): FILE.part stays, readable up to its last sample
  RecordingWriter(const RecordingWriter&) = delete;
  RecordingWriter& operator=(const RecordingWriter&) = delete;

  void Add(uint32_t topic, int64_t time_ns, std::string_view payload);
  template <class T>
    requires requires { msg::TypeOf<T>::id; }
  void Add(uint32_t topic, int64_t time_ns, const T& sample) {
    Add(topic, time_ns, Encode(sample));
  }
  // Pushes what is buffered to the file (a recorder does it a few times a
  // second, so a killed one loses little).
  void Flush();
  // Flushes, closes and renames FILE.part to FILE.
  void Close();
  uint64_t samples() const { return samples_; }
  uint64_t bytes() const { return bytes_; }
  const std::string& path() const { return path_; }

 private:
  void Put(const std::string& framed);
  std::string path_, part_;
  std::FILE* f_ = nullptr;
  uint64_t samples_ = 0, bytes_ = 0;
  uint32_t topics_ = 0;
};

struct Sample {
  uint32_t topic = 0;
  int64_t time_ns = 0;
  std::string payload;
};

class RecordingReader {
 public:
  // Reads the magic and the header. Throws std::runtime_error naming the
  // file: missing, not a recording, a header that does not parse, a newer
  // format, a topic type this shoal does not know.
  explicit RecordingReader(const std::string& path);
  // Reads from an open stream (fmemopen'd bytes), which it then owns; `name`
  // stands for the file in messages.
  RecordingReader(std::FILE* f, std::string name);
  ~RecordingReader();
  RecordingReader(const RecordingReader&) = delete;
  RecordingReader& operator=(const RecordingReader&) = delete;

  const proto::RecordingHeader& header() const { return header_; }
  const std::vector<RecordedTopic>& topics() const { return topics_; }
  // The next sample; false at the end of the file, or at a cut or corrupt
  // sample (then cut() says where and what).
  bool Next(Sample* out);
  const std::optional<std::string>& cut() const { return cut_; }
  uint64_t samples_read() const { return read_; }
  const std::string& path() const { return path_; }

 private:
  void ReadHeader();
  void ReadHeaderOrThrow();
  uint64_t Left();
  // False at a clean end; throws nothing: sets cut_ instead.
  bool ReadVarint(uint64_t* v, bool* clean_end);
  std::string path_;
  std::FILE* f_ = nullptr;
  uint64_t offset_ = 0, read_ = 0, size_ = 0;
  proto::RecordingHeader header_;
  std::vector<RecordedTopic> topics_;
  std::optional<std::string> cut_;
};

// What `shoal record inspect` prints.
struct TopicSummary {
  std::string name, type;
  uint64_t samples = 0, bytes = 0, undecodable = 0;
  int64_t first_ns = 0, last_ns = 0;
  std::vector<uint32_t> robots;  // the keys' robot ids, where the type has one
  // Readings and actions (one per robot and tick): the ticks they span, and
  // those never seen between a robot's first and last (samples the recorder
  // lost, or that were never sent).
  bool has_ticks = false;
  uint64_t first_tick = 0, last_tick = 0, missing_ticks = 0;
  uint64_t distinct_ticks = 0;  // (robot, tick) pairs seen: a repeated sample counts once
};
struct Summary {
  proto::RecordingHeader header;
  std::vector<TopicSummary> topics;
  uint64_t samples = 0;
  int64_t duration_ns = 0;
  std::optional<std::string> cut;
};
Summary Summarize(RecordingReader& reader);
std::string FormatSummary(const Summary& s);

}  // namespace shoal::record
