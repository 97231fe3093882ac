# What `cmake --install` puts under the prefix, and `cpack -G DEB` packs (docs/install.md):
#   component runtime:     bin/ the programs and the scripts (dsr-run, dsr-plot, dsr-multihost,
#                          dsr-make-security), libexec/dsr-consensus/, share/dsr-consensus/
#                          (scenarios, graphs, XML profiles), share/man/man1/ (from --help)
#   component development: the core library and, with DDS, the protocol and DDS layers, their
#                          headers, and the CMake package DsrConsensus (find_package(DsrConsensus))
# Everything is found relative to the prefix: nothing installed names the build or source tree.
include(CMakePackageConfigHelpers)

set(DSR_DATADIR ${CMAKE_INSTALL_DATADIR}/dsr-consensus)
set(DSR_LIBEXECDIR ${CMAKE_INSTALL_LIBEXECDIR}/dsr-consensus)
set(DSR_CMAKEDIR ${CMAKE_INSTALL_LIBDIR}/cmake/DsrConsensus)

# --- Programs -----------------------------------------------------------------------------------
set(dsr_programs dsr-sim)
if(DSR_WITH_DDS)
  list(APPEND dsr_programs dsr-agent dsr-source dsr-monitor dsr-bench dsr-pingpong dsr-clock-floor dsr-floor)
endif()
# Every program links the project's libraries statically and Fast DDS, Boost and the C++ runtime
# from the system's library directories: no RPATH is needed, and none is installed.
install(TARGETS ${dsr_programs} RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR} COMPONENT runtime)

# --- Scripts ------------------------------------------------------------------------------------
# The installed copy of a script is the script with its line "installed=0  # ..." saying
# installed=1 and where libexec/dsr-consensus is from bin/; the script then runs the programs
# beside it instead of a build tree's, and its help names it as installed.
if(IS_ABSOLUTE "${DSR_LIBEXECDIR}")
  set(dsr_libexec_from_bin "${DSR_LIBEXECDIR}")
else()
  file(RELATIVE_PATH dsr_libexec_from_bin /prefix/${CMAKE_INSTALL_BINDIR} /prefix/${DSR_LIBEXECDIR})
  set(dsr_libexec_from_bin "$here/${dsr_libexec_from_bin}")
endif()
set(DSR_INSTALLED_SCRIPTS ${PROJECT_BINARY_DIR}/installed-scripts)
set(dsr_scripts)
# NO_PROGRAMS: a script that runs none of the project's programs, without that line.
function(dsr_install_script source name)
  cmake_parse_arguments(PARSE_ARGV 2 arg "NO_PROGRAMS" "" "")
  set(path ${PROJECT_SOURCE_DIR}/${source})
  set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${path})
  file(READ ${path} text)
  set(marker "\ninstalled=0  # rewritten by the install\n")
  string(FIND "${text}" "${marker}" at)
  if(at EQUAL -1 AND NOT arg_NO_PROGRAMS)
    message(FATAL_ERROR "${source}: no line \"installed=0  # rewritten by the install\"")
  endif()
  string(REPLACE "${marker}" "\ninstalled=1 libexec=\"${dsr_libexec_from_bin}\"\n" text "${text}")
  # In its comments (the help), the script is called by its installed name.
  string(REGEX REPLACE "(\n#[^\n]*)${source}" "\\1${name}" text "${text}")
  string(REGEX REPLACE "(\n#[^\n]*)${source}" "\\1${name}" text "${text}")
  file(WRITE ${DSR_INSTALLED_SCRIPTS}/${name} "${text}")
  file(CHMOD ${DSR_INSTALLED_SCRIPTS}/${name} PERMISSIONS OWNER_READ OWNER_WRITE OWNER_EXECUTE
       GROUP_READ GROUP_EXECUTE WORLD_READ WORLD_EXECUTE)
  install(PROGRAMS ${DSR_INSTALLED_SCRIPTS}/${name} DESTINATION ${CMAKE_INSTALL_BINDIR} COMPONENT runtime)
  set(dsr_scripts ${dsr_scripts} ${name} PARENT_SCOPE)
endfunction()
dsr_install_script(launch/plot.sh dsr-plot NO_PROGRAMS)
dsr_install_script(security/make-security.sh dsr-make-security)
if(DSR_WITH_DDS)
  dsr_install_script(launch/run.sh dsr-run)
  dsr_install_script(launch/multihost.sh dsr-multihost)
  install(PROGRAMS launch/shm-left-behind.sh launch/sweep.sh launch/lib.sh launch/swarm-plot.sh DESTINATION ${DSR_LIBEXECDIR} COMPONENT runtime)
endif()

# --- Data ---------------------------------------------------------------------------------------
install(DIRECTORY launch/profiles DESTINATION ${DSR_DATADIR} COMPONENT runtime)
install(FILES tests/data/directed6.txt DESTINATION ${DSR_DATADIR}/graphs COMPONENT runtime)
install(FILES launch/scenarios/paper-grid.ini launch/scenarios/large-grid.ini
              launch/scenarios/beta-sweep.ini launch/scenarios/size-sweep.ini
              launch/scenarios/delay-loss.ini
        DESTINATION ${DSR_DATADIR}/scenarios COMPONENT runtime)
