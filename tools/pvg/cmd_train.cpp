// `pvg train DEMOS... -o OUT`: guides from demonstrations (docs/training.md).
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <string>
#include <vector>

#include "commands.hpp"
#include "pvg/host/atomic_write.hpp"
#include "pvg/host/guide_set.hpp"
#include "pvg/host/train/csv_reader.hpp"
#include "pvg/host/train/error.hpp"
#include "pvg/host/train/report.hpp"
#include "pvg/host/train/trainer.hpp"

namespace pvg::cli {
namespace {

namespace train = host::train;

// The output kind follows the extension of -o. The flash-image writer (`.img`) plugs in
// as one more row here: {".img", "flash image", &write_image}.
struct OutputKind {
  const char* extension;
  const char* description;
  std::string (*write)(const std::string& path, const host::GuideSet& set);
};

std::string write_guide_json(const std::string& path, const host::GuideSet& set) {
  return host::write_guide_set(path, set);
}

constexpr OutputKind kOutputs[] = {
    {".json", "guide-set JSON (docs/guide-set-format.md)", &write_guide_json},
};

const OutputKind* output_kind(const std::string& path) {
  const std::string ext = std::filesystem::path(path).extension().string();
  for (const OutputKind& k : kOutputs) {
    if (ext == k.extension) return &k;
  }
  return nullptr;
}

std::string default_report_path(const std::string& out) {
  std::filesystem::path p(out);
  p.replace_extension();
  return p.string() + ".report.json";
}

struct TrainArgs {
  std::vector<std::string> inputs;
  std::string output, report;
  std::size_t clusters = 0;
  double cut_distance_m = 0;
  int gaussians = 0;
  std::string linkage = "average";
  int min_samples = train::CsvOptions::kDefaultMinSamples;
  bool no_progress = false;
  CLI::Option* clusters_given = nullptr;
  CLI::Option* cut_given = nullptr;
  train::TrainOptions options;
};

[[noreturn]] void fail(const std::string& message) {
  std::fprintf(stderr, "pvg train: %s\n", message.c_str());
  throw CLI::RuntimeError(1);
}

void run(TrainArgs& a) {
  const auto started = std::chrono::steady_clock::now();
  const OutputKind* kind = output_kind(a.output);
  if (kind == nullptr) {
    std::string known;
    for (const OutputKind& k : kOutputs) known += std::string(known.empty() ? "" : ", ") + k.extension + " (" + k.description + ")";
    fail("-o " + a.output + ": unknown output kind '" + std::filesystem::path(a.output).extension().string() +
         "'; this build writes " + known);
  }
  if (a.report.empty()) a.report = default_report_path(a.output);
  if (std::filesystem::absolute(a.report) == std::filesystem::absolute(a.output)) {
    fail("--report " + a.report + ": same file as the guide set");
  }
  train::TrainOptions& o = a.options;
  if (a.clusters_given->count() > 0) {
    o.cut = train::CutMode::clusters;
    o.clusters = a.clusters;
  } else if (a.cut_given->count() > 0) {
    o.cut = train::CutMode::distance;
    o.cut_distance_m = a.cut_distance_m;
  }
  o.selection.fixed_gaussians = a.gaussians;
  if (!train::parse_linkage(a.linkage, o.linkage)) fail("--linkage " + a.linkage + ": average, complete or single");

  train::Progress progress(!a.no_progress);
  o.progress = &progress;
  train::TrainResult result;
  try {
    train::CsvOptions csv;
    csv.min_samples = a.min_samples;
    const train::DemoSet demos = train::read_demonstrations(a.inputs, csv);
    result = train::train_guides(demos, o);
  } catch (const train::TrainError& e) {
    progress.finish();
    fail(std::string(e.what()) + " (nothing written)");
  }
  const std::string report = train::report_to_json(result);
  if (const std::string err = kind->write(a.output, result.guides); !err.empty()) fail(err + " (nothing written)");
  if (const std::string err = host::write_file_atomically(a.report, report); !err.empty()) {
    fail(err + " (the guide set " + a.output + " was written, the report was not)");
  }
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
  std::printf("%s", train::training_summary(result).c_str());
  std::printf("wrote %s (%zu guides, %s) and %s in %.2f s\n", a.output.c_str(), result.guides.guides.size(),
              kind->description, a.report.c_str(), seconds);
}

}  // namespace

void add_train_command(CLI::App& app) {
  auto* cmd = app.add_subcommand("train", "Train guides from demonstrations (CSV files or folders)");
  static TrainArgs a;
  train::TrainOptions& o = a.options;
  cmd->add_option("demos", a.inputs, "Demonstration CSV files (t,x,y,z), folders of them, or a file with a demo column")
      ->required();
  cmd->add_option("-o,--output", a.output, "Guide set to write; the kind follows the extension (.json)")->required();
  cmd->add_option("--report", a.report, "Training report (JSON); default: OUT with .report.json");
  cmd->add_option("--seed", o.seed, "Seed of the EM restarts; same seed, same bytes")->capture_default_str();
  a.clusters_given = cmd->add_option("--clusters", a.clusters, "Cut the tree into exactly N clusters");
  a.cut_given = cmd->add_option("--cut-distance", a.cut_distance_m, "Cut the tree at this DTW distance [m]");
  a.clusters_given->excludes(a.cut_given);
  cmd->add_option("--gaussians", a.gaussians, "Gaussians per guide (default: chosen by BIC over 1..16)");
  cmd->add_option("--linkage", a.linkage, "average, complete or single")->capture_default_str();
  cmd->add_option("--min-demos", o.min_demos, "Smaller clusters are outliers and get no guide")->capture_default_str();
  cmd->add_option("--samples", o.samples, "Samples per demonstration after resampling")->capture_default_str();
  cmd->add_option("--band", o.band_fraction, "DTW Sakoe-Chiba band, fraction of the length")->capture_default_str();
  cmd->add_option("--restarts", o.selection.restarts, "EM runs per Gaussian count")->capture_default_str();
  cmd->add_option("--min-samples", a.min_samples, "Fewest samples a demonstration may have")->capture_default_str();
  cmd->add_option("--threads", o.threads, "Worker threads (0: every core); results do not depend on it")
      ->capture_default_str();
  cmd->add_flag("--no-progress", a.no_progress, "No progress bar even on a terminal");
  cmd->callback([] { run(a); });
}

}  // namespace pvg::cli
