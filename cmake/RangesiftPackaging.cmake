# Install rules and the CPack .deb for the appliance (amd64 from the host build, arm64 from the `aarch64` preset).
#   cmake --build build/release && (cd build/release && cpack -G DEB)   -> build/release/rangesift_<ver>-1_amd64.deb
# Runtime dependencies are listed by Debian package name per optional part; image/check-deb-deps.sh verifies
# against the built package that every library its ELF files need (readelf -d) is owned (dpkg -S) by a listed
# package, so a new link dependency fails CI instead of failing on the robot.
include_guard(GLOBAL)

set(RANGESIFT_PKG_DIR ${PROJECT_SOURCE_DIR}/image)
set(RANGESIFT_PKG_BUILD ${PROJECT_BINARY_DIR}/package)

# --- what goes where --------------------------------------------------------------------------------------------
# Binaries: rangesiftd (sbin) and the rangesift CLI (bin) install themselves (src/daemon, src/tools); the board
# benchmark tool (bench/) is installed here.
if(TARGET rangesift-bench)
  install(TARGETS rangesift-bench RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
endif()

# Configuration: /etc/rangesift/*.toml are conffiles (an upgrade keeps the integrator's edits).
set(RANGESIFT_CONFFILES "")
if(EXISTS ${PROJECT_SOURCE_DIR}/config/rangesift.toml)
  install(FILES ${PROJECT_SOURCE_DIR}/config/rangesift.toml DESTINATION /etc/rangesift)
  list(APPEND RANGESIFT_CONFFILES /etc/rangesift/rangesift.toml)
endif()

# Demo: config, photos and the databases built from them, under /usr/share/rangesift/ so that
# `rangesiftd --config /usr/share/rangesift/demo.toml` runs without cameras (relative paths in demo.toml resolve
# against its directory). The daemon's build (target rangesift_demo) assembles them in <build>/config/.
if(TARGET rangesift_demo)
  install(FILES ${CMAKE_BINARY_DIR}/config/demo.toml DESTINATION ${CMAKE_INSTALL_DATADIR}/rangesift)
  install(DIRECTORY ${CMAKE_BINARY_DIR}/config/demo DESTINATION ${CMAKE_INSTALL_DATADIR}/rangesift
          FILES_MATCHING PATTERN "*.toml" PATTERN "*.ppm" PATTERN "*.rsdb" PATTERN "*.md")
elseif(EXISTS ${PROJECT_SOURCE_DIR}/config/demo.toml)
  message(STATUS "rangesift: no rangesift_demo target: the package's demo has no database")
  install(FILES ${PROJECT_SOURCE_DIR}/config/demo.toml DESTINATION ${CMAKE_INSTALL_DATADIR}/rangesift)
  install(DIRECTORY ${PROJECT_SOURCE_DIR}/config/demo DESTINATION ${CMAKE_INSTALL_DATADIR}/rangesift)
endif()

# systemd units (bookworm's debhelper and lintian still expect /lib, not /usr/lib) and udev rules.
set(RANGESIFT_UNIT_CPU_AFFINITY "" CACHE STRING
    "CPUAffinity= of rangesift.service (default mask for threads the thread table leaves unpinned); empty = all")
if(RANGESIFT_UNIT_CPU_AFFINITY)
  set(RANGESIFT_UNIT_CPU_AFFINITY_LINE "CPUAffinity=${RANGESIFT_UNIT_CPU_AFFINITY}")
else()
  # config/rangesift.toml's thread table pins nothing (cpu = -1 everywhere), so neither does the unit.
  set(RANGESIFT_UNIT_CPU_AFFINITY_LINE
      "# CPUAffinity= unset: the default thread table pins nothing (cpu = -1); see README-units.md for boards.")
endif()
if(RANGESIFT_WITH_ICEORYX)
  set(RANGESIFT_UNIT_ROUDI_ORDER " rangesift-roudi.service")
  set(RANGESIFT_UNIT_ROUDI_WANTS
      "# Taps (optional) need RouDi: `systemctl enable --now rangesift-roudi` (it maps ~420 MiB of /dev/shm, so it is\n# not pulled in by default). Its /tmp holds iceoryx's unix sockets: both units share one private /tmp.\nJoinsNamespaceOf=rangesift-roudi.service\n")
else()
  set(RANGESIFT_UNIT_ROUDI_ORDER "")
  set(RANGESIFT_UNIT_ROUDI_WANTS "")
endif()
configure_file(${RANGESIFT_PKG_DIR}/systemd/rangesift.service.in ${RANGESIFT_PKG_BUILD}/rangesift.service @ONLY)
install(FILES ${RANGESIFT_PKG_BUILD}/rangesift.service DESTINATION /lib/systemd/system)
if(RANGESIFT_WITH_ICEORYX)
  install(FILES ${PROJECT_SOURCE_DIR}/config/systemd/rangesift-roudi.service DESTINATION /lib/systemd/system)
  install(FILES ${PROJECT_SOURCE_DIR}/config/roudi.toml DESTINATION /etc/rangesift)
  list(APPEND RANGESIFT_CONFFILES /etc/rangesift/roudi.toml)
endif()
install(FILES ${RANGESIFT_PKG_DIR}/udev/70-rangesift.rules DESTINATION /lib/udev/rules.d)

# Debian documentation: copyright (machine-readable) and a gzip -n changelog, both required by policy/lintian.
install(FILES ${RANGESIFT_PKG_DIR}/debian/copyright ${RANGESIFT_PKG_DIR}/systemd/README-units.md
        DESTINATION ${CMAKE_INSTALL_DATADIR}/doc/rangesift)
file(MAKE_DIRECTORY ${RANGESIFT_PKG_BUILD})
add_custom_command(
  OUTPUT ${RANGESIFT_PKG_BUILD}/changelog.Debian.gz
  COMMAND gzip -n -9 -c ${RANGESIFT_PKG_DIR}/debian/changelog > ${RANGESIFT_PKG_BUILD}/changelog.Debian.gz
  DEPENDS ${RANGESIFT_PKG_DIR}/debian/changelog
  VERBATIM)
add_custom_target(rangesift_package_files ALL DEPENDS ${RANGESIFT_PKG_BUILD}/changelog.Debian.gz)
install(FILES ${RANGESIFT_PKG_BUILD}/changelog.Debian.gz DESTINATION ${CMAKE_INSTALL_DATADIR}/doc/rangesift)

# --- tests (label `package`) -------------------------------------------------------------------------------------
# The harness must fail each way a service can break the notify protocol; then the installed unit's ExecStart=
# (DESTDIR staging install of this build) must reach READY=1 and keep petting the watchdog on the demo config,
# in a network namespace with only lo (the results go to 127.0.0.1).
if(RANGESIFT_TESTS)
  find_package(Python3 COMPONENTS Interpreter)
endif()
if(RANGESIFT_TESTS AND Python3_Interpreter_FOUND)
  add_test(NAME package_run_unit_selftest COMMAND ${Python3_EXECUTABLE}
                                                  ${PROJECT_SOURCE_DIR}/tests/package/run_unit_selftest.py)
  set_tests_properties(package_run_unit_selftest PROPERTIES LABELS package TIMEOUT 120)
  if(TARGET rangesiftd AND NOT CMAKE_CROSSCOMPILING)
    set(_stage ${RANGESIFT_PKG_BUILD}/stage)
    add_test(NAME package_stage_install
             COMMAND sh -c "rm -rf '${_stage}' && DESTDIR='${_stage}' '${CMAKE_COMMAND}' --install '${PROJECT_BINARY_DIR}' --prefix /usr > /dev/null")
    set_tests_properties(package_stage_install PROPERTIES FIXTURES_SETUP package_stage LABELS package)
    add_test(NAME package_unit_execstart
             COMMAND unshare -n sh -c "ip link set lo up && exec \"$@\"" sh
                     ${Python3_EXECUTABLE} ${PROJECT_SOURCE_DIR}/tests/package/run_unit.py
                     /lib/systemd/system/rangesift.service --prefix ${_stage}
                     --env RANGESIFT_CONFIG=/usr/share/rangesift/demo.toml
                     # the demo's status socket is in the host's /tmp, shared with anyone running the demo
                     --env RANGESIFT__DAEMON__STATUS_SOCKET=${RANGESIFT_PKG_BUILD}/test-status.sock
                     --expect-udp 47800 --log ${RANGESIFT_PKG_BUILD}/test-rangesiftd.log)
    set_tests_properties(package_unit_execstart PROPERTIES FIXTURES_REQUIRED package_stage LABELS package
                         TIMEOUT 180)
  endif()
endif()

# --- the .deb ---------------------------------------------------------------------------------------------------
if(CMAKE_SYSTEM_PROCESSOR MATCHES "^(aarch64|arm64|ARM64)$")
  set(RANGESIFT_DEB_ARCH arm64)
elseif(CMAKE_SYSTEM_PROCESSOR MATCHES "^(x86_64|AMD64|amd64)$")
  set(RANGESIFT_DEB_ARCH amd64)
else()
  message(WARNING "rangesift: no Debian architecture known for ${CMAKE_SYSTEM_PROCESSOR}; .deb packaging disabled")
  return()
endif()

# Debian 12 runtime packages, one per shared library the product links (verified by image/check-deb-deps.sh).
set(_deps
    libc6 libgcc-s1 libstdc++6
    libopencv-core406 libopencv-imgproc406
    libhwy1 libsystemd0 libusb-1.0-0
    # maintainer scripts: adduser/addgroup (deb-systemd-helper is in the essential init-system-helpers)
    adduser)
if(RANGESIFT_WITH_IMGCODECS)
  list(APPEND _deps libopencv-imgcodecs406)
endif()
# Optional libraries found inside a module's own CMakeLists (their imported targets are not visible here): ask the
# module's target what it links.
function(_rangesift_links target pattern out)
  set(${out} FALSE PARENT_SCOPE)
  if(TARGET ${target})
    get_target_property(_libs ${target} LINK_LIBRARIES)
    if(_libs MATCHES "${pattern}")
      set(${out} TRUE PARENT_SCOPE)
    endif()
  endif()
endfunction()
_rangesift_links(rangesift_record_format "ZSTD" _with_zstd)
if(_with_zstd)
  list(APPEND _deps libzstd1)  # compressed recordings
endif()
_rangesift_links(rangesift_v4l2 "V4LCONVERT" _with_v4lconvert)
if(_with_v4lconvert)
  list(APPEND _deps libv4lconvert0)  # MJPEG decoding in the V4L2 driver
endif()
if(RANGESIFT_WITH_ARAVIS)
  list(APPEND _deps libaravis-0.8-0 libglib2.0-0)
endif()
if(RANGESIFT_WITH_ICEORYX)
  # libraries of the taps + iox-roudi for rangesift-roudi.service
  list(APPEND _deps libiceoryx-posh2 libiceoryx-hoofs2 libiceoryx-platform2 iceoryx)
endif()
if(RANGESIFT_WITH_DDS)
  list(APPEND _deps libddsc0debian)  # the DDS detections topic and remote workers (src/dds)
endif()
list(JOIN _deps ", " CPACK_DEBIAN_PACKAGE_DEPENDS)

set(CPACK_GENERATOR DEB)
set(CPACK_PACKAGE_NAME rangesift)
set(CPACK_PACKAGE_VERSION ${PROJECT_VERSION})
set(CPACK_PACKAGE_VENDOR "rangesift")
set(CPACK_PACKAGE_CONTACT "Rangesift maintainers <maintainers@users.noreply.rangesift.example>")
set(CPACK_PACKAGE_DESCRIPTION_SUMMARY "range-enhanced SIFT object recognition appliance")
set(CPACK_DEBIAN_PACKAGE_DESCRIPTION
    "rangesift recognises objects in real time from a colour camera and a\n"
    "time-of-flight range camera: the range image cuts each frame into\n"
    "segments, each segment is rescaled to the object database's reference\n"
    "distance, described with SIFT and matched against the database. Every\n"
    "recognition is sent as a UDP datagram.\n"
    "\n"
    "This package contains the rangesiftd daemon with its systemd unit,\n"
    "the rangesift command-line tool, udev rules for the cameras and a demo\n"
    "configuration with its database that runs without cameras.")
string(REPLACE ";" "" CPACK_DEBIAN_PACKAGE_DESCRIPTION "${CPACK_DEBIAN_PACKAGE_DESCRIPTION}")
set(CPACK_DEBIAN_PACKAGE_ARCHITECTURE ${RANGESIFT_DEB_ARCH})
set(CPACK_DEBIAN_PACKAGE_RELEASE 1)
set(CPACK_DEBIAN_FILE_NAME DEB-DEFAULT)
set(CPACK_DEBIAN_PACKAGE_SECTION misc)
set(CPACK_DEBIAN_PACKAGE_PRIORITY optional)
set(CPACK_PACKAGING_INSTALL_PREFIX /usr)
set(CPACK_STRIP_FILES ON)
# Debian wants 0755 directories; CMake's default honours the umask of whoever builds.
set(CPACK_INSTALL_DEFAULT_DIRECTORY_PERMISSIONS OWNER_READ OWNER_WRITE OWNER_EXECUTE GROUP_READ GROUP_EXECUTE
    WORLD_READ WORLD_EXECUTE)

# Maintainer scripts + conffiles list, copied with strict permissions.
list(JOIN RANGESIFT_CONFFILES "\n" _conffiles)
file(WRITE ${RANGESIFT_PKG_BUILD}/conffiles.tmp "${_conffiles}\n")
configure_file(${RANGESIFT_PKG_BUILD}/conffiles.tmp ${RANGESIFT_PKG_BUILD}/conffiles COPYONLY)
set(CPACK_DEBIAN_PACKAGE_CONTROL_EXTRA
    ${RANGESIFT_PKG_DIR}/debian/postinst ${RANGESIFT_PKG_DIR}/debian/prerm ${RANGESIFT_PKG_DIR}/debian/postrm)
if(RANGESIFT_CONFFILES)
  list(APPEND CPACK_DEBIAN_PACKAGE_CONTROL_EXTRA ${RANGESIFT_PKG_BUILD}/conffiles)
endif()
set(CPACK_DEBIAN_PACKAGE_CONTROL_STRICT_PERMISSION ON)

include(CPack)
