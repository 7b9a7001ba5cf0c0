# All dependencies come from Debian packages through find_package; nothing is downloaded.
# A missing package stops configuration with the name of the Debian package to install
# (scripts/bootstrap.sh installs them all).

macro(hil_require NAME DEBIAN_PACKAGE)
  find_package(${NAME} ${ARGN} QUIET)
  if(NOT ${NAME}_FOUND)
    message(FATAL_ERROR
      "${NAME} not found: install the Debian package '${DEBIAN_PACKAGE}' "
      "(apt-get install ${DEBIAN_PACKAGE}), or run scripts/bootstrap.sh.")
  endif()
endmacro()

hil_require(Eigen3 libeigen3-dev NO_MODULE)
hil_require(SUNDIALS libsundials-dev)
find_package(PkgConfig QUIET)
if(NOT PkgConfig_FOUND)
  message(FATAL_ERROR "pkg-config not found: install the Debian package 'pkg-config'.")
endif()
pkg_check_modules(LIBZMQ QUIET IMPORTED_TARGET libzmq)
if(NOT LIBZMQ_FOUND)
  message(FATAL_ERROR "ZeroMQ (libzmq) not found: install the Debian package 'libzmq3-dev'.")
endif()
hil_require(cppzmq cppzmq-dev)
hil_require(Protobuf "libprotobuf-dev protobuf-compiler")
hil_require(verilator verilator HINTS $ENV{VERILATOR_ROOT} /usr/share/verilator)
hil_require(GTest "libgtest-dev libgmock-dev")
hil_require(yaml-cpp libyaml-cpp-dev)
hil_require(nlohmann_json nlohmann-json3-dev)
hil_require(CLI11 libcli11-dev)
hil_require(OpenSSL libssl-dev)
hil_require(Threads libc6-dev)

if(NOT Protobuf_PROTOC_EXECUTABLE)
  message(FATAL_ERROR "protoc not found: install the Debian package 'protobuf-compiler'.")
endif()

find_package(benchmark QUIET)  # optional: only the micro-benchmarks need it (libbenchmark-dev)
