#include "pvg/host/paper_experiment.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <random>
#include <sstream>
#include <stdexcept>

#include <Eigen/Eigenvalues>

#include "pvg/gmr/evaluate.hpp"
#include "pvg/guide/params.hpp"
#include "pvg/host/atomic_write.hpp"
#include "pvg/host/gmm.hpp"
#include "pvg/host/guide_set.hpp"
#include "pvg/host/image_writer.hpp"
#include "pvg/host/params_json.hpp"
#include "pvg/host/paper_plots.hpp"
#include "pvg/host/lockstep_session.hpp"
#include "pvg/host/sim_session.hpp"
#include "pvg/host/train/csv_reader.hpp"
#include "pvg/host/train/demo_recorder.hpp"
#include "pvg/host/train/record_feed.hpp"
#include "pvg/host/train/trainer.hpp"

namespace pvg::host {
namespace {

struct Stat {
  double mean = 0, sd = 0;
};

Stat stat(const std::vector<double>& v) {
  Stat s;
  if (v.empty()) return s;
  for (double x : v) s.mean += x / static_cast<double>(v.size());
  if (v.size() > 1) {
    for (double x : v) s.sd += (x - s.mean) * (x - s.mean) / static_cast<double>(v.size() - 1);
    s.sd = std::sqrt(s.sd);
  }
  return s;
}

// Welch's t of b − a (0 when both are constant).
double welch_t(const std::vector<double>& a, const std::vector<double>& b) {
  const Stat sa = stat(a), sb = stat(b);
  const double se = std::sqrt(sa.sd * sa.sd / static_cast<double>(a.size()) + sb.sd * sb.sd / static_cast<double>(b.size()));
  return se > 0 ? (sb.mean - sa.mean) / se : 0.0;
}

// printf-style with %f conversions only: every argument is passed as a double.
template <typename... A>
std::string fmt(const char* f, A... a) {
  char buf[512];
  std::snprintf(buf, sizeof buf, f, static_cast<double>(a)...);
  return buf;
}

// The simulation's CSV log (sim_session.cpp writes it) read back: the header's column
// names and every row as numbers.
struct SimLog {
  std::vector<std::string> names;
  std::vector<std::vector<double>> rows;

  explicit SimLog(const std::string& csv) {
    std::istringstream in(csv);
    std::string line;
    std::getline(in, line);
    std::istringstream h(line);
    for (std::string c; std::getline(h, c, ',');) names.push_back(c);
    while (std::getline(in, line)) {
      std::vector<double>& v = rows.emplace_back();
      std::istringstream row(line);
      for (std::string c; std::getline(row, c, ',');) v.push_back(std::atof(c.c_str()));
    }
  }
  // Index of a column; -1 when the log has none of that name.
  int column(const std::string& name) const {
    for (std::size_t i = 0; i < names.size(); ++i) {
      if (names[i] == name) return static_cast<int>(i);
    }
    return -1;
  }
};

class Experiment {
 public:
  explicit Experiment(const PaperOptions& o) : o_(o) {
    if (std::string e = read_guide_set(o.guides_path, set_); !e.empty()) throw std::runtime_error(e);
    if (set_.guides.size() != 2) {
      throw std::runtime_error(o.guides_path + ": the experiment needs two guides (lower, upper shelf), found " +
                               std::to_string(set_.guides.size()));
    }
    std::filesystem::create_directories(o.out_dir);
  }

  void run() {
    write_guides_and_demos();
    switching();
    escape();
    use_case();
    fig10();
    md_ += "\n## Reproduce\n\n    pvg experiment paper --guides " + o_.guides_path + " --demos " + o_.demos_path +
           " --out " + o_.out_dir + " --episodes " + std::to_string(o_.episodes) + " --seed " + std::to_string(o_.seed) + "\n";
    save("report.md", header() + md_);
    if (o_.plots) {
      const std::string e = write_paper_plots(o_.out_dir, o_.use_case_block);
      if (!e.empty()) throw std::runtime_error(e);
    }
  }

 private:
  std::string path(const std::string& name) const { return (std::filesystem::path(o_.out_dir) / name).string(); }
  void save(const std::string& name, const std::string& text) const {
    if (std::string e = write_file_atomically(path(name), text); !e.empty()) throw std::runtime_error(e);
  }

