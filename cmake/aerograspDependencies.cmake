# Finds the third-party dependencies of aerograsp and gives each one a stable target name.
#
# Included both by the top-level CMakeLists.txt and by the installed aerograspConfig.cmake, so
# that the library and its consumers resolve the dependencies the same way:
#   Eigen3::Eigen       Eigen 3.3+ (its own CMake config, libeigen3-dev)
#   aerograsp::nlopt    NLopt: whichever of NLopt::nlopt_cxx / NLopt::nlopt the NLopt config
#                       defines (Debian ships two configs, both named NLopt, and which one
#                       find_package picks depends on the CMake version), else a plain
#                       header + library search
#   Boost::headers      Boost headers (odeint is header-only): Boost's own CMake config, else
#                       CMake's FindBoost module (removed in CMake 4, policy CMP0167), else a
#                       plain header search
#
# Sets AEROGRASP_DEPENDENCIES_FOUND and, on failure, AEROGRASP_DEPENDENCIES_MESSAGE; it never
# stops with an error itself, so that a config file can report "not found" the CMake way.

set(AEROGRASP_DEPENDENCIES_FOUND TRUE)
set(AEROGRASP_DEPENDENCIES_MESSAGE "")

# --- Eigen ---------------------------------------------------------------------------------
if(NOT TARGET Eigen3::Eigen)
    find_package(Eigen3 3.3 QUIET NO_MODULE)
endif()
if(NOT TARGET Eigen3::Eigen)
    set(AEROGRASP_DEPENDENCIES_FOUND FALSE)
    string(APPEND AEROGRASP_DEPENDENCIES_MESSAGE
           "Eigen 3.3 or newer not found (Debian: apt-get install libeigen3-dev). ")
endif()

# --- NLopt ---------------------------------------------------------------------------------
if(NOT TARGET aerograsp::nlopt)
    if(NOT TARGET NLopt::nlopt_cxx AND NOT TARGET NLopt::nlopt)
        find_package(NLopt CONFIG QUIET)
    endif()
    # nlopt.hpp is a header-only C++ wrapper of the C API, which both libraries export;
    # libnlopt_cxx additionally contains the algorithms written in C++ (StoGO, AGS).
    if(TARGET NLopt::nlopt_cxx)
        set(_aerograsp_nlopt_target NLopt::nlopt_cxx)
    elseif(TARGET NLopt::nlopt)
        set(_aerograsp_nlopt_target NLopt::nlopt)
    else()
        find_path(AEROGRASP_NLOPT_INCLUDE_DIR nlopt.hpp)
        find_library(AEROGRASP_NLOPT_LIBRARY NAMES nlopt_cxx nlopt)
        if(AEROGRASP_NLOPT_INCLUDE_DIR AND AEROGRASP_NLOPT_LIBRARY)
            set(_aerograsp_nlopt_target "${AEROGRASP_NLOPT_LIBRARY}")
        endif()
    endif()
    if(DEFINED _aerograsp_nlopt_target)
        add_library(aerograsp::nlopt INTERFACE IMPORTED)
        set_property(TARGET aerograsp::nlopt PROPERTY
                     INTERFACE_LINK_LIBRARIES "${_aerograsp_nlopt_target}")
        if(AEROGRASP_NLOPT_INCLUDE_DIR)
            set_property(TARGET aerograsp::nlopt PROPERTY
                         INTERFACE_INCLUDE_DIRECTORIES "${AEROGRASP_NLOPT_INCLUDE_DIR}")
        endif()
        set(AEROGRASP_NLOPT_TARGET "${_aerograsp_nlopt_target}")
        unset(_aerograsp_nlopt_target)
    else()
        set(AEROGRASP_DEPENDENCIES_FOUND FALSE)
        string(APPEND AEROGRASP_DEPENDENCIES_MESSAGE
               "NLopt not found (Debian: apt-get install libnlopt-cxx-dev libnlopt-dev). ")
    endif()
endif()

# --- Boost (headers only) -------------------------------------------------------------------
if(NOT TARGET Boost::headers)
    find_package(Boost 1.66 QUIET CONFIG)
endif()
if(NOT TARGET Boost::headers AND CMAKE_VERSION VERSION_LESS 3.30)
    find_package(Boost 1.66 QUIET MODULE)
endif()
if(NOT TARGET Boost::headers)
    find_path(AEROGRASP_BOOST_INCLUDE_DIR boost/numeric/odeint.hpp)
    if(AEROGRASP_BOOST_INCLUDE_DIR)
        add_library(Boost::headers INTERFACE IMPORTED)
        set_property(TARGET Boost::headers PROPERTY
                     INTERFACE_INCLUDE_DIRECTORIES "${AEROGRASP_BOOST_INCLUDE_DIR}")
    endif()
endif()
if(NOT TARGET Boost::headers)
    set(AEROGRASP_DEPENDENCIES_FOUND FALSE)
    string(APPEND AEROGRASP_DEPENDENCIES_MESSAGE
           "Boost headers (odeint) not found (Debian: apt-get install libboost-dev). ")
endif()
