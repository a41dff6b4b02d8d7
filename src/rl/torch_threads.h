// Deliberate thread settings for LibTorch on a small CPU (docs/performance.md has the
// measurements): one intra-op thread for torch and one for OpenBLAS, with parallelism
// coming from our own threads running independent parts of an update side by side.
#pragma once

#include <string>

namespace auvtrack::rl {

// Sets torch's intra-op threads and OpenBLAS's threads to 1. Call once, before any torch work.
void configure_single_threaded_math();

// The BLAS library LibTorch calls through, e.g. "OpenBLAS 0.3.21 (pthread)", or a warning.
std::string blas_description();

}  // namespace auvtrack::rl
