#include "common/ga/elite_ga.h"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <string>

#include "common/base/check.h"

namespace shoal::ga {

void EliteGaParams::Validate() const {
  SHOAL_THROW_UNLESS(population >= 2, "population = " + std::to_string(population) + ": expected >= 2");
  SHOAL_THROW_UNLESS(elite_fraction > 0 && elite_fraction < 1,
                     "elite_fraction = " + std::to_string(elite_fraction) + ": expected 0 < fraction < 1");
  SHOAL_THROW_UNLESS(mutation_rate >= 0 && mutation_rate <= 1,
                     "mutation_rate = " + std::to_string(mutation_rate) + ": expected 0..1");
  SHOAL_THROW_UNLESS(mutation_magnitude >= 0 && mutation_magnitude <= 2,
                     "mutation_magnitude = " + std::to_string(mutation_magnitude) + ": expected 0..2");
  SHOAL_THROW_UNLESS(generations >= 1, "generations = " + std::to_string(generations) + ": expected >= 1");
  SHOAL_THROW_UNLESS(stall_generations >= 0, "stall_generations: expected >= 0");
}

int EliteGaParams::elite_count() const {
  const int e = static_cast<int>(std::lround(elite_fraction * population));
  return std::clamp(e, 1, population - 1);
}

EliteGa::EliteGa(const EliteGaParams& params, int weight_count, int gene_count, int gene_values)
    : p_(params), weight_count_(weight_count), gene_count_(gene_count), gene_values_(gene_values) {
  p_.Validate();
  SHOAL_THROW_UNLESS(weight_count >= 1, "GA needs at least one weight");
  SHOAL_THROW_UNLESS(gene_count >= 0 && gene_values >= 1 && gene_values <= 256, "GA gene layout out of range");
}

Genome EliteGa::RandomGenome(Rng& rng) const {
  Genome g;
  g.weights.resize(weight_count_);
  for (auto& w : g.weights) w = rng.Uniform(-1.0, 1.0);
  g.genes.resize(gene_count_);
  for (auto& t : g.genes) t = static_cast<uint8_t>(rng.UniformInt(static_cast<uint32_t>(gene_values_)));
  return g;
}

Genome EliteGa::Breed(const Genome& a, const Genome& b, Rng& rng) const {
  Genome c = a;
  // Each chromosome crosses over on its own (weights with weights, genes with genes).
  auto cross = [&](auto& child, const auto& other) {
    const size_t n = child.size();
    if (n == 0) return;
    if (p_.crossover == Crossover::kOnePoint) {
      const size_t cut = rng.UniformInt(static_cast<uint32_t>(n + 1));
      for (size_t i = cut; i < n; ++i) child[i] = other[i];
    } else {
      for (size_t i = 0; i < n; ++i)
        if (rng.Bernoulli(0.5)) child[i] = other[i];
    }
  };
  cross(c.weights, b.weights);
  cross(c.genes, b.genes);
  for (auto& w : c.weights)
    if (rng.Bernoulli(p_.mutation_rate))
      w = std::clamp(w + rng.Uniform(-p_.mutation_magnitude, p_.mutation_magnitude), -1.0, 1.0);
  for (auto& t : c.genes)
    if (rng.Bernoulli(p_.mutation_rate)) t = static_cast<uint8_t>(rng.UniformInt(static_cast<uint32_t>(gene_values_)));
  return c;
}

GaResult EliteGa::Run(const FitnessFn& fitness, ThreadPool& pool, const std::optional<Genome>& seed_genome,
                      const ProgressFn& progress) const {
  auto one_by_one = [&](std::span<const Genome* const> genomes, std::span<Rng> rngs, std::span<double> scores) {
    for (size_t i = 0; i < genomes.size(); ++i) scores[i] = fitness(*genomes[i], rngs[i]);
  };
  return Run(one_by_one, 1, pool, seed_genome, progress);
}

GaResult EliteGa::Run(const BatchFitnessFn& fitness, int batch, ThreadPool& pool,
                      const std::optional<Genome>& seed_genome, const ProgressFn& progress) const {
  SHOAL_THROW_UNLESS(batch >= 1, "GA fitness batch: expected >= 1");
  const int n = p_.population;
  const int elite = p_.elite_count();
  // Stream index far above any individual index, reserved for breeding.
  constexpr uint64_t kBreedStream = 1ULL << 40;
  Rng init = Rng::Derive(p_.seed, 0, kBreedStream + 1);
  std::vector<Genome> pop(n);
  for (int i = 0; i < n; ++i) pop[i] = RandomGenome(init);
  if (seed_genome) {
    SHOAL_THROW_UNLESS(static_cast<int>(seed_genome->weights.size()) == weight_count_ &&
                           static_cast<int>(seed_genome->genes.size()) == gene_count_,
                       "GA seed network does not match the genome layout");
    pop[0] = *seed_genome;
  }

  GaResult result;
  std::vector<double> scores(n);
  std::vector<int> rank(n);
  double best_ever = 0;
  int since_best = 0;
  for (int g = 0; g < p_.generations; ++g) {
    const size_t chunks = (static_cast<size_t>(n) + batch - 1) / batch;
    pool.ParallelFor(chunks, [&](size_t c) {
      const size_t lo = c * batch, hi = std::min(static_cast<size_t>(n), lo + batch);
      std::vector<const Genome*> genomes;
      std::vector<Rng> rngs;
      for (size_t i = lo; i < hi; ++i) {
        genomes.push_back(&pop[i]);
        rngs.push_back(Rng::Derive(p_.seed, static_cast<uint64_t>(g), i));
      }
      fitness(genomes, rngs, std::span<double>(scores.data() + lo, hi - lo));
      for (size_t i = lo; i < hi; ++i)
        if (!std::isfinite(scores[i])) scores[i] = p_.minimize ? HUGE_VAL : -HUGE_VAL;
    });
    result.evaluations += static_cast<uint64_t>(n);
    std::iota(rank.begin(), rank.end(), 0);
    // Ties keep index order: a stable sort makes the ranking a function of scores only.
    std::stable_sort(rank.begin(), rank.end(), [&](int a, int b) {
      return p_.minimize ? scores[a] < scores[b] : scores[a] > scores[b];
    });
    GenerationStats st;
    st.generation = g;
    st.best = scores[rank[0]];
    st.worst = scores[rank[n - 1]];
    st.mean = std::accumulate(scores.begin(), scores.end(), 0.0) / n;
    result.history.push_back(st);
    if (progress) progress(st);
    result.best = pop[rank[0]];
    result.best_score = st.best;

    const bool improved = g == 0 || (p_.minimize ? st.best < best_ever : st.best > best_ever);
    if (improved) {
      best_ever = st.best;
      since_best = 0;
    } else if (++since_best >= p_.stall_generations && p_.stall_generations > 0) {
      result.stalled = true;
      break;
    }
    if (g + 1 == p_.generations) break;

    Rng breed = Rng::Derive(p_.seed, static_cast<uint64_t>(g), kBreedStream);
    std::vector<Genome> next;
    next.reserve(n);
    for (int e = 0; e < elite; ++e) next.push_back(pop[rank[e]]);
    while (static_cast<int>(next.size()) < n) {
      const int a = rank[breed.UniformInt(static_cast<uint32_t>(elite))];
      int b = rank[breed.UniformInt(static_cast<uint32_t>(elite))];
      if (elite > 1)
        while (b == a) b = rank[breed.UniformInt(static_cast<uint32_t>(elite))];
      next.push_back(Breed(pop[a], pop[b], breed));
    }
    pop = std::move(next);
  }
  return result;
}

}  // namespace shoal::ga
