#include "common/learn/robot_model.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <vector>

namespace shoal::learn {
namespace {

double Quantile(std::vector<double> v, double q) {
  const size_t k = static_cast<size_t>(q * static_cast<double>(v.size() - 1));
  std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(k), v.end());
  return v[k];
}

}  // namespace

std::string RobotModel::Text() const {
  char buf[160];
  std::snprintf(buf, sizeof buf, "left %.3g right %.3g noise %.3g speed %.3g (%llu pairs)", left_gain, right_gain,
                sensor_noise, top_speed, static_cast<unsigned long long>(pairs));
  return buf;
}

RobotModel FitRobotModel(std::span<const memory::SensorActionPair> pairs, const RobotModel& prior) {
  // Pairs where both ears hear something: a silent ear says nothing of its gain.
  std::vector<double> ratio;
  std::vector<uint64_t> ticks;
  for (const auto& p : pairs) {
    if (p.left > 1e-9 && p.right > 1e-9 && std::isfinite(p.left) && std::isfinite(p.right)) {
      ratio.push_back(std::log(p.left / p.right));
      ticks.push_back(p.tick);
    }
  }
  if (ratio.size() < kMinFitPairs) return prior;
  RobotModel m = prior;
  m.pairs = ratio.size();
  const double g = std::exp(Quantile(ratio, 0.5));
  m.left_gain = g < 1 ? g : 1.0;
  m.right_gain = g < 1 ? 1.0 : 1.0 / g;
  std::vector<double> jitter;
  for (size_t i = 2; i < ratio.size(); ++i)
    if (ticks[i] == ticks[i - 1] + 1 && ticks[i - 1] == ticks[i - 2] + 1)
      jitter.push_back(std::abs(ratio[i] - 2 * ratio[i - 1] + ratio[i - 2]));
  if (jitter.size() >= kMinFitPairs) {
    // log(L/R) carries two ears' noise, and a second difference sqrt(6) times
    // one sample's; the median of |N(0, s)| is 0.6745 s.
    const double s = Quantile(jitter, 0.5) / 0.6745 / std::sqrt(6.0) / std::sqrt(2.0);
    m.sensor_noise = s < 1e-3 ? 0.0 : s;
  }
  return m;
}

}  // namespace shoal::learn
