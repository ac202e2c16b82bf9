// The smallest useful program: simulate the paper's system under conventional SDRE and print
// the cost. Build: cmake --build build --target example_paper_sdre
#include <sdre/io/scenario.hpp>
#include <sdre/sim/simulate.hpp>

#include <cstdio>

int main() {
  const sdre::Scenario paper = sdre::PaperScenario();
  const sdre::Run run = sdre::Simulate(paper.model, sdre::SdreSpec{}, paper.sim);
  std::printf("%s: status %s, paper-style cost %.7f, true cost %.7f, %ld output points\n",
              run.controller.c_str(), sdre::ToString(run.status), run.cost_trapz, run.cost,
              run.stats.output_points);
  return run.status == sdre::RunStatus::kRegulated ? 0 : 1;
}
