// SPDX-License-Identifier: MIT
#include "skyobs/gp/samples_csv.hpp"

#include <array>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <istream>
#include <stdexcept>
#include <vector>

namespace skyobs::gp {
namespace {

// Parses exactly five comma-separated finite numbers.
bool parse_row(const std::string& line, std::array<double, 5>& row) {
  const char* p = line.c_str();
  for (int i = 0; i < 5; ++i) {
    char* end = nullptr;
    errno = 0;
    row[i] = std::strtod(p, &end);
    if (end == p || errno == ERANGE || !std::isfinite(row[i])) return false;
    p = end;
    while (*p == ' ' || *p == '\t' || *p == '\r') ++p;
    if (i < 4) {
      if (*p != ',') return false;
      ++p;
    }
  }
  return *p == '\0';
}

}  // namespace

Samples read_samples_csv(std::istream& in, const std::string& source_name) {
  std::vector<std::array<double, 5>> rows;
  std::string line;
  int line_number = 0;
  while (std::getline(in, line)) {
    ++line_number;
    if (line.find_first_not_of(" \t\r") == std::string::npos) continue;
    std::array<double, 5> row{};
    if (!parse_row(line, row)) {
      if (rows.empty() && line_number == 1) continue;  // header
      throw std::runtime_error(source_name + ":" + std::to_string(line_number) + ": '" + line +
                               "', expected 5 finite numbers x,y,z,t,value");
    }
    rows.push_back(row);
  }
  Samples s;
  s.X.resize(static_cast<Eigen::Index>(rows.size()), kInputDim);
  s.y.resize(static_cast<Eigen::Index>(rows.size()));
  for (std::size_t i = 0; i < rows.size(); ++i) {
    const auto r = static_cast<Eigen::Index>(i);
    s.X.row(r) << rows[i][0], rows[i][1], rows[i][2], rows[i][3];
    s.y[r] = rows[i][4];
  }
  return s;
}

Samples read_samples_csv_file(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error("gp::read_samples_csv_file: cannot open '" + path + "'");
  return read_samples_csv(in, path);
}

}  // namespace skyobs::gp
