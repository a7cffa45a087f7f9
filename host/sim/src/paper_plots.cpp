#include "pvg/host/paper_plots.hpp"

#include <cstdlib>
#include <filesystem>
#include <string>
#include <utility>
#include <vector>

#include "pvg/host/atomic_write.hpp"

namespace pvg::host {
namespace {

// Side view (xz) of the guides: the GMR mean and its ±σ band in z.
constexpr const char* kGuidesXz =
    "plot 'guides.dat' index 0 using 3:($5-$7):($5+$7) with filledcurves lc rgb '#9ecae1' fs transparent solid 0.5 "
    "notitle, \\\n"
    "     'guides.dat' index 1 using 3:($5-$7):($5+$7) with filledcurves lc rgb '#fdae6b' fs transparent solid 0.5 "
    "notitle, \\\n"
    "     'guides.dat' index 0 using 3:5 with lines lw 2 lc rgb '#08519c' title 'guide 1 (lower)', \\\n"
    "     'guides.dat' index 1 using 3:5 with lines lw 2 lc rgb '#a63603' title 'guide 2 (upper)'";

const char* const kCommon =
    "set terminal pngcairo size 1200,700 font ',10'\n"
    "set datafile separator whitespace\n"
    "set grid\n";

std::string fig6() {
  return std::string(kCommon) +
         "set output 'fig6_guides.png'\n"
         "set title 'Guides (Fig. 6): demonstrations (grey), GMR mean and ±σ, xz-plane'\n"
         "set xlabel 'x [m]'; set ylabel 'z [m]'\n"
         "plot 'demos.dat' using 1:3 with lines lc rgb '#bbbbbb' title 'demonstrations', \\\n"
         "     'guides.dat' index 0 using 3:($5-$7):($5+$7) with filledcurves lc rgb '#9ecae1' fs transparent solid 0.5 title 'guide 1 ±σ', \\\n"
         "     'guides.dat' index 1 using 3:($5-$7):($5+$7) with filledcurves lc rgb '#fdae6b' fs transparent solid 0.5 title 'guide 2 ±σ', \\\n"
         "     'guides.dat' index 0 using 3:5 with lines lw 2 lc rgb '#08519c' title 'guide 1 mean', \\\n"
         "     'guides.dat' index 1 using 3:5 with lines lw 2 lc rgb '#a63603' title 'guide 2 mean'\n";
}

// A figure of runs: side views on top, the guides' weights over time below.
std::string runs_figure(const std::string& out, const std::string& title, const std::vector<std::string>& runs,
                        const std::vector<std::string>& labels, bool second_guide) {
  std::string s = std::string(kCommon) + "set output '" + out + "'\n";
  s += "set multiplot layout 2," + std::to_string(runs.size()) + " title '" + title + "'\n";
  for (std::size_t k = 0; k < runs.size(); ++k) {
    s += "set title '" + labels[k] + "'\nset xlabel 'x [m]'; set ylabel 'z [m]'; set key bottom right\n";
    s += std::string(kGuidesXz) + ", \\\n";
    s += "     '< tr , \" \" < " + runs[k] + "' using 'x':'z' with lines lw 2 lc rgb '#cb181d' title 'tool', \\\n";
    s += "     '< tr , \" \" < " + runs[k] + "' every 100 using 'x':'z':(0.002*column('fx')):(0.002*column('fz')) with vectors lc rgb '#555555' title 'guide force'\n";
  }
  for (std::size_t k = 0; k < runs.size(); ++k) {
    s += "set title ''\nset xlabel 'time [s]'; set ylabel 'weight'; set yrange [-0.05:1.05]; set key top right\n";
    s += "plot '< tr , \" \" < " + runs[k] + "' using 't_s':'w0' with lines lw 2 lc rgb '#08519c' title 'guide 1 (lower)'";
    if (second_guide) s += ", \\\n     '< tr , \" \" < " + runs[k] + "' using 't_s':'w1' with lines lw 2 lc rgb '#a63603' title 'guide 2 (upper)'";
    s += "\nset yrange [*:*]\n";
  }
  s += "unset multiplot\n";
  return s;
}

std::string fig9(int block) {
  std::string marks;
  const char* names[6] = {"A.1", "A.2", "B.1", "B.2", "C.1", "C.2"};
  for (int b = 0; b < 6; ++b) {
    const int x0 = b * block;
    if (b > 0) marks += "set arrow from " + std::to_string(x0) + ", graph 0 to " + std::to_string(x0) + ", graph 1 nohead dt 2 lc rgb '#777777'\n";
    marks += "set label '" + std::string(names[b]) + "' at " + std::to_string(x0) + ".2, graph 0.95\n";
  }
  return std::string(kCommon) + marks +
         "set output 'fig9_use_case.png'\n"
         "set title 'Use case (Fig. 9): weights over the episodes; A: guide 1 only, soft; B: both, soft; C: both, hard'\n"
         "set xlabel 'episode'; set ylabel 'weight'; set yrange [-0.05:1.05]\n"
         "plot 'fig9_weights.dat' using 1:3 with lines lw 1.5 lc rgb '#08519c' title 'guide 1', \\\n"
         "     'fig9_weights.dat' using 1:4 with lines lw 1.5 lc rgb '#a63603' title 'guide 2'\n";
}

std::string fig10() {
  std::string s = std::string(kCommon) +
                  "set output 'fig10_modes.png'\n"
                  "set multiplot layout 1,3 title 'Fig. 10: gravity compensation (0), one guide (1), multiple guides (2); "
                  "task 1 blue, task 2 orange'\n"
                  "set style fill solid 0.7\nset boxwidth 0.35\nset xrange [-0.5:2.5]\nset xtics ('grav. comp.' 0, 'one' 1, 'multiple' 2)\n";
  const struct {
    const char* title;
    const char* mean;
    const char* sd;
  } panels[3] = {{"execution time [s]", "3", "4"}, {"position error [cm]", "5", "6"}, {"collisions [%]", "7", "0"}};
  for (const auto& p : panels) {
    s += std::string("set title '") + p.title + "'\nset yrange [0:*]\n";
    const std::string err = std::string(p.sd) == "0" ? "" : std::string(":") + p.sd;
    const std::string style = err.empty() ? "with boxes" : "with boxerrorbars";
    s += std::string("plot 'fig10.dat' using ($1==1 ? $2-0.18 : 1/0):") + p.mean + err + " " + style +
         " lc rgb '#3182bd' title 'task 1', \\\n     'fig10.dat' using ($1==2 ? $2+0.18 : 1/0):" + p.mean + err + " " + style +
         " lc rgb '#e6550d' title 'task 2'\n";
  }
  s += "unset multiplot\n";
  return s;
}

}  // namespace

std::string write_paper_plots(const std::string& dir, int use_case_block) {
  if (std::system("command -v gnuplot > /dev/null 2>&1") != 0) {
    return "gnuplot not found (Debian package gnuplot-nox, see tools/setup.sh): data and report are written, plots are not";
  }
  const std::vector<std::pair<std::string, std::string>> scripts = {
      {"fig6.gp", fig6()},
      {"fig7.gp", runs_figure("fig7_switching.png", "Switching (Fig. 7): hard mode, from the upper to the lower shelf",
                              {"fig7_early.csv", "fig7_midway.csv", "fig7_late.csv"},
                              {"switch near the start", "switch midway", "switch late"}, true)},
      {"fig8.gp", runs_figure("fig8_escape.png", "Escaping (Fig. 8): only guide 1, the person pushes up off it",
                              {"fig8_hard.csv", "fig8_soft.csv"}, {"standard (hard) guide", "soft guide"}, false)},
      {"fig9.gp", fig9(use_case_block)},
      {"fig10.gp", fig10()},
  };
  for (const auto& [name, text] : scripts) {
    const std::string path = (std::filesystem::path(dir) / name).string();
    if (std::string e = write_file_atomically(path, text); !e.empty()) return e;
    const std::string cmd = "cd '" + dir + "' && gnuplot '" + name + "' > '" + name + ".log' 2>&1";
    if (std::system(cmd.c_str()) != 0) return "gnuplot failed on " + path + " (its messages: " + path + ".log)";
  }
  return "";
}

}  // namespace pvg::host
