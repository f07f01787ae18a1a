#include <onsac/train/metrics.hpp>

#include <onsac/train/checkpoint.hpp>

#include <algorithm>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstring>
#include <sstream>
#include <stdexcept>

namespace onsac::train {
namespace fs = std::filesystem;

std::string format_double(double x) {
  char buf[64];
  const auto r = std::to_chars(buf, buf + sizeof buf, x);
  return std::string(buf, r.ptr);
}

namespace {

// Keeps the header and the whole rows (as many fields as the header) whose first field (the
// counter) is <= limit; a row torn by a crash or a full disk is dropped. Rewritten atomically.
void truncate_csv(const fs::path& file, std::int64_t limit) {
  std::ifstream in(file);
  if (!in) return;
  std::string header, line, kept;
  std::getline(in, header);
  const auto fields = [](const std::string& l) { return std::count(l.begin(), l.end(), ',') + 1; };
  while (std::getline(in, line) && !in.eof()) {  // a last line without its newline is torn
    if (fields(line) != fields(header)) continue;
    const std::string first = line.substr(0, line.find(','));
    double counter = 0;
    const auto r = std::from_chars(first.data(), first.data() + first.size(), counter);
    if (r.ec == std::errc() && counter <= static_cast<double>(limit)) kept += line + "\n";
  }
  in.close();
  write_file_atomically(file, header + "\n" + kept);
}

void truncate_jsonl(const fs::path& file, const std::string& first_key, std::int64_t limit) {
  std::ifstream in(file);
  if (!in) return;
  std::string line, kept;
  const std::string prefix = "{\"" + first_key + "\":";
  while (std::getline(in, line) && !in.eof()) {
    if (line.rfind(prefix, 0) != 0 || line.back() != '}') continue;
    const char* p = line.data() + prefix.size();
    double counter = 0;
    const auto r = std::from_chars(p, line.data() + line.size(), counter);
    if (r.ec == std::errc() && counter <= static_cast<double>(limit)) kept += line + "\n";
  }
  in.close();
  write_file_atomically(file, kept);
}

}  // namespace

MetricsLog::MetricsLog(const fs::path& dir, std::vector<std::string> columns,
                       std::int64_t resume_counter)
    : columns_(std::move(columns)),
      csv_path_(dir / "metrics.csv"),
      jsonl_path_(dir / "metrics.jsonl") {
  if (columns_.empty()) throw std::invalid_argument("MetricsLog needs at least one column");
  const bool resume = resume_counter >= 0 && fs::exists(csv_path_);
  if (resume) {
    truncate_csv(csv_path_, resume_counter);
    truncate_jsonl(jsonl_path_, columns_[0], resume_counter);
  }
  csv_.open(csv_path_, resume ? std::ios::app : std::ios::trunc);
  jsonl_.open(jsonl_path_, resume ? std::ios::app : std::ios::trunc);
  if (!csv_) throw std::runtime_error("cannot open " + csv_path_.string() + " for writing");
  if (!jsonl_) throw std::runtime_error("cannot open " + jsonl_path_.string() + " for writing");
  if (!resume) {
    for (std::size_t i = 0; i < columns_.size(); ++i) csv_ << (i ? "," : "") << columns_[i];
    csv_ << "\n";
    csv_.flush();
  }
}

std::size_t MetricsLog::column(const std::string& name) const {
  for (std::size_t i = 0; i < columns_.size(); ++i)
    if (columns_[i] == name) return i;
  throw std::out_of_range("no metrics column '" + name + "'");
}

void MetricsLog::write(const std::vector<double>& values) {
  if (values.size() != columns_.size())
    throw std::invalid_argument("metrics row has " + std::to_string(values.size()) +
                                " values for " + std::to_string(columns_.size()) + " columns");
  std::string csv, json = "{";
  for (std::size_t i = 0; i < values.size(); ++i) {
    const double v = values[i];
    if (i) csv += ",";
    if (!std::isnan(v)) csv += format_double(v);  // inf stays "inf" in CSV
    if (i) json += ",";
    json += "\"" + columns_[i] + "\":";
    json += std::isfinite(v) ? format_double(v) : "null";  // JSON has no inf/nan
  }
  json += "}";
  csv_ << csv << "\n";
  jsonl_ << json << "\n";
  errno = 0;
  csv_.flush();
  jsonl_.flush();
  if (!csv_ || !jsonl_) {
    const int err = errno;
    throw std::runtime_error("cannot write " + (!csv_ ? csv_path_ : jsonl_path_).string() + ": " +
                             (err ? std::strerror(err) : "write error") +
                             (err == ENOSPC ? " (the disk is full)" : ""));
  }
}

}  // namespace onsac::train