  std::vector<std::uint8_t> image(const GuideSet& set, GuideMode mode, std::uint32_t sequence = 1) const {
    PackOptions p;
    p.sequence = sequence;
    p.created_unix_s = 1'700'000'000;
    if (!o_.params_path.empty()) {
      if (std::string e = read_params_json(o_.params_path, p.params); !e.empty()) throw std::runtime_error(e);
    }
    p.params.default_mode = mode;
    std::vector<std::uint8_t> img;
    if (std::string e = build_image(set, RobotSource{o_.urdf_path}, p, img); !e.empty()) throw std::runtime_error(e);
    return img;
  }
  GuideSet only(int n) const {
    GuideSet s;
    s.guides = {set_.guides[static_cast<std::size_t>(n)]};
    return s;
  }
  SimConfig config(const GuideSet& set, GuideMode mode) const {
    SimConfig c;
    c.urdf_path = o_.urdf_path;
    c.image = image(set, mode);
    c.mode = mode;
    return c;
  }
  EpisodeResult run(const SimConfig& c, const EpisodeSpec& e, const std::string& csv_name, std::string* csv_out = nullptr) {
    std::string csv;
    EpisodeLogs logs;
    if (!csv_name.empty() || csv_out) logs.csv = &csv;
    EpisodeResult r = run_episode(c, e, logs);
    sim_s_ += r.sim_time_s;
    wall_s_ += r.wall_time_s;
    ++episodes_;
    if (!csv_name.empty()) save(csv_name, csv);
    if (csv_out) *csv_out = std::move(csv);
    return r;
  }

  // One episode of the running session, by `person`, in `mode`.
  EpisodeResult run(LockstepSession& session, const PersonParams& person, GuideMode mode, const EpisodeSpec& e,
                    std::string* csv_out) {
    std::string csv;
    EpisodeLogs logs;
    logs.csv = &csv;
    session.set_person(person);
    EpisodeResult r = session.run_episode(e, logs, mode);
    sim_s_ += r.sim_time_s;
    wall_s_ += r.wall_time_s;
    ++episodes_;
    *csv_out = std::move(csv);
    return r;
  }

  std::string header() const {
    return "# Section VI of the paper, in simulation\n\n"
           "The firmware app (float core) booted from flash images packed from `" + o_.guides_path +
           "`, on the host target: simulated CAN FD bus, seven simulated CiA 402 drives, the MuJoCo arm in front of "
           "the cupboard, and a simulated person (impedance towards an intended minimum-jerk path, with seeded "
           "drift, tremor and timing variation, force bounded at 40 N). " +
           std::to_string(episodes_) + " episodes, " + fmt("%.1f s simulated in %.1f s (real-time factor %.1f).\n", sim_s_, wall_s_, sim_s_ / wall_s_) +
           "\nPlots (PNG) and the CSV logs behind them are in this folder; `docs/simulation.md` explains the setup.\n";
  }

  // Fig. 6: the guides (GMR mean and ±σ of Σ_vm + the default floor, in the xz-plane, and
  // each Gaussian's 2σ ellipse) over the demonstrations coloured by cluster.
  void write_guides_and_demos() {
    std::string g = "# guide s x y z sd_x sd_z\n";
    for (std::size_t n = 0; n < set_.guides.size(); ++n) {
      CoreGmr m;
      if (std::string e = precompute_gmr(set_.guides[n].gmm, m); !e.empty()) throw std::runtime_error(e);
      for (int i = 0; i <= 200; ++i) {
        const double s = i / 200.0;
        const auto r = evaluate_gmr(m, s, ControllerParams<double>{}.cov_floor_m2);  // as the controller sees it
        g += std::to_string(n) + fmt(" %.4f %.6f %.6f", s, r.mean.x(), r.mean.y()) +
             fmt(" %.6f %.6f %.6f\n", r.mean.z(), std::sqrt(std::max(0.0, r.cov(0, 0))), std::sqrt(std::max(0.0, r.cov(2, 2))));
      }
      g += "\n\n";
    }
    save("guides.dat", g);
    // Each Gaussian's 2σ ellipse in the xz-plane (its x, z marginal), one block per guide.
    std::string el = "# x z (one block per Gaussian, an index per guide)\n";
    for (std::size_t n = 0; n < set_.guides.size(); ++n) {
      for (const Gaussian4& c : set_.guides[n].gmm.components) {
        Eigen::Matrix2d m;
        m << c.covariance(1, 1), c.covariance(1, 3), c.covariance(3, 1), c.covariance(3, 3);
        const Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> eig(m);
        for (int i = 0; i <= 60; ++i) {
          const double a = 2 * 3.141592653589793 * i / 60.0;
          const Eigen::Vector2d p = eig.eigenvectors() * Eigen::Vector2d(2 * std::sqrt(std::max(0.0, eig.eigenvalues()(0))) * std::cos(a),
                                                                          2 * std::sqrt(std::max(0.0, eig.eigenvalues()(1))) * std::sin(a));
          el += fmt("%.6f %.6f\n", c.mean(1) + p(0), c.mean(3) + p(1));
        }
        el += "\n";
      }
      el += "\n";
    }
    save("ellipses.dat", el);
    // The demonstrations, one index per guide (each with the guide whose mean it is
    // nearest, i.e. its cluster), one block per demonstration.
    std::vector<std::vector<Vec3<double>>> paths;
    for (std::size_t n = 0; n < set_.guides.size(); ++n) paths.push_back(mean_path(n));
    std::vector<std::string> per_guide(set_.guides.size());
    if (!o_.demos_path.empty()) {
      const train::DemoSet demos = train::read_demonstrations({o_.demos_path});
      for (const auto& demo : demos.demos) {
        std::size_t best = 0;
        double best_d = 1e300;
        for (std::size_t n = 0; n < paths.size(); ++n) {
          double sum = 0;
          for (const auto& p : demo.position_m) sum += distance_to(paths[n], p);
          if (sum < best_d) {
            best_d = sum;
            best = n;
          }
        }
        for (const auto& p : demo.position_m) per_guide[best] += fmt("%.6f %.6f %.6f\n", p.x(), p.y(), p.z());
        per_guide[best] += "\n";
      }
    }
    std::string d = "# x y z (an index per guide's cluster, one block per demonstration)\n";
    for (const std::string& block : per_guide) d += (block.empty() ? std::string("\n") : block) + "\n";
    save("demos.dat", d);
  }

