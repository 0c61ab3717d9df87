# Debian's Ipopt 3.11.9 ships no CMake config: make an imported target from its header and library.
find_path(IPOPT_INCLUDE_DIR NAMES IpTNLP.hpp PATH_SUFFIXES coin coin-or)
find_library(IPOPT_LIBRARY NAMES ipopt)
include(FindPackageHandleStandardArgs)
find_package_handle_standard_args(Ipopt REQUIRED_VARS IPOPT_LIBRARY IPOPT_INCLUDE_DIR)
if(Ipopt_FOUND AND NOT TARGET Ipopt::ipopt)
  add_library(Ipopt::ipopt UNKNOWN IMPORTED)
  set_target_properties(Ipopt::ipopt PROPERTIES
    IMPORTED_LOCATION "${IPOPT_LIBRARY}"
    INTERFACE_INCLUDE_DIRECTORIES "${IPOPT_INCLUDE_DIR}"
    # Without HAVE_CSTDDEF, Ipopt 3.11's IpoptConfig checks stop with an #error.
    INTERFACE_COMPILE_DEFINITIONS "HAVE_CSTDDEF")
endif()
