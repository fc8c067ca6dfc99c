#include <gtest/gtest.h>

#include <cmath>

#include "common/acoustics/band_plan.h"
#include "common/acoustics/chirp.h"
#include "common/acoustics/listener.h"
#include "common/acoustics/spreading.h"
#include "common/base/rng.h"

namespace shoal::acoustics {
namespace {

// Tables 4.3 and 4.4 of the dissertation: 300-4000 Hz, 200 Hz bands 200 Hz apart.
TEST(BandPlan, ReproducesTables4_3And4_4) {
  BandPlanParams p;
  const std::vector<Band> with = FitBands(p);
  const std::vector<Band> table_4_3 = {{300, 500}, {1200, 1400}, {1600, 1800}, {2000, 2200}};
  EXPECT_EQ(with, table_4_3);
  EXPECT_EQ(Harmonic(with[0], 2), (Band{600, 1000}));
  EXPECT_EQ(Harmonic(with[3], 2), (Band{4000, 4400}));
  p.harmonics = 1;
  const std::vector<Band> table_4_4 = {{300, 500},   {700, 900},   {1100, 1300}, {1500, 1700}, {1900, 2100},
                                       {2300, 2500}, {2700, 2900}, {3100, 3300}, {3500, 3700}};
  EXPECT_EQ(FitBands(p), table_4_4);
  EXPECT_EQ(CheckPlan(table_4_3, BandPlanParams{}), "");
}

TEST(BandPlan, RefusesWhatDoesNotFitSayingHowManyDo) {
  BandPlanParams p;
  const std::vector<Band> table_4_3 = {{300, 500}, {1200, 1400}, {1600, 1800}, {2000, 2200}};
  EXPECT_EQ(PlanBands(3, p).size(), 3u);
  try {
    PlanBands(5, p);
    FAIL() << "5 robots fitted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find(": 4 fit"), std::string::npos) << e.what();
  }
  // A band on another's 2nd harmonic is refused, naming both.
  const std::string why = CheckPlan({{300, 500}, {700, 900}}, p);
  EXPECT_NE(why.find("band 1 (700-900 Hz) is on the 2nd harmonic of band 0 (600-1000 Hz)"), std::string::npos) << why;
  EXPECT_NE(CheckPlan({{300, 500}, {600, 800}}, {.harmonics = 1}).find("closer than the guard"), std::string::npos);
  EXPECT_NE(CheckPlan({{3900, 4100}}, p).find("outside the usable range"), std::string::npos);
  EXPECT_EQ(CheckPlan({}, p), "the band plan is empty");
  // Avoiding the 3rd harmonic too moves the bands: 300-500's 3rd (900-1500)
  // rules out 1200-1400, and the rest pack from 1700 Hz.
  p.harmonics = 3;
  const std::vector<Band> third = {{300, 500}, {1700, 1900}, {2100, 2300}, {2500, 2700}, {2900, 3100}};
  EXPECT_EQ(FitBands(p), third);
  EXPECT_EQ(CheckPlan(third, p), "");
  EXPECT_NE(CheckPlan(table_4_3, p).find("3rd harmonic"), std::string::npos);
  p.width = 0;
  EXPECT_THROW(FitBands(p), std::invalid_argument);
}

TEST(Chirp, SweepsItsBandWithoutClicks) {
  ChirpParams p;
  const std::vector<float> x = ChirpPeriod(p);
  ASSERT_EQ(x.size(), 11025u);
  EXPECT_LT(std::abs(x[0]), 1e-6);     // ramped in
  EXPECT_LT(std::abs(x[4409]), 1e-3);  // ramped out
  float peak = 0;
  for (size_t i = 0; i < x.size(); ++i) peak = std::max(peak, std::abs(x[i]));
  EXPECT_LE(peak, 0.5f + 1e-6f);
  EXPECT_GT(peak, 0.49f);
  for (size_t i = 4411; i < x.size(); ++i) ASSERT_EQ(x[i], 0.0f) << i;  // silence after 400 ms
  // Sample to sample steps stay small: a sweep under 500 Hz at 11025 Hz moves < 0.15 of full scale.
  for (size_t i = 1; i < x.size(); ++i) ASSERT_LT(std::abs(x[i] - x[i - 1]), 0.15f) << i;
  EXPECT_EQ(ToPcm16(2.0f), 32767);
  EXPECT_EQ(ToPcm16(-2.0f), -32767);
  EXPECT_EQ(ToPcm16(0.5f), 16384);
  p.f_end = 6000;
  EXPECT_THROW(ChirpPeriod(p), std::invalid_argument);
  // A period is allocated whole: found by fuzzing, 5725 s asked for gigabytes.
  ChirpParams long_period;
  long_period.period = 5725;
  EXPECT_THROW(ChirpPeriod(long_period), std::invalid_argument);
  ChirpParams fast;
  fast.sample_rate = 1e9;
  EXPECT_THROW(ChirpPeriod(fast), std::invalid_argument);
}

// What the listener reads, second after second, for `seconds` of audio made
// by `render(first_sample, left, right)`.
template <class R>
BandReading Listen(Listener& l, double seconds, R&& render, size_t band = 0) {
  const int block = 512;
  std::vector<float> left(block), right(block);
  BandReading last{};
  int64_t at = 0;
  const auto total = static_cast<int64_t>(seconds * 11025);
  while (at < total) {
    render(at, std::span<float>(left), std::span<float>(right));
    l.Push(left, right, [&](const ListenerUpdate& u) {
      if (u.valid) last = u.bands[band];
    });
    at += block;
  }
  return last;
}

TEST(Listener, BandPowerFollowsTheSpreadingModel) {
  ChirpParams cp;  // 300-500 Hz, amplitude 0.5
  const ChirpSource chirp(cp);
  // Mean power per sample of a chirp of amplitude a: a^2 / 2 x its duty, over
  // the 200 Hz band. The duty is 0.4 s a second less what the raised-cosine
  // ramps take (their mean square is 3/8: 2 x 20 ms x 5/8 = 25 ms).
  auto expected = [&](double a) { return a * a / 2 * (0.4 - 0.025) / 200; };
  for (double r : {0.5, 1.0, 2.0, 3.5, 5.0}) {
    Listener l({}, {{300, 500}});
    const double g = AmplitudeGain(Spreading::kSpherical, r, 0.5);
    const BandReading b = Listen(l, 4, [&](int64_t at, std::span<float> left, std::span<float> right) {
      chirp.Render(at, left, static_cast<float>(g));
      chirp.Render(at, right, static_cast<float>(0.5 * g));
    });
    const double want = expected(cp.amplitude * g);
    EXPECT_NEAR(10 * std::log10(b.left / want), 0, 0.1) << r << " m";  // within 0.1 dB
    EXPECT_NEAR(b.right / b.left, 0.25, 0.005) << r << " m";
  }
  EXPECT_NEAR(TransmissionLossDb(Spreading::kCylindrical, 10, 1), 10, 1e-12);
  EXPECT_NEAR(AmplitudeGain(Spreading::kSpherical, 0.1, 0.5), 1, 1e-12);  // no gain inside R0
}

TEST(Listener, OtherBandsHumAndFanNoiseBarelyMoveIt) {
  ChirpParams mine, other;
  other.f_start = 700;
  other.f_end = 900;
  const ChirpSource a(mine), b(other);
  Rng rng(5);
  const double g = AmplitudeGain(Spreading::kSpherical, 5, 0.5);  // the farthest leader: the hardest case
  auto clean = [&] {
    Listener l({}, {{300, 500}});
    return Listen(l, 4, [&](int64_t at, std::span<float> left, std::span<float> right) {
      a.Render(at, left, static_cast<float>(g));
      a.Render(at, right, static_cast<float>(g));
    }).left;
  }();
  // Another robot's chirp at full strength (1 m away from this one's 5 m).
  Listener l2({}, {{300, 500}, {700, 900}});
  const double with_other = Listen(l2, 4, [&](int64_t at, std::span<float> left, std::span<float> right) {
                              a.Render(at, left, static_cast<float>(g));
                              b.Mix(at, left, 0.5f);
                              a.Render(at, right, static_cast<float>(g));
                            }).left;
  EXPECT_NEAR(with_other / clean, 1, 0.01);
  // 60 Hz mains hum at half full scale.
  Listener l3({}, {{300, 500}});
  const double with_hum = Listen(l3, 4, [&](int64_t at, std::span<float> left, std::span<float> right) {
                            a.Render(at, left, static_cast<float>(g));
                            for (size_t i = 0; i < left.size(); ++i)
                              left[i] += 0.5f * static_cast<float>(std::sin(2 * M_PI * 60 * static_cast<double>(at + static_cast<int64_t>(i)) / 11025.0));
                            a.Render(at, right, static_cast<float>(g));
                          }).left;
  EXPECT_NEAR(with_hum / clean, 1, 0.01);
  // Broadband fan noise (white, s.d. 0.01): only its in-band share, sigma^2 / (fs / 2) per Hz, adds.
  Listener l4({}, {{300, 500}});
  const double sigma = 0.01;
  const double with_fan = Listen(l4, 8, [&](int64_t at, std::span<float> left, std::span<float> right) {
                            a.Render(at, left, static_cast<float>(g));
                            for (float& x : left) x += static_cast<float>(sigma * rng.Normal());
                            a.Render(at, right, static_cast<float>(g));
                          }).left;
  const double fan_share = sigma * sigma / (11025 / 2.0);
  EXPECT_NEAR((with_fan - clean) / fan_share, 1, 0.25);
  EXPECT_LT(fan_share / clean, 0.02);
}

TEST(Listener, NonFiniteSamplesAreCountedAndTheirReadingsHeldBack) {
  Listener l({}, {{300, 500}});
  const ChirpSource chirp({});
  std::vector<float> left(2756), right(2756);
  int valid = 0, invalid = 0;
  for (int k = 0; k < 20; ++k) {
    chirp.Render(k * 2756, left);
    chirp.Render(k * 2756, right);
    if (k == 8) left[100] = std::nanf("");
    if (k == 9) right[5] = 1e-42f;  // denormal
    l.Push(left, right, [&](const ListenerUpdate& u) { (u.valid ? valid : invalid) += 1; });
  }
  EXPECT_EQ(l.non_finite_samples(), 1u);
  EXPECT_EQ(l.denormal_samples(), 1u);
  // 4 warming up (until the oldest averaged frame is all audio), then the two
  // frames holding the NaN and the averages over them: updates 8 to 12.
  EXPECT_EQ(invalid, 4 + 5);
  EXPECT_EQ(valid + invalid, 20);
  std::vector<float> shorter(10);
  EXPECT_THROW(l.Push(left, shorter, [](const ListenerUpdate&) {}), std::invalid_argument);
  EXPECT_THROW(Listener({}, {{300, 6000}}), std::invalid_argument);  // above Nyquist
  EXPECT_THROW(Listener({}, {}), std::invalid_argument);
  // Found by fuzzing: windows and rates that asked for gigabytes.
  ListenerParams huge;
  huge.average_s = 5.2e5;
  EXPECT_THROW(Listener(huge, {{300, 500}}), std::invalid_argument);
  ListenerParams slow;
  slow.update_hz = 1e-6;
  slow.average_s = 1e7;
  EXPECT_THROW(Listener(slow, {{300, 500}}), std::invalid_argument);
}

}  // namespace
}  // namespace shoal::acoustics