  // VI-A (Fig. 7): towards the upper shelf, then the lower one, early / midway / late.
  void switching() {
    std::printf("VI-A switching (hard, both guides)\n");
    md_ += "\n## VI-A Switching between guides (Fig. 7)\n\nHard mode, both guides. The person heads for the upper "
           "shelf and changes to the lower one at a fraction of the motion. Weights: guide 1 lower, guide 2 upper.\n\n"
           "| switch at [% of motion] | reached the lower shelf | weight lower at 25 % / end [–] | max weight upper [–] | mean error to the new path [cm] |\n|---|---|---|---|---|\n";
    const SimConfig c = config(set_, GuideMode::hard);
    // An illustration needs a person who, not switching, does reach the upper shelf: the
    // first such seed (hard mode can capture a drifting person in the other guide; VI-D
    // counts how often).
    std::uint64_t seed = o_.seed * 1000 + 11;
    for (int tries = 0; tries < 20; ++tries, ++seed) {
      EpisodeSpec e;
      e.task = 1;
      e.seed = seed;
      const EpisodeResult r = run(c, e, "fig7_none.csv");
      if (r.completed) {
        md_ += fmt("| no switch (seed %.0f) | no: it reached the upper shelf ", static_cast<double>(seed)) +
               fmt("| – / %.2f | %.2f | %.2f (to its own path) |\n", r.final_weight[0], r.max_weight[1], 100 * r.mean_error_m);
        break;
      }
    }
    const double when[3] = {0.1, 0.5, 0.8};
    const char* names[3] = {"early", "midway", "late"};
    for (int k = 0; k < 3; ++k) {
      EpisodeSpec e;
      e.behaviour = Behaviour::change_intention;
      e.task = 1;
      e.other_task = 0;
      e.switch_fraction = when[k];
      e.seed = seed;
      std::string csv;
      const EpisodeResult r = run(c, e, std::string("fig7_") + names[k] + ".csv", &csv);
      md_ += fmt("| %.0f %% ", 100 * when[k]) + "| " + (r.completed ? "yes" : "no") +
             fmt(" | %.2f / %.2f | %.2f | %.2f |\n", weight_at(csv, 0, r.motion_start_s + 0.25 * (r.arrival_s > 0 ? r.arrival_s - r.motion_start_s : 3.0)),
                 r.final_weight[0], r.max_weight[1], 100 * r.mean_error_m);
      std::printf("  %s: reached lower %s, final weights %.2f %.2f\n", names[k], r.completed ? "yes" : "no", r.final_weight[0], r.final_weight[1]);
    }
  }

  static double weight_at(const std::string& csv, int guide, double t) {
    std::istringstream in(csv);
    std::string line;
    std::getline(in, line);
    int col_t = 1, col_w = -1, i = 0;
    std::istringstream h(line);
    for (std::string name; std::getline(h, name, ','); ++i) {
      if (name == "w" + std::to_string(guide)) col_w = i;
    }
    while (std::getline(in, line)) {
      std::vector<double> v;
      std::istringstream r(line);
      for (std::string cell; std::getline(r, cell, ',');) v.push_back(std::atof(cell.c_str()));
      if (col_w >= 0 && v.size() > static_cast<std::size_t>(col_w) && v[static_cast<std::size_t>(col_t)] >= t) {
        return v[static_cast<std::size_t>(col_w)];
      }
    }
    return 0;
  }

