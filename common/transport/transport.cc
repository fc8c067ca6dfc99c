#include "common/transport/transport.h"

#include <algorithm>
#include <charconv>
#include <cstdint>
#include <cstdlib>
#include <stdexcept>

namespace shoal::transport {

const char* BackendName(Backend b) {
  switch (b) {
    case Backend::kFastDds: return "fastdds";
    case Backend::kCycloneDds: return "cyclonedds";
    case Backend::kInMemory: return "memory";
  }
  return "?";
}

Backend ParseBackend(std::string_view name) {
  if (name == "fastdds") return Backend::kFastDds;
  if (name == "cyclonedds") return Backend::kCycloneDds;
  if (name == "memory") return Backend::kInMemory;
  throw std::invalid_argument("dds = '" + std::string(name) + "': expected fastdds, cyclonedds or memory");
}

Backend DefaultBackend() {
  if (const char* env = std::getenv("SHOAL_DDS"); env != nullptr && *env != '\0') {
    try {
      return ParseBackend(env);
    } catch (const std::invalid_argument& e) {
      throw std::invalid_argument(std::string("SHOAL_DDS: ") + e.what());
    }
  }
  return ParseBackend(SHOAL_DEFAULT_DDS);
}

bool BackendAvailable(Backend b) {
  switch (b) {
    case Backend::kFastDds: return SHOAL_HAVE_FASTDDS != 0;
    case Backend::kCycloneDds: return SHOAL_HAVE_CYCLONEDDS != 0;
    case Backend::kInMemory: return true;
  }
  return false;
}

FastTransport ParseFastTransport(std::string_view name) {
  if (name == "udp") return FastTransport::kUdp;
  if (name == "shm") return FastTransport::kShm;
  if (name == "builtin") return FastTransport::kBuiltin;
  throw std::invalid_argument("fastdds transport = '" + std::string(name) + "': expected udp, shm or builtin");
}

DiscoveryServer ParseDiscoveryServer(std::string_view text) {
  const auto bad = [&](const std::string& why) {
    return std::invalid_argument("discovery server '" + std::string(text) + "': " + why);
  };
  DiscoveryServer ds;
  const size_t colon = text.rfind(':');
  ds.host = std::string(text.substr(0, colon));
  if (ds.host.empty()) throw bad("expected HOST[:PORT]");
  if (colon != std::string_view::npos) {
    const std::string_view port = text.substr(colon + 1);
    int v = 0;
    const auto [end, ec] = std::from_chars(port.data(), port.data() + port.size(), v);
    if (ec != std::errc() || end != port.data() + port.size() || v < 1 || v > 65535)
      throw bad("PORT must be 1-65535");
    ds.port = static_cast<uint16_t>(v);
  }
  return ds;
}

RobotFilter RobotFilter::Of(std::vector<uint32_t> ids) {
  std::sort(ids.begin(), ids.end());
  RobotFilter f;
  for (uint32_t id : ids) {
    if (!f.ranges.empty() && f.ranges.back().second + 1 >= id) {
      f.ranges.back().second = std::max(f.ranges.back().second, id);
    } else {
      f.ranges.emplace_back(id, id);
    }
  }
  return f;
}

std::string RobotFilter::Text() const {
  std::string out;
  for (auto [lo, hi] : ranges) {
    if (!out.empty()) out += ",";
    out += std::to_string(lo);
    if (hi != lo) out += "-" + std::to_string(hi);
  }
  return out;
}

RobotFilter RobotFilter::Parse(std::string_view text) {
  RobotFilter f;
  auto bad = [&] { return std::invalid_argument("robot filter '" + std::string(text) + "': expected ids like 1-4,7"); };
  size_t i = 0;
  auto number = [&] {
    size_t j = i;
    uint64_t v = 0;
    while (j < text.size() && text[j] >= '0' && text[j] <= '9' && j - i < 10) v = v * 10 + static_cast<uint64_t>(text[j++] - '0');
    if (j == i || v > UINT32_MAX) throw bad();
    i = j;
    return static_cast<uint32_t>(v);
  };
  while (i < text.size()) {
    const uint32_t lo = number();
    uint32_t hi = lo;
    if (i < text.size() && text[i] == '-') {
      ++i;
      hi = number();
    }
    if (hi < lo) throw bad();
    f.ranges.emplace_back(lo, hi);
    if (i < text.size() && text[i++] != ',') throw bad();
  }
  return f;
}

std::unique_ptr<Participant> Participant::Create(const ParticipantOptions& options) {
  if (options.discovery_server && options.backend != Backend::kFastDds)
    throw std::invalid_argument(std::string("discovery server '") + options.discovery_server->host +
                                "' (--discovery-server or $SHOAL_DISCOVERY_SERVER) needs dds = fastdds, not " +
                                BackendName(options.backend));
  if (options.security && options.backend == Backend::kInMemory)
    throw std::invalid_argument("--security " + options.security->keystore +
                                ": the memory backend has no security (it never leaves the process)");
  switch (options.backend) {
    case Backend::kFastDds: return CreateFastDdsParticipant(options);
    case Backend::kCycloneDds: return CreateCycloneParticipant(options);
    case Backend::kInMemory: return CreateMemoryParticipant(options);
  }
  throw std::invalid_argument("unknown DDS backend");
}

#if !SHOAL_HAVE_FASTDDS
std::unique_ptr<Participant> CreateFastDdsParticipant(const ParticipantOptions&) {
  throw std::runtime_error("this build has no Fast DDS backend (configure with Fast DDS installed)");
}
#endif
#if !SHOAL_HAVE_CYCLONEDDS
std::unique_ptr<Participant> CreateCycloneParticipant(const ParticipantOptions&) {
  throw std::runtime_error("this build has no Cyclone DDS backend (configure with Cyclone DDS installed)");
}
#endif

}  // namespace shoal::transport
