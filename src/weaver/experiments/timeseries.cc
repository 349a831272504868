#include "weaver/experiments/timeseries.h"

#include <cmath>
#include <cstdio>
#include <sstream>
#include <stdexcept>

namespace weaver::experiments {

Timeseries::Timeseries(std::vector<std::string> names)
    : names_(std::move(names)), columns_(names_.size()) {}

void Timeseries::Append(const std::vector<double>& values) {
  if (values.size() != names_.size()) {
    throw std::invalid_argument("Timeseries::Append: " + std::to_string(values.size()) +
                                " values for " + std::to_string(names_.size()) + " columns");
  }
  for (std::size_t i = 0; i < values.size(); ++i) columns_[i].push_back(values[i]);
}

bool Timeseries::Has(const std::string& name) const {
  for (const auto& n : names_) {
    if (n == name) return true;
  }
  return false;
}

const std::vector<double>& Timeseries::Column(const std::string& name) const {
  for (std::size_t i = 0; i < names_.size(); ++i) {
    if (names_[i] == name) return columns_[i];
  }
  throw std::out_of_range("timeseries has no column '" + name + "'");
}

std::string Timeseries::ToCsv() const {
  std::string out;
  for (std::size_t i = 0; i < names_.size(); ++i) out += (i ? "," : "") + names_[i];
  out += "\n";
  char buf[64];
  for (std::size_t r = 0; r < rows(); ++r) {
    for (std::size_t c = 0; c < columns_.size(); ++c) {
      const double v = columns_[c][r];
      if (std::isfinite(v)) {
        std::snprintf(buf, sizeof(buf), "%.7g", v);
      } else {
        std::snprintf(buf, sizeof(buf), "nan");
      }
      if (c) out += ",";
      out += buf;
    }
    out += "\n";
  }
  return out;
}

Timeseries Timeseries::FromCsv(const std::string& text) {
  std::istringstream in(text);
  std::string line;
  if (!std::getline(in, line)) throw std::runtime_error("timeseries: empty file");
  std::vector<std::string> names;
  {
    std::stringstream ss(line);
    std::string name;
    while (std::getline(ss, name, ',')) names.push_back(name);
  }
  Timeseries ts(names);
  int line_number = 1;
  std::vector<double> row(names.size());
  while (std::getline(in, line)) {
    ++line_number;
    if (line.empty()) continue;
    std::stringstream ss(line);
    std::string cell;
    std::size_t c = 0;
    while (std::getline(ss, cell, ',')) {
      if (c >= names.size()) break;
      char* end = nullptr;
      row[c] = std::strtod(cell.c_str(), &end);
      if (end == cell.c_str()) {
        throw std::runtime_error("timeseries: line " + std::to_string(line_number) +
                                 ": not a number '" + cell + "'");
      }
      ++c;
    }
    if (c != names.size()) {
      throw std::runtime_error("timeseries: line " + std::to_string(line_number) + ": " +
                               std::to_string(c) + " values for " + std::to_string(names.size()) +
                               " columns");
    }
    ts.Append(row);
  }
  return ts;
}

}  // namespace weaver::experiments
