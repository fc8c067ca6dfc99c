// Linked into every fuzz target, the libFuzzer build and the corpus replay
// alike. Protobuf logs every refused message; at thousands of inputs a
// second that is most of the run's time and all of its log.
#include <google/protobuf/stubs/logging.h>

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  google::protobuf::SetLogHandler(nullptr);
  return 0;
}
