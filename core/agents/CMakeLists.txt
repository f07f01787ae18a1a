# Learning algorithms. common/: pieces any agent may use (replay buffer, action rescaling,
# checkpointed random streams); one folder per algorithm, each a static library whose factory
# cli/algorithms.cpp maps an `algorithm = "..."` name to.
add_subdirectory(common)
add_subdirectory(onsac)
add_subdirectory(ppo)
add_subdirectory(random)
