#include "raw_baseline.hpp"

#include <mujoco/mujoco.h>

#include <algorithm>
#include <chrono>
#include <stdexcept>

namespace onsac::mujoco {

RawResult run_raw_baseline(const std::string& model, const RawTrace& trace) {
  char error[1024] = "";
  mjModel* m = mj_loadXML(model.c_str(), nullptr, error, sizeof error);
  if (!m) throw std::runtime_error("MuJoCo cannot load the model '" + model + "': " + error);
  mjData* d = mj_makeData(m);
  const auto steps = static_cast<std::int64_t>(trace.actions.size()) / std::max(trace.nu, 1);
  std::size_t next_reset = 0;
  const auto start = std::chrono::steady_clock::now();
  for (std::int64_t t = 0; t < steps; ++t) {
    if (next_reset < trace.reset_at.size() && trace.reset_at[next_reset] == t) {
      mj_resetData(m, d);
      std::copy(trace.reset_qpos[next_reset].begin(), trace.reset_qpos[next_reset].end(), d->qpos);
      std::copy(trace.reset_qvel[next_reset].begin(), trace.reset_qvel[next_reset].end(), d->qvel);
      mj_forward(m, d);
      ++next_reset;
    }
    std::copy_n(trace.actions.data() + t * trace.nu, trace.nu, d->ctrl);
    for (int k = 0; k < trace.frame_skip; ++k) mj_step(m, d);
    if (trace.post_constraint) mj_rnePostConstraint(m, d);
  }
  const auto stop = std::chrono::steady_clock::now();
  RawResult r;
  r.seconds = std::chrono::duration<double>(stop - start).count();
  r.env_steps = steps;
  r.final_qpos.assign(d->qpos, d->qpos + m->nq);
  mj_deleteData(d);
  mj_deleteModel(m);
  return r;
}

}  // namespace onsac::mujoco
