// The dissertation's controller network (§3.4): fully connected, one hidden
// layer, a transfer function chosen per hidden node, inputs and outputs clamped
// to fixed ranges, no bias terms (a discrete node fed by positive inputs acts as
// one). Outputs are either continuous (heading and speed adjustment) or three
// nodes read winner-take-all (left / straight / right, fig 4.13).
//
// Weights are stored flat in the dissertation's file order: input->hidden weights of
// hidden node 0, of node 1, ...; then hidden->output weights of output node 0,
// of node 1, .... The GA's weights chromosome is exactly this vector.
//
// A Network is immutable after construction and safe to share across threads.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "common/base/rng.h"

namespace shoal::nn {

enum class TransferFunction : uint8_t { kDiscrete = 0, kLinear = 1, kSigmoid = 2 };
inline constexpr int kTransferFunctionCount = 3;

enum class OutputKind : uint8_t { kContinuous = 0, kWinnerTakeAll = 1 };

// What a controller does to the ears before the network sees them (§4.3):
// raw values, or relative ones — L and R over the louder of the two, and (for
// 3-value readings) I over the loudest I in the input window, so that a
// non-reactive network sees the trend without the range.
enum class InputTransform : uint8_t { kRaw = 0, kRelative = 1 };

struct NetworkShape {
  int inputs = 2;   // values per forward pass: reading_size * history
  int hidden = 4;
  int outputs = 2;
  int history = 1;  // readings in the input window (1 = reactive)
  OutputKind output_kind = OutputKind::kContinuous;
  InputTransform input_transform = InputTransform::kRaw;
  double input_min = 0.0;
  double input_max = 4.0;
  double output_min = -1.0;
  double output_max = 1.0;

  int reading_size() const { return inputs / history; }
  int weight_count() const { return inputs * hidden + hidden * outputs; }
  // Throws std::invalid_argument naming the first bad field.
  void Validate() const;
  bool operator==(const NetworkShape& o) const = default;
  bool SameInterface(const NetworkShape& o) const {
    return inputs == o.inputs && outputs == o.outputs && history == o.history &&
           output_kind == o.output_kind && input_transform == o.input_transform;
  }
};

// Who made a network and how; carried by the Protobuf format.
struct Provenance {
  std::string learner;     // e.g. "sim-ga-follow", "principle-parts"
  std::string parameters;  // the learner's parameters, as text
  uint64_t seed = 0;
  double fitness = 0.0;
  std::string fitness_kind;  // what `fitness` measures, e.g. "mean distance m"
  uint64_t version = 0;
  std::string created_utc;
};

class Network {
 public:
  using RowMatrix = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

  // Throws std::invalid_argument if the sizes do not match the shape, a weight
  // is not finite, or a transfer gene is out of range.
  Network(const NetworkShape& shape, std::vector<double> weights,
          std::vector<TransferFunction> transfer);
  Network(const Network& o) : Network(o.shape_, o.weights_, o.transfer_) {}
  Network& operator=(const Network& o);
  Network(Network&&) = default;
  Network& operator=(Network&&) = default;

  // Weights uniform in [-1, 1], transfer functions uniform over the three.
  static Network Random(const NetworkShape& shape, Rng& rng);

  const NetworkShape& shape() const { return shape_; }
  const std::vector<double>& weights() const { return weights_; }
  const std::vector<TransferFunction>& transfer() const { return transfer_; }

  // y = clamp_out(W2 * f(W1 * clamp_in(x))). x.size() == inputs,
  // y.size() == outputs. Allocation-free.
  void Forward(std::span<const double> x, std::span<double> y) const;
  // Forward of nets[k] on x[k * inputs, ...) into y[k * outputs, ...), for
  // networks of one shape (a GA's lanes): one call for them all, so a small
  // shape's unrolled pass is set up once, not once a network. Each output is
  // exactly that network's Forward.
  static void ForwardMany(std::span<const Network* const> nets, std::span<const double> x, std::span<double> y);
  // Index of the largest output (ties: lowest index). For winner-take-all nets.
  int Decide(std::span<const double> x) const;
  // Decide for n input vectors at once; `x` is input-major (value i of
  // vector k at x[i * n + k]) and already clamped (ClampInputs),
  // choices.size() == n. Each vector's sums run in Decide's order, so the
  // choices are Decide's; the vectors share SIMD lanes instead of taking one
  // pass each, which is what a learner's fitness over a whole training set
  // needs, and the clamp is paid once for all the networks it scores.
  void DecideMany(std::span<const double> x, size_t n, std::span<int> choices) const;

  // The same network: every field of the shape (outputs, history, input
  // transform, ranges), the weights and the transfer functions.
  bool operator==(const Network& o) const {
    return shape_ == o.shape_ && weights_ == o.weights_ && transfer_ == o.transfer_;
  }

 private:
  using Kernel = void (*)(const Network& net, const double* x, double* y);
  // A forward pass unrolled for a small shape (learners' and the GA's nets),
  // or null for the general loops. Same arithmetic in the same order either way.
  static Kernel PickKernel(const NetworkShape& shape);
  using ManyKernel = void (*)(std::span<const Network* const> nets, const double* x, double* y);
  static ManyKernel PickManyKernel(const NetworkShape& shape);
  template <int NI, int NH, int NO>
  static void SmallPass(const Network& net, const double* x, double* y);
  template <int NI, int NH, int NO>
  static void SmallForward(const Network& net, const double* x, double* y);
  template <int NI, int NH, int NO>
  static void SmallForwardMany(std::span<const Network* const> nets, const double* x, double* y);

  NetworkShape shape_;
  std::vector<double> weights_;
  std::vector<TransferFunction> transfer_;
  Kernel kernel_ = nullptr;
  ManyKernel many_kernel_ = nullptr;
};

// Clamps network inputs to the shape's input range, as Forward does.
void ClampInputs(const NetworkShape& shape, std::span<double> x);

// Applies `t` to a window of raw readings (oldest first, reading_size values
// each: L, R[, I]) into `out` (same size). Learners and controllers both call
// this, so that a network sees in use what it was trained on.
void TransformWindow(InputTransform t, int reading_size, std::span<const double> raw, std::span<double> out);

// The last `history` readings of a non-reactive network, oldest first. Until
// enough readings arrived, the earliest one fills the older slots.
class InputWindow {
 public:
  InputWindow(int reading_size, int history);
  void Push(std::span<const double> reading);
  void Reset() { count_ = 0; }
  // Concatenated window, oldest reading first; valid after one Push.
  std::span<const double> inputs() const { return inputs_; }
  int history() const { return history_; }

 private:
  int reading_size_, history_;
  int count_ = 0;
  std::vector<double> inputs_;
};

const char* TransferFunctionName(TransferFunction t);

}  // namespace shoal::nn
