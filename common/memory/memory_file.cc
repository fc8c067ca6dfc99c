#include "common/memory/memory_file.h"

#include <array>
#include <cmath>
#include <cstdio>
#include <cstring>

#include "common/base/atomic_file.h"
#include "idl/proto/shoal/memory.pb.h"

namespace shoal::memory {
namespace {

constexpr char kMagic[8] = {'S', 'H', 'O', 'A', 'L', 'M', 'E', 'M'};
constexpr size_t kEnvelope = 24;

void PutLe(std::string* out, uint64_t v, int bytes) {
  for (int i = 0; i < bytes; ++i) out->push_back(static_cast<char>((v >> (8 * i)) & 0xff));
}
uint64_t GetLe(const std::string& s, size_t at, int bytes) {
  uint64_t v = 0;
  for (int i = 0; i < bytes; ++i) v |= static_cast<uint64_t>(static_cast<unsigned char>(s[at + i])) << (8 * i);
  return v;
}

[[noreturn]] void Fail(const std::string& name, const std::string& what) { throw MemoryFileError(name + ": " + what); }

void CheckFinite(const std::string& name, const char* column, size_t i, double v) {
  if (!std::isfinite(v))
    Fail(name, std::string(column) + "[" + std::to_string(i) + "] = " + std::to_string(v) + ": expected a finite number");
}

}  // namespace

uint32_t Crc32(const void* data, size_t size) {
  static const std::array<uint32_t, 256> table = [] {
    std::array<uint32_t, 256> t{};
    for (uint32_t i = 0; i < 256; ++i) {
      uint32_t c = i;
      for (int k = 0; k < 8; ++k) c = (c & 1) ? 0xedb88320u ^ (c >> 1) : c >> 1;
      t[i] = c;
    }
    return t;
  }();
  uint32_t c = 0xffffffffu;
  const auto* p = static_cast<const unsigned char*>(data);
  for (size_t i = 0; i < size; ++i) c = table[(c ^ p[i]) & 0xff] ^ (c >> 8);
  return c ^ 0xffffffffu;
}

std::string EncodeMemory(const MemoryFile& m) {
  proto::MemoryRecord r;
  auto* h = r.mutable_header();
  h->set_robot(m.header.robot);
  h->set_controller(m.header.controller);
  h->set_scenario(m.header.scenario);
  h->set_seed(m.header.seed);
  h->set_dt_s(m.header.dt);
  h->set_created_utc(m.header.created_utc);
  h->set_recorder(m.header.recorder);
  bool poses = !m.pairs.empty();
  for (const auto& p : m.pairs) poses = poses && p.has_pose;
  for (const auto& p : m.pairs) {
    r.add_left(p.left);
    r.add_intensity(p.intensity);
    r.add_right(p.right);
    r.add_action(p.action);
    r.add_turn(p.turn);
    r.add_speed(p.speed);
    r.add_tick(p.tick);
    r.add_time(p.time);
    if (poses) {
      r.add_x(p.x);
      r.add_y(p.y);
      r.add_heading(p.heading);
    }
  }
  std::string payload;
  if (!r.SerializeToString(&payload)) throw std::runtime_error("memory: cannot serialize");
  std::string out(kMagic, sizeof kMagic);
  PutLe(&out, kMemoryFormatVersion, 4);
  PutLe(&out, payload.size(), 8);
  PutLe(&out, Crc32(payload.data(), payload.size()), 4);
  out += payload;
  return out;
}

MemoryFile DecodeMemory(const std::string& bytes, const std::string& name) {
  if (bytes.size() < kEnvelope) {
    if (bytes.size() >= sizeof kMagic && std::memcmp(bytes.data(), kMagic, sizeof kMagic) != 0)
      Fail(name, "not a shoal memory file (no SHOALMEM magic)");
    Fail(name, "truncated: " + std::to_string(bytes.size()) + " bytes, shorter than the 24-byte header");
  }
  if (std::memcmp(bytes.data(), kMagic, sizeof kMagic) != 0) Fail(name, "not a shoal memory file (no SHOALMEM magic)");
  const auto version = static_cast<uint32_t>(GetLe(bytes, 8, 4));
  if (version != kMemoryFormatVersion)
    Fail(name, "format version " + std::to_string(version) + ": this build reads version " +
                   std::to_string(kMemoryFormatVersion));
  const uint64_t length = GetLe(bytes, 12, 8);
  if (length != bytes.size() - kEnvelope)
    Fail(name, (length > bytes.size() - kEnvelope ? "truncated: " : "trailing bytes: ") + std::string("header says ") +
                   std::to_string(length) + " payload bytes, the file has " + std::to_string(bytes.size() - kEnvelope));
  const auto stored = static_cast<uint32_t>(GetLe(bytes, 20, 4));
  const uint32_t computed = Crc32(bytes.data() + kEnvelope, length);
  if (stored != computed) {
    char buf[96];
    std::snprintf(buf, sizeof buf, "checksum mismatch (stored %08x, computed %08x): the file is corrupt", stored, computed);
    Fail(name, buf);
  }
  proto::MemoryRecord r;
  if (!r.ParseFromArray(bytes.data() + kEnvelope, static_cast<int>(length)))
    Fail(name, "payload is not a MemoryRecord although its checksum matches (written by another program?)");
  const int n = r.left_size();
  const std::pair<const char*, int> columns[] = {{"intensity", r.intensity_size()}, {"right", r.right_size()},
                                                 {"action", r.action_size()},       {"turn", r.turn_size()},
                                                 {"speed", r.speed_size()},         {"tick", r.tick_size()},
                                                 {"time", r.time_size()}};
  for (const auto& [col, size] : columns)
    if (size != n) Fail(name, std::string(col) + " has " + std::to_string(size) + " values; left has " + std::to_string(n));
  const bool poses = r.x_size() > 0;
  if (poses && (r.x_size() != n || r.y_size() != n || r.heading_size() != n))
    Fail(name, "pose columns x/y/heading have " + std::to_string(r.x_size()) + "/" + std::to_string(r.y_size()) + "/" +
                   std::to_string(r.heading_size()) + " values; expected none or " + std::to_string(n));
  MemoryFile m;
  const auto& h = r.header();
  m.header = {h.robot(), h.controller(), h.scenario(), h.seed(), h.dt_s(), h.created_utc(), h.recorder()};
  if (!(std::isfinite(m.header.dt) && m.header.dt > 0))
    Fail(name, "header dt_s = " + std::to_string(m.header.dt) + ": expected a positive time step");
  m.pairs.resize(static_cast<size_t>(n));
  for (int i = 0; i < n; ++i) {
    SensorActionPair& p = m.pairs[static_cast<size_t>(i)];
    const auto ui = static_cast<size_t>(i);
    p.left = r.left(i);
    p.intensity = r.intensity(i);
    p.right = r.right(i);
    p.turn = r.turn(i);
    p.speed = r.speed(i);
    p.time = r.time(i);
    CheckFinite(name, "left", ui, p.left);
    CheckFinite(name, "intensity", ui, p.intensity);
    CheckFinite(name, "right", ui, p.right);
    CheckFinite(name, "turn", ui, p.turn);
    CheckFinite(name, "speed", ui, p.speed);
    CheckFinite(name, "time", ui, p.time);
    if (r.action(i) < -1 || r.action(i) > 1)
      Fail(name, "action[" + std::to_string(i) + "] = " + std::to_string(r.action(i)) +
                     ": expected -1 (left), 0 (straight) or 1 (right)");
    p.action = static_cast<int8_t>(r.action(i));
    p.tick = r.tick(i);
    if (i > 0 && (p.tick < m.pairs[ui - 1].tick || p.time < m.pairs[ui - 1].time))
      Fail(name, "pair " + std::to_string(i) + " is older than pair " + std::to_string(i - 1) +
                     ": expected pairs oldest first");
    if (poses) {
      p.has_pose = true;
      p.x = r.x(i);
      p.y = r.y(i);
      p.heading = r.heading(i);
      CheckFinite(name, "x", ui, p.x);
      CheckFinite(name, "y", ui, p.y);
      CheckFinite(name, "heading", ui, p.heading);
    }
  }
  return m;
}

void SaveMemory(const std::string& path, const MemoryFile& m) { WriteFileAtomic(path, EncodeMemory(m)); }

MemoryFile LoadMemory(const std::string& path) {
  std::string bytes;
  try {
    bytes = ReadFile(path);
  } catch (const std::exception& e) {
    throw MemoryFileError(e.what());
  }
  return DecodeMemory(bytes, path);
}

std::string MemoryCsv(const MemoryFile& m) {
  bool poses = !m.pairs.empty();
  for (const auto& p : m.pairs) poses = poses && p.has_pose;
  std::string out = poses ? "tick,time,left,intensity,right,action,turn,speed,x,y,heading\n"
                          : "tick,time,left,intensity,right,action,turn,speed\n";
  char line[320];
  for (const auto& p : m.pairs) {
    int len = std::snprintf(line, sizeof line, "%llu,%.17g,%.17g,%.17g,%.17g,%d,%.17g,%.17g",
                            static_cast<unsigned long long>(p.tick), p.time, p.left, p.intensity, p.right, p.action,
                            p.turn, p.speed);
    out.append(line, static_cast<size_t>(len));
    if (poses) {
      len = std::snprintf(line, sizeof line, ",%.17g,%.17g,%.17g", p.x, p.y, p.heading);
      out.append(line, static_cast<size_t>(len));
    }
    out += '\n';
  }
  return out;
}

MemoryFile MergeMemories(const std::vector<MemoryFile>& files, const std::vector<std::string>& names) {
  if (files.empty() || names.size() != files.size())
    throw std::invalid_argument("merge: expected one or more memories, each with a name");
  MemoryFile m = files[0];
  for (size_t i = 1; i < files.size(); ++i) {
    const MemoryFile& next = files[i];
    if (next.header.dt != m.header.dt)
      throw std::invalid_argument(names[i] + ": dt " + std::to_string(next.header.dt) + " s differs from " + names[0] +
                                  "'s " + std::to_string(m.header.dt) + " s");
    const uint64_t tick0 = m.pairs.empty() ? 0 : m.pairs.back().tick + 2;
    const double time0 = m.pairs.empty() ? 0 : m.pairs.back().time + 2 * m.header.dt;
    const uint64_t first = next.pairs.empty() ? 0 : next.pairs.front().tick;
    const double first_t = next.pairs.empty() ? 0 : next.pairs.front().time;
    for (auto p : next.pairs) {
      p.tick = p.tick - first + tick0;
      p.time = p.time - first_t + time0;
      m.pairs.push_back(p);
    }
    m.header.controller += " + " + next.header.controller;
    m.header.scenario += " + " + next.header.scenario;
  }
  m.header.recorder += " (merged)";
  return m;
}

}  // namespace shoal::memory
