#include "common/nn/network_file.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>

#include "common/base/atomic_file.h"

namespace shoal::nn {
namespace {

const std::string kAppendix = std::string(SHOAL_NN_TESTDATA) + "/appendix_network.txt";

std::string TempPath(const std::string& name) {
  const auto dir = std::filesystem::temp_directory_path() / ("shoal_nnfile_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  return (dir / name).string();
}

std::string ErrorOf(const std::string& text) {
  try {
    ParseDissertationNetwork(text, "net.txt");
  } catch (const std::runtime_error& e) {
    return e.what();
  }
  return "";
}

TEST(DissertationNetworkFileTest, ReadsTheAppendixNetwork) {
  const NetworkRecord r = LoadNetwork(kAppendix);
  EXPECT_EQ(r.text_info.network_id, 2);
  EXPECT_EQ(r.network.shape().inputs, 2);
  EXPECT_EQ(r.network.shape().hidden, 4);
  EXPECT_EQ(r.network.shape().outputs, 2);
  EXPECT_EQ(r.network.weights()[0], -0.804);
  EXPECT_EQ(r.network.weights()[15], 0.247);
  for (auto t : r.network.transfer()) EXPECT_EQ(t, TransferFunction::kDiscrete);
}

TEST(DissertationNetworkFileTest, FileRoundTripIsByteExact) {
  const std::string text = ReadFile(kAppendix);
  const NetworkRecord r = ParseDissertationNetwork(text, kAppendix);
  EXPECT_EQ(FormatDissertationNetwork(r.network, r.text_info), text);
}

TEST(DissertationNetworkFileTest, NetworkRoundTripIsExactAtFullPrecision) {
  Rng rng(3);
  const Network net = Network::Random(NetworkShape{}, rng);
  const NetworkRecord back = ParseDissertationNetwork(FormatDissertationNetwork(net, {}), "x");
  EXPECT_TRUE(back.network == net);
}

TEST(DissertationNetworkFileTest, TruncatedFileNamesLineAndWhatWasExpected) {
  const std::string text = ReadFile(kAppendix);
  const std::string cut = text.substr(0, text.find("Weights from hidden layer to output layer node 1"));
  const std::string e = ErrorOf(cut);
  EXPECT_NE(e.find("net.txt:"), std::string::npos) << e;
  EXPECT_NE(e.find("file ends early"), std::string::npos) << e;
  EXPECT_NE(e.find("Weights from hidden layer to output layer node 1"), std::string::npos) << e;
}

TEST(DissertationNetworkFileTest, MalformedValuesAreLocated) {
  std::string text = ReadFile(kAppendix);
  std::string bad = text;
  bad.replace(bad.find("-0.279000"), 9, "-0.27x000");
  std::string e = ErrorOf(bad);
  EXPECT_NE(e.find("net.txt:15:"), std::string::npos) << e;
  EXPECT_NE(e.find("hidden node 1"), std::string::npos) << e;

  bad = text;
  bad.replace(bad.find("0.965000 -0.719000"), 18, "0.965000");
  e = ErrorOf(bad);
  EXPECT_NE(e.find("found 1 number(s), expected 2"), std::string::npos) << e;

  bad = text;
  bad.replace(bad.find("Number inputs"), 13, "Number of inputs");
  e = ErrorOf(bad);
  EXPECT_NE(e.find("net.txt:6: expected 'Number inputs'"), std::string::npos) << e;

  bad = text;
  bad.replace(bad.find("0 0 0 0"), 7, "0 0 3 0");
  e = ErrorOf(bad);
  EXPECT_NE(e.find("transfer function 3"), std::string::npos) << e;
}

TEST(ProtoNetworkFileTest, BinaryAndTextRoundTripWithProvenance) {
  Rng rng(11);
  NetworkShape s;
  s.history = 2;
  s.inputs = 4;
  s.outputs = 3;
  s.output_kind = OutputKind::kWinnerTakeAll;
  const Network net = Network::Random(s, rng);
  Provenance p;
  p.learner = "sim-ga-follow";
  p.parameters = "population: 30";
  p.seed = 42;
  p.fitness = 0.5;
  p.version = 7;
  for (const std::string name : {"n.pb", "n.txtpb"}) {
    const std::string path = TempPath(name);
    SaveNetwork(path, net, p);
    const NetworkRecord r = LoadNetwork(path);
    EXPECT_TRUE(r.network == net) << name;
    EXPECT_EQ(r.network.shape().history, 2);
    EXPECT_EQ(r.network.shape().output_kind, OutputKind::kWinnerTakeAll);
    EXPECT_EQ(r.provenance.learner, "sim-ga-follow");
    EXPECT_EQ(r.provenance.seed, 42u);
    EXPECT_EQ(r.provenance.version, 7u);
  }
}

TEST(ProtoNetworkFileTest, TruncatedBinaryIsRefused) {
  Rng rng(2);
  const std::string path = TempPath("t.pb");
  SaveNetwork(path, Network::Random(NetworkShape{}, rng), {});
  const std::string bytes = ReadFile(path);
  for (size_t cut : {bytes.size() / 2, bytes.size() - 3}) {
    WriteFileAtomic(path, bytes.substr(0, cut));
    EXPECT_THROW(LoadNetwork(path), std::runtime_error) << cut;
  }
}

}  // namespace
}  // namespace shoal::nn
