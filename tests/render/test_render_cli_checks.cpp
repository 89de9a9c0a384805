// sail_render refusals of issue 10 item 13: --run with --mode, --out a directory, no
// "<out>.tmp" left behind, and a states.h5 recorded with another model (its checksum).
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "sail/common/checksum.h"
#include "sail/modal_model/modal_model.h"
#include "sail/render/image.h"
#include "sail/render/state_history.h"
#include "sail/simbody_sail/synthetic_model.h"
#include "scratch_dir.h"

namespace {

namespace fs = std::filesystem;

sail::ModalModel smallModel(int modes) {
  sail::SyntheticSailParams p;
  p.numModes = modes;
  p.meshDivisions = 4;
  return sail::makeSyntheticSailModel(p);
}

/// Runs sail_render; returns its exit code, puts stdout+stderr into \p out.
int runCli(const std::string& args, std::string& out) {
  const fs::path log = sail::test::scratchDir() / "cli.log";
  const std::string cmd =
      std::string(SAIL_BINARY_DIR) + "/bin/sail_render " + args + " > " + log.string() + " 2>&1";
  const int status = std::system(cmd.c_str());
  std::ifstream in(log);
  std::stringstream ss;
  ss << in.rdbuf();
  out = ss.str();
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

/// A states.h5 of three rest states recorded with \p model_path (its checksum is stored).
void writeRun(const fs::path& dir, const std::string& model_path, int modes) {
  sail::StateHistoryWriter w((dir / "states.h5").string(),
                             {model_path, modes, "none", "checks", ""});
  for (int i = 0; i < 3; ++i) {
    sail::StateRecord r;
    r.time = i;
    r.eta = Eigen::VectorXd::Zero(modes);
    r.etaDot = Eigen::VectorXd::Zero(modes);
    w.append(r);
  }
  w.close();
}

TEST(SailRenderChecks, RunWithModeIsRefused) {
  const fs::path dir = sail::test::scratchDir();
  std::string out;
  EXPECT_EQ(
      runCli("--run " + dir.string() + " --frames " + (dir / "f").string() + " --mode 2", out), 2);
  EXPECT_NE(out.find("--mode K belongs to --model FILE.h5 --mode K"), std::string::npos) << out;
  EXPECT_FALSE(fs::exists(dir / "f"));
}

TEST(SailRenderChecks, OutDirectoryIsRefusedAndNoTemporaryIsLeft) {
  const fs::path dir = sail::test::scratchDir();
  const std::string model = (dir / "m.h5").string();
  sail::writeModalModel(smallModel(3), model);
  const fs::path target = dir / "target";
  fs::create_directories(target);
  std::string out;
  EXPECT_EQ(
      runCli("--model " + model + " --mode 1 --out " + target.string() + " --width 64 --height 36",
             out),
      2);
  EXPECT_NE(out.find("is a directory, expected a file name"), std::string::npos) << out;
  for (const auto& e : fs::directory_iterator(dir))
    EXPECT_EQ(e.path().string().find(".tmp"), std::string::npos) << "left: " << e.path();
  // The library writer refuses a directory too, and a failed write leaves no temporary.
  sail::Image im;
  im.width = im.height = 2;
  im.rgba.assign(16, 255);
  EXPECT_THROW(sail::writePng(im, target.string()), std::invalid_argument);
  EXPECT_THROW(sail::writePng(im, (dir / "no_such_dir" / "x.png").string()), std::runtime_error);
  for (const auto& e : fs::directory_iterator(dir))
    EXPECT_EQ(e.path().string().find(".tmp"), std::string::npos) << "left: " << e.path();
}

TEST(SailRenderChecks, StatesRecordedWithAnotherModelAreRefused) {
  const fs::path dir = sail::test::scratchDir();
  const std::string model = (dir / "model.h5").string();
  sail::writeModalModel(smallModel(3), model);
  writeRun(dir, model, 3);
  const sail::StateHistory h = sail::readStateHistory((dir / "states.h5").string());
  EXPECT_EQ(h.info.modelChecksum, sail::fileChecksum(model));
  std::string out;
  // Same model: renders.
  ASSERT_EQ(runCli("--run " + dir.string() + " --frames " + (dir / "f1").string() +
                       " --width 64 --height 36 --no-mp4",
                   out),
            0)
      << out;
  // The model file replaced by another one (more modes, so it would load without complaint).
  sail::writeModalModel(smallModel(5), model);
  EXPECT_EQ(runCli("--run " + dir.string() + " --frames " + (dir / "f2").string() +
                       " --width 64 --height 36 --no-mp4",
                   out),
            1);
  EXPECT_NE(out.find("is not the model " + (dir / "states.h5").string() + " was recorded with"),
            std::string::npos)
      << out;
  EXPECT_NE(out.find("the model file changed since the run"), std::string::npos) << out;
  EXPECT_FALSE(fs::exists(dir / "f2" / "frame_000000.png"));
}

}  // namespace
