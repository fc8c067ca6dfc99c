// Runs a fuzz target once on each file named (or each file in each folder
// named): the corpus and every crash found become regression tests of the
// ordinary build, with no fuzzer needed. An input after which the process's
// peak memory passes $SHOAL_FUZZ_REPLAY_MB (default 256) fails the run, as
// libFuzzer's -rss_limit_mb would: most findings so far asked for memory.
#include <sys/resource.h>

#include <cstdint>
#include <cstdlib>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size);
extern "C" int LLVMFuzzerInitialize(int* argc, char*** argv);

int main(int argc, char** argv) {
  namespace fs = std::filesystem;
  LLVMFuzzerInitialize(&argc, &argv);
  std::vector<fs::path> files;
  for (int i = 1; i < argc; ++i) {
    if (fs::is_directory(argv[i])) {
      for (const auto& e : fs::recursive_directory_iterator(argv[i]))
        if (e.is_regular_file()) files.push_back(e.path());
    } else if (fs::is_regular_file(argv[i])) {
      files.push_back(argv[i]);
    } else {
      std::fprintf(stderr, "fuzz replay: %s: no such file or folder\n", argv[i]);
      return 2;
    }
  }
  const char* limit_text = std::getenv("SHOAL_FUZZ_REPLAY_MB");
  const long limit_mb = limit_text != nullptr ? std::atol(limit_text) : 256;
  for (const auto& f : files) {
    std::ifstream in(f, std::ios::binary);
    const std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    LLVMFuzzerTestOneInput(reinterpret_cast<const uint8_t*>(bytes.data()), bytes.size());
    rusage u{};
    getrusage(RUSAGE_SELF, &u);
    if (u.ru_maxrss / 1024 > limit_mb) {
      std::fprintf(stderr, "fuzz replay: %s: the process peaked at %ld MB, over the %ld MB allowed\n", f.c_str(),
                   u.ru_maxrss / 1024, limit_mb);
      return 1;
    }
  }
  std::printf("fuzz replay: %zu inputs, none crashed\n", files.size());
  return files.empty() ? 2 : 0;
}
