// The training entry points the command line calls: a new run, or the continuation of one,
// trained to its end (training_run.h holds the run itself, TrainOptions and TrainSummary).
#pragma once

#include <filesystem>

#include "config/train_config_loader.h"
#include "rl/training_run.h"

namespace auvtrack::rl {

// TrainingRun::start(run, run_dir, options)->train().
TrainSummary train_new_run(RunConfig run, const std::filesystem::path& run_dir,
                           const TrainOptions& options);
// TrainingRun::resume(run_dir, options)->train().
TrainSummary resume_run(const std::filesystem::path& run_dir, const TrainOptions& options);

}  // namespace auvtrack::rl
