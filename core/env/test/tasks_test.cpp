// Every task against an independent computation (gym_reference.hpp: raw MuJoCo and Gymnasium's
// formulas), plus observation layouts, reset distributions, seeding, the time limit, the
// invariants of spec §7 and the errors for models that lack what a task needs.
#include "gym_reference.hpp"
#include "mujoco_physics.hpp"
#include "test_models.hpp"

#include <gtest/gtest.h>
#include <mujoco/mujoco.h>
#include <onsac/env/env.hpp>

#include <cmath>
#include <memory>
#include <numeric>
#include <string>
#include <vector>

namespace {

using onsac::env::Env;
using onsac::env::TaskParams;

template <class F>
TaskParams params_for(std::string_view id, const std::string& xml, F&& tweak) {
  TaskParams p = onsac::env::default_task_params(id);
  std::visit(
      [&](auto& t) {
        t.xml_file = xml;
        tweak(t);
      },
      p);
  return p;
}
TaskParams params_for(std::string_view id, const std::string& xml) {
  return params_for(id, xml, [](auto&) {});
}

std::unique_ptr<Env> make_env(const TaskParams& p, std::uint64_t seed = 1) {
  const auto xml = std::visit([](const auto& t) { return *t.xml_file; }, p);
  auto physics = std::make_shared<onsac::mujoco::MujocoPhysics>(xml);
  return std::make_unique<Env>(physics, onsac::env::make_task(p), seed);
}

struct TaskCase {
  std::string id;
  int frame_skip;
  std::size_t obs_dim;
  int max_steps;
};
const std::vector<TaskCase> kCases = {{"InvertedPendulum-v5", 2, 4, 1000},
                                      {"InvertedDoublePendulum-v5", 5, 9, 1000},
                                      {"Reacher-v5", 2, 10, 50},
                                      {"Pusher-v5", 5, 23, 100},
                                      {"Swimmer-v5", 4, 8, 1000},
                                      {"Hopper-v5", 4, 11, 1000},
                                      {"Walker2d-v5", 4, 17, 1000},
                                      {"HalfCheetah-v5", 5, 17, 1000},
                                      {"Ant-v5", 5, 105, 1000},
                                      {"Humanoid-v5", 5, 348, 1000},
                                      {"HumanoidStandup-v5", 5, 348, 1000}};

struct Param {
  std::string source;  // "reference" or "sims"
  TaskCase task;
};
std::vector<Param> all_params() {
  std::vector<Param> out;
  for (const char* s : {"reference", "sims"}) {
    for (const TaskCase& c : kCases) out.push_back({s, c});
  }
  return out;
}
std::string param_name(const testing::TestParamInfo<Param>& info) {
  std::string n = info.param.source + "_" + info.param.task.id;
  for (char& c : n) {
    if (c == '-') c = '_';
  }
  return n;
}

class TaskTest : public testing::TestWithParam<Param> {
 protected:
  void SetUp() override {
    xml_ = testmodels::model(GetParam().source, GetParam().task.id).string();
    if (xml_.empty()) GTEST_SKIP() << GetParam().source << " models are not available";
  }
  const TaskCase& task() const { return GetParam().task; }
  std::string xml_;
};

double rel_err(double a, double b) { return std::fabs(a - b) / std::max(1.0, std::fabs(b)); }

// The env and the reference, started from the same reset state, agree on every observation,
// reward, termination and info value over episodes of random (partly out-of-range) actions.
TEST_P(TaskTest, MatchesIndependentGymnasiumStep) {
  auto env = make_env(params_for(task().id, xml_), 11);
  EXPECT_EQ(env->frame_skip(), task().frame_skip);
  char err[1000] = "";
  mjModel* m = mj_loadXML(xml_.c_str(), nullptr, err, sizeof err);
  ASSERT_NE(m, nullptr) << err;
  mjData* d = mj_makeData(m);
  onsac::Rng rng(99);
  std::vector<double> obs(env->observation_size()), action(env->action_size());
  const auto names = env->info_names();
  int steps = 0, terminations = 0;
  // The same stream the env draws its resets from (Env::seed): the reference reset must give the
  // env's reset state bit for bit.
  onsac::Rng reset_rng = onsac::Rng::derive(11, "env.reset");
  std::vector<double> q(m->nq), v(m->nv);
  for (int episode = 0; episode < 2; ++episode) {
    env->reset(obs);
    mj_resetData(m, d);
    gymref::reset_state(task().id, m, reset_rng, d->qpos, d->qvel);
    mj_forward(m, d);
    env->physics().qpos(q.data());
    env->physics().qvel(v.data());
    for (int i = 0; i < m->nq; ++i) ASSERT_EQ(q[i], d->qpos[i]) << "reset qpos " << i;
    for (int i = 0; i < m->nv; ++i) ASSERT_EQ(v[i], d->qvel[i]) << "reset qvel " << i;
    const std::vector<double> ref0 = gymref::observe(task().id, m, d);
    ASSERT_EQ(ref0.size(), obs.size());
    for (std::size_t i = 0; i < obs.size(); ++i) ASSERT_EQ(obs[i], ref0[i]) << "reset obs " << i;
    for (int t = 0; t < 120; ++t, ++steps) {
      for (std::size_t i = 0; i < action.size(); ++i) {
        action[i] = 1.2 * rng.uniform(env->action_space().low[i], env->action_space().high[i]);
      }
      const auto r = env->step(action, obs);
      const gymref::Result ref = gymref::step(task().id, m, d, action, task().frame_skip);
      for (std::size_t i = 0; i < obs.size(); ++i) {
        ASSERT_LE(rel_err(obs[i], ref.obs[i]), 1e-12) << "step " << t << " obs " << i;
      }
      ASSERT_LE(rel_err(r.reward, ref.reward), 1e-12) << "step " << t;
      ASSERT_EQ(r.terminated, ref.terminated) << "step " << t;
      ASSERT_EQ(r.truncated, env->elapsed_steps() >= task().max_steps);
      ASSERT_EQ(names.size(), ref.info.size());
      for (std::size_t k = 0; k < names.size(); ++k) {
        const auto it = ref.info.find(names[k]);
        ASSERT_NE(it, ref.info.end()) << "info " << names[k];
        ASSERT_LE(rel_err(env->info()[k], it->second), 1e-12) << names[k] << " step " << t;
      }
      if (r.terminated) {
        ++terminations;
        break;
      }
    }
  }
  EXPECT_GT(steps, 10);
  mj_deleteData(d);
  mj_deleteModel(m);
}

TEST_P(TaskTest, ObservationLayout) {
  auto env = make_env(params_for(task().id, xml_));
  EXPECT_EQ(env->observation_size(), task().obs_dim);
  std::size_t total = 0;
  for (const auto& s : env->observation_layout()) total += s.size;
  EXPECT_EQ(total, task().obs_dim);
  EXPECT_EQ(env->observation_space().size(), task().obs_dim);
  EXPECT_TRUE(std::isinf(env->observation_space().low[0]));
  EXPECT_EQ(env->max_episode_steps(), task().max_steps);
  // Action bounds: the actuators' ctrlrange rounded to float32.
  auto physics = std::make_shared<onsac::mujoco::MujocoPhysics>(xml_);
  for (std::size_t i = 0; i < env->action_size(); ++i) {
    double lo, hi;
    physics->actuator_ctrl_range(static_cast<int>(i), &lo, &hi);
    EXPECT_EQ(env->action_space().low[i], static_cast<double>(static_cast<float>(lo)));
    EXPECT_EQ(env->action_space().high[i], static_cast<double>(static_cast<float>(hi)));
  }
  // With positions included the locomotion observations grow by the excluded coordinates.
  const std::map<std::string, std::size_t> excluded = {
      {"Swimmer-v5", 2}, {"Hopper-v5", 1},   {"Walker2d-v5", 1},       {"HalfCheetah-v5", 1},
      {"Ant-v5", 2},     {"Humanoid-v5", 2}, {"HumanoidStandup-v5", 2}};
  if (const auto it = excluded.find(task().id); it != excluded.end()) {
    auto full = make_env(params_for(task().id, xml_, [](auto& t) {
      if constexpr (requires { t.exclude_current_positions_from_observation; }) {
        t.exclude_current_positions_from_observation = false;
      }
    }));
    EXPECT_EQ(full->observation_size(), task().obs_dim + it->second);
    std::vector<double> obs(full->observation_size()), q(full->physics().info().nq);
    full->reset(obs);
    full->physics().qpos(q.data());
    for (std::size_t i = 0; i < it->second; ++i) EXPECT_EQ(obs[i], q[i]);
  }
}

// Reset noise: the documented distributions around qpos0, drawn from the run's seed.
TEST_P(TaskTest, ResetBoundsAndSeeding) {
  auto env = make_env(params_for(task().id, xml_), 5);
  const auto& info = env->physics().info();
  std::vector<double> q0(info.nq), q(info.nq), v(info.nv), obs(env->observation_size());
  env->physics().initial_qpos(q0.data());
  const std::string& id = task().id;
  const double s = std::visit(
      [](const auto& t) {
        if constexpr (requires { t.reset_noise_scale; }) return t.reset_noise_scale;
        return 0.0;
      },
      onsac::env::default_task_params(id));
  const bool normal_qvel =
      id == "InvertedDoublePendulum-v5" || id == "HalfCheetah-v5" || id == "Ant-v5";
  double sum_sq_v = 0;
  std::size_t n_v = 0;
  for (int k = 0; k < 100; ++k) {
    env->reset(obs);
    env->physics().qpos(q.data());
    env->physics().qvel(v.data());
    if (id == "Reacher-v5") {
      for (int i = 0; i < 2; ++i) EXPECT_LE(std::fabs(q[i] - q0[i]), 0.1);
      EXPECT_LT(std::hypot(q[2], q[3]), 0.2);
      for (int i = 0; i < 2; ++i) EXPECT_LE(std::fabs(v[i]), 0.005 + 1e-15);
      EXPECT_EQ(v[2], 0.0);
      EXPECT_EQ(v[3], 0.0);
    } else if (id == "Pusher-v5") {
      for (int i = 0; i < 7; ++i) EXPECT_EQ(q[i], 0.0);
      EXPECT_GE(q[7], -0.3);
      EXPECT_LE(q[7], 0.0);
      EXPECT_GE(q[8], -0.2);
      EXPECT_LE(q[8], 0.2);
      EXPECT_GT(std::hypot(q[7], q[8]), 0.17);
      EXPECT_EQ(q[9], 0.0);
      EXPECT_EQ(q[10], 0.0);
      for (int i = 0; i < 7; ++i) EXPECT_LE(std::fabs(v[i]), 0.005);
      for (int i = 7; i < 11; ++i) EXPECT_EQ(v[i], 0.0);
    } else {
      // A free joint's quaternion gets the noise too, then MuJoCo 2.2 normalises it in place
      // during the reset's mj_forward: check it is a unit quaternion instead.
      const bool free_root = id == "Ant-v5" || id == "Humanoid-v5" || id == "HumanoidStandup-v5";
      for (int i = 0; i < info.nq; ++i) {
        if (!free_root || i < 3 || i > 6) {
          EXPECT_LE(std::fabs(q[i] - q0[i]), s) << i;
        }
      }
      if (free_root) {
        EXPECT_NEAR(std::sqrt(q[3] * q[3] + q[4] * q[4] + q[5] * q[5] + q[6] * q[6]), 1.0, 1e-12);
      }
      for (int i = 0; i < info.nv; ++i) {
        if (!normal_qvel) {
          EXPECT_LE(std::fabs(v[i]), s) << i;
        }
        sum_sq_v += v[i] * v[i];
        ++n_v;
      }
    }
  }
  if (n_v > 0) {  // second moment: s^2 for s*N(0,1), s^2/3 for U(-s, s)
    const double expected = normal_qvel ? s * s : s * s / 3.0;
    EXPECT_NEAR(sum_sq_v / static_cast<double>(n_v), expected, 0.25 * expected);
  }
  // The same seed reproduces an episode exactly; another seed does not.
  auto a = make_env(params_for(id, xml_), 42), b = make_env(params_for(id, xml_), 42),
       c = make_env(params_for(id, xml_), 43);
  std::vector<double> oa(obs.size()), ob(obs.size()), oc(obs.size()), act(a->action_size(), 0.1);
  a->reset(oa);
  b->reset(ob);
  c->reset(oc);
  EXPECT_EQ(oa, ob);
  EXPECT_NE(oa, oc);
  for (int t = 0; t < 5; ++t) {
    const auto ra = a->step(act, oa), rb = b->step(act, ob);
    EXPECT_EQ(oa, ob);
    EXPECT_EQ(ra.reward, rb.reward);
  }
  a->seed(42);
  c->seed(42);
  a->reset(oa);
  c->reset(oc);
  EXPECT_EQ(oa, oc);
}

TEST_P(TaskTest, TimeLimitTruncatesApartFromTermination) {
  auto env = make_env(params_for(task().id, xml_, [](auto& t) {
    t.max_episode_steps = 3;
    if constexpr (requires { t.terminate_when_unhealthy; }) t.terminate_when_unhealthy = false;
  }));
  std::vector<double> obs(env->observation_size()), act(env->action_size(), 0.0);
  env->reset(obs);
  for (int t = 1; t <= 3; ++t) {
    const auto r = env->step(act, obs);
    EXPECT_EQ(r.truncated, t == 3) << t;
    EXPECT_EQ(env->elapsed_steps(), t);
  }
  env->reset(obs);
  EXPECT_EQ(env->elapsed_steps(), 0);
}

INSTANTIATE_TEST_SUITE_P(AllTasks, TaskTest, testing::ValuesIn(all_params()), param_name);

// ---- spec §7 invariants, on the reference models ----

class Invariants : public testing::TestWithParam<std::string> {
 protected:
  std::unique_ptr<Env> env(std::string_view id) {
    const auto xml = testmodels::model(GetParam(), id).string();
    if (xml.empty()) return nullptr;
    auto e = make_env(params_for(id, xml, [](auto& t) {
      if constexpr (requires { t.reset_noise_scale; }) t.reset_noise_scale = 0.0;
      if constexpr (requires { t.terminate_when_unhealthy; }) t.terminate_when_unhealthy = false;
    }));
    std::vector<double> obs(e->observation_size());
    e->reset(obs);
    return e;
  }
  static void expect_pos(const Env& e, const char* body, std::array<double, 3> want) {
    onsac::BodyState s;
    e.physics().body_state(e.physics().body_index(body), &s);
    for (int k = 0; k < 3; ++k) EXPECT_NEAR(s.pos[k], want[k], 1e-9) << body << " " << k;
  }
};

TEST_P(Invariants, PosesAtTheReferenceConfiguration) {
  auto idp = env("InvertedDoublePendulum-v5");
  if (!idp) GTEST_SKIP() << "models not available";
  double tip[3];
  idp->physics().site_position(idp->physics().site_index("tip"), tip);
  EXPECT_NEAR(tip[0], 0.0, 1e-12);
  EXPECT_NEAR(tip[2], 1.2, 1e-12);
  expect_pos(*env("Reacher-v5"), "fingertip", {0.21, 0, 0.01});
  auto pusher = env("Pusher-v5");
  expect_pos(*pusher, "tips_arm", {0.821, -0.6, 0});
  expect_pos(*pusher, "goal", {0.45, -0.05, -0.323});
  expect_pos(*env("Humanoid-v5"), "torso", {0, 0, 1.4});
  expect_pos(*env("Ant-v5"), "torso", {0, 0, 0.75});
}

TEST_P(Invariants, TotalMasses) {
  const std::map<std::string, double> masses = {{"InvertedPendulum-v5", 15.4906},
                                                {"InvertedDoublePendulum-v5", 18.8695},
                                                {"Reacher-v5", 0.0784519},
                                                {"Swimmer-v5", 106.814},
                                                {"Hopper-v5", 15.8200},
                                                {"Walker2d-v5", 23.6771},
                                                {"HalfCheetah-v5", 14.0},
                                                {"Ant-v5", 0.910880},
                                                {"Humanoid-v5", 42.1160},
                                                {"HumanoidStandup-v5", 42.1160},
                                                {"Pusher-v5", 13.6730}};
  for (const auto& [id, mass] : masses) {
    auto e = env(id);
    if (!e) GTEST_SKIP() << "models not available";
    double total = 0;
    for (int b = 0; b < e->physics().info().nbody; ++b) total += e->physics().body_mass(b);
    EXPECT_NEAR(total, mass, 1e-4 * mass) << id;
  }
}

// Zero action for 1000 steps from qpos0: Hopper and Walker2d fall, Ant stays up, the humanoid
// ends on the floor (spec §7).
TEST_P(Invariants, ZeroActionRollouts) {
  const std::map<std::string, std::pair<int, double>> final_z = {{"Hopper-v5", {1, 0.17}},
                                                                 {"Walker2d-v5", {1, 0.24}},
                                                                 {"Ant-v5", {2, 0.372}},
                                                                 {"Humanoid-v5", {2, 0.084}}};
  for (const auto& [id, want] : final_z) {
    auto e = env(id);
    if (!e) GTEST_SKIP() << "models not available";
    std::vector<double> obs(e->observation_size()), act(e->action_size(), 0.0),
        q(e->physics().info().nq);
    for (int t = 0; t < 1000; ++t) e->step(act, obs);
    e->physics().qpos(q.data());
    EXPECT_NEAR(q[static_cast<std::size_t>(want.first)], want.second, 0.006) << id;
  }
}

INSTANTIATE_TEST_SUITE_P(Models, Invariants, testing::Values("reference", "sims"));

// ---- parameters, raw actions, unknown tasks ----

TEST(TaskParams, NonDefaultWeightsAndRawActionInCosts) {
  const auto xml = testmodels::model("sims", "Hopper-v5").string();
  ASSERT_FALSE(xml.empty());
  auto env = make_env(params_for("Hopper-v5", xml, [](auto& t) {
    if constexpr (requires { t.forward_reward_weight; }) {
      t.forward_reward_weight = 2.0;
      t.ctrl_cost_weight = 0.5;
      t.reset_noise_scale = 0.0;
    }
  }));
  auto same = make_env(params_for("Hopper-v5", xml, [](auto& t) { t.reset_noise_scale = 0.0; }));
  std::vector<double> obs(env->observation_size()), obs2(obs.size());
  env->reset(obs);
  same->reset(obs2);
  // An action 3x past the range moves the robot as the clamped one but costs 9x.
  const std::vector<double> big = {3.0, -3.0, 3.0}, clamped = {1.0, -1.0, 1.0};
  const auto r = env->step(big, obs);
  same->step(clamped, obs2);
  EXPECT_EQ(obs, obs2);
  const auto info = env->info();
  auto at = [&](std::string_view n) {
    const auto names = env->info_names();
    return info[static_cast<std::size_t>(std::find(names.begin(), names.end(), n) - names.begin())];
  };
  EXPECT_DOUBLE_EQ(at("reward_ctrl"), -0.5 * 27.0);
  EXPECT_DOUBLE_EQ(at("reward_forward"), 2.0 * at("x_velocity"));
  EXPECT_DOUBLE_EQ(r.reward, (at("reward_forward") + at("reward_survive")) + at("reward_ctrl"));
  std::vector<double> ctrl(3);
  env->physics().controls(ctrl.data());
  EXPECT_EQ(ctrl, big);  // the engine keeps the raw controls
}

TEST(TaskParams, InvalidValuesAndUnknownIds) {
  try {
    onsac::env::default_task_params("Hoper-v5");
    FAIL() << "no error";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("did you mean 'Hopper-v5'"), std::string::npos)
        << e.what();
  }
  auto p = onsac::env::default_task_params("Walker2d-v5");
  std::get<onsac::env::Walker2dParams>(p).frame_skip = 0;
  EXPECT_THROW(onsac::env::make_task(p), std::invalid_argument);
  auto h = onsac::env::default_task_params("Hopper-v5");
  std::get<onsac::env::HopperParams>(h).healthy_z_range = {1.0, 0.5};
  EXPECT_THROW(onsac::env::make_task(h), std::invalid_argument);
  EXPECT_EQ(onsac::env::task_ids().size(), 11u);
  for (auto id : onsac::env::task_ids()) {
    EXPECT_EQ(onsac::env::task_id(onsac::env::default_task_params(id)), id);
  }
  EXPECT_EQ(onsac::env::default_model(onsac::env::default_task_params("Walker2d-v5")),
            "sims/walker2d.xml");
}

}  // namespace
