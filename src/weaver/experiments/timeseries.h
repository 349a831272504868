#pragma once
/// Column-oriented time series of a run (`timeseries.csv`: header row of names, one row per
/// logged sample).

#include <algorithm>
#include <cstddef>
#include <cstdio>
#include <filesystem>
#include <string>
#include <vector>

namespace weaver::experiments {

/// Named columns of doubles, one row per logged tick.
class Timeseries {
 public:
  Timeseries() = default;
  /// Empty series with these column names.
  explicit Timeseries(std::vector<std::string> names);

  /// Column names in order.
  const std::vector<std::string>& names() const { return names_; }
  /// Number of rows.
  std::size_t rows() const { return columns_.empty() ? 0 : columns_[0].size(); }
  /// Appends one row; `values` must have one entry per column.
  void Append(const std::vector<double>& values);
  /// Column by name; throws std::out_of_range if absent.
  const std::vector<double>& Column(const std::string& name) const;
  /// Whether a column of this name exists.
  bool Has(const std::string& name) const;

  /// Keeps rows 0, 2, 4, ... and drops the others (RateHalver).
  void DropOddRows();

  /// Header row of names, then one row per sample (full precision).
  std::string ToCsv() const;
  /// Parses CSV text; throws std::runtime_error naming the line on malformed input.
  static Timeseries FromCsv(const std::string& text);

 private:
  std::vector<std::string> names_;
  std::vector<std::vector<double>> columns_;
};

/// Appends the CSV line of one row to `out` in the format of Timeseries::ToCsv (%.7g, "nan" for
/// a non-finite value, '\n' at the end).
void AppendCsvRow(const double* values, std::size_t n, std::string* out);

/// A CSV file written row by row while a run logs, so that no row has to stay in memory: the
/// header and rows go to `.NAME.partial` beside `path`, and Finish renames it to `path`. A
/// reader never sees a half `path`; a process that dies before Finish leaves only the hidden
/// partial file.
class CsvStreamWriter {
 public:
  /// Opens the partial file and writes the header. Throws std::runtime_error naming the path
  /// when it cannot be created.
  CsvStreamWriter(std::filesystem::path path, const std::vector<std::string>& names);
  ~CsvStreamWriter();
  CsvStreamWriter(const CsvStreamWriter&) = delete;
  CsvStreamWriter& operator=(const CsvStreamWriter&) = delete;

  /// Appends one row (one value per column; buffered, written in blocks).
  void Append(const std::vector<double>& values);
  /// Flushes, closes and renames the file to its final path; later calls do nothing. Throws
  /// std::runtime_error naming the path when a write failed.
  void Finish();
  /// The partial file written until Finish.
  const std::filesystem::path& partial_path() const { return partial_; }

 private:
  void Flush();

  std::filesystem::path path_;
  std::filesystem::path partial_;
  std::size_t columns_ = 0;
  std::FILE* file_ = nullptr;
  std::string buffer_;
  bool failed_ = false;
};

/// Bounds the rows kept of a series sampled on a regular grid (a fixed frame or log rate) by
/// halving its rate: rows are offered one by one and the kept ones stay on a grid of every
/// stride()-th offered row. When max_rows rows are kept, the caller drops every second one
/// (rows 1, 3, 5, ...) and the stride doubles, so the kept rows stay evenly spaced: a run of
/// any length keeps between max_rows / 2 and max_rows rows, at base rate / stride().
class RateHalver {
 public:
  /// `max_rows`: 0 keeps every row; otherwise rounded down to an even number, at least 2.
  explicit RateHalver(std::size_t max_rows = 0)
      : max_rows_(max_rows == 0 ? 0 : std::max<std::size_t>(2, max_rows - max_rows % 2)) {}
  /// Call once per offered row: whether it is kept.
  bool Offer() { return offered_++ % stride_ == 0; }
  /// Call after appending a kept row, with the number of rows now kept: true when the caller
  /// must drop every second row now (the stride has then doubled).
  bool Full(std::size_t kept_rows) {
    if (max_rows_ == 0 || kept_rows < max_rows_) return false;
    stride_ *= 2;
    return true;
  }
  /// Offered rows per kept row (1, 2, 4, ...).
  std::size_t stride() const { return stride_; }
  /// The bound (0: none).
  std::size_t max_rows() const { return max_rows_; }

 private:
  std::size_t max_rows_ = 0;
  std::size_t stride_ = 1;
  std::size_t offered_ = 0;
};

/// Keeps the rows 0, 2, 4, ... of a row-major block of `row_size` values per row.
template <class T>
void DropOddRows(std::vector<T>* values, std::size_t row_size) {
  const std::size_t rows = row_size == 0 ? 0 : values->size() / row_size;
  std::size_t kept = 0;
  for (std::size_t r = 0; r < rows; r += 2, ++kept) {
    std::copy_n(values->begin() + static_cast<std::ptrdiff_t>(r * row_size), row_size,
                values->begin() + static_cast<std::ptrdiff_t>(kept * row_size));
  }
  values->resize(kept * row_size);
}

}  // namespace weaver::experiments
