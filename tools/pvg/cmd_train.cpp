// `pvg train DEMOS... -o OUT`: guides from demonstrations (docs/training.md).
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "bundled_data.hpp"
#include "cli_support.hpp"
#include "commands.hpp"
#include "pvg/host/atomic_write.hpp"
#include "pvg/host/guide_set.hpp"
#include "pvg/host/image_writer.hpp"
#include "pvg/host/params_json.hpp"
#include "pvg/host/train/criterion_plot.hpp"
#include "pvg/host/train/csv_reader.hpp"
#include "pvg/host/train/error.hpp"
#include "pvg/host/train/report.hpp"
#include "pvg/host/train/trainer.hpp"

namespace pvg::cli {
namespace {

namespace train = host::train;

// Image content besides the guides: the robot and the controller parameters (as `pvg pack`).
struct ImageArgs {
  host::RobotSource robot;
  std::string params_path;
  std::optional<std::uint32_t> sequence;
  std::string previous;                         // --previous IMAGE: the sequence after its
  std::optional<std::uint64_t> created_unix_s;  // pinned, the image is reproducible byte for byte
  std::string sign_key;                         // --sign KEY: a signed image
  std::uint32_t security_version = 0;           // --security-version N (signed images only)
};

// Each -o is one output; its kind follows the extension. Every output is rendered in
// memory first, so a guide set the image writer refuses (limits, numerics) writes nothing.
struct OutputKind {
  const char* extension;
  const char* description;
  std::string (*render)(const host::GuideSet& set, const ImageArgs& image, std::string& bytes);
};

std::string render_guide_json(const host::GuideSet& set, const ImageArgs&, std::string& bytes) {
  bytes = host::guide_set_to_json(set);
  return {};
}

std::string render_image(const host::GuideSet& set, const ImageArgs& image, std::string& bytes) {
  host::PackOptions options;
  options.guides_source = "the trained guide set";
  options.sequence = image.sequence;
  if (!image.previous.empty()) {
    std::uint32_t next = 0;
    if (std::string e = host::sequence_after_file(image.previous, next); !e.empty()) return "--previous " + e;
    options.sequence = next;
  }
  options.created_unix_s = image.created_unix_s;
  if (image.security_version != 0 && image.sign_key.empty()) {
    return "--security-version " + std::to_string(image.security_version) +
           ": only a signed image carries a security version (add --sign KEY)";
  }
  if (!image.sign_key.empty()) {
    host::SigningKey key;
    if (std::string e = host::read_signing_key(image.sign_key, key); !e.empty()) return "--sign " + e;
    options.signer = key;
    options.security_version = image.security_version;
  }
  if (!image.params_path.empty()) {
    if (std::string e = host::read_params_json(image.params_path, options.params); !e.empty()) return e;
  }
  std::vector<std::uint8_t> raw;
  if (std::string e = host::build_image(set, image.robot, options, raw); !e.empty()) return e;
  bytes.assign(raw.begin(), raw.end());
  return {};
}

constexpr OutputKind kOutputs[] = {
    {".json", "guide-set JSON (docs/guide-set-format.md)", &render_guide_json},
    {".img", "flash image (docs/image-format.md)", &render_image},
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
  std::vector<std::string> outputs;
  std::string report;
  ImageArgs image;
  std::size_t clusters = 0;
  double cut_distance_m = 0;
  int gaussians = 0;
  std::string linkage = "average";
  std::string select = train::criterion_name(train::SelectionOptions::kDefaultCriterion);
  std::string plot_path;
  std::string phase = "arc";
  int min_samples = train::CsvOptions::kDefaultMinSamples;
  bool no_progress = false;
  bool full_sweep = false;
  CLI::Option* clusters_given = nullptr;
  CLI::Option* cut_given = nullptr;
  train::TrainOptions options;
};

[[noreturn]] void fail(const std::string& message) { cli::fail("train", message); }

// Resampled length of a demonstration: above this, DTW over every pair takes hours.
constexpr std::uint64_t kMaxSamples = 2000;
// The latest creation time an image may claim: 9999-12-31 23:59:59 UTC [s since 1970].
constexpr std::uint64_t kMaxCreatedUnixS = 253402300799;

void run(TrainArgs& a) {
  const auto started = std::chrono::steady_clock::now();
  if (a.report.empty()) a.report = default_report_path(a.outputs.front());
  std::vector<std::string> output_paths = a.outputs;
  output_paths.push_back(a.report);
  recover_output_folders("train", output_paths);
  std::vector<const OutputKind*> kinds;
  for (const std::string& out : a.outputs) {
    const OutputKind* kind = output_kind(out);
    if (kind == nullptr) {
      std::string known;
      for (const OutputKind& k : kOutputs) known += std::string(known.empty() ? "" : ", ") + k.extension + " (" + k.description + ")";
      fail("-o " + out + ": unknown output kind '" + std::filesystem::path(out).extension().string() +
           "'; this build writes " + known);
    }
    kinds.push_back(kind);
  }
  // No output may be an input (a demonstration, the URDF, the parameters) or another output.
  std::vector<host::NamedFile> inputs, outputs;
  try {
    for (const std::string& f : train::demonstration_files(a.inputs)) inputs.push_back({"demonstration", f});
  } catch (const train::TrainError& e) {
    fail(std::string(e.what()) + " (nothing written)");
  }
  inputs.push_back({"--urdf", a.image.robot.urdf_path});
  if (!a.image.params_path.empty()) inputs.push_back({"--params", a.image.params_path});
  if (!a.image.sign_key.empty()) inputs.push_back({"--sign", a.image.sign_key});
  for (const std::string& out : a.outputs) outputs.push_back({"-o", out});
  outputs.push_back({"--report", a.report});
  check_outputs("train", inputs, outputs);
  train::TrainOptions& o = a.options;
  if (a.clusters_given->count() > 0) {
    o.cut = train::CutMode::clusters;
    o.clusters = a.clusters;
  } else if (a.cut_given->count() > 0) {
    o.cut = train::CutMode::distance;
    o.cut_distance_m = a.cut_distance_m;
  }
  o.selection.fixed_gaussians = a.gaussians;
  if (a.full_sweep) o.selection.stop_after = 0;
  if (!train::parse_linkage(a.linkage, o.linkage)) fail("--linkage " + a.linkage + ": average, complete or single");
  if (!train::parse_criterion(a.select, o.selection.criterion)) fail("--select " + a.select + ": cv or bic");
  if (!train::parse_phase_mode(a.phase, o.phase)) fail("--phase " + a.phase + ": arc or time");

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
  std::vector<std::string> rendered(a.outputs.size());
  for (std::size_t i = 0; i < a.outputs.size(); ++i) {
    if (const std::string err = kinds[i]->render(result.guides, a.image, rendered[i]); !err.empty()) {
      fail("-o " + a.outputs[i] + ": " + err + " (nothing written)");
    }
  }
  // All outputs and the report as one: a kill leaves all the old files or all the new.
  std::vector<host::OutputFile> files;
  for (std::size_t i = 0; i < a.outputs.size(); ++i) files.push_back({a.outputs[i], rendered[i]});
  files.push_back({a.report, report});
  if (const std::string err = host::write_files_atomically(files); !err.empty()) fail(err);
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
  std::printf("%s", train::training_summary(result).c_str());
  for (const std::string& w : result.report.warnings) std::fprintf(stderr, "pvg train: warning: %s\n", w.c_str());
  for (std::size_t i = 0; i < a.outputs.size(); ++i) {
    std::printf("wrote %s (%zu guides, %s)\n", a.outputs[i].c_str(), result.guides.guides.size(), kinds[i]->description);
  }
  std::printf("wrote %s in %.2f s\n", a.report.c_str(), seconds);
  if (!a.plot_path.empty()) {
    if (const std::string err = train::write_criterion_plot(result.report, a.plot_path); !err.empty()) {
      fail(err + " (the guides and the report are written)");
    }
    std::printf("wrote %s (the criterion curve)\n", a.plot_path.c_str());
  }
}

}  // namespace

void add_train_command(CLI::App& app) {
  auto* cmd = app.add_subcommand("train", "Train guides from demonstrations (CSV files or folders)");
  static TrainArgs a;
  train::TrainOptions& o = a.options;
  cmd->add_option("demos", a.inputs, "Demonstration CSV files (t,x,y,z), folders of them, or a file with a demo column")
      ->required();
  cmd->add_option("-o,--output", a.outputs,
                  "Output to write (repeatable); the kind follows the extension: .json guide set, .img flash image")
      ->required();
  a.image.robot.urdf_path = cli::bundled_data("robots/panda_like.urdf");
  cmd->add_option("--urdf", a.image.robot.urdf_path, "Robot description (for .img)")
      ->check(CLI::ExistingFile)
      ->capture_default_str();
  cmd->add_option("--root", a.image.robot.root_link, "First link of the chain (for .img)")->capture_default_str();
  cmd->add_option("--tip", a.image.robot.tip_link, "Link carrying the guided point (for .img)")->capture_default_str();
  cmd->add_option("--params", a.image.params_path, "Controller parameters JSON (for .img; default: the defaults)")
      ->check(CLI::ExistingFile);
  cmd->add_option("--report", a.report, "Training report (JSON); default: OUT with .report.json");
  auto* sequence = cmd->add_option("--sequence", a.image.sequence,
                                   "Image sequence number, 0..4294967294 (for .img; default: tenths of a second since 2025)")
                       ->transform(whole_number(0, UINT32_MAX));
  cmd->add_option("--previous", a.image.previous, "For .img: the image this one replaces; the sequence becomes its + 1")
      ->check(CLI::ExistingFile)
      ->excludes(sequence);
  cmd->add_option("--created", a.image.created_unix_s, "Image creation time [s since 1970 UTC] (for .img; default: now)")
      ->transform(whole_number(0, kMaxCreatedUnixS));
  cmd->add_option("--sign", a.image.sign_key, "For .img: sign with this Ed25519 private key (pvg keygen)");
  cmd->add_option("--security-version", a.image.security_version,
                  "For .img: the anti-rollback security version (needs --sign; default 0)")
      ->transform(whole_number(0, UINT32_MAX));
  cmd->add_option("--seed", o.seed, "Seed of the EM restarts; same seed, same bytes")
      ->transform(whole_number(0, UINT64_MAX))
      ->capture_default_str();
  a.clusters_given = cmd->add_option("--clusters", a.clusters, "Cut the tree into exactly N clusters")
                         ->transform(whole_number(1, 1'000'000));
  a.cut_given = cmd->add_option("--cut-distance", a.cut_distance_m, "Cut the tree at this DTW distance [m]");
  a.clusters_given->excludes(a.cut_given);
  cmd->add_option("--gaussians", a.gaussians, "Gaussians per guide (default: chosen by --select over 1..16)")
      ->transform(whole_number(1, config::kMaxGaussians));
  cmd->add_option("--max-gaussians", o.selection.max_gaussians, "Top of the range --select searches (1..PVG_MAX_GAUSSIANS)")
      ->transform(whole_number(1, config::kMaxGaussians))
      ->capture_default_str();
  cmd->add_option("--select", a.select,
                  "How the Gaussians are chosen: cv (leave-one-demonstration-out held-out log-likelihood) or bic")
      ->capture_default_str();
  cmd->add_option("--phase", a.phase,
                  "A sample's phase: arc (fraction of the path's length) or time (the paper's, fraction of the time)")
      ->capture_default_str();
  cmd->add_option("--plot", a.plot_path, "Also draw the criterion curves into this PNG (gnuplot)");
  cmd->add_option("--linkage", a.linkage, "average, complete or single")->capture_default_str();
  cmd->add_option("--min-demos", o.min_demos, "Smaller clusters are outliers and get no guide")
      ->transform(whole_number(1, 1'000'000))
      ->capture_default_str();
  cmd->add_option("--still-radius", o.still_radius_m,
                  "Cut the rest at either end of a demonstration down to this radius [m] (0: keep it)")
      ->check(CLI::Range(0.0, 1.0))
      ->capture_default_str();
  cmd->add_option("--samples", o.samples, "Samples per demonstration after resampling")
      ->transform(whole_number(train::TrainOptions::kMinSamples, kMaxSamples))
      ->capture_default_str();
  cmd->add_option("--band", o.band_fraction, "DTW Sakoe-Chiba band, fraction of the length")->capture_default_str();
  cmd->add_option("--restarts", o.selection.restarts,
                  "EM runs on all points for the chosen count (for every count with --select bic or --gaussians)")
      ->transform(whole_number(1, 1000))
      ->capture_default_str();
  cmd->add_flag("--full-sweep", a.full_sweep,
                "cv: fit every count up to --max-gaussians (default: stop once the held-out score has fallen at " +
                    std::to_string(train::SelectionOptions::kDefaultStopAfter) + " counts in a row)");
  cmd->add_option("--min-samples", a.min_samples, "Fewest samples a demonstration may have")
      ->transform(whole_number(2, 100'000'000))
      ->capture_default_str();
  cmd->add_option("--threads", o.threads, "Worker threads (0: every core); results do not depend on it")
      ->transform(whole_number(0, 1024))
      ->capture_default_str();
  cmd->add_flag("--no-progress", a.no_progress, "No progress bar even on a terminal");
  cmd->callback([] { run(a); });
}

}  // namespace pvg::cli
