add_library(noctua_core STATIC
  error.cpp
  option_set.cpp
  parallel.cpp
  sha256.cpp)
target_include_directories(noctua_core PUBLIC ${CMAKE_SOURCE_DIR}/lib ${CMAKE_BINARY_DIR}/generated)
target_link_libraries(noctua_core PUBLIC nlohmann_json::nlohmann_json TBB::tbb opencv_core
                      PRIVATE OpenSSL::Crypto)
