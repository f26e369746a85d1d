# Every dependency is a Debian package installed by scripts/install-deps.sh.
# A missing one stops the configure step with the package to install.
function(noctua_require found_var what package)
  if(NOT ${found_var})
    message(FATAL_ERROR "Noctua needs ${what}: install the Debian package '${package}' "
                        "(or run scripts/install-deps.sh).")
  endif()
endfunction()

find_package(OpenCV 4.5 QUIET COMPONENTS core imgproc imgcodecs calib3d features2d)
# Only the modules Noctua uses: the full list drags in GUI and video stacks.
set(NOCTUA_OPENCV_LIBS opencv_core opencv_imgproc opencv_imgcodecs opencv_calib3d opencv_features2d)
noctua_require(OpenCV_FOUND "OpenCV >= 4.5" libopencv-dev)
# ChArUco targets (noctua-calibrate) need the contrib aruco module.
find_package(OpenCV 4.5 QUIET COMPONENTS aruco)
noctua_require(OpenCV_aruco_FOUND "OpenCV contrib (aruco)" libopencv-contrib-dev)
set(NOCTUA_OPENCV_CONTRIB_LIBS opencv_aruco)
# pkg-config rather than OpenImageIO's CMake package: Debian's references the
# command-line tools (openimageio-tools), which a library user does not need.
find_package(PkgConfig QUIET)
noctua_require(PkgConfig_FOUND "pkg-config" pkg-config)
pkg_check_modules(OIIO QUIET IMPORTED_TARGET OpenImageIO)
noctua_require(OIIO_FOUND "OpenImageIO" libopenimageio-dev)
find_package(CLI11 QUIET CONFIG)
noctua_require(CLI11_FOUND "CLI11" libcli11-dev)
find_package(nlohmann_json 3.9 QUIET CONFIG)
noctua_require(nlohmann_json_FOUND "nlohmann-json" nlohmann-json3-dev)
find_package(TBB QUIET CONFIG)
noctua_require(TBB_FOUND "oneTBB" libtbb-dev)
find_package(Eigen3 3.3 QUIET CONFIG)
noctua_require(Eigen3_FOUND "Eigen3" libeigen3-dev)
find_package(OpenSSL QUIET)
noctua_require(OPENSSL_FOUND "OpenSSL libcrypto (sha256 of inputs)" libssl-dev)
find_package(ZLIB QUIET)
noctua_require(ZLIB_FOUND "zlib (PNG structure checks)" zlib1g-dev)
find_package(GTest QUIET CONFIG)
noctua_require(GTest_FOUND "GoogleTest" libgtest-dev)
find_package(benchmark QUIET CONFIG)
noctua_require(benchmark_FOUND "Google Benchmark" libbenchmark-dev)
# Boykov-Kolmogorov max-flow (noctua-detect's min s-t cut segmentation).
pkg_check_modules(MAXFLOW QUIET IMPORTED_TARGET maxflow)
noctua_require(MAXFLOW_FOUND "maxflow (Boykov-Kolmogorov max-flow)" libmaxflow-dev)
# OctoMap (liboctomap-dev) is optional: the reference of the grid benchmark and of
# the occupancy agreement test, which skip loudly without it.
find_package(octomap QUIET CONFIG)
if(octomap_FOUND)
  message(STATUS "OctoMap ${OCTOMAP_VERSION}: grid benchmark and agreement test enabled")
else()
  message(STATUS "OctoMap not found (liboctomap-dev): grid benchmark and agreement test skip")
endif()
# noctua-capture: Aravis (GigE Vision / USB3 Vision) and V4L2 through libv4l2.
pkg_check_modules(ARAVIS QUIET IMPORTED_TARGET aravis-0.8)
noctua_require(ARAVIS_FOUND "Aravis 0.8 (GigE Vision / USB3 Vision cameras)" libaravis-dev)
pkg_check_modules(LIBV4L2 QUIET IMPORTED_TARGET libv4l2)
noctua_require(LIBV4L2_FOUND "libv4l2 (V4L2 cameras)" libv4l-dev)
# libjpeg(-turbo) decodes V4L2 motion JPEG: unlike cv::imdecode it reports a
# truncated or corrupt frame (a warning) instead of returning a grey-filled image.
find_package(JPEG QUIET)
noctua_require(JPEG_FOUND "libjpeg (V4L2 MJPG frames)" libjpeg-dev)
find_package(Threads REQUIRED)
