// free_vibration [--modes N] [--duration S] [--out DIR] [--set key=value ...]: shipped study, see
// scenarios/configs/free_vibration.yaml.
#include "sail/scenarios/scenario_cli.h"

int main(int argc, char** argv) {
  sail::ScenarioCliDefaults d;
  d.name = "free_vibration";
  d.description = "The shipped study scenarios/configs/free_vibration.yaml.";
  d.builtinScenario = "free_vibration.yaml";
  d.usage = "free_vibration [--modes N] [--duration S] [--out DIR] [--set key=value ...]";
  return sail::scenarioMain(argc, argv, d);
}
