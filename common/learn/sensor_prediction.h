// Unsupervised learning by sensor prediction (§6.1-6.2, Tables 6.1-6.3). A
// Kohonen self-organising map turns the memory into a codebook of
// situations (`codebook_size` elements of `situation_length` pairs; 128 x 4
// in the dissertation). A candidate network is asked, for every codebook situation,
// which action it would take at its last-but-one pair; the codebook element
// nearest to the situation completed with that action predicts the sensor
// values that follow — the candle/hand question of Table 6.3 — and the
// fitness is the energy gained: predicted intensity over the intensity the
// match starts from (a log ratio), summed over the codebook. Nothing labels any action
// right or wrong: what the memory says an action leads to does.
//
// The predictions depend only on the codebook, so they are computed once per
// (situation, action); the GA then scores a network by looking them up. The
// network is reactive, as in the dissertation (§6.4).
#pragma once

#include <span>
#include <vector>

#include "common/base/rng.h"
#include "common/learn/learn.h"
#include "common/memory/recent_memory.h"

namespace shoal::learn {

struct SensorPredictionParams {
  int codebook_size = 128;
  int situation_length = 4;
  int step = 7;                    // ticks between a situation's pairs (140 ms at 20 ms a tick)
  int epochs = 20;                 // passes over the memory's situations
  double learning_rate = 0.5;      // at the start, falling linearly to 0
  double neighbourhood = 0;        // initial radius in codebook indices; 0: codebook_size / 4
  bool mirror = true;              // codebook-level mirroring (§6.2)
  uint64_t seed = 1;
  void Validate() const;
  bool operator==(const SensorPredictionParams&) const = default;
};

// A codebook element: the values of its pairs in order, `features` per pair.
using Codebook = std::vector<std::vector<double>>;
// The self-organising map of §6.1 on a one-dimensional lattice: elements
// start as random data vectors; each presentation pulls the winner and its
// lattice neighbours (Gaussian, radius shrinking to the winner alone) toward
// the vector, with a learning rate falling to zero.
Codebook Kohonen(const std::vector<std::vector<double>>& data, int size, int epochs, double rate, double radius, Rng& rng);
// The index of the element nearest to `v` over its first v.size() values.
int NearestElement(const Codebook& c, std::span<const double> v);
// Table 6.3: the values of the pair that completes the situation `prefix`
// (whole pairs, the last one's action the one asked about), from the element
// nearest to it.
std::vector<double> Predict(const Codebook& c, std::span<const double> prefix, size_t features);

struct SensorPredictionStats {
  size_t situations = 0, codebook = 0, mirrored = 0;
  double quantisation_error = 0;  // mean distance of a situation to its element
  std::array<size_t, 3> best_action{};  // elements whose largest predicted gain is left / straight / right
};

// A training set of rewarded examples: one per codebook element, the
// network's input its last-but-one reading (L, R relative), the reward per
// action the predicted energy gain.
TrainingSet SensorPredictionSet(std::span<const memory::SensorActionPair> memory, const SensorPredictionParams& p,
                                SensorPredictionStats* stats = nullptr, Codebook* codebook = nullptr);

}  // namespace shoal::learn
