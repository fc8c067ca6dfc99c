// shoal bench listener: what the FFTW listener costs per update per robot,
// beside the two ways of measuring band power without an FFT — a naive DFT
// and Goertzel filters over the band's bins — and how closely it reads the
// spreading model.
#include <chrono>
#include <cmath>
#include <iostream>

#include "common/acoustics/chirp.h"
#include "common/acoustics/listener.h"
#include "common/acoustics/spreading.h"
#include "tools/shoal/commands.h"
#include "tools/shoal/report.h"

namespace shoal::cli {
namespace {

using Clock = std::chrono::steady_clock;

// Band power of one frame by Goertzel's recurrence at each bin (the cost is
// what is compared; windowing would add the same multiply to every method).
double GoertzelBand(std::span<const float> x, int first_bin, int last_bin, int n_fft) {
  double sum = 0;
  for (int k = first_bin; k <= last_bin; ++k) {
    const double c = 2 * std::cos(2 * M_PI * k / n_fft);
    double s1 = 0, s2 = 0;
    for (float v : x) {
      const double s0 = v + c * s1 - s2;
      s2 = s1;
      s1 = s0;
    }
    sum += s1 * s1 + s2 * s2 - c * s1 * s2;
  }
  return sum;
}

// The same by the DFT's definition, twiddles from a table.
double NaiveDftBand(std::span<const float> x, int first_bin, int last_bin, const std::vector<double>& cos_t,
                    const std::vector<double>& sin_t) {
  const size_t n = cos_t.size();
  double sum = 0;
  for (int k = first_bin; k <= last_bin; ++k) {
    double re = 0, im = 0;
    size_t idx = 0;
    for (float v : x) {
      re += v * cos_t[idx];
      im -= v * sin_t[idx];
      idx += static_cast<size_t>(k);
      if (idx >= n) idx -= n;
    }
    sum += re * re + im * im;
  }
  return sum;
}

}  // namespace

void BenchListenerAccuracy(const acoustics::ListenerParams& lp, const acoustics::ChirpSource& chirp);

int BenchListener(int repeats) {
  const acoustics::ListenerParams lp;
  const acoustics::ChirpSource chirp({});
  std::cout << "Listener (11025 Hz, 2 channels, an update every 0.25 s over a 0.5 s sine-windowed frame), one thread\n";
  std::vector<std::vector<std::string>> rows = {{"method", "bands", "us per update per robot", "robots per core in real time"}};
  const int updates = 400;
  for (int bands : {1, 4, 9}) {
    std::vector<acoustics::Band> plan;
    for (int b = 0; b < bands; ++b) plan.push_back({300.0 + 400 * b, 500.0 + 400 * b});
    std::vector<double> t;
    for (int r = 0; r < repeats; ++r) {
      acoustics::Listener l(lp, plan);
      std::vector<float> left(static_cast<size_t>(l.hop())), right(static_cast<size_t>(l.hop()));
      chirp.Render(0, left);
      chirp.Render(0, right);
      double sink = 0;
      const auto t0 = Clock::now();
      for (int u = 0; u < updates; ++u) l.Push(left, right, [&](const acoustics::ListenerUpdate& x) { sink += x.bands[0].left; });
      t.push_back(std::chrono::duration<double>(Clock::now() - t0).count() / updates);
      if (sink < 0) std::cout << "";
    }
    const double us = Median(t) * 1e6;
    rows.push_back({"FFTW r2c (shoal)", std::to_string(bands), Fixed(us, 1), Fixed(1e6 / (us * lp.update_hz), 0)});
  }
  // The peers on the same frame: 149 bins per 200 Hz band at 8192 points.
  acoustics::Listener shape(lp, {{300, 500}});
  const int n_fft = shape.fft_size(), frame = shape.frame();
  const double bin_hz = lp.sample_rate / n_fft;
  const int k0 = static_cast<int>(std::ceil(300 / bin_hz)), k1 = static_cast<int>(std::floor(500 / bin_hz));
  std::vector<float> x(static_cast<size_t>(frame));
  chirp.Render(0, x);
  std::vector<double> cos_t(static_cast<size_t>(n_fft)), sin_t(static_cast<size_t>(n_fft));
  for (int i = 0; i < n_fft; ++i) cos_t[static_cast<size_t>(i)] = std::cos(2 * M_PI * i / n_fft), sin_t[static_cast<size_t>(i)] = std::sin(2 * M_PI * i / n_fft);
  for (int bands : {1, 4, 9}) {
    for (int method = 0; method < 2; ++method) {
      std::vector<double> t;
      double sink = 0;
      for (int r = 0; r < repeats; ++r) {
        const auto t0 = Clock::now();
        for (int b = 0; b < bands; ++b)
          for (int c = 0; c < 2; ++c)
            sink += method == 0 ? GoertzelBand(x, k0, k1, n_fft) : NaiveDftBand(x, k0, k1, cos_t, sin_t);
        t.push_back(std::chrono::duration<double>(Clock::now() - t0).count());
      }
      if (sink < 0) std::cout << "";
      const double us = Median(t) * 1e6;
      rows.push_back({method == 0 ? "Goertzel over the band's bins" : "naive DFT over the band's bins", std::to_string(bands),
                      Fixed(us, 1), Fixed(1e6 / (us * lp.update_hz), 0)});
    }
  }
  PrintTable(rows);
  std::cout << "(" << k1 - k0 + 1 << " bins per 200 Hz band at " << n_fft << " points; the FFT's cost hardly grows with bands, "
            << "the per-bin methods' grows linearly)\n";
  BenchListenerAccuracy(lp, chirp);
  return 0;
}

void BenchListenerAccuracy(const acoustics::ListenerParams& lp, const acoustics::ChirpSource& chirp) {
  std::cout << "\nAccuracy: a 300-500 Hz chirp (amplitude 0.5) with spherical spreading "
            << "from R0 = 0.5 m, the 1 s running average after 4 s\n";
  std::vector<std::vector<std::string>> acc = {{"range [m]", "model [dB]", "measured [dB]", "error [dB]"}};
  // The model's band power: (a g)^2 / 2 over the chirp's duty (0.4 s less
  // 25 ms for the ramps), per Hz of the 200 Hz band; in dB of 1 / Hz.
  for (double range : {0.5, 1.0, 2.0, 3.5, 5.0}) {
    acoustics::Listener l(lp, {{300, 500}});
    const double g = acoustics::AmplitudeGain(acoustics::Spreading::kSpherical, range, 0.5);
    std::vector<float> left(512), right(512);
    double last = 0;
    for (int64_t at = 0; at < 4 * 11025; at += 512) {
      chirp.Render(at, left, static_cast<float>(g));
      chirp.Render(at, right, static_cast<float>(g));
      l.Push(left, right, [&](const acoustics::ListenerUpdate& u) {
        if (u.valid) last = u.bands[0].left;
      });
    }
    const double a = 0.5 * g;
    const double model = 10 * std::log10(a * a / 2 * 0.375 / 200);
    const double measured = 10 * std::log10(last);
    acc.push_back({Fixed(range, 1), Fixed(model, 2), Fixed(measured, 2), Fixed(measured - model, 3)});
  }
  PrintTable(acc);
}

}  // namespace shoal::cli
