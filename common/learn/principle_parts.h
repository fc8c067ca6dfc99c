// Non-reactive learning by principle parts (§5.5.1, figs 5.7-5.8, Tables
// 5.9-5.10). The goal parameter (I, the mean of the ears) over the memory is
// cut into runs where both the action and the trend of I stay the same
// (dropping runs: the trend alone, by default): rising (RC), stable (SC),
// dropping (DC); stretches that change faster than `min_run` pairs are
// fluctuating and unused. Rising and stable runs teach their own action. A
// dropping run borrows the action of the rising run that follows it (within
// `borrow_gap` pairs) — the first action that made things better; with none,
// it is unused. This is how the network learns to
// turn round when heading away from the source (the front/back ambiguity).
//
// Every stride-th position of a used run gives one example: the last `history` readings
// (L, R, I) up to it, and the run's action. Fitness: percentage per class.
#pragma once

#include <span>
#include <string>
#include <vector>

#include "common/learn/learn.h"
#include "common/memory/recent_memory.h"

namespace shoal::learn {

enum class Part { kRising, kStable, kDropping, kFluctuating };
const char* PartName(Part p);

struct PrincipleParams {
  int history = 6;        // readings the network sees (§5.5.1: six)
  int min_run = 16;       // pairs; shorter constant stretches are fluctuating
  int trend_window = 5;   // pairs over which I's trend is judged at each position
  double stable_band = 0.01;  // relative change over trend_window within which I is stable
  // Pairs a dropping run may end before the rising run it borrows from. The
  // explorer hunts for a good direction between the two (the dissertation's fig 5.8,
  // run 3-4), so "adjacent" has to step over a short fluctuating stretch: at
  // 2, none of the dropping runs of a 100 s memory found a rising run.
  int borrow_gap = 16;
  // Cut dropping runs by the trend alone, whatever the robot did while the
  // level fell (the dissertation: one action throughout; false). That action is
  // replaced by the borrowed one anyway, and an explorer that picks a new
  // action whenever things get worse (§5.2) seldom keeps one through a fall:
  // after it passes the source it jitters away from it, ears nearly equal, for
  // seconds. Those stretches are what teach "falling, ears equal: turn".
  bool dropping_any_action = true;
  bool mirror = true;
  // Use every stride-th position of a run: neighbouring windows differ by one
  // reading, so this thins near-copies and buys the larger GA population the
  // learner needs (learners.cc) at a quarter of the cost.
  int stride = 4;
  // The trend survives ear noise: I is smoothed over 2k+1 pairs, with k the
  // least for which noise_z noise s.d.s of the trend's change fall inside
  // stable_band, from the memory's own noise (NoiseLevel); 0: I as recorded.
  double noise_z = 0;
  int max_smoothing = 25;  // pairs each side at most
  void Validate() const;
  bool operator==(const PrincipleParams&) const = default;
};

// The relative s.d. of one pair's I from its noise, estimated from the
// memory: the median relative step between neighbouring pairs, scaled as a
// normal's (1.4826 x median / sqrt 2). At 50 Hz the signal moves I by far
// less than the noise does between two pairs.
double NoiseLevel(std::span<const memory::SensorActionPair> memory);
// The half-width k the trend is smoothed over for a memory of that noise.
int Smoothing(double noise, const PrincipleParams& p);

struct PartRun {
  size_t begin = 0, end = 0;  // [begin, end)
  int8_t action = 0;           // (a mixed dropping run's: its first pair's)
  Part part = Part::kFluctuating;
  int8_t trained_as = 0;      // the action taught (a dropping run's borrowed one)
  bool used = false;
};

// The runs of the memory, in order, covering it.
std::vector<PartRun> Segment(std::span<const memory::SensorActionPair> memory, const PrincipleParams& p);
// Each pair's part as Segment cuts the memory: what fig 5.8's colours show.
std::vector<Part> PartPerPair(std::span<const memory::SensorActionPair> memory, const PrincipleParams& p);

struct PrincipleStats {
  size_t runs[4] = {0, 0, 0, 0};  // by part
  size_t dropping_borrowed = 0, dropping_unused = 0;
  size_t mirrored = 0;
};

TrainingSet PrincipleSet(std::span<const memory::SensorActionPair> memory, const PrincipleParams& p,
                         std::vector<PartRun>* runs = nullptr, PrincipleStats* stats = nullptr);

}  // namespace shoal::learn
