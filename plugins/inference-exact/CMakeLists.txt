# The exact inference backend: OBDD or d-DNNF compilation + weighted model counting.
semap_add_plugin(semap_inference_exact CATEGORY inference NAME exact
  SOURCES plugin.cpp exact_backend.cpp mpe.cpp bdd.cpp variable_order.cpp ddnnf.cpp ddnnf_backend.cpp)
find_package(Threads REQUIRED)
target_link_libraries(semap_inference_exact PRIVATE Threads::Threads)
