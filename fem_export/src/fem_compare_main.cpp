// fem_compare: two modal model files of the same sail, side by side (docs/fem_validation.md).
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "sail/common/cli.h"
#include "sail/common/errors.h"
#include "sail/common/files.h"
#include "sail/common/gnuplot.h"
#include "sail/fem_export/fem_compare.h"
#include "sail/modal_model/modal_model.h"

namespace fs = std::filesystem;

namespace {

const char* kDescription =
    "Compares two modal models of the same structure: frequencies side by side (by order and\n"
    "paired by MAC), the MAC matrix of the nodal mode shapes on common points (A's nodes: B's\n"
    "nodes matched by position, or B's shapes interpolated in its membrane triangles when the\n"
    "meshes are not nested), the differences of B_hat and Q_hat of the paired modes, and the\n"
    "clusters of degenerate modes of each model compared as subspaces (principal angles).";

/// The MAC matrix as a labelled picture drawn by gnuplot (sail/common/gnuplot.h: no shell, a
/// complete PNG published whole): mode numbers of A down, of B across, a colour bar from 0 to
/// 1, the file names in the title. The matrix goes to gnuplot inline (a datablock).
void writeMacPng(const Eigen::MatrixXd& mac, const std::string& fileA, const std::string& fileB,
                 const std::string& path) {
  const int n = static_cast<int>(std::max(mac.rows(), mac.cols()));
  const int side = std::clamp(14 * n, 420, 900);  // plot area [px]
  std::ostringstream s;
  s << "set terminal pngcairo noenhanced size " << side + 230 << "," << side + 150
    << " font 'Sans,10'\nset output outfile\n$mac << EOD\n";
  for (int i = 0; i < mac.rows(); ++i) {
    for (int j = 0; j < mac.cols(); ++j) s << (j ? " " : "") << mac(i, j);
    s << "\n";
  }
  s << "EOD\n"
    << "set title "
    << sail::gnuplotString("MAC of the mode shapes: A = " + fs::path(fileA).filename().string() +
                           " (rows), B = " + fs::path(fileB).filename().string() + " (columns)")
    << "\nset xlabel 'mode of B'\nset ylabel 'mode of A'\n"
    << "set size ratio " << double(mac.rows()) / double(std::max<Eigen::Index>(1, mac.cols()))
    << "\n"
    << "set xrange [0.5:" << mac.cols() + 0.5 << "]\nset yrange [" << mac.rows() + 0.5 << ":0.5]\n"
    << "set cbrange [0:1]\nset cblabel 'MAC'\nset palette defined (0 'white', 0.5 '#6baed6', 1 "
       "'#08306b')\n"
    << "set tics out\nset xtics 1,5\nset ytics 1,5\nset mxtics 5\nset mytics 5\nunset key\n"
    << "plot $mac matrix using ($1+1):($2+1):3 with image\n";
  const sail::FigureOutcome o = sail::drawGnuplotFigure(s.str(), path);
  if (o.status != sail::FigureStatus::Drawn)
    throw sail::IoError(o.message.empty() ? "figure " + path + " was not drawn" : o.message);
}

/// One line per cluster of A (modes 1-based): partner cluster of B, cosines, subspace MAC.
nlohmann::json clustersJson(const sail::ModelComparison& c) {
  nlohmann::json out = nlohmann::json::array();
  auto modes = [](const sail::ModeCluster& k) {
    std::vector<int> m;
    for (int i = 0; i < k.size; ++i) m.push_back(k.first + i + 1);
    return m;
  };
  for (size_t i = 0; i < c.clusters_a.size(); ++i) {
    const sail::ModeCluster& k = c.clusters_a[i];
    const sail::ClusterPair& p = c.cluster_pairs[i];
    nlohmann::json e;
    e["modes_a"] = modes(k);
    e["f_a_hz"] = c.f_a[k.first];
    if (p.cluster_b >= 0) {
      const sail::ModeCluster& kb = c.clusters_b[p.cluster_b];
      e["modes_b"] = modes(kb);
      e["f_b_hz"] = c.f_b[kb.first];
      e["cosines"] = std::vector<double>(p.cosines.data(), p.cosines.data() + p.cosines.size());
      e["subspace_mac"] = p.subspace_mac;
    }
    out.push_back(e);
  }
  return out;
}

nlohmann::json toJson(const sail::ModelComparison& c, const std::string& a, const std::string& b) {
  nlohmann::json j;
  j["a"] = a;
  j["b"] = b;
  j["common_nodes"] = c.common_nodes;
  j["matched_nodes"] = c.matched_nodes;
  j["interpolated_nodes"] = c.interpolated_nodes;
  j["max_match_distance_m"] = c.max_match_distance;
  j["max_interpolation_distance_m"] = c.max_interpolation_distance;
  j["cluster_tol"] = c.cluster_tol;
  j["mass_kg"] = {c.mass_a, c.mass_b};
  for (int k = 0; k < 3; ++k)
    j["inertia_diag_kg_m2"].push_back({c.inertia_a(k, k), c.inertia_b(k, k)});
  for (int i = 0; i < c.f_a.size(); ++i) {
    nlohmann::json m;
    m["mode_a"] = i + 1;
    m["f_a_hz"] = c.f_a[i];
    if (i < c.f_b.size()) m["f_b_same_order_hz"] = c.f_b[i];
    const int p = c.pair[i];
    if (p >= 0) {
      m["paired_mode_b"] = p + 1;
      m["f_b_paired_hz"] = c.f_b[p];
      m["rel_diff_paired"] = (c.f_b[p] - c.f_a[i]) / c.f_a[i];
      m["mac"] = c.pair_mac[i];
      m["bhat_diff"] = c.bhat_diff[i];
      m["qhat_diff"] = c.qhat_diff[i];
    }
    m["cluster"] = c.cluster_of_a[i] + 1;
    if (!std::isnan(c.subspace_mac[i])) m["subspace_mac"] = c.subspace_mac[i];
    j["modes"].push_back(m);
  }
  j["clusters"] = clustersJson(c);
  for (int i = 0; i < c.mac.rows(); ++i) {
    std::vector<double> r(c.mac.cols());
    for (int k = 0; k < c.mac.cols(); ++k) r[k] = c.mac(i, k);
    j["mac"].push_back(r);
  }
  return j;
}

void printClusters(const sail::ModelComparison& c) {
  std::printf("clusters (relative gap < %.3g) compared as subspaces:\n", c.cluster_tol);
  std::printf("%-9s %11s | %-9s %11s %9s  %s\n", "A modes", "f_A [Hz]", "B modes", "f_B [Hz]",
              "sub-MAC", "cosines");
  auto range = [](const sail::ModeCluster& k) {
    return k.size == 1 ? std::to_string(k.first + 1)
                       : std::to_string(k.first + 1) + "-" + std::to_string(k.first + k.size);
  };
  for (size_t i = 0; i < c.clusters_a.size(); ++i) {
    const sail::ModeCluster& k = c.clusters_a[i];
    const sail::ClusterPair& p = c.cluster_pairs[i];
    if (k.size == 1 && p.cluster_b >= 0 && c.clusters_b[p.cluster_b].size == 1) continue;
    std::printf("%-9s %11.6f | ", range(k).c_str(), c.f_a[k.first]);
    if (p.cluster_b < 0) {
      std::printf("-\n");
      continue;
    }
    const sail::ModeCluster& kb = c.clusters_b[p.cluster_b];
    std::printf("%-9s %11.6f %9.6f ", range(kb).c_str(), c.f_b[kb.first], p.subspace_mac);
    for (Eigen::Index m = 0; m < p.cosines.size(); ++m) std::printf(" %.6f", p.cosines[m]);
    std::printf("\n");
  }
  std::printf("(single modes paired with single modes: their subspace MAC is the MAC above)\n");
}

void printTable(const sail::ModelComparison& c) {
  std::printf(
      "common points %d: %d nodes matched (max distance %.3g m), %d membrane nodes "
      "interpolated in B's triangles (max distance to B's mesh %.3g m)\n",
      c.common_nodes, c.matched_nodes, c.max_match_distance, c.interpolated_nodes,
      c.max_interpolation_distance);
  std::printf("mass %.7g / %.7g kg (%+.3e)\n", c.mass_a, c.mass_b,
              (c.mass_b - c.mass_a) / c.mass_a);
  for (int k = 0; k < 3; ++k)
    std::printf("J%d%d  %.9g / %.9g kg m^2 (%+.3e)\n", k + 1, k + 1, c.inertia_a(k, k),
                c.inertia_b(k, k), (c.inertia_b(k, k) - c.inertia_a(k, k)) / c.inertia_a(k, k));
  std::printf("%4s %11s %11s %9s | %4s %11s %9s %7s %9s %9s %8s\n", "A", "f_A [Hz]", "f_B same#",
              "diff", "B#", "f_B paired", "diff", "MAC", "dB_hat", "dQ_hat", "sub-MAC");
  for (int i = 0; i < c.f_a.size(); ++i) {
    std::printf("%4d %11.6f ", i + 1, c.f_a[i]);
    if (i < c.f_b.size())
      std::printf("%11.6f %+8.3f%% | ", c.f_b[i], 100 * (c.f_b[i] - c.f_a[i]) / c.f_a[i]);
    else
      std::printf("%11s %9s | ", "-", "-");
    const int p = c.pair[i];
    if (p >= 0)
      std::printf("%4d %11.6f %+8.3f%% %7.4f %9.2e %9.2e %8.4f\n", p + 1, c.f_b[p],
                  100 * (c.f_b[p] - c.f_a[i]) / c.f_a[i], c.pair_mac[i], c.bhat_diff[i],
                  c.qhat_diff[i], c.subspace_mac[i]);
    else
      std::printf("%4s\n", "-");
  }
  printClusters(c);
}

// The comparison of files[0] and files[1]: table and/or JSON, and the MAC picture.
int compare(const std::vector<std::string>& files, int modes, const sail::CompareOptions& opt,
            const std::string& json, const std::string& png) {
  try {
    sail::ModalModel ma = sail::readModalModel(files[0]), mb = sail::readModalModel(files[1]);
    if (modes > 0) {
      ma = ma.truncated(std::min<int>(modes, ma.data().omega.size()));
      mb = mb.truncated(std::min<int>(modes, mb.data().omega.size()));
    }
    const sail::ModelComparison c = sail::compareModalModels(ma.data(), mb.data(), opt);
    if (json != "-") printTable(c);
    if (!json.empty()) {
      const std::string text = toJson(c, files[0], files[1]).dump(1) + "\n";
      if (json == "-") {
        std::cout << text;
      } else {
        sail::writeFileAtomically(json, text, "the comparison");
      }
    }
    if (!png.empty()) writeMacPng(c.mac, files[0], files[1], png);
  } catch (const std::exception& e) {
    std::cerr << "fem_compare: error: " << e.what() << "\n";
    return 1;
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  sail::cli::Tool tool("fem_compare", "fem_compare A.h5 B.h5 [options]", kDescription);
  CLI::App& app = tool.app();
  std::vector<std::string> files;
  std::string json, png;
  int modes = 0;
  sail::CompareOptions opt;
  const sail::Range positive{0, INFINITY, true, true};
  app.add_option("models", files, "the two modal model files")->required()->expected(2);
  app.add_option("--modes", modes, "compare the first N modes of each (default: all)")
      ->check(sail::cli::integerIn({1, 1e9}))
      ->option_text("N");
  app.add_option("--tol", opt.match_tol,
                 "node matching distance [m] (default 1e-4 of the model radius)")
      ->check(sail::cli::numberIn(positive))
      ->option_text("M");
  app.add_option("--cluster-tol", opt.cluster_tol,
                 "relative frequency gap below which modes form one cluster (1e-6)")
      ->check(sail::cli::numberIn(positive))
      ->option_text("R");
  app.add_option("--json", json,
                 "write the comparison as JSON to FILE ('-' or no FILE: standard output, no table)")
      ->expected(0, 1)
      ->option_text("[FILE]");
  app.add_option("--png", png,
                 "draw the MAC matrix as a labelled picture (rows: modes of A, columns: modes of "
                 "B; needs gnuplot)")
      ->option_text("FILE");
  return tool.run(argc, argv, [&] {
    if (app.count("--json") && json.empty()) json = "-";
    return compare(files, modes, opt, json, png);
  });
}
