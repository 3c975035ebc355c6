// The files of cannula's side-by-side walk (benches/peers/side-by-side.sh) as the peers'
// harnesses read and write them: CSV with one header line; tips as x, y, z [m].
#pragma once
#include <Eigen/Dense>
#include <cstdio>
#include <algorithm>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

// The rows of a CSV file of numbers (exits with a message when it cannot be read).
inline std::vector<std::vector<double>> read_csv(const std::string &path) {
  std::ifstream in(path);
  if (!in) { std::fprintf(stderr, "cannot read %s\n", path.c_str()); std::exit(2); }
  std::vector<std::vector<double>> rows;
  std::string line;
  std::getline(in, line);  // header
  while (std::getline(in, line)) {
    std::vector<double> row;
    std::stringstream ss(line);
    std::string cell;
    while (std::getline(ss, cell, ',')) row.push_back(std::stod(cell));
    if (!row.empty()) rows.push_back(row);
  }
  return rows;
}

// Writes the tips along the walk to `path`.
inline void write_tips(const std::string &path, const std::vector<Eigen::Vector3d> &tips) {
  FILE *out = std::fopen(path.c_str(), "w");
  if (!out) { std::fprintf(stderr, "cannot write %s\n", path.c_str()); std::exit(2); }
  std::fprintf(out, "x_m,y_m,z_m\n");
  for (const auto &t : tips) std::fprintf(out, "%.17e,%.17e,%.17e\n", t(0), t(1), t(2));
  std::fclose(out);
}

// Writes `who`'s tips at `setting` to DIR/<who>-<model>-<setting>.csv and prints the line
// `who,model,setting,<median us per solve of per>,<passes per row>`.
inline void report(const std::string &dir, const char *who, bool loads, int setting, std::vector<double> per,
                   double passes, const std::vector<Eigen::Vector3d> &tips) {
  std::sort(per.begin(), per.end());
  const char *model = loads ? "loaded" : "unloaded";
  write_tips(dir + "/" + who + "-" + model + "-" + std::to_string(setting) + ".csv", tips);
  std::printf("%s,%s,%d,%.3f,%.2f\n", who, model, setting, per[per.size() / 2], passes);
  std::fflush(stdout);
}
