// paper_maneuver [--modes N] [--duration S] [--out DIR] [--set key=value ...]: the paper's
// maneuver (section 8.2) with the three controllers, then frames of one run and the
// side-by-side comparison video.
#include "sail/scenarios/scenario_cli.h"

int main(int argc, char** argv) {
  sail::ScenarioCliDefaults d;
  d.name = "paper_maneuver";
  d.description =
      "The paper's maneuver (section 8.2, scenarios/configs/paper_maneuver.yaml) with the "
      "three\ncontrollers, then frames of one run and the side-by-side comparison video.";
  d.builtinScenario = "paper_maneuver.yaml";
  d.renderController = "av1";
  d.comparisonVideo = true;  // <out>/comparison/comparison.mp4: the three controllers side by side
  d.usage = "paper_maneuver [--modes N] [--duration S] [--out DIR] [--set key=value ...]";
  return sail::scenarioMain(argc, argv, d);
}
