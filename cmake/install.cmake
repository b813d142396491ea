# Installation: `cmake --install BUILD --prefix P` gives
#   P/bin/                      the executables (each installs itself: install(TARGETS ... RUNTIME))
#   P/include/gripkit/          every library's headers, repository-rooted: P/include/gripkit/hal/base/status.hpp
#   P/lib/                      the static libraries
#   P/lib/cmake/gripkit/        gripkitConfig.cmake: find_package(gripkit CONFIG) -> gripkit::<target>
#   P/share/gripkit/config/     firmware/, scenarios/, schedules/, objects/ (hal/platform/data_dir.hpp)
#   P/share/gripkit/data/meshes/ the meshes the object files refer to (config/objects/*.json name them as
#                               ../../data/meshes/..., which resolves in both trees)
#   P/share/doc/gripkit/        LICENSE, README.md
# Libraries are collected by gk_library (cmake/gripkit.cmake); the rules are written once every folder
# has been added, so targets made anywhere in the tree are covered.
include(GNUInstallDirs)
include(CMakePackageConfigHelpers)

set(GK_INSTALL_CMAKEDIR ${CMAKE_INSTALL_LIBDIR}/cmake/gripkit)
set(GK_INSTALL_INCLUDEDIR ${CMAKE_INSTALL_INCLUDEDIR}/gripkit)
set(GK_INSTALL_CONFIGDIR ${CMAKE_INSTALL_DATADIR}/gripkit/config)

install(DIRECTORY ${PROJECT_SOURCE_DIR}/config/ DESTINATION ${GK_INSTALL_CONFIGDIR})
install(DIRECTORY ${PROJECT_SOURCE_DIR}/data/meshes/ DESTINATION ${CMAKE_INSTALL_DATADIR}/gripkit/data/meshes
  FILES_MATCHING PATTERN "*.ply" PATTERN "README.md")
install(FILES ${PROJECT_SOURCE_DIR}/LICENSE ${PROJECT_SOURCE_DIR}/README.md DESTINATION ${CMAKE_INSTALL_DOCDIR})

# Generated headers. A library's include directory inside the build tree is a root of generated headers:
# it becomes a build-only include directory and every header below it is installed under
# include/gripkit at its path relative to that root (BUILD/gen/hal/base/x.hpp with include directory
# BUILD/gen -> include/gripkit/hal/base/x.hpp, included as "hal/base/x.hpp" in both trees). A header in
# the build tree that the library lists in its sources is installed at its path relative to the build
# tree's root (BUILD/firmware/runtime/y.hpp -> include/gripkit/firmware/runtime/y.hpp).
function(gk_in_build_tree path out)
  string(FIND "${path}/" "${PROJECT_BINARY_DIR}/" at)
  if(at EQUAL 0 AND NOT path MATCHES "\\$<")
    set(${out} TRUE PARENT_SCOPE)
  else()
    set(${out} FALSE PARENT_SCOPE)
  endif()
endfunction()

function(gk_install_generated_headers lib)
  get_target_property(includes ${lib} INTERFACE_INCLUDE_DIRECTORIES)
  if(includes)
    set(rewritten)
    foreach(dir IN LISTS includes)
      gk_in_build_tree("${dir}" generated)
      if(generated)
        install(DIRECTORY ${dir}/ DESTINATION ${GK_INSTALL_INCLUDEDIR}
          FILES_MATCHING PATTERN "*.hpp" PATTERN "*.h" PATTERN "CMakeFiles" EXCLUDE)
        list(APPEND rewritten "$<BUILD_INTERFACE:${dir}>")
      else()
        list(APPEND rewritten "${dir}")
      endif()
    endforeach()
    set_property(TARGET ${lib} PROPERTY INTERFACE_INCLUDE_DIRECTORIES "${rewritten}")
  endif()
  get_target_property(sources ${lib} SOURCES)
  get_target_property(dir ${lib} BINARY_DIR)
  if(NOT sources)
    return()
  endif()
  foreach(source IN LISTS sources)
    if(NOT source MATCHES "\\.(hpp|h)$")
      continue()
    endif()
    if(NOT IS_ABSOLUTE "${source}")
      set(source ${dir}/${source})
    endif()
    gk_in_build_tree("${source}" generated)
    if(generated)
      file(RELATIVE_PATH rel ${PROJECT_BINARY_DIR} ${source})
      get_filename_component(rel_dir ${rel} DIRECTORY)
      install(FILES ${source} DESTINATION ${GK_INSTALL_INCLUDEDIR}/${rel_dir})
    endif()
  endforeach()
