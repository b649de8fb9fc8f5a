# The fakenect dump writer (floorbench export fakenect) and what the simulated OpenNI2 device
# serves (its URI options, the frames), which the driver plugin and tests/fuzz share.
floorbench_add_library(floorbench_devices SOURCES fakenect_export.cc openni2_driver_content.cc
  DEPS floorbench_core floorbench_sim)
# The OpenNI2 driver plugin: built into build/lib/OpenNI2/Drivers beside links to the system's
# drivers, with build/lib/OpenNI2/OpenNI.ini naming that folder (docs/hardware.md).
add_library(floorbench_openni2_driver MODULE openni2_driver.cc openni2_driver_stream.h)
target_link_libraries(floorbench_openni2_driver PRIVATE floorbench_devices PkgConfig::OpenNI2)
# A driver with an unresolved symbol would only fail at dlopen, silently to OpenNI2's clients.
# Every symbol resolved at link time, except under a sanitizer: its runtime is the executable's.
if(NOT FLOORBENCH_SANITIZE AND NOT FLOORBENCH_TSAN)
  target_link_options(floorbench_openni2_driver PRIVATE -Wl,--no-undefined)
endif()
set_target_properties(floorbench_openni2_driver PROPERTIES OUTPUT_NAME FloorbenchSimDevice
  LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/lib/OpenNI2/Drivers)

# The system's drivers folder: OpenNI2 looks beside its own library (pkg-config's libdir is
# /usr/lib on Debian while the library lives in the multiarch folder).
pkg_get_variable(FLOORBENCH_OPENNI2_LIBDIR libopenni2 libdir)
set(FLOORBENCH_OPENNI2_SYSTEM_DRIVERS "")
foreach(lib IN LISTS OpenNI2_LINK_LIBRARIES)
  get_filename_component(dir ${lib} DIRECTORY)
  list(APPEND FLOORBENCH_OPENNI2_CANDIDATES ${dir}/OpenNI2/Drivers)
endforeach()
list(APPEND FLOORBENCH_OPENNI2_CANDIDATES ${FLOORBENCH_OPENNI2_LIBDIR}/OpenNI2/Drivers
  ${FLOORBENCH_OPENNI2_LIBDIR}/${CMAKE_LIBRARY_ARCHITECTURE}/OpenNI2/Drivers)
foreach(dir IN LISTS FLOORBENCH_OPENNI2_CANDIDATES)
  if(NOT FLOORBENCH_OPENNI2_SYSTEM_DRIVERS AND IS_DIRECTORY ${dir})
    set(FLOORBENCH_OPENNI2_SYSTEM_DRIVERS ${dir})
  endif()
endforeach()
if(NOT FLOORBENCH_OPENNI2_SYSTEM_DRIVERS)
  message(WARNING "OpenNI2's drivers folder not found in ${FLOORBENCH_OPENNI2_CANDIDATES}")
endif()

# build/lib/OpenNI2/Drivers: links to every system driver beside the simulated device. Debian's
# OpenNI2 loads lib*.so.0 only, hence the .so.0 link to the plugin.
set(FLOORBENCH_OPENNI2_DRIVERS ${CMAKE_BINARY_DIR}/lib/OpenNI2/Drivers)
file(MAKE_DIRECTORY ${FLOORBENCH_OPENNI2_DRIVERS})
file(GLOB FLOORBENCH_SYSTEM_DRIVER_FILES ${FLOORBENCH_OPENNI2_SYSTEM_DRIVERS}/lib*.so*)
foreach(driver IN LISTS FLOORBENCH_SYSTEM_DRIVER_FILES)
  get_filename_component(name ${driver} NAME)
  file(CREATE_LINK ${driver} ${FLOORBENCH_OPENNI2_DRIVERS}/${name} SYMBOLIC)
endforeach()
file(CREATE_LINK libFloorbenchSimDevice.so ${FLOORBENCH_OPENNI2_DRIVERS}/libFloorbenchSimDevice.so.0
  SYMBOLIC)

# build/lib/OpenNI2/OpenNI.ini: the system's, naming that folder, logging errors only.
set(FLOORBENCH_SYSTEM_OPENNI_INI /etc/openni2/OpenNI.ini)
if(EXISTS ${FLOORBENCH_SYSTEM_OPENNI_INI})
  file(READ ${FLOORBENCH_SYSTEM_OPENNI_INI} FLOORBENCH_OPENNI_INI)
else()
  set(FLOORBENCH_OPENNI_INI "[Log]\nVerbosity=3\n\n[Drivers]\nRepository=\n")
endif()
string(REGEX REPLACE "[;]?Verbosity=[^\n]*" "Verbosity=3" FLOORBENCH_OPENNI_INI
  "${FLOORBENCH_OPENNI_INI}")
string(REGEX REPLACE "[;]?Repository=[^\n]*" "Repository=${FLOORBENCH_OPENNI2_DRIVERS}"
  FLOORBENCH_OPENNI_INI "${FLOORBENCH_OPENNI_INI}")
file(WRITE ${CMAKE_BINARY_DIR}/lib/OpenNI2/OpenNI.ini "${FLOORBENCH_OPENNI_INI}")
