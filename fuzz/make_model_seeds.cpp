// Writes the seed corpus of fuzz_model_reader into the folder given as argv[1]: small valid
// model files (the test factory's consistent models with 0, 1 and 3 modes). Generated at run
// time so that the repository holds no binary files.
#include <iostream>
#include <string>

#include "model_factory.h"
#include "sail/modal_model/modal_model.h"

int main(int argc, char** argv) {
  if (argc != 2) {
    std::cerr << "usage: fuzz_make_model_seeds DIR\n";
    return 2;
  }
  for (int n : {0, 1, 3}) {
    const std::string path = std::string(argv[1]) + "/model_" + std::to_string(n) + ".h5";
    sail::writeModalModel(sail::ModalModel::fromData(sail::test::makeModelData(n)), path);
  }
  return 0;
}
