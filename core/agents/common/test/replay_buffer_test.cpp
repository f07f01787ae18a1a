#include <onsac/agents/common/replay_buffer.hpp>

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

namespace onsac::agents {
namespace {

// Transition n has obs (n, -n), action 10n, reward 100n, next obs (n + 0.5, 0), mask n % 2.
void add(ReplayBuffer& b, int n) {
  const float obs[2] = {static_cast<float>(n), static_cast<float>(-n)};
  const float next[2] = {static_cast<float>(n) + 0.5f, 0.0f};
  const float act[1] = {10.0f * static_cast<float>(n)};
  b.add(obs, act, 100.0f * static_cast<float>(n), next, static_cast<float>(n % 2));
}
void expect_transition(const ReplayBuffer& b, std::size_t slot, int n) {
  EXPECT_EQ(b.obs(slot)[0], static_cast<float>(n));
  EXPECT_EQ(b.obs(slot)[1], static_cast<float>(-n));
  EXPECT_EQ(b.next_obs(slot)[0], static_cast<float>(n) + 0.5f);
  EXPECT_EQ(b.action(slot)[0], 10.0f * static_cast<float>(n));
  EXPECT_EQ(b.reward(slot), 100.0f * static_cast<float>(n));
  EXPECT_EQ(b.mask(slot), static_cast<float>(n % 2));
}

TEST(ReplayBuffer, KeepsTheNewestTransitionsFirstInFirstOut) {
  ReplayBuffer b(4, 2, 1);
  EXPECT_TRUE(b.empty());
  for (int n = 0; n < 3; ++n) add(b, n);
  EXPECT_EQ(b.size(), 3u);
  for (std::size_t age = 0; age < 3; ++age)
    expect_transition(b, b.slot_of_age(age), static_cast<int>(age));
  for (int n = 3; n < 10; ++n) add(b, n);  // transitions 0..5 are overwritten, oldest first
  EXPECT_EQ(b.size(), 4u);
  for (std::size_t age = 0; age < 4; ++age)
    expect_transition(b, b.slot_of_age(age), 6 + static_cast<int>(age));
  b.clear();
  EXPECT_EQ(b.size(), 0u);
  add(b, 42);
  expect_transition(b, b.slot_of_age(0), 42);
}

TEST(ReplayBuffer, SamplesUniformlyWithReplacementFromTheFilledPart) {
  ReplayBuffer b(100, 1, 1);
  const float x[1] = {0};
  for (int n = 0; n < 5; ++n) b.add(x, x, 0, x, 1);
  Rng rng(3), same(3);
  std::vector<std::uint32_t> s(50'000);
  b.sample(rng, s);
  // The draws are rng.below(size()) in order (the independent stream gives the same slots).
  for (std::size_t i = 0; i < 100; ++i) EXPECT_EQ(s[i], same.below(5));
  std::vector<int> count(5, 0);
  for (auto v : s) {
    ASSERT_LT(v, 5u);
    ++count[v];
  }
  // Each slot 10000 times in expectation, sd sqrt(50000 * 0.2 * 0.8) = 89.4: within 5 sd.
  for (int c : count) EXPECT_NEAR(c, 10'000, 450);
  // With replacement: 6 draws from 5 slots repeat one, and repeats are common in a batch of 5.
  std::vector<std::uint32_t> small(5);
  int with_repeat = 0;
  for (int t = 0; t < 200; ++t) {
    b.sample(rng, small);
    std::vector<int> seen(5, 0);
    bool rep = false;
    for (auto v : small) rep |= seen[v]++ > 0;
    with_repeat += rep;
  }
  // P(no repeat) = 5!/5^5 = 0.0384: about 192 of 200 batches repeat a slot.
  EXPECT_GT(with_repeat, 170);
}

TEST(ReplayBuffer, CheckpointRestoresContentAndWritePosition) {
  for (int filled : {3, 11}) {  // partly filled, and wrapped around
    ReplayBuffer a(5, 2, 1), b(5, 2, 1);
    for (int n = 0; n < filled; ++n) add(a, n);
    train::Checkpoint c;
    a.save(c, "rb");
    b.load(c, "rb");
    ASSERT_EQ(b.size(), a.size());
    for (std::size_t age = 0; age < a.size(); ++age)
      expect_transition(b, b.slot_of_age(age),
                        filled - static_cast<int>(a.size()) + static_cast<int>(age));
    add(a, 99);
    add(b, 99);
    for (std::size_t age = 0; age < a.size(); ++age)
      EXPECT_EQ(a.slot_of_age(age), b.slot_of_age(age));
    expect_transition(b, b.slot_of_age(b.size() - 1), 99);
  }
}

TEST(ReplayBuffer, CheckpointOfAnotherShapeIsRejected) {
  ReplayBuffer a(5, 2, 1), b(6, 2, 1), c(5, 3, 1);
  add(a, 1);
  train::Checkpoint ck;
  a.save(ck, "rb");
  EXPECT_THROW(b.load(ck, "rb"), train::CheckpointError);
  EXPECT_THROW(c.load(ck, "rb"), train::CheckpointError);
  EXPECT_THROW(ReplayBuffer(0, 1, 1), std::invalid_argument);
}

}  // namespace
}  // namespace onsac::agents
