// Network files, the dissertation's text format and Protobuf (binary and
// text), as LoadNetwork reads them: anything may be refused with an
// exception; nothing may crash, leak or read out of bounds. A network that
// loads must run.

#include <cstddef>
#include <cstdint>
#include <exception>
#include <new>
#include <string>
#include <vector>

#include <google/protobuf/text_format.h>

#include "common/nn/network_file.h"
#include "idl/proto/shoal/network.pb.h"

namespace {

void Run(const shoal::nn::Network& net) {
  std::vector<double> x(net.shape().inputs, 0.5), y(net.shape().outputs);
  net.Forward(x, y);
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size == 0) return 0;
  // The first byte picks the format, so that one corpus covers all three.
  const std::string text(reinterpret_cast<const char*>(data) + 1, size - 1);
  try {
    switch (data[0] % 3) {
      case 0:
        Run(shoal::nn::ParseDissertationNetwork(text, "fuzz").network);
        break;
      case 1: {
        shoal::proto::Network msg;
        if (msg.ParseFromString(text)) Run(shoal::nn::FromProto(msg, "fuzz.pb").network);
        break;
      }
      default: {
        shoal::proto::Network msg;
        if (google::protobuf::TextFormat::ParseFromString(text, &msg)) Run(shoal::nn::FromProto(msg, "fuzz.txtpb").network);
        break;
      }
    }
  } catch (const std::bad_alloc&) {
    throw;  // asking for what the input merely claims is a finding, not a refusal
  } catch (const std::exception&) {
    // A refusal with a reason is the right answer to bad input.
  }
  return 0;
}