  // VI-B (Fig. 8): only the lower guide; the person pushes 20 cm up, off it.
  void escape() {
    std::printf("VI-B escape (lower guide only)\n");
    md_ += "\n## VI-B Escaping a guide (Fig. 8)\n\nOnly the lower-shelf guide is active. At 35 % of the motion the "
           "person pushes 20 cm up, off the guide (force bounded at 40 N).\n\n"
           "| guide | max distance from the guide [cm] | at the end [cm] | weight at the end [–] | max force [N] | force at the end [N] |\n|---|---|---|---|---|---|\n";
    const struct {
      const char* name;
      GuideMode mode;
    } kinds[2] = {{"standard (hard)", GuideMode::hard}, {"soft", GuideMode::soft}};
    for (int k = 0; k < 2; ++k) {
      EpisodeSpec e;
      e.behaviour = Behaviour::push_away;
      e.task = 0;
      e.switch_fraction = 0.35;
      e.push_offset_m = {0.0, 0.0, 0.20};
      e.timeout_s = 5.0;
      e.seed = o_.seed * 1000 + 21;
      std::string csv;
      const EpisodeResult r = run(config(only(0), kinds[k].mode), e, std::string("fig8_") + (k == 0 ? "hard" : "soft") + ".csv", &csv);
      const double end_force = last_force(csv);
      md_ += std::string("| ") + kinds[k].name + fmt(" | %.1f | %.1f | %.3f", 100 * r.max_guide_distance_m, 100 * r.final_guide_distance_m, r.final_weight[0]) +
             fmt(" | %.1f | %.1f |\n", r.max_guide_force_n, end_force);
      std::printf("  %s: distance at end %.1f cm, weight %.3f, force at end %.1f N\n", kinds[k].name, 100 * r.final_guide_distance_m,
                  r.final_weight[0], end_force);
    }
  }

  static double last_force(const std::string& csv) {
    const SimLog log(csv);
    if (log.rows.empty()) return 0;
    const std::vector<double>& last = log.rows.back();
    double f2 = 0;
    for (const char* axis : {"fx", "fy", "fz"}) {
      const int c = log.column(axis);
      if (c >= 0 && static_cast<std::size_t>(c) < last.size()) f2 += std::pow(last[static_cast<std::size_t>(c)], 2);
    }
    return std::sqrt(f2);
  }

  // The tool path of a run, from the start of the motion to arrival, as a demonstration.
  // Guide n's mean path, sampled along its phase.
  std::vector<Vec3<double>> mean_path(std::size_t n) const {
    CoreGmr m;
    if (std::string e = precompute_gmr(set_.guides[n].gmm, m); !e.empty()) throw std::runtime_error(e);
    std::vector<Vec3<double>> path;
    for (int i = 0; i <= 400; ++i) path.push_back(evaluate_gmr(m, i / 400.0, 0.0).mean);
    return path;
  }
  static double distance_to(const std::vector<Vec3<double>>& path, const Vec3<double>& p) {
    double best = 1e300;
    for (std::size_t i = 0; i + 1 < path.size(); ++i) {
      const Vec3<double> ab = path[i + 1] - path[i];
      const double len2 = ab.squaredNorm();
      const double u = len2 > 0 ? std::clamp((p - path[i]).dot(ab) / len2, 0.0, 1.0) : 0.0;
      best = std::min(best, (path[i] + u * ab - p).squaredNorm());
    }
    return std::sqrt(best);
  }

  // A.1: guide 1's smallest weight over the middle 80 % of the motion (motion start to
  // arrival, or to the timeout).
  static double middle_min_weight(const SimLog& log, const EpisodeResult& r) {
    const int cw = log.column("w0");
    const double end = r.arrival_s > 0 ? r.arrival_s : r.motion_start_s + 8.0;
    const double a = r.motion_start_s + 0.1 * (end - r.motion_start_s), b = r.motion_start_s + 0.9 * (end - r.motion_start_s);
    double lowest = 1.0;
    for (const auto& v : log.rows) {
      if (v[1] >= a && v[1] <= b) lowest = std::min(lowest, v[static_cast<std::size_t>(cw)]);
    }
    return lowest;
  }
  // A.2: when the person's aim leaves guide 1 (farther than kLeaveM from its mean path),
  // how long until every weight is below 0.05, and whether they stay there to the end.
  struct Escape {
    double leave_s = -1, latency_s = -1;
    bool stays = false;
  };
  static constexpr double kLeaveM = 0.03;
  static Escape escape_of(const SimLog& log, const std::vector<Vec3<double>>& guide) {
    const int cx = log.column("xi"), c0 = log.column("w0");
    int guides = 0;
    while (log.column("w" + std::to_string(guides)) >= 0) ++guides;
    Escape e;
    for (const auto& v : log.rows) {
      const Vec3<double> aim(v[static_cast<std::size_t>(cx)], v[static_cast<std::size_t>(cx) + 1], v[static_cast<std::size_t>(cx) + 2]);
      double w = 0;
      for (int g = 0; g < guides; ++g) w = std::max(w, v[static_cast<std::size_t>(c0 + g)]);
      if (e.leave_s < 0 && distance_to(guide, aim) > kLeaveM) e.leave_s = v[1];
      if (e.leave_s >= 0) {
        if (w < 0.05 && e.latency_s < 0) {
          e.latency_s = v[1] - e.leave_s;
          e.stays = true;
        }
        if (w >= 0.05 && e.latency_s >= 0) e.stays = false;
      }
    }
    return e;
  }

