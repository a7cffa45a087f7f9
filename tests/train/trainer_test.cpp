// The whole pipeline: guides close to their demonstrations, reproducible bit for bit,
// outliers reported, limits and bad fits refused; and `pvg train` end to end.
#include <gtest/gtest.h>

#include <cstdlib>
#include <fstream>
#include <nlohmann/json.hpp>

#include "pvg/gmr/evaluate.hpp"
#include "pvg/host/guide_set.hpp"
#include "pvg/host/image_inspect.hpp"
#include "pvg/host/train/csv_reader.hpp"
#include "pvg/host/train/cupboard_synth.hpp"
#include "pvg/host/train/error.hpp"
#include "pvg/host/train/trim.hpp"
#include "pvg/host/train/report.hpp"
#include "pvg/host/train/resample.hpp"
#include "pvg/host/train/gmm_em.hpp"
#include "pvg/host/train/trainer.hpp"
#include "temp_dir.hpp"
#include "data_dir.hpp"

namespace pvg::host::train {
namespace {

const std::string kBundled = pvg::test::data_path("demos");

// Cheaper EM settings for the debug (sanitised) build; the pipeline is the same.
TrainOptions quick_options() {
  TrainOptions o;
  o.selection.restarts = 1;
  o.selection.max_gaussians = 8;
  o.selection.em.tolerance = 1e-5;
  return o;
}

DemoSet synth_set(int per_task, int outliers, std::uint64_t seed) {
  SynthOptions s;
  s.per_task = per_task;
  s.outliers = outliers;
  s.seed = seed;
  DemoSet set;
  set.demos = synthesize_demos(s);
  return set;
}

TEST(Trainer, BundledSetGivesTwoGuidesWithinOneCentimetreOfTheirMeanDemo) {
  const DemoSet demos = read_demonstrations({kBundled});
  TrainOptions o;  // defaults (cross-validation over 1..16), fewer EM runs to keep the test quick
  o.selection.restarts = 4;
  o.selection.fold_restarts = 1;
  o.selection.curve_restarts = 1;
  const TrainResult r = train_guides(demos, o);
  ASSERT_EQ(r.guides.guides.size(), 2u);
  EXPECT_EQ(r.guides.guides[0].name, "lower_shelf");
  EXPECT_EQ(r.guides.guides[1].name, "upper_shelf");
  EXPECT_TRUE(r.report.outliers.empty());

  // Through the written form, as the firmware will get it.
  GuideSet read_back;
  ASSERT_EQ(parse_guide_set(guide_set_to_json(r.guides), "trained", read_back), "");
  for (std::size_t g = 0; g < 2; ++g) {
    const ClusterSummary& cluster = r.report.clusters[static_cast<std::size_t>(r.report.guides[g].cluster - 1)];
    ASSERT_EQ(cluster.members.size(), 8u);
    std::vector<PhaseSeries> members;
    for (const std::size_t m : cluster.members) {
      EXPECT_EQ(demos.demos[m].name.rfind(read_back.guides[g].name, 0), 0u) << demos.demos[m].name;
      // The same rest trimmed, finer than training resampled.
      const Demonstration& d = demos.demos[m];
      members.push_back(
          respace_by_arc_length(resample_by_phase(trimmed(d, find_still_ends(d, o.still_radius_m)), 200), 200));
    }
    std::vector<const PhaseSeries*> ptrs;
    for (const auto& m : members) ptrs.push_back(&m);
    const PhaseSeries mean = mean_series(ptrs);
    CoreGmr gmr;
    ASSERT_EQ(precompute_gmr(read_back.guides[g].gmm, gmr), "");
    double sum = 0;
    for (std::size_t k = 0; k < mean.position_m.size(); ++k) {
      sum += (evaluate_gmr(gmr, mean.phase(k), 0.0).mean - mean.position_m[k]).squaredNorm();
    }
    const double rms = std::sqrt(sum / static_cast<double>(mean.position_m.size()));
    EXPECT_LT(rms, 0.01) << read_back.guides[g].name;
    EXPECT_NEAR(r.report.guides[g].mean_demo_rms_m, rms, 0.002);
    EXPECT_GE(r.report.guides[g].gaussians, 1);
    EXPECT_LE(r.report.guides[g].gaussians, config::kMaxGaussians);
    // The sweep goes up from 1 and stops once the held-out score has fallen twice in a
    // row, well below the cap (the whole range is what --full-sweep gives).
    const std::vector<CurveEntry>& curve = r.report.guides[g].curve;
    ASSERT_GE(curve.size(), 3u);
    EXPECT_LT(curve.size(), static_cast<std::size_t>(config::kMaxGaussians));
    EXPECT_TRUE(r.report.guides[g].sweep_stopped_early);
    for (std::size_t k = 0; k < curve.size(); ++k) EXPECT_EQ(curve[k].gaussians, static_cast<int>(k) + 1);
    const double best = curve[static_cast<std::size_t>(r.report.guides[g].gaussians - 1)].cv_log_likelihood;
    EXPECT_LT(curve[curve.size() - 1].cv_log_likelihood, best);
    EXPECT_LT(curve[curve.size() - 2].cv_log_likelihood, best);
    // All restarts for the chosen count only.
    for (const CurveEntry& e : curve) {
      EXPECT_EQ(e.restart_objectives.size(), e.gaussians == r.report.guides[g].gaussians ? 4u : 1u) << e.gaussians;
    }
    // The guide is about as wide across its path as its demonstrations (eq. 20 spread
    // against their distance from it, per direction), not a fraction of it.
    EXPECT_GT(r.report.guides[g].guide_sigma_median_m, 0.6 * r.report.guides[g].demo_path_sigma_m)
        << read_back.guides[g].name;
  }
}

// Leave-one-demonstration-out cross-validation against BIC on the bundled set: the
// counts they choose, judged on demonstrations neither saw (a fresh synthetic set of
// the same tasks, seed 4242 used nowhere else). This is why cv is the default.
TEST(Trainer, CrossValidationGeneralisesBetterThanBic) {
  const DemoSet demos = read_demonstrations({kBundled});
  TrainOptions o;
  o.selection.restarts = 2;
  o.selection.fold_restarts = 1;
  o.selection.max_gaussians = 10;
  TrainOptions b = o;
  b.selection.criterion = Criterion::bic;
  const TrainResult cv = train_guides(demos, o), bic = train_guides(demos, b);
  const DemoSet fresh = synth_set(8, 0, 4242);
  TrainOptions c = o;
  c.selection.fixed_gaussians = 1;  // only to get the fresh set's points the way training builds them
  const TrainResult split = train_guides(fresh, c);
  ASSERT_EQ(split.guides.guides.size(), 2u);
  for (std::size_t g = 0; g < 2; ++g) {
    EXPECT_EQ(cv.report.guides[g].criterion, Criterion::cv);
    EXPECT_EQ(bic.report.guides[g].criterion, Criterion::bic);
    EXPECT_LT(cv.report.guides[g].gaussians, bic.report.guides[g].gaussians);
    Points4 points;
    for (const std::size_t m : split.report.clusters[g].members) {
      const Demonstration& d = fresh.demos[m];
      const PhaseSeries s =
          respace_by_arc_length(resample_by_phase(trimmed(d, find_still_ends(d, o.still_radius_m)), o.samples), o.samples);
      for (std::size_t k = 0; k < s.position_m.size(); ++k) {
        points.emplace_back(s.phase(k), s.position_m[k].x(), s.position_m[k].y(), s.position_m[k].z());
      }
    }
    const double n = static_cast<double>(points.size());
    const double ll_cv = gmm_log_likelihood(cv.guides.guides[g].gmm, points) / n;
    const double ll_bic = gmm_log_likelihood(bic.guides.guides[g].gmm, points) / n;
    std::printf("guide %zu: cv %d Gaussians, fresh-demo LL %.3f/point; bic %d Gaussians, %.3f/point\n", g + 1,
                cv.report.guides[g].gaussians, ll_cv, bic.report.guides[g].gaussians, ll_bic);
    EXPECT_GT(ll_cv, ll_bic + 0.5) << "guide " << g + 1;
  }
}

// A choice at the top of the range searched is a warning (report and stderr) that names
// the cap and how to raise it.
TEST(Trainer, ChoiceAtTheTopOfTheRangeIsAWarning) {
  const DemoSet demos = read_demonstrations({kBundled});
  TrainOptions o = quick_options();
  o.selection.criterion = Criterion::bic;
  o.selection.max_gaussians = 3;  // BIC still falls at 3 on these trajectories
  const TrainResult r = train_guides(demos, o);
  ASSERT_EQ(r.report.guides.size(), 2u);
  EXPECT_EQ(r.report.guides[0].gaussians, 3);
  EXPECT_NE(r.report.guides[0].warning.find("BIC chose 3 Gaussians, the top of the range searched (1..3)"),
            std::string::npos)
      << r.report.guides[0].warning;
  EXPECT_NE(r.report.guides[0].warning.find("--gaussians"), std::string::npos);
  ASSERT_FALSE(r.report.warnings.empty());
  const auto json = nlohmann::json::parse(report_to_json(r));
  EXPECT_EQ(json["guides"][0]["warning"], r.report.guides[0].warning);
  EXPECT_EQ(json["warnings"].size(), r.report.warnings.size());
  // Cross-validation turns over well inside the range: no warning.
  TrainOptions c = o;
  c.selection.criterion = Criterion::cv;
  c.selection.max_gaussians = 6;
  c.selection.fold_restarts = 1;
  const TrainResult rc = train_guides(demos, c);
  for (const GuideSummary& g : rc.report.guides) EXPECT_TRUE(g.warning.empty()) << g.warning;
}

TEST(Trainer, SameSeedSameBytesWhateverTheThreadCount) {
  const DemoSet demos = synth_set(5, 1, 3);
  TrainOptions a = quick_options();
  a.selection.restarts = 2;
  a.threads = 1;
  TrainOptions b = a;
  b.threads = 3;
  const TrainResult ra = train_guides(demos, a), rb = train_guides(demos, b);
  EXPECT_EQ(guide_set_to_json(ra.guides), guide_set_to_json(rb.guides));
  EXPECT_EQ(report_to_json(ra), report_to_json(rb));
  TrainOptions c = a;
  c.seed = 99;
  EXPECT_NE(report_to_json(train_guides(demos, c)), report_to_json(ra));  // the seed does matter
}

TEST(Trainer, OutlierBecomesItsOwnClusterWithoutAGuide) {
  const TrainResult r = train_guides(synth_set(6, 1, 4), quick_options());
  EXPECT_EQ(r.guides.guides.size(), 2u);
  ASSERT_EQ(r.report.outliers, std::vector<std::string>{"outlier_01"});
  ASSERT_EQ(r.report.clusters.size(), 3u);
  EXPECT_TRUE(r.report.clusters[2].outlier);
  EXPECT_EQ(r.report.clusters[2].guide_id, 0);
  EXPECT_NE(training_summary(r).find("outliers (own cluster, no guide): outlier_01"), std::string::npos);
  // With --min-demos 1 it is trained too.
  TrainOptions o = quick_options();
  o.min_demos = 1;
  EXPECT_EQ(train_guides(synth_set(6, 1, 4), o).guides.guides.size(), 3u);
}

std::string error_of(const DemoSet& demos, const TrainOptions& o) {
  try {
    (void)train_guides(demos, o);
  } catch (const TrainError& e) {
    return e.what();
  }
  return "(accepted)";
}

TEST(Trainer, RefusesMoreGuidesThanTheCoreHolds) {
  TrainOptions o = quick_options();
  o.cut = CutMode::clusters;
  o.clusters = static_cast<std::size_t>(config::kMaxGuides) + 1;
  o.min_demos = 1;
  o.selection.fixed_gaussians = 1;
  EXPECT_EQ(error_of(synth_set(6, 0, 5), o),
            std::to_string(config::kMaxGuides + 1) + " clusters to train, but the core holds at most " +
                std::to_string(config::kMaxGuides) +
                " guides (PVG_MAX_GUIDES); fix the count with --clusters N or raise --cut-distance");
}

TEST(Trainer, RefusesBadOptionsNamingThem) {
  const DemoSet demos = synth_set(2, 0, 6);
  TrainOptions o = quick_options();
  o.cut = CutMode::clusters;
  o.clusters = 5;
  EXPECT_EQ(error_of(demos, o), "--clusters 5: must be between 1 and the 4 demonstrations given");
  o = quick_options();
  o.selection.fixed_gaussians = config::kMaxGaussians + 1;
  EXPECT_NE(error_of(demos, o).find("--gaussians 17: must be between 1 and 16"), std::string::npos);
  o = quick_options();
  o.samples = 5;
  EXPECT_EQ(error_of(demos, o), "--samples 5: at least 10 samples per demonstration");
  o = quick_options();
  o.cut = CutMode::distance;
  o.cut_distance_m = -1;
  EXPECT_NE(error_of(demos, o).find("--cut-distance"), std::string::npos);
  o = quick_options();
  o.min_demos = 3;
  EXPECT_NE(error_of(demos, o).find("no cluster has at least 3 demonstrations"), std::string::npos);
}

TEST(Trainer, ReportsABadFitOnTheHost) {
  // Two identical straight, noise-free demonstrations and no regularisation: the
  // covariances are singular, which the host reports instead of the firmware.
  DemoSet set;
  for (int d = 0; d < 2; ++d) {
    Demonstration demo;
    demo.name = "line_" + std::to_string(d);
    for (int i = 0; i < 50; ++i) {
      demo.time_s.push_back(0.02 * i);
      demo.position_m.emplace_back(0.3 + 0.006 * i, 0.0, 0.4);
    }
    set.demos.push_back(demo);
  }
  TrainOptions o = quick_options();
  o.selection.em.regularisation.setZero();
  o.selection.em.relative_regularisation = 0;
  o.selection.max_gaussians = 3;
  const std::string err = error_of(set, o);
  EXPECT_EQ(err.rfind("cluster 1 (guide 'line', 2 demonstrations): no usable number of Gaussians; E=1: ", 0), 0u) << err;
  EXPECT_NE(err.find("positive definite"), std::string::npos) << err;
}

TEST(Trainer, GuideNamesComeFromTheMembersCommonStem) {
  EXPECT_EQ(guide_name({"lower_shelf_03", "lower_shelf_10"}, 1), "lower_shelf");
  EXPECT_EQ(guide_name({"all[upper-1]", "all[upper-2]"}, 2), "upper");
  EXPECT_EQ(guide_name({"a1", "b2"}, 3), "guide 3");
  EXPECT_EQ(guide_name({"only_one_7"}, 4), "only_one_7");
}

// ---- `pvg train` end to end ----

int run(const std::string& args, const test::TempDir& dir) {
  const std::string cmd = std::string(PVG_CLI) + " " + args + " > '" + dir.file("stdout.txt") + "' 2> '" +
                          dir.file("stderr.txt") + "'";
  const int status = std::system(cmd.c_str());
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

TEST(PvgTrain, WritesTheGuideSetAndTheReport) {
  test::TempDir dir;
  const std::string out = dir.file("guides.json");
  ASSERT_EQ(run("train '" + kBundled + "' -o '" + out + "' --gaussians 6 --restarts 1 --seed 3", dir), 0)
      << test::read_text(dir.file("stderr.txt"));
  GuideSet set;
  ASSERT_EQ(read_guide_set(out, set), "");
  EXPECT_EQ(set.guides.size(), 2u);
  const auto report = nlohmann::json::parse(test::read_text(dir.file("guides.report.json")));
  EXPECT_EQ(report["format"], "pvg-training-report");
  EXPECT_EQ(report["settings"]["seed"], 3);
  EXPECT_EQ(report["clustering"]["clusters"].size(), 2u);
  EXPECT_EQ(report["guides"][0]["gaussians"], 6);
  EXPECT_EQ(report["guides"][0]["selection"], "fixed");
  EXPECT_EQ(report["guides"][1]["residuals"].size(), 8u);
  const std::string stdout_text = test::read_text(dir.file("stdout.txt"));
  EXPECT_NE(stdout_text.find("guide 1 'lower_shelf': 8 demos, 6 Gaussians (fixed)"), std::string::npos) << stdout_text;
  EXPECT_EQ(stdout_text.find('\r'), std::string::npos);  // no progress bar into a file
}

// The cap warning on stderr, the criterion plot as a PNG.
TEST(PvgTrain, WarnsOnStderrAtTheCapAndDrawsTheCriterionCurve) {
  test::TempDir dir;
  const std::string out = dir.file("guides.json");
  ASSERT_EQ(run("train '" + kBundled + "' -o '" + out + "' --select bic --max-gaussians 3 --restarts 1 --plot '" + dir.file("curve.png") + "'",
                dir),
            0)
      << test::read_text(dir.file("stderr.txt"));
  const std::string err = test::read_text(dir.file("stderr.txt"));
  EXPECT_NE(err.find("pvg train: warning: guide 2 'upper_shelf': BIC chose 3 Gaussians, the top of the range searched (1..3)"),
            std::string::npos)
      << err;
  EXPECT_NE(err.find("the cap is 3 (--max-gaussians): raise it"), std::string::npos) << err;
  const std::string png = test::read_text(dir.file("curve.png"));
  ASSERT_GT(png.size(), 8u);
  EXPECT_EQ(png.substr(1, 3), "PNG");
  const auto report = nlohmann::json::parse(test::read_text(dir.file("guides.report.json")));
  EXPECT_EQ(report["guides"][1]["selection"], "bic");
  EXPECT_FALSE(report["warnings"].empty());
  EXPECT_TRUE(report["guides"][1]["criterion_curve"][0]["cv_log_likelihood_per_point"].is_number());
}

TEST(PvgTrain, RefusesAnUnknownOutputKindBeforeTraining) {
  test::TempDir dir;
  EXPECT_EQ(run("train '" + kBundled + "' -o '" + dir.file("guides.json") + "' -o '" + dir.file("guides.txt") + "'", dir),
            1);
  EXPECT_NE(test::read_text(dir.file("stderr.txt")).find("unknown output kind '.txt'; this build writes .json"),
            std::string::npos)
      << test::read_text(dir.file("stderr.txt"));
  EXPECT_FALSE(std::filesystem::exists(dir.file("guides.json")));
  EXPECT_FALSE(std::filesystem::exists(dir.file("guides.report.json")));
}

// -o guides.img: the same guides as the JSON, in an image the firmware's validator accepts,
// reproducible byte for byte when the creation time and sequence are pinned.
TEST(PvgTrain, WritesAFlashImageTheFirmwareAccepts) {
  test::TempDir dir;
  const std::string args = "train '" + kBundled + "' --gaussians 4 --restarts 1 --seed 5 --no-progress" +
                           " --created 1700000000 --sequence 9 -o '" + dir.file("guides.json") + "' -o '";
  ASSERT_EQ(run(args + dir.file("a.img") + "'", dir), 0) << test::read_text(dir.file("stderr.txt"));
  ASSERT_EQ(run(args + dir.file("b.img") + "'", dir), 0) << test::read_text(dir.file("stderr.txt"));
  const std::string a = test::read_text(dir.file("a.img"));
  EXPECT_EQ(a, test::read_text(dir.file("b.img")));
  const std::vector<std::uint8_t> bytes(a.begin(), a.end());
  const ImageReport report = inspect_image(bytes);
  ASSERT_TRUE(report.ok()) << report_text(report, "a.img");
  EXPECT_EQ(report.header.sequence, 9u);
  GuideSet set;
  ASSERT_EQ(read_guide_set(dir.file("guides.json"), set), "");
  ASSERT_EQ(report.guides.size(), set.guides.size());
  for (std::size_t g = 0; g < set.guides.size(); ++g) {
    EXPECT_EQ(report.guides[g].name, set.guides[g].name);
    EXPECT_EQ(report.guides[g].gaussians, 4);
  }
  EXPECT_EQ(report.chain_head.dof, 7);
}

TEST(PvgTrain, ImageContentTheWriterRefusesWritesNothing) {
  test::TempDir dir;
  {
    std::ofstream params(dir.file("params.json"));
    params << R"({"format": "pvg-controller-params", "force_cap_n": 1000})";
  }
  EXPECT_EQ(run("train '" + kBundled + "' --gaussians 2 --restarts 1 --params '" + dir.file("params.json") + "' -o '" +
                    dir.file("guides.json") + "' -o '" + dir.file("guides.img") + "'",
                dir),
            1);
  const std::string err = test::read_text(dir.file("stderr.txt"));
  EXPECT_NE(err.find("guides.img"), std::string::npos) << err;
  EXPECT_NE(err.find("force_cap_n"), std::string::npos) << err;
  EXPECT_NE(err.find("nothing written"), std::string::npos) << err;
  EXPECT_FALSE(std::filesystem::exists(dir.file("guides.json")));
  EXPECT_FALSE(std::filesystem::exists(dir.file("guides.img")));
  EXPECT_FALSE(std::filesystem::exists(dir.file("guides.report.json")));
}

TEST(PvgDemosSynth, WritesAFolderThatTrainsAndRefusesToMixSets) {
  test::TempDir dir;
  ASSERT_EQ(run("demos synth -o '" + dir.file("demos") + "' --per-task 3 --seed 8", dir), 0);
  const DemoSet set = read_demonstrations({dir.file("demos")});
  EXPECT_EQ(set.demos.size(), 6u);
  EXPECT_EQ(run("demos synth -o '" + dir.file("demos") + "' --per-task 3 --seed 9", dir), 1);
  EXPECT_NE(test::read_text(dir.file("stderr.txt")).find("already holds"), std::string::npos);
  ASSERT_EQ(run("demos synth -o '" + dir.file("one.csv") + "' --per-task 3 --single-file", dir), 0);
  EXPECT_EQ(read_demonstrations({dir.file("one.csv")}).demos.size(), 6u);
}

}  // namespace
}  // namespace pvg::host::train
