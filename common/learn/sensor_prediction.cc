#include "common/learn/sensor_prediction.h"

#include <algorithm>
#include <cmath>

#include "common/base/check.h"

namespace shoal::learn {
namespace {

// L, R (relative to the louder), log of I over the memory's loudest, A. The
// log makes a gain a ratio: inverse-square intensity grows steeply near the
// source, and summed differences of I itself would be decided there alone.
constexpr size_t kFeatures = 4;

double Distance2(const std::vector<double>& e, std::span<const double> v) {
  double d = 0;
  for (size_t k = 0; k < v.size(); ++k) d += (e[k] - v[k]) * (e[k] - v[k]);
  return d;
}

// The codebook's averaging blurs actions (an element may say 0.4), so a
// plain nearest match can answer "what if I turned left" with a situation in
// which the robot went straight. The match is sought among the elements
// whose action at that pair rounds to the one asked about, when there are any.
int NearestWithAction(const Codebook& c, std::span<const double> v, size_t at, int action) {
  int best = -1;
  double bd = HUGE_VAL;
  for (size_t j = 0; j < c.size(); ++j) {
    if (std::lround(c[j][at]) != action) continue;
    const double d = Distance2(c[j], v);
    if (d < bd) bd = d, best = static_cast<int>(j);
  }
  return best >= 0 ? best : NearestElement(c, v);
}

}  // namespace

void SensorPredictionParams::Validate() const {
  SHOAL_THROW_UNLESS(codebook_size >= 1, "codebook_size = " + std::to_string(codebook_size) + ": expected >= 1");
  SHOAL_THROW_UNLESS(situation_length >= 2,
                     "situation_length = " + std::to_string(situation_length) + ": expected >= 2 pairs");
  SHOAL_THROW_UNLESS(step >= 1, "step = " + std::to_string(step) + ": expected >= 1 pair");
  SHOAL_THROW_UNLESS(epochs >= 1, "epochs = " + std::to_string(epochs) + ": expected >= 1");
  SHOAL_THROW_UNLESS(learning_rate > 0 && learning_rate <= 1,
                     "learning_rate = " + std::to_string(learning_rate) + ": expected 0 < rate <= 1");
  SHOAL_THROW_UNLESS(neighbourhood >= 0, "neighbourhood = " + std::to_string(neighbourhood) + ": expected >= 0");
}

Codebook Kohonen(const std::vector<std::vector<double>>& data, int size, int epochs, double rate, double radius, Rng& rng) {
  SHOAL_THROW_UNLESS(!data.empty(), "Kohonen: no data");
  SHOAL_THROW_UNLESS(size >= 1 && epochs >= 1, "Kohonen: size and epochs must be >= 1");
  Codebook c(static_cast<size_t>(size));
  for (auto& e : c) e = data[rng.UniformInt(static_cast<uint32_t>(data.size()))];
  const double r0 = radius > 0 ? radius : std::max(1.0, size / 4.0);
  const uint64_t total = static_cast<uint64_t>(epochs) * data.size();
  uint64_t t = 0;
  for (int epoch = 0; epoch < epochs; ++epoch) {
    for (size_t n = 0; n < data.size(); ++n, ++t) {
      const auto& x = data[rng.UniformInt(static_cast<uint32_t>(data.size()))];
      const double frac = 1.0 - static_cast<double>(t) / static_cast<double>(total);
      const double a = rate * frac, r = std::max(0.5, r0 * frac);
      const int win = NearestElement(c, x);
      const int reach = static_cast<int>(std::ceil(2 * r));
      for (int j = std::max(0, win - reach); j <= std::min(size - 1, win + reach); ++j) {
        const double h = std::exp(-static_cast<double>((j - win) * (j - win)) / (2 * r * r));
        auto& e = c[static_cast<size_t>(j)];
        for (size_t k = 0; k < e.size(); ++k) e[k] += a * h * (x[k] - e[k]);
      }
    }
  }
  return c;
}

int NearestElement(const Codebook& c, std::span<const double> v) {
  int best = 0;
  double bd = HUGE_VAL;
  for (size_t j = 0; j < c.size(); ++j) {
    const double d = Distance2(c[j], v);
    if (d < bd) bd = d, best = static_cast<int>(j);
  }
  return best;
}

std::vector<double> Predict(const Codebook& c, std::span<const double> prefix, size_t features) {
  SHOAL_THROW_UNLESS(!c.empty() && features >= 1 && prefix.size() % features == 0 &&
                         prefix.size() + features <= c[0].size(),
                     "Predict: the prefix must be whole pairs, shorter than a codebook element");
  const auto& e = c[static_cast<size_t>(NearestElement(c, prefix))];
  const auto at = static_cast<std::ptrdiff_t>(prefix.size());
  return {e.begin() + at, e.begin() + at + static_cast<std::ptrdiff_t>(features)};
}

TrainingSet SensorPredictionSet(std::span<const memory::SensorActionPair> m, const SensorPredictionParams& p,
                                SensorPredictionStats* stats, Codebook* codebook) {
  p.Validate();
  const auto len = static_cast<size_t>(p.situation_length), step = static_cast<size_t>(p.step);
  const size_t span = (len - 1) * step;
  SHOAL_THROW_UNLESS(m.size() > span, "memory has " + std::to_string(m.size()) + " pairs; a situation of " +
                                          std::to_string(len) + " pairs " + std::to_string(step) +
                                          " apart needs more than " + std::to_string(span));
  double peak = 0;
  for (const auto& q : m) peak = std::max(peak, q.intensity);
  std::vector<std::vector<double>> data;
  for (size_t at = 0; at + span < m.size(); ++at) {
    if (m[at + span].tick - m[at].tick != span) continue;  // an episode boundary or a lost reading inside
    std::vector<double> v;
    v.reserve(len * kFeatures);
    for (size_t t = at; t <= at + span; t += step) {
      const double big = std::max(m[t].left, m[t].right);
      v.insert(v.end(), {big > 0 ? m[t].left / big : 0, big > 0 ? m[t].right / big : 0,
                         peak > 0 && m[t].intensity > 0 ? std::max(-10.0, std::log(m[t].intensity / peak)) : -10.0, static_cast<double>(m[t].action)});
    }
    data.push_back(std::move(v));
  }
  SHOAL_THROW_UNLESS(!data.empty(), "memory has no stretch of " + std::to_string(span + 1) + " consecutive ticks");
  auto mirrored = [&](std::vector<double> e) {
    // The whole situation mirrored: left and right swapped, every action turned the other way.
    for (size_t t = 0; t < len; ++t) {
      std::swap(e[t * kFeatures], e[t * kFeatures + 1]);
      e[t * kFeatures + 3] = -e[t * kFeatures + 3];
    }
    return e;
  };
  // §6.2 mirrors at both levels: the memory's situations, so that the map
  // learns both sides alike, and the codebook, so that every element's mirror
  // is there exactly whatever the map's random start.
  if (p.mirror)
    for (size_t i = 0, n = data.size(); i < n; ++i) data.push_back(mirrored(data[i]));
  Rng rng = Rng::Derive(p.seed, 0x736f666dULL);  // "sofm"
  Codebook code = Kohonen(data, p.codebook_size, p.epochs, p.learning_rate, p.neighbourhood, rng);
  SensorPredictionStats st;
  st.situations = data.size();
  double qe = 0;
  for (const auto& x : data) qe += std::sqrt(Distance2(code[static_cast<size_t>(NearestElement(code, x))], x));
  st.quantisation_error = qe / static_cast<double>(data.size());
  if (p.mirror) {
    for (size_t j = 0, n = code.size(); j < n; ++j) code.push_back(mirrored(code[j]));
    st.mirrored = code.size() / 2;
  }
  st.codebook = code.size();
  TrainingSet set;
  set.history = 1;
  set.reading_size = 2;
  const size_t dims = (len - 1) * kFeatures;  // pairs 0 .. len-2; the action of len-2 is the one asked about
  const size_t asked = dims - 1, intensity_next = dims + 2, intensity_now = dims - kFeatures + 2;
  std::vector<double> z(dims);
  for (size_t j = 0; j < code.size(); ++j) {
    const auto& c = code[j];
    TrainingExample e;
    e.window = {c[dims - kFeatures], c[dims - kFeatures + 1]};
    e.rewarded = true;
    e.mirrored = j >= code.size() - st.mirrored;
    e.set = e.mirrored ? "codebook-mirrored" : "codebook";
    std::copy(c.begin(), c.begin() + static_cast<std::ptrdiff_t>(dims), z.begin());
    for (int a = -1; a <= 1; ++a) {
      z[asked] = a;
      const auto& match = code[static_cast<size_t>(NearestWithAction(code, z, asked, a))];
      e.reward[static_cast<size_t>(a + 1)] = (match[intensity_next] - match[intensity_now]);
    }
    const auto best = std::max_element(e.reward.begin(), e.reward.end()) - e.reward.begin();
    ++st.best_action[static_cast<size_t>(best)];
    e.action = static_cast<int8_t>(best - 1);  // for people reading the set; the fitness uses the rewards
    set.examples.push_back(std::move(e));
  }
  if (stats) *stats = st;
  if (codebook) *codebook = std::move(code);
  return set;
}

}  // namespace shoal::learn
