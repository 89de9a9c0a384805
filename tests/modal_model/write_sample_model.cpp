// Writes the test model of model_factory.h with index-coded B_hat and Phi_nodes entries, for
// check_h5py.py: B_hat(r, c) = 100 r + c + 0.5 and Phi_nodes(3 i + k, j) = 10000 i + 100 k + j,
// so that Python can check each element's position without knowing the C++ storage order.
#include <exception>
#include <iostream>

#include "model_factory.h"
#include "sail/modal_model/modal_model.h"

int main(int argc, char** argv) {
  if (argc != 2) {
    std::cerr << "usage: " << argv[0] << " <output.h5>\n";
    return 2;
  }
  try {
    sail::ModalModelData d = sail::test::makeModelData(5);
    for (int r = 0; r < d.B_hat.rows(); ++r)
      for (int c = 0; c < d.B_hat.cols(); ++c) d.B_hat(r, c) = 100.0 * r + c + 0.5;
    for (int i = 0; i < d.nodes.rows(); ++i)
      for (int k = 0; k < 3; ++k)
        for (int j = 0; j < d.Phi_nodes.cols(); ++j)
          d.Phi_nodes(3 * i + k, j) = 10000.0 * i + 100.0 * k + j;
    sail::writeModalModel(sail::ModalModel::fromData(d), argv[1]);
  } catch (const std::exception& e) {
    std::cerr << e.what() << "\n";
    return 1;
  }
  return 0;
}