  // VI-C (Fig. 9): a new task, a new guide taught on the running robot. One app runs every
  // block (LockstepSession): the A.2 runs that escaped guide 1 are recorded from the app's
  // tool telemetry as `pvg record` does, trained into guide 2, packed with guide 1 as the
  // next sequence, uploaded over the host link and hot swapped in, as `pvg teach` does.
  // Teaching on the running app, as `pvg app` sets it (docs/teaching.md).
  static constexpr std::uint32_t kTeachTelemetryHz = 100, kTeachEscapeMs = 300;

  void use_case() {
    std::printf("VI-C on-the-fly guide\n");
    const int n = o_.use_case_block;
    const std::vector<SimUser> users = paper_users();
    std::string weights = "# episode+t t w_guide1 w_guide2 block\n";
    // `follows`: in A.1 the user relies on guide 1 (EpisodeSpec::follows_guide), the
    // acceptance's "person following guide 1"; in A.2 there is no guide for the task and the
    // user holds their own path through guide 1's field; B and C are as VI-D's users.
    struct Block {
      const char* name;
      int task;
      GuideMode mode;
      bool two, follows;
    } blocks[6] = {{"A.1", 0, GuideMode::soft, false, true}, {"A.2", 1, GuideMode::soft, false, false},
                   {"B.1", 0, GuideMode::soft, true, false},  {"B.2", 1, GuideMode::soft, true, false},
                   {"C.1", 0, GuideMode::hard, true, false},  {"C.2", 1, GuideMode::hard, true, false}};
    md_ += "\n## VI-C Typical use case: a guide made on the fly (Fig. 9)\n\nBlocks of " + std::to_string(n) +
           " episodes, the four users in turn, all on one running app. A: only guide 1 (lower shelf), soft mode; in A.2 "
           "the person does task 2 (upper shelf) by escaping guide 1. The A.2 runs are recorded from the app's tool "
           "telemetry (100 Hz, kept when the app reported an escape, as `pvg record`), trained into guide 2 (" +
           std::to_string(o_.retrain_gaussians) +
           " Gaussians, same pipeline as `pvg train`), packed with guide 1 as the next sequence, uploaded over the "
           "host link and hot swapped into the running app (as `pvg teach`). B: both guides, soft; C: both, hard. "
           "'Recognised' is when the right guide's weight first exceeds 0.9, as a fraction of the motion.\n\n"
           "| block | task | mode | completed | error to own path [cm] | error to taught mean [cm] | mean final weight g1 / g2 [–] | recognised at (mean) [fraction of motion] |\n|---|---|---|---|---|---|---|---|\n";
    SimConfig one = config(only(0), GuideMode::soft);
    one.tool_telemetry_hz = kTeachTelemetryHz;
    one.escape_hold_ms = kTeachEscapeMs;
    LockstepOptions lo;
    lo.update = true;
    LockstepSession session(one, lo);
    train::RecorderOptions ro;
    ro.start = train::RecorderOptions::Start::escape;
    ro.rest_s = 0.2;  // the person's pause at the start is short (settle_s)
    ro.count = 0;
    ro.name = "task2";
    train::DemoRecorder recorder(ro);
    train::RecordFeed feed;
    bool recording = false;
    session.on_frame([&](const hal::CanFrame& f, std::uint64_t end_ns) {
      if (recording) feed.feed(recorder, f, static_cast<double>(end_ns) * 1e-9);
    });
    const std::vector<Vec3<double>> guide1 = mean_path(0);
    std::vector<double> a1_min;
    std::vector<Escape> a2;
    std::string swap_line;
    bool swapped = false;
    int episode = 0;
    for (const Block& b : blocks) {
      if (b.two && !swapped) {
        recording = false;
        recorder.finish();
        train::DemoSet new_demos;
        new_demos.demos = recorder.demonstrations();
        if (new_demos.demos.empty()) {
          std::string notes;
          for (const std::string& note : recorder.notes()) notes += "; " + note;
          throw std::runtime_error("VI-C: no demonstration was recorded from block A.2" + notes);
        }
        train::TrainOptions t;
        t.cut = train::CutMode::clusters;
        t.clusters = 1;
        t.selection.fixed_gaussians = o_.retrain_gaussians;
        t.seed = o_.seed;
        train::TrainResult tr = train::train_guides(new_demos, t);
        GuideSet two;
        two.guides = {set_.guides[0], tr.guides.guides.at(0)};
        two.guides[1].id = set_.guides[0].id + 1;
        two.guides[1].name = "task 2 (trained on the fly)";
        if (std::string e = write_guide_set(path("use_case_guides.json"), two); !e.empty()) throw std::runtime_error(e);
        const SwapReport r = session.upload_and_swap(image(two, GuideMode::soft, 2));
        swapped = true;
        swap_line = fmt("- **Taught on the robot:** %.0f demonstrations recorded during A.2 (%.0f escapes reported), "
                        "guide 2 trained and packed with guide 1 as sequence 2 (%.0f B), uploaded and hot swapped in: "
                        "%.3f s from the upload's begin to the app's commit, %.3f s to %.0f guides running, ",
                        new_demos.demos.size(), recorder.escapes(), r.bytes, r.upload_s, r.to_swap_s, r.guides) +
                    fmt("over %.0f control cycles with %.0f overruns and %.0f cycles of missing feedback.\n", r.cycles,
                        r.overruns, r.feedback_missing);
        std::printf("  guide 2 trained from %zu recorded runs of block A.2, uploaded and swapped in %.3f s (%u overruns)\n",
                    new_demos.demos.size(), r.to_swap_s, r.overruns);
      }
      recording = std::string(b.name) == "A.2";
      std::vector<double> err, taught, rec, w1, w2;
      int done = 0;
      for (int k = 0; k < n; ++k, ++episode) {
        const SimUser& user = users[static_cast<std::size_t>(k) % users.size()];
        EpisodeSpec e;
        e.task = b.task;
        e.follows_guide = b.follows;
        e.seed = user.seed + o_.seed * 1000 + 300 + static_cast<std::uint64_t>(episode);
        std::string csv;
        const EpisodeResult r = run(session, user.params, b.mode, e, &csv);
        const SimLog log(csv);
        done += r.completed ? 1 : 0;
        err.push_back(r.mean_error_m);
        taught.push_back(r.mean_taught_error_m);
        w1.push_back(r.final_weight[0]);
        w2.push_back(r.final_weight.size() > 1 ? r.final_weight[1] : 0.0);
        const std::size_t right = b.task == 0 ? 0 : 1;
        if (right < r.dominant_from.size() && r.dominant_from[right] >= 0) rec.push_back(r.dominant_from[right]);
        if (std::string(b.name) == "A.1") {
          a1_min.push_back(middle_min_weight(log, r));
          if (std::getenv("PVG_DEBUG_A1")) save("a1_" + std::to_string(k) + ".csv", csv);
        }
        if (std::string(b.name) == "A.2") a2.push_back(escape_of(log, guide1));
        append_weights(weights, csv, episode, r, b.name);
      }
      const Stat e = stat(err), et = stat(taught), a = stat(w1), bb = stat(w2), rr = stat(rec);
      md_ += std::string("| ") + b.name + " | " + std::to_string(b.task + 1) + " | " + to_string(b.mode) + " | " +
             std::to_string(done) + "/" + std::to_string(n) + fmt(" | %.2f | ", 100 * e.mean) +
             (!b.two && b.task != 0 ? std::string("– (no guide yet)") : fmt("%.2f", 100 * et.mean)) + fmt(" | %.2f / %.2f | ", a.mean, bb.mean) +
             (rec.empty() ? std::string("never") : fmt("%.2f", rr.mean) + " (" + std::to_string(rec.size()) + "/" + std::to_string(n) + ")") +
             " |\n";
      std::printf("  %s: completed %d/%d, final weights %.2f / %.2f\n", b.name, done, n, a.mean, bb.mean);
    }
    // The acceptance figures of the soft guide (docs/simulation.md, "Acceptance").
    int a1_pass = 0;
    std::string a1_list;
    for (const double w : a1_min) {
      a1_pass += w >= 0.8 ? 1 : 0;
      a1_list += fmt(" %.2f", w);
    }
    int a2_pass = 0;
    std::string a2_list;
    for (const Escape& x : a2) {
      const bool ok = x.latency_s >= 0 && x.latency_s <= 0.5;
      a2_pass += ok ? 1 : 0;
      a2_list += x.latency_s < 0 ? std::string(" never") : fmt(" %.2f", x.latency_s) + (x.stays ? "" : "*");
    }
    md_ += fmt("\n- **A.1** (soft, only guide 1, task 1): guide 1's smallest weight over the middle 80 %% of the motion "
               "≥ 0.8 in %.0f", a1_pass) + " of " + std::to_string(a1_min.size()) + " episodes (bar: 9 of 10); per episode:" + a1_list + ".\n";
    md_ += fmt("- **A.2** (soft, only guide 1, task 2): every weight below 0.05 within 0.5 s of the person's aim leaving "
               "guide 1 (farther than %.0f cm from its mean) in %.0f", 100 * kLeaveM, a2_pass) + " of " + std::to_string(a2.size()) +
           " episodes; seconds from leaving to below 0.05 (* rose above it again later):" + a2_list + ".\n";
    md_ += swap_line;
    std::printf("  A.1: %d/%zu episodes keep weight >= 0.8 over the middle 80 %%; A.2: %d/%zu drop below 0.05 within 0.5 s\n",
                a1_pass, a1_min.size(), a2_pass, a2.size());
    save("fig9_weights.dat", weights);
  }

