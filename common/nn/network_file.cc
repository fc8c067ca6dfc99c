#include "common/nn/network_file.h"

#include <google/protobuf/io/tokenizer.h>
#include <google/protobuf/text_format.h>

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <sstream>
#include <stdexcept>
#include <string_view>
#include <vector>

#include "common/base/atomic_file.h"

namespace shoal::nn {
namespace {

constexpr const char* kTitle = "Feed-forward network weights.";
constexpr const char* kTransferHeader = "Transfer function (0-discrete, 1-linear, 2-discrete)";
constexpr const char* kEnd = "End of network, good-bye";

std::string Trim(std::string_view s) {
  size_t b = 0, e = s.size();
  while (b < e && (s[b] == ' ' || s[b] == '\t' || s[b] == '\r')) ++b;
  while (e > b && (s[e - 1] == ' ' || s[e - 1] == '\t' || s[e - 1] == '\r')) --e;
  return std::string(s.substr(b, e - b));
}

class LineReader {
 public:
  LineReader(const std::string& text, const std::string& path) : path_(path) {
    std::istringstream in(text);
    std::string line;
    while (std::getline(in, line)) lines_.push_back(Trim(line));
  }
  [[noreturn]] void Fail(const std::string& what) const {
    throw std::runtime_error(path_ + ":" + std::to_string(line_ + (line_ < lines_.size() ? 1 : 0)) + ": " + what);
  }
  const std::string& Next(const std::string& expecting) {
    while (line_ < lines_.size() && lines_[line_].empty()) ++line_;
    if (line_ >= lines_.size()) {
      line_ = lines_.size();
      throw std::runtime_error(path_ + ":" + std::to_string(lines_.size()) + ": file ends early, expected " + expecting);
    }
    return lines_[line_++];
  }
  void Expect(const std::string& label) {
    const std::string& got = Next("'" + label + "'");
    if (got != label) {
      --line_;
      Fail("expected '" + label + "', found '" + got + "'");
    }
  }
  std::vector<double> Numbers(size_t count, const std::string& field) {
    const std::string& got = Next(std::to_string(count) + " number(s) for " + field);
    std::vector<double> out;
    const char* p = got.c_str();
    while (*p) {
      while (*p == ' ' || *p == '\t') ++p;
      if (!*p) break;
      char* end = nullptr;
      errno = 0;
      const double v = std::strtod(p, &end);
      if (end == p || errno == ERANGE || !std::isfinite(v)) {
        --line_;
        Fail(field + ": '" + std::string(p).substr(0, 20) + "' is not a finite number");
      }
      out.push_back(v);
      p = end;
    }
    if (out.size() != count) {
      --line_;
      Fail(field + ": found " + std::to_string(out.size()) + " number(s), expected " + std::to_string(count));
    }
    return out;
  }
  int Integer(const std::string& field, int lo, int hi) {
    const double v = Numbers(1, field)[0];
    if (v != std::floor(v) || v < lo || v > hi) {
      --line_;
      Fail(field + ": " + Trim(lines_[line_]) + " is not an integer in " + std::to_string(lo) + ".." + std::to_string(hi));
    }
    return static_cast<int>(v);
  }
  const std::string& path() const { return path_; }

 private:
  std::string path_;
  std::vector<std::string> lines_;
  size_t line_ = 0;
};

std::string FormatWeight(double w) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%f", w);
  if (std::strtod(buf, nullptr) == w) return buf;
  std::snprintf(buf, sizeof buf, "%.17g", w);
  return buf;
}

}  // namespace

NetworkFormat FormatForPath(const std::string& path) {
  auto ends = [&](std::string_view suffix) {
    return path.size() >= suffix.size() && path.compare(path.size() - suffix.size(), suffix.size(), suffix) == 0;
  };
  if (ends(".pb")) return NetworkFormat::kProtoBinary;
  if (ends(".txtpb") || ends(".textpb")) return NetworkFormat::kProtoText;
  return NetworkFormat::kDissertationText;
}

