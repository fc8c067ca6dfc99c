#include "common/farm/job.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>

#include "common/evaluate/explore.h"

namespace shoal::farm {
namespace {

Spool MakeSpool(const std::string& name) {
  const std::string d = testing::TempDir() + "/job-" + name + "-" + std::to_string(getpid());
  std::filesystem::remove_all(d);
  return Spool(d);
}

memory::MemoryFile Explored(double seconds, uint64_t seed) {
  memory::MemoryFile m;
  m.header.robot = 4;
  m.pairs = evaluate::PurposefulMemory(seconds, seed);
  return m;
}

Job Request(const std::string& learner, const std::string& parameters = "population=20 generations=30") {
  return {.request_id = 11, .robot_id = 4, .memory_id = 1, .learner = learner, .parameters = parameters, .seed = 3,
          .version = 2};
}

TEST(RunJob, LearnsWithTheRegistrysLearnerTheSameWhateverTheThreads) {
  Spool s = MakeSpool("learn");
  s.SaveMemory(4, 1, Explored(60, 1));
  ThreadPool one(1), two(2);
  int progress = 0;
  const JobResult a = RunJob(Request("reactive"), s, one, [&](const ga::GenerationStats&) { ++progress; });
  ASSERT_TRUE(a.ok()) << a.message;
  EXPECT_GT(progress, 0);
  EXPECT_EQ(a.provenance.learner, "reactive");
  EXPECT_EQ(a.provenance.seed, 3u);
  const JobResult b = RunJob(Request("reactive"), s, two);
  ASSERT_TRUE(b.ok()) << b.message;
  EXPECT_EQ(a.network, b.network);  // a second worker pushes the same network for the request
}

TEST(RunJob, EachFaultIsTheOneLineShoalLearnWouldPrint) {
  Spool s = MakeSpool("faults");
  memory::MemoryFile straight;
  for (uint64_t t = 0; t < 500; ++t)
    straight.pairs.push_back({.left = 0.2, .intensity = 0.2, .right = 0.2, .tick = t, .time = 0.02 * static_cast<double>(t)});
  s.SaveMemory(4, 1, straight);
  ThreadPool pool(1);
  const std::vector<std::pair<Job, std::string>> cases = {
      {Request("gradient-descent"), "learner 'gradient-descent': expected"},
      {Request("onboard-estimation"), "needs a teacher's samples: it stays onboard"},
      {Request("reactive", "colour=3"), "parameters: 'colour'"},
      {Request("reactive"), "no training examples"},
      {[] {
         Job j = Request("reactive");
         j.memory_id = 9;
         return j;
       }(),
       "no such memory in the spool"},
      {[] {
         Job j = Request("reactive");
         j.restore_version = 1;
         return j;
       }(),
       "never saw that version"}};
  for (const auto& [job, words] : cases) {
    const JobResult r = RunJob(job, s, pool);
    EXPECT_FALSE(r.ok()) << words;
    EXPECT_NE(r.message.find(words), std::string::npos) << r.message;
    EXPECT_EQ(r.message.find('\n'), std::string::npos) << r.message;
  }
}

TEST(RunJob, AMemoryWithoutTurnsGivesNoController) {
  Spool s = MakeSpool("noturns");
  memory::MemoryFile m = Explored(60, 4);
  std::erase_if(m.pairs, [](const memory::SensorActionPair& p) { return p.action != 0; });
  for (size_t i = 0; i < m.pairs.size(); ++i) m.pairs[i].tick = i, m.pairs[i].time = 0.02 * static_cast<double>(i);
  s.SaveMemory(4, 1, m);
  ThreadPool pool(1);
  const JobResult r = RunJob(Request("reactive"), s, pool);
  EXPECT_FALSE(r.ok());
  EXPECT_NE(r.message.find("the memory has no usable turns (0 left"), std::string::npos) << r.message;
}

TEST(RunJob, GaSimRunsTheChapter3GaOnTheModelFittedToTheMemory) {
  Spool s = MakeSpool("gasim");
  memory::MemoryFile m = Explored(60, 3);
  for (auto& p : m.pairs) p.left *= 0.5;  // a fouled left microphone
  s.SaveMemory(4, 1, m);
  ThreadPool pool(1);
  const JobResult r = RunJob(Request("ga-sim", "population=10 generations=5"), s, pool);
  ASSERT_TRUE(r.ok()) << r.message;
  EXPECT_EQ(r.network->shape().output_kind, nn::OutputKind::kContinuous);
  EXPECT_EQ(r.provenance.learner, "ga-sim");
  // An explorer's memory is not a follower's (its source is not ahead on
  // average), so the fit is near, not at, the halved gain.
  const size_t at = r.message.find("on left ");
  ASSERT_NE(at, std::string::npos) << r.message;
  EXPECT_NEAR(std::stod(r.message.substr(at + 8)), 0.5, 0.05) << r.message;
  EXPECT_NE(r.message.find(" right 1 "), std::string::npos) << r.message;
  EXPECT_EQ(r.generations, 5);
  // Its tests start up to 20 m behind the leader by default, so that the
  // follower also finds a leader it has fallen behind; at 0, 1 m as the
  // scenario's train { } says. The far starts cost mean distance while the
  // follower closes in.
  EXPECT_NE(r.provenance.parameters.find("start_distance=1..20"), std::string::npos) << r.provenance.parameters;
  const JobResult near = RunJob(Request("ga-sim", "population=10 generations=5 start-distance-max=0"), s, pool);
  ASSERT_TRUE(near.ok()) << near.message;
  EXPECT_NE(near.provenance.parameters.find("start_distance=1"), std::string::npos) << near.provenance.parameters;
  EXPECT_EQ(near.provenance.parameters.find("start_distance=1.."), std::string::npos) << near.provenance.parameters;
  EXPECT_GT(r.score, near.score + 1.0) << r.score << " vs " << near.score;
}

TEST(RunJob, ARollbackReissuesTheStoredNetwork) {
  Spool s = MakeSpool("restore");
  s.SaveMemory(4, 1, Explored(60, 2));
  ThreadPool pool(1);
  const JobResult learned = RunJob(Request("reactive"), s, pool);
  ASSERT_TRUE(learned.ok()) << learned.message;
  s.SaveNetwork(4, 1, *learned.network, learned.provenance);
  Job j = Request("reactive");
  j.restore_version = 1;
  j.version = 5;
  const JobResult r = RunJob(j, s, pool);
  ASSERT_TRUE(r.ok()) << r.message;
  EXPECT_EQ(r.network, learned.network);
  EXPECT_NE(r.message.find("v1 re-issued as v5"), std::string::npos) << r.message;
}

}  // namespace
}  // namespace shoal::farm