# directed.ini names its graph relative to the source tree; the installed one, where the graph is
# installed (the prefix as installed to, also under cpack's staging DESTDIR).
# Made apart for each destination, so that installs running side by side (a prefix, cpack) do not mix.
install(CODE "
  file(READ \"${PROJECT_SOURCE_DIR}/launch/scenarios/directed.ini\" text)
  set(graph \"\${CMAKE_INSTALL_PREFIX}/${DSR_DATADIR}/graphs/directed6.txt\")
  string(REPLACE \"graph = tests/data/directed6.txt\" \"graph = \${graph}\" text \"\${text}\")
  string(REGEX REPLACE \"\\n# Paths are relative[^\\n]*\" \"\\n# The graph file is installed with this scenario.\" text \"\${text}\")
  string(MD5 destination \"\$ENV{DESTDIR}\${CMAKE_INSTALL_PREFIX}\")
  set(made \"${PROJECT_BINARY_DIR}/installed-scenarios/\${destination}/directed.ini\")
  file(WRITE \"\${made}\" \"\${text}\")
  file(INSTALL DESTINATION \"\${CMAKE_INSTALL_PREFIX}/${DSR_DATADIR}/scenarios\" TYPE FILE FILES \"\${made}\")
  file(REMOVE_RECURSE \"${PROJECT_BINARY_DIR}/installed-scenarios/\${destination}\")
" COMPONENT runtime)

# --- Man pages, from each program's --help at build time -----------------------------------------
find_program(HELP2MAN help2man)
find_program(GZIP gzip)
if(HELP2MAN AND GZIP)
  set(man_dir ${PROJECT_BINARY_DIR}/man)
  set(man_pages)
  set(summary_dsr-sim "reference simulator of consensus with delayed self reinforcement")
  set(summary_dsr-agent "one agent of a distributed DSR consensus network")
  set(summary_dsr-source "the source of a distributed DSR consensus network")
  set(summary_dsr-monitor "records and shows a distributed DSR consensus run")
  set(summary_dsr-bench "benchmark of the distributed DSR network")
  set(summary_dsr-pingpong "round-trip latency of one DDS hop")
  set(summary_dsr-clock-floor "late wake-ups of one real-time clock thread alone")
  set(summary_dsr-floor "the DSR lockstep without middleware: shared memory and futexes")
  set(summary_dsr-run "runs a DSR consensus network as processes and checks it against dsr-sim")
  set(summary_dsr-plot "draws the figures of a dsr-run run directory")
  set(summary_dsr-multihost "a DSR consensus network over several hosts, as network namespaces")
  set(summary_dsr-make-security "makes the DDS Security files of one network")
  foreach(name ${dsr_programs} ${dsr_scripts})
    if(TARGET ${name})
      set(command $<TARGET_FILE:${name}>)
      set(version)  # help2man reads the program's --version
      set(depends ${name})
    else()
      set(command ${DSR_INSTALLED_SCRIPTS}/${name})
      set(version --version-string=${PROJECT_VERSION})
      set(depends ${command})
    endif()
    add_custom_command(
      OUTPUT ${man_dir}/${name}.1.gz
      COMMAND ${CMAKE_COMMAND} -E make_directory ${man_dir}
      COMMAND ${HELP2MAN} --no-info --section=1 ${version} "--name=${summary_${name}}"
              --output=${man_dir}/${name}.1 ${command}
      COMMAND ${GZIP} -9nf ${man_dir}/${name}.1
      DEPENDS ${depends}
      COMMENT "help2man ${name}"
      VERBATIM)
    list(APPEND man_pages ${man_dir}/${name}.1.gz)
  endforeach()
  add_custom_target(dsr-man-pages ALL DEPENDS ${man_pages})
  install(FILES ${man_pages} DESTINATION ${CMAKE_INSTALL_MANDIR}/man1 COMPONENT runtime)
else()
  message(STATUS "help2man or gzip not found: no man pages (scripts/install-deps.sh installs help2man)")
endif()

# --- Libraries, headers and the CMake package ---------------------------------------------------
install(TARGETS dsr_core EXPORT DsrConsensusCore
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR} COMPONENT development)
install(DIRECTORY core/include/dsr ${PROJECT_BINARY_DIR}/core/include/dsr
        DESTINATION ${CMAKE_INSTALL_INCLUDEDIR} COMPONENT development
        FILES_MATCHING PATTERN "*.hpp")
install(EXPORT DsrConsensusCore NAMESPACE DsrConsensus:: FILE DsrConsensusCoreTargets.cmake
        DESTINATION ${DSR_CMAKEDIR} COMPONENT development)
if(DSR_WITH_DDS)
  # The DDS layer (participant, typed endpoints, QoS, run control), with the protocol machines
  # and the IDL types it uses, for a program that joins a run's topics itself.
  install(TARGETS dsr_dds dsr_config dsr_protocol dsr_idl dsr_sync EXPORT DsrConsensusDds
          ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR} COMPONENT development)
  install(DIRECTORY config/include/dsr protocol/include/dsr dds/include/dsr sync/include/dsr DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}
          COMPONENT development FILES_MATCHING PATTERN "*.hpp")
  install(FILES ${PROJECT_BINARY_DIR}/idl/generated/dsr_messages.h
                ${PROJECT_BINARY_DIR}/idl/generated/dsr_messagesPubSubTypes.h
          DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/dsr/idl COMPONENT development)
  install(EXPORT DsrConsensusDds NAMESPACE DsrConsensus:: FILE DsrConsensusDdsTargets.cmake
          DESTINATION ${DSR_CMAKEDIR} COMPONENT development)
endif()
# `cmake --install --strip` and cpack (CPACK_STRIP_FILES) strip the programs; the static libraries
# lose their debug information then too (which names the sources), as Debian's -dev packages do.
set(dsr_archives dsr_core)
if(DSR_WITH_DDS)
  list(APPEND dsr_archives dsr_dds dsr_protocol dsr_idl dsr_sync)
endif()
foreach(archive ${dsr_archives})
  install(CODE "
    if(CMAKE_INSTALL_DO_STRIP)
      execute_process(COMMAND \"${CMAKE_STRIP}\" --strip-debug
        \"\$ENV{DESTDIR}\${CMAKE_INSTALL_PREFIX}/${CMAKE_INSTALL_LIBDIR}/$<TARGET_FILE_NAME:${archive}>\"
        COMMAND_ERROR_IS_FATAL ANY)
    endif()
  " COMPONENT development)
endforeach()
configure_package_config_file(cmake/DsrConsensusConfig.cmake.in
  ${PROJECT_BINARY_DIR}/DsrConsensusConfig.cmake INSTALL_DESTINATION ${DSR_CMAKEDIR})
# A 1.x user takes any 1.y >= the version asked for; 2.0 would change the interface.
write_basic_package_version_file(${PROJECT_BINARY_DIR}/DsrConsensusConfigVersion.cmake
  VERSION ${PROJECT_VERSION} COMPATIBILITY SameMajorVersion)
install(FILES ${PROJECT_BINARY_DIR}/DsrConsensusConfig.cmake
              ${PROJECT_BINARY_DIR}/DsrConsensusConfigVersion.cmake
        DESTINATION ${DSR_CMAKEDIR} COMPONENT development)

# --- cpack -G DEB: dsr-consensus (runtime) and dsr-consensus-dev (development) -------------------
set(CPACK_PACKAGE_NAME dsr-consensus)
set(CPACK_PACKAGE_VENDOR "DSR consensus")
set(CPACK_PACKAGE_CONTACT "DSR consensus maintainers <dsr-consensus@localhost>")
set(CPACK_PACKAGE_DESCRIPTION_SUMMARY "${PROJECT_DESCRIPTION}")
set(CPACK_GENERATOR DEB)
set(CPACK_PACKAGING_INSTALL_PREFIX /usr)
set(CPACK_STRIP_FILES ON)
set(CPACK_DEB_COMPONENT_INSTALL ON)
set(CPACK_COMPONENTS_ALL runtime development)
set(CPACK_DEBIAN_FILE_NAME DEB-DEFAULT)
set(CPACK_DEBIAN_PACKAGE_SECTION science)
set(CPACK_DEBIAN_RUNTIME_PACKAGE_NAME dsr-consensus)
set(CPACK_DEBIAN_RUNTIME_PACKAGE_SECTION science)
# The shared libraries the programs link (libfastrtps2.9, libfastcdr1, libboost-program-options1.74.0,
# libstdc++6, libc6) come from dpkg-shlibdeps; the scripts' tools are named here.
set(CPACK_DEBIAN_RUNTIME_PACKAGE_SHLIBDEPS ON)
set(CPACK_DEBIAN_RUNTIME_PACKAGE_DEPENDS "gnuplot-nox | gnuplot, graphviz, openssl")
# dsr-multihost: ip, unshare and Fast DDS's discovery server; the Python module dsr_consensus
# (python/, in /usr/lib/python3/dist-packages when built): python3 and numpy.
set(CPACK_DEBIAN_RUNTIME_PACKAGE_RECOMMENDS "iproute2, fastdds-tools, python3, python3-numpy")
set(CPACK_DEBIAN_DEVELOPMENT_PACKAGE_NAME dsr-consensus-dev)
set(CPACK_DEBIAN_DEVELOPMENT_PACKAGE_SECTION libdevel)
set(CPACK_DEBIAN_DEVELOPMENT_PACKAGE_DEPENDS "libeigen3-dev (>= 3.3)")
# find_package(DsrConsensus COMPONENTS dds) needs Fast DDS's development files.
set(CPACK_DEBIAN_DEVELOPMENT_PACKAGE_SUGGESTS "libfastrtps-dev (>= 2.9), libfastcdr-dev")
include(CPack)