NetworkRecord ParseDissertationNetwork(const std::string& text, const std::string& path, const NetworkShape& defaults) {
  LineReader in(text, path);
  in.Expect(kTitle);
  in.Expect("Network id");
  DissertationFileInfo info;
  info.network_id = in.Integer("network id", 0, 1 << 30);
  in.Expect(kTransferHeader);
  info.transfer_header = in.Integer("transfer function", 0, kTransferFunctionCount - 1);
  in.Expect("Number inputs");
  NetworkShape shape = defaults;
  shape.inputs = in.Integer("number inputs", 1, 4096);
  in.Expect("Hidden layer size");
  shape.hidden = in.Integer("hidden layer size", 1, 4096);
  in.Expect("Number outputs");
  shape.outputs = in.Integer("number outputs", 1, 64);
  if (shape.inputs % shape.history != 0) shape.history = 1;
  std::vector<double> weights;
  weights.reserve(shape.weight_count());
  for (int j = 0; j < shape.hidden; ++j) {
    const std::string label = "Weights from input layer to hidden layer node " + std::to_string(j);
    in.Expect(label);
    auto w = in.Numbers(shape.inputs, "weights of hidden node " + std::to_string(j));
    weights.insert(weights.end(), w.begin(), w.end());
  }
  for (int o = 0; o < shape.outputs; ++o) {
    const std::string label = "Weights from hidden layer to output layer node " + std::to_string(o);
    in.Expect(label);
    auto w = in.Numbers(shape.hidden, "weights of output node " + std::to_string(o));
    weights.insert(weights.end(), w.begin(), w.end());
  }
  in.Expect("Transfer functions.");
  std::vector<TransferFunction> transfer;
  for (double t : in.Numbers(shape.hidden, "transfer functions")) {
    if (t != 0 && t != 1 && t != 2) in.Fail("transfer function " + FormatWeight(t) + ": expected 0, 1 or 2");
    transfer.push_back(static_cast<TransferFunction>(static_cast<int>(t)));
  }
  in.Expect(kEnd);
  try {
    return {Network(shape, std::move(weights), std::move(transfer)), Provenance{}, info};
  } catch (const std::invalid_argument& e) {
    throw std::runtime_error(path + ": " + e.what());
  }
}

std::string FormatDissertationNetwork(const Network& net, const DissertationFileInfo& info) {
  const auto& s = net.shape();
  std::string out;
  auto line = [&](const std::string& l) { out += l + "\n"; };
  line(kTitle);
  line("Network id");
  line(std::to_string(info.network_id));
  line(kTransferHeader);
  line(std::to_string(info.transfer_header));
  line("Number inputs");
  line(std::to_string(s.inputs));
  line("Hidden layer size");
  line(std::to_string(s.hidden));
  line("Number outputs");
  line(std::to_string(s.outputs));
  const auto& w = net.weights();
  size_t k = 0;
  auto row = [&](int count) {
    std::string l;
    for (int i = 0; i < count; ++i) l += (i ? " " : "") + FormatWeight(w[k++]);
    line(l);
  };
  for (int j = 0; j < s.hidden; ++j) {
    line("Weights from input layer to hidden layer node " + std::to_string(j));
    row(s.inputs);
  }
  for (int o = 0; o < s.outputs; ++o) {
    line("Weights from hidden layer to output layer node " + std::to_string(o));
    row(s.hidden);
  }
  line("Transfer functions.");
  std::string t;
  for (int j = 0; j < s.hidden; ++j) t += (j ? " " : "") + std::to_string(static_cast<int>(net.transfer()[j]));
  line(t);
  line(kEnd);
  return out;
}

proto::Network ToProto(const Network& net, const Provenance& prov) {
  proto::Network m;
  m.set_format_version(1);
  const auto& s = net.shape();
  auto* ps = m.mutable_shape();
  ps->set_inputs(static_cast<uint32_t>(s.inputs));
  ps->set_hidden(static_cast<uint32_t>(s.hidden));
  ps->set_outputs(static_cast<uint32_t>(s.outputs));
  ps->set_history(static_cast<uint32_t>(s.history));
  ps->set_output_kind(s.output_kind == OutputKind::kWinnerTakeAll ? proto::WINNER_TAKE_ALL : proto::CONTINUOUS);
  ps->set_input_transform(s.input_transform == InputTransform::kRelative ? proto::RELATIVE : proto::RAW);
  ps->set_input_min(s.input_min);
  ps->set_input_max(s.input_max);
  ps->set_output_min(s.output_min);
  ps->set_output_max(s.output_max);
  for (double w : net.weights()) m.add_weights(w);
  for (auto t : net.transfer()) m.add_transfer(static_cast<proto::TransferFunction>(t));
  auto* pp = m.mutable_provenance();
  pp->set_learner(prov.learner);
  pp->set_parameters(prov.parameters);
  pp->set_seed(prov.seed);
  pp->set_fitness(prov.fitness);
  pp->set_fitness_kind(prov.fitness_kind);
  pp->set_version(prov.version);
  pp->set_created_utc(prov.created_utc);
  return m;
}

