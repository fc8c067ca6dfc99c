#include "common/nn/network.h"

#include <algorithm>
#include <array>
#include <utility>
#include <cmath>
#include <string>

#include "common/base/arith.h"
#include "common/base/check.h"

namespace shoal::nn {

void NetworkShape::Validate() const {
  SHOAL_THROW_UNLESS(inputs >= 1 && inputs <= 4096, "network inputs " + std::to_string(inputs) + ": expected 1..4096");
  SHOAL_THROW_UNLESS(hidden >= 1 && hidden <= 4096, "network hidden " + std::to_string(hidden) + ": expected 1..4096");
  SHOAL_THROW_UNLESS(outputs >= 1 && outputs <= 64, "network outputs " + std::to_string(outputs) + ": expected 1..64");
  SHOAL_THROW_UNLESS(history >= 1 && inputs % history == 0,
                     "network history " + std::to_string(history) + ": expected >= 1 and dividing inputs (" +
                         std::to_string(inputs) + ")");
  SHOAL_THROW_UNLESS(output_kind != OutputKind::kWinnerTakeAll || outputs >= 2,
                     "winner-take-all network needs >= 2 outputs");
  SHOAL_THROW_UNLESS(std::isfinite(input_min) && std::isfinite(input_max) && input_min < input_max,
                     "network input range: expected finite min < max");
  SHOAL_THROW_UNLESS(std::isfinite(output_min) && std::isfinite(output_max) && output_min < output_max,
                     "network output range: expected finite min < max");
}

Network::Network(const NetworkShape& shape, std::vector<double> weights,
                 std::vector<TransferFunction> transfer)
    : shape_(shape), weights_(std::move(weights)), transfer_(std::move(transfer)) {
  shape_.Validate();
  SHOAL_THROW_UNLESS(static_cast<int>(weights_.size()) == shape_.weight_count(),
                     "network has " + std::to_string(weights_.size()) + " weights, shape " +
                         std::to_string(shape_.inputs) + "x" + std::to_string(shape_.hidden) + "x" +
                         std::to_string(shape_.outputs) + " needs " + std::to_string(shape_.weight_count()));
  SHOAL_THROW_UNLESS(static_cast<int>(transfer_.size()) == shape_.hidden,
                     "network has " + std::to_string(transfer_.size()) + " transfer functions, expected " +
                         std::to_string(shape_.hidden) + " (one per hidden node)");
  for (size_t i = 0; i < weights_.size(); ++i)
    SHOAL_THROW_UNLESS(std::isfinite(weights_[i]), "network weight " + std::to_string(i) + " is not finite");
  for (auto t : transfer_)
    SHOAL_THROW_UNLESS(static_cast<int>(t) < kTransferFunctionCount,
                       "transfer function " + std::to_string(static_cast<int>(t)) + ": expected 0, 1 or 2");
  kernel_ = PickKernel(shape_);
  many_kernel_ = PickManyKernel(shape_);
}

namespace {

// y = W x for a row-major rows x cols W. The dissertation's nets are tiny (2-4-2 ..
// 18-8-3): Eigen's general matrix-vector kernel costs more in set-up than the
// arithmetic there, so small layers use plain loops and large ones Eigen.
void MatVec(const double* w, int rows, int cols, const double* x, double* y) {
  if (rows * cols <= 256) {
    for (int r = 0; r < rows; ++r) {
      double a = 0;
      for (int c = 0; c < cols; ++c) a += w[r * cols + c] * x[c];
      y[r] = a;
    }
    return;
  }
  Eigen::Map<const Network::RowMatrix> m(w, rows, cols);
  Eigen::Map<Eigen::VectorXd>(y, rows).noalias() = m * Eigen::Map<const Eigen::VectorXd>(x, cols);
}

}  // namespace

Network& Network::operator=(const Network& o) {
  if (this != &o) {
    shape_ = o.shape_;
    weights_ = o.weights_;
    transfer_ = o.transfer_;
    kernel_ = o.kernel_;
    many_kernel_ = o.many_kernel_;
  }
  return *this;
}

Network Network::Random(const NetworkShape& shape, Rng& rng) {
  shape.Validate();
  std::vector<double> w(shape.weight_count());
  for (auto& x : w) x = rng.Uniform(-1.0, 1.0);
  std::vector<TransferFunction> t(shape.hidden);
  for (auto& x : t) x = static_cast<TransferFunction>(rng.UniformInt(kTransferFunctionCount));
  return Network(shape, std::move(w), std::move(t));
}

namespace {

double Transfer(TransferFunction t, double v) {
  switch (t) {
    case TransferFunction::kDiscrete: return v > 0.0 ? 1.0 : -1.0;
    case TransferFunction::kLinear: return v;
    case TransferFunction::kSigmoid: return 1.0 / (1.0 + std::exp(-v));
  }
  return v;
}

constexpr int kMaxSmallInputs = 8, kMaxSmallHidden = 8, kMinSmallOutputs = 2, kMaxSmallOutputs = 3;
constexpr int kSmallOutputKinds = kMaxSmallOutputs - kMinSmallOutputs + 1;

}  // namespace

// Sums run over the inputs in index order from 0.0, exactly as MatVec's loops
// do, so an unrolled net and a general one give bit-identical outputs.
template <int NI, int NH, int NO>
[[gnu::always_inline]] inline void Network::SmallPass(const Network& net, const double* x, double* y) {
  const NetworkShape& s = net.shape_;
  const double* w = net.weights_.data();
  const TransferFunction* t = net.transfer_.data();
  double xin[NI], h[NH];
  for (int i = 0; i < NI; ++i) xin[i] = std::clamp(x[i], s.input_min, s.input_max);
  for (int j = 0; j < NH; ++j) {
    double a = 0;
    for (int i = 0; i < NI; ++i) a += w[j * NI + i] * xin[i];
    h[j] = Transfer(t[j], a);
  }
  const double* w2 = w + NI * NH;
  for (int o = 0; o < NO; ++o) {
    double a = 0;
    for (int j = 0; j < NH; ++j) a += w2[o * NH + j] * h[j];
    y[o] = Clamp(a, s.output_min, s.output_max);
  }
}

template <int NI, int NH, int NO>
void Network::SmallForward(const Network& net, const double* x, double* y) {
  SmallPass<NI, NH, NO>(net, x, y);
}

template <int NI, int NH, int NO>
void Network::SmallForwardMany(std::span<const Network* const> nets, const double* x, double* y) {
  for (size_t k = 0; k < nets.size(); ++k) SmallPass<NI, NH, NO>(*nets[k], x + k * NI, y + k * NO);
}

namespace {

template <int I>
constexpr auto SmallKernelAt() {
  constexpr int ni = I / (kMaxSmallHidden * kSmallOutputKinds) + 1;
  constexpr int nh = I / kSmallOutputKinds % kMaxSmallHidden + 1;
  constexpr int no = I % kSmallOutputKinds + kMinSmallOutputs;
  return std::array<int, 3>{ni, nh, no};
}

// The unrolled kernel of one kind for a small shape, or null: `Make` is a
// stateless lambda templated on <inputs, hidden, outputs> that names the
// kernel, so that one table builder serves every kind.
template <class Kernel, class Make>
Kernel PickSmall(const NetworkShape& s) {
  if (s.inputs > kMaxSmallInputs || s.hidden > kMaxSmallHidden || s.outputs < kMinSmallOutputs ||
      s.outputs > kMaxSmallOutputs)
    return nullptr;
  static constexpr auto table = []<int... I>(std::integer_sequence<int, I...>) {
    return std::array<Kernel, sizeof...(I)>{
        Make{}.template operator()<SmallKernelAt<I>()[0], SmallKernelAt<I>()[1], SmallKernelAt<I>()[2]>()...};
  }(std::make_integer_sequence<int, kMaxSmallInputs * kMaxSmallHidden * kSmallOutputKinds>{});
  return table[((s.inputs - 1) * kMaxSmallHidden + (s.hidden - 1)) * kSmallOutputKinds + (s.outputs - kMinSmallOutputs)];
}

}  // namespace

Network::Kernel Network::PickKernel(const NetworkShape& s) {
  auto make = []<int NI, int NH, int NO>() { return &SmallForward<NI, NH, NO>; };
  return PickSmall<Kernel, decltype(make)>(s);
}

Network::ManyKernel Network::PickManyKernel(const NetworkShape& s) {
  auto make = []<int NI, int NH, int NO>() { return &SmallForwardMany<NI, NH, NO>; };
  return PickSmall<ManyKernel, decltype(make)>(s);
}

void Network::ForwardMany(std::span<const Network* const> nets, std::span<const double> x, std::span<double> y) {
  if (nets.empty()) return;
  const NetworkShape& s = nets.front()->shape_;
  const size_t ni = static_cast<size_t>(s.inputs), no = static_cast<size_t>(s.outputs);
  SHOAL_DEMAND(x.size() >= nets.size() * ni && y.size() >= nets.size() * no);
  for (const Network* n : nets)
    SHOAL_DEMAND(n->shape_.inputs == s.inputs && n->shape_.hidden == s.hidden && n->shape_.outputs == s.outputs);
  const ManyKernel many = nets.front()->many_kernel_;
  if (many != nullptr) {
    many(nets, x.data(), y.data());
    return;
  }
  for (size_t k = 0; k < nets.size(); ++k) nets[k]->Forward(x.subspan(k * ni, ni), y.subspan(k * no, no));
}

void Network::Forward(std::span<const double> x, std::span<double> y) const {
  SHOAL_DEMAND(static_cast<int>(x.size()) == shape_.inputs && static_cast<int>(y.size()) == shape_.outputs);
  if (kernel_ != nullptr) {
    kernel_(*this, x.data(), y.data());
    return;
  }
  const int ni = shape_.inputs, nh = shape_.hidden, no = shape_.outputs;
  // Small fixed-size stack buffers keep the hot path allocation-free.
  constexpr int kStack = 64;
  double xin_stack[kStack], h_stack[kStack];
  std::vector<double> xin_heap, h_heap;
  double* xin = xin_stack;
  double* h = h_stack;
  if (ni > kStack) { xin_heap.resize(ni); xin = xin_heap.data(); }
  if (nh > kStack) { h_heap.resize(nh); h = h_heap.data(); }
  for (int i = 0; i < ni; ++i) xin[i] = std::clamp(x[i], shape_.input_min, shape_.input_max);

  const double* w = weights_.data();
  MatVec(w, nh, ni, xin, h);
  for (int j = 0; j < nh; ++j) h[j] = Transfer(transfer_[j], h[j]);
  MatVec(w + static_cast<ptrdiff_t>(ni) * nh, no, nh, h, y.data());
  for (int o = 0; o < no; ++o) y[o] = std::clamp(y[o], shape_.output_min, shape_.output_max);
}

int Network::Decide(std::span<const double> x) const {
  constexpr int kStack = 64;
  double y_stack[kStack];
  std::vector<double> heap;
  double* y = y_stack;
  if (shape_.outputs > kStack) { heap.resize(shape_.outputs); y = heap.data(); }
  Forward(x, std::span<double>(y, shape_.outputs));
  int best = 0;
  for (int o = 1; o < shape_.outputs; ++o)
    if (y[o] > y[best]) best = o;
  return best;
}

void ClampInputs(const NetworkShape& shape, std::span<double> x) {
  for (double& v : x) v = std::clamp(v, shape.input_min, shape.input_max);
}

namespace {

constexpr size_t kDecideBlock = 64;  // columns per pass: with their hidden values they stay in L1

// One block of DecideMany's columns; B is kDecideBlock, or Eigen::Dynamic for
// the last, shorter one.
template <int B>
void DecideBlock(const NetworkShape& s, const double* w, const TransferFunction* transfer, const double* x, size_t n,
                 Eigen::Index b, double* h, double* y, int* choices) {
  using Block = Eigen::Array<double, B, 1>;
  const int ni = s.inputs, nh = s.hidden, no = s.outputs;
  auto row = [b](double* base, int r) { return Eigen::Map<Block>(base + static_cast<size_t>(r) * kDecideBlock, b); };
  auto in = [b, x, n](int i) { return Eigen::Map<const Block>(x + static_cast<size_t>(i) * n, b); };
  for (int j = 0; j < nh; ++j) {
    auto a = row(h, j);
    // Decide starts from 0.0: 0.0 + w x equals w x in value (only a zero's sign
    // may differ, which no comparison, exp or later sum sees), so its order holds.
    a = w[j * ni] * in(0);
    for (int i = 1; i < ni; ++i) a += w[j * ni + i] * in(i);
    switch (transfer[j]) {
      case TransferFunction::kDiscrete: a = (a > 0.0).select(Block::Constant(b, 1.0), Block::Constant(b, -1.0)); break;
      case TransferFunction::kLinear: break;
      case TransferFunction::kSigmoid:
        for (Eigen::Index k = 0; k < b; ++k) a[k] = Transfer(TransferFunction::kSigmoid, a[k]);
        break;
    }
  }
  const double* w2 = w + static_cast<ptrdiff_t>(ni) * nh;
  for (int o = 0; o < no; ++o) {
    auto a = row(y, o);
    a = w2[o * nh] * row(h, 0);
    for (int j = 1; j < nh; ++j) a += w2[o * nh + j] * row(h, j);
  }
  // Argmax of the clamped outputs, ties to the lowest index, as Decide.
  for (Eigen::Index k = 0; k < b; ++k) {
    int best = 0;
    double top = std::clamp(y[k], s.output_min, s.output_max);
    for (int o = 1; o < no; ++o) {
      const double v = std::clamp(y[static_cast<size_t>(o) * kDecideBlock + static_cast<size_t>(k)], s.output_min, s.output_max);
      if (v > top) top = v, best = o;
    }
    choices[k] = best;
  }
}

}  // namespace

void Network::DecideMany(std::span<const double> x, size_t n, std::span<int> choices) const {
  const int ni = shape_.inputs, nh = shape_.hidden, no = shape_.outputs;
  SHOAL_DEMAND(x.size() == static_cast<size_t>(ni) * n && choices.size() == n);
  if (kernel_ == nullptr && (ni * nh > 256 || nh * no > 256)) {
    // Large layers sum in Eigen's own order; keep Decide's result.
    std::vector<double> one(static_cast<size_t>(ni));
    for (size_t k = 0; k < n; ++k) {
      for (int i = 0; i < ni; ++i) one[static_cast<size_t>(i)] = x[static_cast<size_t>(i) * n + k];
      choices[k] = Decide(one);
    }
    return;
  }
  thread_local std::vector<double> scratch;
  scratch.resize(static_cast<size_t>(nh + no) * kDecideBlock);
  double* h = scratch.data();
  double* y = h + static_cast<size_t>(nh) * kDecideBlock;
  size_t at = 0;
  for (; at + kDecideBlock <= n; at += kDecideBlock)
    DecideBlock<static_cast<int>(kDecideBlock)>(shape_, weights_.data(), transfer_.data(), x.data() + at, n,
                                                 static_cast<Eigen::Index>(kDecideBlock), h, y, choices.data() + at);
  if (at < n)
    DecideBlock<Eigen::Dynamic>(shape_, weights_.data(), transfer_.data(), x.data() + at, n,
                                static_cast<Eigen::Index>(n - at), h, y, choices.data() + at);
}

InputWindow::InputWindow(int reading_size, int history)
    : reading_size_(reading_size), history_(history), inputs_(static_cast<size_t>(reading_size) * history) {
  SHOAL_THROW_UNLESS(reading_size >= 1 && history >= 1, "input window needs reading size and history >= 1");
}

void TransformWindow(InputTransform t, int reading_size, std::span<const double> raw, std::span<double> out) {
  SHOAL_DEMAND(raw.size() == out.size() && reading_size > 0 && raw.size() % static_cast<size_t>(reading_size) == 0);
  if (t == InputTransform::kRaw) {
    std::copy(raw.begin(), raw.end(), out.begin());
    return;
  }
  const auto rs = static_cast<size_t>(reading_size);
  double peak = 0;
  for (size_t i = 0; i < raw.size(); i += rs) {
    const double big = std::max(raw[i], raw[i + 1]);
    out[i] = big > 0 ? raw[i] / big : 0;
    out[i + 1] = big > 0 ? raw[i + 1] / big : 0;
    if (rs > 2) peak = std::max(peak, raw[i + 2]);
  }
  if (rs > 2)
    for (size_t i = 2; i < raw.size(); i += rs) out[i] = peak > 0 ? raw[i] / peak : 0;
}

void InputWindow::Push(std::span<const double> reading) {
  SHOAL_DEMAND(static_cast<int>(reading.size()) == reading_size_);
  if (count_ == 0) {
    for (int k = 0; k < history_; ++k) std::copy(reading.begin(), reading.end(), inputs_.begin() + k * reading_size_);
  } else {
    std::copy(inputs_.begin() + reading_size_, inputs_.end(), inputs_.begin());
    std::copy(reading.begin(), reading.end(), inputs_.end() - reading_size_);
  }
  ++count_;
}

const char* TransferFunctionName(TransferFunction t) {
  switch (t) {
    case TransferFunction::kDiscrete: return "discrete";
    case TransferFunction::kLinear: return "linear";
    case TransferFunction::kSigmoid: return "sigmoid";
  }
  return "?";
}

}  // namespace shoal::nn
