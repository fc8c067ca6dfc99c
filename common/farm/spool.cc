#include "common/farm/spool.h"

#include <google/protobuf/text_format.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>

#include "common/base/atomic_file.h"
#include "common/nn/network_file.h"
#include "idl/proto/shoal/farm.pb.h"

namespace shoal::farm {
namespace fs = std::filesystem;

const char* StateName(Job::State s) {
  switch (s) {
    case Job::State::kQueued: return "queued";
    case Job::State::kDone: return "done";
    case Job::State::kFailed: return "failed";
  }
  return "?";
}

namespace {

proto::FarmJob ToProto(const Job& j) {
  proto::FarmJob p;
  p.set_request_id(j.request_id);
  p.set_robot_id(j.robot_id);
  p.set_memory_id(j.memory_id);
  p.set_learner(j.learner);
  p.set_parameters(j.parameters);
  p.set_seed(j.seed);
  p.set_version(j.version);
  p.set_base_version(j.base_version);
  p.set_effective_tick(j.effective_tick);
  p.set_restore_version(j.restore_version);
  p.set_state(static_cast<proto::FarmJob::State>(j.state));
  p.set_message(j.message);
  p.set_worker(j.worker);
  p.set_received_utc(j.received_utc);
  return p;
}

Job FromProto(const proto::FarmJob& p) {
  Job j;
  j.request_id = p.request_id();
  j.robot_id = p.robot_id();
  j.memory_id = p.memory_id();
  j.learner = p.learner();
  j.parameters = p.parameters();
  j.seed = p.seed();
  j.version = p.version();
  j.base_version = p.base_version();
  j.effective_tick = p.effective_tick();
  j.restore_version = p.restore_version();
  j.state = static_cast<Job::State>(p.state());
  j.message = p.message();
  j.worker = p.worker();
  j.received_utc = p.received_utc();
  return j;
}

Job ParseJob(const std::string& path, uint64_t max_bytes) {
  if (fs::file_size(path) > max_bytes)
    throw std::runtime_error(path + ": " + std::to_string(fs::file_size(path)) + " bytes, more than a job file can be");
  proto::FarmJob p;
  if (!google::protobuf::TextFormat::ParseFromString(ReadFile(path), &p))
    throw std::runtime_error(path + ": not a job file (text FarmJob does not parse)");
  if (!p.has_request_id() || !p.has_robot_id() || !p.has_learner())
    throw std::runtime_error(path + ": request_id, robot_id and learner are required");
  return FromProto(p);
}

}  // namespace

Spool::Spool(std::string dir, SpoolLimits limits) : dir_(std::move(dir)), limits_(limits) {
  std::error_code ec;
  for (const char* sub : {"memories", "jobs", "networks", "results"}) {
    fs::create_directories(fs::path(dir_) / sub, ec);
    if (ec) throw std::runtime_error("spool " + dir_ + ": cannot create " + sub + "/: " + ec.message());
  }
}

std::string Spool::MemoryPath(uint32_t robot, uint64_t memory_id) const {
  return dir_ + "/memories/" + std::to_string(robot) + "-" + std::to_string(memory_id) + ".mem";
}

void Spool::SaveMemory(uint32_t robot, uint64_t memory_id, const memory::MemoryFile& m) {
  if (m.pairs.size() > limits_.max_pairs)
    throw std::invalid_argument("memory " + std::to_string(memory_id) + " of robot " + std::to_string(robot) + ": " +
                                std::to_string(m.pairs.size()) + " pairs, more than the farm accepts (" +
                                std::to_string(limits_.max_pairs) + ")");
  memory::SaveMemory(MemoryPath(robot, memory_id), m);
}

bool Spool::HasMemory(uint32_t robot, uint64_t memory_id) const { return fs::exists(MemoryPath(robot, memory_id)); }

memory::MemoryFile Spool::LoadMemory(uint32_t robot, uint64_t memory_id) const {
  const std::string path = MemoryPath(robot, memory_id);
  std::error_code ec;
  const uint64_t size = fs::file_size(path, ec);
  if (ec) throw memory::MemoryFileError(path + ": no such memory in the spool");
  if (size > limits_.max_file_bytes)
    throw memory::MemoryFileError(path + ": " + std::to_string(size) + " bytes, more than the farm reads (" +
                                  std::to_string(limits_.max_file_bytes) + ")");
  memory::MemoryFile m = memory::LoadMemory(path);
  if (m.pairs.size() > limits_.max_pairs)
    throw memory::MemoryFileError(path + ": " + std::to_string(m.pairs.size()) + " pairs, more than the farm accepts (" +
                                  std::to_string(limits_.max_pairs) + ")");
  return m;
}

void Spool::SaveJob(const Job& job) {
  std::string text;
  google::protobuf::TextFormat::PrintToString(ToProto(job), &text);
  WriteFileAtomic(dir_ + "/jobs/" + std::to_string(job.request_id) + ".job", text);
}

std::optional<Job> Spool::LoadJob(uint64_t request_id) const {
  const std::string path = dir_ + "/jobs/" + std::to_string(request_id) + ".job";
  if (!fs::exists(path)) return std::nullopt;
  return ParseJob(path, limits_.max_file_bytes);
}

std::vector<Job> Spool::LoadJobs(std::vector<std::string>* errors) const {
  std::vector<fs::path> files;
  for (const auto& e : fs::directory_iterator(fs::path(dir_) / "jobs"))
    if (e.is_regular_file() && e.path().extension() == ".job") files.push_back(e.path());
  std::sort(files.begin(), files.end());
  std::vector<Job> jobs;
  for (const fs::path& f : files) {
    try {
      jobs.push_back(ParseJob(f.string(), limits_.max_file_bytes));
    } catch (const std::exception& e) {
      if (errors) errors->push_back(e.what());
      std::error_code ec;
      fs::create_directories(fs::path(dir_) / "jobs" / "bad", ec);
      fs::rename(f, fs::path(dir_) / "jobs" / "bad" / f.filename(), ec);
    }
  }
  return jobs;
}

void Spool::SaveNetwork(uint32_t robot, uint64_t version, const nn::Network& net, const nn::Provenance& prov) {
  nn::SaveNetwork(dir_ + "/networks/" + std::to_string(robot) + "-v" + std::to_string(version) + ".pb", net, prov);
}

bool Spool::HasNetwork(uint32_t robot, uint64_t version) const {
  return fs::exists(dir_ + "/networks/" + std::to_string(robot) + "-v" + std::to_string(version) + ".pb");
}

std::optional<std::pair<nn::Network, nn::Provenance>> Spool::LoadNetwork(uint32_t robot, uint64_t version) const {
  const std::string path = dir_ + "/networks/" + std::to_string(robot) + "-v" + std::to_string(version) + ".pb";
  if (!fs::exists(path)) return std::nullopt;
  nn::NetworkRecord r = nn::LoadNetwork(path);
  return std::make_pair(std::move(r.network), std::move(r.provenance));
}

namespace {

std::string ResultPath(const std::string& dir, uint32_t robot, uint64_t version) {
  return dir + "/results/" + std::to_string(robot) + "-v" + std::to_string(version) + ".txt";
}

}  // namespace

void Spool::SaveResult(const ProbationResult& r) {
  std::ostringstream out;
  out.precision(17);
  out << "robot " << r.robot_id << " version " << r.version << " tick " << r.tick << " kept " << r.kept << " level "
      << r.level << " baseline " << r.baseline << "\n";
  WriteFileAtomic(ResultPath(dir_, r.robot_id, r.version), out.str());
}

bool Spool::HasResult(uint32_t robot, uint64_t version) const { return fs::exists(ResultPath(dir_, robot, version)); }

std::vector<ProbationResult> Spool::LoadResults(uint32_t robot, std::vector<std::string>* errors) const {
  std::vector<ProbationResult> out;
  const std::string prefix = std::to_string(robot) + "-v";
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(fs::path(dir_) / "results", ec)) {
    const std::string name = e.path().filename().string();
    if (name.rfind(prefix, 0) != 0 || e.path().extension() != ".txt") continue;
    std::ifstream in(e.path());
    ProbationResult r;
    std::string k[6];
    if (!(in >> k[0] >> r.robot_id >> k[1] >> r.version >> k[2] >> r.tick >> k[3] >> r.kept >> k[4] >> r.level >> k[5] >>
          r.baseline) ||
        k[0] != "robot" || k[1] != "version" || k[2] != "tick" || k[3] != "kept" || k[4] != "level" ||
        k[5] != "baseline" || r.robot_id != robot || name != std::to_string(robot) + "-v" + std::to_string(r.version) + ".txt" ||
        !(in >> std::ws).eof()) {
      if (errors) errors->push_back(e.path().string() + ": not a probation result (robot R version V tick T kept 0|1 level L baseline B)");
      continue;
    }
    out.push_back(r);
  }
  std::sort(out.begin(), out.end(), [](const auto& a, const auto& b) { return a.version < b.version; });
  return out;
}

}  // namespace shoal::farm
