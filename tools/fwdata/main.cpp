// pvg-fwdata: writes the tick data the firmware test images replay (tools/fwdata/README.md).
// Loads the bundled arm and guides through the host libraries, builds the worst-case
// synthetic set, scripts the joint states, runs the host's float engine for the
// expected outputs and writes one C++ header (atomically).
#include <CLI/CLI.hpp>
#include <iostream>

#include "app_trace.hpp"
#include "content.hpp"
#include "emit_header.hpp"
#include "pvg/host/atomic_write.hpp"
#include "pvg/host/scripted_hand.hpp"
#include "scenarios.hpp"

int main(int argc, char** argv) {
  using namespace pvg::fwdata;
  if (argc > 1 && std::string(argv[1]) == "app") return app_trace_main(argc - 1, argv + 1);
  CLI::App app{"pvg-fwdata - tick data for the firmware test images"};
  std::string urdf, guides, out;
  int segment_ticks = 400, scenario_ticks = 1000, checked = 200;
  app.add_option("--urdf", urdf, "robot URDF (root panda_link0, tip panda_tcp)")->required()->check(CLI::ExistingFile);
  app.add_option("--guides", guides, "guide-set JSON")->required()->check(CLI::ExistingFile);
  app.add_option("-o,--output", out, "header to write")->required();
  app.add_option("--segment-ticks", segment_ticks, "ticks per segment of the bundled script")->check(CLI::Range(10, 5000));
  app.add_option("--scenario-ticks", scenario_ticks, "distinct states per timing scenario")->check(CLI::Range(10, 20000));
  app.add_option("--checked", checked, "steps of each timing scenario with expected outputs")->check(CLI::Range(1, 20000));
  CLI11_PARSE(app, argc, argv);
  checked = std::min(checked, scenario_ticks);

  pvg::host::UrdfChain robot;
  pvg::host::UrdfError urdf_error;
  if (!pvg::host::load_urdf_chain(urdf, "panda_link0", "panda_tcp", robot, urdf_error)) {
    std::cerr << "pvg-fwdata: " << urdf_error.message << "\n";
    return 1;
  }
  std::vector<Content> contents(2);
  if (std::string e = bundled_content(robot, guides, contents[0]); !e.empty()) {
    std::cerr << "pvg-fwdata: " << e << "\n";
    return 1;
  }
  const WorstCaseLayout layout;
  if (std::string e = worst_case_content(robot, layout, contents[1]); !e.empty()) {
    std::cerr << "pvg-fwdata: " << e << "\n";
    return 1;
  }

  std::vector<Scenario> scenarios;
  scenarios.push_back(bundled_script(robot, contents[0], 0, segment_ticks));
  scenarios.back().expected = run_on_host(contents[0], scenarios.back().inputs, -1);
  scenarios.back().expected_fixed = run_on_host_fixed(contents[0], scenarios.back().inputs, -1);
  const auto add = [&](Scenario s) {
    s.expected = run_on_host(contents[static_cast<std::size_t>(s.content)], s.inputs, checked);
    s.expected_fixed = run_on_host_fixed(contents[static_cast<std::size_t>(s.content)], s.inputs, checked);
    scenarios.push_back(std::move(s));
  };
  add(worst_case_script(layout, 1, pvg::GuideMode::soft, scenario_ticks, false));
  add(worst_case_script(layout, 1, pvg::GuideMode::hard, scenario_ticks, false));
  add(worst_case_script(layout, 1, pvg::GuideMode::soft, scenario_ticks, true));
  add(typical_script(robot, contents[1], 1, scenario_ticks, worst_case_pose(layout)));
  add(typical_script(robot, contents[0], 0, scenario_ticks, pvg::host::panda_ready_pose()));
  for (const Scenario& s : scenarios) {
    if (s.expected.empty()) {
      std::cerr << "pvg-fwdata: the host engine refused the content of scenario " << s.name << "\n";
      return 1;
    }
    if (s.expected_fixed.size() != s.expected.size()) {
      std::cerr << "pvg-fwdata: the fixed-point loader refused the content of scenario " << s.name << "\n";
      return 1;
    }
  }

  const std::string text = emit_header(contents, scenarios, "pvg-fwdata --urdf " + urdf + " --guides " + guides);
  if (std::string e = pvg::host::write_file_atomically(out, text); !e.empty()) {
    std::cerr << "pvg-fwdata: " << e << "\n";
    return 1;
  }
  return 0;
}
