// The elite GA of the dissertation's §3.4: the best `elite_fraction` of each
// generation passes unchanged to the next, and the rest of the next generation
// is bred from those elites only (crossover + mutation). Each individual is a
// weights chromosome in [-1, 1] plus an enumerated chromosome (for networks:
// one transfer-function gene per hidden node).
//
// Every individual of every generation is evaluated afresh (the dissertation's fitness
// tests are random, so an elite's old score is not reused). Fitness is a cost
// when `minimize` is set (the dissertation's follow distance), a score otherwise.
//
// Determinism: evaluation of individual i in generation g draws from
// Rng::Derive(seed, g, i), breeding from one sequential stream; results are
// identical for a seed whatever the thread count. The fitness function is
// called concurrently and must be thread-safe.
#pragma once

#include <cstdint>
#include <functional>
#include <span>
#include <optional>
#include <vector>

#include "common/base/parallel.h"
#include "common/base/rng.h"

namespace shoal::ga {

struct Genome {
  std::vector<double> weights;  // each in [-1, 1]
  std::vector<uint8_t> genes;   // each in [0, gene_values)
  bool operator==(const Genome&) const = default;
};

enum class Crossover { kOnePoint, kUniform };

struct EliteGaParams {
  int population = 30;
  double elite_fraction = 0.2;      // (0, 1)
  double mutation_rate = 0.3;       // per-gene probability
  double mutation_magnitude = 0.5;  // a mutated weight moves by U(-m, m), then is clamped to [-1, 1]
  int generations = 200;            // upper bound
  int stall_generations = 0;        // > 0: stop after this many generations without a new best
  Crossover crossover = Crossover::kOnePoint;
  bool minimize = true;
  uint64_t seed = 1;
  // Throws std::invalid_argument naming the field.
  void Validate() const;
  int elite_count() const;
};

struct GenerationStats {
  int generation = 0;
  double best = 0;   // best score of this generation's evaluation
  double mean = 0;
  double worst = 0;
};

struct GaResult {
  Genome best;        // best individual of the last evaluated generation (the dissertation's rule)
  double best_score = 0;
  std::vector<GenerationStats> history;
  bool stalled = false;  // stopped by stall_generations
  uint64_t evaluations = 0;
};

using FitnessFn = std::function<double(const Genome&, Rng&)>;
// Scores genomes[i], drawing from rngs[i], into scores[i]: for a fitness that
// evaluates several individuals together. Each individual's generator is the
// one FitnessFn would get, so batching never changes a score.
using BatchFitnessFn =
    std::function<void(std::span<const Genome* const> genomes, std::span<Rng> rngs, std::span<double> scores)>;
using ProgressFn = std::function<void(const GenerationStats&)>;

class EliteGa {
 public:
  EliteGa(const EliteGaParams& params, int weight_count, int gene_count, int gene_values);

  // `seed_genome`, if given, is individual 0 of the first generation.
  GaResult Run(const FitnessFn& fitness, ThreadPool& pool, const std::optional<Genome>& seed_genome = {},
               const ProgressFn& progress = {}) const;
  // The same run, handing the fitness `batch` individuals at a time.
  GaResult Run(const BatchFitnessFn& fitness, int batch, ThreadPool& pool,
               const std::optional<Genome>& seed_genome = {}, const ProgressFn& progress = {}) const;

  Genome RandomGenome(Rng& rng) const;
  Genome Breed(const Genome& a, const Genome& b, Rng& rng) const;

 private:
  EliteGaParams p_;
  int weight_count_, gene_count_, gene_values_;
};

}  // namespace shoal::ga
