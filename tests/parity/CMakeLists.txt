# Parity of the project's MJCF models (sims/) with Gymnasium's model files, and the model facts of
# shared/spec/gymnasium-v5-tasks.md. Needs only MuJoCo; the reference comparison skips itself when
# ../shared/reference/gymnasium-mujoco-assets is absent.
onsac_add_gtest(onsac_model_parity_test
  SOURCES model_parity_test.cpp
  LIBRARIES mujoco::mujoco
  LABELS unit)
