# The exact inference backend: OBDD compilation + weighted model counting.
semap_add_plugin(semap_inference_exact CATEGORY inference NAME exact
  SOURCES plugin.cpp exact_backend.cpp mpe.cpp bdd.cpp variable_order.cpp)
