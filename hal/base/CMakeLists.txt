# hal/base: allocation-free vocabulary. Depends on nothing. The generated parameter defaults
# (hal/base/param_defaults.hpp, cmake/params.cmake) are found through it.
gk_library(gk_hal_base INTERFACE)
target_include_directories(gk_hal_base INTERFACE ${GK_GEN_DIR})
