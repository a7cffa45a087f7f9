// The training report (JSON, docs/training.md "Report") and the short summary printed
// after `pvg train`. Neither holds times or paths of the machine beyond the inputs,
// so the same inputs and seed give the same bytes.
#pragma once

#include <string>

#include "pvg/host/train/trainer.hpp"

namespace pvg::host::train {

std::string report_to_json(const TrainResult& result);

// A few lines: demonstrations, clusters and the cut, per guide its members, Gaussians,
// fit residuals, and the outliers.
std::string training_summary(const TrainResult& result);

}  // namespace pvg::host::train
