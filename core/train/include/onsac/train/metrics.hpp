// Metrics of a run, as CSV (metrics.csv) and JSON lines (metrics.jsonl) in the run directory.
//
// The columns are fixed when the log is opened; a row gives a value (or NaN = empty) per column.
// The first column is the x-axis counter (env steps). On resume the log is reopened with the
// checkpoint's counter: rows written after that checkpoint (by the run that crashed) are dropped,
// so a resumed run's files equal those of an uninterrupted one. Every row is flushed.
#pragma once

#include <cstdint>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

namespace onsac::train {

class MetricsLog {
 public:
  MetricsLog() = default;
  // Creates (or, with resume_counter >= 0, truncates to rows with counter <= resume_counter) the
  // two files in `dir`. Throws std::runtime_error naming the file on I/O errors.
  MetricsLog(const std::filesystem::path& dir, std::vector<std::string> columns,
             std::int64_t resume_counter = -1);

  const std::vector<std::string>& columns() const { return columns_; }
  // Index of a column; throws std::out_of_range for an unknown name (a programming error).
  std::size_t column(const std::string& name) const;

  // One row; values.size() == columns().size(). NaN is an empty CSV cell; a
  // non-finite value is null in JSON.
  void write(const std::vector<double>& values);

 private:
  std::vector<std::string> columns_;
  std::filesystem::path csv_path_, jsonl_path_;
  std::ofstream csv_, jsonl_;
};

// Shortest decimal text that reads back to the same double ("nan", "inf" as such).
std::string format_double(double x);

}  // namespace onsac::train