endfunction()

# The libraries of `libs` that can be exported: a library linking a target of this tree that is not
# exported (a plain add_library helper, the test support) is left out with a note, and so are the
# libraries linking it.
function(gk_exportable libs out)
  set(ok ${libs})
  set(changed TRUE)
  while(changed)
    set(changed FALSE)
    foreach(lib IN LISTS ok)
      get_target_property(deps ${lib} LINK_LIBRARIES)
      get_target_property(interface_deps ${lib} INTERFACE_LINK_LIBRARIES)
      foreach(dep IN LISTS deps interface_deps)
        string(REGEX REPLACE "^\\$<LINK_ONLY:(.*)>$" "\\1" dep "${dep}")
        if(NOT TARGET "${dep}")
          continue()
        endif()
        get_target_property(aliased ${dep} ALIASED_TARGET)
        if(aliased)
          set(dep ${aliased})
        endif()
        get_target_property(imported ${dep} IMPORTED)
        if(NOT imported AND NOT dep IN_LIST ok)
          message(STATUS "gripkit install: ${lib} is not installed (it links ${dep}, which is not installed)")
          list(REMOVE_ITEM ok ${lib})
          set(changed TRUE)
          break()
        endif()
      endforeach()
    endforeach()
  endwhile()
  set(${out} ${ok} PARENT_SCOPE)
endfunction()

function(gk_install_libraries)
  get_property(all GLOBAL PROPERTY GK_LIBRARIES)
  gk_exportable("${all}" libs)
  foreach(lib IN LISTS libs)
    get_target_property(sets ${lib} INTERFACE_HEADER_SETS)
    set(file_sets)
    foreach(set IN LISTS sets)
      list(APPEND file_sets FILE_SET ${set} DESTINATION ${GK_INSTALL_INCLUDEDIR})
    endforeach()
    gk_install_generated_headers(${lib})
    install(TARGETS ${lib} EXPORT gripkitTargets
      ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
      ${file_sets}
      INCLUDES DESTINATION ${GK_INSTALL_INCLUDEDIR})
  endforeach()
  install(EXPORT gripkitTargets NAMESPACE gripkit:: DESTINATION ${GK_INSTALL_CMAKEDIR})
  configure_package_config_file(${PROJECT_SOURCE_DIR}/cmake/gripkitConfig.cmake.in
    ${PROJECT_BINARY_DIR}/gripkitConfig.cmake INSTALL_DESTINATION ${GK_INSTALL_CMAKEDIR}
    PATH_VARS GK_INSTALL_INCLUDEDIR GK_INSTALL_CONFIGDIR)
  write_basic_package_version_file(${PROJECT_BINARY_DIR}/gripkitConfigVersion.cmake
    COMPATIBILITY SameMinorVersion)
  install(FILES ${PROJECT_BINARY_DIR}/gripkitConfig.cmake ${PROJECT_BINARY_DIR}/gripkitConfigVersion.cmake
    DESTINATION ${GK_INSTALL_CMAKEDIR})
  # gk_opencv is an imported target of this tree (cmake/opencv.cmake); consumers make their own.
  install(FILES ${PROJECT_SOURCE_DIR}/cmake/opencv.cmake DESTINATION ${GK_INSTALL_CMAKEDIR}
    RENAME gripkit-opencv.cmake)
endfunction()
cmake_language(DEFER DIRECTORY ${PROJECT_SOURCE_DIR} CALL gk_install_libraries)
