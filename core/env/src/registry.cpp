#include "tasks.hpp"

#include <onsac/env/env.hpp>

#include <algorithm>
#include <array>
#include <stdexcept>
#include <string>
#include <utility>

namespace onsac::env {
namespace {

template <std::size_t... I>
constexpr std::array<std::string_view, sizeof...(I)> ids(std::index_sequence<I...>) {
  return {std::variant_alternative_t<I, TaskParams>::kId...};
}
constexpr auto kIds = ids(std::make_index_sequence<std::variant_size_v<TaskParams>>{});

template <std::size_t I = 0>
TaskParams params_at(std::size_t index) {
  if constexpr (I < std::variant_size_v<TaskParams>) {
    if (index == I) return TaskParams(std::in_place_index<I>);
    return params_at<I + 1>(index);
  } else {
    throw std::logic_error("task index out of range");
  }
}

std::size_t edit_distance(std::string_view a, std::string_view b) {
  std::vector<std::size_t> row(b.size() + 1);
  for (std::size_t j = 0; j <= b.size(); ++j) row[j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i) {
    std::size_t diag = row[0];
    row[0] = i;
    for (std::size_t j = 1; j <= b.size(); ++j) {
      const std::size_t up = row[j];
      const bool same = std::tolower(static_cast<unsigned char>(a[i - 1])) ==
                        std::tolower(static_cast<unsigned char>(b[j - 1]));
      row[j] = std::min({row[j] + 1, row[j - 1] + 1, diag + (same ? 0 : 1)});
      diag = up;
    }
  }
  return row[b.size()];
}

}  // namespace

std::span<const std::string_view> task_ids() noexcept { return kIds; }

TaskParams default_task_params(std::string_view id) {
  for (std::size_t i = 0; i < kIds.size(); ++i) {
    if (kIds[i] == id) return params_at(i);
  }
  std::string_view nearest = kIds[0];
  for (std::string_view k : kIds) {
    if (edit_distance(id, k) < edit_distance(id, nearest)) nearest = k;
  }
  std::string msg = "unknown task '";
  msg.append(id).append("'; did you mean '").append(nearest).append("'? Known tasks:");
  for (std::string_view k : kIds) msg.append(" ").append(k);
  throw std::invalid_argument(msg);
}

std::string_view task_id(const TaskParams& params) noexcept {
  return std::visit([](const auto& p) { return std::remove_cvref_t<decltype(p)>::kId; }, params);
}

std::string default_model(const TaskParams& params) {
  return std::visit(
      [](const auto& p) {
        std::string path = "sims/";
        path.append(std::remove_cvref_t<decltype(p)>::kModelFile);
        return path;
      },
      params);
}

std::unique_ptr<Task> make_task(const TaskParams& params) {
  return std::visit([](const auto& p) { return detail::make(p); }, params);
}

}  // namespace onsac::env
