#include "common/acoustics/listener.h"

#include <fftw3.h>

#include <algorithm>
#include <cmath>
#include <mutex>
#include <stdexcept>
#include <string>

namespace shoal::acoustics {
namespace {

// FFTW's planner is not thread-safe; execution of a made plan is.
std::mutex& PlannerMutex() {
  static std::mutex m;
  return m;
}

}  // namespace

struct Listener::Fft {
  float* in = nullptr;
  fftwf_complex* out = nullptr;
  fftwf_plan plan = nullptr;
  explicit Fft(int n) {
    std::lock_guard<std::mutex> lock(PlannerMutex());
    in = fftwf_alloc_real(static_cast<size_t>(n));
    out = fftwf_alloc_complex(static_cast<size_t>(n / 2 + 1));
    // ESTIMATE: no timing runs, so the plan (and so the result) does not depend on the machine's load.
    if (in && out) plan = fftwf_plan_dft_r2c_1d(n, in, out, FFTW_ESTIMATE);
    if (!plan) {
      Release();  // the destructor does not run for a constructor that throws
      throw std::runtime_error("FFTW could not allocate or plan a " + std::to_string(n) + "-point transform");
    }
  }
  ~Fft() {
    std::lock_guard<std::mutex> lock(PlannerMutex());
    Release();
  }
  void Release() {
    if (plan) fftwf_destroy_plan(plan);
    fftwf_free(in);
    fftwf_free(out);
    plan = nullptr;
    in = nullptr;
    out = nullptr;
  }
};

void ListenerParams::Validate() const {
  // The upper bounds keep what the listener allocates (a frame of two
  // updates, a window of averages) small; fuzzed scenarios found both.
  if (!(std::isfinite(sample_rate) && sample_rate >= 1000 && sample_rate <= 384000))
    throw std::invalid_argument("sample_rate = " + std::to_string(sample_rate) + ": expected 1000 to 384000 Hz");
  if (!(update_hz >= 0.1 && update_hz <= sample_rate / 64))
    throw std::invalid_argument("update_hz = " + std::to_string(update_hz) + ": expected 0.1 <= rate <= sample_rate / 64");
  if (!(average_s >= 1 / update_hz && average_s <= 60))
    throw std::invalid_argument("average_s = " + std::to_string(average_s) + ": expected one update (" +
                                std::to_string(1 / update_hz) + " s) to 60 s");
}

Listener::Listener(const ListenerParams& p, std::vector<Band> bands) : p_(p), bands_(std::move(bands)) {
  p.Validate();
  if (bands_.empty()) throw std::invalid_argument("listener: the band plan is empty");
  const double nyquist = p.sample_rate / 2;
  for (const Band& b : bands_)
    if (!(b.lo > 0 && b.hi > b.lo && b.hi < nyquist))
      throw std::invalid_argument("band " + std::to_string(b.lo) + "-" + std::to_string(b.hi) +
                                  " Hz: expected inside 0-" + std::to_string(nyquist) + " Hz (the Nyquist frequency of " +
                                  std::to_string(p.sample_rate) + " Hz)");
  hop_ = static_cast<int>(std::lround(p.sample_rate / p.update_hz));
  frame_ = 2 * hop_;
  fft_size_ = 1;
  while (fft_size_ < frame_) fft_size_ *= 2;
  average_ = std::max(1, static_cast<int>(std::lround(p.average_s * p.update_hz)));
  const double bin_hz = p.sample_rate / fft_size_;
  for (const Band& b : bands_) {
    bins_.push_back({static_cast<int>(std::ceil(b.lo / bin_hz)), static_cast<int>(std::floor(b.hi / bin_hz))});
    if (bins_.back()[1] < bins_.back()[0])
      throw std::invalid_argument("band " + std::to_string(b.lo) + "-" + std::to_string(b.hi) + " Hz holds no bin of " +
                                  std::to_string(bin_hz) + " Hz: widen it");
  }
  for (auto& r : ring_) r.assign(static_cast<size_t>(frame_), 0.0f);
  window_.resize(static_cast<size_t>(frame_));
  for (int n = 0; n < frame_; ++n) window_[static_cast<size_t>(n)] = static_cast<float>(std::sin(M_PI * (n + 0.5) / frame_));
  fft_ = std::make_unique<Fft>(fft_size_);
  frame_power_.assign(bands_.size(), {});
  history_.assign(bands_.size() * static_cast<size_t>(average_), {});
  history_valid_.assign(static_cast<size_t>(average_), 1);
  average_out_.assign(bands_.size(), {});
  bad_at_.assign(2, -1);
  due_ = hop_;
}

Listener::~Listener() = default;

size_t Listener::Take(std::span<const float> left, std::span<const float> right) {
  if (left.size() != right.size()) throw std::invalid_argument("listener: left and right blocks differ in length");
  if (due_ == 0) due_ = hop_;
  const size_t n = std::min(left.size(), static_cast<size_t>(due_));
  // The ring holds the last frame_ samples in order: shift and append (a
  // frame is a few thousand floats; memmove is cheaper than index juggling).
  for (int c = 0; c < 2; ++c) {
    auto& r = ring_[static_cast<size_t>(c)];
    const auto& src = c == 0 ? left : right;
    std::copy(r.begin() + static_cast<std::ptrdiff_t>(n), r.end(), r.begin());
    for (size_t i = 0; i < n; ++i) {
      float x = src[i];
      if (!std::isfinite(x)) {
        ++non_finite_;
        bad_at_[static_cast<size_t>(c)] = samples_ + static_cast<int64_t>(i);
        x = 0;
      } else if (x != 0 && std::fpclassify(x) == FP_SUBNORMAL) {
        ++denormal_;
        x = 0;
      }
      r[static_cast<size_t>(frame_) - n + i] = x;
    }
  }
  samples_ += static_cast<int64_t>(n);
  due_ -= static_cast<int>(n);
  return n;
}

ListenerUpdate Listener::Update() {
  // Parseval with the window: sum over the frame of (w x)^2 = (2 / N) sum of
  // one-sided |X_k|^2; over overlapping frames the w^2 sum to one, so the
  // frame's share of the energy is what is counted, and dividing by the hop
  // makes it a mean power per sample.
  const double scale = 2.0 / (static_cast<double>(fft_size_) * hop_);
  for (int c = 0; c < 2; ++c) {
    const auto& r = ring_[static_cast<size_t>(c)];
    for (int n = 0; n < frame_; ++n) fft_->in[n] = r[static_cast<size_t>(n)] * window_[static_cast<size_t>(n)];
    for (int n = frame_; n < fft_size_; ++n) fft_->in[n] = 0;
    fftwf_execute(fft_->plan);
    for (size_t b = 0; b < bands_.size(); ++b) {
      double sum = 0;
      for (int k = bins_[b][0]; k <= bins_[b][1]; ++k) {
        const double re = fft_->out[k][0], im = fft_->out[k][1];
        sum += re * re + im * im;
      }
      const double power = sum * scale / bands_[b].width();
      (c == 0 ? frame_power_[b].left : frame_power_[b].right) = power;
    }
  }
  const bool frame_ok = std::max(bad_at_[0], bad_at_[1]) < samples_ - frame_;
  const size_t slot = static_cast<size_t>(updates_ % static_cast<uint64_t>(average_));
  for (size_t b = 0; b < bands_.size(); ++b) history_[slot * bands_.size() + b] = frame_power_[b];
  history_valid_[slot] = frame_ok;
  const auto filled = static_cast<size_t>(std::min<uint64_t>(updates_ + 1, static_cast<uint64_t>(average_)));
  bool ok = true;
  for (size_t b = 0; b < bands_.size(); ++b) average_out_[b] = {};
  for (size_t s = 0; s < filled; ++s) {
    ok = ok && history_valid_[s];
    for (size_t b = 0; b < bands_.size(); ++b) {
      average_out_[b].left += history_[s * bands_.size() + b].left / static_cast<double>(filled);
      average_out_[b].right += history_[s * bands_.size() + b].right / static_cast<double>(filled);
    }
  }
  // Warm once the oldest averaged frame was all real audio.
  const bool warm = samples_ >= frame_ + static_cast<int64_t>(average_ - 1) * hop_;
  return ListenerUpdate{updates_++, samples_, ok && warm, average_out_};
}

}  // namespace shoal::acoustics
