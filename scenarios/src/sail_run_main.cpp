// sail_run SCENARIO.yaml [--out DIR] [--set key=value ...]: runs any scenario file.
#include "sail/scenarios/scenario_cli.h"

int main(int argc, char** argv) {
  return sail::scenarioMain(argc, argv, sail::ScenarioCliDefaults{});
}
