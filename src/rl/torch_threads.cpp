#include "rl/torch_threads.h"

#include <dlfcn.h>
#include <fmt/format.h>
#include <torch/torch.h>

namespace auvtrack::rl {

void configure_single_threaded_math() {
  // OpenBLAS spawns its own pthreads per call unless told otherwise; torch's OpenMP threads
  // on top of those oversubscribe two cores (measured 6x slower than one thread).
  using SetThreads = void (*)(int);
  if (auto set = reinterpret_cast<SetThreads>(dlsym(RTLD_DEFAULT, "openblas_set_num_threads"))) {
    set(1);
  }
  torch::set_num_threads(1);
}

std::string blas_description() {
  using GetConfig = char* (*)();
  if (auto get = reinterpret_cast<GetConfig>(dlsym(RTLD_DEFAULT, "openblas_get_config"))) {
    return fmt::format("OpenBLAS ({})", get());
  }
  return "not OpenBLAS (run scripts/install-deps.sh to select it; the reference BLAS is ~17x "
         "slower)";
}

}  // namespace auvtrack::rl
