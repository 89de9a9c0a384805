// A model file with wrong shapes never reaches the plugin: readModalModel rejects it naming the
// file and the dataset (the plugin's own shape checks are in test_flexible_sail).
#include <H5Cpp.h>
#include <gtest/gtest.h>

#include <cstdio>
#include <string>

#include "sail/modal_model/modal_model.h"
#include "sail/simbody_sail/flexible_sail.h"
#include "sail/simbody_sail/synthetic_model.h"
#include "scratch_dir.h"

namespace sail {
namespace {

// Rewrites dataset \p name of \p path as a rows x cols matrix of zeros.
void replaceDataset(const std::string& path, const std::string& name, hsize_t rows, hsize_t cols) {
  H5::H5File file(path, H5F_ACC_RDWR);
  file.unlink(name);
  const hsize_t dims[2] = {rows, cols};
  H5::DataSpace space(2, dims);
  H5::DataSet ds = file.createDataSet(name, H5::PredType::NATIVE_DOUBLE, space);
  std::vector<double> zeros(rows * cols, 0.0);
  ds.write(zeros.data(), H5::PredType::NATIVE_DOUBLE);
}

TEST(ModelFileInput, WrongShapedDatasetRejectedWithFileAndDatasetName) {
  SyntheticSailParams p;
  p.numModes = 5;
  p.meshDivisions = 2;
  const ModalModel model = makeSyntheticSailModel(p);
  struct Case {
    const char* dataset;
    hsize_t rows, cols;
  };
  for (const Case c : {Case{"B_hat", 4, 12}, Case{"Q_hat", 5, 2}, Case{"S_b1_tip", 3, 6}}) {
    const std::string path = sail::test::scratchFile(std::string("wrong_") + c.dataset + ".h5");
    writeModalModel(model, path);
    ASSERT_NO_THROW(readModalModel(path)) << "the unmodified file must load";
    replaceDataset(path, c.dataset, c.rows, c.cols);
    try {
      readModalModel(path);
      ADD_FAILURE() << "a " << c.rows << "x" << c.cols << " " << c.dataset << " was accepted";
    } catch (const std::invalid_argument& e) {
      const std::string msg = e.what();
      EXPECT_NE(msg.find(path), std::string::npos) << msg;
      EXPECT_NE(msg.find(c.dataset), std::string::npos) << msg;
    }
    std::remove(path.c_str());
  }
}

}  // namespace
}  // namespace sail
