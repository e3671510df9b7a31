# Installing radmatch (`cmake --install build --prefix P`) and packaging it (`cpack -G DEB`):
#   P/bin/radmatch
#   P/lib/radmatch/libradmatch_opencv_codecs.so   found from the executable as ../lib/radmatch/,
#                                                 so a relocated prefix still works
#   P/share/man/man1/radmatch.1, radmatch-COMMAND.1   generated from --help by help2man
#   P/share/bash-completion/completions/radmatch  completes commands and options from --help
#   P/share/doc/radmatch/README.md
set(RADMATCH_SUBCOMMANDS synth estimate undistort distort pair rank features calibrate)

install(TARGETS radmatch RUNTIME DESTINATION bin)
install(TARGETS radmatch_opencv_codecs LIBRARY DESTINATION lib/radmatch)
install(FILES ${CMAKE_SOURCE_DIR}/scripts/radmatch-completion.bash DESTINATION share/bash-completion/completions
        RENAME radmatch)
install(FILES ${CMAKE_SOURCE_DIR}/README.md DESTINATION share/doc/radmatch)

# Man pages from the --help text at build time, so that they never drift from it. help2man
# runs a program with --help; each subcommand gets a two-line wrapper that runs `radmatch COMMAND`.
find_program(HELP2MAN help2man)
if(HELP2MAN)
  set(man_dir ${CMAKE_BINARY_DIR}/man)
  set(man_pages)
  foreach(cmd "" ${RADMATCH_SUBCOMMANDS})
    if(cmd STREQUAL "")
      set(page radmatch)
      set(wrapper $<TARGET_FILE:radmatch>)
      set(summary "match image pairs through radial lens distortion, and undo it")
    else()
      set(page radmatch-${cmd})
      set(wrapper ${man_dir}/wrappers/${page})
      file(GENERATE OUTPUT ${wrapper} CONTENT "#!/bin/sh\nexec '$<TARGET_FILE:radmatch>' ${cmd} \"$@\"\n"
           FILE_PERMISSIONS OWNER_READ OWNER_WRITE OWNER_EXECUTE GROUP_READ GROUP_EXECUTE WORLD_READ WORLD_EXECUTE)
      set(summary "the ${cmd} command of radmatch")
    endif()
    add_custom_command(
      OUTPUT ${man_dir}/${page}.1
      COMMAND ${HELP2MAN} --no-info --no-discard-stderr --version-string=${PROJECT_VERSION} "--name=${summary}"
              --output=${man_dir}/${page}.1 ${wrapper}
      VERBATIM
      DEPENDS radmatch
      COMMENT "man page ${page}.1")
    list(APPEND man_pages ${man_dir}/${page}.1)
  endforeach()
  add_custom_target(radmatch_man ALL DEPENDS ${man_pages})
  install(FILES ${man_pages} DESTINATION share/man/man1)
else()
  message(STATUS "help2man not found: no man pages (Debian package help2man)")
endif()

# The Debian package: its runtime dependencies from the linked libraries (dpkg-shlibdeps).
set(CPACK_GENERATOR DEB)
set(CPACK_PACKAGE_NAME radmatch)
set(CPACK_PACKAGE_VERSION ${PROJECT_VERSION})
set(CPACK_PACKAGE_CONTACT "radmatch developers <radmatch@localhost>")
set(CPACK_PACKAGE_DESCRIPTION_SUMMARY "match image pairs through radial lens distortion, and undo it")
set(CPACK_DEBIAN_PACKAGE_SECTION graphics)
set(CPACK_DEBIAN_PACKAGE_SHLIBDEPS ON)
set(CPACK_DEBIAN_FILE_NAME DEB-DEFAULT)
set(CPACK_PACKAGING_INSTALL_PREFIX /usr)
include(CPack)
