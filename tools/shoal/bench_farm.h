#pragma once

#include <string>
#include <vector>

namespace shoal::cli {

struct BenchFarmOptions {
  std::string out_dir = "reports/bench-farm";
  int domain = 61;
  int pairs = 2000;              // the memory each request uploads
  int repeats = 5;               // requests per learner in the latency table
  std::vector<int> workers = {1, 2};
  int robots = 20;               // asking at once in the throughput table
  std::string learner = "reactive";
  std::string parameters;
  std::string slow_parameters = "population=60 generations=1000 stall=0";  // the job a worker is killed in
  double kill_after_s = 2;
};

void BenchFarm(const BenchFarmOptions& o);

}  // namespace shoal::cli