namespace shoal::farm {
namespace {

// One request may not ask a worker for more than it can give: the learners
// take population and generations up to 10^6 each.
TEST(CheckBudget, ARequestAskingMoreThanTheWorkerHasIsRefusedByName) {
  const learn::Learner& reactive = learn::FindLearner("reactive");
  const auto refusal = [&](const std::string& params) -> std::string {
    try {
      CheckBudget(learn::ParseSettings(reactive, params, 1));
      return "";
    } catch (const std::invalid_argument& e) {
      return e.what();
    }
  };
  EXPECT_EQ(refusal(""), "");  // the learner's defaults
  EXPECT_EQ(refusal("population=50 generations=200 hidden=8"), "");
  EXPECT_EQ(refusal("population=1000000 generations=1000000 hidden=4096"),
            "parameters: population = 1e+06: over the worker's budget of 10000");
  EXPECT_EQ(refusal("generations=1000000"), "parameters: generations = 1e+06: over the worker's budget of 100000");
  EXPECT_EQ(refusal("hidden=4096"), "parameters: hidden = 4096: over the worker's budget of 64");
  EXPECT_EQ(refusal("population=5000 generations=5000"),
            "parameters: population x generations = 2.5e+07: over the worker's budget of 1e+06");
  EXPECT_EQ(refusal("population=10000 generations=100 hidden=64"), "");  // at every bound: 123 MB of networks
  // RunJob says the same for a job that was spooled or handed on before it.
  Spool s = MakeSpool("budget");
  s.SaveMemory(4, 1, Explored(20, 1));
  ThreadPool pool(1);
  const JobResult r = RunJob(Request("reactive", "population=1000000"), s, pool);
  EXPECT_FALSE(r.ok());
  EXPECT_NE(r.message.find("over the worker's budget"), std::string::npos) << r.message;
}

}  // namespace
}  // namespace shoal::farm
