#include "weaver/experiments/timeseries.h"

#include <cmath>
#include <cstdio>
#include <sstream>
#include <stdexcept>
#include <system_error>
#include <utility>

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

void Timeseries::DropOddRows() {
  for (std::vector<double>& c : columns_) experiments::DropOddRows(&c, 1);
}

namespace {

std::string CsvHeader(const std::vector<std::string>& names) {
  std::string out;
  for (std::size_t i = 0; i < names.size(); ++i) out += (i ? "," : "") + names[i];
  return out + "\n";
}

}  // namespace

void AppendCsvRow(const double* values, std::size_t n, std::string* out) {
  char buf[64];
  for (std::size_t c = 0; c < n; ++c) {
    if (std::isfinite(values[c])) {
      std::snprintf(buf, sizeof(buf), "%.7g", values[c]);
    } else {
      std::snprintf(buf, sizeof(buf), "nan");
    }
    if (c) *out += ",";
    *out += buf;
  }
  *out += "\n";
}

std::string Timeseries::ToCsv() const {
  std::string out = CsvHeader(names_);
  std::vector<double> row(columns_.size());
  for (std::size_t r = 0; r < rows(); ++r) {
    for (std::size_t c = 0; c < columns_.size(); ++c) row[c] = columns_[c][r];
    AppendCsvRow(row.data(), row.size(), &out);
  }
  return out;
}

CsvStreamWriter::CsvStreamWriter(std::filesystem::path path, const std::vector<std::string>& names)
    : path_(std::move(path)), columns_(names.size()) {
  partial_ = path_.parent_path() / ("." + path_.filename().string() + ".partial");
  file_ = std::fopen(partial_.c_str(), "wb");
  if (file_ == nullptr) throw std::runtime_error("cannot write " + partial_.string());
  buffer_ = CsvHeader(names);
}

CsvStreamWriter::~CsvStreamWriter() {
  if (file_ != nullptr) std::fclose(file_);
}

void CsvStreamWriter::Append(const std::vector<double>& values) {
  if (file_ == nullptr) return;
  if (values.size() != columns_) {
    throw std::invalid_argument("CsvStreamWriter::Append: " + std::to_string(values.size()) +
                                " values for " + std::to_string(columns_) + " columns");
  }
  AppendCsvRow(values.data(), values.size(), &buffer_);
  // Written in blocks of about 64 KB: a few system calls a minute at the log rate.
  if (buffer_.size() >= (std::size_t{1} << 16)) Flush();
}

void CsvStreamWriter::Flush() {
  if (!buffer_.empty() && std::fwrite(buffer_.data(), 1, buffer_.size(), file_) != buffer_.size())
    failed_ = true;
  buffer_.clear();
}

void CsvStreamWriter::Finish() {
  if (file_ == nullptr) return;
  Flush();
  failed_ = std::fclose(file_) != 0 || failed_;
  file_ = nullptr;
  if (failed_) throw std::runtime_error("cannot write " + partial_.string());
  std::error_code ec;
  std::filesystem::rename(partial_, path_, ec);
  if (ec) throw std::runtime_error("cannot write " + path_.string() + ": " + ec.message());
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