  static void append_weights(std::string& out, const std::string& csv, int episode, const EpisodeResult& r, const char* block) {
    const SimLog log(csv);
    const int c0 = log.column("w0"), c1 = log.column("w1");
    const double span = (r.arrival_s > 0 ? r.arrival_s : r.motion_start_s + 8.0) - r.motion_start_s;
    for (std::size_t row = 0; row < log.rows.size(); row += 20) {  // 50 Hz is plenty for the plot
      const std::vector<double>& v = log.rows[row];
      const double t = (v[1] - r.motion_start_s) / span;
      if (t < 0 || t > 1) continue;
      out += fmt("%.4f %.4f %.4f %.4f", episode + t, t, c0 >= 0 ? v[static_cast<std::size_t>(c0)] : 0.0,
                 c1 >= 0 ? v[static_cast<std::size_t>(c1)] : 0.0) +
             " " + block + "\n";
    }
    out += "\n";
  }

  // VI-D (Fig. 10): the four users, each doing both tasks in every mode, in an order of
  // its own (shuffled with the user's seed, as the paper randomised it against training
  // effects); each episode's draws come from the user's seed and its place in that order.
  void fig10() {
    const std::vector<SimUser> users = paper_users();
    const GuideMode modes[3] = {GuideMode::zero, GuideMode::soft, GuideMode::hard};
    const char* names[3] = {"zero (gravity compensation)", "soft (both guides)", "hard (both guides)"};
    std::printf("VI-D assistance modes: %zu users x 2 tasks x 3 modes x %d episodes\n", users.size(), o_.episodes);
    SimConfig configs[3] = {config(set_, GuideMode::zero), config(set_, GuideMode::soft), config(set_, GuideMode::hard)};
    struct Cell {
      std::vector<double> time, err, taught, coll;
      int done = 0;
    };
    Cell cells[4][2][3];  // user, task, mode
    Cell pooled[2][3];
    std::string rows = "user,order,task,mode,seed,completed,execution_time_s,error_own_path_cm,error_taught_mean_cm,collided\n";
    for (std::size_t u = 0; u < users.size() && u < 4; ++u) {
      const SimUser& user = users[u];
      struct Run {
        int task, mode, k;
      };
      std::vector<Run> order;
      for (int task = 0; task < 2; ++task)
        for (int m = 0; m < 3; ++m)
          for (int k = 0; k < o_.episodes; ++k) order.push_back({task, m, k});
      std::mt19937_64 shuffle(user.seed ^ (o_.seed * 0x9e3779b97f4a7c15ULL));
      for (std::size_t i = order.size(); i > 1; --i) std::swap(order[i - 1], order[static_cast<std::size_t>(shuffle() % i)]);
      for (std::size_t i = 0; i < order.size(); ++i) {
        const Run& run_at = order[i];
        SimConfig& c = configs[run_at.mode];
        c.person = user.params;
        EpisodeSpec e;
        e.task = run_at.task;
        e.seed = user.seed + o_.seed * 100000 + 5000 + i;
        const EpisodeResult r = run(c, e, "");
        for (Cell* cell : {&cells[u][run_at.task][run_at.mode], &pooled[run_at.task][run_at.mode]}) {
          cell->time.push_back(r.execution_time_s);
          cell->err.push_back(100 * r.mean_error_m);
          cell->taught.push_back(100 * r.mean_taught_error_m);
          cell->coll.push_back(r.collided ? 100.0 : 0.0);
          cell->done += r.completed ? 1 : 0;
        }
        rows += user.name + "," + std::to_string(i) + "," + std::to_string(run_at.task + 1) + "," + to_string(modes[run_at.mode]) + "," +
                std::to_string(e.seed) + "," + (r.completed ? "1" : "0") +
                fmt(",%.3f,%.3f,%.3f,", r.execution_time_s, 100 * r.mean_error_m, 100 * r.mean_taught_error_m) + (r.collided ? "1" : "0") + "\n";
      }
      std::printf("  %s done (%zu episodes)\n", user.name.c_str(), order.size());
    }
    md_ += "\n## VI-D Safety and efficiency (Fig. 10)\n\nFour simulated users (docs/simulation.md, \"Users\": their own "
           "stiffness, damping, speed, drift, reaction time and way of doing the task, none of it from the demonstrations), "
           "each doing " + std::to_string(o_.episodes) + " episodes per task and mode in an order shuffled per user. "
           "Mean ± standard deviation. Error to own path: the tool's distance from the path that user meant; to the "
           "taught mean: from the guide of the task. Collision: any contact of the arm or the object with the cupboard "
           "other than putting the object down. Execution time: motion start until the tool is within 2 cm of the goal "
           "and slower than 5 cm/s (timeout 8 s counts as 8 s); the users speed up when the tool follows their aim and "
           "slow down when it does not (docs/simulation.md), so it answers the guidance. Paper (4 users, zero / one guide "
           "/ multiple hard guides): position error 3.0 → 2.0 / 2.0 cm (task 1) and 5.2 → 2.5 / 2.7 cm (task 2); "
           "collisions → 0 with guides; time 2.7 → 1.7 / 2.3 s and 3.3 → 2.3 / 2.1 s.\n\n"
           "| user | task | mode | execution time [s] | error to own path [cm] | error to taught mean [cm] | collisions [%] | completed [episodes] |\n"
           "|---|---|---|---|---|---|---|---|\n";
    std::string bars = "# task mode time_mean time_sd err_mean err_sd collision_pct taught_mean taught_sd\n";
    const auto row = [&](const std::string& who, int task, int m, const Cell& c) {
      const Stat t = stat(c.time), er = stat(c.err), ta = stat(c.taught), co = stat(c.coll);
      md_ += "| " + who + " | " + std::to_string(task + 1) + " | " + names[m] +
             fmt(" | %.2f ± %.2f | %.2f ± %.2f | %.2f ± %.2f | %.0f | ", t.mean, t.sd, er.mean, er.sd, ta.mean, ta.sd, co.mean) +
             std::to_string(c.done) + "/" + std::to_string(c.time.size()) + " |\n";
    };
    for (std::size_t u = 0; u < users.size() && u < 4; ++u)
      for (int task = 0; task < 2; ++task)
        for (int m = 0; m < 3; ++m) row(users[u].name, task, m, cells[u][task][m]);
    std::string notes;
    for (int task = 0; task < 2; ++task) {
      for (int m = 0; m < 3; ++m) {
        row("all", task, m, pooled[task][m]);
        const Cell& c = pooled[task][m];
        const Stat t = stat(c.time), er = stat(c.err), co = stat(c.coll), ta = stat(c.taught);
        bars += std::to_string(task + 1) + " " + std::to_string(m) + fmt(" %.4f %.4f %.4f %.4f", t.mean, t.sd, er.mean, er.sd) +
                fmt(" %.2f %.4f %.4f\n", co.mean, ta.mean, ta.sd);
        std::printf("  task %d %-27s time %.2f±%.2f s, error %.2f±%.2f cm (taught mean %.2f), collisions %.0f %%\n", task + 1,
                    names[m], t.mean, t.sd, er.mean, er.sd, ta.mean, co.mean);
      }
      const Cell& z = pooled[task][0];
      const Cell& so = pooled[task][1];
      const Cell& h = pooled[task][2];
      const double ez = stat(z.err).mean, es = stat(so.err).mean, eh = stat(h.err).mean;
      const double cz = stat(z.coll).mean, cs = stat(so.coll).mean, ch = stat(h.coll).mean;
      const bool between = eh <= es && es <= ez && ch <= cs && cs <= cz;
      notes += fmt("- Task %.0f: soft between hard and zero (error %.2f ≤ %.2f ≤ %.2f cm, collisions %.0f ≤ %.0f ≤ %.0f %%): ", task + 1,
                   eh, es, ez, ch, cs, cz) + (between ? "yes" : "**no**") +
               fmt(". Welch's t, soft − zero: error %.2f, collisions %.2f, to the taught mean %.2f (t < −2: soft "
                   "significantly better at about 5 %%); hard − soft: error %.2f.\n",
                   welch_t(z.err, so.err), welch_t(z.coll, so.coll), welch_t(z.taught, so.taught), welch_t(so.err, h.err));
    }
    md_ += "\n" + notes;
    save("fig10_episodes.csv", rows);
    save("fig10.dat", bars);
  }

  PaperOptions o_;
  GuideSet set_;
  std::string md_;
  double sim_s_ = 0, wall_s_ = 0;
  int episodes_ = 0;
};

}  // namespace

std::string run_paper_experiment(const PaperOptions& options) {
  try {
    Experiment(options).run();
  } catch (const std::exception& e) {
    return e.what();
  }
  return "";
}

}  // namespace pvg::host
