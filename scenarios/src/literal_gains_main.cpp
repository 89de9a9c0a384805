// literal_gains [--modes N] [--duration S] [--out DIR] [--set key=value ...]: shipped study, see
// scenarios/configs/literal_gains.yaml.
#include "sail/scenarios/scenario_cli.h"

int main(int argc, char** argv) {
  sail::ScenarioCliDefaults d;
  d.name = "literal_gains";
  d.description = "The shipped study scenarios/configs/literal_gains.yaml.";
  d.builtinScenario = "literal_gains.yaml";
  d.usage = "literal_gains [--modes N] [--duration S] [--out DIR] [--set key=value ...]";
  return sail::scenarioMain(argc, argv, d);
}
