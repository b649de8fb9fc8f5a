# Real sensors: OpenNI2 and libfreenect sources, dataset and recording folders, the recorder.
floorbench_add_library(floorbench_hw
  SOURCES depth_source.cc folder_source.cc recorder.cc openni2_source.cc openni2_util.cc freenect_source.cc
    fakenect_dump.cc
  DEPS floorbench_core nlohmann_json::nlohmann_json PkgConfig::OpenNI2 PkgConfig::Freenect)
