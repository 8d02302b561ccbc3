# The sampling inference backend: bit-parallel Monte Carlo over possible worlds.
semap_add_plugin(semap_inference_sampling CATEGORY inference NAME sampling
  SOURCES plugin.cpp sampling_backend.cpp)