NetworkRecord FromProto(const proto::Network& m, const std::string& path) {
  if (m.format_version() != 1)
    throw std::runtime_error(path + ": format_version " + std::to_string(m.format_version()) + ": expected 1");
  if (!m.has_shape()) throw std::runtime_error(path + ": shape: missing");
  const auto& ps = m.shape();
  NetworkShape s;
  s.inputs = static_cast<int>(ps.inputs());
  s.hidden = static_cast<int>(ps.hidden());
  s.outputs = static_cast<int>(ps.outputs());
  s.history = static_cast<int>(ps.history());
  s.output_kind = ps.output_kind() == proto::WINNER_TAKE_ALL ? OutputKind::kWinnerTakeAll : OutputKind::kContinuous;
  s.input_transform = ps.input_transform() == proto::RELATIVE ? InputTransform::kRelative : InputTransform::kRaw;
  s.input_min = ps.input_min();
  s.input_max = ps.input_max();
  s.output_min = ps.output_min();
  s.output_max = ps.output_max();
  std::vector<TransferFunction> t;
  for (int v : m.transfer()) {
    if (v < 0 || v >= kTransferFunctionCount)
      throw std::runtime_error(path + ": transfer: " + std::to_string(v) + ": expected 0, 1 or 2");
    t.push_back(static_cast<TransferFunction>(v));
  }
  Provenance prov;
  prov.learner = m.provenance().learner();
  prov.parameters = m.provenance().parameters();
  prov.seed = m.provenance().seed();
  prov.fitness = m.provenance().fitness();
  prov.fitness_kind = m.provenance().fitness_kind();
  prov.version = m.provenance().version();
  prov.created_utc = m.provenance().created_utc();
  try {
    return {Network(s, std::vector<double>(m.weights().begin(), m.weights().end()), std::move(t)), prov, {}};
  } catch (const std::invalid_argument& e) {
    throw std::runtime_error(path + ": " + e.what());
  }
}

NetworkRecord LoadNetwork(const std::string& path, const NetworkShape& text_defaults) {
  const std::string text = ReadFile(path);
  switch (FormatForPath(path)) {
    case NetworkFormat::kDissertationText:
      return ParseDissertationNetwork(text, path, text_defaults);
    case NetworkFormat::kProtoBinary: {
      proto::Network m;
      if (!m.ParseFromString(text)) throw std::runtime_error(path + ": not a shoal network (binary protobuf parse failed; truncated?)");
      return FromProto(m, path);
    }
    case NetworkFormat::kProtoText: {
      proto::Network m;
      google::protobuf::TextFormat::Parser parser;
      struct Collector : google::protobuf::io::ErrorCollector {
        std::string first;
        void AddError(int line, int col, const std::string& msg) override {
          if (first.empty()) first = std::to_string(line + 1) + ":" + std::to_string(col + 1) + ": " + msg;
        }
      } errors;
      parser.RecordErrorsTo(&errors);
      if (!parser.ParseFromString(text, &m)) throw std::runtime_error(path + ":" + errors.first);
      return FromProto(m, path);
    }
  }
  throw std::logic_error("unreachable");
}

void SaveNetwork(const std::string& path, const Network& net, const Provenance& prov, const DissertationFileInfo& info) {
  switch (FormatForPath(path)) {
    case NetworkFormat::kDissertationText:
      // The dissertation's format has no field for it; a reader would feed raw ears
      // to a network trained on relative ones.
      if (net.shape().input_transform != InputTransform::kRaw)
        throw std::runtime_error(path + ": the dissertation's text format cannot record a relative input transform; use .pb or .txtpb");
      WriteFileAtomic(path, FormatDissertationNetwork(net, info));
      return;
    case NetworkFormat::kProtoBinary: {
      std::string bytes;
      ToProto(net, prov).SerializeToString(&bytes);
      WriteFileAtomic(path, bytes);
      return;
    }
    case NetworkFormat::kProtoText: {
      std::string text;
      google::protobuf::TextFormat::PrintToString(ToProto(net, prov), &text);
      WriteFileAtomic(path, text);
      return;
    }
  }
}

}  // namespace shoal::nn
