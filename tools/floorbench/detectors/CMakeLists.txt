# The detector registry: one file per detector, each registering itself at static initialisation.
# Nothing refers to a detector's file, so consumers link the whole archive: floorbench_detectors.
floorbench_add_library(floorbench_detectors_archive
  SOURCES registry.cc overrides.cc
    a1_fixed_pitch.cc a2_pitch_compensated.cc a3_roll_compensated.cc vdisparity.cc plane.cc homography.cc
  DEPS floorbench_core nlohmann_json::nlohmann_json)
add_library(floorbench_detectors INTERFACE)
target_link_libraries(floorbench_detectors INTERFACE
  "$<LINK_LIBRARY:WHOLE_ARCHIVE,floorbench_detectors_archive>")
